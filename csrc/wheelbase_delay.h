/* The cross term of a road under two axles, exactly (docs/model.md, "The
 * wheelbase delay").
 *
 * With dx/dt = A x + b_f v_in1 + b_r v_in2, v_in1 = w(t), v_in2 = w(t - tau)
 * and y = c x, the mean square under white w of density S0 is
 *
 *   E[y^2] = S0 (J_f + J_r) + 2 S0 c expm(A tau) v,
 *
 * J_f, J_r the integrals of |H_f|^2, |H_r|^2 (Astrom's recursion, astrom.h;
 * for a weighted output the residues at its weighting's poles, residues.h)
 * and v = 2 pi X_fr c^T, X_fr the solution of A X + X A^T + b_f b_r^T = 0.
 * The entries of v are cross spectra, v_i = integral Re(N_f,i conj(N_r)) /
 * |D|^2 dw (state i from the front, the output from the rear), which the
 * kernels take from the Routh table of D (hc_routh_projections), so the
 * Sylvester equation is never solved as such.  What is left per point is
 * one matrix exponential, shared by all outputs (hc_delay_rows: the rows
 * c expm(A tau)).  A weighted output adds terms at the weighting's fixed
 * poles (derive/road_context.py); where they would cancel, its kernel takes
 * them from a larger exponential (hc_delay_pole_integrals).
 *
 * Layout as in expm.h: HC_LANES points at a time, lanes innermost.
 */
#ifndef HC_WHEELBASE_DELAY_H
#define HC_WHEELBASE_DELAY_H

#include "elementary.h"
#include "expm.h"
#include "residues.h"

/* The road kernels' steps stay separate functions: one function holding
 * them all takes the compiler minutes (its optimisers are superlinear in a
 * function's size), for no speed. */
#if defined(__GNUC__)
#define HC_NOINLINE __attribute__((noinline))
#else
#define HC_NOINLINE
#endif

/* Workspace of hc_delay_rows, in matrices of order n. */
#define HC_DELAY_WORK (HC_EXPM_WORK + 2)

/* Where the terms of a weighted output's poles may cancel: their sizes over
 * the output's own scale (J_f + J_r) beyond which the kernel recomputes the
 * brackets exactly (hc_delay_pole_integrals).  Below it the rounding of the
 * fast route stays below 2^10 ulp of the result. */
#define HC_DELAY_CANCELLATION 1024.0

/* The rows r_k = c_k expm(a tau) for the n_rows rows c (c[k * n + j]) whose
 * wanted[k] is nonzero, per lane; lanes whose `use` is 0 get garbage at no
 * extra cost.  A is balanced first (hc_balance: D^-1 A D with D a diagonal
 * of powers of two, exact): c expm(A tau) = (c D) expm(D^-1 A D tau) D^-1,
 * and the balanced matrix takes about five squarings fewer for a car on
 * tyres (k_t / m_u ~ 4e3 against 1 balances to its square root). */
HC_ALWAYS_INLINE void hc_delay_rows(const int n, const int n_rows, const int fused,
                                    const hc_lanes *a, const double *tau, const double *use,
                                    const int *wanted, const hc_lanes *c, hc_lanes *r,
                                    hc_lanes *restrict work)
{
    hc_lanes *e = work, *balanced = work + n * n, *rest = work + 2 * n * n;
    hc_lanes exponent[HC_EXPM_MAX_ORDER], up[HC_EXPM_MAX_ORDER], down[HC_EXPM_MAX_ORDER];
    for (int k = 0; k < n * n; k++)
        for (int l = 0; l < HC_LANES; l++)
            balanced[k][l] = a[k][l];
    hc_balance(n, balanced, exponent);
    for (int j = 0; j < n; j++)
        for (int l = 0; l < HC_LANES; l++) {
            up[j][l] = hc_power_of_two(exponent[j][l]);
            down[j][l] = hc_power_of_two(-exponent[j][l]);
        }
    hc_expm(n, fused, balanced, tau, use, e, rest);
    for (int k = 0; k < n_rows; k++) {
        if (!wanted[k])
            continue;
        hc_lanes scaled[HC_EXPM_MAX_ORDER];
        for (int j = 0; j < n; j++)
            for (int l = 0; l < HC_LANES; l++)
                scaled[j][l] = c[k * n + j][l] * up[j][l];
        for (int j = 0; j < n; j++) {
            hc_lanes total;
            for (int l = 0; l < HC_LANES; l++)
                total[l] = scaled[0][l] * e[j][l];
            for (int i = 1; i < n; i++)
                for (int l = 0; l < HC_LANES; l++)
                    total[l] = hc_multiply_add(fused, scaled[i][l], e[i * n + j][l], total[l]);
            for (int l = 0; l < HC_LANES; l++)
                r[k * n + j][l] = total[l] * down[j][l];
        }
    }
}

/* The top-right block of expm([[A, B], [0, P]] tau), B = b_f e1^T on each
 * pole's pair of columns and P = diag([[s_k, w_k], [-w_k, s_k]]): column
 * 2k is Re and 2k + 1 is Im of Phi(p_k) b_f, p_k = s_k + j w_k,
 * Phi(p) = integral_0^tau e^(A (tau - u)) e^(p u) du.  Exact where the
 * residues at p_k and at a nearby eigenvalue of A would cancel.  Rare, so
 * compiled once for any n and m (wheelbase_delay.c), not per model:
 * phi[i * 2 m + 2k (+1)], for the lanes whose `use` is nonzero. */
void hc_delay_pole_integrals_plain(int n, int m, const hc_lanes *a, const hc_lanes *b_front,
                                   const double *pole_re, const double *pole_im,
                                   const double *tau, const double *use, hc_lanes *phi);
void hc_delay_pole_integrals_fused(int n, int m, const hc_lanes *a, const hc_lanes *b_front,
                                   const double *pole_re, const double *pole_im,
                                   const double *tau, const double *use, hc_lanes *phi);

/* hc_delay_rows for order N, out of line: defined once per order by
 * HC_DELAY_ROWS_INSTANCE (generated/wheelbase_delay_instances.c), so each
 * exponential is compiled once, not in every kernel that uses it. */
#define HC_DELAY_ROWS_DECLARE(N)                                                                   \
    void hc_delay_rows_##N##_plain(int n_rows, const hc_lanes *a, const double *tau,             \
                                   const double *use, const int *wanted, const hc_lanes *c,      \
                                   hc_lanes *r);                                                  \
    void hc_delay_rows_##N##_fused(int n_rows, const hc_lanes *a, const double *tau,             \
                                   const double *use, const int *wanted, const hc_lanes *c,      \
                                   hc_lanes *r);
#define HC_DELAY_ROWS_INSTANCE(N)                                                                  \
    void hc_delay_rows_##N##_plain(int n_rows, const hc_lanes *a, const double *tau,             \
                                   const double *use, const int *wanted, const hc_lanes *c,      \
                                   hc_lanes *r)                                                   \
    {                                                                                             \
        hc_lanes work[HC_DELAY_WORK * (N) * (N)];                                                 \
        hc_delay_rows((N), n_rows, 0, a, tau, use, wanted, c, r, work);                           \
    }                                                                                             \
    HC_SIMD_CLONES                                                                                \
    void hc_delay_rows_##N##_fused(int n_rows, const hc_lanes *a, const double *tau,             \
                                   const double *use, const int *wanted, const hc_lanes *c,      \
                                   hc_lanes *r)                                                   \
    {                                                                                             \
        hc_lanes work[HC_DELAY_WORK * (N) * (N)];                                                 \
        hc_delay_rows((N), n_rows, 1, a, tau, use, wanted, c, r, work);                           \
    }

#endif
