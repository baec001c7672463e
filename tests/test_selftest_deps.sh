#!/usr/bin/env bash
# The self-test pipeline does not depend on analyze (docs/DESIGN.md section 2.3): neither the
# selftest layer nor what `tg8a selftest` is made of (cli/cmd_selftest.c, report/report_selftest.c)
# reaches a header of host/analyze/, directly or through another header. The layer check sees
# direct includes only; this asks the preprocessor for the whole closure (TAP).
set -u
root=${ROOT:-.}
cd "$root" || exit 2
CC=${CC:-cc}
files="host/cli/cmd_selftest.c host/report/report_selftest.c $(ls host/selftest/*.c)"
echo "1..$(echo $files | wc -w)"
n=0
for f in $files; do
    n=$((n + 1))
    deps=$("$CC" -MM -D_POSIX_C_SOURCE=200809L -D_DEFAULT_SOURCE -Ilib -Ihost "$f" 2>&1)
    if [ $? -ne 0 ]; then
        echo "not ok $n - $f: the preprocessor failed"
        printf '%s\n' "$deps" | sed 's/^/# /'
    elif bad=$(printf '%s\n' "$deps" | tr ' \\' '\n\n' | grep 'host/analyze/'); then
        echo "not ok $n - $f reaches analyze: $(echo $bad)"
    else
        echo "ok $n - $f reaches nothing of host/analyze/"
    fi
done
