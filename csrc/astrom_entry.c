/* The recursion of astrom.h for one polynomial pair, exported for tests and
 * checks: the same code the kernels inline (as the plain kernels run it,
 * without fma), at a run-time order. */
#include "astrom.h"

#include <math.h>
#include <stdint.h>

#include "halfcar_api.h"

/* The kernels' bound on every coefficient (magnitude.py, ASTROM_EXPONENT). */
static int hc_representable(double x)
{
    const double a = fabs(x);
    return x == 0.0 || (a >= 0x1p-330 && a <= 0x1p330);
}

/* integral |N(jw)/D(jw)|^2 dw; +inf where D is not Hurwitz, NaN where n is
 * out of range, a coefficient is outside 2^-330 .. 2^330 (and not 0), or a
 * pivot is not a number. */
double halfcar_integral(int64_t n, const double *d, const double *e)
{
    hc_routh r;
    hc_flag status;
    if (n < 1 || n > HC_ASTROM_MAX_ORDER)
        return NAN;
    for (int64_t k = 0; k <= n; k++)
        if (!hc_representable(d[k]) || (k < n && !hc_representable(e[k])))
            return NAN;
    status = hc_routh_prepare((int)n, 0, d, &r);
    if (status == HC_ROUTH_BROKEN)
        return NAN;
    if (status == HC_ROUTH_UNSTABLE)
        return INFINITY;
    return hc_routh_integral((int)n, 0, &r, e);
}
