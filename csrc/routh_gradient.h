/* Astrom's integral (astrom.h) and its derivatives with respect to every
 * coefficient of D and N, by reverse (adjoint) differentiation of the
 * recursion: one forward pass that keeps its table, one backward pass, about
 * three times the integral's own work whatever the number of parameters.
 *
 * With level k (k = n .. 1) holding A_k = a_0 s^k + .. + a_k and
 * B_k = b_0 s^(k-1) + .. + b_(k-1) as in astrom.h, the integral is
 * pi 2^m sum_k t_k, t_k = b_0^2 / (a_0 a_1), and each level's step
 *   a'_i = a_(i+1) (i even),  a_(i+1) - alpha a_(i+2) (i odd),  alpha = a_0 / a_1,
 *   b'_i = b_(i+1) (i even),  b_(i+1) - beta a_(i+2) (i odd),   beta = b_0 / a_1,
 * is differentiated backwards: the adjoints of level k - 1's entries give
 * those of level k's, and those of level n are, through the exact
 * power-of-two scaling, d(integral)/d(d_k) and d(integral)/d(e_j).
 * The chain rule from these to the model's parameters is the generated
 * kernels' (templates/gradient_kernel.c.j2).
 *
 * n is a compile-time constant at every call: the loops unroll and the
 * point loop around a call vectorises, as for astrom.h.
 */
#ifndef HC_ROUTH_GRADIENT_H
#define HC_ROUTH_GRADIENT_H

#include "astrom.h"

/* integral |N(jw)/D(jw)|^2 dw for D(s) = d[0] s^n + .. + d[n] and
 * N(s) = e[0] + .. + e[n-1] s^(n-1), with d_bar[k] its derivative with
 * respect to d[k] (k = 0..n) and e_bar[j] with respect to e[j] (j < n).
 * Where a pivot of D's table is not positive and finite (D not Hurwitz, or
 * on its edge as rounded) *stable is 0 and the numbers are meaningless; the
 * caller has the mean-square kernels' verdict. */
HC_ALWAYS_INLINE double hc_routh_gradient(const int n, const int fused, const double *d,
                                          const double *e, double *d_bar, double *e_bar,
                                          hc_flag *stable)
{
    /* a[level][i], b[level][i]: level n - k holds A_k and B_k, scaled */
    double a[HC_ASTROM_MAX_ORDER][HC_ASTROM_MAX_ORDER + 1] = {{0.0}};
    double b[HC_ASTROM_MAX_ORDER][HC_ASTROM_MAX_ORDER] = {{0.0}};
    double inverse[HC_ASTROM_MAX_ORDER], alpha[HC_ASTROM_MAX_ORDER], beta[HC_ASTROM_MAX_ORDER];
    double scale_e[HC_ASTROM_MAX_ORDER], first;
    const double m = hc_time_scaling(n, n, d, a[0], scale_e, &first);
    hc_flag ok = (d[0] > 0.0) & (d[n] > 0.0);
    HC_UNROLL
    for (int i = 0; i < n; i++)
        b[0][i] = e[n - 1 - i] * scale_e[n - 1 - i];
    double total = 0.0;
    HC_UNROLL
    for (int k = n; k >= 1; k--) {
        const int level = n - k;
        const double pivot = a[level][1];
        ok &= (pivot > 0.0) & (pivot < INFINITY);
        inverse[level] = 1.0 / pivot;
        alpha[level] = a[level][0] * inverse[level];
        beta[level] = b[level][0] * inverse[level];
        total = hc_multiply_add(fused, b[level][0], beta[level] / a[level][0], total);
        if (k == 1)
            break;
        HC_UNROLL
        for (int i = 0; i < k; i++) {
            const double next = i + 2 <= k ? a[level][i + 2] : 0.0;
            a[level + 1][i] = (i % 2 == 0) ? a[level][i + 1]
                                           : hc_multiply_add(fused, -alpha[level], next,
                                                             a[level][i + 1]);
        }
        HC_UNROLL
        for (int i = 0; i + 1 < k; i++)
            b[level + 1][i] = (i % 2 == 0) ? b[level][i + 1]
                                           : hc_multiply_add(fused, -beta[level],
                                                             a[level][i + 2], b[level][i + 1]);
    }
    *stable = ok;

    /* Backwards: a_bar, b_bar hold the adjoints of the level below the one
     * being undone (none below the last). */
    double a_bar[HC_ASTROM_MAX_ORDER + 1] = {0.0}, b_bar[HC_ASTROM_MAX_ORDER] = {0.0};
    HC_UNROLL
    for (int k = 1; k <= n; k++) {
        const int level = n - k;
        double A[HC_ASTROM_MAX_ORDER + 1] = {0.0}, B[HC_ASTROM_MAX_ORDER] = {0.0};
        double alpha_bar = 0.0, beta_bar = 0.0;
        if (k > 1) {
            HC_UNROLL
            for (int i = 0; i < k; i++) {
                A[i + 1] += a_bar[i];
                if (i % 2 == 1 && i + 2 <= k) {
                    alpha_bar = hc_multiply_add(fused, -a_bar[i], a[level][i + 2], alpha_bar);
                    A[i + 2] = hc_multiply_add(fused, -alpha[level], a_bar[i], A[i + 2]);
                }
            }
            HC_UNROLL
            for (int i = 0; i + 1 < k; i++) {
                B[i + 1] += b_bar[i];
                if (i % 2 == 1) {
                    beta_bar = hc_multiply_add(fused, -b_bar[i], a[level][i + 2], beta_bar);
                    A[i + 2] = hc_multiply_add(fused, -beta[level], b_bar[i], A[i + 2]);
                }
            }
        }
        const double a0 = a[level][0], b0 = b[level][0], inv = inverse[level];
        const double over_a0 = 1.0 / a0;
        /* t = b0 beta / a0, beta = b0 / a1, alpha = a0 / a1 */
        const double t = b0 * beta[level] * over_a0;
        B[0] += 2.0 * beta[level] * over_a0 + beta_bar * inv;
        A[0] += alpha_bar * inv - t * over_a0;
        A[1] -= (t + beta_bar * beta[level] + alpha_bar * alpha[level]) * inv;
        HC_UNROLL
        for (int i = 0; i <= k; i++)
            a_bar[i] = A[i];
        HC_UNROLL
        for (int i = 0; i < k; i++)
            b_bar[i] = B[i];
    }
    /* Through the scaling: a[0][k] = d[k] 2^(-first - m k), b[0][i] = e[n-1-i] scale_e[n-1-i]. */
    const double unit = HC_PI * hc_power_of_two(m);
    const double down = hc_power_of_two(-m);
    double factor = hc_power_of_two(-first) * unit;
    HC_UNROLL
    for (int k = 0; k <= n; k++) {
        d_bar[k] = a_bar[k] * factor;
        factor *= down;
    }
    HC_UNROLL
    for (int j = 0; j < n; j++)
        e_bar[j] = b_bar[n - 1 - j] * (scale_e[j] * unit);
    return unit * total;
}

#endif
