#!/usr/bin/env bash
# Runs test suites and sums their results.
# Usage: run.sh "name=command" ...  Each command prints TAP on stdout ("1..N", "ok N - ...",
# "not ok N - ...", "# SKIP" directives); its stderr is kept and shown when the suite fails.
# A suite that exits non-zero without reporting a failing test (a crash, a sanitizer or valgrind
# error) counts one failure, and tests it announced in its plan but never reported count as failed.
# Up to TEST_JOBS suites (default: the number of CPUs) run at once; each prints its line as it
# finishes. The last line is always "N passed, N failed".
#
# TEST_TIMES (optional) names a file of "seconds name" lines: the suites' durations of earlier
# runs. The suites start longest first (suites without a recorded time first of all, in the order
# given), so that a long suite does not start last and leave the other CPUs idle at the end; the
# file is updated with this run's times.
set -u
export CMOCKA_MESSAGE_OUTPUT=TAP
logdir=$(mktemp -d "${TMPDIR:-/tmp}/tg8a-tests.XXXXXX")
trap 'rm -rf "$logdir"' EXIT
jobs_max=${TEST_JOBS:-$(nproc 2>/dev/null || echo 2)}
times_file=${TEST_TIMES:-}
names=() cmds=()
for spec in "$@"; do
    names+=("${spec%%=*}")
    cmds+=("${spec#*=}")
done
n=${#names[@]}

# The start order: indices by recorded duration, longest first; unknown suites keep their place
# ahead of the known ones (a stable sort on a key of -1 for "unknown").
order=()
if [ -n "$times_file" ] && [ -s "$times_file" ]; then
    while read -r i; do order+=("$i"); done < <(
        for ((i = 0; i < n; i++)); do printf '%d\t%s\n' "$i" "${names[$i]}"; done |
            awk -F'\t' -v tf="$times_file" '
                BEGIN { while ((getline l < tf) > 0) { split(l, a, " "); t = a[1]; sub(/^[^ ]+ /, "", l); known[l] = t } }
                { key = ($2 in known) ? known[$2] : 1e9; printf "%s\t%d\n", key, $1 }' |
            sort -t "$(printf '\t')" -k1,1gr -s | cut -f2)
else
    for ((i = 0; i < n; i++)); do order+=("$i"); done
fi

run_one() {
    local i=$1 start
    start=$(date +%s.%N)
    bash -c "${cmds[$i]}" >"$logdir/$i.out" 2>"$logdir/$i.err" </dev/null
    local rc=$?
    awk -v a="$start" -v b="$(date +%s.%N)" 'BEGIN { printf "%.1f\n", b - a }' >"$logdir/$i.time"
    echo "$rc" >"$logdir/$i.rc.tmp" && mv "$logdir/$i.rc.tmp" "$logdir/$i.rc"
}

total_pass=0 total_fail=0 total_skip=0
report() {
    local i=$1 name=${names[$1]} out="$logdir/$1.out" err="$logdir/$1.err"
    local rc secs plan pass fail skip missing
    rc=$(cat "$logdir/$i.rc") secs=$(cat "$logdir/$i.time")
    read -r plan pass fail skip < <(awk '
        /^1\.\.[0-9]+/ { sub(/^1\.\./, ""); plan += $0 + 0; next }
        /^(not )?ok( |$)/ {
            if ($0 ~ /# *(SKIP|skip)/) skip++
            else if ($0 ~ /^not ok/) fail++
            else pass++
        }
        END { printf "%d %d %d %d\n", plan, pass, fail, skip }' "$out")
    missing=$((plan - pass - fail - skip))
    [ "$missing" -gt 0 ] && fail=$((fail + missing))
    if [ "$rc" -ne 0 ] && [ "$fail" -eq 0 ]; then
        fail=1
    fi
    total_pass=$((total_pass + pass)) total_fail=$((total_fail + fail)) total_skip=$((total_skip + skip))
    if [ "$fail" -eq 0 ]; then
        printf 'PASS %-44s %4d passed%s (%ss)\n' "$name" "$pass" \
            "$([ "$skip" -gt 0 ] && echo ", $skip skipped")" "$secs"
        # a skip must say why: show the reasons
        grep -E '# *(SKIP|skip)' "$out" | sed 's/^/     /'
    else
        printf 'FAIL %-44s %4d passed, %d failed (exit %d%s)\n' "$name" "$pass" "$fail" "$rc" \
            "$([ "$missing" -gt 0 ] && echo ", $missing never reported")"
        grep -E '^not ok' "$out" | sed 's/^/     /'
        tail -n 40 "$err" | sed 's/^/   | /'
        grep -E '^#' "$out" | tail -n 20 | sed 's/^/   | /'
    fi
}

declare -A reported=()
flush() { # report every suite that has finished and is not reported yet, as it finishes
    local i
    for i in "${order[@]}"; do
        if [ -z "${reported[$i]+x}" ] && [ -f "$logdir/$i.rc" ]; then
            report "$i"
            reported[$i]=1
        fi
    done
}
for i in "${order[@]}"; do
    while [ "$(jobs -rp | wc -l)" -ge "$jobs_max" ]; do
        wait -n
        flush
    done
    run_one "$i" &
done
while [ "$(jobs -rp | wc -l)" -gt 0 ]; do
    wait -n
    flush
done
wait
flush

if [ -n "$times_file" ]; then
    # this run's times replace the recorded ones of the same suites; the others are kept
    mkdir -p "$(dirname "$times_file")"
    {
        for ((i = 0; i < n; i++)); do printf '%s %s\n' "$(cat "$logdir/$i.time")" "${names[$i]}"; done
        [ -f "$times_file" ] && cat "$times_file"
    } | awk '{ t = $1; sub(/^[^ ]+ /, ""); if (!($0 in seen)) { seen[$0] = 1; print t, $0 } }' \
        >"$times_file.tmp" && mv "$times_file.tmp" "$times_file"
fi
[ "$total_skip" -gt 0 ] && echo "($total_skip skipped)"
echo "$total_pass passed, $total_fail failed"
[ "$total_fail" -eq 0 ]
