# tg8a: gyro noise statistics for the sensor MCU and the host.
# One entry point: make, make test, make test-full, make demo, make lib, make ref, make install
# (see README.md). make test is quiet and prints one line per suite; V=1 shows the commands.
# Each directory contributes a fragment (lib/lib.mk, host/host.mk, tests/tests.mk, ref/ref.mk).

.DEFAULT_GOAL := all
.SUFFIXES:
.DELETE_ON_ERROR:

PREFIX     ?= /usr/local
DESTDIR    ?=
BUILD      ?= build
CROSS_COMPILE ?=
# make's built-in default CC is "cc"; a cross build takes the prefixed gcc unless CC is given.
ifeq ($(origin CC),default)
CC := $(CROSS_COMPILE)gcc
endif
AR         ?= $(CROSS_COMPILE)ar
ifeq ($(origin AR),default)
AR := $(CROSS_COMPILE)ar
endif
CFLAGS     ?= -O2 -g
CPPFLAGS   ?=
LDFLAGS    ?=

# The warning set every C file of the project compiles with.
WARN := -std=c99 -Wall -Wextra -Wpedantic -Wconversion -Wdouble-promotion -Wshadow -Werror

# A Python that can import numpy (python3 on PATH may be one without Debian's packages).
PYTHON ?= $(shell for p in python3 /usr/bin/python3; do $$p -c 'import numpy' >/dev/null 2>&1 && { command -v $$p; break; }; done)

DEPS := .ci/deps.sh

# Quiet by default: make V=1 shows the commands.
ifeq ($(V),1)
Q :=
else
Q := @
endif
# Per-object header dependencies (object.d beside object.o).
DEPFLAGS := -MMD -MP

.PHONY: all lib test test-full test-extra demo ref install clean deps bench memcheck
all: lib host

include lib/lib.mk
include host/host.mk
include ref/ref.mk
include tests/tests.mk
-include target/target.mk

# make install: headers, the static library (host build), a pkg-config file and the tool.
# PREFIX and DESTDIR as usual: make install PREFIX=/usr DESTDIR=/tmp/stage. After the fragments,
# so that the tool's path is defined; the .pc file is written by the recipe itself, so it always
# carries this install's PREFIX.
INCLUDEDIR ?= $(PREFIX)/include
LIBDIR     ?= $(PREFIX)/lib
BINDIR     ?= $(PREFIX)/bin
PKGCONFIGDIR ?= $(LIBDIR)/pkgconfig

install: $(BUILD)/host/libtg8a.a $(TG8A)
	install -d $(DESTDIR)$(INCLUDEDIR)/tg8a $(DESTDIR)$(LIBDIR) $(DESTDIR)$(BINDIR) $(DESTDIR)$(PKGCONFIGDIR)
	install -m 644 $(LIB_HDRS) $(DESTDIR)$(INCLUDEDIR)/tg8a/
	install -m 644 $(BUILD)/host/libtg8a.a $(DESTDIR)$(LIBDIR)/
	printf '%s\n' 'prefix=$(PREFIX)' 'includedir=$(INCLUDEDIR)' 'libdir=$(LIBDIR)' '' \
	    'Name: tg8a' 'Description: fixed-memory gyro noise statistics (octave Allan/Hadamard, bias, noise terms, self-test)' \
	    'Version: 1.0.0' 'Cflags: -I$${includedir}/tg8a' 'Libs: -L$${libdir} -ltg8a' \
	    >$(DESTDIR)$(PKGCONFIGDIR)/tg8a.pc
	install -m 755 $(TG8A) $(DESTDIR)$(BINDIR)/

deps:
	@bash $(DEPS) test

clean:
	rm -rf $(BUILD)
