/* Host throughput of the octave cascade against the memory-bound limit (make bench).
 *
 *     bench FILE CHANNELS CHANNEL [REPEATS]
 *
 * Reads little-endian int16 samples (CHANNELS interleaved, CHANNEL selected) into an int32
 * buffer, then times, best of REPEATS (default 3) in thread CPU time (CLOCK_THREAD_CPUTIME_ID: the
 * machine is shared, and the CPU time of this one thread is what other processes disturb least):
 *   sum        a plain summation loop over the buffer (what reading the samples costs at least)
 *   add_block  tg8a_oct_init + tg8a_oct_add_block over the buffer in DMA-sized blocks of 4096
 *   add        tg8a_oct_init + one tg8a_oct_add call per sample
 * and prints "B <key> <value>" lines: samples, and seconds and samples/s of each. The library is
 * compiled into this binary with the TG8A_OCT_PHASES of the build (target.mk builds one per P).
 */
#include "tg8a_octave.h"

#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <time.h>

#define BLOCK 4096u

static double now(void)
{
    struct timespec ts;
    clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
    return (double)ts.tv_sec + 1e-9 * (double)ts.tv_nsec;
}

static int32_t *load(const char *path, unsigned channels, unsigned channel, size_t *n)
{
    FILE *f = fopen(path, "rb");
    if (f == NULL) {
        perror(path);
        return NULL;
    }
    if (fseek(f, 0, SEEK_END) != 0) {
        perror(path);
        fclose(f);
        return NULL;
    }
    long bytes = ftell(f);
    rewind(f);
    size_t frames = bytes > 0 ? (size_t)bytes / (2u * channels) : 0u;
    int32_t *buf = malloc((frames ? frames : 1u) * sizeof *buf);
    unsigned char *frame = malloc(2u * channels);
    if (buf == NULL || frame == NULL) {
        fprintf(stderr, "bench: out of memory for %zu samples\n", frames);
        free(buf);
        free(frame);
        fclose(f);
        return NULL;
    }
    for (size_t i = 0; i < frames; i++) {
        if (fread(frame, 2u, channels, f) != channels) {
            fprintf(stderr, "bench: %s: short read at frame %zu\n", path, i);
            free(buf);
            free(frame);
            fclose(f);
            return NULL;
        }
        unsigned lo = frame[2u * channel], hi = frame[2u * channel + 1u];
        buf[i] = (int32_t)(int16_t)(uint16_t)(lo | hi << 8);
    }
    free(frame);
    fclose(f);
    *n = frames;
    return buf;
}

static tg8a_oct_t state;
static volatile int64_t sink;

int main(int argc, char **argv)
{
    if (argc < 4) {
        fprintf(stderr, "usage: bench FILE CHANNELS CHANNEL [REPEATS]\n");
        return 2;
    }
    unsigned channels = (unsigned)strtoul(argv[2], NULL, 10);
    unsigned channel = (unsigned)strtoul(argv[3], NULL, 10);
    int repeats = argc > 4 ? atoi(argv[4]) : 3;
    if (channels == 0u || channel >= channels || repeats < 1) {
        fprintf(stderr, "bench: bad CHANNELS/CHANNEL/REPEATS\n");
        return 2;
    }
    size_t n = 0;
    int32_t *buf = load(argv[1], channels, channel, &n);
    if (buf == NULL) {
        return 1;
    }
    if (n == 0u) {
        fprintf(stderr, "bench: %s holds no samples\n", argv[1]);
        free(buf);
        return 1;
    }
    double best_sum = 1e300, best_block = 1e300, best_add = 1e300;
    int errors = 0;
    for (int r = 0; r < repeats; r++) {
        double t0 = now();
        int64_t s = 0;
        for (size_t i = 0; i < n; i++) {
            s += buf[i];
        }
        sink = s;
        double t1 = now();
        best_sum = t1 - t0 < best_sum ? t1 - t0 : best_sum;

        t0 = now();
        errors += tg8a_oct_init(&state, NULL) != TG8A_OK;
        for (size_t i = 0; i < n; i += BLOCK) {
            size_t k = n - i < BLOCK ? n - i : BLOCK;
            errors += tg8a_oct_add_block(&state, buf + i, k) != TG8A_OK;
        }
        t1 = now();
        best_block = t1 - t0 < best_block ? t1 - t0 : best_block;

        t0 = now();
        errors += tg8a_oct_init(&state, NULL) != TG8A_OK;
        for (size_t i = 0; i < n; i++) {
            errors += tg8a_oct_add(&state, buf[i]) != TG8A_OK;
        }
        t1 = now();
        best_add = t1 - t0 < best_add ? t1 - t0 : best_add;
    }
    /* a read-out, so that the work cannot be optimised away and the run is checked */
    tg8a_oct_point_t p;
    errors += tg8a_oct_get(&state, 0u, TG8A_EST_AVAR_P, &p) != TG8A_OK;
    printf("B phases %d\nB samples %zu\nB sum_s %.6f\nB add_block_s %.6f\nB add_s %.6f\n",
           TG8A_OCT_PHASES, n, best_sum, best_block, best_add);
    printf("B sum_sps %.0f\nB add_block_sps %.0f\nB add_sps %.0f\nB avar_p_level0 %.17g\n",
           (double)n / best_sum, (double)n / best_block, (double)n / best_add, p.var);
    printf("B errors %d\n", errors);
    free(buf);
    return errors != 0;
}
