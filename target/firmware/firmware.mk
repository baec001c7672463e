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
FW_RATE_HZ := 1000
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

# The application on the host: $(1) the program, $(2) its defines, $(3) more prerequisites.
define fw_host_build
$(1): $(FW_SRCS) target/firmware/board_host.c $(FW_HDRS) $(TARGET_HOST_LIB) $(LIB_HDRS) $(3)
	@mkdir -p $$(@D)
	$(Q)$(CC) $(WARN) $(LIB_FREESTANDING) $(CFLAGS) $(2) -Ilib -Itarget/firmware \
	    -c target/firmware/fw.c -o $$@-fw.o
	$(Q)$(CC) $(WARN) $(LIB_FREESTANDING) $(CFLAGS) -Itarget/firmware -c target/firmware/gyro_model.c \
	    -o $$@-gyro.o
	$(Q)$(CC) $(WARN) $(CFLAGS) $(2) -Ilib -Itarget/firmware -c target/firmware/board_host.c \
	    -o $$@-board.o
	$(Q)$(CC) $(WARN) $(LIB_FREESTANDING) $(CFLAGS) -Ilib $$@-fw.o $$@-gyro.o $$@-board.o $(TARGET_HOST_LIB) \
	    -o $$@
endef
$(eval $(call fw_host_build,$(FW_HOST),,))

.PHONY: firmware firmware-demo
firmware: $(FW_ELF)

firmware-demo: $(FW_ELF) $(TG8A)
	@echo "firmware-demo: $(FW_ELF) (Cortex-M4F, -$(FW_OPT)):"
	@$(TARGET_SIZE) $(FW_ELF) | sed 's/^/  /'
	@echo "firmware-demo: running 10 s of virtual time under $(TARGET_QEMU) -M mps2-an386 -icount shift=4"
	@TARGET_QEMU=$(TARGET_QEMU) bash target/firmware/run.sh $(FW_ELF) $(FW_DIR)/reports.lmp
	@echo "firmware-demo: $$(wc -c <$(FW_DIR)/reports.lmp) bytes of frames in $(FW_DIR)/reports.lmp; tg8a dump:"
	@$(TG8A) dump $(FW_DIR)/reports.lmp

# ------------------------------------------------------------- temperature compensation
# The compensation demo (README.md there; tests/test_target_tcomp.sh): the warm-up unit of
# demo_unit.h (FW_UNIT_WARMUP), every sample streamed as a raw frame (FW_STREAM). A training run
# of the host build with another seed and no model is analysed by `tg8a analyze --comp-out` into
# the header the compensated images (QEMU and host) are built with.
FW_TC_DIR        := $(FW_DIR)/tcomp
FW_TC_DEFS       := -DFW_STREAM=1 -DFW_UNIT_WARMUP=1
FW_TC_TRAIN_SEED := 19930411u
FW_TC_TRAIN      := $(FW_TC_DIR)/firmware-train-host
FW_TC_RECORD     := $(FW_TC_DIR)/train.lmp
FW_TC_HDR        := $(FW_TC_DIR)/tcomp_model.h
FW_TC_ELF        := $(FW_TC_DIR)/firmware-tcomp-$(FW_CORE).elf
FW_TC_HOST       := $(FW_TC_DIR)/firmware-tcomp-host
FW_TC_HDEFS      := $(FW_TC_DEFS) -DFW_TCOMP_HEADER='"$(abspath $(FW_TC_HDR))"'

$(eval $(call fw_host_build,$(FW_TC_TRAIN),$(FW_TC_DEFS) -DFW_UNIT_SEED=$(FW_TC_TRAIN_SEED),))
$(eval $(call fw_host_build,$(FW_TC_HOST),$(FW_TC_HDEFS),$(FW_TC_HDR)))

$(FW_TC_RECORD): $(FW_TC_TRAIN)
	$(Q)$(FW_TC_TRAIN) >$@.tmp && mv $@.tmp $@

$(FW_TC_HDR): $(FW_TC_RECORD) $(TG8A)
	$(Q)$(TG8A) analyze $(FW_TC_RECORD) --rate $(FW_RATE_HZ) --comp-out $@ >/dev/null \
	    2>$@.log || { cat $@.log >&2; exit 1; }

$(FW_TC_DIR)/obj/%.o: target/firmware/%.c $(FW_HDRS) $(LIB_HDRS) $(FW_TC_HDR)
	@mkdir -p $(@D)
	$(Q)$(TARGET_CC) $(call TARGET_CFLAGS,$(FW_CORE),$(FW_OPT),) $(FW_TC_HDEFS) -Ilib -Itarget \
	    -Itarget/firmware -c $< -o $@

FW_TC_OBJS := $(patsubst target/firmware/%.c,$(FW_TC_DIR)/obj/%.o,$(FW_SRCS) target/firmware/board_qemu.c)

$(FW_TC_ELF): $(FW_TC_OBJS) $(FW_LIBDIR)/obj/io_fmt.o $(FW_LIBDIR)/obj/startup.o \
              $(FW_LIBDIR)/libtg8a.a target/cm.ld
	$(Q)$(call TARGET_LINK,$(FW_CORE)) -Wl,-Map=$(@:.elf=.map) $(filter %.o %.a,$^) -lgcc -o $@

TARGET_FW_BUILD := $(FW_ELF) $(FW_HOST) $(FW_TC_ELF) $(FW_TC_HOST) $(FW_TC_RECORD)
