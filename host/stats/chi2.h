/* Chi-squared distribution for the confidence intervals of `tg8a analyze`: the regularised
 * incomplete gamma functions (series below x = a + 1, Lentz's continued fraction above), the
 * distribution function and its inverse (a safeguarded Halley iteration from a Wilson-Hilferty
 * start, bracketed, with bisection as the fallback). Written for edf from 0.1 to 1e8; checked
 * against scipy.stats.chi2 (tests/vectors/chi2, ref/chi2_ref.py).
 */
#ifndef HOST_STATS_CHI2_H
#define HOST_STATS_CHI2_H

/**
 * \brief Regularised lower incomplete gamma P(a, x) = gamma(a, x) / Gamma(a), a > 0, x >= 0.
 *        NaN for arguments outside that domain.
 */
double chi2_gamma_p(double a, double x);

/** \brief Regularised upper incomplete gamma Q(a, x) = 1 - P(a, x), computed directly. */
double chi2_gamma_q(double a, double x);

/** \brief Chi-squared distribution function P(X <= x) for nu > 0 degrees of freedom. */
double chi2_cdf(double x, double nu);

/**
 * \brief The p-quantile of the chi-squared distribution with nu > 0 degrees of freedom
 *        (0 < p < 1; 0 at p = 0, +inf at p = 1, NaN outside or for nu <= 0).
 */
double chi2_ppf(double p, double nu);

/**
 * \brief The chi-squared confidence interval of a deviation dev with edf nu at confidence
 *        conf (0 < conf < 1): lo = dev sqrt(nu / chi2_ppf((1 + conf)/2, nu)),
 *        hi = dev sqrt(nu / chi2_ppf((1 - conf)/2, nu)). Returns 0, or -1 (NaN limits) when
 *        nu or conf is out of range.
 */
int chi2_interval(double dev, double nu, double conf, double *lo, double *hi);

#endif
