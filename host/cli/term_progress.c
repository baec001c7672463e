/* The terminal progress line; see term_progress.h. */
#include "cli/term_progress.h"

#include <stdio.h>
#include <string.h>
#include <time.h>
#include <unistd.h>

static int enabled = -1; /* -1: not decided yet */
static int forced = -1;
static int drawn;
static double last;
static char last_stage[64];

static double now(void)
{
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return (double)ts.tv_sec + 1e-9 * (double)ts.tv_nsec;
}

static int on(void)
{
    if (forced >= 0) {
        return forced;
    }
    if (enabled < 0) {
        enabled = isatty(STDERR_FILENO) ? 1 : 0;
    }
    return enabled;
}

void term_progress_force(int v)
{
    forced = v < 0 ? -1 : (v != 0);
}

static void update(void *ctx, const char *stage, uint64_t done, uint64_t total)
{
    (void)ctx;
    if (!on()) {
        return;
    }
    double t = now();
    int same = strncmp(stage, last_stage, sizeof last_stage - 1) == 0;
    if (same && drawn && t - last < 0.2) {
        return;
    }
    last = t;
    snprintf(last_stage, sizeof last_stage, "%s", stage);
    if (total > 0) {
        double pct = 100.0 * (double)done / (double)total;
        fprintf(stderr, "\rtg8a analyze: %s: %3.0f %%   ", stage, pct > 100.0 ? 100.0 : pct);
    } else {
        fprintf(stderr, "\rtg8a analyze: %s: %llu   ", stage, (unsigned long long)done);
    }
    fflush(stderr);
    drawn = 1;
}

static void end(void *ctx)
{
    (void)ctx;
    if (drawn) {
        fputs("\r\033[K", stderr);
        fflush(stderr);
        drawn = 0;
    }
    last_stage[0] = '\0';
}

progress_t term_progress(void)
{
    progress_t p = {update, end, NULL};
    return p;
}
