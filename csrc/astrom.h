/* Mean square of a strictly proper N(s)/D(s) under white noise, any order,
 * by Astrom's recursion (Astrom, Introduction to Stochastic Control Theory,
 * 1970, ch. 5): the Routh table of D with divisions, O(n^2).
 *
 *   integral over w of |N(jw)/D(jw)|^2 dw = pi * sum_k beta_k^2 / alpha_k
 *
 * with D(s) = d[0] s^n + ... + d[n] and N(s) = e[0] + e[1] s + ... + e[n-1] s^(n-1).
 * Level k (k = n .. 1) holds A_k(s) = a_0 s^k + a_1 s^(k-1) + ... + a_k and
 * B_k(s) = b_0 s^(k-1) + ... + b_(k-1); A_n = D, B_n = N.  Then
 *   alpha_k = a_0 / a_1,  beta_k = b_0 / a_1,
 *   A_(k-1): a'_i = a_(i+1) (i even),  a_(i+1) - alpha_k a_(i+2) (i odd)
 *   B_(k-1): b'_i = b_(i+1) (i even),  b_(i+1) - beta_k a_(i+2) (i odd)
 * (a Routh row step on A, and the part of B along A's odd part removed).
 * D is Hurwitz exactly when every a_1 (the Routh pivots) is positive, given
 * a_0 > 0; the sum is of positive terms, so nothing cancels in it.  The
 * table of D is shared by every numerator: hc_routh_prepare builds it once
 * per point, hc_routh_integral runs the B recursion of one numerator.
 *
 * Scaling: before the recursion D and N are rescaled, s = 2^m sigma with
 * 2^m near (d[n]/d[0])^(1/n), and both divided by a power of two near d[0],
 * so D's leading and trailing coefficients are near 1.  Powers of two are
 * exact: the recursion then rounds exactly as it would unscaled, but no
 * entry overflows or underflows whatever the units (a 10 t truck on stiff
 * tyres, a 1:10 model).  The kernels' admissible magnitudes (admissible.h)
 * keep every d and e inside 2^-330 .. 2^330, so every scale factor below is
 * a normal double (|first| <= 330, |m k| <= 660 + n).
 *
 * n is a compile-time constant at every call: the loops unroll completely,
 * the arrays become registers, and the block loops around the calls
 * vectorise.  No branches: selects only.
 */
#ifndef HC_ASTROM_H
#define HC_ASTROM_H

#include <stdint.h>
#include <string.h>

#include "hc_common.h"

/* The largest model order Astrom's recursion and the residue route (residues.h) take. */
#define HC_ASTROM_MAX_ORDER 32

#if defined(__GNUC__)
#define HC_ALWAYS_INLINE static inline __attribute__((always_inline))
#else
#define HC_ALWAYS_INLINE static inline
#endif
#if defined(__GNUC__) && !defined(__clang__)
#define HC_UNROLL _Pragma("GCC unroll 64")
#elif defined(__clang__)
#define HC_UNROLL _Pragma("clang loop unroll(full)")
#else
#define HC_UNROLL
#endif

/* a*b + c: one rounding (fma) in the fused kernels, two in the plain ones;
 * `fused` is a compile-time constant at every call (hc_common.h). */
HC_ALWAYS_INLINE double hc_multiply_add(int fused, double a, double b, double c)
{
    return fused ? fma(a, b, c) : a * b + c;
}

/* What hc_routh_prepare found. */
#define HC_ROUTH_STABLE 1   /* D Hurwitz: every pivot positive */
#define HC_ROUTH_UNSTABLE 0 /* a pivot <= 0: not asymptotically stable */
#define HC_ROUTH_BROKEN (-1) /* a pivot not a number: no verdict possible */

typedef struct {
    double time_scale;                        /* 2^m: the result's factor */
    double weight[HC_ASTROM_MAX_ORDER];       /* 1 / (a_0 a_1), level n - k */
    double inverse[HC_ASTROM_MAX_ORDER];      /* 1 / a_1, level n - k */
    double odd[HC_ASTROM_MAX_ORDER][HC_ASTROM_MAX_ORDER / 2 + 1]; /* a_1, a_3, ... */
    double numerator_scale[HC_ASTROM_MAX_ORDER]; /* factor of e[j] */
} hc_routh;

HC_ALWAYS_INLINE double hc_from_bits(uint64_t u)
{
    double x;
    memcpy(&x, &u, sizeof x);
    return x;
}

HC_ALWAYS_INLINE uint64_t hc_to_bits(double x)
{
    uint64_t u;
    memcpy(&u, &x, sizeof u);
    return u;
}

/* The unbiased binary exponent of a normal x, as a double (bit operations
 * and one subtraction, which vectorise where a conversion would not). */
HC_ALWAYS_INLINE double hc_binary_exponent(double x)
{
    const uint64_t biased = (hc_to_bits(x) >> 52) & 0x7ff;
    return hc_from_bits(UINT64_C(0x4330000000000000) | biased) - (4503599627370496.0 + 1023.0);
}

/* x rounded to an integer (|x| < 2^51, round-to-nearest mode): additions
 * only, since floor() does not vectorise here. */
HC_ALWAYS_INLINE double hc_round(double x)
{
    const double magic = 6755399441055744.0; /* 2^52 + 2^51 */
    return (x + magic) - magic;
}

/* 2^k for an integral double k in [-1022, 1023]. */
HC_ALWAYS_INLINE double hc_power_of_two(double k)
{
    const double magic = 6755399441055744.0; /* 2^52 + 2^51: k + magic holds k in its low bits */
    const uint64_t integer = hc_to_bits(k + magic) - hc_to_bits(magic);
    return hc_from_bits((integer + 1023) << 52);
}

/* The scaling of D and its numerators (see the top of this file): a[k] = d[k]
 * 2^(-first - m k) (k = 0..n), numerator_scale[j] = 2^(-first + m (j - n)) for
 * j < terms, so that a numerator's coefficient e[j] s^j over D becomes
 * e[j] numerator_scale[j] sigma^j over sum a[k] sigma^(n - k), s = 2^m sigma.
 * Returns m (2^m is the time scale) and sets *first.  Exact: powers of two only. */
HC_ALWAYS_INLINE double hc_time_scaling(const int n, const int terms, const double *d, double *a,
                                        double *numerator_scale, double *first_exponent)
{
    const double first = hc_binary_exponent(d[0]);
    const double last = hc_binary_exponent(d[n]);
    const double m = hc_round((last - first) / n);
    const double down = hc_power_of_two(-m), up = hc_power_of_two(m);
    double factor = hc_power_of_two(-first);
    *first_exponent = first;
    HC_UNROLL
    for (int k = 0; k <= n; k++) {
        a[k] = d[k] * factor; /* d_k 2^(-first - m k) */
        factor *= down;
    }
    factor = hc_power_of_two(-first) * hc_power_of_two(-m * n);
    HC_UNROLL
    for (int j = 0; j < terms; j++) {
        numerator_scale[j] = factor; /* 2^(-first + m (j - n)) */
        factor *= up;
    }
    return m;
}

/* Build D's Routh table into r; HC_ROUTH_STABLE, _UNSTABLE or _BROKEN.
 * fused: products-plus-terms as fma() (the fused kernels), else plain. */
HC_ALWAYS_INLINE hc_flag hc_routh_prepare(const int n, const int fused, const double *d,
                                          hc_routh *r)
{
    double a[HC_ASTROM_MAX_ORDER + 1] = {0.0};
    /* No selects between doubles here: they would become branches on a
     * comparison that "could trap", which stops the vectoriser.  Where d[0]
     * or d[n] is not positive the scale factors may be garbage, but then the
     * verdict is "not Hurwitz" whatever the table holds. */
    const hc_flag leading = d[0] > 0.0, trailing = d[n] > 0.0;
    hc_flag stable = leading & trailing, broken = 0;
    double first;
    r->time_scale = hc_power_of_two(hc_time_scaling(n, n, d, a, r->numerator_scale, &first));
    /* a_0 of level k - 1 is a_1 of level k: one division per level. */
    double inverse_above = 1.0 / a[0];
    HC_UNROLL
    for (int k = n; k >= 1; k--) {
        const int level = n - k;
        const double pivot = a[1];
        const hc_flag number = fabs(pivot) < INFINITY;
        broken |= stable & !number;
        stable &= (pivot > 0.0) & number;
        const double inverse = 1.0 / pivot, alpha = a[0] * inverse;
        r->inverse[level] = inverse;
        r->weight[level] = inverse * inverse_above; /* 1 / (a_0 a_1) */
        inverse_above = inverse;
        HC_UNROLL
        for (int t = 0; 2 * t + 1 <= k; t++)
            r->odd[level][t] = a[2 * t + 1];
        HC_UNROLL
        for (int i = 0; i < k; i++) {
            double next = 0.0;
            if (i + 2 <= k)
                next = a[i + 2];
            a[i] = (i % 2 == 0) ? a[i + 1] : hc_multiply_add(fused, -alpha, next, a[i + 1]);
        }
    }
    return stable - broken; /* broken clears stable: 1, 0 or -1, with no branch */
}

/* pi * sum_k beta_k^2 / alpha_k for N with coefficients e[0..n-1] (of s^0..s^(n-1)),
 * over the table r of hc_routh_prepare: integral |N(jw)/D(jw)|^2 dw where
 * D is Hurwitz. */
HC_ALWAYS_INLINE double hc_routh_integral(const int n, const int fused, const hc_routh *r,
                                           const double *e)
{
    double b[HC_ASTROM_MAX_ORDER] = {0.0};
    double total = 0.0;
    HC_UNROLL
    for (int i = 0; i < n; i++)
        b[i] = e[n - 1 - i] * r->numerator_scale[n - 1 - i];
    HC_UNROLL
    for (int k = n; k >= 1; k--) {
        const int level = n - k;
        /* beta_k^2 / alpha_k = b_0^2 / (a_0 a_1) */
        total = hc_multiply_add(fused, b[0], b[0] * r->weight[level], total);
        if (k >= 3) { /* a compile-time constant: levels 2 and 1 update nothing */
            const double beta = b[0] * r->inverse[level];
            HC_UNROLL
            for (int i = 0; i + 1 < k; i++)
                b[i] = (i % 2 == 1)
                           ? hc_multiply_add(fused, -beta, r->odd[level][(i + 1) / 2], b[i + 1])
                           : b[i + 1];
        } else {
            HC_UNROLL
            for (int i = 0; i + 1 < k; i++)
                b[i] = b[i + 1];
        }
    }
    return HC_PI * r->time_scale * total;
}

/* The bilinear form behind hc_routh_integral: level k's b_0 of numerator e
 * into p[n - k] (k = n .. 1), so that for two numerators N1, N2 over the same
 * D, integral Re(N1(jw) conj(N2(jw))) / |D(jw)|^2 dw
 *   = pi * time_scale * sum_level p1[level] p2[level] weight[level]
 * (the recursion is linear in the numerator and the integral is its
 * quadratic form; the imaginary part of the integrand is odd in w).  The
 * wheelbase delay's cross spectra of the states come from it
 * (wheelbase_delay.h). */
HC_ALWAYS_INLINE void hc_routh_projections(const int n, const int fused, const hc_routh *r,
                                           const double *e, double *p)
{
    double b[HC_ASTROM_MAX_ORDER] = {0.0};
    HC_UNROLL
    for (int i = 0; i < n; i++)
        b[i] = e[n - 1 - i] * r->numerator_scale[n - 1 - i];
    HC_UNROLL
    for (int k = n; k >= 1; k--) {
        const int level = n - k;
        p[level] = b[0];
        if (k >= 3) {
            const double beta = b[0] * r->inverse[level];
            HC_UNROLL
            for (int i = 0; i + 1 < k; i++)
                b[i] = (i % 2 == 1)
                           ? hc_multiply_add(fused, -beta, r->odd[level][(i + 1) / 2], b[i + 1])
                           : b[i + 1];
        } else {
            HC_UNROLL
            for (int i = 0; i + 1 < k; i++)
                b[i] = b[i + 1];
        }
    }
}

#endif
