/* Kalibr imu.yaml gyroscope keys; see kalibr.h. */
#include "report/kalibr.h"

#include <errno.h>
#include <math.h>
#include <stdio.h>
#include <string.h>
#include <unistd.h>

#include "analyze/anstats.h"
#include "base/units.h"
#include "base/util.h"

int kalibr_write(const char *path, const an_data_t *d, const char *input, char *msg,
                 size_t msglen)
{
    double dpu = 0.0;
    if (units_parse(d->unit, &dpu) != 0) {
        util_errf(msg, msglen, "the rate unit '%s' is not an angular rate (%s)", d->unit,
                  UNITS_LIST);
        return -1;
    }
    const double rad = tg8a_noise_deg_to_rad(dpu); /* radians per unit */
    const an_noise_t *z = &d->noise;
    if (!z->computed || z->status != TG8A_OK) {
        util_errf(msg, msglen, "no noise terms (the record has no octave point)");
        return -1;
    }
    const tg8a_noise_est_t *n = &z->fit.term[TG8A_NOISE_N];
    const tg8a_noise_est_t *k = &z->fit.term[TG8A_NOISE_K];
    if (!n->observed || !k->observed) {
        char a[160] = "", b[160] = "";
        if (!n->observed) {
            util_errf(a, sizeof a,
                      "the angle random walk (gyroscope_noise_density) is not observed: at most "
                      "%.4g rad/s/sqrt(Hz)",
                      n->bound * rad);
        }
        if (!k->observed) {
            util_errf(b, sizeof b,
                      "the rate random walk (gyroscope_random_walk) is not observed: at most "
                      "%.4g rad/s^2/sqrt(Hz)%s",
                      k->bound * rad, " (a longer record shows it)");
        }
        util_errf(msg, msglen, "%s%s%s; %s not written", a, a[0] && b[0] ? "; " : "", b, path);
        return -1;
    }
    char tmp[4200];
    util_errf(tmp, sizeof tmp, "%s.tmp%ld", path, (long)getpid());
    FILE *f = fopen(tmp, "w");
    if (f == NULL) {
        util_errf(msg, msglen, "cannot create %s: %s", tmp, strerror(errno));
        return -1;
    }
    double nlo, nhi, klo, khi;
    an_term_interval(n, &nlo, &nhi);
    an_term_interval(k, &klo, &khi);
    char nu[48], ku[48];
    units_term(d->unit, TG8A_NOISE_N, nu, sizeof nu);
    units_term(d->unit, TG8A_NOISE_K, ku, sizeof ku);
    const char *in = (input == NULL || strcmp(input, "-") == 0) ? "stdin" : input;
    fprintf(f, "# Gyroscope noise for Kalibr (imu.yaml keys), written by tg8a analyze.\n");
    fprintf(f, "# Input: %s, %llu rate samples at %.10g Hz (%.6g s), rate unit %s.\n", in,
            (unsigned long long)d->n_rate, d->rate_hz, (double)d->n_rate * d->tau0, d->unit);
    fprintf(f, "# Source: weighted NNLS fit of the IEEE 952 model to the P-phase octave Allan\n");
    fprintf(f, "# curve of the tg8a library's cascade (%zu points, tau %.4g .. %.4g s).\n",
            z->n_points, z->pts[0].tau, z->pts[z->n_points - 1].tau);
    fprintf(f, "#   N = %.6g %s, about 95 %% interval [%.6g, %.6g]\n", n->value, nu, nlo, nhi);
    fprintf(f, "#   K = %.6g %s, about 95 %% interval [%.6g, %.6g]\n", k->value, ku, klo, khi);
    fprintf(f, "# gyroscope_noise_density = N in rad/s/sqrt(Hz) (continuous time);\n");
    fprintf(f, "# gyroscope_random_walk = K in rad/s^2/sqrt(Hz).\n");
    fprintf(f, "# Not measured here: accelerometer_noise_density, accelerometer_random_walk and\n");
    fprintf(f, "# rostopic; add them for your IMU.\n\n");
    fprintf(f, "gyroscope_noise_density: %.9e   # rad/s/sqrt(Hz)\n", n->value * rad);
    fprintf(f, "gyroscope_random_walk: %.9e     # rad/s^2/sqrt(Hz)\n", k->value * rad);
    fprintf(f, "update_rate: %.10g                # Hz\n", d->rate_hz);
    int bad = ferror(f);
    if (fclose(f) != 0 || bad) {
        util_errf(msg, msglen, "cannot write %s: %s", tmp, strerror(errno));
        unlink(tmp);
        return -1;
    }
    if (rename(tmp, path) != 0) {
        util_errf(msg, msglen, "cannot rename %s to %s: %s", tmp, path, strerror(errno));
        unlink(tmp);
        return -1;
    }
    return 0;
}
