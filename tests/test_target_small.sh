#!/usr/bin/env bash
# The size-first build (TG8A_OPT_SMALL, lib/tg8a_opts.h): what -Os selects, and that it computes
# the same bits as the fast build. Checks that every Cortex-M library built with -Os leaves the
# fast paths out and every -O2 one keeps them (symbols of the objects: the vector and statistics
# images under QEMU, whose bits target/run_image.sh compares with the host's fast build, are then
# the small build), and that the host's vector runner built with TG8A_OPT_SMALL=2 (what -Os selects) prints the very
# read-outs of the default host build (target/bitcmp.py: every double as its 64-bit pattern).
# Prints TAP.
set -u
BUILD_DIR=${BUILD_DIR:-build}
ROOT=${ROOT:-.}
PY=${PYTHON:-python3}
NM=${TARGET_NM:-arm-none-eabi-nm}
T=$BUILD_DIR/target
W=$(mktemp -d "${TMPDIR:-/tmp}/tg8a-small.XXXXXX")
trap 'rm -rf "$W"' EXIT

n=0
ok() { n=$((n + 1)); echo "ok $n - $1"; }
not_ok() { n=$((n + 1)); echo "not ok $n - $1"; shift; for l in "$@"; do echo "# $l"; done; }

echo "1..7"

# One function of each module that only the fast build has: the octave cascade's fast interval
# (fast_arm) and the running statistics' undo of a refused careful add (main_undo; size-first the
# careful add works on a copy).
FAST='^(fast_arm|main_undo)$'
for core in m0plus m3 m4f; do
    for opt in Os O2; do
        a=$T/$core-$opt/libtg8a.a
        if [ ! -f "$a" ]; then
            not_ok "$core -$opt: fast paths" "no $a (make target-test-build)"
            continue
        fi
        got=$("$NM" "$a" 2>/dev/null | awk '{ print $NF }' | grep -E "$FAST" | sort -u | tr '\n' ' ')
        if [ "$opt" = Os ] && [ -z "$got" ]; then
            ok "$core -Os: the size-first build, neither fast_arm nor main_undo in the library"
        elif [ "$opt" = O2 ] && [ "$got" = "fast_arm main_undo " ]; then
            ok "$core -O2: the fast build, fast_arm and main_undo in the library"
        else
            not_ok "$core -$opt: fast-build functions in the library: '${got}'"
        fi
    done
done

small=$T/host-small/runner fast=$T/host-p4/runner
if [ ! -x "$small" ] || [ ! -x "$fast" ]; then
    not_ok "host vector runners, small and fast builds" "missing $small or $fast"
    exit 0
fi
"$small" >"$W/small.log" 2>"$W/small.err"
rc=$?
"$PY" "$ROOT/target/bitcmp.py" "$W/small.log" "$fast" >"$W/cmp.tap"
cmp_rc=$?
same=$(grep -c '^ok ' "$W/cmp.tap")
if [ "$rc" -eq 0 ] && [ "$cmp_rc" -eq 0 ] && [ "$same" -gt 0 ]; then
    ok "host runner, TG8A_OPT_SMALL=2 vs the default build: $same vectors, every read-out bit-identical"
else
    not_ok "host runner, TG8A_OPT_SMALL=2 vs the default build (runner exit $rc)" \
        "$(grep -v '^ok ' "$W/cmp.tap" | head -12)" "$(head -5 "$W/small.err")"
fi
