/* The progress line of `tg8a analyze` on stderr: "tg8a analyze: pass 2: 45 %".
 * Shown only when stderr is a terminal (nothing at all otherwise: logs and pipes stay clean),
 * redrawn at most every 0.2 s, and erased at the end of each stage before any other output.
 * The state is this file's: one indicator per process.
 */
#ifndef HOST_CLI_TERM_PROGRESS_H
#define HOST_CLI_TERM_PROGRESS_H

#include "base/progress.h"

/** \brief The terminal progress line as a progress_t for the pipelines. */
progress_t term_progress(void);

/** \brief Forces the indicator on (1) or off (0), or back to "stderr is a terminal" (-1). */
void term_progress_force(int on);

#endif
