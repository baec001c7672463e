#!/usr/bin/env bash
# lib/tg8a_opts_template.h, the copy-me tg8a_opts_user.h of a firmware, against lib/tg8a_opts.h:
#   - every option tg8a_opts.h defines (an "#ifndef X / #define X default" pair) is listed in the
#     template, commented out as "/* #define X default */" with tg8a_opts.h's default, below a
#     one-line comment;
#   - the template lists no option that tg8a_opts.h does not have (a stale name would be silently
#     ignored by the library);
#   - the template copied as tg8a_opts_user.h and compiled with TG8A_OPTS_USER gives exactly the
#     defaults (the option values and the state sizes of a build without it), every lib/*.c
#     compiles with it under the project's warnings, and an option uncommented in the copy reaches
#     the library (the hook and the include guard work).
# Prints TAP. CC (default gcc) is the compiler; ROOT the source tree.
set -u
ROOT=${ROOT:-.}
CC=${CC:-gcc}
WARN="-std=c99 -Wall -Wextra -Wpedantic -Wconversion -Wdouble-promotion -Wshadow -Werror"
opts=$ROOT/lib/tg8a_opts.h
tmpl=$ROOT/lib/tg8a_opts_template.h
W=$(mktemp -d "${TMPDIR:-/tmp}/tg8a-opts.XXXXXX")
trap 'rm -rf "$W"' EXIT

n=0
ok() { n=$((n + 1)); echo "ok $n - $1"; }
failed=0
not_ok() {
    n=$((n + 1)) failed=$((failed + 1))
    echo "not ok $n - $1"
    shift
    for l in "$@"; do printf '%s\n' "$l" | sed 's/^/# /'; done
}

if [ ! -f "$tmpl" ]; then
    echo "1..1"
    not_ok "lib/tg8a_opts_template.h exists"
    exit 1
fi

# "NAME DEFAULT" for every option of tg8a_opts.h: a #define with a value right after
# "#ifndef NAME" (the include guard has none).
awk '/^#ifndef TG8A_/ { want = $2; next }
     want != "" && $1 == "#define" && $2 == want && NF >= 3 { print $2, $3 }
     { want = "" }' "$opts" >"$W/opts.txt"
# "NAME DEFAULT" for every commented-out option of the template.
sed -n 's|^/\* *#define \(TG8A_[A-Z0-9_]*\) \(.*[^ ]\) *\*/ *$|\1 \2|p' "$tmpl" >"$W/tmpl.txt"

n_opts=$(wc -l <"$W/opts.txt")
echo "1..$((n_opts + 6))"

if [ "$n_opts" -ge 1 ]; then
    ok "tg8a_opts.h defines $n_opts options"
else
    not_ok "tg8a_opts.h defines options" "no '#ifndef TG8A_X / #define TG8A_X value' pair found"
fi

while read -r name def; do
    got=$(awk -v n="$name" '$1 == n { print $2 }' "$W/tmpl.txt")
    # the line above the commented-out #define must be its one-line comment
    above=$(grep -B1 -E "^/\* *#define $name " "$tmpl" | head -n 1)
    if [ -z "$got" ]; then
        not_ok "template lists $name" "missing: add '/* #define $name $def */' with a comment"
    elif [ "$got" != "$def" ]; then
        not_ok "template lists $name with its default $def" "template says $got"
    elif ! printf '%s\n' "$above" | grep -qE '^/\* .*\*/$' ||
         printf '%s\n' "$above" | grep -qE '#define'; then
        not_ok "template comments $name on the line above it" "found: $above"
    else
        ok "template lists $name = $def with a comment"
    fi
done <"$W/opts.txt"

stale=$(awk 'NR == FNR { known[$1] = 1; next } !($1 in known) { print $1 }' "$W/opts.txt" "$W/tmpl.txt")
if [ -z "$stale" ]; then
    ok "template lists no option unknown to tg8a_opts.h"
else
    not_ok "template lists no option unknown to tg8a_opts.h" "unknown: $(echo $stale)"
fi

# A probe printing every option and the state sizes, built with and without the template.
mkdir -p "$W/user"
cp "$tmpl" "$W/user/tg8a_opts_user.h"
{
    echo '#include <stdio.h>'
    echo '#include "tg8a_noise.h"'
    echo '#include "tg8a_octave.h"'
    echo '#include "tg8a_runstats.h"'
    echo '#include "tg8a_selftest.h"'
    echo 'int main(void)'
    echo '{'
    while read -r name _; do
        echo "    printf(\"$name=%ld\\n\", (long)($name));"
    done <"$W/opts.txt"
    echo '    printf("oct=%zu rs=%zu st=%zu\n", sizeof(tg8a_oct_t), sizeof(tg8a_rs_t), sizeof(tg8a_selftest_t));'
    echo '    return 0;'
    echo '}'
} >"$W/probe.c"
build_probe() { # out extra-flags...
    local out=probe-$1
    shift
    "$CC" $WARN "$@" -I"$ROOT/lib" "$W/probe.c" -o "$W/$out" 2>"$W/$out.err" &&
        "$W/$out" >"$W/$out.txt" 2>>"$W/$out.err"
}
if ! build_probe plain; then
    not_ok "probe builds without the template" "$(head -n 5 "$W/probe-plain.err")"
elif ! build_probe user -DTG8A_OPTS_USER -I"$W/user"; then
    not_ok "template as tg8a_opts_user.h compiles with TG8A_OPTS_USER" "$(head -n 5 "$W/probe-user.err")"
elif ! cmp -s "$W/probe-plain.txt" "$W/probe-user.txt"; then
    not_ok "template as shipped keeps every default" "$(diff "$W/probe-plain.txt" "$W/probe-user.txt" | head -n 8)"
else
    ok "template as tg8a_opts_user.h compiles with TG8A_OPTS_USER and keeps every default"
fi

fails=""
for c in "$ROOT"/lib/*.c; do
    "$CC" $WARN -ffreestanding -fno-builtin -DTG8A_OPTS_USER -I"$W/user" -I"$ROOT/lib" -c "$c" \
        -o "$W/lib.o" 2>"$W/lib.err" || fails="$fails $(basename "$c")"
done
if [ -z "$fails" ]; then
    ok "every lib/*.c compiles with the template as tg8a_opts_user.h"
else
    not_ok "every lib/*.c compiles with the template as tg8a_opts_user.h" "fails:$fails" \
        "$(head -n 5 "$W/lib.err")"
fi

# Uncomment one option in the copy: the probe must see it (the user file really is read first).
sed -i 's|^/\* *#define TG8A_OCT_PHASES .*\*/ *$|#define TG8A_OCT_PHASES 16|' "$W/user/tg8a_opts_user.h"
if build_probe edited -DTG8A_OPTS_USER -I"$W/user" && grep -qx 'TG8A_OCT_PHASES=16' "$W/probe-edited.txt"; then
    ok "an option uncommented in the copy reaches the library (TG8A_OCT_PHASES 16)"
else
    not_ok "an option uncommented in the copy reaches the library" \
        "$(cat "$W/probe-edited.err" "$W/probe-edited.txt" 2>/dev/null | head -n 5)"
fi

# Without TG8A_OPTS_USER the copy is ignored (a stray file on the include path changes nothing).
if build_probe ignored -I"$W/user" && cmp -s "$W/probe-plain.txt" "$W/probe-ignored.txt"; then
    ok "without TG8A_OPTS_USER a tg8a_opts_user.h on the include path is not read"
else
    not_ok "without TG8A_OPTS_USER a tg8a_opts_user.h on the include path is not read" \
        "$(diff "$W/probe-plain.txt" "$W/probe-ignored.txt" 2>/dev/null | head -n 5)"
fi
[ "$failed" -eq 0 ]
