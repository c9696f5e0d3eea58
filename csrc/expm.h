/* The matrix exponential of HC_LANES small matrices at once, by scaling and
 * squaring with the [13/13] Pade approximant (Higham, "The scaling and
 * squaring method for the matrix exponential revisited", SIAM J. Matrix
 * Anal. Appl. 26 (2005) 1179-1193, Algorithm 2.3 at m = 13).
 *
 * Layout: a matrix is double m[n * n][HC_LANES], entry (i, j) of lane l at
 * m[i * n + j][l]: every loop has the lanes innermost, so each operation is
 * one vector instruction over HC_LANES points (the points of a block are
 * independent).  n is a compile-time constant at every call (the callers are
 * generated per model), so the loops over entries unroll or stay short.
 *
 * Each lane gets its own scaling 2^-s, s = max(0, floor(log2(|A|_1 / theta_13)) + 1),
 * and its own s squarings: the squaring loop runs to the largest s of the
 * lanes and a lane past its own s keeps its matrix (a select).  So a point's
 * result does not depend on its neighbours, on where it falls in a block or
 * on the thread that runs it.  The same [13/13] approximant is used for
 * every norm (no lower degrees), for the same reason.  The LU solve of the
 * approximant's denominator pivots per lane, by selects.
 *
 * `fused` is a compile-time constant: fma() in the fused kernels, a*b + c in
 * the plain ones (hc_multiply_add, astrom.h).
 */
#ifndef HC_EXPM_H
#define HC_EXPM_H

#include "astrom.h"
#include "hc_common.h"

/* Points per lane group: one AVX-512 vector of doubles. */
#define HC_LANES 8
/* The largest matrix order (the order of a model's state space). */
#define HC_EXPM_MAX_ORDER 16
/* Scaling beyond 2^-1000 is never needed: |A tau|_1 stays far below 2^1000
 * for admissible arguments (admissible.h); the cap only bounds the loop. */
#define HC_EXPM_MAX_SQUARINGS 1000.0

typedef double hc_lanes[HC_LANES];

/* take ? a : b on the bits: a select between doubles the compiler keeps a
 * blend (a ?: on doubles becomes a branch on a comparison that "could trap",
 * which stops the vectoriser, as in astrom.h). */
HC_ALWAYS_INLINE double hc_pick(int take, double a, double b)
{
    const uint64_t mask = (uint64_t)0 - (uint64_t)(take != 0);
    return hc_from_bits((hc_to_bits(a) & mask) | (hc_to_bits(b) & ~mask));
}

/* c = a b (c must not be a or b). */
HC_ALWAYS_INLINE void hc_mat_mul(const int n, const int fused, hc_lanes *restrict c,
                                 const hc_lanes *a, const hc_lanes *b)
{
    for (int i = 0; i < n; i++) {
        hc_lanes acc[HC_EXPM_MAX_ORDER];
        for (int j = 0; j < n; j++)
            for (int l = 0; l < HC_LANES; l++)
                acc[j][l] = a[i * n][l] * b[j][l];
        for (int k = 1; k < n; k++)
            for (int j = 0; j < n; j++)
                for (int l = 0; l < HC_LANES; l++)
                    acc[j][l] = hc_multiply_add(fused, a[i * n + k][l], b[k * n + j][l], acc[j][l]);
        for (int j = 0; j < n; j++)
            for (int l = 0; l < HC_LANES; l++)
                c[i * n + j][l] = acc[j][l];
    }
}

/* r = x2 a2 + x4 a4 + x6 a6 + x0 I (the Pade sums). */
HC_ALWAYS_INLINE void hc_mat_sum(const int n, const int fused, hc_lanes *restrict r, double x0,
                                 double x2, const hc_lanes *a2, double x4, const hc_lanes *a4,
                                 double x6, const hc_lanes *a6)
{
    for (int k = 0; k < n * n; k++)
        for (int l = 0; l < HC_LANES; l++) {
            const double v = hc_multiply_add(fused, x6, a6[k][l], x4 * a4[k][l]);
            r[k][l] = hc_multiply_add(fused, x2, a2[k][l], v);
        }
    for (int i = 0; i < n; i++)
        for (int l = 0; l < HC_LANES; l++)
            r[i * n + i][l] += x0;
}

/* Solve q x = p for x, in place (p becomes x; q is destroyed): LU with
 * partial pivoting, each lane its own pivots. */
HC_ALWAYS_INLINE void hc_mat_solve(const int n, const int fused, hc_lanes *restrict q,
                                   hc_lanes *restrict p)
{
    for (int k = 0; k < n; k++) {
        hc_lanes best, row;
        for (int l = 0; l < HC_LANES; l++) {
            best[l] = fabs(q[k * n + k][l]);
            row[l] = k;
        }
        for (int i = k + 1; i < n; i++)
            for (int l = 0; l < HC_LANES; l++) {
                const double v = fabs(q[i * n + k][l]);
                const int take = v > best[l];
                best[l] = hc_pick(take, v, best[l]);
                row[l] = hc_pick(take, (double)i, row[l]);
            }
        for (int i = k + 1; i < n; i++)
            for (int j = 0; j < n; j++)
                for (int l = 0; l < HC_LANES; l++) {
                    const int swap = row[l] == i;
                    const double qk = q[k * n + j][l], qi = q[i * n + j][l];
                    const double pk = p[k * n + j][l], pi = p[i * n + j][l];
                    q[k * n + j][l] = hc_pick(swap, qi, qk);
                    q[i * n + j][l] = hc_pick(swap, qk, qi);
                    p[k * n + j][l] = hc_pick(swap, pi, pk);
                    p[i * n + j][l] = hc_pick(swap, pk, pi);
                }
        hc_lanes inverse;
        for (int l = 0; l < HC_LANES; l++)
            inverse[l] = 1.0 / q[k * n + k][l];
        for (int i = k + 1; i < n; i++) {
            hc_lanes factor;
            for (int l = 0; l < HC_LANES; l++)
                factor[l] = q[i * n + k][l] * inverse[l];
            for (int j = k + 1; j < n; j++)
                for (int l = 0; l < HC_LANES; l++)
                    q[i * n + j][l] = hc_multiply_add(fused, -factor[l], q[k * n + j][l],
                                                      q[i * n + j][l]);
            for (int j = 0; j < n; j++)
                for (int l = 0; l < HC_LANES; l++)
                    p[i * n + j][l] = hc_multiply_add(fused, -factor[l], p[k * n + j][l],
                                                      p[i * n + j][l]);
        }
        for (int l = 0; l < HC_LANES; l++)
            q[k * n + k][l] = inverse[l]; /* kept for the back substitution */
    }
    for (int k = n - 1; k >= 0; k--)
        for (int j = 0; j < n; j++)
            for (int l = 0; l < HC_LANES; l++) {
                double v = p[k * n + j][l];
                for (int m = k + 1; m < n; m++)
                    v = hc_multiply_add(fused, -q[k * n + m][l], p[m * n + j][l], v);
                p[k * n + j][l] = v * q[k * n + k][l];
            }
}

/* Balance a in place by a diagonal similarity of powers of two (Parlett and
 * Reinsch, "Balancing a matrix for calculation of eigenvalues and
 * eigenvectors", Numer. Math. 13 (1969) 293-304, radix 2, without the
 * permutations): a becomes D^-1 a D, with D = diag(2^exponent[i]) per lane.
 * Powers of two scale exactly, so expm(a) = D expm(D^-1 a D) D^-1 holds
 * bit for bit in the scaled entries, and the smaller norm takes fewer
 * squarings: a half car's tyre rows (k_t / m_u ~ 4e3 against 1) balance to
 * their geometric mean.  Each index i gets 2^k, k near log2(r_i / c_i) / 2
 * (r_i, c_i its row and column sums off the diagonal), in HC_BALANCE_SWEEPS
 * sweeps; |k| <= 64 per step, so no entry leaves the double range. */
#define HC_BALANCE_SWEEPS 3
HC_ALWAYS_INLINE void hc_balance(const int n, hc_lanes *a, hc_lanes *exponent)
{
    for (int i = 0; i < n; i++)
        for (int l = 0; l < HC_LANES; l++)
            exponent[i][l] = 0.0;
    for (int sweep = 0; sweep < HC_BALANCE_SWEEPS; sweep++)
        for (int i = 0; i < n; i++) {
            hc_lanes column, row, up, down;
            for (int l = 0; l < HC_LANES; l++)
                column[l] = row[l] = 0.0;
            for (int j = 0; j < n; j++)
                for (int l = 0; l < HC_LANES; l++) {
                    column[l] += fabs(a[j * n + i][l]);
                    row[l] += fabs(a[i * n + j][l]);
                }
            for (int l = 0; l < HC_LANES; l++) {
                /* Off the diagonal (k only steers the balance: rounding here is harmless). */
                column[l] -= fabs(a[i * n + i][l]);
                row[l] -= fabs(a[i * n + i][l]);
                const int both = (column[l] > 0.0) & (row[l] > 0.0) & (row[l] < INFINITY)
                                 & (column[l] < INFINITY);
                const double half = hc_binary_exponent(row[l]) - hc_binary_exponent(column[l]);
                double k = hc_round(0.5 * half);
                k = hc_pick(k < 64.0, k, 64.0);
                k = hc_pick(k > -64.0, k, -64.0);
                k = hc_pick(both, k, 0.0);
                exponent[i][l] += k;
                up[l] = hc_power_of_two(k);
                down[l] = hc_power_of_two(-k);
            }
            for (int j = 0; j < n; j++)
                for (int l = 0; l < HC_LANES; l++) {
                    a[j * n + i][l] *= up[l];   /* column i times 2^k */
                    a[i * n + j][l] *= down[l]; /* row i over 2^k (a_ii unchanged) */
                }
        }
}

/* Workspace of hc_expm, in matrices of order n. */
#define HC_EXPM_WORK 7

/* e = expm(a t) per lane, where a is n x n and t[l] the lane's time; lanes
 * whose `use` is 0 get garbage without any extra work (their scaling is
 * taken as 1).  work holds HC_EXPM_WORK * n * n entries. */
HC_ALWAYS_INLINE void hc_expm(const int n, const int fused, const hc_lanes *a, const double *t,
                              const double *use, hc_lanes *restrict e, hc_lanes *restrict work)
{
    /* Higham (2005), Table 2.2 and Eq. (2.2): theta_13 and the [13/13] coefficients. */
    static const double theta = 5.371920351148152;
    static const double b[14] = {
        64764752532480000.0, 32382376266240000.0, 7771770303897600.0, 1187353796428800.0,
        129060195264000.0,   10559470521600.0,    670442572800.0,     33522128640.0,
        1323241920.0,        40840800.0,          960960.0,           16380.0,
        182.0,               1.0};
    hc_lanes *x = work, *a2 = work + n * n, *a4 = work + 2 * n * n, *a6 = work + 3 * n * n;
    hc_lanes *u = work + 4 * n * n, *v = work + 5 * n * n, *w = work + 6 * n * n;
    hc_lanes norm, squarings, factor;
    double most = 0.0;

    for (int l = 0; l < HC_LANES; l++)
        norm[l] = 0.0;
    for (int j = 0; j < n; j++) {
        hc_lanes column;
        for (int l = 0; l < HC_LANES; l++)
            column[l] = 0.0;
        for (int i = 0; i < n; i++)
            for (int l = 0; l < HC_LANES; l++)
                column[l] += fabs(a[i * n + j][l]);
        for (int l = 0; l < HC_LANES; l++)
            norm[l] = hc_pick(column[l] > norm[l], column[l], norm[l]);
    }
    for (int l = 0; l < HC_LANES; l++) {
        const double ratio = norm[l] * fabs(t[l]) / theta;
        /* floor(log2 ratio) + 1 for ratio >= 1, so that ratio 2^-s < 1. */
        double s = hc_pick(ratio >= 1.0, hc_binary_exponent(ratio) + 1.0, 0.0);
        s = hc_pick(s < HC_EXPM_MAX_SQUARINGS, s, HC_EXPM_MAX_SQUARINGS);
        s = hc_pick(use[l] != 0.0, s, 0.0);
        squarings[l] = s;
        factor[l] = t[l] * hc_power_of_two(-s);
        most = s > most ? s : most;
    }
    for (int k = 0; k < n * n; k++)
        for (int l = 0; l < HC_LANES; l++)
            x[k][l] = a[k][l] * factor[l];
    hc_mat_mul(n, fused, a2, x, x);
    hc_mat_mul(n, fused, a4, a2, a2);
    hc_mat_mul(n, fused, a6, a4, a2);
    /* U = x [a6 (b13 a6 + b11 a4 + b9 a2) + b7 a6 + b5 a4 + b3 a2 + b1 I] */
    hc_mat_sum(n, fused, w, 0.0, b[9], a2, b[11], a4, b[13], a6);
    hc_mat_mul(n, fused, u, a6, w);
    hc_mat_sum(n, fused, w, b[1], b[3], a2, b[5], a4, b[7], a6);
    for (int k = 0; k < n * n; k++)
        for (int l = 0; l < HC_LANES; l++)
            w[k][l] += u[k][l];
    hc_mat_mul(n, fused, u, x, w);
    /* V = a6 (b12 a6 + b10 a4 + b8 a2) + b6 a6 + b4 a4 + b2 a2 + b0 I */
    hc_mat_sum(n, fused, w, 0.0, b[8], a2, b[10], a4, b[12], a6);
    hc_mat_mul(n, fused, v, a6, w);
    hc_mat_sum(n, fused, w, b[0], b[2], a2, b[4], a4, b[6], a6);
    /* (V - U) e = V + U */
    for (int k = 0; k < n * n; k++)
        for (int l = 0; l < HC_LANES; l++) {
            const double vk = v[k][l] + w[k][l];
            e[k][l] = vk + u[k][l];
            x[k][l] = vk - u[k][l];
        }
    hc_mat_solve(n, fused, x, e);
    for (double step = 0.0; step < most; step += 1.0) {
        hc_mat_mul(n, fused, x, e, e);
        for (int k = 0; k < n * n; k++)
            for (int l = 0; l < HC_LANES; l++)
                e[k][l] = hc_pick(step < squarings[l], x[k][l], e[k][l]);
    }
}

#endif
