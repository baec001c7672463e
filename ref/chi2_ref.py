#!/usr/bin/env python3
"""Reference values of the chi-squared distribution from SciPy, for host/stats/chi2.c's tests.

    python3 ref/chi2_ref.py --out tests/vectors/chi2        (what `make ref` runs)

Writes chi2.vec (text; '#' lines are comments; every number is a Python float.hex()):
    tg8a-chi2 1
    n <count>
    ppf <nu> <p> <x> <src>          x = scipy.stats.chi2.ppf(p, nu)
    cdf <nu> <x> <P> <Q> <src>      P = chi2.cdf(x, nu), Q = chi2.sf(x, nu)
    end
Every value is checked with a 50-digit evaluation of the incomplete gamma function (its series
below x = a + 1, its continued fraction above, in Python's decimal module). src is "scipy" where
SciPy's double agrees with it to 1e-13 relative (the quantile through the density), else
"decimal" and the line carries the correctly rounded 50-digit value: SciPy 1.10's Temme
expansion is off in the far tails of very large edf (P wrong by 0.8 % at nu = 1e7, p = 1e-6).
The grid spans edf 0.5 .. 1e7 (the range `tg8a analyze` meets: a few terms at the largest m to
1e8-sample records at m = 1) and probabilities from 1e-10 to 1 - 1e-6, including both tails of
the 68.3 % interval. tests/test_ref_vectors.sh regenerates the file and compares byte for byte.
"""

import argparse
import math
import os
from decimal import Decimal, getcontext

from scipy.stats import chi2

NUS = [0.5, 0.75, 1.0, 1.5, 2.0, 2.5, 3.0, 4.24, 5.0, 7.09, 10.0, 20.29, 50.0, 100.0, 782.03,
       1e3, 1e4, 1e5, 1e6, 1e7]
ONE_SIGMA = math.erf(1.0 / math.sqrt(2.0))
PS = [1e-10, 1e-6, 1e-3, 0.01, 0.025, 0.05, 0.1, (1.0 - ONE_SIGMA) / 2.0, (1.0 - 0.683) / 2.0,
      0.25, 0.5, 0.75, (1.0 + 0.683) / 2.0, (1.0 + ONE_SIGMA) / 2.0, 0.9, 0.95, 0.975, 0.99,
      0.999, 1.0 - 1e-6]
# cdf points: x = nu + z sqrt(2 nu) (z standard deviations from the mean; those at or below 0
# are left out), and x = nu / 100 (the far lower tail of small edf)
ZS = [-5.0, -2.0, -1.0, -0.5, 0.0, 0.5, 1.0, 2.0, 5.0, 8.0]


getcontext().prec = 50
PI = Decimal("3.14159265358979323846264338327950288419716939937510582097494459230781640628620899"
             "8628034825342117068")
# Bernoulli numbers B_2k for Stirling's series of ln Gamma
BERN = [Decimal(1) / 6, Decimal(-1) / 30, Decimal(1) / 42, Decimal(-1) / 30, Decimal(5) / 66,
        Decimal(-691) / 2730, Decimal(7) / 6, Decimal(-3617) / 510, Decimal(43867) / 798,
        Decimal(-174611) / 330]
TINY = Decimal("1e-45")


def lgamma_dec(a):
    """ln Gamma(a) to ~50 digits: recurrence up to a >= 60, then Stirling's series."""
    shift = Decimal(0)
    while a < 60:
        shift -= a.ln()
        a += 1
    s = (a - Decimal("0.5")) * a.ln() - a + (2 * PI).ln() / 2
    for k, b in enumerate(BERN, 1):
        s += b / (Decimal(2 * k) * (2 * k - 1) * a ** (2 * k - 1))
    return s + shift


def gamma_pq_dec(a, x):
    """(P(a, x), Q(a, x)) in 50-digit decimals."""
    if x == 0:
        return Decimal(0), Decimal(1)
    pref = (a * x.ln() - x - lgamma_dec(a)).exp()
    if x < a + 1:
        term = total = 1 / a
        ap = a
        while term > total * TINY:
            ap += 1
            term *= x / ap
            total += term
        p = total * pref
        return p, 1 - p
    # Lentz's continued fraction for Q
    b = x + 1 - a
    c = 1 / Decimal("1e-300")
    d = 1 / b
    h = d
    i = 0
    while True:
        i += 1
        an = -i * (i - a)
        b += 2
        d = 1 / (an * d + b)
        c = b + an / c
        delta = d * c
        h *= delta
        if abs(delta - 1) < TINY:
            break
    q = h * pref
    return 1 - q, q


def quantile_dec(a, p, x0):
    """x with P(a, x) = p (p < 1/2) or Q(a, x) = 1 - p, by Newton from SciPy's x0."""
    x = Decimal(x0)
    upper = p > 0.5
    target = (1 - Decimal(p)) if upper else Decimal(p)
    for _ in range(60):
        pp, qq = gamma_pq_dec(a, x)
        f = (target - qq) if upper else (pp - target)
        dens = (a * x.ln() - x - lgamma_dec(a)).exp() / x
        step = f / dens
        x -= step
        if abs(step) < x * Decimal("1e-30"):
            break
    return x


def rel(a, b):
    """Relative difference; values that are both below the double range (0 once rounded to a
    double, the far tails of large edf) count as equal."""
    if abs(a) < Decimal("1e-300") and abs(b) < Decimal("1e-300"):
        return Decimal(0)
    return abs(a - b) / abs(b) if b != 0 else abs(a - b)


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--out", required=True, help="directory for chi2.vec")
    out = ap.parse_args().out
    os.makedirs(out, exist_ok=True)
    lines = []
    for nu in NUS:
        a = Decimal(nu) / 2
        for p in PS:
            x = float(chi2.ppf(p, nu))
            exact = 2 * quantile_dec(a, p, x / 2)
            src = "scipy" if rel(Decimal(x), exact) <= Decimal("1e-13") else "decimal"
            if src == "decimal":
                x = float(exact)
            lines.append(f"ppf {nu.hex()} {p.hex()} {x.hex()} {src}")
    for nu in NUS:
        a = Decimal(nu) / 2
        for x in [nu / 100.0] + [nu + z * math.sqrt(2.0 * nu) for z in ZS]:
            if not x > 0.0:
                continue
            pd, qd = gamma_pq_dec(a, Decimal(x) / 2)
            pv, qv = float(chi2.cdf(x, nu)), float(chi2.sf(x, nu))
            ok = rel(Decimal(pv), pd) <= Decimal("1e-13") and rel(Decimal(qv), qd) <= Decimal("1e-13")
            src = "scipy" if ok else "decimal"
            if not ok:
                pv, qv = float(pd), float(qd)
            lines.append(f"cdf {nu.hex()} {x.hex()} {pv.hex()} {qv.hex()} {src}")
    with open(os.path.join(out, "chi2.vec"), "w") as fh:
        fh.write("tg8a-chi2 1\n")
        fh.write("# written by ref/chi2_ref.py from scipy.stats.chi2; do not edit.\n")
        fh.write("# ppf <nu> <p> <x = chi2.ppf(p, nu)> | cdf <nu> <x> <cdf> <sf>, hex floats\n")
        fh.write(f"n {len(lines)}\n")
        fh.write("\n".join(lines) + "\n")
        fh.write("end\n")


if __name__ == "__main__":
    main()
