# tests/: CMocka suites, shell end-to-end checks and the vector regeneration check.
#
# Conventions (new files are picked up without editing this fragment):
#   tests/test_lib_*.c   a library suite; built once per library variant below (TG8A_VARIANT names it)
#   tests/test_host_*.c  a host suite; linked with the host objects (all but main.o) and the library
#   tests/test_*.sh      a shell suite; prints TAP; gets TG8A (the tool), TESTS (this folder),
#                        BUILD_DIR and PYTHON in its environment
#   tests/support/*.c    helpers linked into every C suite, with host/sim/rng.c (the one random
#                        generator of the project: the support's simulated records use it)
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

# Library variants: the default options, the non-overlapped build, many phases, the optional
# branches (Haar on, Hadamard off), and the size-first builds (TG8A_OPT_SMALL: 2, what -Os
# selects, and 1, which keeps the running statistics' partial sums) at the default options, so
# that the host tests every per-sample path.
TEST_VARIANTS   := p4 p1 p16 haar small small1
VARIANT_p4      := -DTG8A_VARIANT=\"p4\"
VARIANT_p1      := -DTG8A_VARIANT=\"p1\" -DTG8A_OCT_PHASES=1
VARIANT_p16     := -DTG8A_VARIANT=\"p16\" -DTG8A_OCT_PHASES=16
VARIANT_haar    := -DTG8A_VARIANT=\"haar\" -DTG8A_OCT_PHASES=2 -DTG8A_OCT_HAAR=1 -DTG8A_OCT_HADAMARD=0
VARIANT_small   := -DTG8A_VARIANT=\"small\" -DTG8A_OPT_SMALL=2
VARIANT_small1  := -DTG8A_VARIANT=\"small1\" -DTG8A_OPT_SMALL=1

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

# $(1) = san or vg, the flags of that build. TEST_DEBUG: -g1 (line tables) is what a sanitizer or
# valgrind report needs for file:line in its stack, and compiles about 25 % faster than -g (the
# variables and types, which only a debugger reads); make TEST_DEBUG=-g for a gdb session.
TEST_DEBUG    ?= -g1
TEST_MODE_san := -O1 $(TEST_DEBUG) $(SANITIZE)
TEST_MODE_vg  := -O1 $(TEST_DEBUG)

# Objects are compiled once per build mode (san, vg) and library variant, then every suite links
# them: the lib and support sources for each variant, the host sources (default options) once.
TEST_COMMON_SRCS := $(LIB_SRCS) $(TEST_SUPPORT)
# The host's generator, plain C99 on lib only: the lib suites link it beside the support; the host
# suites have it among the host objects already.
TEST_RNG_SRCS    := host/sim/rng.c
test_objs = $(patsubst %.c,$(TEST_DIR)/$(1)/$(2)/%.o,$(3))

define variant_objects
$(TEST_DIR)/$(1)/$(2)/%.o: %.c
	@mkdir -p $$(@D)
	$(Q)$(CC) $(WARN) $(DEPFLAGS) $(HOST_DEFS) $(TEST_MODE_$(1)) $(VARIANT_$(2)) -Ilib -Ihost -Itests/support $(CMOCKA_CFLAGS) -c $$< -o $$@
endef

define host_objects
$(TEST_DIR)/$(1)/host/%.o: %.c
	@mkdir -p $$(@D)
	$(Q)$(CC) $(HOST_CFLAGS) $(DEPFLAGS) $(TEST_MODE_$(1)) -Itests/support $(CMOCKA_CFLAGS) -c $$< -o $$@
endef

define lib_suite
$(TEST_DIR)/$(1)/$(2)_$(3): $(call test_objs,$(1),$(3),tests/$(2).c $(TEST_COMMON_SRCS) $(TEST_RNG_SRCS)) $(call suite_ldflags_file,$(2))
	$(Q)$(CC) $(TEST_MODE_$(1)) $(call test_objs,$(1),$(3),tests/$(2).c $(TEST_COMMON_SRCS) $(TEST_RNG_SRCS)) \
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

# Valgrind in make test: the library suites in the default variant (p4), but the seven-term noise
# suite (about 40 s under valgrind). Everything else under valgrind (the host suites, the other
# three library variants, the seven-term suite) runs in make test-full, which CI runs too: the
# same tests run in make test with AddressSanitizer and UndefinedBehaviorSanitizer, which catch
# what valgrind does but uninitialised reads, and those are most at stake in the MCU library,
# whose p4 suites keep their valgrind run here. Together these runs took about 150 CPU-seconds and
# their build 90 objects: what took make test from a clean tree past 5 minutes (issue 8).
TEST_VG_QUICK  := $(filter-out %/test_lib_noise7_p4,\
                  $(filter $(TEST_DIR)/vg/test_lib_%_p4,$(TEST_BINS_vg)))
TEST_VG_FULL   := $(filter-out $(TEST_VG_QUICK),$(TEST_BINS_vg))

# The noise-fit suites (five- and seven-term) of the p1, p16, haar and small variants run in make
# test-full: they are make test's slowest library suites (6-10 CPU-seconds each under the
# sanitizers, 47 together) and the fit code they run is the same in every variant (lib/tg8a_noise
# has no variant option): only the cascade that makes their curves differs, and each variant's
# cascade keeps its own suites (octave, vectors, numeric, published) in make test.
TEST_SAN_FULL  := $(foreach v,p1 p16 haar small,$(TEST_DIR)/san/test_lib_noise_$(v) $(TEST_DIR)/san/test_lib_noise7_$(v))
TEST_SAN_QUICK := $(filter-out $(TEST_SAN_FULL),$(TEST_BINS_san))

.PHONY: test-build test-build-full test-full test-extra memcheck
# Parallel build of the test binaries (and parallel suite runs in tests/run.sh).
TEST_JOBS ?= $(shell nproc 2>/dev/null || echo 2)
# (the empty recipes keep make from saying "Nothing to be done" when all is built)
test-build: $(TEST_SAN_QUICK) $(filter-out $(TEST_VG_FULL),$(TEST_BINS_vg)) $(TG8A_SAN) $(TG8A) \
    $(FUZZ_TEST_BUILD)
	@:
# What make test-full and make test-extra build beside test-build.
test-build-full: $(TEST_VG_FULL) $(TEST_SAN_FULL)
	@:

VALGRIND := valgrind -q --error-exitcode=99 --leak-check=full --errors-for-leak-kinds=definite

# What make test-full adds to make test (make test stays under 5 minutes on two CPUs): suites that
# check what rarely changes and take long. The two regeneration suites rebuild the committed
# vectors with NumPy/SciPy and compare them (about 45 s and 20 s: only ref/ and tests/vectors/
# change their result); valgrind over the library suites of three variants and the noise fits of
# those variants under the sanitizers (above);
# test_install.sh fresh installs twice from a copy of the working tree built from nothing;
# test_cli_db.sh:batch50 puts the issue's 50-unit batch through SQLite and PostgreSQL (about a
# minute; make test runs 20 units); the target fragment adds its report regression and the
# vector runner on the other core/opt/variant images (TARGET_FULL_SUITES).
TEST_SH_FULL   := tests/test_ref_vectors.sh tests/test_vectors_regen.sh
TEST_SUITES_FULL = $(foreach s,$(TEST_SH_FULL),"$(notdir $(s))=bash $(s)") \
    $(foreach b,$(TEST_VG_FULL),"valgrind:$(notdir $(b))=$(VALGRIND) $(b)") \
    $(foreach b,$(TEST_SAN_FULL),"$(notdir $(b))=$(b)") \
    "test_install.sh:fresh=bash $(abspath tests/test_install.sh) fresh" \
    "test_cli_db.sh:batch50=TG8A_DB_BATCH=50 bash $(abspath tests/test_cli_db.sh)" \
    $(FUZZ_FULL_SUITES) $(TARGET_FULL_SUITES)

# make test's suites. tests/run.sh starts them longest first by the times of the last run
# ($(TEST_DIR)/times); on a first run, in this order, which puts the long shell suites first.
TEST_SUITES = $(foreach s,$(filter-out $(TEST_SH_FULL),$(TEST_SH)),"$(notdir $(s))=bash $(s)") \
    $(foreach b,$(TEST_SAN_QUICK),"$(notdir $(b))=$(b)") \
    $(foreach b,$(filter-out $(TEST_VG_FULL),$(TEST_BINS_vg)),"valgrind:$(notdir $(b))=$(VALGRIND) $(b)") \
    $(FUZZ_TEST_SUITES) $(TARGET_TEST_SUITES)

TEST_RUN = $(TEST_ENV) TEST_JOBS=$(TEST_JOBS) TEST_TIMES=$(abspath $(TEST_DIR))/times bash tests/run.sh

# `make test`: installs missing Debian packages (or says how), builds, and runs every suite but
# those of make test-full: sanitizer builds, the same C suites under valgrind, the shell suites, and
# the target suites when the target fragment provides them. One line per suite as it finishes,
# then "N passed, N failed".
test: deps
	@$(MAKE) --no-print-directory -j$(TEST_JOBS) test-build $(TARGET_TEST_BUILD)
	@$(TEST_RUN) $(TEST_SUITES)

# `make test-full`: make test's suites and the slow ones above, in one run and one summary.
test-full: deps
	@$(MAKE) --no-print-directory -j$(TEST_JOBS) test-build test-build-full $(TARGET_TEST_BUILD) \
	    $(TARGET_FULL_BUILD)
	@$(TEST_RUN) $(TEST_SUITES) $(TEST_SUITES_FULL)

# `make test-extra`: only what make test-full adds (CI runs make test, then this).
test-extra: deps
	@$(MAKE) --no-print-directory -j$(TEST_JOBS) test-build test-build-full $(TARGET_TEST_BUILD) \
	    $(TARGET_FULL_BUILD)
	@$(TEST_RUN) $(TEST_SUITES_FULL)

memcheck: $(TEST_BINS_vg)
	@bash tests/run.sh $(foreach b,$(TEST_BINS_vg),"valgrind:$(notdir $(b))=$(VALGRIND) $(b)")

# `make check S="test_cli_analyze.sh test_host_sim test_lib_noise_p4"`: builds only what the named
# suites need and runs them (sanitizer builds; shell suites by file name, C suites by binary name,
# a library suite with its variant). For working on one part without the whole of make test.
CHECK_SH   = $(filter $(addprefix tests/,$(S)),$(TEST_SH))
CHECK_BINS = $(filter $(addprefix %/,$(S)),$(TEST_BINS_san))
.PHONY: check check-build
# (the target fragment is read after this one: its build goal is named in the recipe, which make
# expands when it runs)
check-build: $(CHECK_BINS) $(if $(CHECK_SH),$(TG8A_SAN) $(TG8A))
	$(if $(filter tests/test_target_%,$(CHECK_SH)),@$(MAKE) --no-print-directory $(TARGET_TEST_BUILD),@:)
check:
	@test -n "$(CHECK_SH)$(CHECK_BINS)" || { echo "make check: no suite named in S=\"$(S)\"" >&2; exit 2; }
	@$(MAKE) --no-print-directory -j$(TEST_JOBS) check-build S="$(S)"
	@$(TEST_RUN) $(foreach s,$(CHECK_SH),"$(notdir $(s))=bash $(s)") $(foreach b,$(CHECK_BINS),"$(notdir $(b))=$(b)")
