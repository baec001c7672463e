#!/usr/bin/env bash
# The plots of tg8a analyze as a report needs them (TAP): the PNGs read back by the suites' own
# decoder (tests/support/png_check.py: size, the plot frame, and that the data fills it), and the
# gnuplot script the tool writes checked against the tool's JSON: axis units, the title, the
# y range containing the data with its confidence bars and not stretched by a fitted line, the
# legend values of the noise terms (converted to conventional units here, from the JSON), the
# ACF's +-1.96/sqrt(n) band and the lags that show the fitted time constants (or the note).
# Environment (tests/tests.mk): TG8A (the sanitized tool), TESTS, PYTHON (with numpy).
set -u
T=${TG8A:?TG8A must name the tg8a binary}
TESTS=${TESTS:-$(cd "$(dirname "$0")" && pwd)}
export TESTS
PY=${PYTHON:-}
# shellcheck source=support/tap.sh
. "$TESTS/support/tap.sh"
tap_need_numpy "the records and the PNG decoder of this suite"
if ! command -v gnuplot >/dev/null 2>&1; then
    echo "1..1"
    echo "ok 1 # SKIP gnuplot not installed"
    exit 0
fi
tap_workdir plots

# gnuplot through a wrapper that keeps each script the tool sends, as $GP_SAVE.1.gp, .2.gp, ...
# in the order the plots are made (--plot, --plot-psd, --plot-acf)
cat >"$work/gp.sh" <<'EOF'
#!/bin/sh
k=1
while [ -e "$GP_SAVE.$k.gp" ]; do k=$((k + 1)); done
tee "$GP_SAVE.$k.gp" | exec gnuplot
EOF
chmod +x "$work/gp.sh"
# run NAME ARGS...: tg8a analyze ARGS with the wrapper, stdout to $work/NAME.out, scripts
# $work/NAME.1.gp ...
run() {
    local name=$1; shift
    GP_SAVE="$work/$name" TG8A_GNUPLOT="$work/gp.sh" "$T" analyze "$@" >"$work/$name.out"
}

cat >"$work/pc.py" <<'EOF'
import json, math, os, re, sys
import xml.etree.ElementTree as ET
import numpy as np
sys.path.insert(0, os.path.join(os.environ['TESTS'], 'support'))
import png_check

def fail(msg):
    print(msg)
    sys.exit(1)

def read_png(path):
    """The suites' PNG reader (tests/support/png_check.py: zlib and the five filters), as an
    h x w x 3 array."""
    w, h, bpp, rows = png_check.decode(path)
    return np.frombuffer(b''.join(rows), dtype=np.uint8).reshape(h, w, bpp)[:, :, :3]

def png(path, w, h, color, min_extent):
    """Size; the plot frame (the rows and columns where dark pixels run over 30 % of the image:
    the border, not text or tics); the data colour inside it, spanning at least min_extent of
    the frame's height."""
    img = read_png(path)
    errs = []
    if img.shape[:2] != (h, w):
        errs.append('%s: %dx%d, not %dx%d' % (path, img.shape[1], img.shape[0], w, h))
        h, w = img.shape[:2]
    dark = np.all(img < 80, axis=2)
    rows = np.nonzero(dark.sum(axis=1) > 0.3 * w)[0]
    cols = np.nonzero(dark.sum(axis=0) > 0.3 * h)[0]
    if len(rows) < 2 or len(cols) < 2:
        fail('%s: no plot frame found' % path)
    top, bot, left, right = rows.min(), rows.max(), cols.min(), cols.max()
    inner = img[top + 3:bot - 2, left + 3:right - 2]
    rgb = [int(color[i:i + 2], 16) for i in (1, 3, 5)]
    ys = np.nonzero(np.all(inner == rgb, axis=2))[0]
    if len(ys) < 30:
        fail('%s: the data region is empty (%d pixels of %s)' % (path, len(ys), color))
    ext = (ys.max() - ys.min()) / float(bot - top)
    print('%s: frame %d..%d x %d..%d, data over %.0f %% of its height' % (
        path, left, right, top, bot, 100 * ext))
    if ext < min_extent:
        errs.append('%s: the data spans only %.0f %% of the frame height (< %.0f %%)' % (
            path, 100 * ext, 100 * min_extent))
    if errs:
        fail('\n'.join(errs))

def script(path):
    return open(path).read()

def rng(s, axis):
    m = re.search(r'^set %srange \[([^:]+):([^\]]+)\]$' % axis, s, re.M)
    if not m:
        fail('no set %srange in the script' % axis)
    return float(m.group(1)), float(m.group(2))

def titles(s):
    return re.findall(r"title '((?:[^']|'')*)'", s)

# conventional units from the JSON's unit-based terms (deg/s based): IEEE 952 customary units
CONV = {'quantization': ('Q', 3600.0, 'arcsec'), 'arw': ('N', 60.0, 'deg/sqrt(h)'),
        'bias_instability': ('B', 3600.0, 'deg/h'),
        'rrw': ('K', 3600.0 * 60.0, 'deg/h/sqrt(h)'), 'rate_ramp': ('R', 3600.0 ** 2, 'deg/h^2')}
# per rate unit: degrees per second per unit
DPS = {'deg/s': 1.0, 'deg/h': 1.0 / 3600.0}

def g(v):
    return '%.4g' % v

def dev(gp, js, title):
    s, d = script(gp), json.load(open(js))
    rows = [r for st in d['statistics'].values() for r in st if r['value'] is not None]
    lo = min(min(r['value'], r['ci_lo']) for r in rows)
    hi = max(max(r['value'], r['ci_hi']) for r in rows)
    y0, y1 = rng(s, 'y')
    if not (y0 <= lo and y1 >= hi):
        fail('y range [%g, %g] does not hold the data and its bars [%g, %g]' % (y0, y1, lo, hi))
    # the bias-instability line is flat at sqrt(2 ln 2 / pi) B (IEEE 952 C.4), below the
    # curve's minimum: the frame goes down to it so that its line shows
    b = d['noise'].get('bias_instability')
    if b is not None:
        level = math.sqrt(2.0 * math.log(2.0) / math.pi) * b['value']
        if not y0 < level:
            fail('y range [%g, %g] hides the B line at %g' % (y0, y1, level))
        lo = min(lo, level)
    # never stretched by any other line: a margin of at most 6 % of the span (plot.c), well
    # under 3x for these curves of 3 to 4 decades
    if y0 < lo / 3 or y1 > hi * 3:
        fail('y range [%g, %g] stretched beyond the data [%g, %g]' % (y0, y1, lo, hi))
    taus = [r['tau_s'] for r in rows]
    if 'xmin_data = %.10g' % min(taus) not in s or 'xmax_data = %.10g' % max(taus) not in s:
        fail('the lines are not clipped to the data tau range %g..%g' % (min(taus), max(taus)))
    unit = d['unit']
    if "set ylabel 'overlapping Allan deviation (%s)'" % unit not in s:
        fail('no y label with the unit %s' % unit)
    if "set xlabel 'averaging time {/Symbol t} (s)'" not in s:
        fail('no x label in s')
    if "set title '%s'" % title not in s:
        fail('title is not %r' % title)
    if d['input'] in title:
        fail('the title holds the file name')
    if not re.search(r'^set key outside', s, re.M):
        fail('the key is not outside the data')
    t = titles(s)
    fac = DPS[unit]
    seen = 0
    for key, (sym, k, cu) in CONV.items():
        e = d['noise'][key]
        if e is None:
            if any(x.startswith(sym + ' = ') for x in t):
                fail('a line for %s, which is not observed' % sym)
            b = d['noise_bounds'][key]['value'] * fac * k
            if '%s < %s %s' % (sym, g(b), cu) not in t:
                fail('no bound %s < %s %s in the legend: %s' % (sym, g(b), cu, t))
            continue
        want = '%s = %s %s [%s, %s]' % (sym, g(e['value'] * fac * k), cu, g(e['lo'] * fac * k),
                                         g(e['hi'] * fac * k))
        if want not in t:
            fail('legend lacks %r: %s' % (want, t))
        seen += 1
    if seen == 0:
        fail('no observed term: the record does not test the lines')
    if 'sum of the fitted terms' not in t:
        fail('no model sum in the legend')
    print('legend:', t)

def psd(gp, js):
    s, d = script(gp), json.load(open(js))
    v = d['psd']['values']
    y0, y1 = rng(s, 'y')
    if not (y0 <= min(v) and y1 >= max(v)):
        fail('y range [%g, %g] does not hold the log bins [%g, %g]' % (y0, y1, min(v), max(v)))
    # the range follows the full-resolution density, below the bins by the spread of a Welch
    # average of >= 15 windows (a factor of a few); a line would take it decades lower
    if y0 < min(v) / 10 or y1 > max(v) * 10:
        fail('y range [%g, %g] stretched beyond the data [%g, %g]' % (y0, y1, min(v), max(v)))
    if "set ylabel 'one-sided PSD of the rate ((%s)^2/Hz)'" % d['unit'] not in s:
        fail('no y label in %s^2/Hz' % d['unit'])
    t = titles(s)
    fac = DPS[d['unit']]
    for key, (sym, k, cu) in CONV.items():
        e = d['psd']['terms'][key]
        if e is None:
            if any(x.startswith(sym + ' = ') for x in t):
                fail('a line for %s, which is not observed' % sym)
            continue
        want = '%s = %s %s' % (sym, g(e['value'] * fac * k), cu)
        if want not in t:
            fail('legend lacks %r: %s' % (want, t))
    print('legend:', t)

def acf(gp, js, want_note):
    s, d = script(gp), json.load(open(js))
    a = d['autocorrelation']
    n = d['n_rate_samples']
    band = 1.96 / math.sqrt(n)
    m = re.search(r"plot '\+' using 1:\(-([^)]+)\):\(([^)]+)\) with filledcurves", s)
    if not m or abs(float(m.group(2)) / band - 1) > 1e-8:
        fail('no +-1.96/sqrt(%d) = %g band' % (n, band))
    tcs = [a['gauss_markov']['tc_s']] + [c['tc_s'] for c in a['gauss_markov_3']]
    tau0, lag_max = d['tau0_s'], a['lags_s'][-1]
    x0, x1 = rng(s, 'x')
    # the fitted time constants visible: three of them (a first-order process down to 5 %),
    # at least 20 lags, within the lags computed
    want = min(lag_max, max(3 * max(tcs), 20 * tau0))
    if abs(x1 / (want * 1.05) - 1) > 1e-6:
        fail('x range ends at %g, not at %g (T = %s, lags to %g)' % (x1, want * 1.05, tcs, lag_max))
    beyond = max(tcs) > lag_max or a['gauss_markov_at_limit'] or \
        max(tcs) >= 0.999 * 64 * a['n_lags'] * tau0
    if beyond != want_note:
        fail('the record does not test what it should (T = %s, lags to %g)' % (tcs, lag_max))
    if ('note: a fitted time constant' in s) != beyond:
        fail('the note on time constants beyond the lags is %s' % ('missing' if beyond else 'wrong'))
    t = titles(s)
    gm = a['gauss_markov']
    want = 'first-order GM (eq. 15): T_c = %s s, {/Symbol s} = %s %s' % (g(gm['tc_s']), g(gm['sigma']),
                                                               d['unit'])
    if want not in t:
        fail('legend lacks %r: %s' % (want, t))
    print('x range to %g; legend: %s' % (x1, t))

def svg(path, text):
    root = ET.parse(path).getroot()
    body = ''.join(root.itertext())
    if text not in body:
        fail('%s lacks %r' % (path, text))

def gen(kind, path, n, seed):
    rng_ = np.random.default_rng(seed)
    if kind == 'gm':       # first-order Gauss-Markov sigma 1, T_c 0.2 s at 100 Hz, plus white 0.5
        phi = math.exp(-0.01 / 0.2)
        e = rng_.normal(0, math.sqrt(1 - phi * phi), n)
        g_ = np.empty(n)
        acc = 0.0
        for i in range(n):
            acc = phi * acc + e[i]
            g_[i] = acc
        (g_ + rng_.normal(0, 0.5, n)).astype('<f8').tofile(path)
    elif kind == 'rw':     # a rate random walk: its correlation outlasts any lags
        np.cumsum(rng_.normal(0, 1, n)).astype('<f8').tofile(path)
    elif kind == 'deg_h':  # text, deg/h: white rate N = 0.2 deg/sqrt(h) = 12 deg/h*sqrt(s), 100 Hz
        x = rng_.normal(0, 12.0 / math.sqrt(0.01), n)
        np.savetxt(path, x, fmt='%.6f')

if __name__ == '__main__':
    f = sys.argv[1]
    if f == 'png':
        png(sys.argv[2], int(sys.argv[3]), int(sys.argv[4]), sys.argv[5], float(sys.argv[6]))
    elif f == 'dev':
        dev(sys.argv[2], sys.argv[3], sys.argv[4])
    elif f == 'psd':
        psd(sys.argv[2], sys.argv[3])
    elif f == 'acf':
        acf(sys.argv[2], sys.argv[3], sys.argv[4] == 'note')
    elif f == 'svg':
        svg(sys.argv[2], sys.argv[3])
    elif f == 'gen':
        gen(sys.argv[2], sys.argv[3], int(sys.argv[4]), int(sys.argv[5]))
EOF
PC() { "$PY" "$work/pc.py" "$@"; }

# ---- a simulated TG-8A record: 30 min at 100 Hz (ARW 0.2 deg/sqrt(h), the simulator's default) --
# one run: the JSON and both plots
"$T" sim -r 100 -t 1800 --fast -q -o "$work/sim.lmp"
run sim "$work/sim.lmp" --rate 100 --psd --acf --json --plot "$work/dev.png" --plot-psd "$work/psd.png"
C=#1f4e9c # the colour of the data (the first statistic, the PSD's log bins, the ACF's points)

# 0.8: the range is the data's with 6 % margins each side
check "deviation plot: PNG 1200x720, the data spans the frame (not squeezed by a line)" \
    PC png "$work/dev.png" 1200 720 "$C" 0.8
check "deviation plot: y range holds every value and bar and is not stretched; lines clipped to the data's tau" \
    PC dev "$work/sim.1.gp" "$work/sim.out" "TG-8A z rate, 30 min at 100 Hz"
check "deviation plot: the default title names the sensor, axis, length and rate, never the path" \
    grep -q "^set title 'TG-8A z rate, 30 min at 100 Hz' noenhanced" "$work/sim.1.gp"
# 0.4: white noise keeps the bins within a factor ~2; the range holds the full-resolution spread
check "PSD plot: PNG 1200x720, the log bins spread over the frame (not a flat line at the top)" \
    PC png "$work/psd.png" 1200 720 "$C" 0.4
check "PSD plot: y range from the data, (deg/s)^2/Hz label, the PSD terms' values in the legend" \
    PC psd "$work/sim.2.gp" "$work/sim.out"

# a unit with bias instability (the demo's, at 100 Hz): the flat B line lies below the curve's
# minimum, and the frame must reach it (checked by PC dev)
"$T" sim -r 100 -t 1800 --fast -q --set arw=0.3 --set bias_instability=30 --set rrw=600 \
    --set bi_tau_min=0.2 --set bi_tau_max=200 -o "$work/simb.lmp"
run simb "$work/simb.lmp" --rate 100 --json --plot "$work/devb.png"
t_bline() {
    "$PY" -c 'import json, sys; sys.exit(json.load(open(sys.argv[1]))["noise"]["bias_instability"] is None)' \
        "$work/simb.out" && PC dev "$work/simb.1.gp" "$work/simb.out" "TG-8A z rate, 30 min at 100 Hz"
}
check "deviation plot of a unit with bias instability: B observed, the frame reaches its flat line" t_bline

t_svg() {
    local nline
    run svg "$work/sim.lmp" --rate 100 --plot "$work/dev.svg" --title 'unit 7, bench B' &&
        grep -q "^set title 'unit 7, bench B' noenhanced" "$work/svg.1.gp" &&
        nline=$(grep -o "title 'N = [^']*'" "$work/svg.1.gp" | sed "s/^title '//; s/'\$//") &&
        [ -n "$nline" ] && PC svg "$work/dev.svg" 'unit 7, bench B' && PC svg "$work/dev.svg" "$nline"
}
check "--title TEXT; SVG: well-formed, with that title and the fitted N in the legend" t_svg

# ---- a log's title: the axis its header records (or --axis); the channels of an overlay ----------
"$T" sim -r 100 -t 120 --fast -q -s 8 -o "$work/ax.lmp"
"$T" log -q -p "$work/ax.lmp" -r 100 --axis x -o "$work/ax.log" 2>/dev/null
run axlog "$work/ax.log" --plot "$work/ax.png"
check "a log's default title names the axis its header records (x), no --axis given" \
    grep -q "^set title 'TG-8A x rate, 2 min at 100 Hz' noenhanced" "$work/axlog.1.gp"
run axy "$work/ax.log" --axis y --plot "$work/axy.png"
check "a log of every channel with --axis y: the title names y" \
    grep -q "^set title 'TG-8A y rate, 2 min at 100 Hz' noenhanced" "$work/axy.1.gp"
run axch "$work/ax.log" --channels gy,az --plot "$work/axch.png"
check "--channels overlay: the title names each channel" \
    grep -q "^set multiplot layout 2,1 title 'oadev of ax.log: gy, az, 120 s at 100 Hz' noenhanced" "$work/axch.1.gp"

# ---- the ACF on a Gauss-Markov record (T_c 0.2 s): the lags end at 3 T --------------------------
PC gen gm "$work/gm.bin" 60000 3
run gm "$work/gm.bin" --format f64le --rate 100 --acf --json --plot-acf "$work/acf.png"
check "ACF plot: PNG 1200x720 with the data in the frame" \
    PC png "$work/acf.png" 1200 720 "$C" 0.5 # R/R0 from ~0.8 down to the band
check "ACF plot: the +-1.96/sqrt(n) band, lags to 3x the largest fitted T, the fit's values in the legend" \
    PC acf "$work/gm.1.gp" "$work/gm.out" none
# a random walk's correlation outlasts the lags: the plot says so
PC gen rw "$work/rw.bin" 30000 4
run rw "$work/rw.bin" --format f64le --rate 100 --acf --json --plot-acf "$work/rw.png"
check "ACF plot: a note when the fitted time constants lie beyond the lags computed" \
    PC acf "$work/rw.1.gp" "$work/rw.out" note

# ---- another unit: a text record in deg/h ----------------------------------------------------
PC gen deg_h "$work/degh.txt" 60000 5
run degh "$work/degh.txt" --rate 100 --unit deg/h --json --plot "$work/degh.png"
check "--unit deg/h: axis in deg/h, legend in deg/sqrt(h) from the JSON, title without a sensor" \
    PC dev "$work/degh.1.gp" "$work/degh.out" "rate, 10 min at 100 Hz"

echo "1..$n"
