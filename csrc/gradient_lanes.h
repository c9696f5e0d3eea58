/* The gradient kernels' algorithms, instantiated once per order (generated
 * gradient_order<n>.c): reverse (adjoint) differentiation of Astrom's
 * recursion, of a weighting's products and pole terms, and of the matrix
 * exponential, on HC_LANES points at a time (lanes innermost, as expm.h).
 *
 * A mean square is S0 times Astrom's integral of N(s)/D(s) (astrom.h).  With
 * level k (k = n .. 1) holding A_k = a_0 s^k + .. + a_k and
 * B_k = b_0 s^(k-1) + .. + b_(k-1), the integral is pi 2^m sum_k t_k,
 * t_k = b_0^2 / (a_0 a_1), and each level's step
 *   a'_i = a_(i+1) (i even),  a_(i+1) - alpha a_(i+2) (i odd),  alpha = a_0 / a_1,
 *   b'_i = b_(i+1) (i even),  b_(i+1) - beta a_(i+2) (i odd),   beta = b_0 / a_1
 * is differentiated backwards: the adjoints of level k - 1's entries give
 * those of level k's, and those of level n are, through the exact
 * power-of-two scaling, d(integral)/d(d_k) and d(integral)/d(e_j).  That
 * costs about three times the integral, whatever the number of parameters;
 * the chain rule from these partials to the parameters is the generated
 * kernels' (templates/gradient_kernel.c.j2, road_gradient_kernel.c.j2), with
 * SymPy's slopes of every coefficient.
 *
 * Every loop's innermost level runs over the lanes, so each body is one
 * vector operation; n and the weighting's order m are compile-time constants
 * in each instance (HC_INTEGRAL_GRADIENT_INSTANCE, HC_ROAD_GRADIENT_INSTANCE),
 * which every model of that order shares.
 */
#ifndef HC_GRADIENT_LANES_H
#define HC_GRADIENT_LANES_H

#include "expm_gradient.h"
#include "wheelbase_delay.h" /* HC_NOINLINE, HC_DELAY_CANCELLATION */

/* For the generated chain rules, sums of hundreds of products over the
 * lanes: GCC's -O3 loop passes (induction variables above all) take tens of
 * seconds on each for no speed that matters (they are a few per cent of a
 * gradient), so they are compiled at -O1. */
#if defined(__GNUC__) && !defined(__clang__)
#define HC_LONG_SUMS __attribute__((optimize("O1")))
#else
#define HC_LONG_SUMS
#endif

/* D's Routh table with what its adjoint needs.  Workspace: HC_TAPE_SIZE(n)
 * lanes, the table at level n - k holding A_k (n + 1 entries a row). */
typedef struct {
    int n;
    hc_lanes *a, *inverse, *alpha, *scale_e;
    hc_lanes first, m, unit, stable;
} hc_tape;
#define HC_TAPE_SIZE(n) ((n) * ((n) + 1) + 3 * (n))

/* An ISO 2631-1 weighting W = W_num / W_den as the gradient kernels take it. */
typedef struct {
    int order;                  /* m, W_den's degree */
    const double *numerator;    /* W_num ascending, m coefficients */
    const double *denominator;  /* W_den descending, m + 1, monic */
    int poles;                  /* its poles p_k in the upper half plane */
    const double *pole_re, *pole_im, *rho_re, *rho_im; /* p_k, Res_(p_k) W(s) W(-s) */
    const double *power_re, *power_im; /* p_k^j, j = 0 .. n, at [k (n + 1) + j] */
} hc_weighting;

/* A mean square's integral and its partials over D (n + 1) and N: N has n
 * coefficients, or n + 1 under a weighting (N + f D, the feed-through's term
 * last), whose integral is then of W_num N / (W_den D).  value, d_bar, e_bar;
 * usable[l] 1 where the route applies (D Hurwitz by its own pivots). */

/* One output under a road: S0 times
 *   value = p_f^2 J_f + p_r^2 J_r + 2 p_f p_r C,
 * C the cross term through the mixed numerator M = sum_i r_i N_f,i, r = c E
 * (E = expm(A tau), states[i n + j] = N_f,i's coefficient j): the bilinear
 * form of M and the rear numerator, over D or, weighted, over W_den D with
 * both times W_num, plus the weighting's pole terms (derive/road_context.py).
 * Gives the value and the adjoints of the front and rear numerators (n, or
 * n + 1 weighted), D, the row c, the state numerators, tau (through the pole
 * terms), and the exponential's seed w = c^T r_bar (n x n); usable[l] is 0
 * where D is not Hurwitz by its own pivots or where the pole terms cancel. */
typedef struct {
    double front_weight, rear_weight; /* p_f, p_r */
    const hc_weighting *weighting;    /* or NULL */
    const hc_lanes *d, *front, *rear, *c, *e, *states, *tau;
    hc_lanes *value, *d_bar, *front_bar, *rear_bar, *c_bar, *states_bar, *tau_bar, *w, *usable;
} hc_road_output;

#define LANES for (int l = 0; l < HC_LANES; l++)

HC_ALWAYS_INLINE void hc_tape_prepare(hc_tape *t, const int n, hc_lanes *work, const hc_lanes *d)
{
    const int row = n + 1;
    hc_lanes *a = work;
    t->n = n;
    t->a = a;
    t->inverse = work + n * row;
    t->alpha = t->inverse + n;
    t->scale_e = t->alpha + n;
    hc_lanes factor, down, up;
    LANES {
        const double first = hc_binary_exponent(d[0][l]);
        const double last = hc_binary_exponent(d[n][l]);
        const double m = hc_round((last - first) / n);
        t->first[l] = first;
        t->m[l] = m;
        t->unit[l] = HC_PI * hc_power_of_two(m);
        t->stable[l] = hc_pick((d[0][l] > 0.0) & (d[n][l] > 0.0), 1.0, 0.0);
        factor[l] = hc_power_of_two(-first);
        down[l] = hc_power_of_two(-m);
        up[l] = hc_power_of_two(m);
    }
    /* a[k] = d[k] 2^(-first - m k); scale_e[j] = 2^(-first + m (j - n)), as astrom.h */
    for (int k = 0; k <= n; k++)
        LANES {
            a[k][l] = d[k][l] * factor[l];
            factor[l] *= down[l];
        }
    LANES factor[l] = hc_power_of_two(-t->first[l]) * hc_power_of_two(-t->m[l] * n);
    for (int j = 0; j < n; j++)
        LANES {
            t->scale_e[j][l] = factor[l];
            factor[l] *= up[l];
        }
    for (int k = n; k >= 1; k--) {
        const int level = n - k;
        hc_lanes *here = a + level * row, *below = a + (level + 1) * row;
        LANES {
            const double pivot = here[1][l];
            const int fine = (pivot > 0.0) & (pivot < INFINITY);
            t->stable[l] = hc_pick(fine, t->stable[l], 0.0);
            t->inverse[level][l] = 1.0 / pivot;
            t->alpha[level][l] = here[0][l] * t->inverse[level][l];
        }
        if (k == 1)
            break;
        for (int i = 0; i < k; i++) {
            if (i % 2 == 0) {
                LANES below[i][l] = here[i + 1][l];
            } else if (i + 2 <= k) {
                LANES below[i][l] = here[i + 1][l] - t->alpha[level][l] * here[i + 2][l];
            } else {
                LANES below[i][l] = here[i + 1][l];
            }
        }
    }
}

HC_ALWAYS_INLINE void hc_tape_numerator(const hc_tape *t, const hc_lanes *e, hc_lanes *b)
{
    const int n = t->n, row = n + 1;
    for (int i = 0; i < n; i++)
        LANES b[i][l] = e[n - 1 - i][l] * t->scale_e[n - 1 - i][l];
    for (int k = n; k >= 2; k--) {
        const int level = n - k;
        const hc_lanes *here = b + level * n, *table = t->a + level * row;
        hc_lanes *below = b + (level + 1) * n, beta;
        LANES beta[l] = here[0][l] * t->inverse[level][l];
        for (int i = 0; i + 1 < k; i++) {
            if (i % 2 == 0) {
                LANES below[i][l] = here[i + 1][l];
            } else {
                LANES below[i][l] = here[i + 1][l] - beta[l] * table[i + 2][l];
            }
        }
    }
}

HC_ALWAYS_INLINE void hc_tape_form(const hc_tape *t, const hc_lanes *p, const hc_lanes *q, double seed,
                  hc_lanes *p0_bar, hc_lanes *q0_bar, hc_lanes *a_bar, hc_lanes *value)
{
    const int n = t->n, row = n + 1;
    hc_lanes total;
    LANES total[l] = 0.0;
    for (int level = 0; level < n; level++) {
        const hc_lanes *table = t->a + level * row;
        hc_lanes *table_bar = a_bar + level * row;
        LANES {
            const double a0 = table[0][l], inv = t->inverse[level][l];
            const double weight = inv / a0; /* 1 / (a_0 a_1) */
            const double p0 = p[level * n][l], q0 = q[level * n][l];
            const double term = p0 * q0 * weight, scaled = seed * t->unit[l];
            total[l] += term;
            p0_bar[level][l] += scaled * q0 * weight;
            q0_bar[level][l] += scaled * p0 * weight;
            table_bar[0][l] -= scaled * term / a0;
            table_bar[1][l] -= scaled * term * inv;
        }
    }
    LANES (*value)[l] = t->unit[l] * total[l];
}

HC_ALWAYS_INLINE void hc_tape_numerator_reverse(const hc_tape *t, const hc_lanes *b, const hc_lanes *b0_bar,
                               hc_lanes *a_bar, hc_lanes *e_bar)
{
    const int n = t->n, row = n + 1;
    hc_lanes below[HC_ASTROM_MAX_ORDER], here_bar[HC_ASTROM_MAX_ORDER];
    for (int k = 1; k <= n; k++) {
        const int level = n - k;
        const hc_lanes *table = t->a + level * row;
        hc_lanes *table_bar = a_bar + level * row;
        hc_lanes beta, beta_bar;
        LANES {
            beta[l] = b[level * n][l] * t->inverse[level][l];
            beta_bar[l] = 0.0;
        }
        for (int i = 0; i < k; i++)
            LANES here_bar[i][l] = 0.0;
        for (int i = 0; i + 1 < k; i++) {
            LANES here_bar[i + 1][l] += below[i][l];
            if (i % 2 == 1)
                LANES {
                    beta_bar[l] -= below[i][l] * table[i + 2][l];
                    table_bar[i + 2][l] -= beta[l] * below[i][l];
                }
        }
        LANES {
            const double inv = t->inverse[level][l];
            here_bar[0][l] += b0_bar[level][l] + beta_bar[l] * inv;
            table_bar[1][l] -= beta_bar[l] * beta[l] * inv;
        }
        for (int i = 0; i < k; i++)
            LANES below[i][l] = here_bar[i][l];
    }
    for (int j = 0; j < n; j++)
        LANES e_bar[j][l] = below[n - 1 - j][l] * t->scale_e[j][l];
}

HC_ALWAYS_INLINE void hc_tape_reverse(const hc_tape *t, hc_lanes *a_bar, hc_lanes *d_bar)
{
    const int n = t->n, row = n + 1;
    for (int k = 2; k <= n; k++) {
        const int level = n - k; /* level + 1 is done: undo its step */
        const hc_lanes *table = t->a + level * row;
        hc_lanes *here = a_bar + level * row, *below = a_bar + (level + 1) * row, alpha_bar;
        LANES alpha_bar[l] = 0.0;
        for (int i = 0; i < k; i++) {
            LANES here[i + 1][l] += below[i][l];
            if (i % 2 == 1 && i + 2 <= k)
                LANES {
                    alpha_bar[l] -= below[i][l] * table[i + 2][l];
                    here[i + 2][l] -= t->alpha[level][l] * below[i][l];
                }
        }
        LANES {
            here[0][l] += alpha_bar[l] * t->inverse[level][l];
            here[1][l] -= alpha_bar[l] * t->alpha[level][l] * t->inverse[level][l];
        }
    }
    hc_lanes factor, down;
    LANES {
        factor[l] = hc_power_of_two(-t->first[l]);
        down[l] = hc_power_of_two(-t->m[l]);
    }
    for (int k = 0; k <= n; k++)
        LANES {
            d_bar[k][l] = a_bar[k][l] * factor[l];
            factor[l] *= down[l];
        }
}

/* Zeroed lanes. */
HC_ALWAYS_INLINE void hc_clear(hc_lanes *x, int count)
{
    for (int k = 0; k < count; k++)
        LANES x[k][l] = 0.0;
}

/* f (size + m terms) = x (size) times the constant polynomial c (m + 1 or m terms). */
HC_ALWAYS_INLINE void hc_times(const hc_lanes *x, int size, const double *c, int terms, hc_lanes *f)
{
    for (int k = 0; k < size; k++)
        for (int j = 0; j < terms; j++)
            LANES f[k + j][l] += x[k][l] * c[j];
}

/* x_bar (size) = the correlation of f_bar with c: the adjoint of hc_times(). */
HC_ALWAYS_INLINE void hc_times_reverse(const hc_lanes *f_bar, int size, const double *c, int terms,
                          hc_lanes *x_bar)
{
    for (int k = 0; k < size; k++) {
        LANES x_bar[k][l] = 0.0;
        for (int j = 0; j < terms; j++)
            LANES x_bar[k][l] += f_bar[k + j][l] * c[j];
    }
}

#define MAX_N HC_ASTROM_MAX_ORDER

/* One point's integral |N(jw)/D(jw)|^2 dw (D = d[0] s^n + .. + d[n],
 * N = e[0] + .. + e[n-1] s^(n-1)) with d_bar[k] = d/d d[k] and e_bar[j] =
 * d/d e[j], the recursion and its adjoint in one: with n a compile-time
 * constant its loops unroll and its arrays become registers, so that the
 * lanes loop around a call vectorises.  *stable is 0 where a pivot of D's
 * table is not positive and finite (the numbers are then meaningless). */
HC_ALWAYS_INLINE double hc_routh_gradient(const int n, const double *d,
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
        total = hc_multiply_add(0, b[level][0], beta[level] / a[level][0], total);
        if (k == 1)
            break;
        HC_UNROLL
        for (int i = 0; i < k; i++) {
            const double next = i + 2 <= k ? a[level][i + 2] : 0.0;
            a[level + 1][i] = (i % 2 == 0) ? a[level][i + 1]
                                           : hc_multiply_add(0, -alpha[level], next,
                                                             a[level][i + 1]);
        }
        HC_UNROLL
        for (int i = 0; i + 1 < k; i++)
            b[level + 1][i] = (i % 2 == 0) ? b[level][i + 1]
                                           : hc_multiply_add(0, -beta[level],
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
                    alpha_bar = hc_multiply_add(0, -a_bar[i], a[level][i + 2], alpha_bar);
                    A[i + 2] = hc_multiply_add(0, -alpha[level], a_bar[i], A[i + 2]);
                }
            }
            HC_UNROLL
            for (int i = 0; i + 1 < k; i++) {
                B[i + 1] += b_bar[i];
                if (i % 2 == 1) {
                    beta_bar = hc_multiply_add(0, -b_bar[i], a[level][i + 2], beta_bar);
                    A[i + 2] = hc_multiply_add(0, -beta[level], b_bar[i], A[i + 2]);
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


HC_ALWAYS_INLINE void hc_integral_gradient(const int n, const int m, const hc_weighting *w,
                                           const hc_lanes *d, const hc_lanes *e, hc_lanes *value,
                                           hc_lanes *d_bar, hc_lanes *e_bar, hc_lanes *usable)
{
    const int N = n + m, size = m > 0 ? n + 1 : n;
    HC_INDEPENDENT_ITERATIONS
    LANES {
        double F[MAX_N + 1] = {0.0}, E[MAX_N] = {0.0}, F_bar[MAX_N + 1], E_bar[MAX_N];
        hc_flag stable;
        if (m > 0) {
            /* the products with the weighting's polynomials, and back by correlation */
            HC_UNROLL
            for (int k = 0; k <= n; k++)
                HC_UNROLL
                for (int j = 0; j <= m; j++)
                    F[k + j] += d[k][l] * w->denominator[j];
            HC_UNROLL
            for (int k = 0; k <= n; k++)
                HC_UNROLL
                for (int j = 0; j < m; j++)
                    E[k + j] += e[k][l] * w->numerator[j];
        } else {
            HC_UNROLL
            for (int k = 0; k <= n; k++)
                F[k] = d[k][l];
            HC_UNROLL
            for (int j = 0; j < n; j++)
                E[j] = e[j][l];
        }
        (*value)[l] = hc_routh_gradient(N, F, E, F_bar, E_bar, &stable);
        (*usable)[l] = hc_pick(stable, 1.0, 0.0);
        HC_UNROLL
        for (int k = 0; k <= n; k++) {
            double total = 0.0;
            HC_UNROLL
            for (int j = 0; j <= m; j++)
                total += F_bar[k + j] * (m > 0 ? w->denominator[j] : 1.0);
            d_bar[k][l] = total;
        }
        HC_UNROLL
        for (int k = 0; k < size; k++) {
            double total = 0.0;
            if (m > 0)
                HC_UNROLL
                for (int j = 0; j < m; j++)
                    total += E_bar[k + j] * w->numerator[j];
            else
                total = E_bar[k];
            e_bar[k][l] = total;
        }
    }
}

/* The weighting's pole terms of the cross term, 2 Re(q_k G_k) per pole of the
 * upper half plane (the conjugate's is its conjugate), q_k = 2 pi rho_k
 * H_r(-p_k), G_k = e^(p_k tau) H_f(p_k) - M(p_k) / D(p_k), times sigma into
 * cross; their size (as the road kernel measures it) into size; sigma times
 * their slopes into the adjoints. */
HC_ALWAYS_INLINE void hc_pole_terms(const int n, const hc_road_output *o, const hc_lanes *mixed, double sigma,
                       hc_lanes *cross, hc_lanes *size, hc_lanes *mixed_bar)
{
    const hc_weighting *w = o->weighting;
    const double twice = 2.0 * sigma;
    for (int k = 0; k < w->poles; k++) {
        const double *re = w->power_re + k * (n + 1), *im = w->power_im + k * (n + 1);
        hc_lanes dp_re, dp_im, dm_re, dm_im, f_re, f_im, r_re, r_im, m_re, m_im;
        LANES dp_re[l] = dp_im[l] = dm_re[l] = dm_im[l] = f_re[l] = f_im[l] = 0.0;
        LANES r_re[l] = r_im[l] = m_re[l] = m_im[l] = 0.0;
        for (int j = 0; j <= n; j++) {
            const double sign = j % 2 == 0 ? 1.0 : -1.0; /* (-p)^j = (-1)^j p^j */
            LANES {
                const double dj = o->d[n - j][l];
                dp_re[l] += dj * re[j];
                dp_im[l] += dj * im[j];
                dm_re[l] += sign * dj * re[j];
                dm_im[l] += sign * dj * im[j];
                f_re[l] += o->front[j][l] * re[j];
                f_im[l] += o->front[j][l] * im[j];
                r_re[l] += sign * o->rear[j][l] * re[j];
                r_im[l] += sign * o->rear[j][l] * im[j];
            }
            if (j < n)
                LANES {
                    m_re[l] += mixed[j][l] * re[j];
                    m_im[l] += mixed[j][l] * im[j];
                }
        }
        /* seeds of each coefficient's slope: 2 sigma Re(x_j p^j) or Re(x_j (-p)^j) */
        hc_lanes rear_re, rear_im, front_re, front_im, mix_re, mix_im, dp_seed_re, dp_seed_im;
        hc_lanes dm_seed_re, dm_seed_im;
        LANES {
            const double u_size = 1.0 / (dp_re[l] * dp_re[l] + dp_im[l] * dp_im[l]);
            const double u_re = dp_re[l] * u_size, u_im = -dp_im[l] * u_size;   /* 1 / D(p) */
            const double v_size = 1.0 / (dm_re[l] * dm_re[l] + dm_im[l] * dm_im[l]);
            const double v_re = dm_re[l] * v_size, v_im = -dm_im[l] * v_size;   /* 1 / D(-p) */
            const double hf_re = f_re[l] * u_re - f_im[l] * u_im, hf_im = f_re[l] * u_im + f_im[l] * u_re;
            const double hr_re = r_re[l] * v_re - r_im[l] * v_im, hr_im = r_re[l] * v_im + r_im[l] * v_re;
            const double rs_re = m_re[l] * u_re - m_im[l] * u_im, rs_im = m_re[l] * u_im + m_im[l] * u_re;
            const double rho_re = 2.0 * HC_PI * w->rho_re[k], rho_im = 2.0 * HC_PI * w->rho_im[k];
            const double q_re = rho_re * hr_re - rho_im * hr_im, q_im = rho_re * hr_im + rho_im * hr_re;
            const double tau = (*o->tau)[l];
            double sine, cosine;
            const double angle = w->pole_im[k] * tau;
            hc_sincos(hc_pick(angle < 1048576.0, angle, 0.0), &sine, &cosine);
            const double growth = hc_exp_nonpositive(w->pole_re[k] * tau);
            const double ep_re = growth * cosine, ep_im = growth * sine;
            const double delayed_re = ep_re * hf_re - ep_im * hf_im;
            const double delayed_im = ep_re * hf_im + ep_im * hf_re;
            const double g_re = delayed_re - rs_re, g_im = delayed_im - rs_im;
            cross[0][l] += twice * (q_re * g_re - q_im * g_im);
            size[0][l] += 2.0 * (fabs(q_re) + fabs(q_im))
                          * (fabs(delayed_re) + fabs(delayed_im) + fabs(rs_re) + fabs(rs_im));
            /* dT/dR_j = 2 Re(rho G v (-p)^j), dT/dF_j = 2 Re(q e u p^j),
             * dT/dM_j = -2 Re(q u p^j), dT/dd_(n-j) = -2 Re(q G (v (-p)^j + u p^j)),
             * dT/dtau = 2 Re(q p e H_f(p)) */
            const double rg_re = rho_re * g_re - rho_im * g_im, rg_im = rho_re * g_im + rho_im * g_re;
            rear_re[l] = rg_re * v_re - rg_im * v_im;
            rear_im[l] = rg_re * v_im + rg_im * v_re;
            const double qe_re = q_re * ep_re - q_im * ep_im, qe_im = q_re * ep_im + q_im * ep_re;
            front_re[l] = qe_re * u_re - qe_im * u_im;
            front_im[l] = qe_re * u_im + qe_im * u_re;
            mix_re[l] = -(q_re * u_re - q_im * u_im);
            mix_im[l] = -(q_re * u_im + q_im * u_re);
            const double qg_re = q_re * g_re - q_im * g_im, qg_im = q_re * g_im + q_im * g_re;
            dp_seed_re[l] = -(qg_re * u_re - qg_im * u_im);
            dp_seed_im[l] = -(qg_re * u_im + qg_im * u_re);
            dm_seed_re[l] = -(qg_re * v_re - qg_im * v_im);
            dm_seed_im[l] = -(qg_re * v_im + qg_im * v_re);
            const double qeh_re = qe_re * hf_re - qe_im * hf_im, qeh_im = qe_re * hf_im + qe_im * hf_re;
            (*o->tau_bar)[l] += twice * (qeh_re * re[1] - qeh_im * im[1]);
        }
        for (int j = 0; j <= n; j++) {
            const double sign = j % 2 == 0 ? 1.0 : -1.0;
            LANES {
                o->rear_bar[j][l] += twice * sign * (rear_re[l] * re[j] - rear_im[l] * im[j]);
                o->front_bar[j][l] += twice * (front_re[l] * re[j] - front_im[l] * im[j]);
                o->d_bar[n - j][l] += twice * (sign * (dm_seed_re[l] * re[j] - dm_seed_im[l] * im[j])
                                               + (dp_seed_re[l] * re[j] - dp_seed_im[l] * im[j]));
            }
            if (j < n)
                LANES mixed_bar[j][l] += twice * (mix_re[l] * re[j] - mix_im[l] * im[j]);
        }
    }
}

HC_ALWAYS_INLINE void hc_road_output_gradient(const int n, const int m, const hc_road_output *o)
{
    const int N = n + m;
    const int size = m > 0 ? n + 1 : n;
    const double front_weight = o->front_weight * o->front_weight;
    const double rear_weight = o->rear_weight * o->rear_weight;
    const double sigma = 2.0 * o->front_weight * o->rear_weight;
    hc_lanes r[HC_EXPM_MAX_ORDER], mixed[HC_EXPM_MAX_ORDER], mixed_bar[HC_EXPM_MAX_ORDER];
    hc_lanes r_bar[HC_EXPM_MAX_ORDER];
    /* r = c E, M = sum_i r_i N_f,i */
    for (int j = 0; j < n; j++) {
        LANES r[j][l] = 0.0;
        for (int i = 0; i < n; i++)
            LANES r[j][l] += o->c[i][l] * o->e[i * n + j][l];
    }
    for (int j = 0; j < n; j++) {
        LANES mixed[j][l] = 0.0;
        for (int i = 0; i < n; i++)
            LANES mixed[j][l] += r[i][l] * o->states[i * n + j][l];
    }
    hc_lanes work[HC_TAPE_SIZE(MAX_N)], a_bar[MAX_N * (MAX_N + 1)];
    hc_lanes bf[MAX_N * MAX_N], br[MAX_N * MAX_N], bm[MAX_N * MAX_N];
    hc_lanes bf0[MAX_N], br0[MAX_N], bm0[MAX_N];
    hc_lanes F[MAX_N + 1], Ef[MAX_N], Er[MAX_N], Em[MAX_N];
    hc_lanes F_bar[MAX_N + 1], Ef_bar[MAX_N], Er_bar[MAX_N], Em_bar[MAX_N];
    const hc_lanes *f = o->d, *ef = o->front, *er = o->rear, *em = mixed;
    if (m > 0) {
        const hc_weighting *w = o->weighting;
        hc_clear(F, N + 1);
        hc_clear(Ef, N);
        hc_clear(Er, N);
        hc_clear(Em, N);
        hc_times(o->d, n + 1, w->denominator, m + 1, F);
        hc_times(o->front, n + 1, w->numerator, m, Ef);
        hc_times(o->rear, n + 1, w->numerator, m, Er);
        hc_times(mixed, n, w->numerator, m, Em);
        f = F;
        ef = Ef;
        er = Er;
        em = Em;
    }
    hc_tape t;
    hc_tape_prepare(&t, N, work, f);
    hc_tape_numerator(&t, ef, bf);
    hc_tape_numerator(&t, er, br);
    hc_tape_numerator(&t, em, bm);
    hc_clear(a_bar, N * (N + 1));
    hc_clear(bf0, N);
    hc_clear(br0, N);
    hc_clear(bm0, N);
    hc_lanes jf, jr, cross, spread;
    hc_tape_form(&t, bf, bf, front_weight, bf0, bf0, a_bar, &jf);
    hc_tape_form(&t, br, br, rear_weight, br0, br0, a_bar, &jr);
    hc_tape_form(&t, bm, br, sigma, bm0, br0, a_bar, &cross);
    hc_lanes direct;
    LANES {
        direct[l] = front_weight * jf[l] + rear_weight * jr[l];
        cross[l] *= sigma;
        spread[l] = 0.0;
        (*o->tau_bar)[l] = 0.0;
    }
    hc_tape_numerator_reverse(&t, bf, bf0, a_bar, Ef_bar);
    hc_tape_numerator_reverse(&t, br, br0, a_bar, Er_bar);
    hc_tape_numerator_reverse(&t, bm, bm0, a_bar, Em_bar);
    hc_tape_reverse(&t, a_bar, F_bar);
    if (m > 0) {
        const hc_weighting *w = o->weighting;
        hc_times_reverse(F_bar, n + 1, w->denominator, m + 1, o->d_bar);
        hc_times_reverse(Ef_bar, n + 1, w->numerator, m, o->front_bar);
        hc_times_reverse(Er_bar, n + 1, w->numerator, m, o->rear_bar);
        hc_times_reverse(Em_bar, n, w->numerator, m, mixed_bar);
        hc_pole_terms(n, o, mixed, sigma, &cross, &spread, mixed_bar);
    } else {
        for (int k = 0; k <= n; k++)
            LANES o->d_bar[k][l] = F_bar[k][l];
        for (int j = 0; j < size; j++)
            LANES {
                o->front_bar[j][l] = Ef_bar[j][l];
                o->rear_bar[j][l] = Er_bar[j][l];
            }
        for (int j = 0; j < n; j++)
            LANES mixed_bar[j][l] = Em_bar[j][l];
    }
    /* through M = sum_i r_i N_f,i and r = c E */
    for (int i = 0; i < n; i++) {
        LANES r_bar[i][l] = 0.0;
        for (int j = 0; j < n; j++)
            LANES {
                o->states_bar[i * n + j][l] = r[i][l] * mixed_bar[j][l];
                r_bar[i][l] += mixed_bar[j][l] * o->states[i * n + j][l];
            }
    }
    for (int i = 0; i < n; i++) {
        LANES o->c_bar[i][l] = 0.0;
        for (int j = 0; j < n; j++)
            LANES {
                o->c_bar[i][l] += o->e[i * n + j][l] * r_bar[j][l];
                o->w[i * n + j][l] = o->c[i][l] * r_bar[j][l];
            }
    }
    LANES {
        (*o->value)[l] = direct[l] + cross[l];
        /* where the pole terms cancel, the state-space route (the runtime) */
        const int clean = spread[l] <= HC_DELAY_CANCELLATION * direct[l];
        (*o->usable)[l] = hc_pick((t.stable[l] != 0.0) & clean, 1.0, 0.0);
    }
}

#undef LANES

#undef MAX_N

/* hc_integral_gradient and hc_road_output_gradient of order N under a weighting
 * of order M (0: none), out of line once per (N, M), in the generated
 * gradient_order<N>.c (templates/gradient_instances.c.j2). */
#define HC_INTEGRAL_GRADIENT_DECLARE(N, M)                                                         \
    void hc_integral_gradient_##N##_##M(const hc_weighting *w, const hc_lanes *d,                \
                                        const hc_lanes *e, hc_lanes *value, hc_lanes *d_bar,      \
                                        hc_lanes *e_bar, hc_lanes *usable);
#define HC_INTEGRAL_GRADIENT_INSTANCE(N, M)                                                        \
    HC_SIMD_CLONES                                                                                \
    void hc_integral_gradient_##N##_##M(const hc_weighting *w, const hc_lanes *d,                \
                                        const hc_lanes *e, hc_lanes *value, hc_lanes *d_bar,      \
                                        hc_lanes *e_bar, hc_lanes *usable)                        \
    {                                                                                             \
        hc_integral_gradient((N), (M), w, d, e, value, d_bar, e_bar, usable);                    \
    }
#define HC_ROAD_GRADIENT_DECLARE(N, M)                                                             \
    void hc_road_output_gradient_##N##_##M(const hc_road_output *o);
#define HC_ROAD_GRADIENT_INSTANCE(N, M)                                                            \
    HC_SIMD_CLONES                                                                                \
    void hc_road_output_gradient_##N##_##M(const hc_road_output *o)                               \
    {                                                                                             \
        hc_road_output_gradient((N), (M), o);                                                     \
    }

#endif
