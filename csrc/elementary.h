/* e^x and (sin y, cos y) written with arithmetic and bit operations only, so
 * that the lane loops calling them vectorise (a libm call in a loop stops
 * the vectoriser: glibc declares its vector variants only under
 * -ffast-math).  The wheelbase delay's weighted outputs need e^(p tau) for
 * each fixed pole p of an ISO 2631-1 weighting (wheelbase_delay.h).
 *
 * Method (Cody and Waite, "Software manual for the elementary functions",
 * 1980): reduce the argument by a multiple of ln 2 or pi/2 held in two or
 * three parts, so that the reduction is exact, then a Taylor polynomial on
 * the reduced range, of degree where its truncation is below 2^-60.
 *
 * Ranges: hc_exp_nonpositive takes x <= 0 and gives 0 below -708 (where
 * e^x is subnormal or 0: the callers multiply it into terms of a mean
 * square that it cannot reach); hc_sincos takes 0 <= y <= 2^20 (the callers
 * clamp y beyond it, where their e^x factor is 0).
 */
#ifndef HC_ELEMENTARY_H
#define HC_ELEMENTARY_H

#include "astrom.h"
#include "expm.h"

/* e^x for x <= 0, 0 below -708. */
HC_ALWAYS_INLINE double hc_exp_nonpositive(double x)
{
    static const double ln2_hi = 0x1.62e42fee00000p-1; /* 32 bits: k ln2_hi is exact */
    static const double ln2_lo = 0x1.a39ef35793c76p-33;
    static const double log2e = 0x1.71547652b82fep0;
    const int live = x > -708.0;
    const double t = hc_pick(live, x, 0.0);
    const double k = hc_round(t * log2e);
    const double r = (t - k * ln2_hi) - k * ln2_lo; /* |r| <= 0.35 */
    /* sum_(i <= 13) r^i / i!: the first term left out is below 2^-60 */
    double p = 1.0 / 6227020800.0;
    p = p * r + 1.0 / 479001600.0;
    p = p * r + 1.0 / 39916800.0;
    p = p * r + 1.0 / 3628800.0;
    p = p * r + 1.0 / 362880.0;
    p = p * r + 1.0 / 40320.0;
    p = p * r + 1.0 / 5040.0;
    p = p * r + 1.0 / 720.0;
    p = p * r + 1.0 / 120.0;
    p = p * r + 1.0 / 24.0;
    p = p * r + 1.0 / 6.0;
    p = p * r + 0.5;
    p = p * r + 1.0;
    p = p * r + 1.0;
    return hc_pick(live, p * hc_power_of_two(k), 0.0);
}

/* sin y and cos y for 0 <= y <= 2^20. */
HC_ALWAYS_INLINE void hc_sincos(double y, double *sine, double *cosine)
{
    /* pi/2 in three parts of 33, 33 and 53 bits: q c1 and q c2 are exact for q < 2^20. */
    static const double c1 = 0x1.921fb544p0;
    static const double c2 = 0x1.0b4611a6p-34;
    static const double c3 = 0x1.3198a2e037073p-69;
    static const double two_over_pi = 0x1.45f306dc9c883p-1;
    const double q = hc_round(y * two_over_pi);
    const double r = ((y - q * c1) - q * c2) - q * c3; /* |r| <= pi/4 + tiny */
    const double r2 = r * r;
    /* Taylor to r^17 (sine) and r^18 (cosine): truncation below 2^-60 on |r| <= pi/4 */
    double s = -1.0 / 355687428096000.0;
    s = s * r2 + 1.0 / 1307674368000.0;
    s = s * r2 - 1.0 / 6227020800.0;
    s = s * r2 + 1.0 / 39916800.0;
    s = s * r2 - 1.0 / 362880.0;
    s = s * r2 + 1.0 / 5040.0;
    s = s * r2 - 1.0 / 120.0;
    s = s * r2 + 1.0 / 6.0;
    s = r - (r * r2) * s; /* r - r^3/6 + ... */
    double c = 1.0 / 6402373705728000.0;
    c = c * r2 - 1.0 / 20922789888000.0;
    c = c * r2 + 1.0 / 87178291200.0;
    c = c * r2 - 1.0 / 479001600.0;
    c = c * r2 + 1.0 / 3628800.0;
    c = c * r2 - 1.0 / 40320.0;
    c = c * r2 + 1.0 / 720.0;
    c = c * r2 - 1.0 / 24.0;
    c = c * r2 + 0.5;
    c = 1.0 - r2 * c; /* 1 - r^2/2 + ... */
    /* quadrant q mod 4: (s, c), (c, -s), (-s, -c), (-c, s) */
    const double quadrant = q - 4.0 * hc_round(0.25 * q - 0.375);
    const int odd = (quadrant == 1.0) | (quadrant == 3.0);
    const int sine_negative = quadrant >= 2.0;
    const int cosine_negative = (quadrant == 1.0) | (quadrant == 2.0);
    const double sv = hc_pick(odd, c, s), cv = hc_pick(odd, s, c);
    *sine = hc_pick(sine_negative, -sv, sv);
    *cosine = hc_pick(cosine_negative, -cv, cv);
}

#endif
