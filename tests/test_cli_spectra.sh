#!/usr/bin/env bash
# tg8a analyze --psd / --acf / --plot* / progress, end to end (TAP): the Welch PSD against
# scipy.signal.welch, the autocorrelation against numpy.correlate, the IEEE 952 terms and the
# Gauss-Markov fits on generated records with known parameters, the plots through gnuplot
# (atomic, clear errors), and the progress indicator on a pseudo-terminal.
# Environment (tests/tests.mk): TG8A (the sanitized tool), TESTS, PYTHON (with numpy/scipy).
set -u
T=${TG8A:?TG8A must name the tg8a binary}
PY=${PYTHON:-}
# shellcheck source=support/tap.sh
. "${TESTS:-$(dirname "$0")}/support/tap.sh"
tap_need_scipy "the references of this suite"
tap_workdir spec

cat >"$work/ref.py" <<'EOF'
import json, math, sys
import numpy as np
from scipy import signal

def gen(kind, path, n, seed):
    """Deterministic records (numpy's PCG64 with a fixed seed)."""
    rng = np.random.default_rng(seed)
    if kind == 'int':      # integers: white plus an AR(1), exact counts for the tool
        e = rng.normal(0, 300, n)
        x = signal.lfilter([1.0], [1.0, -0.8], e) + rng.normal(0, 100, n) + 5000
        np.round(x).astype('<i4').tofile(path)
    elif kind == 'ieee':   # white rate N = 0.05 and rate random walk K = 0.05 at 100 Hz
        tau0, N, K = 0.01, 0.05, 0.05
        x = rng.normal(0, N / math.sqrt(tau0), n) + np.cumsum(rng.normal(0, K * math.sqrt(tau0), n))
        x.astype('<f8').tofile(path)
    elif kind == 'gm':     # first-order Gauss-Markov sigma 1, T_c 0.2 s at 100 Hz, plus white 0.5
        tau0, s, tc = 0.01, 1.0, 0.2
        phi = math.exp(-tau0 / tc)
        g = signal.lfilter([1.0], [1.0, -phi], rng.normal(0, s * math.sqrt(1 - phi * phi), n))
        (g + rng.normal(0, 0.5, n)).astype('<f8').tofile(path)

def bins(f, p):
    """psd.h's log bins: FFT bin k >= 1 to floor(10 log10 k + 1e-9); geometric mean of f,
    arithmetic mean of the density."""
    out, cur, acc = [], None, []
    for k in range(1, len(p)):
        b = math.floor(10 * math.log10(k) + 1e-9)
        if b != cur and acc:
            out.append(acc); acc = []
        cur = b; acc.append(k)
    if acc:
        out.append(acc)
    return [math.exp(sum(math.log(f[k]) for k in a) / len(a)) for a in out], \
           [sum(p[k] for k in a) / len(a) for a in out]

def welch_of(segs, fs, nfft):
    """scipy's Welch of each segment, averaged over all windows (weighted by their count)."""
    tot, nw = 0, 0
    for x in segs:
        if len(x) < nfft:
            continue
        f, p = signal.welch(x, fs=fs, window='hann', nperseg=nfft, noverlap=nfft // 2,
                            detrend='constant', scaling='density', return_onesided=True)
        w = (len(x) - nfft) // (nfft // 2) + 1
        tot = tot + p * w; nw += w
    return f, tot / nw, nw

cmd = sys.argv[1]
if cmd == 'gen':
    gen(sys.argv[2], sys.argv[3], int(sys.argv[4]), int(sys.argv[5])); sys.exit(0)
if cmd == 'welch':
    # welch OUT.json RECORD FMT SCALE FS [cut]: compare the JSON's bins with scipy's
    out, rec, fmt, scale, fs = sys.argv[2], sys.argv[3], sys.argv[4], float(sys.argv[5]), float(sys.argv[6])
    x = np.fromfile(rec, dtype={'i32le': '<i4', 'f64le': '<f8'}[fmt]).astype(float) * scale
    segs = [x] if len(sys.argv) < 8 else [x[:int(sys.argv[7])], x[int(sys.argv[7]):]]
    d = json.load(open(out))['psd']
    f, p, nw = welch_of(segs, fs, d['nfft'])
    bf, bv = bins(f, p)
    bad = 0
    if d['n_windows'] != nw or len(bf) != len(d['frequencies']):
        print('windows', d['n_windows'], nw, 'bins', len(d['frequencies']), len(bf)); bad = 1
    for a, b, c, e in zip(d['frequencies'], bf, d['values'], bv):
        # both are double-precision FFTs of the same numbers: 1e-9 covers their rounding
        if abs(a - b) > 1e-12 * b or abs(c - e) > 1e-9 * e:
            print('bin', a, b, c, e); bad = 1
    print('bins', len(bf), 'windows', nw)
    sys.exit(bad)
if cmd == 'acf':
    # acf OUT.json RECORD FMT SCALE [cut]
    out, rec, fmt, scale = sys.argv[2], sys.argv[3], sys.argv[4], float(sys.argv[5])
    x = np.fromfile(rec, dtype={'i32le': '<i4', 'f64le': '<f8'}[fmt]).astype(float) * scale
    segs = [x] if len(sys.argv) < 7 else [x[:int(sys.argv[6])], x[int(sys.argv[6]):]]
    d = json.load(open(out))['autocorrelation']
    mu = x.mean(); K = d['n_lags']; tau0 = d['lags_s'][1]
    r = np.zeros(K)
    for s in segs:
        c = np.correlate(s - mu, s - mu, 'full')[len(s) - 1:]
        r[:min(K, len(c))] += c[:K]
    r /= len(x)
    bad = 0
    for lag, v in zip(d['lags_s'], d['values']):
        k = int(round(lag / tau0))
        if abs(v - r[k]) > 1e-9 * r[0]:
            print('lag', k, v, r[k]); bad = 1
    print(len(d['values']), 'lags compared, R(0)', r[0])
    sys.exit(bad)
if cmd == 'get':
    d = json.load(open(sys.argv[2]))
    for k in sys.argv[3].split('.'):
        d = d[int(k)] if isinstance(d, list) else d[k]
    print(d); sys.exit(0)
if cmd == 'near':
    # near JSON KEY WANT RELTOL
    d = json.load(open(sys.argv[2]))
    for k in sys.argv[3].split('.'):
        d = d[int(k)] if isinstance(d, list) else d[k]
    want, tol = float(sys.argv[4]), float(sys.argv[5])
    print(sys.argv[3], d, 'want', want, 'rel', abs(d - want) / want)
    sys.exit(0 if abs(d - want) <= tol * want else 1)
if cmd == 'pty':
    # pty OUT CMD...: runs CMD with stderr on a pseudo-terminal, saves what it wrote there
    import os, pty, subprocess
    m, s = pty.openpty()
    p = subprocess.Popen(sys.argv[3:], stdout=subprocess.DEVNULL, stderr=s)
    os.close(s)
    data = b''
    while True:
        try:
            chunk = os.read(m, 65536)
        except OSError:
            break
        if not chunk:
            break
        data += chunk
    p.wait()
    open(sys.argv[2], 'wb').write(data)
    sys.exit(p.returncode)
sys.exit('unknown ' + cmd)
EOF
ref() { "$PY" "$work/ref.py" "$@"; }

# ---- Welch against scipy -----------------------------------------------------------------------
ref gen int "$work/int.bin" 40000 1
"$T" analyze "$work/int.bin" --format i32le --rate 50 --scale 0.01 --psd-nfft 1024 --json >"$work/int.json"
check "PSD: Welch (Hann, 50 % overlap, one-sided, units^2/Hz) equals scipy.signal.welch, log-binned" \
    ref welch "$work/int.json" "$work/int.bin" i32le 0.01 50
check "PSD: default nfft is the largest power of two <= 1/8 of the record (40000: 4096)" sh -c "
    '$T' analyze '$work/int.bin' --format i32le --rate 50 --psd --json >'$work/def.json' &&
    test \"\$('$PY' '$work/ref.py' get '$work/def.json' psd.nfft)\" = 4096"
# two segments: the same record with one invalid sample after 15000 (text, integers: exact)
"$PY" -c "
import numpy as np, sys
x = np.fromfile('$work/int.bin', dtype='<i4')
with open('$work/seg.txt', 'w') as f:
    for i, v in enumerate(x):
        f.write('%d\n' % v)
        if i == 14999: f.write('nan\n')
"
"$T" analyze "$work/seg.txt" --rate 50 --scale 0.01 --psd-nfft 1024 --acf-lags 300 --json >"$work/seg.json"
check "PSD: windows stay inside segments (an invalid sample splits the record)" \
    ref welch "$work/seg.json" "$work/int.bin" i32le 0.01 50 15000

# ---- autocorrelation against numpy ------------------------------------------------------------
"$T" analyze "$work/int.bin" --format i32le --rate 50 --scale 0.01 --acf-lags 500 --json >"$work/acf.json"
check "ACF: R(k) = numpy.correlate(x - mean, x - mean)[k] / N at every reported lag" \
    ref acf "$work/acf.json" "$work/int.bin" i32le 0.01
check "ACF: no product spans the invalid sample (two segments, one mean)" \
    ref acf "$work/seg.json" "$work/int.bin" i32le 0.01 15000

# ---- known parameters --------------------------------------------------------------------------
ref gen ieee "$work/ieee.bin" 524288 2
"$T" analyze "$work/ieee.bin" --format f64le --rate 100 --psd-nfft 8192 --json >"$work/ieee.json"
# N from 127 windows of 8192 points: the bins above 0.2 Hz average hundreds of periodogram
# values (measured: 0.05002), 5 % is many standard errors; K rests on the lowest decade's few
# values (measured 0.0494): 20 %
check "PSD terms: angle random walk N = 0.05 recovered (5 %)" ref near "$work/ieee.json" psd.terms.arw.value 0.05 0.05
check "PSD terms: rate random walk K = 0.05 recovered (20 %)" ref near "$work/ieee.json" psd.terms.rrw.value 0.05 0.2
check "PSD terms carry the record's rate unit (deg/s by default)" sh -c "
    test \"\$('$PY' '$work/ref.py' get '$work/ieee.json' psd.terms.arw.unit)\" = 'deg/s*sqrt(s)' &&
    test \"\$('$PY' '$work/ref.py' get '$work/ieee.json' psd.terms.rrw.unit)\" = 'deg/s/sqrt(s)' &&
    test \"\$('$PY' '$work/ref.py' get '$work/ieee.json' psd.unit)\" = '(deg/s)^2/Hz'"
"$T" analyze "$work/ieee.bin" --format f64le --rate 100 --psd-nfft 8192 --acf-lags 100 --unit rad/s \
    >"$work/ieee_rad.txt"
check "--unit rad/s: the PSD, its terms and the autocorrelation in rad/s" sh -c "
    grep -q '^PSD (Welch.*one-sided, (rad/s)^2/Hz)\$' '$work/ieee_rad.txt' &&
    grep -Eq '^angle random walk N +[0-9.e-]+ rad/s\\*sqrt\\(s\\)\$' '$work/ieee_rad.txt' &&
    grep -Eq '^rate random walk K +[0-9.e-]+ rad/s/sqrt\\(s\\)\$' '$work/ieee_rad.txt' &&
    grep -q '^autocorrelation (100 lags .* removed; (rad/s)^2)\$' '$work/ieee_rad.txt'"
ref gen gm "$work/gm.bin" 262144 3
"$T" analyze "$work/gm.bin" --format f64le --rate 100 --acf-lags 2000 --json >"$work/gm.json"
# T_c = 20 samples in 262144: over seeds 11..16 the estimate spreads 0.196 .. 0.207 s (sd ~2 %);
# this seed's record gives 0.188 s (-6 %), so 10 % is the tolerance; sigma spreads 1.7 %: 5 %
check "ACF: first-order Gauss-Markov T_c = 0.2 s recovered (10 %)" ref near "$work/gm.json" autocorrelation.gauss_markov.tc_s 0.2 0.1
check "ACF: first-order Gauss-Markov sigma = 1 recovered (5 %)" ref near "$work/gm.json" autocorrelation.gauss_markov.sigma 1.0 0.05
check "ACF: the three-process fit puts the dominant process at T_c (10 %)" "$PY" -c "
import json, sys
g = json.load(open('$work/gm.json'))['autocorrelation']['gauss_markov_3']
top = max(g, key=lambda p: p['sigma'])
print(g)
sys.exit(0 if abs(top['tc_s'] - 0.2) < 0.02 and abs(top['sigma'] - 1) < 0.1 else 1)"
"$T" analyze "$work/gm.bin" --format f64le --rate 100 --psd --acf >"$work/gm.txt"
check "table: PSD and autocorrelation sections" sh -c "
    grep -q '^PSD (Welch: Hann window, nfft 16384' '$work/gm.txt' &&
    grep -q '^PSD noise terms (IEEE 952' '$work/gm.txt' &&
    grep -q '^first-order Gauss-Markov fit  sigma 0.9' '$work/gm.txt'"
check "JSON without --psd/--acf: both null" sh -c "
    '$T' analyze '$work/int.bin' --format i32le --rate 50 --json >'$work/none.json' &&
    test \"\$('$PY' '$work/ref.py' get '$work/none.json' psd)\" = None &&
    test \"\$('$PY' '$work/ref.py' get '$work/none.json' autocorrelation)\" = None"

# ---- plots ---------------------------------------------------------------------------------------
if command -v gnuplot >/dev/null 2>&1; then
    check "--plot FILE.png: a PNG (deviations with confidence bars and the PSD's term lines)" sh -c "
        '$T' analyze '$work/ieee.bin' --format f64le --rate 100 --stat adev,oadev,mdev --psd --plot '$work/dev.png' >/dev/null &&
        head -c 8 '$work/dev.png' | od -An -tx1 | tr -d ' \n' | grep -q '^89504e470d0a1a0a\$'"
    check "--plot FILE.svg, --plot-psd, --plot-acf" sh -c "
        '$T' analyze '$work/gm.bin' --format f64le --rate 100 --plot '$work/dev.svg' --plot-psd '$work/psd.svg' --plot-acf '$work/acf.png' >/dev/null &&
        grep -q '<svg' '$work/dev.svg' && grep -q '<svg' '$work/psd.svg' && test -s '$work/acf.png'"
    check "plots leave no temporary file behind" sh -c "! ls '$work' | grep -q '\\.tmp-'"
    printf '#!/bin/sh\ntee "%s" | exec gnuplot\n' "$work/script.gp" >"$work/gp.sh"; chmod +x "$work/gp.sh"
    check "--plot: bars, labelled axes, grid, and the fitted noise lines N and K (tests/test_cli_plots.sh checks the rest)" sh -c "
        TG8A_GNUPLOT='$work/gp.sh' '$T' analyze '$work/ieee.bin' --format f64le --rate 100 --psd --plot '$work/lines.png' >/dev/null &&
        grep -q 'with yerrorbars' '$work/script.gp' && grep -q \"set xlabel 'averaging time\" '$work/script.gp' &&
        grep -q 'set grid' '$work/script.gp' && grep -q \"title 'N = \" '$work/script.gp' &&
        grep -q \"title 'K = \" '$work/script.gp' &&
        grep -q \"set key title 'bars: 68.27 % confidence'\" '$work/script.gp'"
else
    ok "--plot FILE.png # SKIP gnuplot not installed"
    ok "--plot FILE.svg # SKIP gnuplot not installed"
    ok "plots leave no temporary file behind # SKIP gnuplot not installed"
    ok "--plot: bars, labels, noise lines # SKIP gnuplot not installed"
fi
printf 'old plot\n' >"$work/keep.png"
TG8A_GNUPLOT=/nonexistent/gnuplot "$T" analyze "$work/int.bin" --format i32le --rate 50 --plot "$work/keep.png" >"$work/out.txt" 2>"$work/err.txt"
rc=$?
if [ "$rc" -eq 2 ] && grep -q "tg8a analyze: gnuplot is not installed or not runnable ('/nonexistent/gnuplot'" "$work/err.txt" &&
    [ "$(cat "$work/keep.png")" = "old plot" ] && ! ls "$work" | grep -q '\.tmp-' && grep -q '^oadev' "$work/out.txt"; then
    ok "no gnuplot: exit 2, a clear message, the old FILE untouched, the table still written"
else
    nok "no gnuplot: exit 2, a clear message, the old FILE untouched (exit $rc)"; sed 's/^/# /' "$work/err.txt"
fi
TG8A_GNUPLOT=false "$T" analyze "$work/int.bin" --format i32le --rate 50 --plot "$work/keep.png" >/dev/null 2>"$work/err.txt"
rc=$?
if [ "$rc" -eq 2 ] && grep -q "tg8a analyze: gnuplot failed (exit status 1)" "$work/err.txt" &&
    [ "$(cat "$work/keep.png")" = "old plot" ] && ! ls "$work" | grep -q '\.tmp-'; then
    ok "gnuplot failing: exit 2, the reason, the old FILE untouched"
else
    nok "gnuplot failing: exit 2, the reason, the old FILE untouched (exit $rc)"; sed 's/^/# /' "$work/err.txt"
fi
mkdir "$work/ro"; chmod 555 "$work/ro"
if [ "$(id -u)" -ne 0 ]; then
    "$T" analyze "$work/int.bin" --format i32le --rate 50 --plot "$work/ro/x.png" >/dev/null 2>"$work/err.txt"
    rc=$?
    if [ "$rc" -eq 2 ] && grep -q "cannot write the plot $work/ro/x.png: Permission denied" "$work/err.txt"; then
        ok "unwritable plot directory: exit 2 and the reason"
    else
        nok "unwritable plot directory (exit $rc)"; sed 's/^/# /' "$work/err.txt"
    fi
elif command -v setpriv >/dev/null 2>&1; then
    chmod 755 "$work"; chmod 644 "$work/int.bin"
    setpriv --reuid=65534 --regid=65534 --clear-groups "$T" analyze "$work/int.bin" --format i32le --rate 50 --tmpdir /tmp --plot "$work/ro/x.png" >/dev/null 2>"$work/err.txt"
    rc=$?
    if [ "$rc" -eq 2 ] && grep -q "cannot write the plot $work/ro/x.png: Permission denied" "$work/err.txt"; then
        ok "unwritable plot directory: exit 2 and the reason"
    else
        nok "unwritable plot directory (exit $rc)"; sed 's/^/# /' "$work/err.txt"
    fi
else
    ok "unwritable plot directory # SKIP root without setpriv: permissions do not apply"
fi

# ---- errors (exit 2, nothing on stdout) ------------------------------------------------------------
fails_with() {
    local name=$1 pat=$2; shift 2
    "$T" analyze "$@" >"$work/e.out" 2>"$work/e.err" </dev/null
    local rc=$?
    if [ "$rc" -eq 2 ] && [ ! -s "$work/e.out" ] && grep -q -- "$pat" "$work/e.err"; then
        ok "error: $name"
    else
        nok "error: $name (exit $rc)"; sed 's/^/# /' "$work/e.err"
    fi
}
fails_with "--plot with another extension" "--plot: the file name must end in .png or .svg, not '$work/x.pdf'" "$work/int.bin" --format i32le --rate 50 --plot "$work/x.pdf"
fails_with "--plot-psd without an extension" "--plot-psd: the file name must end in .png or .svg" "$work/int.bin" --format i32le --rate 50 --plot-psd "$work/x"
fails_with "--psd-nfft not a power of two" "--psd-nfft must be a power of two from 16 to 1048576, not '1000'" "$work/int.bin" --format i32le --rate 50 --psd-nfft 1000
fails_with "--psd-nfft longer than the record" "a PSD of nfft 65536 needs 65536 valid samples in a row; the longest run has 40000" "$work/int.bin" --format i32le --rate 50 --psd-nfft 65536
printf '1\n2\nnan\n3\n1\n5\n7\n2\n' >"$work/short.txt"
fails_with "--psd on runs shorter than the smallest nfft" "a PSD of nfft 16 needs 16 valid samples in a row; the longest run has 5" "$work/short.txt" --rate 1 --psd
fails_with "--acf-lags 1" "--acf-lags must be a number of lags from 2" "$work/int.bin" --format i32le --rate 50 --acf-lags 1
fails_with "--acf-lags beyond the record" "--acf-lags must be from 2 to 1048576 and below the longest run of valid samples (40000), not 50000" "$work/int.bin" --format i32le --rate 50 --acf-lags 50000

# ---- progress ---------------------------------------------------------------------------------------
check "progress: drawn on a terminal (pass 1, pass 2, statistics, noise identification, PSD, ACF), then erased" sh -c "
    '$PY' '$work/ref.py' pty '$work/tty.txt' '$T' analyze '$work/ieee.bin' --format f64le --rate 100 --stat oadev,mdev --psd --acf --csv &&
    for s in 'pass 1, reading samples' 'pass 2, counts' 'statistics, one pass per m' 'noise identification' 'PSD' 'autocorrelation'; do
        grep -aq \"tg8a analyze: \$s: \" '$work/tty.txt' || { echo \"no \$s\"; exit 1; }
    done
    tail -c 4 '$work/tty.txt' | od -An -c | grep -q '033'"
check "progress: nothing when stderr is not a terminal" sh -c "
    '$T' analyze '$work/ieee.bin' --format f64le --rate 100 --stat oadev,mdev --psd --acf --csv >/dev/null 2>'$work/notty.txt' &&
    test ! -s '$work/notty.txt'"
echo "1..$n"
