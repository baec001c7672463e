#!/usr/bin/env bash
# Runs the libFuzzer targets and prints TAP, one line per fuzzer (tests/run.sh sums it up).
# Usage: run.sh smoke|long SECONDS FUZZ_DIR CORPUS_ROOT NAME...
#   smoke: each fuzzer first executes its seeds (CORPUS_ROOT/NAME/) once, then fuzzes for SECONDS
#          (make test: 0, the seeds alone); long: fuzzes for SECONDS (make fuzz, make test-full).
# Inputs the fuzzer finds go to FUZZ_DIR/corpus/NAME/ (the checked-in seeds stay as they are), a
# crash to FUZZ_DIR/artifacts/NAME/; a failing fuzzer's report shows the invariant or sanitizer
# message, the saved input and how to replay it.
set -u
mode=$1 secs=$2 fdir=$3 croot=$4
shift 4
case "$mode" in
    smoke | long) ;;
    *) echo "run.sh: mode must be smoke or long, not '$mode'" >&2; exit 2 ;;
esac
echo "1..$#"
n=0 failed=0
for name in "$@"; do
    n=$((n + 1))
    bin=$fdir/$name seeds=$croot/$name work=$fdir/corpus/$name art=$fdir/artifacts/$name
    log=$fdir/$name.$mode.log  # per mode: make test-full runs smoke and long at once
    mkdir -p "$work" "$art"
    if [ ! -x "$bin" ]; then
        echo "not ok $n - $name # not built: $bin"
        failed=$((failed + 1))
        continue
    fi
    if [ ! -d "$seeds" ] || [ -z "$(ls -A "$seeds" 2>/dev/null)" ]; then
        echo "not ok $n - $name # no seed corpus in $seeds"
        failed=$((failed + 1))
        continue
    fi
    nseeds=$(find "$seeds" -type f | wc -l)
    common=(-artifact_prefix="$art/" -timeout=20 -rss_limit_mb=2048 -print_final_stats=1)
    rc=0 bad_seeds=()
    : >"$log"
    if [ "$mode" = smoke ]; then
        # every seed once, all in one process (a sanitizer build takes about 0.2 s to start);
        # libFuzzer stops at the first failing input, so after a failure each seed runs on its own
        # and the report names every seed that fails
        if ! "$bin" "${common[@]}" "$seeds"/* >>"$log" 2>&1; then
            rc=1
            for s in "$seeds"/*; do
                "$bin" "${common[@]}" "$s" >>"$log" 2>&1 || bad_seeds+=("$s")
            done
        fi
    fi
    # SECONDS 0: the seeds alone (libFuzzer would read -max_total_time=0 as no limit)
    if [ "$rc" -eq 0 ] && [ "$secs" -gt 0 ]; then
        "$bin" "${common[@]}" -max_total_time="$secs" "$work" "$seeds" >>"$log" 2>&1 || rc=$?
    fi
    execs=$(sed -n 's/^stat::number_of_executed_units: *//p' "$log" | tail -n 1)
    if [ "$rc" -eq 0 ]; then
        if [ "$secs" -gt 0 ]; then
            echo "ok $n - $name ($nseeds seeds, ${secs} s, ${execs:-?} runs)"
        else
            echo "ok $n - $name ($nseeds seeds)"
        fi
    else
        failed=$((failed + 1))
        echo "not ok $n - $name (exit $rc)"
        for s in "${bad_seeds[@]}"; do echo "# failing seed: $s"; done
        grep -E 'invariant failed|ERROR: |runtime error|Test unit written' "$log" |
            head -n 12 | sed 's/^/# /'
        unit=$(sed -n 's/.*Test unit written to \(.*\)$/\1/p' "$log" | tail -n 1)
        [ -z "$unit" ] && [ "${#bad_seeds[@]}" -gt 0 ] && unit=${bad_seeds[0]}
        [ -n "$unit" ] && echo "# replay: $bin $unit"
        echo "# full log: $log"
    fi
done
[ "$failed" -eq 0 ]
