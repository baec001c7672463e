/* The counts to the engine and the library, in blocks; see feed.h. */
#include "analyze/feed.h"

#include <stdio.h>
#include <string.h>

#include "tg8a_sample.h"

int feed_open(feed_t *f, eng_t *eng, tg8a_oct_t *oct, tg8a_rs_t *rs, int rs_now,
              const char *tmpdir, char *msg, size_t msglen)
{
    f->eng = eng;
    f->oct = oct;
    f->rs = rs;
    f->rs_now = rs_now;
    f->n = 0;
    f->with_temp = 0;
    f->n_fed = 0;
    f->n_invalid = 0;
    f->lib_off = 0;
    f->have_spools = 0;
    f->temps.fd = f->no_temp.fd = -1;
    if (rs_now) {
        return 0;
    }
    if (spool_create(&f->temps, tmpdir, msg, msglen) != 0) {
        return -1;
    }
    if (spool_create(&f->no_temp, tmpdir, msg, msglen) != 0) {
        spool_close(&f->temps);
        return -1;
    }
    f->have_spools = 1;
    return 0;
}

/* n counts to the engine and the cascade (and the running statistics, or their spools). */
static int give(feed_t *f, const int32_t *c, const int32_t *tc, size_t n, char *msg,
                size_t msglen)
{
    if (n == 0) {
        return 0;
    }
    if (eng_add_block(f->eng, c, n, msg, msglen) != 0) {
        return -1;
    }
    if (f->lib_off) {
        f->n_fed += n;
        return 0;
    }
    /* no saturation limits are configured, so the cascade rejects nothing; a frozen running
     * statistic reports itself at read-out, as with the single-sample calls */
    if (f->rs_now) {
        (void)tg8a_sample_add_block(f->oct, f->rs, c, tc, n);
    } else {
        (void)tg8a_oct_add_block(f->oct, c, n);
        if (tc != NULL) {
            if (spool_write(&f->temps, tc, n * sizeof *tc, msg, msglen) != 0) {
                return -1;
            }
        } else {
            static const int32_t zeros[FEED_BLOCK];
            for (size_t i = 0; i < n; i++) {
                uint64_t k = f->n_fed + i;
                if (spool_write(&f->no_temp, &k, sizeof k, msg, msglen) != 0) {
                    return -1;
                }
            }
            for (size_t i = 0; i < n; i += FEED_BLOCK) {
                size_t k = n - i < FEED_BLOCK ? n - i : FEED_BLOCK;
                if (spool_write(&f->temps, zeros, k * sizeof *zeros, msg, msglen) != 0) {
                    return -1;
                }
            }
        }
    }
    f->n_fed += n;
    return 0;
}

static int flush(feed_t *f, char *msg, size_t msglen)
{
    size_t n = f->n;
    f->n = 0;
    return give(f, f->c, f->with_temp ? f->t : NULL, n, msg, msglen);
}

int feed_sample(feed_t *f, int32_t c, int has_temp, int32_t tc, char *msg, size_t msglen)
{
    has_temp = has_temp != 0;
    if (f->n == FEED_BLOCK || (f->n > 0 && has_temp != f->with_temp)) {
        if (flush(f, msg, msglen) != 0) {
            return -1;
        }
    }
    f->with_temp = has_temp;
    f->c[f->n] = c;
    f->t[f->n] = tc;
    f->n++;
    return 0;
}

int feed_block(feed_t *f, const int32_t *c, const int32_t *tc, size_t n, char *msg,
               size_t msglen)
{
    if (flush(f, msg, msglen) != 0) {
        return -1;
    }
    return give(f, c, tc, n, msg, msglen);
}

int feed_breaks(feed_t *f, uint64_t invalid, uint64_t gaps, char *msg, size_t msglen)
{
    if (invalid == 0 && gaps == 0) {
        return 0;
    }
    if (flush(f, msg, msglen) != 0) {
        return -1;
    }
    for (uint64_t i = 0; i < invalid; i++) {
        eng_invalid(f->eng);
        if (f->lib_off) {
            continue;
        }
        (void)tg8a_oct_add_invalid(f->oct);
        if (f->rs_now) {
            (void)tg8a_rs_add_invalid(f->rs);
        }
    }
    f->n_invalid += invalid;
    if (gaps > 0) {
        eng_gap(f->eng);
        if (!f->lib_off) {
            (void)tg8a_oct_gap(f->oct);
        }
    }
    return 0;
}

int feed_finish(feed_t *f, char *msg, size_t msglen)
{
    if (flush(f, msg, msglen) != 0) {
        return -1;
    }
    return eng_finish(f->eng, msg, msglen);
}

/* The next sample number without a temperature, or UINT64_MAX after the last. */
static int next_no_temp(spool_reader_t *rd, uint64_t *k, char *msg, size_t msglen)
{
    int r = spool_reader_get(rd, k, sizeof *k, msg, msglen);
    if (r == 0) {
        *k = UINT64_MAX;
    }
    return r < 0 ? -1 : 0;
}

int feed_replay_rs(feed_t *f, char *msg, size_t msglen)
{
    if (f->rs_now || f->lib_off) {
        return 0;
    }
    if (spool_flush(&f->temps, msg, msglen) != 0 || spool_flush(&f->no_temp, msg, msglen) != 0) {
        return -1;
    }
    spool_reader_t rt, rn;
    if (spool_reader_open(&rt, &f->temps, msg, msglen) != 0) {
        return -1;
    }
    if (spool_reader_open(&rn, &f->no_temp, msg, msglen) != 0) {
        spool_reader_close(&rt);
        return -1;
    }
    int rc = -1;
    uint64_t nt;
    if (next_no_temp(&rn, &nt, msg, msglen) != 0) {
        goto out;
    }
    for (uint64_t off = 0; off < f->n_fed; off += FEED_BLOCK) {
        size_t n = f->n_fed - off < FEED_BLOCK ? (size_t)(f->n_fed - off) : FEED_BLOCK;
        if (eng_read(f->eng, off, f->c, n, msg, msglen) != 0) {
            goto out;
        }
        int r = spool_reader_get(&rt, f->t, n * sizeof *f->t, msg, msglen);
        if (r != 1) {
            if (r == 0) {
                snprintf(msg, msglen, "the temperature spool ended early");
            }
            goto out;
        }
        /* runs with a temperature through the block entry, the others one by one */
        size_t a = 0;
        while (a < n) {
            size_t b = nt < off + n ? (size_t)(nt - off) : n;
            (void)tg8a_rs_add_block(f->rs, f->c + a, f->t + a, b - a);
            if (b < n) {
                (void)tg8a_rs_add_rate(f->rs, f->c[b]);
                if (next_no_temp(&rn, &nt, msg, msglen) != 0) {
                    goto out;
                }
                b++;
            }
            a = b;
        }
    }
    for (uint64_t i = 0; i < f->n_invalid; i++) {
        (void)tg8a_rs_add_invalid(f->rs);
    }
    rc = 0;
out:
    spool_reader_close(&rt);
    spool_reader_close(&rn);
    return rc;
}

void feed_close(feed_t *f)
{
    if (f->have_spools) {
        spool_close(&f->temps);
        spool_close(&f->no_temp);
        f->have_spools = 0;
    }
}
