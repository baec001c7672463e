#!/usr/bin/env bash
# The example firmware (target/firmware/) end to end, as `make firmware-demo` runs it: the
# Cortex-M4F image under QEMU for 10 s of virtual time (SysTick at 1 kHz under -icount), its LMP
# frames decoded by `tg8a dump`. Checks the frames are bit-identical to the host build of the same
# application, every CRC is good, the reports count up second by second, the values are those of
# the synthetic unit, the self-test record arrives with its verdict, and damaged captures are
# reported as such. Prints TAP.
set -u
TG8A=${TG8A:-build/host/tg8a}
BUILD_DIR=${BUILD_DIR:-build}
ROOT=${ROOT:-.}
PY=${PYTHON:-python3}
ELF=$BUILD_DIR/firmware/firmware-m4f.elf
HOST=$BUILD_DIR/firmware/firmware-host
W=$(mktemp -d "${TMPDIR:-/tmp}/tg8a-fw.XXXXXX")
trap 'rm -rf "$W"' EXIT

n=0
ok() { n=$((n + 1)); echo "ok $n - $1"; }
not_ok() { n=$((n + 1)); echo "not ok $n - $1"; shift; for l in "$@"; do echo "# $l"; done; }

echo "1..15"

# --- the run ----------------------------------------------------------------------------------
if bash "$ROOT/target/firmware/run.sh" "$ELF" "$W/reports.lmp" 2>"$W/qemu.err" &&
    [ -s "$W/reports.lmp" ]; then
    ok "firmware runs 10 s of virtual time under QEMU ($(wc -c <"$W/reports.lmp") bytes of frames)"
else
    not_ok "firmware under QEMU" "$(cat "$W/qemu.err")"
fi
if "$HOST" >"$W/host.lmp" && cmp -s "$W/reports.lmp" "$W/host.lmp"; then
    ok "frames bit-identical to the host build of the same application"
else
    not_ok "frames bit-identical to the host build" "$(cmp "$W/reports.lmp" "$W/host.lmp" 2>&1)"
fi

"$TG8A" dump "$W/reports.lmp" >"$W/dump.txt" 2>"$W/dump.err"
rc=$?
if [ $rc -eq 0 ] && grep -q "10 reports, 1 self-test records" "$W/dump.err" &&
    ! grep -qE "CRC errors|bytes skipped|damaged" "$W/dump.err"; then
    ok "tg8a dump decodes 10 reports and 1 record, every CRC good ($(cat "$W/dump.err"))"
else
    not_ok "tg8a dump decodes the capture" "rc=$rc" "$(cat "$W/dump.err")"
fi

# The reports and the record, checked field by field (values with the reasons for each bound).
"$PY" - "$W/dump.txt" >"$W/check.tap" <<'EOF'
import sys

reports, record, hexrec = [], None, None
for line in open(sys.argv[1]):
    f = line.split()
    if line.startswith("# report "):
        reports.append(dict(kv.split("=", 1) for kv in f[2:]))
    elif line.startswith("# selftest crc="):
        record = dict(kv.split("=", 1) for kv in f[2:])
    elif line.startswith("# selftest-hex "):
        hexrec = f[2]
res = []
def check(name, cond, why=""):
    res.append((bool(cond), name, why))

counters = [int(r["counter"]) for r in reports]
samples = [int(r["n_samples"]) for r in reports]
check("report counters 0..9, none lost", counters == list(range(10)), counters)
check("one report per 1000 samples (1 s at 1 kHz), counts increasing",
      samples == [1000 * (i + 1) for i in range(10)], samples)
inv = [int(r["n_invalid"]) for r in reports]
# the unit flags sample 500 (warm-up) and sample 9500 (after the self-test)
check("invalid counts: 1 from the first report, 2 in the last", inv == [1] * 9 + [2], inv)
states = [r["st_state"] for r in reports]
verd = [r["st_verdict"] for r in reports]
# 1 s warm-up then 8 s measuring: done at sample 9000; the record goes out before report 9000
check("self-test state: measuring for 8 reports, then done with verdict pass",
      states == ["measuring"] * 8 + ["done"] * 2 and verd == ["pending"] * 8 + ["pass"] * 2,
      list(zip(states, verd)))
last = reports[-1] if reports else {}
bias = float(last.get("bias", "nan"))
# truth: 0.05 deg/s + 0.01 deg/s/degC x 0.25 degC mean excursion = 0.0525; the mean of 10^4
# samples of sd 0.079 has sd 8e-4 and the bias random walk (1e-4 deg/s/sqrt(s) over 10 s) 3e-4:
# 0.005 is over 5 of their combined sigma
check("bias in the last report within 0.005 deg/s of the unit's 0.0525", abs(bias - 0.0525) < 0.005,
      bias)
arw = float(last.get("arw", "nan"))
# truth 0.0025 deg/sqrt(s); at tau = 1.024 s a 10 s record has about 17 independent terms, a
# relative standard deviation of about 17 %: +-50 % is three of them
check("ARW in the last report within 50 % of the unit's 0.0025 deg/sqrt(s)",
      0.00125 < arw < 0.00375, arw)
temp = float(last.get("temp", "nan"))
# the temperature ramps 25 -> 25.5 degC: the mean of the run is 25.25 (+-1 count jitter)
check("mean temperature 25.25 degC within 0.01", abs(temp - 25.25) < 0.01, temp)
ok = record is not None and hexrec is not None
check("self-test record: CRC ok, verdict pass, 8000 samples measured, 1000 warm-up",
      ok and record["verdict"] == "pass" and record["n_samples"] == "8000" and
      record["n_warmup"] == "1000" and record["failed"] == "0x00000000" and len(hexrec) == 760,
      record)
for i, (good, name, why) in enumerate(res, 1):
    print("%s %d - %s%s" % ("ok" if good else "not ok", i, name, "" if good else "\n# got: %s" % (why,)))
EOF
while read -r line; do
    case "$line" in
    "ok "*) ok "${line#ok [0-9]* - }" ;;
    "not ok "*) not_ok "${line#not ok [0-9]* - }" ;;
    "#"*) echo "$line" ;;
    esac
done <"$W/check.tap"

# --- damage: a corrupted report is dropped (frame CRC), a record altered behind a recomputed
# frame CRC is caught by the record's own CRC -------------------------------------------------
"$PY" - "$W/reports.lmp" "$W/bad_report.lmp" "$W/bad_record.lmp" <<'EOF'
import struct, sys, zlib
data = bytearray(open(sys.argv[1], "rb").read())
frames, i = [], 0
while i < len(data):
    assert data[i] == 0xFF
    n = data[i + 3]
    frames.append((i, data[i + 2], n))
    i += 4 + n + 4
bad = bytearray(data)
pos, typ, n = next(f for f in frames if f[1] == 0x50)
bad[pos + 4 + 30] ^= 0x01   # inside the first report's bias_std
open(sys.argv[2], "wb").write(bad)
bad = bytearray(data)
pos, typ, n = next(f for f in frames if f[1] == 0x51)
bad[pos + 4 + 8 + 100] ^= 0x40   # a record byte (the bias field) in the first chunk
crc = zlib.crc32(bytes(bad[pos:pos + 4 + n])) & 0xFFFFFFFF
bad[pos + 4 + n:pos + 8 + n] = struct.pack("<I", crc)
open(sys.argv[3], "wb").write(bad)
EOF
# --- identity: the firmware's record has none (version 2, empty serial, zero hash); the same
# record with a serial number and a limits hash written in (record CRC and frame CRCs
# recomputed) is printed with them, the serial's space, quote and backslash escaped ----------
"$PY" - "$W/reports.lmp" "$W/ident.lmp" <<'EOF'
import hashlib, struct, sys, zlib
data = bytearray(open(sys.argv[1], "rb").read())
chunks, i = [], 0
while i < len(data):
    n = data[i + 3]
    if data[i + 2] == 0x51:
        cn = data[i + 7]
        total, off = struct.unpack_from("<HH", data, i + 8)
        chunks.append((i, n, cn, total, off))
    i += 4 + n + 4
rec = bytearray(chunks[0][3])
for pos, n, cn, total, off in chunks:
    rec[off:off + cn] = data[pos + 12:pos + 12 + cn]
serial = b'UNIT 7"q\\'
rec[320:344] = serial + bytes(24 - len(serial))
rec[344:376] = hashlib.sha256(b"limits").digest()
rec[376:380] = struct.pack("<I", zlib.crc32(bytes(rec[:376])) & 0xFFFFFFFF)
for pos, n, cn, total, off in chunks:
    data[pos + 12:pos + 12 + cn] = rec[off:off + cn]
    crc = zlib.crc32(bytes(data[pos:pos + 4 + n])) & 0xFFFFFFFF
    data[pos + 4 + n:pos + 8 + n] = struct.pack("<I", crc)
open(sys.argv[2], "wb").write(data)
EOF
want_hash=$("$PY" -c 'import hashlib; print(hashlib.sha256(b"limits").hexdigest())')
if grep -qx '# selftest-identity version=2 serial="" limits_hash=none' "$W/dump.txt"; then
    ok "the firmware's record: version 2, no serial number, no limits hash"
else
    not_ok "the firmware's record identity" "$(grep selftest-identity "$W/dump.txt")"
fi
"$TG8A" dump "$W/ident.lmp" >"$W/ident.txt" 2>"$W/ident.err"
want_id='# selftest-identity version=2 serial="UNIT\x207\x22q\x5c" limits_hash='"$want_hash"
if grep -qxF "$want_id" "$W/ident.txt" && grep -q "^# selftest crc=ok verdict=pass" "$W/ident.txt"
then
    ok "a record with a serial number and a limits hash: both printed, the serial escaped"
else
    not_ok "a record with an identity" "$(cat "$W/ident.err")" "$(grep selftest "$W/ident.txt")"
fi
"$TG8A" dump "$W/bad_report.lmp" >"$W/bad1.txt" 2>"$W/bad1.err"
if grep -q "1 CRC errors" "$W/bad1.err" && [ "$(grep -c '^# report ' "$W/bad1.txt")" -eq 9 ] &&
    grep -q "counter=1 " "$W/bad1.txt"; then
    ok "a corrupted report frame: CRC error counted, the other 9 reports kept"
else
    not_ok "a corrupted report frame" "$(cat "$W/bad1.err")"
fi
"$TG8A" dump "$W/bad_record.lmp" >"$W/bad2.txt" 2>"$W/bad2.err"
if grep -q "^# selftest damaged: CRC mismatch" "$W/bad2.txt" &&
    grep -q "1 damaged or incomplete self-test records" "$W/bad2.err" &&
    ! grep -q "^# selftest crc=ok" "$W/bad2.txt"; then
    ok "a record altered behind a good frame CRC: the record's CRC rejects it"
else
    not_ok "an altered record" "$(cat "$W/bad2.err")" "$(grep selftest "$W/bad2.txt")"
fi
