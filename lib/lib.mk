# lib/: the freestanding C99 library. `make lib` builds build/host/libtg8a.a, or with
# CROSS_COMPILE=arm-none-eabi- MCU=m0plus|m3|m4f build/$(MCU)/libtg8a.a.

LIB_SRCS := $(sort $(wildcard lib/*.c))
LIB_HDRS := $(sort $(wildcard lib/*.h))

# Flags that keep the library free of libc and libm calls: no builtin library calls, and GCC must
# not turn a clearing loop into memset.
LIB_FREESTANDING := -ffreestanding -fno-builtin -fno-tree-loop-distribute-patterns \
                    -ffunction-sections -fdata-sections

MCU_m0plus := -mcpu=cortex-m0plus -mthumb -mfloat-abi=soft
MCU_m3     := -mcpu=cortex-m3 -mthumb -mfloat-abi=soft
MCU_m4f    := -mcpu=cortex-m4 -mthumb -mfpu=fpv4-sp-d16 -mfloat-abi=hard

ifdef MCU
ifeq ($(MCU_$(MCU)),)
$(error MCU must be m0plus, m3 or m4f, not '$(MCU)')
endif
LIB_DIR   := $(BUILD)/$(MCU)
LIB_ARCH  := $(MCU_$(MCU))
LIB_OPT   ?= -Os
else
LIB_DIR   := $(BUILD)/host
LIB_ARCH  :=
LIB_OPT   ?= $(CFLAGS)
endif

LIB_OBJS := $(patsubst lib/%.c,$(LIB_DIR)/lib/%.o,$(LIB_SRCS))
LIB_A    := $(LIB_DIR)/libtg8a.a

lib: $(LIB_A)

$(LIB_DIR)/lib/%.o: lib/%.c
	@mkdir -p $(@D)
	$(Q)$(CC) $(WARN) $(LIB_ARCH) $(LIB_FREESTANDING) $(LIB_OPT) $(CPPFLAGS) $(DEPFLAGS) -Ilib -c $< -o $@

$(LIB_A): $(LIB_OBJS)
	$(Q)rm -f $@
	$(Q)$(AR) rcs $@ $^

-include $(LIB_OBJS:.o=.d)
