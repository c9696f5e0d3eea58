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
 * outputs: M = expm(A tau) Y, and c M c^T per output.
 *
 * Layout as in expm.h: HC_LANES points at a time, lanes innermost.
 */
#ifndef HC_WHEELBASE_DELAY_H
#define HC_WHEELBASE_DELAY_H

#include "expm.h"

/* Workspace of hc_delay_cross, in matrices of order n. */
#define HC_DELAY_WORK (HC_EXPM_WORK + 2)

/* cross[y][l] = c_y expm(a tau) Y c_y^T for the n_out rows c (c[y * n + j]),
 * per lane; lanes whose `use` is 0 get garbage at no extra cost. */
HC_ALWAYS_INLINE void hc_delay_cross(const int n, const int n_out, const int fused,
                                     const hc_lanes *a, const double *tau, const double *use,
                                     const hc_lanes *y, const hc_lanes *c, hc_lanes *cross,
                                     hc_lanes *restrict work)
{
    hc_lanes *e = work, *m = work + n * n, *rest = work + 2 * n * n;
    hc_expm(n, fused, a, tau, use, e, rest);
    hc_mat_mul(n, fused, m, e, y);
    for (int k = 0; k < n_out; k++) {
        hc_lanes total;
        for (int l = 0; l < HC_LANES; l++)
            total[l] = 0.0;
        for (int i = 0; i < n; i++) {
            hc_lanes row;
            for (int l = 0; l < HC_LANES; l++)
                row[l] = 0.0;
            for (int j = 0; j < n; j++)
                for (int l = 0; l < HC_LANES; l++)
                    row[l] = hc_multiply_add(fused, m[i * n + j][l], c[k * n + j][l], row[l]);
            for (int l = 0; l < HC_LANES; l++)
                total[l] = hc_multiply_add(fused, c[k * n + i][l], row[l], total[l]);
        }
        for (int l = 0; l < HC_LANES; l++)
            cross[k][l] = total[l];
    }
}

#endif
