/* Definitions shared by the hand-written and the generated C of halfcar. */
#ifndef HC_COMMON_H
#define HC_COMMON_H

#include <math.h>
#include <stdint.h>

#define HC_PI 3.14159265358979323846

/* Numpy allows at most 64 dimensions. */
#define HC_MAX_NDIM 64

/* A mean square is >= 0 or +inf; anything else (NaN, -0 excluded, or a
 * negative value from overflow or rounding) is reported as NaN so that it
 * can never pass for a plausible number. */
static inline double hc_mean_square_or_nan(double value)
{
    return (value >= 0.0 && value < INFINITY) ? value : NAN;
}

#endif
