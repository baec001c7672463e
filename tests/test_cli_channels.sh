#!/usr/bin/env bash
# Every channel of a capture and several records at once (TAP; DESIGN.md section 14): the log of
# format 2 holds all ten channels and still reads version 1 exactly as before, `analyze
# --channels` gives one analysis per channel (each equal to the single-channel analysis of the
# same samples, and to an independent NumPy computation on the dumped samples), the summary in
# conventional units against the simulator's truth, Kalibr's whole imu.yaml loaded by a YAML
# parser, several files with a records list and an overlay PNG read back, and the error paths.
# Environment (tests/tests.mk): TG8A = the sanitized tool, TESTS = this folder, PYTHON = numpy.
set -u
T=${TG8A:?TG8A must name the tg8a binary}
TESTS=${TESTS:-$(cd "$(dirname "$0")" && pwd)}
PY=${PYTHON:-}
[ -n "$PY" ] || PY=python3
# shellcheck source=support/tap.sh
. "$TESTS/support/tap.sh"
tap_workdir chan

# fails_with NAME TEXT ARGS...: tg8a analyze ARGS exits 2 with TEXT on stderr
fails_with() {
    local name=$1 text=$2; shift 2
    "$T" analyze "$@" >"$work/f.out" 2>"$work/f.err"
    local rc=$?
    if [ $rc -eq 2 ] && grep -qF -- "$text" "$work/f.err"; then ok "$name"; else
        nok "$name (exit $rc)"; sed 's/^/# /' "$work/f.err"; fi
}
py() { "$PY" "$work/t.py" "$@"; }

cat >"$work/t.py" <<'EOF'
import json, math, struct, sys, zlib
import numpy as np

G = 9.80665  # m/s^2 per g

def load(p):
    return json.load(open(p))

def dump_all(p):
    """tg8a dump --all: per channel name an array of values, and the sample indices"""
    lines = open(p).read().split('\n')
    head = lines[0].split(',')
    rows = [l.split(',') for l in lines[1:] if l and not l.startswith('#')]
    cols = {h: np.array([float(r[i]) for r in rows]) for i, h in enumerate(head)}
    return cols

def segments(idx, vals):
    """runs of consecutive indices (a jump is a gap: the segment ends)"""
    cut = np.nonzero(np.diff(idx) != 1)[0] + 1
    return np.split(vals, cut)

def oadev(segs, m, tau0):
    """overlapping Allan deviation (NIST SP 1065 eq. 12) over segments: phase x = tau0 cumsum y,
    terms x[i+2m] - 2 x[i+m] + x[i] within each segment"""
    s, k = 0.0, 0
    for y in segs:
        x = np.concatenate(([0.0], np.cumsum(y))) * tau0
        if len(x) < 2 * m + 1:
            continue
        d = x[2 * m:] - 2 * x[m:-m] + x[:-2 * m]
        s += float(np.sum(d * d)); k += len(d)
    return math.sqrt(s / (2.0 * (m * tau0) ** 2 * k)), k

def cmd_numpy(dump, js):
    """every channel's oadev rows and bias mean against NumPy on the dumped samples"""
    c = dump_all(dump); d = load(js); bad = 0
    idx = c['index']
    for ch in d['channels']:
        name = ch['channel']; tau0 = ch['tau0_s']
        segs = segments(idx, c[name])
        for row in ch['statistics']['oadev']:
            want, k = oadev(segs, row['m'], tau0)
            # 1e-9: the tool's sums are exact integers; NumPy's float64 phase over 6e4 samples of
            # codes x 2^-14 loses at most ~1e-12 relative, far below
            if k != row['n_terms'] or abs(row['value'] / want - 1) > 1e-9:
                print(name, row['m'], row['value'], want, row['n_terms'], k); bad += 1
        mean = float(np.mean(c[name]))
        # 1e-12 relative (and 1e-15 absolute near zero): the library's mean is an exact sum
        if abs(ch['bias']['mean'] - mean) > 1e-12 * abs(mean) + 1e-15 or ch['bias']['n'] != len(idx):
            print(name, 'bias', ch['bias']['mean'], mean); bad += 1
    return 1 if bad else 0

def cmd_single(dump, js, rate, temp):
    """a single-channel analysis of one channel (--axis, --temp of a log of every channel): its
    oadev rows, bias and temperature means against NumPy on the dumped channels rate and temp"""
    c = dump_all(dump); d = load(js); bad = 0
    segs = segments(c['index'], c[rate])
    for row in d['statistics']['oadev']:
        want, k = oadev(segs, row['m'], d['tau0_s'])
        # 1e-9: as for the channels above (exact sums against float64 NumPy)
        if k != row['n_terms'] or abs(row['value'] / want - 1) > 1e-9:
            print(rate, row['m'], row['value'], want, row['n_terms'], k); bad += 1
    for key, col in (('bias', rate), ('temperature', temp)):
        mean = float(np.mean(c[col]))
        # 1e-12 relative (1e-15 absolute near zero): the library's means are exact sums
        if abs(d[key]['mean'] - mean) > 1e-12 * abs(mean) + 1e-15:
            print(key, col, d[key]['mean'], mean); bad += 1
    return 1 if bad else 0

def cmd_names(js, names):
    """the channels list and the summary name the channels as given"""
    d = load(js); want = names.split(',')
    got = [c['channel'] for c in d['channels']], [r['channel'] for r in d['summary']]
    return 0 if got == (want, want) else (print(got) or 1)

def cmd_schema(multi, single, which):
    """channels list of six entries, each the single-channel schema plus its name; the entry
    `which` equal to the single-channel analysis of the same log"""
    m = load(multi); s = load(single)
    names = [c['channel'] for c in m['channels']]
    if names != ['gx', 'gy', 'gz', 'ax', 'ay', 'az']:
        print(names); return 1
    for c in m['channels']:
        if set(c) - {'channel'} != set(s):
            print(c['channel'], set(c) ^ set(s)); return 1
    e = dict(m['channels'][names.index(which)]); del e['channel']
    if e != s:
        print([k for k in s if s[k] != e.get(k)]); return 1
    if [r['channel'] for r in m['summary']] != names:
        return 1
    return 0

def cmd_truth(js, rate):
    """the summary against the simulator's truth: gyro ARW 0.2 deg/sqrt(h) (x, y, z), the
    accelerometers' VRW accel_noise sqrt(tau0) = 0.001 g sqrt(0.01 s); the interval [lo, hi]
    (about 95 %) of every observed N must hold the truth, and at least two axes per sensor
    must observe it"""
    d = load(js); tau0 = 1.0 / float(rate); obs = {'g': 0, 'a': 0}
    for r in d['summary']:
        n = r['arw']
        truth = 0.2 if r['channel'][0] == 'g' else 0.001 * math.sqrt(tau0) * G * 60
        unit = 'deg/sqrt(h)' if r['channel'][0] == 'g' else 'm/s/sqrt(h)'
        if n['unit'] != unit:
            print(r['channel'], n['unit']); return 1
        if n['observed']:
            obs[r['channel'][0]] += 1
            if not (n['lo'] <= truth <= n['hi']):
                print(r['channel'], n, truth); return 1
        elif n['bound'] < truth:
            print(r['channel'], 'bound below truth', n); return 1
        for k, u in (('bias_instability', 'deg/h' if r['channel'][0] == 'g' else 'mg'),
                     ('rrw', 'deg/h/sqrt(h)' if r['channel'][0] == 'g' else 'm/s^2/sqrt(h)')):
            if r[k]['unit'] != u:
                print(r['channel'], k, r[k]['unit']); return 1
    return 0 if obs['g'] >= 2 and obs['a'] >= 2 else 1

def cmd_kalibr(yml, js, topic, want_bound):
    """Kalibr's imu.yaml: exactly the six keys, each noise key the worst axis of the JSON's
    noise (value, or the bound where not observed) in Kalibr's units"""
    import yaml
    k = yaml.safe_load(open(yml)); d = load(js)
    keys = {'accelerometer_noise_density', 'accelerometer_random_walk', 'gyroscope_noise_density',
            'gyroscope_random_walk', 'rostopic', 'update_rate'}
    if set(k) != keys:
        print(sorted(k)); return 1
    rad = math.pi / 180
    def worst(prefix, term, f):
        v = []
        for c in d['channels']:
            if c['channel'][0] == prefix:
                t = c['noise'][term]
                v.append((t['value'] if t is not None else c['noise_bounds'][term]['value']) * f)
        return max(v)
    want = {'gyroscope_noise_density': worst('g', 'arw', rad),
            'gyroscope_random_walk': worst('g', 'rrw', rad),
            'accelerometer_noise_density': worst('a', 'arw', G),
            'accelerometer_random_walk': worst('a', 'rrw', G)}
    for key, w in want.items():
        # 1e-9: the file prints 10 significant digits
        if abs(k[key] / w - 1) > 1e-9:
            print(key, k[key], w); return 1
    if k['rostopic'] != topic or k['update_rate'] != d['channels'][0]['rate_hz']:
        print(k['rostopic'], k['update_rate']); return 1
    text = open(yml).read()
    if want_bound == '1' and 'an upper bound: the term was not observed' not in text:
        return 1
    return 0

def cmd_records(js, units, nch):
    d = load(js)
    r = d['records']
    if [x['input'].split('/')[-1] for x in r] != units.split(','):
        print([x['input'] for x in r]); return 1
    if any(len(x['channels']) != int(nch) for x in r) or len(d['summary']) != len(r) * int(nch):
        return 1
    return 0

def png_pixels(p, support):
    """the PNG decoded by tests/support/png_check.py: width, height, pixels (h, w, 3)"""
    sys.path.insert(0, support)
    from png_check import decode
    w, h, bpp, rows = decode(p)
    px = np.frombuffer(b''.join(rows), np.uint8).reshape(h, w, bpp)[:, :, :3].astype(np.int32)
    return w, h, px

def cmd_png(p, panels, support):
    """the overlay: 1200 x 720 (the plots' size, report/plot.c), coloured lines inside each
    panel's data region (left of the
    legend) and coloured samples in the legend beside it"""
    w, h, px = png_pixels(p, support)
    if (w, h) != (1200, 720):
        print(w, h); return 1
    col = (px.max(axis=2) - px.min(axis=2)) > 60  # a line's colour, not grey, black or white
    for k in range(int(panels)):
        y0, y1 = int(h * k / int(panels)), int(h * (k + 1) / int(panels))
        data = int(col[y0:y1, int(0.11 * w):int(0.73 * w)].sum())
        legend = int(col[y0:y1, int(0.76 * w):].sum())
        if data < 800 or legend < 50:
            print('panel', k, data, legend); return 1
    return 0

def cmd_same_stats(a, b):
    """the statistics and bias of two JSON analyses are the same"""
    x, y = load(a), load(b)
    x = x['channels'][int(sys.argv[4])] if len(sys.argv) > 4 else x
    return 0 if x['statistics'] == y['statistics'] and x['bias'] == y['bias'] else 1

c = sys.argv[1]; a = sys.argv[2:]
f = {'numpy': lambda: cmd_numpy(*a), 'schema': lambda: cmd_schema(*a), 'truth': lambda: cmd_truth(*a),
     'kalibr': lambda: cmd_kalibr(*a), 'records': lambda: cmd_records(*a), 'png': lambda: cmd_png(*a),
     'same': lambda: cmd_same_stats(a[0], a[1]), 'single': lambda: cmd_single(*a),
     'names': lambda: cmd_names(*a)}[c]
sys.exit(f())
EOF

# ---- the log of every channel -----------------------------------------------------------------
"$T" sim -q --fast -s 11 -r 100 -t 300 --drop-every 7001 -o "$work/six.lmp"
"$T" log -q -p "$work/six.lmp" -r 100 -o "$work/six.log" 2>"$work/log.err"
check "log: format version 2 with the channels in its header" sh -c "
    grep -a -q '^version=2\$' '$work/six.log' && grep -a -q '^channels=gx,gy,gz,ax,ay,az,t0,t1,t2,t3\$' '$work/six.log'"
"$T" dump -q "$work/six.lmp" >"$work/cap.csv"
"$T" dump -q "$work/six.log" >"$work/log.csv"
"$T" dump -q --all "$work/six.lmp" >"$work/cap.all"
"$T" dump -q --all "$work/six.log" --gaps >"$work/log.all"
check "dump: the log's four columns equal the capture's (readers of one rate see no change)" cmp -s "$work/cap.csv" "$work/log.csv"
check "dump --all: the log holds every channel of the capture bit for bit" sh -c "
    grep -v '^#' '$work/log.all' | cmp -s - '$work/cap.all' &&
    head -1 '$work/cap.all' | grep -q '^index,rate,temperature,flags,gx,gy,gz,ax,ay,az,t0,t1,t2,t3,chan_invalid\$' &&
    [ \$(grep -c '^# gap' '$work/log.all') -eq 4 ]"
check "dump --all: gz is the rate column, t0 the temperature, az near 1 g" "$PY" -c "
import csv
r = list(csv.DictReader(open('$work/cap.all')))
assert all(x['rate'] == x['gz'] and x['temperature'] == x['t0'] for x in r)
m = sum(float(x['az']) for x in r) / len(r)
assert abs(m - 1) < 1e-3, m   # gravity on z; the bias walk stays far below 1 mg here
"

# ---- a version-1 log (tests/data/log_v1, written by the tool before this change) ----------------
V1=$TESTS/data/log_v1
"$T" dump -q "$V1/sim7.log" >"$work/v1.csv"
check "a version-1 log dumps exactly as it did" cmp -s "$work/v1.csv" "$V1/sim7.dump.csv"
"$T" analyze "$V1/sim7.log" --json >"$work/v1.json" 2>/dev/null
check "a version-1 log analyses exactly as it did" "$PY" -c "
import json
a = json.load(open('$work/v1.json')); b = json.load(open('$V1/sim7.analyze.json'))
a.pop('input'); b.pop('input')
# keys added since (text columns, time stamps, window, detrend: DESIGN.md section 13) are null for
# a log, but for noise_model (the seven-term fit, section 16), which every record has; every key of
# the old output keeps its value
assert all(a[k] is None for k in set(a) - set(b) - {'noise_model'}), set(a) - set(b)
# every key of the old output keeps its value: strings, integers and nulls exactly, numbers to
# 1e-12 relative: the library's read-outs are rounded once from the exact sums since issue 12
# (tg8a_ext), the old output came from double sequences whose cancellation cost up to ~3e-15
# relative (a bin mean near zero: 14 ulp); a wrong field or formula is off by far more
def same(x, y):
    if isinstance(y, dict):
        return isinstance(x, dict) and all(k in x and same(x[k], y[k]) for k in y)
    if isinstance(y, list):
        return isinstance(x, list) and len(x) == len(y) and all(map(same, x, y))
    if isinstance(y, float) and isinstance(x, (int, float)) and not isinstance(x, bool):
        return abs(x - y) <= 1e-12 * abs(y)
    return type(x) == type(y) and x == y
assert same({k: a[k] for k in b}, b)
"
fails_with "--channels on a version-1 log says why" "holds one rate (a log of format version 1" "$V1/sim7.log" --channels all

# ---- analyze --channels all -------------------------------------------------------------------
"$T" analyze "$work/six.log" --channels all >"$work/six.txt" 2>"$work/six.err"
rc=$?
if [ $rc -eq 0 ] && [ "$(grep -c '^== .*six.log, channel [ga][xyz] ==$' "$work/six.txt")" -eq 6 ] &&
    [ "$(grep -c '^summary: ' "$work/six.txt")" -eq 1 ] &&
    [ "$(grep -E -c '^\S+six.log +g[xyz] +29996 .*deg/sqrt\(h\) .*deg/h .*deg/h/sqrt\(h\)' "$work/six.txt")" -eq 3 ] &&
    [ "$(grep -E -c '^\S+six.log +a[xyz] +29996 .*m/s/sqrt\(h\) .*mg .*m/s\^2/sqrt\(h\)' "$work/six.txt")" -eq 3 ] &&
    grep -q 'six.log: 4 gaps (4 samples missing), 0 damaged frames or log regions, 0 bytes of torn tail: every channel' "$work/six.err"; then
    ok "--channels all: one table per channel, the summary in conventional units, the gaps once"
else
    nok "--channels all (exit $rc)"; sed 's/^/# /' "$work/six.err"; tail -8 "$work/six.txt" | sed 's/^/# /'
fi
# one run for the JSON checks and Kalibr's file (each run analyses six channels)
"$T" analyze "$work/six.log" --channels all --json --kalibr "$work/imu.yaml" --kalibr-bounds --rostopic /imu1 >"$work/six.json" 2>/dev/null
"$T" analyze "$work/six.log" --json >"$work/gz.json" 2>/dev/null
check "JSON: a channels list of six single-channel objects; gz equals the single-channel analysis" py schema "$work/six.json" "$work/gz.json" gz
check "every channel's oadev (all octaves, term counts) and bias against NumPy on the dumped samples" py numpy "$work/cap.all" "$work/six.json"
check "the summary's N holds the simulator's truth (ARW, VRW) in conventional units" py truth "$work/six.json" 100

# ---- --axis and --temp of a log of every channel, without --channels ---------------------------
"$T" analyze "$work/six.log" --axis x --temp 2 --json >"$work/axx.json" 2>"$work/axx.err"
check "--axis x --temp 2 on a log of format 2: gx and t2, against NumPy on the dumped samples" py single "$work/cap.all" "$work/axx.json" gx t2
"$T" analyze "$work/six.log" --axis y --json >"$work/axy.json" 2>/dev/null
check "--axis y alone: gy with the recorded temperature t0" py single "$work/cap.all" "$work/axy.json" gy t0
"$T" analyze "$work/six.log" --axis z --json >"$work/axz.json" 2>/dev/null
check "--axis z (the recorded axis) is the analysis without --axis" cmp -s "$work/axz.json" "$work/gz.json"
check "without --axis: the recorded axis gz and temperature t0" py single "$work/cap.all" "$work/gz.json" gz t0
"$T" analyze "$work/six.lmp" --rate 100 --channels gx,ay,t1 --json >"$work/sub.json" 2>/dev/null
check "an LMP capture and a list of channels (t1 too) in the order given" "$PY" -c "
import json
d = json.load(open('$work/sub.json'))
assert [c['channel'] for c in d['channels']] == ['gx', 'ay', 't1']
assert d['channels'][1]['unit'] == 'g' and d['channels'][2]['unit'] == 'degC'
"

"$T" analyze "$work/six.log" --channels gz --temp 2 --json >"$work/t2.json" 2>/dev/null
check "--temp on a log of every channel picks that temperature (t2 = t0 - 0.25 degC in the simulator)" "$PY" -c "
import json
a = json.load(open('$work/t2.json'))['channels'][0]['temperature']
b = json.load(open('$work/six.json'))['channels'][2]['temperature']
# the simulator's t2 is t0 - 0.25 degC, 64 codes of 2^-8 exactly: means differ by 0.25 up to rounding
assert abs(b['mean'] - a['mean'] - 0.25) < 1e-9, (a['mean'], b['mean'])
"

# ---- Kalibr's whole imu.yaml ------------------------------------------------------------------
if /usr/bin/python3 -c 'import yaml' 2>/dev/null; then
    PYY=/usr/bin/python3
    "$T" analyze "$work/six.log" --channels gx,ax --kalibr "$work/no.yaml" >/dev/null 2>"$work/k.err"
    rc=$?
    if [ $rc -eq 2 ] && [ ! -e "$work/no.yaml" ] && grep -q 'is not observed on g[xyz]: at most [0-9.e+-]* rad/s^2/sqrt(Hz)' "$work/k.err" &&
        grep -q -- '--kalibr-bounds writes the bounds' "$work/k.err"; then
        ok "--kalibr without --kalibr-bounds: a term not observed is an error with its bound, no file"
    else
        nok "--kalibr, term not observed (exit $rc)"; sed 's/^/# /' "$work/k.err"
    fi
    check "--kalibr-bounds: six keys, the worst axis in Kalibr's units, bounds marked, --rostopic (YAML parser)" "$PYY" "$work/t.py" kalibr "$work/imu.yaml" "$work/six.json" /imu1 1
else
    ok "--kalibr YAML # SKIP python3-yaml not installed"
    ok "--kalibr-bounds # SKIP python3-yaml not installed"
fi
fails_with "--kalibr-bounds without --kalibr" "--kalibr-bounds and --rostopic go with --kalibr FILE" "$work/six.log" --kalibr-bounds
fails_with "--kalibr with rates only: the whole file needs accelerations" "needs rate and acceleration channels" "$work/six.log" --channels gx,gy --kalibr "$work/x.yaml" --kalibr-bounds

# ---- several files ----------------------------------------------------------------------------
"$T" sim -q --fast -s 12 -r 100 -t 300 -p arw=0.3 -o "$work/u2.lmp"
"$T" log -q -p "$work/u2.lmp" -r 100 -o "$work/u2.log" 2>/dev/null
have_gp=0 plot_opt=()
command -v "${TG8A_GNUPLOT:-gnuplot}" >/dev/null 2>&1 && have_gp=1 plot_opt=(--plot "$work/cmp.png")
"$T" analyze "$work/six.log" "$work/u2.log" --channels gz,az --json "${plot_opt[@]}" >"$work/rec.json" 2>"$work/p.err"
check "several files: a records list, each with its channels, one summary" py records "$work/rec.json" six.log,u2.log 2
"$T" analyze "$work/six.log" "$work/u2.log" >"$work/rec.txt" 2>/dev/null
check "several files without --channels: one summary row per unit" sh -c "
    [ \$(grep -E -c 'u2.log +rate +30000 +0\\.(29|30)[0-9]* ' '$work/rec.txt') -eq 1 ] &&
    [ \$(grep -E -c 'six.log +rate +29996 ' '$work/rec.txt') -eq 1 ]"
if [ $have_gp = 1 ]; then
    check "--plot: the overlay PNG, lines in both panels' data regions and legends beside them" py png "$work/cmp.png" 2 "$TESTS/support"
else
    ok "--plot overlay # SKIP gnuplot not installed"
fi

# ---- text columns, the old --channels N and the error paths -----------------------------------
"$PY" -c "
import numpy as np
r = np.random.default_rng(5)
x = r.normal(0, 1, (3000, 3)).round(6)
np.savetxt('$work/cols.txt', x, fmt='%.6f', delimiter=',')
x[:, :2].astype('<f8').tofile('$work/two.f64')
"
"$T" analyze "$work/cols.txt" --rate 10 --channels 0,2 --json >"$work/cols.json" 2>/dev/null
"$T" analyze "$work/cols.txt" --rate 10 --column 2 --json >"$work/col2.json" 2>/dev/null
check "text: --channels 0,2 reads the columns side by side; column 2 as --column 2 alone" sh -c "
    '$PY' '$work/t.py' same '$work/cols.json' '$work/col2.json' 1"
"$PY" -c "
import numpy as np
x = np.loadtxt('$work/cols.txt', delimiter=',')
with open('$work/named.csv', 'w') as f:
    f.write('t,gx,GY,gz\\n')
    np.savetxt(f, np.column_stack((np.arange(len(x)) * 0.1, x)), fmt='%.6f', delimiter=',')
"
"$T" analyze "$work/named.csv" --rate 10 --channels gz,gy --json >"$work/named.json" 2>"$work/named.err"
"$T" analyze "$work/named.csv" --rate 10 --column gz --json >"$work/gzcol.json" 2>/dev/null
check "text: --channels gz,gy by the header's names (gy as GY, --column's rule); gz as --column gz" sh -c "
    '$PY' '$work/t.py' same '$work/named.json' '$work/gzcol.json' 0 &&
    '$PY' '$work/t.py' names '$work/named.json' gz,GY"
"$T" analyze "$work/named.csv" --rate 10 --channels 3,gx >"$work/named.txt" 2>/dev/null
check "text: the tables are named by the header (a column number too)" sh -c "
    grep -q '^== .*named.csv, channel gz ==\$' '$work/named.txt' &&
    grep -q '^== .*named.csv, channel gx ==\$' '$work/named.txt'"
fails_with "text: a name the header lacks lists the columns" "--channels gq: no such column (the header has: t, gx, GY, gz)" "$work/named.csv" --rate 10 --channels gx,gq
fails_with "text: a name and a number of the same column" "'gz' and '3' are the same column 3" "$work/named.csv" --rate 10 --channels gz,3
fails_with "text: --channels with a time column says it would lose the times (no silent --rate)" "--channels with text columns does not read a time column (--time-column)" "$work/named.csv" --rate 10 --time-column t --channels gx,gz
fails_with "text: names without a header" "--channels gx names a column, but the first line is data" "$work/cols.txt" --rate 10 --channels gx,gy
"$T" analyze "$work/two.f64" --format f64le --rate 10 --channels 2 --channel 1 --json >"$work/old.json" 2>/dev/null
"$T" analyze "$work/two.f64" --format f64le --rate 10 --interleave 2 --channel 1 --json >"$work/new.json" 2>/dev/null
check "--channels N with a binary format keeps its meaning (= --interleave N)" sh -c "
    cmp -s '$work/old.json' '$work/new.json' && grep -q '\"n_samples\": 3000' '$work/new.json'"
fails_with "--channels with an unknown name" "'gq' is not a channel of" "$work/six.log" --channels gx,gq
fails_with "--channels with a name listed twice" "'gx' is listed twice" "$work/six.log" --channels gx,gx
fails_with "--channels all on text" "'all' applies to logs and LMP captures" "$work/cols.txt" --rate 10 --channels all
fails_with "--csv with several channels" "--csv prints one record's rows" "$work/six.log" --channels all --csv
fails_with "--psd with several files" "--psd, --acf and their plots take one record" "$work/six.log" "$work/u2.log" --psd
fails_with "--kalibr with several files" "--kalibr describes one unit" "$work/six.log" "$work/u2.log" --kalibr "$work/x.yaml"
fails_with "a missing file among several names it" "$work/nope.log: No such file or directory" "$work/six.log" "$work/nope.log"
check "no scratch directory is left behind" sh -c "! ls '${TMPDIR:-/tmp}' | grep -q '^tg8a-channels\\.'"

echo "1..$n"
