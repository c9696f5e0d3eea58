/* The recursion of astrom.h for one polynomial pair, exported for tests and
 * checks: the same code the kernels inline, at a run-time order. */
#include "astrom.h"

#include <math.h>
#include <stdint.h>

double halfcar_integral(int64_t n, const double *d, const double *e);

/* integral |N(jw)/D(jw)|^2 dw; +inf where D is not Hurwitz, NaN where n is
 * out of range or a pivot is not a number. */
double halfcar_integral(int64_t n, const double *d, const double *e)
{
    hc_routh r;
    int status;
    if (n < 1 || n > HC_ASTROM_MAX_ORDER)
        return NAN;
    status = hc_routh_prepare((int)n, d, &r);
    if (status == HC_ROUTH_BROKEN)
        return NAN;
    if (status == HC_ROUTH_UNSTABLE)
        return INFINITY;
    return hc_routh_integral((int)n, &r, e);
}
