#!/usr/bin/env python3
"""NumPy reference of the confidence intervals of `tg8a analyze` (reference only, never linked).

Equivalent degrees of freedom (edf):
  * adev, oadev, mdev, tdev, hdev, ohdev: Greenhall & Riley, "Uncertainty of stability variances
    based on finite differences", 35th PTTI (2003). N phase points, noise exponent alpha (S_y ~
    f^alpha), difference order d (2 Allan, 3 Hadamard), filter factor F (m unmodified, 1 modified),
    stride factor S (m overlapped, 1 non-overlapped):
        L = m/F + m d,  M = 1 + floor(S (N - L) / m),  J = min(M, (d+1) S)
        BasicSum = sz(0)^2 + (1 - J/M) sz(J/S)^2 + 2 sum_{j=1}^{J-1} (1 - j/M) sz(j/S)^2
        edf = sz(0)^2 M / BasicSum
        sz(t) = sum_{k=-d}^{d} (-1)^k C(2d, d+k) sx(t+k)
        sx(t) = F^2 (2 sw(t) - sw(t - 1/F) - sw(t + 1/F)),  or sw(t; alpha + 2) for F = infinity
        sw(t): alpha 2: -|t|; 1: t^2 ln|t|; 0: |t|^3; -1: t^4 ln|t|; -2: |t|^5; -3: t^6 ln|t|;
               -4: |t|^7 (the log forms are 0 at t = 0)
    An unmodified variance with m (d+1) > 100 uses F = infinity (the paper's J_max = 100; it moves
    Stable32's oadev limits of PHASE.DAT at m = 64, 128 by 2e-3 into agreement); only for
    alpha <= 0, where sw(t; alpha + 2) exists -- white and flicker PM keep F = m.
    The sums here are direct (every term, math.fsum): the C code's large-J quadrature is checked
    against them.
  * totdev: NIST SP 1065 section 5.2.11, edf = b T/tau - c with T/tau = L/m (L rate samples):
    white FM b = 1.50, c = 0; flicker FM 1.17, 0.22; random walk FM 0.93, 0.36. The table has no
    PM rows: for alpha > 0 the oadev edf is used; alpha < -2 takes the random walk FM row.

    python3 ref/ci_ref.py --out tests/vectors/ci     writes edf.vec (what `make ref` runs)
    python3 ref/ci_ref.py --selftest                 edf and limits against Stable32's tables

edf.vec format (text; '#' lines are comments):
    tg8a-edf 1
    n <count>
    <statistic> <alpha> <m> <L> <edf as a hex float>      (L = rate samples = N - 1)
    end
"""

import argparse
import math
import os
import sys

import numpy as np

STATS = {  # d, modified, overlapped
    "adev": (2, False, False), "oadev": (2, False, True), "mdev": (2, True, True),
    "tdev": (2, True, True), "hdev": (3, False, False), "ohdev": (3, False, True)}
J_MAX = 100


def sw(t, alpha):
    t = np.abs(np.asarray(t, dtype=float))
    with np.errstate(divide="ignore", invalid="ignore"):
        lg = np.where(t > 0, np.log(np.where(t > 0, t, 1.0)), 0.0)
    return {2: -t, 1: t * t * lg, 0: t ** 3, -1: t ** 4 * lg, -2: t ** 5,
            -3: t ** 6 * lg, -4: t ** 7}[alpha]


def sx(t, F, alpha):
    """F^2 times the second difference of sw with step h = 1/F. For flicker PM (alpha 1) at
    |t| > 2h it is rewritten without the F^2 eps cancellation of the plain difference:
    (t+h)^2 ln(t+h) + (t-h)^2 ln(t-h) - 2 t^2 ln t
        = t^2 log1p(-h^2/t^2) + h^2 ln(t^2 - h^2) + 4 t h atanh(h/t)   (t > h)."""
    if math.isinf(F):
        return sw(t, alpha + 2)
    h = 1.0 / F
    plain = F * F * (2 * sw(t, alpha) - sw(t - h, alpha) - sw(t + h, alpha))
    if alpha != 1:
        return plain
    t = np.abs(np.asarray(t, dtype=float))
    far = t > 2 * h
    tf = np.where(far, t, 1.0)
    with np.errstate(divide="ignore", invalid="ignore"):
        d2 = tf * tf * np.log1p(-(h / tf) ** 2) + h * h * np.log(tf * tf - h * h) + \
            4 * tf * h * np.arctanh(h / tf)
    return np.where(far, -F * F * d2, plain)


def sz(t, F, alpha, d):
    t = np.asarray(t, dtype=float)
    return sum((-1) ** k * math.comb(2 * d, d + k) * sx(t + k, F, alpha) for k in range(-d, d + 1))


def gr_edf(alpha, d, m, F, S, N):
    """Greenhall & Riley's edf with the filter factor F used in L (m or 1) and in sx (may be inf)."""
    Fl = m if (math.isinf(F) or F == m) else F
    L = m / Fl + m * d
    if N < L:
        return float("nan")
    M = 1 + math.floor(S * (N - L) / m)
    J = min(M, (d + 1) * S)
    s0 = float(sz(0.0, F, alpha, d)) ** 2
    j = np.arange(1, J, dtype=float)
    inner = (1.0 - j / M) * sz(j / S, F, alpha, d) ** 2
    total = math.fsum([s0, (1.0 - J / M) * float(sz(J / S, F, alpha, d)) ** 2,
                       2.0 * math.fsum(inner.tolist())])
    return s0 * M / total


def edf(stat, alpha, m, L):
    """edf of a statistic at m for one segment of L rate samples (N = L + 1 phase points)."""
    N = L + 1
    if stat == "totdev":
        if alpha == 2:
            return (N + 1) * (N - 2 * m) / (2 * (N - m))
        if alpha == 1:
            return math.exp(math.sqrt(math.log((N - 1) / (2 * m)) *
                                      math.log((2 * m + 1) * (N - 1) / 4)))
        b, c = {0: (1.50, 0.0), -1: (1.17, 0.22)}.get(alpha, (0.93, 0.36))
        return b * L / m - c
    d, modified, over = STATS[stat]
    F = 1 if modified else m
    if not modified and m * (d + 1) > J_MAX and alpha <= 0:
        F = math.inf
    return gr_edf(alpha, d, m, F, m if over else 1, N)


def vectors():
    """The edf.vec grid: every statistic and alpha, small and large m, both F regimes (m = 33, 34
    straddle J_MAX for d = 2; 25, 26 for d = 3), and J up to ~1.3e5 (past the C code's direct-sum
    limit of 2^14 terms)."""
    cases = []
    sizes = [(1, 1000), (2, 1000), (4, 1000), (16, 1000), (25, 1000), (26, 1000), (33, 1000),
             (34, 1000), (128, 1000), (300, 1000), (3000, 100000), (20000, 100000),
             (32768, 200000)]
    for stat in ("adev", "oadev", "mdev", "tdev", "hdev", "ohdev", "totdev"):
        d = STATS.get(stat, (2,))[0]
        for alpha in range(2, 1 - 2 * d, -1):
            for m, L in sizes:
                v = edf(stat, alpha, m, L)
                if math.isfinite(v):
                    cases.append((stat, alpha, m, L, v))
    return cases


def write_vectors(out):
    os.makedirs(out, exist_ok=True)
    cases = vectors()
    with open(os.path.join(out, "edf.vec"), "w") as f:
        f.write("tg8a-edf 1\n")
        f.write("# written by ref/ci_ref.py (Greenhall & Riley 2003, direct sums; totdev NIST SP "
                "1065); do not edit.\n")
        f.write("# <statistic> <alpha> <m> <L rate samples> <edf, hex float>\n")
        f.write(f"n {len(cases)}\n")
        for stat, alpha, m, L, v in cases:
            f.write(f"{stat} {alpha} {m} {L} {float(v).hex()}\n")
        f.write("end\n")


# ------------------------------------------------------------------ noise identification

def lag1_alpha(z, dmax, phase):
    """Riley & Greenhall's lag-1 autocorrelation identification of an already averaged (frequency)
    or decimated (phase) series: detrend (linear / quadratic), then difference until
    delta = r1 / (1 + r1) < 0.25 or d = dmax; p = -2 (delta + d); alpha = round(p) (+2 for
    phase)."""
    t = np.arange(len(z))
    z = z - np.polyval(np.polyfit(t, z, 2 if phase else 1), t)
    d = 0
    while True:
        c = z - z.mean()
        r1 = float(np.dot(c[:-1], c[1:]) / np.dot(c, c))
        delta = r1 / (1 + r1)
        if delta < 0.25 or d >= dmax:
            return math.floor(-2 * (delta + d) + (2 if phase else 0) + 0.5)
        z = np.diff(z)
        d += 1


def b1_theory(N, mu):
    if mu == 2:
        return N * (N + 1) / 6.0
    if mu == 1:
        return N / 2.0
    if mu == 0:
        return N * math.log(N) / (2 * (N - 1) * math.log(2))
    if mu == -1:
        return 1.0
    return (N * N - 1) / (1.5 * N * (N - 1))


def b1_mu(b1, N):
    for mu in (2, 1, 0, -1):
        hi, lo = b1_theory(N, mu), b1_theory(N, mu - 1)
        if b1 > (0.5 * (hi + lo) if mu == 2 else math.sqrt(hi * lo)):
            return mu
    return -2


def mvar_of(y, m):
    """Modified Allan variance of the rate record y at m (SP 1065), for R(n)."""
    x = np.concatenate([[0.0], np.cumsum(y)])
    d = x[2 * m:] - 2 * x[m:-m] + x[:-2 * m]
    c = np.concatenate([[0.0], np.cumsum(d)])
    s = c[m:] - c[:-m]
    return float(np.mean(s ** 2) / (2.0 * m ** 4))


def rn_alpha(rn, m):
    """R(n) = MVAR/AVAR against 1/m (white PM), 3.37/(1.04 + 3 ln(pi m)) (flicker PM), 1/2
    (white FM), boundaries at the geometric means."""
    wpm, fpm, wfm = 1.0 / m, 3.37 / (1.04 + 3 * math.log(math.pi * m)), 0.5
    if not wpm < fpm < wfm:
        return 1
    if rn <= math.sqrt(wpm * fpm):
        return 2
    return 1 if rn <= math.sqrt(fpm * wfm) else 0


def noise_alpha(y, m, stat, n_terms, phase=False):
    """alpha of a statistic at m for the rate record y (one segment): lag-1 with 30 points or
    more, else B1 (N: the terms of adev/hdev, the samples for the overlapped statistics) with
    R(n) deciding mu = -2."""
    n = len(y) // m
    dmax = 3 if stat in ("hdev", "ohdev") else 2
    blocks = y[: n * m].reshape(n, m).sum(axis=1)
    if phase:
        x = np.concatenate([[0.0], np.cumsum(y)])
        z = x[:: m][: n + 1]
    else:
        z = blocks
    if len(z) >= 30:
        a = lag1_alpha(z, dmax, phase)
    else:
        s2 = np.var(blocks, ddof=1)
        av = np.mean(np.diff(blocks) ** 2) / 2
        mu = b1_mu(s2 / av, n_terms if stat in ("adev", "hdev") else len(y))
        a = -1 - mu if mu > -2 else rn_alpha(mvar_of(y, m) / (av / (m * m)), m)
    lo = -2 if dmax == 2 else -4
    return max(lo, min(2, a))


# ---------------------------------------------------------------------------- self-test

def chi2_limits(dev, nu, p):
    from scipy.stats import chi2
    a = (1 - p) / 2
    return dev * math.sqrt(nu / chi2.ppf(1 - a, nu)), dev * math.sqrt(nu / chi2.ppf(a, nu))


def read_s32(path):
    rows = []
    for line in open(path):
        if line.startswith("#") or not line.strip():
            continue
        f = line.split()
        rows.append((int(f[0]), int(f[2]), int(f[3]), float(f[4]), float(f[5]), float(f[6])))
    return rows


def selftest():
    here = os.path.dirname(os.path.abspath(__file__))
    s32 = os.path.join(here, "..", "tests", "data", "stable32")
    bad = 0
    for p in (0.683, math.erf(1 / math.sqrt(2))):
        worst = 0.0
        for stat in ("adev", "oadev", "mdev", "tdev", "hdev", "ohdev", "totdev"):
            for m, n, alpha, lo, s, hi in read_s32(f"{s32}/phasedat/phase_dat_{stat}_octave.txt"):
                clo, chi = chi2_limits(s, edf(stat, alpha, m, 1000), p)
                worst = max(worst, abs(clo / lo - 1), abs(chi / hi - 1))
        print(f"PHASE.DAT limits with p = {p:.10g}: worst relative error {worst:.2e}")
        bad += worst > 1e-3
    ocxo = np.array([float(v) for v in open(f"{s32}/ocxo/ocxo_frequency.txt")
                     if v.strip() and not v.startswith("#")])
    ocxo = (ocxo - 1e7) / 1e7
    for stat in ("adev", "oadev", "mdev", "tdev", "hdev", "ohdev", "totdev"):
        rows = read_s32(f"{s32}/ocxo/{stat}_octave.txt")
        got = [noise_alpha(ocxo, m, stat, n) for m, n, *_ in rows]
        # all rows but the two documented in host/stats/noiseid.h (adev, hdev at m = 2048)
        ok = all(g == r[2] for g, r in zip(got, rows)
                 if not (stat in ("adev", "hdev") and r[0] == 2048))
        print(f"OCXO {stat}: alpha {got} vs Stable32 {[r[2] for r in rows]}")
        bad += not ok
    return bad == 0


if __name__ == "__main__":
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--out", help="directory for edf.vec")
    ap.add_argument("--selftest", action="store_true")
    a = ap.parse_args()
    if a.selftest:
        sys.exit(0 if selftest() else 1)
    if not a.out:
        ap.error("--out DIR or --selftest")
    write_vectors(a.out)
