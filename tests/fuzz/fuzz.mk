# tests/fuzz/: libFuzzer targets (clang, AddressSanitizer + UndefinedBehaviorSanitizer).
#
#   make fuzz        builds every fuzzer and runs each for FUZZ_SECONDS (default 20) from its seed
#                    corpus; new inputs go to build/fuzz/corpus/<name>/ (never into the tree),
#                    crashes to build/fuzz/artifacts/<name>/
#   make fuzz-smoke  what make test runs: each fuzzer on its seeds, then FUZZ_SMOKE_SECONDS
#                    (default 0: the seeds alone) of fuzzing; one TAP line per fuzzer (make
#                    test-full adds a run of FUZZ_FULL_SECONDS, default 10, per fuzzer)
#   make fuzz-seeds  regenerates the checked-in seed corpora tests/fuzz/corpus/<name>/ with
#                    tests/fuzz/mkseeds.c (the library's own encoders)
#
# Each tests/fuzz/fuzz_<name>.c is one fuzzer build/fuzz/fuzz_<name>, linked with the library
# sources, instrumented. A fuzzer that needs host code lists its host sources in one line (they
# are compiled with the host's flags, instrumented the same way), e.g.
#   FUZZ_HOST_fuzz_stream := host/stream.c host/util.c
# and its seeds go to tests/fuzz/corpus/fuzz_stream/.

FUZZ_CC            ?= $(shell command -v clang-14 2>/dev/null || command -v clang 2>/dev/null || echo clang-14)
FUZZ_SECONDS       ?= 20
FUZZ_SMOKE_SECONDS ?= 0
# make test-full's longer run of each fuzzer (seconds)
FUZZ_FULL_SECONDS  ?= 10
FUZZ_DIR           := $(BUILD)/fuzz
FUZZ_SAN           := -fsanitize=address,undefined -fno-sanitize-recover=all -fno-omit-frame-pointer
# (-g1: line tables for the sanitizer's stack, as in tests/tests.mk's TEST_DEBUG)
FUZZ_CFLAGS        := $(or $(TEST_DEBUG),-g1) -O1 $(FUZZ_SAN)
FUZZ_SRCS          := $(sort $(wildcard tests/fuzz/fuzz_*.c))
FUZZ_NAMES         := $(FUZZ_SRCS:tests/fuzz/%.c=%)
FUZZ_BINS          := $(FUZZ_NAMES:%=$(FUZZ_DIR)/%)
FUZZ_HDRS          := tests/fuzz/fuzz.h

# The record/ fuzzers (fuzz_record_*.c): their host sources, and the descriptor helper they share.
FUZZ_RECORD_HOST := host/base/util.c host/record/samples.c host/record/sniff.c host/record/channels.c \
                    host/record/pushdec.c host/record/logfile.c host/record/stream.c \
                    host/record/source.c host/record/textcols.c
FUZZ_HOST_fuzz_record_pushdec := $(FUZZ_RECORD_HOST)
FUZZ_HOST_fuzz_record_logfile := $(FUZZ_RECORD_HOST)
FUZZ_HOST_fuzz_record_stream  := $(FUZZ_RECORD_HOST)
FUZZ_HOST_fuzz_record_source  := $(FUZZ_RECORD_HOST)
FUZZ_HDRS += tests/fuzz/fuzz_record.h

# Objects of one fuzzer: the library and its own host sources.
fuzz_objs = $(patsubst %.c,$(FUZZ_DIR)/obj/%.o,$(LIB_SRCS) $(FUZZ_HOST_$(1)))

# Instrumented for coverage (fuzzer-no-link): libFuzzer's main links into the fuzzer alone.
$(FUZZ_DIR)/obj/lib/%.o: lib/%.c $(LIB_HDRS)
	@mkdir -p $(@D)
	$(Q)$(FUZZ_CC) $(WARN) $(FUZZ_CFLAGS) -fsanitize=fuzzer-no-link -Ilib -c $< -o $@

$(FUZZ_DIR)/obj/host/%.o: host/%.c $(HOST_HDRS) $(LIB_HDRS)
	@mkdir -p $(@D)
	$(Q)$(FUZZ_CC) $(HOST_CFLAGS) $(FUZZ_CFLAGS) -fsanitize=fuzzer-no-link -c $< -o $@

define fuzz_target
$(FUZZ_DIR)/$(1): tests/fuzz/$(1).c $(FUZZ_HDRS) $(LIB_HDRS) $(call fuzz_objs,$(1))
	@mkdir -p $$(@D)
	$(Q)$(FUZZ_CC) $(WARN) $(HOST_DEFS) $(FUZZ_CFLAGS) -fsanitize=fuzzer -Ilib -Ihost -Itests/fuzz \
	    $$< $(call fuzz_objs,$(1)) $(if $(FUZZ_HOST_$(1)),$(HOST_LIBS),-lm) -o $$@
endef
$(foreach f,$(FUZZ_NAMES),$(eval $(call fuzz_target,$(f))))

# The seed generator: an ordinary (uninstrumented) host program on the library.
$(FUZZ_DIR)/mkseeds: tests/fuzz/mkseeds.c $(LIB_SRCS) $(LIB_HDRS)
	@mkdir -p $(@D)
	$(Q)$(CC) $(WARN) $(HOST_DEFS) -O1 -g -Ilib tests/fuzz/mkseeds.c $(LIB_SRCS) -lm -o $@

FUZZ_RUN = bash $(abspath tests/fuzz/run.sh)
FUZZ_RUN_ARGS = $(abspath $(FUZZ_DIR)) $(abspath tests/fuzz/corpus) $(FUZZ_NAMES)

.PHONY: fuzz fuzz-smoke fuzz-build fuzz-seeds
fuzz-build: $(FUZZ_BINS)

fuzz: fuzz-build
	@$(FUZZ_RUN) long $(FUZZ_SECONDS) $(FUZZ_RUN_ARGS)

fuzz-smoke: fuzz-build
	@$(FUZZ_RUN) smoke $(FUZZ_SMOKE_SECONDS) $(FUZZ_RUN_ARGS)

# Only the corpora mkseeds writes are replaced: the record/ fuzzers' seeds are hand-made files.
FUZZ_MKSEEDS_NAMES := fuzz_lmp fuzz_readout fuzz_selftest
fuzz-seeds: $(FUZZ_DIR)/mkseeds
	rm -rf $(addprefix tests/fuzz/corpus/,$(FUZZ_MKSEEDS_NAMES))
	mkdir -p tests/fuzz/corpus
	$(FUZZ_DIR)/mkseeds tests/fuzz/corpus

# What make test adds (tests/tests.mk): the fuzzers in its build, the smoke run as one suite.
FUZZ_TEST_BUILD  := $(FUZZ_BINS)
FUZZ_TEST_SUITES  = "fuzz-smoke=$(FUZZ_RUN) smoke $(FUZZ_SMOKE_SECONDS) $(FUZZ_RUN_ARGS)"
# What make test-full adds: each fuzzer for FUZZ_FULL_SECONDS (new inputs under build/fuzz/corpus).
FUZZ_FULL_SUITES  = "fuzz-long=$(FUZZ_RUN) long $(FUZZ_FULL_SECONDS) $(FUZZ_RUN_ARGS)"
