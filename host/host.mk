# host/: the tg8a tool. Links the host build of the library and libserialport (LGPL-3, dynamically).
#
# host/ is in layers, one folder each (docs/DESIGN.md section 2): a file includes only headers of
# its own folder, of a lower layer or of lib/, always by folder ("record/stream.h").
# host/check_layers.sh enforces it (a suite of make test); HOST_LAYERS is its table.

HOST_LAYERS := base io record sim stats analyze selftest db report cli
HOST_SRCS := $(sort $(wildcard $(foreach l,$(HOST_LAYERS),host/$(l)/*.c)))
HOST_HDRS := $(sort $(wildcard $(foreach l,$(HOST_LAYERS),host/$(l)/*.h)))
HOST_DIR  := $(BUILD)/host
HOST_OBJS := $(patsubst host/%.c,$(HOST_DIR)/obj/%.o,$(HOST_SRCS))
TG8A      := $(HOST_DIR)/tg8a

SERIAL_CFLAGS := $(shell pkg-config --cflags libserialport 2>/dev/null)
SERIAL_LIBS   := $(shell pkg-config --libs libserialport 2>/dev/null || echo -lserialport)
# The production database (host/db/): SQLite embedded, PostgreSQL through libpq (both dynamic).
DB_CFLAGS     := $(shell pkg-config --cflags sqlite3 libpq 2>/dev/null)
DB_LIBS       := $(shell pkg-config --libs sqlite3 libpq 2>/dev/null || echo -lsqlite3 -lpq)
# POSIX 2008 for getline, mkstemp, pread, openpty's neighbours; the code stays C99 otherwise.
HOST_DEFS     := -D_POSIX_C_SOURCE=200809L -D_DEFAULT_SOURCE
HOST_CFLAGS   := $(WARN) $(HOST_DEFS) -Ilib -Ihost $(SERIAL_CFLAGS) $(DB_CFLAGS)
HOST_LIBS     := $(SERIAL_LIBS) $(DB_LIBS) -lutil -lm

host: $(TG8A)

# Header dependencies per object (-MMD -MP): editing one header rebuilds only its includers.
$(HOST_DIR)/obj/%.o: host/%.c
	@mkdir -p $(@D)
	$(Q)$(CC) $(HOST_CFLAGS) $(DEPFLAGS) $(CFLAGS) $(CPPFLAGS) -c $< -o $@

$(TG8A): $(HOST_OBJS) $(BUILD)/host/libtg8a.a
	$(Q)$(CC) $(CFLAGS) $(LDFLAGS) $(HOST_OBJS) $(BUILD)/host/libtg8a.a $(HOST_LIBS) -o $@

# The engine's exact squares are plain loops the compiler vectorises (stats/engine.c, "exact
# squares, vectorised"): GCC's -O2 cost model leaves them scalar, -O3 does not. Generic x86-64
# code: the binary runs on any x86-64.
$(HOST_DIR)/obj/stats/engine.o: CFLAGS += -O3
# The same for the noise identification's integer sums (stats/noiseid.c, "rate records").
$(HOST_DIR)/obj/stats/noiseid.o: CFLAGS += -O3

-include $(HOST_OBJS:.o=.d)

# `make demo`: the Debian packages the demo needs (installed as root, else the apt-get line),
# the build, then host/demo.sh (sim on a pty -> log -> analyze --noise -> truth comparison).
demo:
	@bash $(DEPS) demo
	@$(MAKE) --no-print-directory all
	@TG8A=$(abspath $(TG8A)) ROOT=$(abspath .) DEMO_OUT=$(abspath $(BUILD)/demo) bash host/demo.sh
