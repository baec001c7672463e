#!/usr/bin/env bash
# tg8a analyze's loading of a record, per input kind (TAP; docs/DESIGN.md section 4.3): integer
# records (i16le, i32le, LMP raw captures, logs of them) are read in one pass straight into the
# engine and the library, float and text records in two passes. Each kind is checked two ways,
# never against the tool's own output:
#   - against NumPy and ref/allan_ref.py on the same samples: every statistic at every octave
#     m, its term count, the bias and the temperature statistics;
#   - byte for byte against the same samples written as text, which the two-pass load reads
#     (the path every record took before the one-pass load): the CSV, and the JSON's
#     statistics, bias, temperature and counters.
# Records: 6000 samples (two 4096-frame blocks of the binary reader), invalid samples (NaN and
# Inf in f32le/f64le, "nan" in text), temperature readings missing (NaN), gaps (an LMP capture
# with dropped frames, and the log tg8a log writes of it), windows that start and end inside a
# block (--skip, --end), temperature channels, a trailing byte.
# Environment (tests/tests.mk): TG8A = the sanitized tool, ROOT = the tree, PYTHON.
set -u
T=${TG8A:?TG8A must name the tg8a binary}
ROOT=${ROOT:-$(cd "$(dirname "$0")/.." && pwd)}
# shellcheck source=support/tap.sh
. "${TESTS:-$(dirname "$0")}/support/tap.sh"
tap_need_numpy
tap_workdir ingest
cd "$work" || exit 1

cat >"$work/ref.py" <<'EOF'
import json, math, sys
import numpy as np
sys.path.insert(0, sys.argv[1] + "/ref")
import allan_ref

KEY = {"adev": "avar", "oadev": "oavar", "mdev": "mvar", "tdev": "tvar", "hdev": "hvar",
       "ohdev": "ohvar", "totdev": "totvar"}
N = 6000

def record():
    rng = np.random.default_rng(20261217)
    rw = np.cumsum(rng.normal(0.0, 2.0, N))
    rate = np.clip(np.round(rng.normal(0.0, 300.0, N) + rw), -32768, 32767).astype(np.int64)
    temp = (2500 + np.arange(N) // 97).astype(np.int64)
    return rate, temp

def make():
    rate, temp = record()
    np.stack([rate, temp], 1).astype("<i2").tofile("i16.bin")
    with open("i16.bin", "ab") as f:
        f.write(b"\x01")  # a trailing byte: the warning, and no sample from it
    with open("i16.csv", "w") as f:
        for r, t in zip(rate, temp):
            f.write("%d,%d\n" % (r, t))
    # i32le: counts beyond int16, 3 channels with the rate in the middle and no temperature
    big = rate * 65537 + 12345
    np.stack([temp, big, -big], 1).astype("<i4").tofile("i32.bin")
    with open("i32.csv", "w") as f:
        for v in big:
            f.write("%d\n" % v)
    # f32le: fractional values with invalid samples (NaN, Inf) in both blocks
    fv = (rate * 0.001 + 0.123).astype(np.float32)
    for i in (10, 11, 2047, 4500):
        fv[i] = np.nan
    fv[3000] = np.inf
    fv.astype("<f4").tofile("f32.bin")
    with open("f32.csv", "w") as f:
        for v in fv.astype(np.float64):
            f.write(("%r\n" % float(v)) if np.isfinite(v) else "nan\n")
    # f32le with a temperature channel (some readings NaN): the two passes with temperatures
    tv = (25.0 + np.arange(N) * 0.001).astype(np.float32)
    tv[[2500, 2501, 4999]] = np.nan
    np.stack([fv, tv], 1).astype("<f4").tofile("f32t.bin")
    with open("f32t.csv", "w") as f:
        for v, t in zip(fv.astype(np.float64), tv.astype(np.float64)):
            f.write("%s,%s\n" % (repr(float(v)) if np.isfinite(v) else "nan",
                                 repr(float(t)) if np.isfinite(t) else "nan"))
    # f64le: integral values with NaNs: the exact count model
    dv = rate.astype(np.float64)
    dv[[7, 4100, 4101]] = np.nan
    dv.astype("<f8").tofile("f64.bin")
    with open("f64.csv", "w") as f:
        for v in dv:
            f.write(("%d\n" % int(v)) if np.isfinite(v) else "nan\n")

def segs_of(vals):
    """Segments of valid values split at NaN/Inf."""
    out, cur = [], []
    for v in vals:
        if np.isfinite(v):
            cur.append(v)
        else:
            if cur:
                out.append(cur)
            cur = []
    if cur:
        out.append(cur)
    return out

def case(name):
    """(segments, scale, tau0, temperatures or None, tolerance) of a case."""
    rate, temp = record()
    tau0 = 0.01
    # exact integer counts: both sides are the correctly rounded variance up to the read-out
    # (long double division, then double; the library's adev/hdev read-out in double): a few
    # ulps, far below 1e-12
    exact = 1e-12
    if name == "i16":
        return [rate.tolist()], 1.0, tau0, temp, exact
    if name == "i16win":  # --skip 45.55 --end 58: samples 4555 .. 5799
        return [rate[4555:5800].tolist()], 1.0, tau0, temp[4555:5800], exact
    if name == "i32":
        return [(rate * 65537 + 12345).tolist()], 1.0, tau0, None, exact
    if name == "f32":
        fv = (rate * 0.001 + 0.123).astype(np.float32).astype(np.float64)
        for i in (10, 11, 2047, 4500):
            fv[i] = np.nan
        fv[3000] = np.inf
        # the tool rounds to a power of two 2^-30 of the span (about 1e-10 here): the rounding
        # changes a deviation by far less than 1e-6 of it; NumPy's float64 sums add 1e-12
        return segs_of(fv), 1.0, tau0, None, 1e-6
    if name == "f32t":  # --skip 20 --end 50.005: samples 2000 .. 5000
        fv = (rate * 0.001 + 0.123).astype(np.float32).astype(np.float64)
        for i in (10, 11, 2047, 4500):
            fv[i] = np.nan
        fv[3000] = np.inf
        tv = (25.0 + np.arange(N) * 0.001).astype(np.float32).astype(np.float64)
        tv[[2500, 2501, 4999]] = np.nan
        fv, tv = fv[2000:5001], tv[2000:5001]
        t = tv[np.isfinite(fv) & np.isfinite(tv)]
        # as f32 above; the temperatures are rounded to 2^-24 of their span (below 1e-9 of
        # their mean)
        return segs_of(fv), 1.0, tau0, t, 1e-6
    if name == "f64":
        dv = rate.astype(np.float64)
        dv[[7, 4100, 4101]] = np.nan
        return [[int(v) for v in s] for s in segs_of(dv)], 1.0, tau0, None, exact
    if name == "lmp":
        # the capture's samples from tg8a dump (index, rate, temperature, flags): codes of the
        # LMP quantum 2^-14 deg/s (the frame's LSB), gaps where the index jumps
        rows = [l.split(",") for l in open("lmp.dump").read().split("\n")[1:] if l]
        q = 2.0 ** -14
        segs, cur, prev = [], [], None
        for r in rows:
            k = int(r[0])
            if prev is not None and k != prev + 1 and cur:
                segs.append(cur)
                cur = []
            c = float(r[1]) / q
            assert c == round(c), "not a code of 2^-14: %r" % r[1]
            cur.append(int(round(c)))
            prev = k
        segs.append(cur)
        t = np.array([float(r[2]) for r in rows])
        return segs, q, 0.001, t, exact
    raise KeyError(name)

def check(name, path):
    segs, scale, tau0, temp, tol = case(name)
    j = json.load(open(path))
    bad = []
    def close(what, a, b, rel):
        if a is None or b is None or not (abs(a - b) <= rel * abs(b)):
            bad.append("%s: tool %r, reference %r" % (what, a, b))
    n = sum(len(s) for s in segs)
    if j["n_rate_samples"] != n or j["n_segments"] != len(segs):
        bad.append("samples/segments: tool %r/%r, reference %r/%r" %
                   (j["n_rate_samples"], j["n_segments"], n, len(segs)))
    seg_objs = [allan_ref._Segment(s if isinstance(s[0], int) else np.array(s)) for s in segs]
    for stat, rows in j["statistics"].items():
        for row in rows:
            m = row["m"]
            dev, nt = allan_ref.deviation(seg_objs, KEY[stat], m, scale, tau0)
            if nt != row["n_terms"]:
                bad.append("%s m=%d: %r terms, reference %r" % (stat, m, row["n_terms"], nt))
            close("%s m=%d" % (stat, m), row["value"], dev, tol)
    allv = np.concatenate([np.array(s, dtype=np.float64) for s in segs]) * scale
    b = j["bias"]
    # float64 means and standard deviations of 6000 samples: within 1e-12 of the exact ones
    btol = max(tol, 1e-12)
    close("bias mean", b["mean"], float(np.mean(allv)), btol)
    close("bias std", b["std"], float(np.std(allv, ddof=1)), btol)
    close("bias min", b["min"], float(np.min(allv)), 0.0)
    close("bias max", b["max"], float(np.max(allv)), 0.0)
    if temp is not None:
        t = j["temperature"]
        ttol = 1e-12 if tol <= 1e-12 else 1e-9
        close("temperature mean", t["mean"], float(np.mean(temp)), ttol)
        close("temperature min", t["min"], float(np.min(temp)), 0.0 if tol <= 1e-12 else ttol)
        close("temperature max", t["max"], float(np.max(temp)), 0.0 if tol <= 1e-12 else ttol)
        close("temperature n", t["n"], len(temp), 0.0)
    for l in bad[:20]:
        print(l)
    sys.exit(1 if bad else 0)

def same(a, b):
    """The JSON parts that do not name the input's format: equal."""
    x, y = json.load(open(a)), json.load(open(b))
    keys = ["n_samples", "n_rate_samples", "n_invalid", "n_segments", "resolution",
            "resolution_mode", "statistics", "bias", "temperature", "noise", "noise_model"]
    diff = [k for k in keys if x.get(k) != y.get(k)]
    for k in diff:
        print("%s differs: %s / %s" % (k, json.dumps(x.get(k))[:200], json.dumps(y.get(k))[:200]))
    sys.exit(1 if diff else 0)

if sys.argv[2] == "make":
    make()
elif sys.argv[2] == "check":
    check(sys.argv[3], sys.argv[4])
elif sys.argv[2] == "same":
    same(sys.argv[3], sys.argv[4])
elif sys.argv[2] == "lmptext":
    # the capture's samples as text codes: index (time in samples), rate and temperature codes
    rows = [l.split(",") for l in open("lmp.dump").read().split("\n")[1:] if l]
    with open("lmp.csv", "w") as f:
        for r in rows:
            f.write("%s,%d,%d\n" % (r[0], round(float(r[1]) * 2 ** 14), round(float(r[2]) * 2 ** 7)))
EOF
ref() { "$PYTHON" "$work/ref.py" "$ROOT" "$@"; }
# same_bytes A B: both files hold the same bytes, and there are some
same_bytes() { [ -s "$1" ] && cmp "$1" "$2"; }
check "records written" ref make

# run NAME ARGS...: the CSV and the JSON of one run of every statistic at the octaves
run() {
    local name=$1; shift
    "$T" analyze "$@" --rate 100 --csv >"$name.out.csv" 2>"$name.err" &&
        "$T" analyze "$@" --rate 100 --json >"$name.json" 2>>"$name.err"
}
# binary NAME TEXT ARGS...: the binary run against the reference and against its text twin
binary() {
    local name=$1 text=$2; shift 2
    local targs=()
    while [ $# -gt 0 ] && [ "$1" != "--" ]; do targs+=("$1"); shift; done
    shift
    if run "$name" "$@"; then ok "$name: analyze runs"; else nok "$name: analyze runs"; sed 's/^/# /' "$name.err"; return; fi
    check "$name: every statistic, bias and temperature against NumPy" ref check "$name" "$name.json"
    run "$name.text" "$text" "${targs[@]}"
    check "$name: the same CSV as the text of the same samples" same_bytes "$name.out.csv" "$name.text.out.csv"
    check "$name: the same JSON statistics, bias and counters as the text" ref same "$name.json" "$name.text.json"
}

binary i16 i16.csv --temp-column 1 -- i16.bin --format i16le --channels 2 --temp-channel 1
check "i16: the trailing byte is named" grep -q "1 trailing byte ignored" i16.err
binary i16win i16.csv --temp-column 1 --skip 45.55 --end 58 -- i16.bin --format i16le --channels 2 --temp-channel 1 --skip 45.55 --end 58
binary i32 i32.csv -- i32.bin --format i32le --channels 3 --channel 1
binary f32 f32.csv -- f32.bin --format f32le
binary f32t f32t.csv --temp-column 1 --skip 20 --end 50.005 -- f32t.bin --format f32le --channels 2 --temp-channel 1 --skip 20 --end 50.005
binary f64 f64.csv -- f64.bin --format f64le

# an LMP capture with dropped frames: gaps, temperatures, read sample by sample
"$T" sim -f lmp -n 6000 -r 1000 --drop-every 1500 --fast -q -o lmp.bin
"$T" dump lmp.bin >lmp.dump 2>/dev/null
ref lmptext
if "$T" analyze lmp.bin --rate 1000 --csv >lmp.out.csv 2>lmp.err &&
    "$T" analyze lmp.bin --rate 1000 --json >lmp.json 2>>lmp.err; then
    ok "lmp: analyze runs"
else
    nok "lmp: analyze runs"; sed 's/^/# /' lmp.err
fi
check "lmp: every statistic, bias and temperature against NumPy" ref check lmp lmp.json
"$T" analyze lmp.csv --column 1 --temp-column 2 --time-column 0 --time-unit samples --rate 1000 \
    --scale 0.00006103515625 --temp-scale 0.0078125 --csv >lmp.text.out.csv 2>/dev/null
check "lmp: the same CSV as its codes in text with the index as time" same_bytes lmp.out.csv lmp.text.out.csv

# the same capture through tg8a log: a log file (its header gives the rate, its gap markers
# end the segments)
"$T" log -q -p lmp.bin -r 1000 -o lmp.log 2>/dev/null
if "$T" analyze lmp.log --csv >lmp.log.out.csv 2>lmp.log.err &&
    "$T" analyze lmp.log --json >lmp.log.json 2>>lmp.log.err; then
    ok "log: analyze runs"
else
    nok "log: analyze runs"; sed 's/^/# /' lmp.log.err
fi
check "log: every statistic, bias and temperature against NumPy" ref check lmp lmp.log.json
check "log: the same CSV as the capture's codes in text" same_bytes lmp.log.out.csv lmp.text.out.csv

echo "1..$n"
