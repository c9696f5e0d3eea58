/* Routh-Hurwitz stability test of a real polynomial, without division.
 *
 * D(s) = d[0] s^n + d[1] s^(n-1) + ... + d[n] with d[0] > 0 is Hurwitz (every
 * root in the open left half-plane) iff the first column of its Routh array
 * is positive.  This is the fraction-free array: each new row is
 *   R_(k+1)[j] = R_k[0] R_(k-1)[j+1] - R_(k-1)[0] R_k[j+1],
 * the usual row times a positive factor as long as the earlier pivots are
 * positive, so the signs of the first column are those of the Hurwitz
 * determinants Delta_k, which the mean-square closed form needs positive.
 * No branch either: with n a compile-time constant the loops unroll, and the
 * test vectorises inside the block kernels.  Zero or NaN anywhere in the
 * first column means not Hurwitz.
 */
#ifndef HC_HURWITZ_H
#define HC_HURWITZ_H

#include "hc_common.h"

#define HC_MAX_ORDER 16

/* 1 where D(s) is Hurwitz, else 0.  The arguments' magnitudes are bounded
 * (admissible.h), so no entry of the array overflows or underflows: d[0] is
 * a product of positive parameters and positive, and a zero pivot is a true
 * zero (or rounding at the stability boundary), never an underflow. */
static inline hc_flag hc_is_hurwitz(int n, const double *d)
{
    double upper[HC_MAX_ORDER / 2 + 1];
    double lower[HC_MAX_ORDER / 2 + 1];
    const int width = n / 2 + 1;
    hc_flag stable = (n >= 1) & (n <= HC_MAX_ORDER) & (d[0] > 0.0);
    for (int j = 0; j < width; j++) {
        upper[j] = 2 * j <= n ? d[2 * j] : 0.0;
        lower[j] = 2 * j + 1 <= n ? d[2 * j + 1] : 0.0;
    }
    for (int row = 1; row <= n; row++) {
        const double pivot = lower[0], lead = upper[0];
        stable &= pivot > 0.0;
        for (int j = 0; j + 1 < width; j++) {
            const double next = pivot * upper[j + 1] - lead * lower[j + 1];
            upper[j] = lower[j];
            lower[j] = next;
        }
        upper[width - 1] = lower[width - 1];
        lower[width - 1] = 0.0;
    }
    return stable;
}

#endif
