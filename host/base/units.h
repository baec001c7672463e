/* Rate units the tool knows, and the units of the noise terms in a rate unit.
 * A term is in the record's rate unit u combined with seconds: Q u*s, N u*sqrt(s), B u,
 * K u/sqrt(s), R u/s (docs/DESIGN.md section 4).
 */
#ifndef HOST_BASE_UNITS_H
#define HOST_BASE_UNITS_H

#include <stddef.h>

#include "tg8a_noise.h"

/**
 * \brief Degrees per unit of a rate unit the tool knows (deg/s, deg/h, mdeg/s, rad/s, rad/h,
 *        mrad/s). Returns 0 and *deg_per_unit, or -1 for an unknown unit.
 */
int units_parse(const char *unit, double *deg_per_unit);

/** \brief The unit list for messages. */
#define UNITS_LIST "deg/s, deg/h, mdeg/s, rad/s, rad/h, mrad/s"

/** \brief The unit of a term for a rate unit ("deg/s" -> "deg/s*sqrt(s)" for N). */
void units_term(const char *unit, tg8a_noise_term_t t, char *buf, size_t len);

#endif
