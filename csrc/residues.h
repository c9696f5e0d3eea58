/* Weighted mean squares by residues at the weighting's fixed poles, any order
 * (docs/model.md, "ISO 2631-1 weighted outputs").
 *
 * The vehicle's response H(s) = N(s)/D(s) + f (N of degree < n, f the
 * feed-through), a strictly proper weighting W(s) with simple fixed poles p_k
 * and g_k = Res_(p_k) W(s) W(-s).  Split the vehicle's spectrum
 *
 *   H(s) H(-s) = Phi+(s) + Phi+(-s) + f^2,   Phi+(s) = (X(s) + f N(s)) / D(s),
 *
 * X of degree < n solving X(s) D(-s) + X(-s) D(s) = N(s) N(-s).  Phi+ is
 * stable and strictly proper, and G(s) = W(s) W(-s) is even (its residue at
 * -p_k is -g_k), so closing the contour of G(s) Phi+(s) to the right and of
 * G(s) Phi+(-s) to the left picks only the weighting's poles:
 *
 *   integral |W(jw) H(jw)|^2 dw = 2 pi sum_k g_k (2 Phi+(-p_k) + f^2).
 *
 * The sum runs over every pole; a conjugate pair gives twice the real part
 * of one term.  The coefficients of s^0, s^2, .., s^(2n-2) of the equation
 * for X are a linear system whose matrix is, with rows and columns reversed
 * and rows signed and doubled, the transposed Hurwitz matrix of D,
 * H[i][j] = d[2j - i + 1] (d descending, 0 outside 0..n).  So
 *
 *   sum_k g_k X(-p_k) / D(-p_k) = y . r,   r_l = sum_(a+b=2l) (-1)^a N_a N_b,
 *
 * with y_l = y'[n - 1 - l], H y' = b, b_i = sum_k g_k p_k^(n-1-i) / D(-p_k)
 * (upper half plane poles, real parts: the conjugates' halves), and the
 * feed-through's term sum_k g_k N(-p_k) / D(-p_k) = sum_j (-1)^j b[n-1-j] N_j.
 * H's factors depend on D alone: hc_split_prepare factors it once per point,
 * hc_split_pole_weights and hc_split_solve make y' once per weighting, and
 * each output costs hc_split_integral, a quadratic form of its numerator (a
 * cross term of two responses, hc_split_cross, the bilinear form).
 * Nothing of order n + m is formed.
 *
 * The factorisation is Gaussian elimination without pivoting in H's own
 * order, which is Routh's algorithm: its pivots are the Routh pivots (ratios
 * of Hurwitz determinants), all positive exactly where D is Hurwitz (d[0] >
 * 0), and it creates no fill-in (an entry of the factors is nonzero only
 * where H's is: 0 <= 2j - i + 1 <= n, checked by tests/test_residues.py for
 * every order up to HC_ASTROM_MAX_ORDER), so the unrolled loops below touch
 * only H's nonzero entries.  Scaling as in astrom.h (s = 2^m sigma, exact).
 *
 * n is a compile-time constant at every call: the loops unroll completely,
 * the arrays become registers, and the block loops around the calls
 * vectorise.  No branches: selects only.
 */
#ifndef HC_RESIDUES_H
#define HC_RESIDUES_H

#include "astrom.h"

/* Whether H[i][j] = d[2j - i + 1] can be nonzero (an integer constant at
 * every use once the loops are unrolled). */
#define HC_HURWITZ_ENTRY(n, i, j) (2 * (j) - (i) + 1 >= 0 && 2 * (j) - (i) + 1 <= (n))

typedef struct {
    double time_scale;                            /* 2^m */
    double a[HC_ASTROM_MAX_ORDER + 1];            /* D scaled, descending */
    double numerator_scale[HC_ASTROM_MAX_ORDER + 1]; /* factor of e[j], j = 0..n */
    double weight_scale[HC_ASTROM_MAX_ORDER];     /* 2^(first + m i): b_i's factor */
    double lu[HC_ASTROM_MAX_ORDER][HC_ASTROM_MAX_ORDER]; /* H's factors: U, L below */
    double inverse[HC_ASTROM_MAX_ORDER];          /* 1 / pivot */
} hc_split;

/* Factor D's Hurwitz matrix into r.  Returns D's verdict from its pivots, as
 * hc_routh_prepare does from the same pivots of its table (astrom.h, the
 * same operations on the same scaled numbers): HC_ROUTH_STABLE where d[0],
 * d[n] and every pivot are positive, HC_ROUTH_BROKEN where a pivot is not a
 * number (no verdict possible), else HC_ROUTH_UNSTABLE. */
HC_ALWAYS_INLINE hc_flag hc_split_prepare(const int n, const int fused, const double *d,
                                          hc_split *r)
{
    /* No selects between doubles (see hc_routh_prepare): where d[0] or d[n] is
     * not positive the scale factors may be garbage, but then the verdict is
     * "not Hurwitz" whatever the factors hold. */
    hc_flag stable = (d[0] > 0.0) & (d[n] > 0.0), broken = 0;
    double first;
    const double m = hc_time_scaling(n, n + 1, d, r->a, r->numerator_scale, &first);
    r->time_scale = hc_power_of_two(m);
    double factor = hc_power_of_two(first);
    HC_UNROLL
    for (int i = 0; i < n; i++) {
        r->weight_scale[i] = factor; /* 2^(first + m i) */
        factor *= r->time_scale;
    }
    HC_UNROLL
    for (int i = 0; i < n; i++) {
        HC_UNROLL
        for (int j = 0; j < n; j++)
            r->lu[i][j] = HC_HURWITZ_ENTRY(n, i, j) ? r->a[2 * j - i + 1] : 0.0;
    }
    HC_UNROLL
    for (int k = 0; k < n; k++) {
        const double pivot = r->lu[k][k];
        const hc_flag number = fabs(pivot) < INFINITY;
        broken |= stable & !number;
        stable &= (pivot > 0.0) & number;
        const double inverse = 1.0 / pivot;
        r->inverse[k] = inverse;
        /* Inner loops over 0..n-1, their ranges as conditions: a loop whose
         * bounds depend on k's is not always unrolled (n = 2), and one left
         * rolled stops the block loop's vectorisation. */
        HC_UNROLL
        for (int i = 0; i < n; i++) {
            if (i <= k || !HC_HURWITZ_ENTRY(n, i, k))
                continue;
            const double multiplier = r->lu[i][k] * inverse;
            r->lu[i][k] = multiplier;
            HC_UNROLL
            for (int j = 0; j < n; j++)
                if (j > k && HC_HURWITZ_ENTRY(n, k, j))
                    r->lu[i][j] = hc_multiply_add(fused, -multiplier, r->lu[k][j], r->lu[i][j]);
        }
    }
    return stable - broken; /* broken clears stable: 1, 0 or -1, with no branch */
}

/* N(p) = sum_j e[j] p^j at a fixed complex p, from p^j = (re[j], im[j]); with
 * sign -1 at -p, (-p)^j = (-1)^j p^j.  The road kernel's pole terms use it too
 * (wheelbase_delay.h). */
HC_ALWAYS_INLINE void hc_poly_at(const int size, const int fused, const double *e, const double *re,
                                 const double *im, const double sign, double *value_re,
                                 double *value_im)
{
    double x = 0.0, y = 0.0, flip = 1.0;
    HC_UNROLL
    for (int j = 0; j < size; j++) {
        x = hc_multiply_add(fused, e[j] * flip, re[j], x);
        y = hc_multiply_add(fused, e[j] * flip, im[j], y);
        flip *= sign;
    }
    *value_re = x;
    *value_im = y;
}

/* b_i = sum_k Re(g_k p_k^(n-1-i) / D(-p_k)), scaled as H is, over the `poles`
 * poles of the upper half plane: g_k = (g_re[k], g_im[k]), p_k^j =
 * (power_re[k (n + 1) + j], power_im[...]) for j = 0..n, D ascending
 * (ascending[j] multiplies s^j, unscaled). */
HC_ALWAYS_INLINE void hc_split_pole_weights(const int n, const int poles, const int fused,
                                            const hc_split *r, const double *ascending,
                                            const double *g_re, const double *g_im,
                                            const double *power_re, const double *power_im,
                                            double *b)
{
    double total[HC_ASTROM_MAX_ORDER] = {0.0};
    HC_UNROLL
    for (int k = 0; k < poles; k++) {
        const double *re = power_re + k * (n + 1), *im = power_im + k * (n + 1);
        double x, y; /* D(-p_k) */
        hc_poly_at(n + 1, fused, ascending, re, im, -1.0, &x, &y);
        /* w = g_k / D(-p_k) */
        const double size = 1.0 / (x * x + y * y);
        const double w_re = (g_re[k] * x + g_im[k] * y) * size;
        const double w_im = (g_im[k] * x - g_re[k] * y) * size;
        HC_UNROLL
        for (int j = 0; j < n; j++)
            total[j] = hc_multiply_add(fused, w_re, re[j],
                                       hc_multiply_add(fused, -w_im, im[j], total[j]));
    }
    HC_UNROLL
    for (int i = 0; i < n; i++)
        b[i] = total[n - 1 - i] * r->weight_scale[i];
}

/* y' = H^-1 b by the factors of hc_split_prepare. */
HC_ALWAYS_INLINE void hc_split_solve(const int n, const int fused, const hc_split *r,
                                     const double *b, double *y)
{
    HC_UNROLL
    for (int i = 0; i < n; i++)
        y[i] = b[i];
    HC_UNROLL
    for (int k = 0; k < n; k++) {
        HC_UNROLL
        for (int i = 0; i < n; i++) /* over 0..n-1: see hc_split_prepare */
            if (i > k && HC_HURWITZ_ENTRY(n, i, k))
                y[i] = hc_multiply_add(fused, -r->lu[i][k], y[k], y[i]);
    }
    HC_UNROLL
    for (int k = n - 1; k >= 0; k--) {
        double total = y[k];
        HC_UNROLL
        for (int j = 0; j < n; j++)
            if (j > k && HC_HURWITZ_ENTRY(n, k, j))
                total = hc_multiply_add(fused, -r->lu[k][j], y[j], total);
        y[k] = total * r->inverse[k];
    }
}

/* N = e - f D, scaled as H's factors are: the strictly proper part of a
 * numerator e[0..n] over D whose e[n] = f d[0] (f read only where `feed`, a
 * compile-time constant; without it e[n] is 0 and N = e). */
HC_ALWAYS_INLINE void hc_split_strict(const int n, const int fused, const int feed,
                                      const hc_split *r, const double f, const double *e,
                                      double *N)
{
    HC_UNROLL
    for (int j = 0; j < n; j++)
        N[j] = feed ? hc_multiply_add(fused, -f, r->a[n - j], e[j] * r->numerator_scale[j])
                    : e[j] * r->numerator_scale[j];
}

/* L(N) = sum_j (-1)^j b[n-1-j] N_j = sum_k Re(g_k N(-p_k) / D(-p_k)) over the
 * poles of the upper half plane (half the sum over every pole), scaled. */
HC_ALWAYS_INLINE double hc_split_linear(const int n, const int fused, const double *b,
                                        const double *N)
{
    double total = 0.0;
    HC_UNROLL
    for (int j = 0; j < n; j++)
        total = hc_multiply_add(fused, (j % 2 == 0) ? b[n - 1 - j] : -b[n - 1 - j], N[j], total);
    return total;
}

/* integral |W(jw) H(jw)|^2 dw for the numerator e[0..n] over D (ascending,
 * e[n] = f d[0] the feed-through's term; `feed`, a compile-time constant,
 * says whether it can be nonzero), from b and y' = H^-1 b of the weighting
 * (hc_split_pole_weights, hc_split_solve) and g_sum = sum_k g_k over every
 * pole.  inverse_d0 = 1 / d[0], read only where `feed`. */
HC_ALWAYS_INLINE double hc_split_integral(const int n, const int fused, const int feed,
                                          const hc_split *r, const double *b, const double *y,
                                          const double g_sum, const double inverse_d0,
                                          const double *e)
{
    double N[HC_ASTROM_MAX_ORDER];
    const double f = feed ? e[n] * inverse_d0 : 0.0;
    hc_split_strict(n, fused, feed, r, f, e, N);
    /* F(N, N) = y . r = sum_a (-1)^a N_a (y_a N_a + 2 sum_(b > a, b - a even) y_((a+b)/2) N_b) */
    double form = 0.0;
    HC_UNROLL
    for (int i = 0; i < n; i++) {
        double inner = y[n - 1 - i] * N[i];
        HC_UNROLL
        for (int j = 0; j < n; j++) /* over 0..n-1: see hc_split_prepare */
            if (j > i && (j - i) % 2 == 0)
                inner = hc_multiply_add(fused, 2.0 * y[n - 1 - (i + j) / 2], N[j], inner);
        form = hc_multiply_add(fused, (i % 2 == 0) ? N[i] : -N[i], inner, form);
    }
    double total = 2.0 * form;
    if (feed) /* 4 f L(N) = 2 f sum_k g_k N(-p_k) / D(-p_k) */
        total = hc_multiply_add(fused, 4.0 * f, hc_split_linear(n, fused, b, N), total);
    /* 2 pi sum_k g_k (2 Phi+(-p_k) + f^2); the scaled sums carry 1 / 2^m. */
    const double value = 2.0 * HC_PI * r->time_scale * total;
    return feed ? hc_multiply_add(fused, 2.0 * HC_PI * g_sum * f, f, value) : value;
}

/* The cross term integral |W(jw)|^2 Re((P/D)(jw) conj((Q/D)(jw))) dw of two
 * responses over D, P strictly proper (p[0..n-1]) and Q with the
 * feed-through term q[n] = f d[0] (`feed` as in hc_split_integral): the
 * symmetric bilinear form whose quadratic form hc_split_integral is
 * (hc_split_cross(n, .., e, e) = hc_split_integral(n, .., e) for a strictly
 * proper e).  hc_split_integral is 2 F(N, N) + 4 f L(N) + g_sum f^2 (times
 * 2 pi 2^m); polarised with P's feed-through 0 it gives 2 F(P, Q_s) +
 * 2 f L(P), Q_s = Q - f D.  The road kernels' weighted cross spectra take it
 * (templates/road_kernel.c.j2). */
HC_ALWAYS_INLINE double hc_split_cross(const int n, const int fused, const int feed,
                                       const hc_split *r, const double *b, const double *y,
                                       const double inverse_d0, const double *p, const double *q)
{
    double P[HC_ASTROM_MAX_ORDER], Q[HC_ASTROM_MAX_ORDER];
    const double f = feed ? q[n] * inverse_d0 : 0.0;
    hc_split_strict(n, fused, 0, r, 0.0, p, P);
    hc_split_strict(n, fused, feed, r, f, q, Q);
    /* F(P, Q) = sum_(a + b even) (-1)^a P_a Q_b y_((a+b)/2) */
    double form = 0.0;
    HC_UNROLL
    for (int i = 0; i < n; i++) {
        double inner = 0.0;
        HC_UNROLL
        for (int j = 0; j < n; j++)
            if ((i + j) % 2 == 0)
                inner = hc_multiply_add(fused, y[n - 1 - (i + j) / 2], Q[j], inner);
        form = hc_multiply_add(fused, (i % 2 == 0) ? P[i] : -P[i], inner, form);
    }
    double total = 2.0 * form;
    if (feed)
        total = hc_multiply_add(fused, 2.0 * f, hc_split_linear(n, fused, b, P), total);
    return 2.0 * HC_PI * r->time_scale * total;
}

#endif
