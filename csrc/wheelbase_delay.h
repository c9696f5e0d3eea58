/* The cross term of a road under two axles, exactly (docs/model.md, "The
 * wheelbase delay").
 *
 * With dx/dt = A x + b_f v_in1 + b_r v_in2, v_in1 = w(t), v_in2 = w(t - tau)
 * and y = c x, the mean square under white w of density S0 is
 *
 *   E[y^2] = S0 (J_f + J_r) + 2 S0 c expm(A tau) Y c^T,
 *
 * J_f, J_r the integrals of |H_f|^2, |H_r|^2 (Astrom's recursion, astrom.h)
 * and Y = 2 pi X_fr, X_fr the solution of A X + X A^T + b_f b_r^T = 0.  The
 * entries of Y are cross spectra of the states,
 *   Y_ij = integral Re(N_i,f(jw) conj(N_j,r(jw))) / |D(jw)|^2 dw,
 * which the kernels take from the same Routh table as every mean square
 * (hc_routh_projections), so the Sylvester equation is never solved as such.
 * What is left per point is one matrix exponential (expm.h), shared by all
 * outputs: M = expm(A tau) Y, and c M c^T per output.  A is balanced first
 * (hc_balance: a diagonal similarity D of powers of two, exact), which cuts
 * the squarings of a car on tyres by about five.
 *
 * Layout as in expm.h: HC_LANES points at a time, lanes innermost.
 */
#ifndef HC_WHEELBASE_DELAY_H
#define HC_WHEELBASE_DELAY_H

#include "expm.h"

/* Workspace of hc_delay_cross, in matrices of order n. */
#define HC_DELAY_WORK (HC_EXPM_WORK + 4)

/* cross[y][l] = c_y expm(a tau) Y c_y^T for the n_out rows c (c[y * n + j]),
 * per lane; lanes whose `use` is 0 get garbage at no extra cost. */
HC_ALWAYS_INLINE void hc_delay_cross(const int n, const int n_out, const int fused,
                                     const hc_lanes *a, const double *tau, const double *use,
                                     const hc_lanes *y, const hc_lanes *c, hc_lanes *cross,
                                     hc_lanes *restrict work)
{
    hc_lanes *e = work, *m = work + n * n, *balanced = work + 2 * n * n;
    hc_lanes *scaled = work + 3 * n * n, *rest = work + 4 * n * n;
    hc_lanes exponent[HC_EXPM_MAX_ORDER], scale[HC_EXPM_MAX_ORDER];
    /* c expm(A tau) Y c^T = (c D) expm(D^-1 A D tau) (D^-1 Y D^-1) (c D)^T, exactly. */
    for (int k = 0; k < n * n; k++)
        for (int l = 0; l < HC_LANES; l++)
            balanced[k][l] = a[k][l];
    hc_balance(n, balanced, exponent);
    for (int i = 0; i < n; i++)
        for (int j = 0; j < n; j++)
            for (int l = 0; l < HC_LANES; l++)
                scaled[i * n + j][l] =
                    y[i * n + j][l] * hc_power_of_two(-(exponent[i][l] + exponent[j][l]));
    hc_expm(n, fused, balanced, tau, use, e, rest);
    hc_mat_mul(n, fused, m, e, scaled);
    for (int j = 0; j < n; j++)
        for (int l = 0; l < HC_LANES; l++)
            scale[j][l] = hc_power_of_two(exponent[j][l]);
    for (int k = 0; k < n_out; k++) {
        hc_lanes total, cd[HC_EXPM_MAX_ORDER];
        for (int j = 0; j < n; j++)
            for (int l = 0; l < HC_LANES; l++)
                cd[j][l] = c[k * n + j][l] * scale[j][l];
        for (int l = 0; l < HC_LANES; l++)
            total[l] = 0.0;
        for (int i = 0; i < n; i++) {
            hc_lanes row_sum;
            for (int l = 0; l < HC_LANES; l++)
                row_sum[l] = 0.0;
            for (int j = 0; j < n; j++)
                for (int l = 0; l < HC_LANES; l++)
                    row_sum[l] = hc_multiply_add(fused, m[i * n + j][l], cd[j][l], row_sum[l]);
            for (int l = 0; l < HC_LANES; l++)
                total[l] = hc_multiply_add(fused, cd[i][l], row_sum[l], total[l]);
        }
        for (int l = 0; l < HC_LANES; l++)
            cross[k][l] = total[l];
    }
}

#endif
