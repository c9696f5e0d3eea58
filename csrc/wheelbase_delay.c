/* The wheelbase delay's rare exact route (wheelbase_delay.h): the pole
 * integrals Phi(p_k) b_f from one exponential of [[A, B], [0, P]], for any
 * order, compiled once.  Loops over n and m are not unrolled here (they are
 * not compile-time constants): slower per call than the kernels' own code,
 * and called only for lane groups where the fast route would cancel. */
#include "wheelbase_delay.h"

static void pole_integrals(const int n, const int m, const int fused, const hc_lanes *a,
                           const hc_lanes *b_front, const double *pole_re,
                           const double *pole_im, const double *tau, const double *use,
                           hc_lanes *phi)
{
    const int size = n + 2 * m;
    hc_lanes big[HC_EXPM_MAX_ORDER * HC_EXPM_MAX_ORDER], e[HC_EXPM_MAX_ORDER * HC_EXPM_MAX_ORDER];
    hc_lanes work[HC_EXPM_WORK * HC_EXPM_MAX_ORDER * HC_EXPM_MAX_ORDER];
    for (int k = 0; k < size * size; k++)
        for (int l = 0; l < HC_LANES; l++)
            big[k][l] = 0.0;
    for (int i = 0; i < n; i++) {
        for (int j = 0; j < n; j++)
            for (int l = 0; l < HC_LANES; l++)
                big[i * size + j][l] = a[i * n + j][l];
        for (int k = 0; k < m; k++)
            for (int l = 0; l < HC_LANES; l++)
                big[i * size + n + 2 * k][l] = b_front[i][l];
    }
    for (int k = 0; k < m; k++) {
        const int s = n + 2 * k;
        for (int l = 0; l < HC_LANES; l++) {
            big[s * size + s][l] = pole_re[k];
            big[s * size + s + 1][l] = pole_im[k];
            big[(s + 1) * size + s][l] = -pole_im[k];
            big[(s + 1) * size + s + 1][l] = pole_re[k];
        }
    }
    hc_expm(size, fused, big, tau, use, e, work);
    for (int i = 0; i < n; i++)
        for (int j = 0; j < 2 * m; j++)
            for (int l = 0; l < HC_LANES; l++)
                phi[i * 2 * m + j][l] = e[i * size + n + j][l];
}

void hc_delay_pole_integrals_plain(int n, int m, const hc_lanes *a, const hc_lanes *b_front,
                                   const double *pole_re, const double *pole_im,
                                   const double *tau, const double *use, hc_lanes *phi)
{
    pole_integrals(n, m, 0, a, b_front, pole_re, pole_im, tau, use, phi);
}

HC_SIMD_CLONES
void hc_delay_pole_integrals_fused(int n, int m, const hc_lanes *a, const hc_lanes *b_front,
                                   const double *pole_re, const double *pole_im,
                                   const double *tau, const double *use, hc_lanes *phi)
{
    pole_integrals(n, m, 1, a, b_front, pole_re, pole_im, tau, use, phi);
}
