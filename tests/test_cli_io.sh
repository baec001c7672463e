#!/usr/bin/env bash
# End to end: tg8a sim -> pty -> tg8a log -> log file -> tg8a dump, compared bit for bit with the
# simulator's --truth; faults, unplug, signals, write failures, and the commands' interfaces.
# Prints TAP. Uses short runs in sample time (--fast) so the wall clock stays small.
set -u
TG8A=${TG8A:-build/host/tg8a}
W=$(mktemp -d "${TMPDIR:-/tmp}/tg8a-cli-io.XXXXXX")
MNT=""
SIM_PID=""
cleanup() {
    [ -n "$SIM_PID" ] && kill "$SIM_PID" 2>/dev/null
    [ -n "$MNT" ] && umount "$MNT" 2>/dev/null
    rm -rf "$W"
}
trap cleanup EXIT

n=0
fails=0
ok() { n=$((n + 1)); echo "ok $n - $1"; }
not_ok() { n=$((n + 1)); fails=$((fails + 1)); echo "not ok $n - $1"; shift; for l in "$@"; do echo "# $l"; done; }
skip() { n=$((n + 1)); echo "ok $n - $1 # SKIP $2"; }
check() { # name, then a command; ok if it succeeds
    local name=$1
    shift
    if "$@"; then ok "$name"; else not_ok "$name" "failed: $*"; fi
}
field() { # key, file: the value of key=N in the logger's summary line
    grep -o "$1=[0-9]*" "$2" | tail -n 1 | cut -d= -f2
}

# Starts the simulator on a fresh pty (extra arguments passed on); sets SIM_PID and DEV.
start_sim() {
    rm -f "$W/sim.out"
    timeout --foreground 60 "$TG8A" sim --pty --wait 20 "$@" >"$W/sim.out" 2>"$W/sim.err" &
    SIM_PID=$!
    for _ in $(seq 400); do
        [ -s "$W/sim.out" ] && break
        sleep 0.05
    done
    DEV=$(head -n 1 "$W/sim.out")
}
wait_sim() {
    wait "$SIM_PID"
    local rc=$?
    SIM_PID=""
    return $rc
}

echo "1..36"

# --- interfaces -----------------------------------------------------------------------------
for c in sim log dump; do
    out=$("$TG8A" "$c" --help 2>&1)
    rc=$?
    if [ $rc -eq 0 ] && echo "$out" | grep -q "^usage: tg8a $c"; then ok "$c --help"; else not_ok "$c --help" "rc=$rc"; fi
done
out=$("$TG8A" log --list 2>&1)
rc=$?
if [ $rc -eq 0 ]; then ok "log --list runs without a serial port (${out%%$'\n'*})"; else not_ok "log --list" "rc=$rc: $out"; fi
"$TG8A" sim --bogus >/dev/null 2>"$W/e"
rc=$?
if [ $rc -eq 2 ]; then ok "a bad option exits 2"; else not_ok "a bad option exits 2" "rc=$rc"; fi

# --- the simulator on its own ---------------------------------------------------------------
"$TG8A" sim -q --fast -t 2 --seed 7 -o "$W/a.lmp" --truth "$W/a.csv" &&
    "$TG8A" sim -q --fast -t 2 --seed 7 -o "$W/b.lmp" &&
    "$TG8A" sim -q --fast -t 2 --seed 8 -o "$W/c.lmp"
if cmp -s "$W/a.lmp" "$W/b.lmp" && ! cmp -s "$W/a.lmp" "$W/c.lmp" && [ "$(stat -c %s "$W/a.lmp")" -eq 104000 ]; then
    ok "sim is reproducible with --seed (2000 frames of 52 bytes)"
else
    not_ok "sim is reproducible with --seed"
fi
"$TG8A" dump -q "$W/a.lmp" >"$W/a.dump" 2>"$W/e"
check "dump of a raw capture equals the truth" cmp -s "$W/a.dump" "$W/a.csv"
"$TG8A" dump -q - <"$W/a.lmp" >"$W/a.dump2" 2>"$W/e"
check "dump of stdin (-) equals the truth" cmp -s "$W/a.dump2" "$W/a.csv"
"$TG8A" sim -q --fast -t 1 -f text -o "$W/t.txt" --truth "$W/t.csv" &&
    "$TG8A" dump -q "$W/t.txt" >"$W/t.dump"
check "dump of simulator text equals the truth" cmp -s "$W/t.dump" "$W/t.csv"
# a rate beyond the 24-bit range saturates: every sample flagged, by the sensor status
"$TG8A" sim -q --fast -n 50 --set input_rate=600 -o "$W/s.lmp" --truth "$W/s.csv" &&
    "$TG8A" dump -q "$W/s.lmp" >"$W/s.dump"
if cmp -s "$W/s.dump" "$W/s.csv" && [ "$(awk -F, 'NR > 1 && $4 == 1' "$W/s.dump" | wc -l)" -eq 50 ]; then
    ok "saturated samples are flagged invalid (flags 1)"
else
    not_ok "saturated samples are flagged invalid"
fi

# --- simulator -> pty -> logger -> dump -----------------------------------------------------
for fmt in lmp lmp-cal text; do
    rm -f "$W/$fmt.log"
    start_sim --fast -t 2 -f "$fmt" --truth "$W/$fmt.truth"
    timeout --foreground 60 "$TG8A" log -q --port "$DEV" --out "$W/$fmt.log" --format "$fmt" --duration 2 2>"$W/$fmt.err"
    rc=$?
    wait_sim
    "$TG8A" dump "$W/$fmt.log" >"$W/$fmt.dump" 2>"$W/$fmt.derr"
    if [ $rc -eq 0 ] && cmp -s "$W/$fmt.dump" "$W/$fmt.truth" && [ ! -s "$W/$fmt.derr" ] &&
        grep -q "via the fd backend\|samples=2000" "$W/$fmt.err" && [ "$(field crc_errors "$W/$fmt.err")" = 0 ]; then
        ok "sim --pty -> log -> dump equals the truth bit for bit ($fmt)"
    else
        not_ok "sim --pty -> log -> dump equals the truth ($fmt)" "rc=$rc" "$(cat "$W/$fmt.err" "$W/$fmt.derr")"
    fi
done

# corruption and drops: the logger counts them and the log holds exactly the rest
start_sim --fast -t 3 --corrupt-every 11 --drop-every 7 --truth "$W/f.truth"
timeout --foreground 60 "$TG8A" log -q --port "$DEV" --out "$W/f.log" --duration 3 2>"$W/f.err"
rc=$?
wait_sim
"$TG8A" dump -q "$W/f.log" >"$W/f.dump"
awk -F, 'NR == 1 || (($1 + 1) % 7 != 0 && ($1 + 1) % 11 != 0)' "$W/f.truth" >"$W/f.want"
lost_want=$(awk 'BEGIN { for (k = 0; k < 3000; k++) if ((k + 1) % 7 == 0 || (k + 1) % 11 == 0) n++; print n }')
crc_min=$(awk 'BEGIN { for (k = 0; k < 3000; k++) if ((k + 1) % 11 == 0 && (k + 1) % 7 != 0) n++; print n }')
check "faults: the log equals the truth minus exactly the lost samples" cmp -s "$W/f.dump" "$W/f.want"
lost=$(field lost "$W/f.err")
crc=$(field crc_errors "$W/f.err")
# one CRC error per corrupted frame, not one per resync candidate (each 0xFF byte of a damaged
# frame is one: that used to count about 7 per frame); no two corrupted frames are adjacent here
if [ $rc -eq 0 ] && [ "$lost" = "$lost_want" ] && [ "$crc" = "$crc_min" ]; then
    ok "faults: the logger counts $lost lost samples and $crc CRC errors (one per corrupted frame)"
else
    not_ok "faults: logger counters" "rc=$rc lost=$lost (want $lost_want) crc=$crc (want $crc_min)"
fi
gaps=$("$TG8A" dump --gaps -q "$W/f.log" | grep -c '^# gap .* counter$')
runs=$(awk 'BEGIN { p = 0; for (k = 0; k < 3000; k++) { l = ((k + 1) % 7 == 0 || (k + 1) % 11 == 0); if (l && !p) n++; p = l } print n }')
if [ "$gaps" = "$runs" ]; then ok "faults: one gap marker per run of lost samples ($gaps)"; else not_ok "faults: gap markers" "$gaps, want $runs"; fi

# unplug: the pty goes away and comes back behind a link; the log gets a reconnect gap
start_sim --fast -t 2 --link "$W/tty.link" --unplug-at 700 --unplug-lost 100 --truth "$W/u.truth"
timeout --foreground 60 "$TG8A" log --status 0 --port "$W/tty.link" --out "$W/u.log" --duration 2 2>"$W/u.err"
rc=$?
wait_sim
"$TG8A" dump -q --gaps "$W/u.log" >"$W/u.dump"
awk -F, 'NR == 1 || $1 < 700 || $1 >= 800' "$W/u.truth" >"$W/u.want"
if [ $rc -eq 0 ] && grep -qx '# gap 700 100 reconnect' "$W/u.dump" &&
    grep -v '^#' "$W/u.dump" | cmp -s - "$W/u.want" && [ "$(field reconnects "$W/u.err")" = 1 ] &&
    grep -q "port lost" "$W/u.err"; then
    ok "unplug: reopened with back-off, a reconnect gap of the 100 lost samples, the rest exact"
else
    not_ok "unplug and reconnect" "rc=$rc" "$(cat "$W/u.err")" "$(grep '^#' "$W/u.dump")"
fi

# reconnect to another unit: the first sim ends (its pty closes), another one appears behind the
# same link with another device address; the logger must stop there, keeping the first unit's data
reconnect_other() { # name, extra arguments of the second simulator, expected message
    rm -f "$W/r.log" "$W/r.link"
    timeout --foreground 60 "$TG8A" sim --pty --wait 20 --link "$W/r.link" -t 1 --truth "$W/r.truth" \
        >"$W/ra.out" 2>"$W/ra.err" &
    local sa=$!
    for _ in $(seq 400); do [ -L "$W/r.link" ] && break; sleep 0.05; done
    timeout --foreground 60 "$TG8A" log --status 0 --port "$W/r.link" --out "$W/r.log" 2>"$W/r.err" &
    local lp=$!
    wait "$sa"
    timeout --foreground 60 "$TG8A" sim --pty --wait 20 --link "$W/r.link" -t 20 $2 >"$W/rb.out" 2>"$W/rb.err" &
    SIM_PID=$!
    wait "$lp"
    local rc=$?
    kill "$SIM_PID" 2>/dev/null
    wait_sim
    "$TG8A" dump "$W/r.log" >"$W/r.dump" 2>"$W/r.derr"
    if [ $rc -eq 2 ] && grep -q "$3" "$W/r.err" && grep -q "logged before are kept" "$W/r.err" &&
        cmp -s "$W/r.dump" "$W/r.truth" && [ ! -s "$W/r.derr" ]; then
        ok "$1"
    else
        not_ok "$1" "rc=$rc" "$(cat "$W/r.err" "$W/r.derr")" "$(wc -l <"$W/r.dump") lines"
    fi
}
reconnect_other "reconnect: another address behind the same link stops the log (exit 2), the first unit's 1000 samples intact" \
    "--address 2" "address 0x02, the unit logged had 0x01"
reconnect_other "reconnect: a sample counter that starts again stops the log (exit 2), the first unit's samples intact" \
    "--seed 9" "sample counter of .* jumped by"

# SIGTERM in the middle of a real-time run: exit 0, a clean, readable log
start_sim -t 4 --truth "$W/k.truth"
timeout --foreground 60 "$TG8A" log -q --port "$DEV" --out "$W/k.log" 2>"$W/k.err" &
lp=$!
sleep 1.2
kill -TERM "$lp"
wait "$lp"
rc=$?
kill -TERM "$SIM_PID" 2>/dev/null
wait_sim
"$TG8A" dump "$W/k.log" >"$W/k.dump" 2>"$W/k.derr"
lines=$(wc -l <"$W/k.dump")
if [ $rc -eq 0 ] && [ "$lines" -gt 100 ] && [ ! -s "$W/k.derr" ] &&
    head -n "$lines" "$W/k.truth" | cmp -s - "$W/k.dump" && grep -q "stopped by a signal" "$W/k.err"; then
    ok "SIGTERM: exit 0, the log closes cleanly and holds the first $((lines - 1)) samples exactly"
else
    not_ok "SIGTERM mid-run" "rc=$rc lines=$lines" "$(cat "$W/k.err" "$W/k.derr")"
fi

# plain status lines when stderr is not a terminal
start_sim -t 1.2 --truth "$W/st.truth"
timeout --foreground 60 "$TG8A" log --status 0.25 --port "$DEV" --out "$W/st.log" --duration 1.2 2>"$W/st.err"
rc=$?
wait_sim
lines=$(grep -c '^tg8a log: [0-9]* samples (.*/s) | lost 0 | crc errors 0 | bias .* deg/s | T .* degC | adev(0.128 s) .* deg/s | .* s$' "$W/st.err")
if [ $rc -eq 0 ] && [ "$lines" -ge 3 ] && ! grep -q $'\r' "$W/st.err"; then
    ok "status: $lines plain lines (samples, rate, errors, bias, temperature, adev) on a non-terminal"
else
    not_ok "status lines" "rc=$rc lines=$lines" "$(cat "$W/st.err")"
fi

# --- the logger on files; write failures ----------------------------------------------------
"$TG8A" sim -q --fast -t 20 -o "$W/big.lmp" --truth "$W/big.truth"
timeout --foreground 60 "$TG8A" log -q --port "$W/big.lmp" --out "$W/d.log" --duration 1.5 2>"$W/d.err"
rc=$?
"$TG8A" dump -q "$W/d.log" >"$W/d.dump"
if [ $rc -eq 0 ] && [ "$(wc -l <"$W/d.dump")" -eq 1501 ] && head -n 1501 "$W/big.truth" | cmp -s - "$W/d.dump"; then
    ok "--duration counts sample time: 1.5 s at 1000 Hz is exactly 1500 samples"
else
    not_ok "--duration in sample time" "rc=$rc $(wc -l <"$W/d.dump")"
fi
echo precious >"$W/exists.log"
"$TG8A" log -q --port "$W/a.lmp" --out "$W/exists.log" 2>"$W/e"
rc=$?
if [ $rc -eq 2 ] && grep -q "exists" "$W/e" && [ "$(cat "$W/exists.log")" = precious ]; then
    ok "an existing log is not overwritten without --force (exit 2)"
else
    not_ok "existing log refused" "rc=$rc $(cat "$W/e")"
fi
"$TG8A" log -q --port "$W/a.lmp" --out "$W/no/such/dir/x.log" 2>"$W/e"
rc=$?
if [ $rc -eq 2 ] && grep -q "^tg8a log: cannot create .*No such file" "$W/e"; then
    ok "an unwritable --out gives exit 2 and says why"
else
    not_ok "unwritable --out" "rc=$rc $(cat "$W/e")"
fi
"$TG8A" log -q --port "$W/a.lmp" --out /dev/full 2>"$W/e"
rc=$?
if [ $rc -eq 2 ] && grep -q "No space left on device" "$W/e"; then
    ok "/dev/full (ENOSPC) gives exit 2 and says why"
else
    not_ok "/dev/full" "rc=$rc $(cat "$W/e")"
fi
# a file size limit (as a full disk) at the start: no log without its header is left behind;
# stderr goes through a pipe, which the limit does not apply to
rm -f "$W/fsz.log"
out=$( (ulimit -f 0; "$TG8A" log -q --port "$W/a.lmp" --out "$W/fsz.log" 2>&1; echo "rc=$?") )
if echo "$out" | grep -q "^rc=2$" && echo "$out" | grep -q "cannot write .*fsz.log: File too large" &&
    [ ! -e "$W/fsz.log" ]; then
    ok "a log whose header cannot be written (ulimit -f 0): exit 2, says why, removes the empty file"
else
    not_ok "header write failure at the start" "$out" "$(ls -l "$W/fsz.log" 2>&1)"
fi
# a character device that is not a tty: refused at once (it used to be read for ever)
rm -f "$W/zero.log"
timeout --foreground 20 "$TG8A" log -q --port /dev/zero --out "$W/zero.log" 2>"$W/e"
rc=$?
if [ $rc -eq 2 ] && grep -q "/dev/zero is a character device but not a terminal" "$W/e" && [ ! -e "$W/zero.log" ]; then
    ok "log --port /dev/zero is refused (exit 2, not a terminal or serial port)"
else
    not_ok "log --port /dev/zero" "rc=$rc" "$(cat "$W/e")"
fi
# a stream of bytes without any frame: the logger stops with a message
head -c 400000 /dev/urandom >"$W/garbage.bin"
rm -f "$W/garbage.log"
timeout --foreground 20 "$TG8A" log -q --port "$W/garbage.bin" --out "$W/garbage.log" 2>"$W/e"
rc=$?
if [ $rc -eq 2 ] && grep -q "bytes without a single good frame" "$W/e"; then
    ok "log of bytes without any frame stops (exit 2, no frame in 256 KiB)"
else
    not_ok "log of garbage" "rc=$rc" "$(cat "$W/e")"
fi
mkdir -p "$W/mnt"
if [ "$(id -u)" -eq 0 ] && mount -t tmpfs -o size=64k tmpfs "$W/mnt" 2>/dev/null; then
    MNT="$W/mnt"
    timeout --foreground 60 "$TG8A" log -q --port "$W/big.lmp" --out "$W/mnt/full.log" 2>"$W/e"
    rc=$?
    "$TG8A" dump "$W/mnt/full.log" >"$W/full.dump" 2>"$W/full.derr"
    lines=$(wc -l <"$W/full.dump")
    if [ $rc -eq 2 ] && grep -q "No space left on device" "$W/e" && [ "$lines" -gt 1000 ] &&
        head -n "$lines" "$W/big.truth" | cmp -s - "$W/full.dump" && ! grep -q "torn" "$W/full.derr"; then
        ok "a full disk mid-run: exit 2, every whole record kept ($((lines - 1)) samples), no torn tail"
    else
        not_ok "full disk mid-run" "rc=$rc lines=$lines" "$(cat "$W/e" "$W/full.derr")"
    fi
    umount "$W/mnt" && MNT=""
else
    skip "a full disk mid-run" "cannot mount a small tmpfs here (needs root)"
fi

# --- damaged input ---------------------------------------------------------------------------
size=$(stat -c %s "$W/lmp.log")
head -c $((size - 30)) "$W/lmp.log" >"$W/torn.log"
"$TG8A" dump "$W/torn.log" >"$W/torn.dump" 2>"$W/e"
rc=$?
lines=$(wc -l <"$W/torn.dump")
if [ $rc -eq 0 ] && grep -q "torn tail: [0-9]* bytes dropped" "$W/e" && [ "$lines" -gt 1000 ] &&
    head -n "$lines" "$W/lmp.truth" | cmp -s - "$W/torn.dump"; then
    ok "a torn log reads up to its last whole record and reports the dropped tail"
else
    not_ok "torn log" "rc=$rc" "$(cat "$W/e")"
fi
head -c 20000 /dev/urandom >"$W/noise.bin"
"$TG8A" dump "$W/noise.bin" >"$W/noise.dump" 2>"$W/e"
rc=$?
if [ $rc -eq 0 ] && [ "$(wc -l <"$W/noise.dump")" -le 2 ]; then
    ok "random bytes do not crash dump (read as a frame capture, nothing valid found)"
else
    not_ok "random bytes" "rc=$rc"
fi
printf '0.5,25\nnot a number\n0.25\n' >"$W/bad.txt"
"$TG8A" dump "$W/bad.txt" >"$W/bad.dump" 2>"$W/e"
rc=$?
if [ $rc -eq 0 ] && [ "$(cat "$W/bad.dump")" = "$(printf 'index,rate,temperature,flags\n0,0.5,25,0\n1,0.25,,4')" ] &&
    grep -q "1 malformed lines skipped (first: line 2)" "$W/e"; then
    ok "text input: a malformed line is reported and skipped, the valid ones kept"
else
    not_ok "text with a malformed line" "rc=$rc" "$(cat "$W/bad.dump" "$W/e")"
fi
: >"$W/empty.bin"
"$TG8A" dump "$W/empty.bin" >"$W/empty.dump" 2>"$W/e"
rc=$?
if [ $rc -eq 2 ] && grep -q "empty.bin is empty" "$W/e" && [ ! -s "$W/empty.dump" ]; then
    ok "dump of an empty file says so and exits 2"
else
    not_ok "dump of an empty file" "rc=$rc" "$(cat "$W/e")"
fi
head -c 5 "$W/lmp.log" >"$W/cut.log"
"$TG8A" dump "$W/cut.log" >/dev/null 2>"$W/e"
rc=$?
if [ $rc -eq 2 ] && grep -q "cut.log is a truncated tg8a log: 5 bytes, cut inside its 8-byte magic" "$W/e"; then
    ok "a log cut inside its magic is a truncated log (exit 2), not an empty capture"
else
    not_ok "log cut inside its magic" "rc=$rc" "$(cat "$W/e")"
fi
printf '\357\273\277rate,temp\r\n0.5,25\r\n1\0002\r\n0.25\r\n' >"$W/bom.txt"
"$TG8A" dump "$W/bom.txt" >"$W/bom.dump" 2>"$W/e"
rc=$?
if [ $rc -eq 0 ] && [ "$(cat "$W/bom.dump")" = "$(printf 'index,rate,temperature,flags\n0,0.5,25,0\n1,0.25,,4')" ] &&
    grep -q "1 malformed lines skipped (first: line 3); 1 of them with a NUL byte (first: line 3)" "$W/e"; then
    ok "text with a byte order mark, CRLF and a NUL byte: BOM and CR ignored, the NUL line reported"
else
    not_ok "text with BOM, CRLF, NUL" "rc=$rc" "$(cat "$W/bom.dump" "$W/e")"
fi
"$TG8A" dump "$W/no-such-file" >/dev/null 2>"$W/e"
rc=$?
if [ $rc -eq 2 ] && grep -q "^tg8a dump: cannot open" "$W/e"; then ok "dump of a missing file exits 2"; else not_ok "dump of a missing file" "rc=$rc"; fi

[ $fails -eq 0 ]
