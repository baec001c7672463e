# target/: the library on the MCU. Cortex-M builds, the vector runner on emulated cores, size,
# stack and instruction reports, host benchmarks.
#
#   make target                the library for every core x optimisation level (default options)
#                              into build/target/<core>-<opt>/, each checked to reference nothing
#                              but libgcc helpers and to hold no writable data
#   make target-test           the vector runner under QEMU on every core, opt and library variant
#                              (TAP), bit for bit against the host, and the regression check
#                              against target/report.json; make test runs the default variant
#                              on every core and all variants on two (TARGET_QUICK_CFGS), make
#                              test-full adds the other images and the regression check
#   make target-report         build/target-report.json and .txt: flash, state RAM, stack and
#                              instructions per sample with the budgets (several minutes: the
#                              worst-case sample needs 25 million samples per configuration)
#   make target-report-update  the same, copied to target/report.json and target/report.txt
#   make bench                 host throughput benchmarks (never part of make test)
#   make bench-long            tg8a analyze on 1e9 samples (peak RSS; never part of make test)
#   make firmware-demo         the example firmware (target/firmware/) under QEMU, its frames
#                              decoded by tg8a dump
#
# The tables below are the one place that says what is built and measured. The modules are every
# lib/*.c: a new module is built, checked and measured without editing this file.

TARGET_CC   ?= arm-none-eabi-gcc
TARGET_AR   ?= arm-none-eabi-ar
TARGET_NM   ?= arm-none-eabi-nm
TARGET_SIZE ?= arm-none-eabi-size
TARGET_QEMU ?= qemu-system-arm
TARGET_PY    = $(or $(PYTHON),python3)
TARGET_JOBS ?= $(shell nproc 2>/dev/null || echo 2)
TGT         := $(BUILD)/target

# ---------------------------------------------------------------------------------- the table
# Cores (compiler flags: MCU_<core> in lib/lib.mk) and the QEMU board each runs on. QEMU 7.2 has
# no Cortex-M0+ model: the microbit's Cortex-M0 runs the same ARMv6-M instruction set.
TARGET_CORES        := m0plus m3 m4f
TARGET_OPTS         := Os O2
TARGET_BOARD_m0plus := microbit
TARGET_BOARD_m3     := mps2-an385
TARGET_BOARD_m4f    := mps2-an386
# Memory for the linker script: the mps2 boards have 4 MiB of SSRAM at 0 and at 0x20000000; the
# microbit's nRF51 has 256 KiB of flash and 16 KiB of RAM, the script's defaults.
TARGET_LD_mps2-an385 := -Wl,--defsym=FLASH_SIZE=0x400000,--defsym=RAM_SIZE=0x400000
TARGET_LD_mps2-an386 := $(TARGET_LD_mps2-an385)
TARGET_LD_microbit   :=
# Vector pack per board kind: the largest pack in bytes (0: every vector), and the runner's
# add_block buffer in samples. The microbit keeps 40 KiB of flash for the runner and the library
# and spends 1 KiB of RAM on the buffer (the P = 16 state alone is 9.2 KiB of its 16 KiB); the
# vectors that do not fit (long: 395 KB packed) are reported as skipped tests.
TARGET_PACK_BUDGET_microbit := 221184
TARGET_PACK_BUDGET_mps2     := 0
TARGET_RUNNER_BUF_microbit  := 256
TARGET_RUNNER_BUF_mps2      := 262144
# RAM of each board kind in bytes (what the measurement images may use).
TARGET_RAM_microbit := 16384
TARGET_RAM_mps2     := 4194304
# Library variants the runner is built for: those of the host suites (tests/tests.mk).
# (small1, the size-first build with the running statistics' partial sums, is tested on the host
# only: its per-sample C is that of the other builds, which run here)
TARGET_VARIANTS        := $(filter-out small1,$(TEST_VARIANTS))
TARGET_DEFAULT_VARIANT := p4
# Report configurations: the octave cascade at these TG8A_OCT_PHASES (the variants p<P> above).
TARGET_PHASES := 1 4 16
# QEMU's instruction counting for the measurements: virtual time = instructions x 2^shift ns.
TARGET_ICOUNT := 10

# --------------------------------------------------------------------------------- derived
TARGET_VFLAGS = $(filter-out -DTG8A_VARIANT=%,$(VARIANT_$(1)))
# build/target/<core>-<opt> holds the default-options library; other variants get a suffix
tdir          = $(TGT)/$(1)-$(2)$(if $(filter $(TARGET_DEFAULT_VARIANT),$(3)),,-$(3))
tboard        = $(TARGET_BOARD_$(1))
tkind         = $(if $(filter microbit,$(call tboard,$(1))),microbit,mps2)
# TARGET_DEBUG: nothing here reads the images' debug information (sizes come from the sections,
# counts from QEMU, stacks from -fstack-usage) and -g does not change the code; -g1 (line tables)
# compiles about 20 % faster than -g. make TARGET_DEBUG=-g for gdb with variables under QEMU.
TARGET_DEBUG ?= -g1
TARGET_CFLAGS = $(WARN) $(MCU_$(1)) $(LIB_FREESTANDING) -$(2) $(TARGET_DEBUG) $(call TARGET_VFLAGS,$(3))
TARGET_LINK   = $(TARGET_CC) $(MCU_$(1)) -nostdlib -T target/cm.ld -Wl,--gc-sections \
                -Wl,-z,noexecstack $(TARGET_LD_$(call tboard,$(1)))
TARGET_OBJS   = $(patsubst lib/%.c,$(1)/lib/%.o,$(LIB_SRCS))
TARGET_HDRS   := target/io.h target/runner/pack_rd.h $(LIB_HDRS)
TARGET_VECS   := $(sort $(wildcard tests/vectors/*.vec))

.PHONY: target target-test target-test-build target-test-build-all target-full-build \
        target-full-build-all target-report \
        target-report-update target-report-build target-report-build-all target-cfg bench \
        bench-long

# Per core and opt: the objects every image shares ($(3) = their directory).
define target_common
$(3)/obj/io_fmt.o $(3)/obj/startup.o: $(3)/obj/%.o: target/%.c $(TARGET_HDRS)
	@mkdir -p $$(@D)
	$(Q)$(TARGET_CC) $(call TARGET_CFLAGS,$(1),$(2),) -Itarget -c $$< -o $$@

$(3)/obj/pack.o: target/runner/pack.S $(TGT)/vectors/pack-$(call tkind,$(1)).bin
	@mkdir -p $$(@D)
	$(Q)$(TARGET_CC) $(MCU_$(1)) -c -DPACK_FILE='"$(TGT)/vectors/pack-$(call tkind,$(1)).bin"' \
	    $$< -o $$@
endef

# Which vector-runner images make test runs: the default variant on every core and opt, and the
# other variants on the two ends of the range, the Cortex-M0+ at -Os (ARMv6-M: no divide, no
# long multiply, the smallest flash) and the Cortex-M4F at -O2. The same C on the same core at the
# same opt differs only by the variant's options, which these cover on both instruction sets;
# make test-full (and make target-test) runs the other twelve images too. This halves the
# Cortex-M compiling and the QEMU time of make test (issue 8: under 5 minutes).
TARGET_QUICK_CFGS := m0plus-Os m4f-O2
target_quick = $(or $(filter $(TARGET_DEFAULT_VARIANT),$(3)),$(filter $(TARGET_QUICK_CFGS),$(1)-$(2)))

# Per core, opt and variant ($(4) = directory, $(5) = the shared objects' directory).
define target_build
$(4)/lib/%.o: lib/%.c $(LIB_HDRS)
	@mkdir -p $$(@D)
	$(Q)$(TARGET_CC) $(call TARGET_CFLAGS,$(1),$(2),$(3)) -fstack-usage -fcallgraph-info=su \
	    -Ilib -c $$< -o $$@

$(4)/libtg8a.a: $(call TARGET_OBJS,$(4)) target/check_lib.sh
	@rm -f $$@ $$@.tmp
	$(Q)$(TARGET_AR) rcs $$@.tmp $(call TARGET_OBJS,$(4))
	@bash target/check_lib.sh "$(TARGET_NM)" "$(TARGET_SIZE)" $$@.tmp \
	    "$$$$($(TARGET_CC) $(MCU_$(1)) -print-libgcc-file-name)"
	@mv $$@.tmp $$@

$(4)/obj/runner.o: target/runner/runner.c $(TARGET_HDRS)
	@mkdir -p $$(@D)
	$(Q)$(TARGET_CC) $(call TARGET_CFLAGS,$(1),$(2),$(3)) -fstack-usage -Ilib -Itarget \
	    -DRUNNER_BUF_SAMPLES=$(TARGET_RUNNER_BUF_$(call tkind,$(1))) -c $$< -o $$@

$(4)/runner.elf: $(4)/obj/runner.o $(5)/obj/io_fmt.o $(5)/obj/startup.o $(5)/obj/pack.o \
                 $(4)/libtg8a.a target/cm.ld
	$(Q)$(call TARGET_LINK,$(1)) $$(filter %.o %.a,$$^) -lgcc -o $$@

# cost.elf: the report's run (2^20 samples); cost-check.elf: make test's (the first 2^18 of
# them); cost-worst.elf: the worst-case sample alone.
$(4)/obj/cost.o: COST_DEFS := -DCOST_RAM_BYTES=$(TARGET_RAM_$(call tkind,$(1)))u
$(4)/obj/cost-check.o: COST_DEFS := -DCOST_SAMPLES='(1u << 18)' \
    -DCOST_RAM_BYTES=$(TARGET_RAM_$(call tkind,$(1)))u
$(4)/obj/cost-worst.o: COST_DEFS := -DCOST_WORST -DCOST_RAM_BYTES=$(TARGET_RAM_$(call tkind,$(1)))u
$(4)/obj/cost.o $(4)/obj/cost-check.o $(4)/obj/cost-worst.o: target/cost/cost.c $(TARGET_HDRS)
	@mkdir -p $$(@D)
	$(Q)$(TARGET_CC) $(call TARGET_CFLAGS,$(1),$(2),$(3)) $$(COST_DEFS) -Ilib -Itarget -c $$< -o $$@

$(4)/cost.elf $(4)/cost-check.elf $(4)/cost-worst.elf: $(4)/%.elf: $(4)/obj/%.o \
        $(5)/obj/io_fmt.o $(5)/obj/startup.o $(4)/libtg8a.a target/cm.ld
	$(Q)$(call TARGET_LINK,$(1)) $$(filter %.o %.a,$$^) -lgcc -o $$@

TARGET_LIBS_$(3)  += $(4)/libtg8a.a
ifneq ($(call target_quick,$(1),$(2),$(3)),)
TARGET_RUNNERS    += $(4)/runner.elf
TARGET_SUITES_RUN += "target:$(1)-$(2)-$(3)=bash $(abspath target/run_image.sh) \
    $(call tboard,$(1)) $(abspath $(4)/runner.elf) $(abspath $(TGT)/host-$(3)/runner)"
else
TARGET_FULL_RUNNERS    += $(4)/runner.elf
TARGET_FULL_SUITES_RUN += "target:$(1)-$(2)-$(3)=bash $(abspath target/run_image.sh) \
    $(call tboard,$(1)) $(abspath $(4)/runner.elf) $(abspath $(TGT)/host-$(3)/runner)"
endif
endef

# The statistics runner (runner/statsrun.c: runstats and noise vectors, a recorded stream through
# octave and noise, the self-test units, LMP) per core and opt, default options ($(3) = directory).
define target_stats
$(3)/obj/statsrun.o: target/runner/statsrun.c target/firmware/gyro_model.h $(TARGET_HDRS)
	@mkdir -p $$(@D)
	$(Q)$(TARGET_CC) $(call TARGET_CFLAGS,$(1),$(2),) -fstack-usage -Ilib -Itarget -Itarget/firmware \
	    -c $$< -o $$@

$(3)/obj/gyro_model.o: target/firmware/gyro_model.c target/firmware/gyro_model.h
	@mkdir -p $$(@D)
	$(Q)$(TARGET_CC) $(call TARGET_CFLAGS,$(1),$(2),) -Itarget/firmware -c $$< -o $$@

$(3)/obj/statspack.o: target/runner/pack.S $(TGT)/vectors/stats.bin
	@mkdir -p $$(@D)
	$(Q)$(TARGET_CC) $(MCU_$(1)) -c -DPACK_FILE='"$(TGT)/vectors/stats.bin"' $$< -o $$@

$(3)/statsrun.elf: $(3)/obj/statsrun.o $(3)/obj/gyro_model.o $(3)/obj/io_fmt.o $(3)/obj/startup.o \
                   $(3)/obj/statspack.o $(3)/libtg8a.a target/cm.ld
	$(Q)$(call TARGET_LINK,$(1)) $$(filter %.o %.a,$$^) -lgcc -o $$@

# The self-test cross-check image (target/xcheck/): a record file read by semihosting.
$(3)/obj/xcheck.o $(3)/obj/xcheck_target.o: $(3)/obj/%.o: target/xcheck/%.c target/xcheck/xcheck.h \
        $(TARGET_HDRS)
	@mkdir -p $$(@D)
	$(Q)$(TARGET_CC) $(call TARGET_CFLAGS,$(1),$(2),) -Ilib -Itarget -Itarget/xcheck -c $$< -o $$@

$(3)/xcheck.elf: $(3)/obj/xcheck.o $(3)/obj/xcheck_target.o $(3)/obj/io_fmt.o $(3)/obj/startup.o \
                 $(3)/libtg8a.a target/cm.ld
	$(Q)$(call TARGET_LINK,$(1)) $$(filter %.o %.a,$$^) -lgcc -o $$@

TARGET_STATS_RUNNERS += $(3)/statsrun.elf $(3)/xcheck.elf
TARGET_SUITES_RUN    += "target:stats-$(1)-$(2)=bash $(abspath target/run_image.sh) \
    $(call tboard,$(1)) $(abspath $(3)/statsrun.elf) $(abspath $(TGT)/host-stats/statsrun)"
endef

$(foreach c,$(TARGET_CORES),$(foreach o,$(TARGET_OPTS),\
    $(eval $(call target_stats,$(c),$(o),$(call tdir,$(c),$(o),$(TARGET_DEFAULT_VARIANT))))))

$(foreach c,$(TARGET_CORES),$(foreach o,$(TARGET_OPTS),\
    $(eval $(call target_common,$(c),$(o),$(call tdir,$(c),$(o),$(TARGET_DEFAULT_VARIANT))))\
    $(foreach v,$(TARGET_VARIANTS),$(eval $(call target_build,$(c),$(o),$(v),\
        $(call tdir,$(c),$(o),$(v)),$(call tdir,$(c),$(o),$(TARGET_DEFAULT_VARIANT)))))))

# The vector packs, once for all cores.
$(TGT)/vectors/pack-%.bin: $(TARGET_VECS) target/runner/vecpack.py
	@mkdir -p $(@D)
	$(Q)$(TARGET_PY) target/runner/vecpack.py --budget $(TARGET_PACK_BUDGET_$*) --out $@ $(TARGET_VECS)

# The statistics vectors, packed once for all cores (85 KB: fits the microbit's flash).
TARGET_STATS_VECS := $(sort $(wildcard tests/vectors/stats/*.stats))
$(TGT)/vectors/stats.bin: $(TARGET_STATS_VECS) target/runner/statspack.py
	@mkdir -p $(@D)
	$(Q)$(TARGET_PY) target/runner/statspack.py --out $@ $(TARGET_STATS_VECS)

# The host build of the library (lib/lib.mk: $(CFLAGS) and the freestanding flags, the archive the
# tool links): the host programs below link it instead of compiling lib/ again each.
TARGET_HOST_LIB   := $(BUILD)/host/libtg8a.a
target_host_lib    = $(if $(call TARGET_VFLAGS,$(1)),$(LIB_SRCS),$(TARGET_HOST_LIB))

# The statistics runner on the host: the reference of its bit comparison.
$(TGT)/host-stats/statsrun: target/runner/statsrun.c target/io_fmt.c target/io_host.c \
        target/runner/pack.S target/firmware/gyro_model.c target/firmware/gyro_model.h \
        $(TGT)/vectors/stats.bin $(TARGET_HOST_LIB) $(TARGET_HDRS)
	@mkdir -p $(@D)
	$(Q)$(CC) $(WARN) $(LIB_FREESTANDING) $(CFLAGS) -Ilib -Itarget -Itarget/firmware \
	    -c target/runner/statsrun.c -o $@-statsrun.o
	$(Q)$(CC) $(WARN) $(LIB_FREESTANDING) $(CFLAGS) -Itarget/firmware -c target/firmware/gyro_model.c \
	    -o $@-gyro.o
	$(Q)$(CC) $(WARN) $(LIB_FREESTANDING) $(CFLAGS) -Itarget -c target/io_fmt.c -o $@-io_fmt.o
	$(Q)$(CC) $(WARN) $(CFLAGS) -Itarget -c target/io_host.c -o $@-io_host.o
	$(Q)$(CC) -c -DPACK_FILE='"$(TGT)/vectors/stats.bin"' target/runner/pack.S -o $@-pack.o
	$(Q)$(CC) $(WARN) $(LIB_FREESTANDING) $(CFLAGS) -Ilib $@-statsrun.o $@-gyro.o $@-io_fmt.o \
	    $@-io_host.o $@-pack.o $(TARGET_HOST_LIB) -o $@
TARGET_HOST_RUNNERS += $(TGT)/host-stats/statsrun $(TGT)/host-stats/xcheck

# The self-test cross-check on the host (tests/test_target_selftest_xcheck.sh compares it).
$(TGT)/host-stats/xcheck: target/xcheck/xcheck.c target/xcheck/xcheck_host.c target/xcheck/xcheck.h \
        target/io_fmt.c target/io_host.c $(TARGET_HOST_LIB) $(TARGET_HDRS)
	@mkdir -p $(@D)
	$(Q)$(CC) $(WARN) $(LIB_FREESTANDING) $(CFLAGS) -Ilib -Itarget -c target/xcheck/xcheck.c \
	    -o $@-xcheck.o
	$(Q)$(CC) $(WARN) $(LIB_FREESTANDING) $(CFLAGS) -Itarget -c target/io_fmt.c -o $@-io_fmt.o
	$(Q)$(CC) $(WARN) $(CFLAGS) -Itarget -c target/io_host.c -o $@-io_host.o
	$(Q)$(CC) $(WARN) $(CFLAGS) -Itarget -Itarget/xcheck -c target/xcheck/xcheck_host.c -o $@-main.o
	$(Q)$(CC) $(WARN) $(LIB_FREESTANDING) $(CFLAGS) -Ilib $@-xcheck.o $@-io_fmt.o $@-io_host.o \
	    $@-main.o $(TARGET_HOST_LIB) -o $@
TARGET_SUITES_HOST  += "target:host-stats=$(abspath $(TGT)/host-stats/statsrun)"

# The same runner on the host against the host build of the library (lib/lib.mk's host flags):
# the reference of the bit comparison. The default variant links that build itself, the archive
# the tool links; the other variants compile the library with their options.
define target_host_runner
$(TGT)/host-$(1)/runner: target/runner/runner.c target/io_fmt.c target/io_host.c \
        target/runner/pack.S $(TGT)/vectors/pack-mps2.bin $(call target_host_lib,$(1)) $(TARGET_HDRS)
	@mkdir -p $$(@D)
	$(Q)$(CC) $(WARN) $(LIB_FREESTANDING) $(CFLAGS) $(call TARGET_VFLAGS,$(1)) -Ilib -Itarget \
	    -c target/runner/runner.c -o $$@-runner.o
	$(Q)$(CC) $(WARN) $(LIB_FREESTANDING) $(CFLAGS) -Itarget -c target/io_fmt.c -o $$@-io_fmt.o
	$(Q)$(CC) $(WARN) $(CFLAGS) -Itarget -c target/io_host.c -o $$@-io_host.o
	$(Q)$(CC) -c -DPACK_FILE='"$(TGT)/vectors/pack-mps2.bin"' target/runner/pack.S -o $$@-pack.o
	$(Q)$(CC) $(WARN) $(LIB_FREESTANDING) $(CFLAGS) $(call TARGET_VFLAGS,$(1)) -Ilib \
	    $$@-runner.o $$@-io_fmt.o $$@-io_host.o $$@-pack.o $(call target_host_lib,$(1)) -o $$@
TARGET_HOST_RUNNERS += $(TGT)/host-$(1)/runner
TARGET_SUITES_HOST  += "target:host-$(1)=$(abspath $(TGT)/host-$(1)/runner)"
endef
$(foreach v,$(TARGET_VARIANTS),$(eval $(call target_host_runner,$(v))))

# ------------------------------------------------------------------------------------ goals
target: $(TARGET_LIBS_$(TARGET_DEFAULT_VARIANT))
	@echo "make target: $(words $^) libraries, each referencing only libgcc helpers:"
	@for a in $^; do printf '  %-34s %6s bytes of code\n' "$$a" \
	    "$$($(TARGET_SIZE) -t $$a | awk 'END { print $$1 }')"; done

# The measured configurations (core x opt x P); report.py reads what to measure where from a
# configuration file written from the tables above.
TARGET_REPORT_DIRS := $(foreach c,$(TARGET_CORES),$(foreach o,$(TARGET_OPTS),\
    $(foreach p,$(TARGET_PHASES),$(call tdir,$(c),$(o),p$(p)))))
TARGET_CHECK_DEPS  := $(foreach d,$(TARGET_REPORT_DIRS),$(d)/libtg8a.a $(d)/cost-check.elf)
TARGET_REPORT_DEPS := $(foreach d,$(TARGET_REPORT_DIRS),$(d)/libtg8a.a $(d)/cost.elf \
    $(d)/cost-worst.elf)
TARGET_CFG := $(TGT)/report.cfg

define TARGET_NL


endef
define TARGET_CFG_TEXT
build $(TGT)
cc $(TARGET_CC)
nm $(TARGET_NM)
size $(TARGET_SIZE)
qemu $(TARGET_QEMU)
icount $(TARGET_ICOUNT)
cores $(TARGET_CORES)
opts $(TARGET_OPTS)
phases $(TARGET_PHASES)
lib_srcs $(LIB_SRCS)
$(foreach c,$(TARGET_CORES),flags.$(c) $(MCU_$(c))$(TARGET_NL)board.$(c) $(call tboard,$(c))$(TARGET_NL))
$(foreach c,$(TARGET_CORES),$(foreach o,$(TARGET_OPTS),$(foreach p,$(TARGET_PHASES),\
dir.$(c).$(o).$(p) $(call tdir,$(c),$(o),p$(p))$(TARGET_NL))))
endef

# Written on every run (it is cheap), so that a changed table or TARGET_CC=... is seen.
target-cfg:
	@: $(shell mkdir -p $(TGT))$(file >$(TARGET_CFG),$(TARGET_CFG_TEXT))

target-report-build-all: $(TARGET_REPORT_DEPS)
target-report-build: target-cfg
	@$(MAKE) --no-print-directory $(if $(findstring -j,$(MAKEFLAGS)),,-j$(TARGET_JOBS)) \
	    target-report-build-all

target-report: target-report-build
	@$(TARGET_PY) target/report.py measure --worst --cfg $(TARGET_CFG) \
	    --json $(BUILD)/target-report.json --txt $(BUILD)/target-report.txt
	@cat $(BUILD)/target-report.txt

target-report-update: target-report
	$(Q)cp $(BUILD)/target-report.json target/report.json
	$(Q)cp $(BUILD)/target-report.txt target/report.txt

# ------------------------------------------------------------------------------- firmware
# Included before the test-build rule below, whose prerequisites name the firmware's outputs and
# are expanded when make reads the rule.
include target/firmware/firmware.mk

# What make test needs from here (built in parallel even when make test itself is not), and the
# suites it runs (tests/tests.mk passes both on).
# The report regression (about a minute of QEMU on two CPUs) is a suite of make test-full, not of
# make test: TARGET_FULL_BUILD and TARGET_FULL_SUITES; make target-test runs both sets.
target-test-build-all: $(TARGET_RUNNERS) $(TARGET_HOST_RUNNERS) \
                       $(TARGET_STATS_RUNNERS) $(TARGET_FW_BUILD)
	@:
target-test-build: target-cfg
	@$(MAKE) --no-print-directory $(if $(findstring -j,$(MAKEFLAGS)),,-j$(TARGET_JOBS)) \
	    target-test-build-all
target-full-build-all: $(TARGET_CHECK_DEPS) $(TARGET_FULL_RUNNERS)
	@:
target-full-build: target-cfg
	@$(MAKE) --no-print-directory $(if $(findstring -j,$(MAKEFLAGS)),,-j$(TARGET_JOBS)) \
	    target-full-build-all
TARGET_TEST_BUILD  := target-test-build
TARGET_FULL_BUILD  := target-full-build
TARGET_TEST_SUITES  = $(TARGET_SUITES_HOST) $(TARGET_SUITES_RUN)
TARGET_FULL_SUITES  = $(TARGET_FULL_SUITES_RUN) \
    "target:report-regression=$(TARGET_PY) $(abspath target/report.py) check \
     --cfg $(abspath $(TARGET_CFG)) --json $(abspath $(BUILD))/target-report-check.json \
     --baseline $(abspath target/report.json)"

target-test: target-test-build target-full-build
	@bash tests/run.sh $(TARGET_TEST_SUITES) $(TARGET_FULL_SUITES)


# ------------------------------------------------------------------------------------ bench
# One bench binary per P: the library as lib/lib.mk builds it for the host (freestanding flags,
# -O2), the driver hosted.
define target_bench
$(BUILD)/bench/bench-p$(1): target/bench/bench.c $(LIB_SRCS) $(LIB_HDRS)
	@mkdir -p $$(@D)
	$(Q)$(CC) $(WARN) $(HOST_DEFS) -O2 -DTG8A_OCT_PHASES=$(1) -Ilib -c target/bench/bench.c \
	    -o $$@-main.o
	$(Q)$(CC) $(WARN) $(LIB_FREESTANDING) -O2 -DTG8A_OCT_PHASES=$(1) -Ilib $$@-main.o $(LIB_SRCS) \
	    -o $$@
TARGET_BENCH_BINS += $(BUILD)/bench/bench-p$(1)
endef
$(foreach p,$(TARGET_PHASES),$(eval $(call target_bench,$(p))))

# The host engine alone (target/bench/engine_bench.c), linked with the tool's objects.
ENGINE_BENCH := $(BUILD)/bench/engine-bench
$(ENGINE_BENCH): target/bench/engine_bench.c $(filter-out $(HOST_DIR)/obj/cli/main.o,$(HOST_OBJS)) $(BUILD)/host/libtg8a.a
	@mkdir -p $(@D)
	$(Q)$(CC) $(HOST_CFLAGS) $(CFLAGS) $< $(filter-out $(HOST_DIR)/obj/cli/main.o,$(HOST_OBJS)) \
	    $(BUILD)/host/libtg8a.a $(HOST_LIBS) -lpthread -o $@

bench: $(TARGET_BENCH_BINS) $(TG8A) $(ENGINE_BENCH)
	@$(TARGET_PY) target/bench/bench.py --build $(BUILD) --phases '$(TARGET_PHASES)' \
	    --json $(BUILD)/bench.json

# One 1e9-sample run of tg8a analyze (oadev, then all seven): peak RSS and time; never in CI
# (a 2 GB input and a 4 GB spool in build/bench).
bench-long: $(TG8A)
	@$(TARGET_PY) target/bench/bench.py --build $(BUILD) --long-only 1000000000 \
	    --json $(BUILD)/bench-long.json
