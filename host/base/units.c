/* Rate units the tool knows; see units.h. */
#include "base/units.h"

#include <stdio.h>
#include <string.h>

static const struct {
    const char *name;
    double deg;
} units[] = {
    {"deg/s", 1.0},
    {"deg/h", 1.0 / 3600.0},
    {"mdeg/s", 1e-3},
    {"rad/s", 57.29577951308232},
    {"rad/h", 57.29577951308232 / 3600.0},
    {"mrad/s", 0.05729577951308232},
};

int units_parse(const char *unit, double *deg_per_unit)
{
    for (size_t i = 0; i < sizeof units / sizeof units[0]; i++) {
        if (strcmp(unit, units[i].name) == 0) {
            *deg_per_unit = units[i].deg;
            return 0;
        }
    }
    return -1;
}

void units_term(const char *unit, tg8a_noise_term_t t, char *buf, size_t len)
{
    static const char *const suffix[TG8A_NOISE_TERMS] = {"*s", "*sqrt(s)", "", "/sqrt(s)", "/s"};
    snprintf(buf, len, "%s%s", unit, suffix[t]);
}
