/* Chi-squared distribution; see chi2.h. */
#include "stats/chi2.h"

#include <float.h>
#include <math.h>

/* ln(1 + t) - t without cancellation: with u = t / (2 + t), ln(1 + t) = 2 atanh(u) and
 * t = 2u / (1 - u), so ln(1 + t) - t = -2u^2 / (1 - u) + 2 (u^3/3 + u^5/5 + ...); |u| <= 1/3
 * for |t| <= 1/2, so the series converges by a factor of 9 per term. Beyond, log1p(t) - t
 * loses at most a few bits. */
static double log1pmx(double t)
{
    if (fabs(t) > 0.5) {
        return log1p(t) - t;
    }
    double u = t / (2.0 + t), u2 = u * u;
    double term = u * u2, sum = 0.0;
    for (int k = 3; k < 200; k += 2) {
        double add = term / k;
        sum += add;
        if (fabs(add) <= 1e-17 * fabs(sum)) {
            break;
        }
        term *= u2;
    }
    return -2.0 * u2 / (1.0 - u) + 2.0 * sum;
}

/* ln of x^a e^-x / Gamma(a), accurate also for large a near x = a, where a ln x, x and
 * lgamma(a) are each ~1e8 and would cancel: write x = a (1 + t), then
 * a ln x - x - lgamma(a) = a (ln(1+t) - t) + (a ln a - a - lgamma(a)), and the bracket is
 * 0.5 ln(a / 2pi) minus Stirling's series (terms to a^-11: below 1e-15 for a >= 10). */
static double log_prefactor(double a, double x)
{
    if (a < 10.0) {
        return a * log(x) - x - lgamma(a);
    }
    double r = 1.0 / a, r2 = r * r;
    double stirling =
        r * (1.0 / 12.0 -
             r2 * (1.0 / 360.0 -
                   r2 * (1.0 / 1260.0 -
                         r2 * (1.0 / 1680.0 - r2 * (1.0 / 1188.0 - r2 * (691.0 / 360360.0))))));
    return a * log1pmx((x - a) / a) + 0.5 * log(a / (2.0 * M_PI)) - stirling;
}

/* Enough iterations for the series and the fraction: both need O(sqrt(a)) near x = a. */
static int max_iter(double a)
{
    return 200 + (int)(30.0 * sqrt(a));
}

/* P(a, x) by its series, for x < a + 1. */
static double p_series(double a, double x)
{
    double ap = a, del = 1.0 / a, sum = del;
    int n = max_iter(a);
    for (int i = 0; i < n; i++) {
        ap += 1.0;
        del *= x / ap;
        sum += del;
        if (fabs(del) < fabs(sum) * 1e-17) {
            break;
        }
    }
    return sum * exp(log_prefactor(a, x));
}

/* Q(a, x) by Lentz's continued fraction, for x >= a + 1. */
static double q_fraction(double a, double x)
{
    const double tiny = 1e-300;
    double b = x + 1.0 - a, c = 1.0 / tiny, d = 1.0 / b, h = d;
    int n = max_iter(a);
    for (int i = 1; i <= n; i++) {
        double an = -(double)i * ((double)i - a);
        b += 2.0;
        d = an * d + b;
        if (fabs(d) < tiny) {
            d = tiny;
        }
        c = b + an / c;
        if (fabs(c) < tiny) {
            c = tiny;
        }
        d = 1.0 / d;
        double del = d * c;
        h *= del;
        if (fabs(del - 1.0) < 1e-16) {
            break;
        }
    }
    return h * exp(log_prefactor(a, x));
}

double chi2_gamma_p(double a, double x)
{
    if (!(a > 0.0) || !(x >= 0.0) || isinf(a)) {
        return NAN;
    }
    if (x == 0.0) {
        return 0.0;
    }
    if (isinf(x)) {
        return 1.0;
    }
    return x < a + 1.0 ? p_series(a, x) : 1.0 - q_fraction(a, x);
}

double chi2_gamma_q(double a, double x)
{
    if (!(a > 0.0) || !(x >= 0.0) || isinf(a)) {
        return NAN;
    }
    if (x == 0.0) {
        return 1.0;
    }
    if (isinf(x)) {
        return 0.0;
    }
    return x < a + 1.0 ? 1.0 - p_series(a, x) : q_fraction(a, x);
}

double chi2_cdf(double x, double nu)
{
    if (!(nu > 0.0) || isnan(x)) {
        return NAN;
    }
    return x <= 0.0 ? 0.0 : chi2_gamma_p(0.5 * nu, 0.5 * x);
}

/* A rough standard normal quantile (Abramowitz & Stegun 26.2.23, |error| < 4.5e-4): only the
 * starting point of the iteration. */
static double normal_quantile_rough(double p)
{
    double q = p < 0.5 ? p : 1.0 - p;
    double t = sqrt(-2.0 * log(q));
    double z = t - (2.515517 + t * (0.802853 + t * 0.010328)) /
                       (1.0 + t * (1.432788 + t * (0.189269 + t * 0.001308)));
    return p < 0.5 ? -z : z;
}

/* Starting point for P(a, x) = p: Wilson-Hilferty, or the small-x form P ~ x^a / Gamma(a+1)
 * where that is better (small a, lower tail). */
static double start_point(double a, double p)
{
    double nu = 2.0 * a, z = normal_quantile_rough(p);
    double c = 2.0 / (9.0 * nu);
    double w = 1.0 - c + z * sqrt(c);
    double x = w > 0.0 ? 0.5 * nu * w * w * w : 0.0;
    double small = exp((log(p) + lgamma(a + 1.0)) / a);
    if (!(x > 0.0) || (a < 1.0 && small < x) || (small < 0.5 * a && small < x)) {
        x = small;
    }
    return x > 0.0 && isfinite(x) ? x : a;
}

/* Solves P(a, x) = p (or Q(a, x) = q = 1 - p in the upper half, where Q is the accurate one). */
static double gamma_quantile(double a, double p)
{
    const int upper = p > 0.5;
    const double target = upper ? 1.0 - p : p;
    double lo = 0.0, hi = INFINITY;
    double x = start_point(a, p);
    for (int it = 0; it < 400; it++) {
        double f = upper ? target - chi2_gamma_q(a, x) : chi2_gamma_p(a, x) - target;
        if (f == 0.0) {
            return x;
        }
        if (f < 0.0) {
            lo = x; /* P(x) below p: the root is above x */
        } else {
            hi = x;
        }
        /* density of the gamma(a) distribution at x, and its log-derivative */
        double dens = exp(log_prefactor(a, x)) / x;
        double next;
        if (dens > 0.0 && isfinite(dens)) {
            double step = f / dens;
            double curv = (a - 1.0) / x - 1.0;  /* f'' / f' */
            double halley = step / (1.0 - 0.5 * step * curv);
            next = x - (isfinite(halley) && fabs(0.5 * step * curv) < 0.5 ? halley : step);
        } else {
            next = NAN;
        }
        if (!(next > lo && next < hi)) { /* outside the bracket: bisect (geometrically) */
            if (isinf(hi)) {
                next = x > 0.0 ? 2.0 * x : 1.0;
            } else if (lo > 0.0) {
                next = sqrt(lo * hi);
            } else {
                next = 0.5 * hi;
            }
        }
        if (fabs(next - x) <= 4.0 * DBL_EPSILON * x) {
            return next;
        }
        if (isfinite(hi) && hi - lo <= 4.0 * DBL_EPSILON * hi) {
            return 0.5 * (lo + hi);
        }
        x = next;
    }
    return x;
}

double chi2_ppf(double p, double nu)
{
    if (!(nu > 0.0) || isinf(nu) || !(p >= 0.0 && p <= 1.0)) {
        return NAN;
    }
    if (p == 0.0) {
        return 0.0;
    }
    if (p == 1.0) {
        return INFINITY;
    }
    return 2.0 * gamma_quantile(0.5 * nu, p);
}

int chi2_interval(double dev, double nu, double conf, double *lo, double *hi)
{
    *lo = *hi = NAN;
    if (!(nu > 0.0) || !isfinite(nu) || !(conf > 0.0 && conf < 1.0) || !isfinite(dev)) {
        return -1;
    }
    double a = 0.5 * (1.0 - conf);
    double q_hi = chi2_ppf(1.0 - a, nu), q_lo = chi2_ppf(a, nu);
    if (!(q_hi > 0.0) || !(q_lo > 0.0)) {
        return -1;
    }
    *lo = dev * sqrt(nu / q_hi);
    *hi = dev * sqrt(nu / q_lo);
    return 0;
}
