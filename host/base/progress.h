/* Progress of a long computation, reported through a callback the caller supplies.
 * Numeric code (stats/, analyze/) calls progress_report() from its loops every few thousand
 * samples and progress_end() when a stage is over; what is drawn, if anything, is the caller's
 * business (the tool's terminal line is cli/term_progress.h). A zeroed progress_t reports
 * nowhere, so code that needs no progress passes nothing.
 */
#ifndef HOST_BASE_PROGRESS_H
#define HOST_BASE_PROGRESS_H

#include <stddef.h>
#include <stdint.h>

typedef struct {
    /* done of total units of the stage (total 0: unknown, done is shown); NULL: nothing */
    void (*update)(void *ctx, const char *stage, uint64_t done, uint64_t total);
    /* the stage is over: erase whatever was drawn; NULL: nothing */
    void (*end)(void *ctx);
    void *ctx;
} progress_t;

/** \brief Reports stage progress to p (p may be NULL or zeroed: nothing happens). */
static inline void progress_report(const progress_t *p, const char *stage, uint64_t done,
                                   uint64_t total)
{
    if (p != NULL && p->update != NULL) {
        p->update(p->ctx, stage, done, total);
    }
}

/** \brief Ends the current stage of p (p may be NULL or zeroed). */
static inline void progress_end(const progress_t *p)
{
    if (p != NULL && p->end != NULL) {
        p->end(p->ctx);
    }
}

#endif
