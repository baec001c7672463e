# tests/: CMocka suites, shell end-to-end checks and the vector regeneration check.
#
# Conventions (new files are picked up without editing this fragment):
#   tests/test_lib_*.c   a library suite; built once per library variant below (TG8A_VARIANT names it)
#   tests/test_host_*.c  a host suite; linked with the host objects (all but main.o) and the library
#   tests/test_*.sh      a shell suite; prints TAP; gets TG8A (the tool), TESTS (this folder),
#                        BUILD_DIR and PYTHON in its environment
#   tests/support/*.c    helpers linked into every C suite
#   tests/<suite>.ldflags  optional: flags appended to the link line of that one C suite only
#                        (e.g. -Wl,--wrap=sp_open for link-time mocks); '#' starts a comment
#   tests/fuzz/fuzz_*.c  a libFuzzer target (tests/fuzz/fuzz.mk); make test runs all of them as
#                        one suite, fuzz-smoke (seeds plus a short bounded run, one TAP line each)
# Every suite reports TAP (CMocka via CMOCKA_MESSAGE_OUTPUT=TAP); tests/run.sh sums them up and
# ends with the line "N passed, N failed".

CMOCKA_CFLAGS := $(shell pkg-config --cflags cmocka 2>/dev/null)
CMOCKA_LIBS   := $(shell pkg-config --libs cmocka 2>/dev/null || echo -lcmocka)
SANITIZE      := -fsanitize=address,undefined -fno-sanitize-recover=all -fno-omit-frame-pointer
TEST_DIR      := $(BUILD)/tests

# Library variants: the default options, the non-overlapped build, many phases, and the optional
# branches (Haar on, Hadamard off).
TEST_VARIANTS   := p4 p1 p16 haar
VARIANT_p4      := -DTG8A_VARIANT=\"p4\"
VARIANT_p1      := -DTG8A_VARIANT=\"p1\" -DTG8A_OCT_PHASES=1
VARIANT_p16     := -DTG8A_VARIANT=\"p16\" -DTG8A_OCT_PHASES=16
VARIANT_haar    := -DTG8A_VARIANT=\"haar\" -DTG8A_OCT_PHASES=2 -DTG8A_OCT_HAAR=1 -DTG8A_OCT_HADAMARD=0

TEST_LIB_SRCS   := $(sort $(wildcard tests/test_lib_*.c))
TEST_HOST_SRCS  := $(sort $(wildcard tests/test_host_*.c))
TEST_SH         := $(sort $(wildcard tests/test_*.sh))
TEST_SUPPORT    := $(sort $(wildcard tests/support/*.c))
TEST_HDRS       := $(sort $(wildcard tests/support/*.h))
HOST_LIB_SRCS   := $(filter-out host/cli/main.c,$(HOST_SRCS))

# Extra link flags of one suite (tests/$(1).ldflags, comments stripped), and the file itself as a
# prerequisite so that editing it relinks the suite.
suite_ldflags_file = $(wildcard tests/$(1).ldflags)
suite_ldflags      = $(if $(call suite_ldflags_file,$(1)),$(shell sed -e 's/#.*//' $(call suite_ldflags_file,$(1))))

# $(1) = san or vg, the flags of that build
TEST_MODE_san := -O1 -g $(SANITIZE)
TEST_MODE_vg  := -O1 -g

# Objects are compiled once per build mode (san, vg) and library variant, then every suite links
# them: the lib and support sources for each variant, the host sources (default options) once.
TEST_COMMON_SRCS := $(LIB_SRCS) $(TEST_SUPPORT)
test_objs = $(patsubst %.c,$(TEST_DIR)/$(1)/$(2)/%.o,$(3))

define variant_objects
$(TEST_DIR)/$(1)/$(2)/%.o: %.c
	@mkdir -p $$(@D)
	$(Q)$(CC) $(WARN) $(DEPFLAGS) $(HOST_DEFS) $(TEST_MODE_$(1)) $(VARIANT_$(2)) -Ilib -Itests/support $(CMOCKA_CFLAGS) -c $$< -o $$@
endef

define host_objects
$(TEST_DIR)/$(1)/host/%.o: %.c
	@mkdir -p $$(@D)
	$(Q)$(CC) $(HOST_CFLAGS) $(DEPFLAGS) $(TEST_MODE_$(1)) -Itests/support $(CMOCKA_CFLAGS) -c $$< -o $$@
endef

define lib_suite
$(TEST_DIR)/$(1)/$(2)_$(3): $(call test_objs,$(1),$(3),tests/$(2).c $(TEST_COMMON_SRCS)) $(call suite_ldflags_file,$(2))
	$(Q)$(CC) $(TEST_MODE_$(1)) $(call test_objs,$(1),$(3),tests/$(2).c $(TEST_COMMON_SRCS)) \
	    $(CMOCKA_LIBS) -lm $(call suite_ldflags,$(2)) -o $$@
TEST_BINS_$(1) += $(TEST_DIR)/$(1)/$(2)_$(3)
endef

define host_suite
$(TEST_DIR)/$(1)/$(2): $(call test_objs,$(1),host,tests/$(2).c $(HOST_LIB_SRCS)) $(call test_objs,$(1),p4,$(TEST_COMMON_SRCS)) $(call suite_ldflags_file,$(2))
	$(Q)$(CC) $(TEST_MODE_$(1)) $(call test_objs,$(1),host,tests/$(2).c $(HOST_LIB_SRCS)) \
	    $(call test_objs,$(1),p4,$(TEST_COMMON_SRCS)) $(CMOCKA_LIBS) $(HOST_LIBS) \
	    $(call suite_ldflags,$(2)) -o $$@
TEST_BINS_$(1) += $(TEST_DIR)/$(1)/$(2)
endef

TEST_BINS_san :=
TEST_BINS_vg  :=
$(foreach m,san vg,$(foreach v,$(TEST_VARIANTS),$(eval $(call variant_objects,$(m),$(v)))))
$(foreach m,san vg,$(eval $(call host_objects,$(m))))
$(foreach m,san vg,$(foreach s,$(TEST_LIB_SRCS:tests/%.c=%),$(foreach v,$(TEST_VARIANTS),$(eval $(call lib_suite,$(m),$(s),$(v))))))
$(foreach m,san vg,$(foreach s,$(TEST_HOST_SRCS:tests/%.c=%),$(eval $(call host_suite,$(m),$(s)))))

# The tool itself, built with the sanitizers for the shell suites.
TG8A_SAN := $(TEST_DIR)/san/tg8a
$(TG8A_SAN): $(call test_objs,san,host,$(HOST_SRCS)) $(call test_objs,san,p4,$(LIB_SRCS))
	$(Q)$(CC) $(TEST_MODE_san) $^ $(HOST_LIBS) -o $@

# Header dependencies of every test object (written by -MMD beside each object).
-include $(shell find $(TEST_DIR) -name '*.d' 2>/dev/null)

TEST_ENV := TG8A=$(abspath $(TG8A_SAN)) TESTS=$(abspath tests) BUILD_DIR=$(abspath $(BUILD)) \
            PYTHON=$(PYTHON) ROOT=$(abspath .)

# The fuzz targets (tests/fuzz/fuzz.mk): make test builds them and runs their smoke suite.
include tests/fuzz/fuzz.mk

.PHONY: test-build test-run memcheck
# Parallel build of the test binaries (and parallel suite runs in tests/run.sh).
TEST_JOBS ?= $(shell nproc 2>/dev/null || echo 2)
test-build: $(TEST_BINS_san) $(TEST_BINS_vg) $(TG8A_SAN) $(TG8A) $(FUZZ_TEST_BUILD)

# `make test`: installs missing Debian packages (or says how), builds, and runs every suite:
# sanitizer builds, the same C suites under valgrind, the shell suites, the fuzzers' smoke run,
# and the target suites when the target fragment provides them.
test: deps
	@$(MAKE) --no-print-directory -j$(TEST_JOBS) test-build $(TARGET_TEST_BUILD)
	@$(TEST_ENV) bash tests/run.sh \
	    $(foreach b,$(TEST_BINS_san),"$(notdir $(b))=$(b)") \
	    $(foreach b,$(TEST_BINS_vg),"valgrind:$(notdir $(b))=valgrind -q --error-exitcode=99 --leak-check=full --errors-for-leak-kinds=definite $(b)") \
	    $(foreach s,$(TEST_SH),"$(notdir $(s))=bash $(s)") \
	    $(FUZZ_TEST_SUITES) $(TARGET_TEST_SUITES)

memcheck: $(TEST_BINS_vg)
	@bash tests/run.sh $(foreach b,$(TEST_BINS_vg),"valgrind:$(notdir $(b))=valgrind -q --error-exitcode=99 --leak-check=full --errors-for-leak-kinds=definite $(b)")
