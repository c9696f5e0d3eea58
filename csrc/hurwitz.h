/* Routh-Hurwitz stability test of a monic real polynomial.
 *
 * D(s) = s^n + b[0] s^(n-1) + ... + b[n-1] is Hurwitz (every root in the open
 * left half-plane) iff the first column of its Routh array is positive.  That
 * column is Delta_k / Delta_(k-1) of the Hurwitz determinants, so this is the
 * same test as "every leading Hurwitz minor > 0" that the mean-square formula
 * (paper Eq. 16 and its general-order form) needs, with no determinant.  Zero
 * or NaN anywhere in the column means not Hurwitz.
 */
#ifndef HC_HURWITZ_H
#define HC_HURWITZ_H

#include "hc_common.h"

#define HC_MAX_ORDER 16

static inline int hc_is_hurwitz(int n, const double *b)
{
    /* Two rows of the Routh array, from the coefficients 1, b[0], b[1], ... */
    double upper[HC_MAX_ORDER / 2 + 2] = {0};
    double lower[HC_MAX_ORDER / 2 + 2] = {0};
    int width = n / 2 + 1;
    if (n < 1 || n > HC_MAX_ORDER)
        return 0;
    for (int j = 0; j < width; j++) {
        int even = 2 * j, odd = 2 * j + 1;
        upper[j] = even == 0 ? 1.0 : (even <= n ? b[even - 1] : 0.0);
        lower[j] = odd <= n ? b[odd - 1] : 0.0;
    }
    for (int row = 1; row <= n; row++) {
        if (!(lower[0] > 0.0))
            return 0;
        /* The next row: upper[j] - upper[0] / lower[0] * lower[j + 1]. */
        double ratio = upper[0] / lower[0];
        for (int j = 0; j < width - 1; j++) {
            double next = upper[j + 1] - ratio * lower[j + 1];
            upper[j] = lower[j];
            lower[j] = next;
        }
        upper[width - 1] = lower[width - 1];
        lower[width - 1] = 0.0;
    }
    return 1;
}

#endif
