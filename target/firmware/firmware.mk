# target/firmware/: the example firmware (README.md there), included by target/target.mk.
#
#   make firmware-demo   builds the firmware for the Cortex-M4F (mps2-an386), runs it under QEMU
#                        for 10 s of virtual time, captures its frames to
#                        build/firmware/reports.lmp and decodes them with `tg8a dump`
#
# The same application is built for the host (board_host.c) as the reference of the bit
# comparison in tests/test_target_firmware.sh; make test builds both (target-test-build).

FW_DIR     := $(BUILD)/firmware
FW_CORE    := m4f
FW_OPT     := O2
FW_LIBDIR  := $(call tdir,$(FW_CORE),$(FW_OPT),$(TARGET_DEFAULT_VARIANT))
FW_SRCS    := target/firmware/fw.c target/firmware/gyro_model.c
FW_HDRS    := $(wildcard target/firmware/*.h) $(TARGET_HDRS)
FW_ELF     := $(FW_DIR)/firmware-$(FW_CORE).elf
FW_HOST    := $(FW_DIR)/firmware-host

$(FW_DIR)/obj/%.o: target/firmware/%.c $(FW_HDRS) $(LIB_HDRS)
	@mkdir -p $(@D)
	$(Q)$(TARGET_CC) $(call TARGET_CFLAGS,$(FW_CORE),$(FW_OPT),) -Ilib -Itarget -Itarget/firmware \
	    -c $< -o $@

FW_OBJS := $(patsubst target/firmware/%.c,$(FW_DIR)/obj/%.o,$(FW_SRCS) target/firmware/board_qemu.c)

$(FW_ELF): $(FW_OBJS) $(FW_LIBDIR)/obj/io_fmt.o $(FW_LIBDIR)/obj/startup.o \
           $(FW_LIBDIR)/libtg8a.a target/cm.ld
	$(Q)$(call TARGET_LINK,$(FW_CORE)) -Wl,-Map=$(@:.elf=.map) $(filter %.o %.a,$^) -lgcc -o $@

$(FW_HOST): $(FW_SRCS) target/firmware/board_host.c $(FW_HDRS) $(LIB_SRCS) $(LIB_HDRS)
	@mkdir -p $(@D)
	$(Q)$(CC) $(WARN) $(LIB_FREESTANDING) $(CFLAGS) -Ilib -Itarget/firmware -c target/firmware/fw.c \
	    -o $@-fw.o
	$(Q)$(CC) $(WARN) $(LIB_FREESTANDING) $(CFLAGS) -Itarget/firmware -c target/firmware/gyro_model.c \
	    -o $@-gyro.o
	$(Q)$(CC) $(WARN) $(CFLAGS) -Ilib -Itarget/firmware -c target/firmware/board_host.c -o $@-board.o
	$(Q)$(CC) $(WARN) $(LIB_FREESTANDING) $(CFLAGS) -Ilib $@-fw.o $@-gyro.o $@-board.o $(LIB_SRCS) -o $@

.PHONY: firmware firmware-demo
firmware: $(FW_ELF)

firmware-demo: $(FW_ELF) $(TG8A)
	@echo "firmware-demo: $(FW_ELF) (Cortex-M4F, -$(FW_OPT)):"
	@$(TARGET_SIZE) $(FW_ELF) | sed 's/^/  /'
	@echo "firmware-demo: running 10 s of virtual time under $(TARGET_QEMU) -M mps2-an386 -icount shift=4"
	@TARGET_QEMU=$(TARGET_QEMU) bash target/firmware/run.sh $(FW_ELF) $(FW_DIR)/reports.lmp
	@echo "firmware-demo: $$(wc -c <$(FW_DIR)/reports.lmp) bytes of frames in $(FW_DIR)/reports.lmp; tg8a dump:"
	@$(TG8A) dump $(FW_DIR)/reports.lmp

TARGET_FW_BUILD := $(FW_ELF) $(FW_HOST)
