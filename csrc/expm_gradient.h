/* The matrix exponential of expm.h with its tape, and the adjoint of its
 * Frechet derivative by reverse differentiation of the same algorithm, for
 * the road's gradient kernels (templates/road_gradient_kernel.c.j2).
 *
 * For E = expm(A t) and a seed W, the adjoint gives K = d<W, E>/dA and
 * d<W, E>/dt (<W, E> = sum_ij W_ij E_ij).  Balancing (exact powers of two,
 * piecewise constant) and the scaling 2^-s pass through as constants; the
 * Paterson-Stockmeyer evaluation of the Taylor polynomial and the s
 * squarings cost two products per product of the forward pass, with the
 * squarings' intermediate matrices kept on the tape.
 *
 * Layout and lanes as in expm.h.  n is a compile-time constant at every
 * call: each order is instantiated once (HC_EXPM_GRADIENT_INSTANCE, in
 * generated/wheelbase_delay_order<n>.c) and its loops unroll there.
 */
#ifndef HC_EXPM_GRADIENT_H
#define HC_EXPM_GRADIENT_H

#include "expm.h"

#define LANES for (int l = 0; l < HC_LANES; l++)

/* A lane whose scaling exceeds HC_TAPED_SQUARINGS (|A t| beyond 2^40: no car
 * on a road) gets too_long[l] = 1 and meaningless numbers. */
#define HC_TAPED_SQUARINGS 40
/* The tape: x, x^2, x^3, x^4, the partial sums P_4 .. P_1, then E_0 .. E_40,
 * in matrices of order n. */
#define HC_EXPM_TAPE (8 + HC_TAPED_SQUARINGS + 1)
typedef struct {
    hc_lanes exponent[HC_EXPM_MAX_ORDER]; /* the balancing D = diag(2^exponent) */
    hc_lanes squarings, factor, t;        /* s per lane, t 2^-s, t */
    double most;                          /* the largest s of the lanes */
} hc_expm_steps;

/* c = a^T b (c must not be a or b). */
/* c = a^T b (c must not be a or b), a row of c at a time in registers. */
HC_ALWAYS_INLINE void hc_mul_tn(const int n, hc_lanes *restrict c, const hc_lanes *a,
                                const hc_lanes *b)
{
    for (int i = 0; i < n; i++) {
        hc_lanes acc[HC_EXPM_MAX_ORDER];
        for (int j = 0; j < n; j++)
            LANES acc[j][l] = a[i][l] * b[j][l];
        for (int k = 1; k < n; k++)
            for (int j = 0; j < n; j++)
                LANES acc[j][l] += a[k * n + i][l] * b[k * n + j][l];
        for (int j = 0; j < n; j++)
            LANES c[i * n + j][l] = acc[j][l];
    }
}

/* c += a^T b. */
HC_ALWAYS_INLINE void hc_add_mul_tn(const int n, hc_lanes *restrict c, const hc_lanes *a,
                                    const hc_lanes *b)
{
    for (int i = 0; i < n; i++) {
        hc_lanes acc[HC_EXPM_MAX_ORDER];
        for (int j = 0; j < n; j++)
            LANES acc[j][l] = c[i * n + j][l];
        for (int k = 0; k < n; k++)
            for (int j = 0; j < n; j++)
                LANES acc[j][l] += a[k * n + i][l] * b[k * n + j][l];
        for (int j = 0; j < n; j++)
            LANES c[i * n + j][l] = acc[j][l];
    }
}

/* c += a b^T: c_ij += sum_k a_ik b_jk, a row of c at a time. */
HC_ALWAYS_INLINE void hc_add_mul_nt(const int n, hc_lanes *restrict c, const hc_lanes *a,
                                    const hc_lanes *b)
{
    for (int i = 0; i < n; i++) {
        hc_lanes acc[HC_EXPM_MAX_ORDER];
        for (int j = 0; j < n; j++)
            LANES acc[j][l] = c[i * n + j][l];
        for (int k = 0; k < n; k++)
            for (int j = 0; j < n; j++)
                LANES acc[j][l] += a[i * n + k][l] * b[j * n + k][l];
        for (int j = 0; j < n; j++)
            LANES c[i * n + j][l] = acc[j][l];
    }
}

/* 1/k!, k = 0 .. 18: expm.h's Taylor polynomial. */
static const double hc_taylor[19] = {
    1.0,           1.0,            1.0 / 2.0,           1.0 / 6.0,
    1.0 / 24.0,    1.0 / 120.0,    1.0 / 720.0,         1.0 / 5040.0,
    1.0 / 40320.0, 1.0 / 362880.0, 1.0 / 3628800.0,     1.0 / 39916800.0,
    1.0 / 479001600.0, 1.0 / 6227020800.0, 1.0 / 87178291200.0, 1.0 / 1307674368000.0,
    1.0 / 20922789888000.0, 1.0 / 355687428096000.0, 1.0 / 6402373705728000.0};

#define SQUARE (HC_EXPM_MAX_ORDER * HC_EXPM_MAX_ORDER)

HC_ALWAYS_INLINE void hc_expm_taped(const int n, const hc_lanes *a, const double *t, const double *use, hc_lanes *e,
                   hc_lanes *tape, hc_expm_steps *steps, hc_lanes *too_long)
{
    const int nn = n * n;
    hc_lanes *x = tape, *x2 = tape + nn, *x3 = tape + 2 * nn, *x4 = tape + 3 * nn;
    hc_lanes *partial = tape + 4 * nn, *powers = tape + 8 * nn;
    hc_lanes balanced[SQUARE], q[SQUARE], norm;
    for (int k = 0; k < nn; k++)
        LANES balanced[k][l] = a[k][l];
    hc_balance(n, balanced, steps->exponent);
    LANES norm[l] = 0.0;
    for (int j = 0; j < n; j++) {
        hc_lanes column;
        LANES column[l] = 0.0;
        for (int i = 0; i < n; i++)
            LANES column[l] += fabs(balanced[i * n + j][l]);
        LANES norm[l] = hc_pick(column[l] > norm[l], column[l], norm[l]);
    }
    double most = 0.0;
    LANES {
        /* the scaling of hc_expm (expm.h) */
        const double ratio = norm[l] * fabs(t[l]);
        double s = hc_pick(ratio >= 1.0, hc_binary_exponent(ratio) + 1.0, 0.0);
        (*too_long)[l] = hc_pick((s > HC_TAPED_SQUARINGS) & (use[l] != 0.0), 1.0, 0.0);
        s = hc_pick(s < HC_TAPED_SQUARINGS, s, HC_TAPED_SQUARINGS);
        s = hc_pick(use[l] != 0.0, s, 0.0);
        steps->squarings[l] = s;
        steps->t[l] = t[l];
        steps->factor[l] = t[l] * hc_power_of_two(-s);
        most = s > most ? s : most;
    }
    steps->most = most;
    for (int k = 0; k < nn; k++)
        LANES x[k][l] = balanced[k][l] * steps->factor[l];
    hc_mat_mul(n, 0, x2, x, x);
    hc_mat_mul(n, 0, x3, x2, x);
    hc_mat_mul(n, 0, x4, x2, x2);
    /* P_4 = c16 + c17 x + c18 x^2 at partial + 3 nn; P_i = P_(i+1) x^4 + B_i at
     * partial + (i - 1) nn; E_0 = P_0 */
    hc_mat_block(n, 0, partial + 3 * nn, 0, hc_taylor[16], hc_taylor[17], x, hc_taylor[18], x2, 0.0, x3);
    for (int i = 3; i >= 0; i--) {
        hc_mat_mul(n, 0, q, partial + i * nn, x4);
        hc_mat_block(n, 0, i == 0 ? powers : partial + (i - 1) * nn, q, hc_taylor[4 * i],
                     hc_taylor[4 * i + 1], x, hc_taylor[4 * i + 2], x2, hc_taylor[4 * i + 3], x3);
    }
    for (int step = 0; step < (int)most; step++) {
        hc_lanes *from = powers + step * nn, *to = powers + (step + 1) * nn;
        hc_mat_mul(n, 0, to, from, from);
        for (int k = 0; k < nn; k++)
            LANES to[k][l] = hc_pick(step < steps->squarings[l], to[k][l], from[k][l]);
    }
    const hc_lanes *last = powers + (int)most * nn; /* E = D E_s D^-1 */
    for (int i = 0; i < n; i++)
        for (int j = 0; j < n; j++)
            LANES e[i * n + j][l] = last[i * n + j][l]
                                    * hc_power_of_two(steps->exponent[i][l] - steps->exponent[j][l]);
}

HC_ALWAYS_INLINE void hc_expm_adjoint(const int n, const hc_lanes *tape, const hc_expm_steps *steps, const hc_lanes *w,
                     hc_lanes *k_out, hc_lanes *t_bar)
{
    const int nn = n * n;
    const hc_lanes *x = tape, *x2 = tape + nn, *x3 = tape + 2 * nn, *x4 = tape + 3 * nn;
    const hc_lanes *partial = tape + 4 * nn, *powers = tape + 8 * nn;
    hc_lanes bar[SQUARE], next[SQUARE], x_bar[SQUARE], x2_bar[SQUARE], x3_bar[SQUARE];
    hc_lanes x4_bar[SQUARE];
    /* the seed in balanced coordinates: E = D E_s D^-1 */
    for (int i = 0; i < n; i++)
        for (int j = 0; j < n; j++)
            LANES bar[i * n + j][l] = w[i * n + j][l]
                                      * hc_power_of_two(steps->exponent[i][l] - steps->exponent[j][l]);
    /* the squarings, last first: E_(j+1) = E_j^2 */
    for (int step = (int)steps->most - 1; step >= 0; step--) {
        const hc_lanes *from = powers + step * nn;
        hc_mul_tn(n, next, from, bar);
        hc_add_mul_nt(n, next, bar, from);
        for (int k = 0; k < nn; k++)
            LANES bar[k][l] = hc_pick(step < steps->squarings[l], next[k][l], bar[k][l]);
    }
    for (int k = 0; k < nn; k++)
        LANES x_bar[k][l] = x2_bar[k][l] = x3_bar[k][l] = x4_bar[k][l] = 0.0;
    /* P_i = P_(i+1) x^4 + c_4i + c_(4i+1) x + c_(4i+2) x^2 + c_(4i+3) x^3, i = 0 .. 3 */
    for (int i = 0; i <= 3; i++) {
        for (int k = 0; k < nn; k++)
            LANES {
                x_bar[k][l] += hc_taylor[4 * i + 1] * bar[k][l];
                x2_bar[k][l] += hc_taylor[4 * i + 2] * bar[k][l];
                x3_bar[k][l] += hc_taylor[4 * i + 3] * bar[k][l];
            }
        hc_add_mul_tn(n, x4_bar, partial + i * nn, bar);
        for (int k = 0; k < nn; k++)
            LANES next[k][l] = 0.0;
        hc_add_mul_nt(n, next, bar, x4);
        for (int k = 0; k < nn; k++)
            LANES bar[k][l] = next[k][l];
    }
    /* P_4 = c16 + c17 x + c18 x^2 */
    for (int k = 0; k < nn; k++)
        LANES {
            x_bar[k][l] += hc_taylor[17] * bar[k][l];
            x2_bar[k][l] += hc_taylor[18] * bar[k][l];
        }
    /* x^4 = x^2 x^2, x^3 = x^2 x, x^2 = x x */
    hc_add_mul_nt(n, x2_bar, x4_bar, x2);
    hc_add_mul_tn(n, x2_bar, x2, x4_bar);
    hc_add_mul_nt(n, x2_bar, x3_bar, x);
    hc_add_mul_tn(n, x_bar, x2, x3_bar);
    hc_add_mul_nt(n, x_bar, x2_bar, x);
    hc_add_mul_tn(n, x_bar, x, x2_bar);
    /* x = (D^-1 a D) t 2^-s: K_ij = x_bar_ij t 2^-s 2^(e_j - e_i); d/dt = <x_bar, x> / t */
    LANES (*t_bar)[l] = 0.0;
    for (int k = 0; k < nn; k++)
        LANES (*t_bar)[l] += x_bar[k][l] * x[k][l];
    LANES (*t_bar)[l] /= steps->t[l];
    (void)x3;
    for (int i = 0; i < n; i++)
        for (int j = 0; j < n; j++)
            LANES k_out[i * n + j][l] = x_bar[i * n + j][l] * steps->factor[l]
                                        * hc_power_of_two(steps->exponent[j][l] - steps->exponent[i][l]);
}

#undef LANES
#undef SQUARE

/* expm(a t) of order N with its tape (hc_expm_taped), and the adjoint
 * (hc_expm_adjoint), out of line once per order. */
#define HC_EXPM_GRADIENT_DECLARE(N)                                                                \
    void hc_expm_taped_##N(const hc_lanes *a, const double *t, const double *use, hc_lanes *e,   \
                           hc_lanes *tape, hc_expm_steps *steps, hc_lanes *too_long);             \
    void hc_expm_adjoint_##N(const hc_lanes *tape, const hc_expm_steps *steps,                   \
                             const hc_lanes *w, hc_lanes *k, hc_lanes *t_bar);
#define HC_EXPM_GRADIENT_INSTANCE(N)                                                               \
    HC_SIMD_CLONES                                                                                \
    void hc_expm_taped_##N(const hc_lanes *a, const double *t, const double *use, hc_lanes *e,   \
                           hc_lanes *tape, hc_expm_steps *steps, hc_lanes *too_long)              \
    {                                                                                             \
        hc_expm_taped((N), a, t, use, e, tape, steps, too_long);                                  \
    }                                                                                             \
    HC_SIMD_CLONES                                                                                \
    void hc_expm_adjoint_##N(const hc_lanes *tape, const hc_expm_steps *steps,                   \
                             const hc_lanes *w, hc_lanes *k, hc_lanes *t_bar)                     \
    {                                                                                             \
        hc_expm_adjoint((N), tape, steps, w, k, t_bar);                                           \
    }

#endif
