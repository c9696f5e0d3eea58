/* The matrix exponential of HC_LANES small matrices at once, by scaling and
 * squaring with the Taylor polynomial of degree 18 (hc_expm), after an exact
 * balancing of powers of two (hc_balance).
 *
 * Layout: a matrix is double m[n * n][HC_LANES], entry (i, j) of lane l at
 * m[i * n + j][l]: every loop has the lanes innermost, so each operation is
 * one vector instruction over HC_LANES points (the points of a block are
 * independent).  n is a compile-time constant at every call that must be
 * fast (wheelbase_delay.h), so the loops over entries unroll or stay short.
 *
 * Each lane gets its own scaling 2^-s, s = max(0, floor(log2 |A t|_1) + 1),
 * and its own s squarings: the squaring loop runs to the largest s of the
 * lanes and a lane past its own s keeps its matrix (a select).  So a point's
 * result does not depend on its neighbours, on where it falls in a block or
 * on the thread that runs it.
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
            /* Two loops, not one: the vectoriser takes each. */
            for (int j = 0; j < n; j++)
                for (int l = 0; l < HC_LANES; l++)
                    column[l] += fabs(a[j * n + i][l]);
            for (int j = 0; j < n; j++)
                for (int l = 0; l < HC_LANES; l++)
                    row[l] += fabs(a[i * n + j][l]);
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
            for (int j = 0; j < n; j++) /* column i times 2^k */
                for (int l = 0; l < HC_LANES; l++)
                    a[j * n + i][l] *= up[l];
            for (int j = 0; j < n; j++) /* row i over 2^k (a_ii back as it was) */
                for (int l = 0; l < HC_LANES; l++)
                    a[i * n + j][l] *= down[l];
        }
}

/* Workspace of hc_expm, in matrices of order n. */
#define HC_EXPM_WORK 7

/* r = t + c0 I + c1 x + c2 x2 + c3 x3 (t may be NULL: 0), the Paterson-Stockmeyer blocks. */
HC_ALWAYS_INLINE void hc_mat_block(const int n, const int fused, hc_lanes *restrict r,
                                   const hc_lanes *t, double c0, double c1, const hc_lanes *x,
                                   double c2, const hc_lanes *x2, double c3, const hc_lanes *x3)
{
    for (int k = 0; k < n * n; k++)
        for (int l = 0; l < HC_LANES; l++) {
            double v = hc_multiply_add(fused, c3, x3[k][l], c2 * x2[k][l]);
            v = hc_multiply_add(fused, c1, x[k][l], v);
            r[k][l] = t ? v + t[k][l] : v;
        }
    for (int i = 0; i < n; i++)
        for (int l = 0; l < HC_LANES; l++)
            r[i * n + i][l] += c0;
}

/* e = expm(a t) per lane, where a is n x n and t[l] the lane's time; lanes
 * whose `use` is 0 get garbage without any extra work (their scaling is
 * taken as 1).  work holds HC_EXPM_WORK * n * n entries.
 *
 * Scaling and squaring with the Taylor polynomial of degree 18, evaluated
 * by Paterson and Stockmeyer's scheme in x^4 (Higham, "Functions of
 * Matrices", SIAM 2008, Sec. 4.2 and 10.3): 7 products.  Each lane scales
 * by its own 2^-s so that |x|_1 < 1; the terms left out then sum to less
 * than 1.1/19! < 2^-58, against |e^x| >= e^-1: below 2^-56 relative.  A Pade
 * approximant reaches further per product but needs a linear solve, whose
 * per-lane pivoting (selects over every row) costs as much as a dozen
 * products at these orders: two more squarings are cheaper. */
HC_ALWAYS_INLINE void hc_expm(const int n, const int fused, const hc_lanes *a, const double *t,
                              const double *use, hc_lanes *restrict e, hc_lanes *restrict work)
{
    /* 1/k!, k = 0 .. 18 */
    static const double c[19] = {
        1.0,           1.0,            1.0 / 2.0,           1.0 / 6.0,
        1.0 / 24.0,    1.0 / 120.0,    1.0 / 720.0,         1.0 / 5040.0,
        1.0 / 40320.0, 1.0 / 362880.0, 1.0 / 3628800.0,     1.0 / 39916800.0,
        1.0 / 479001600.0, 1.0 / 6227020800.0, 1.0 / 87178291200.0, 1.0 / 1307674368000.0,
        1.0 / 20922789888000.0, 1.0 / 355687428096000.0, 1.0 / 6402373705728000.0};
    hc_lanes *x = work, *x2 = work + n * n, *x3 = work + 2 * n * n, *x4 = work + 3 * n * n;
    hc_lanes *p = work + 4 * n * n, *q = work + 5 * n * n;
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
        const double ratio = norm[l] * fabs(t[l]);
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
    hc_mat_mul(n, fused, x2, x, x);
    hc_mat_mul(n, fused, x3, x2, x);
    hc_mat_mul(n, fused, x4, x2, x2);
    /* sum_k c_k x^k = B0 + x^4 (B1 + x^4 (B2 + x^4 (B3 + x^4 B4))),
     * B_i = c_4i + c_(4i+1) x + c_(4i+2) x^2 + c_(4i+3) x^3, B4 = c16 + c17 x + c18 x^2 */
    hc_mat_block(n, fused, p, 0, c[16], c[17], x, c[18], x2, 0.0, x3);
    for (int i = 3; i >= 0; i--) {
        hc_mat_mul(n, fused, q, p, x4);
        hc_mat_block(n, fused, i == 0 ? e : p, q, c[4 * i], c[4 * i + 1], x, c[4 * i + 2], x2,
                     c[4 * i + 3], x3);
    }
    for (double step = 0.0; step < most; step += 1.0) {
        hc_mat_mul(n, fused, x, e, e);
        for (int k = 0; k < n * n; k++)
            for (int l = 0; l < HC_LANES; l++)
                e[k][l] = hc_pick(step < squarings[l], x[k][l], e[k][l]);
    }
}

#endif
