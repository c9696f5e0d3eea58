/* simulate.c: the time-domain simulator's loop over realisations and steps.
 *
 * Hand-written; compiled into halfcar._kernels beside the generated kernels.
 * halfcar/simulation.py prepares every matrix (the exact discretisation of
 * each damper mode, the output rows, the damper rows) and calls
 * halfcar_simulate() on a range of realisations, one range per thread.
 *
 * One step of realisation r, mode m (bit j of m set: damper j is on):
 *     y_k     = C_m x_k                  (accumulated: sum of y_k^2 per output)
 *     x_(k+1) = Phi_m x_k + L_m z_k,     z_k ~ N(0, I)
 * where Phi_m = expm(A_m dt) and L_m L_m^T = Q_m, the covariance of the
 * white input's contribution over one step (Van Loan), so the linear parts
 * are discretised exactly.  The mode is chosen at t_k by paper Eq. 5:
 * damper j is on where v_1 v_12 >= 0, v_1 = corner_j x_k and v_12 either
 * relative_j x_k (a state difference, the plain rule) or, where v_12 holds
 * the white input velocity itself and has no value at an instant, the
 * deflection's increment over the step just taken (its average over that
 * step; the sign test does not need the division by dt).
 *
 * Random numbers: xoshiro256++ (Blackman and Vigna), seeded by splitmix64
 * from the seed; realisation r uses the generator jumped r times (2^128
 * draws apart), so its draws do not depend on how realisations are split
 * between threads.  Normals by the ziggurat method.
 */
#include <math.h>
#include <stdint.h>
#include <stdlib.h>
#include <string.h>

#include "halfcar_api.h"

#define HC_SIM_MAX_ORDER 64
#define HC_SIM_MAX_DAMPERS 16

typedef struct {
    uint64_t s[4];
} hc_rng;

static inline uint64_t hc_rotl(uint64_t x, int k) { return (x << k) | (x >> (64 - k)); }

static inline uint64_t hc_next(hc_rng *g)
{
    uint64_t *s = g->s;
    const uint64_t result = hc_rotl(s[0] + s[3], 23) + s[0];
    const uint64_t t = s[1] << 17;
    s[2] ^= s[0];
    s[3] ^= s[1];
    s[1] ^= s[2];
    s[0] ^= s[3];
    s[2] ^= t;
    s[3] = hc_rotl(s[3], 45);
    return result;
}

/* Advance by 2^128 draws: the generator's published jump polynomial. */
static void hc_jump(hc_rng *g)
{
    static const uint64_t JUMP[] = {0x180ec6d33cfd0abaULL, 0xd5a61266f0c9392cULL,
        0xa9582618e03fc9aaULL, 0x39abdc4529b1661cULL};
    uint64_t s0 = 0, s1 = 0, s2 = 0, s3 = 0;
    for (int i = 0; i < 4; i++) {
        for (int b = 0; b < 64; b++) {
            if (JUMP[i] & ((uint64_t)1 << b)) {
                s0 ^= g->s[0];
                s1 ^= g->s[1];
                s2 ^= g->s[2];
                s3 ^= g->s[3];
            }
            hc_next(g);
        }
    }
    g->s[0] = s0;
    g->s[1] = s1;
    g->s[2] = s2;
    g->s[3] = s3;
}

static uint64_t hc_splitmix64(uint64_t *x)
{
    uint64_t z = (*x += 0x9e3779b97f4a7c15ULL);
    z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ULL;
    z = (z ^ (z >> 27)) * 0x94d049bb133111ebULL;
    return z ^ (z >> 31);
}

static void hc_seed(hc_rng *g, uint64_t seed)
{
    uint64_t x = seed;
    for (int i = 0; i < 4; i++) g->s[i] = hc_splitmix64(&x);
}

/* Uniform on (0, 1]: never 0, so the logarithms below are finite. */
static inline double hc_uniform(hc_rng *g) { return ((hc_next(g) >> 11) + 1) * 0x1.0p-53; }

/* Normals by the ziggurat method of Marsaglia and Tsang (J. Stat. Softw. 5(8),
 * 2000), 128 layers; the layer and the value come from different bits of one
 * 64-bit draw (Doornik, 2005, on the original's correlation between them). */
#define HC_ZIGGURAT_R 3.442619855899
#define HC_ZIGGURAT_V 9.91256303526217e-3

typedef struct {
    uint32_t k[128];
    double w[128];
    double f[128];
} hc_ziggurat;

static void hc_ziggurat_tables(hc_ziggurat *z)
{
    const double m1 = 2147483648.0;
    double dn = HC_ZIGGURAT_R, tn = dn;
    const double q = HC_ZIGGURAT_V / exp(-0.5 * dn * dn);
    z->k[0] = (uint32_t)((dn / q) * m1);
    z->k[1] = 0;
    z->w[0] = q / m1;
    z->w[127] = dn / m1;
    z->f[0] = 1.0;
    z->f[127] = exp(-0.5 * dn * dn);
    for (int i = 126; i >= 1; i--) {
        dn = sqrt(-2.0 * log(HC_ZIGGURAT_V / dn + exp(-0.5 * dn * dn)));
        z->k[i + 1] = (uint32_t)((dn / tn) * m1);
        tn = dn;
        z->f[i] = exp(-0.5 * dn * dn);
        z->w[i] = dn / m1;
    }
}

static double hc_normal_slow(hc_rng *g, const hc_ziggurat *z, int32_t value, int layer)
{
    for (;;) {
        const double x = value * z->w[layer];
        if (layer == 0) { /* the tail beyond R, exactly (Marsaglia 1964) */
            double t, y;
            do {
                t = -log(hc_uniform(g)) / HC_ZIGGURAT_R;
                y = -log(hc_uniform(g));
            } while (y + y < t * t);
            return value > 0 ? HC_ZIGGURAT_R + t : -HC_ZIGGURAT_R - t;
        }
        if (z->f[layer] + hc_uniform(g) * (z->f[layer - 1] - z->f[layer]) < exp(-0.5 * x * x))
            return x;
        const uint64_t u = hc_next(g);
        layer = (int)(u & 127);
        value = (int32_t)(uint32_t)(u >> 32);
        if ((uint32_t)llabs((long long)value) < z->k[layer]) return value * z->w[layer];
    }
}

static inline double hc_normal(hc_rng *g, const hc_ziggurat *z)
{
    const uint64_t u = hc_next(g);
    const int layer = (int)(u & 127);
    const int32_t value = (int32_t)(uint32_t)(u >> 32);
    if ((uint32_t)llabs((long long)value) < z->k[layer]) return value * z->w[layer];
    return hc_normal_slow(g, z, value, layer);
}

static inline double hc_dot(int64_t n, const double *row, const double *x)
{
    double sum = 0.0;
    for (int64_t j = 0; j < n; j++) sum += row[j] * x[j];
    return sum;
}

/* x_out = M x (M: rows x cols, row major). */
static inline void hc_multiply(int64_t rows, int64_t cols, const double *M, const double *x,
    double *x_out)
{
    for (int64_t i = 0; i < rows; i++) x_out[i] = hc_dot(cols, M + i * cols, x);
}

/* Each output's y = rows x added squared to sum, and stored in trace where given. */
static inline void hc_record(int64_t n, int64_t n_out, const double *rows, const double *x,
    double *sum, double *trace)
{
    for (int64_t i = 0; i < n_out; i++) {
        const double y = hc_dot(n, rows + i * n, x);
        sum[i] += y * y;
        if (trace) trace[i] = y;
    }
}

int halfcar_simulate(int64_t n, int64_t n_noise, int64_t n_out, int64_t n_dampers,
    const double *phi, const double *noise, const double *out_rows, const double *initial,
    const double *corner, const double *deflection, const double *relative,
    const int32_t *increment, int64_t burn_in, int64_t steps, uint64_t seed, int64_t first,
    int64_t count, double *sums, double *on_steps, double *history)
{
    if (n < 1 || n > HC_SIM_MAX_ORDER || n_noise < 0 || n_noise > n || n_out < 0
        || n_dampers < 0 || n_dampers > HC_SIM_MAX_DAMPERS || burn_in < 0 || steps < 0
        || first < 0 || count < 0)
        return 1;
    double x[HC_SIM_MAX_ORDER], next[HC_SIM_MAX_ORDER], z[HC_SIM_MAX_ORDER];
    double previous[HC_SIM_MAX_DAMPERS];
    hc_ziggurat zig;
    hc_ziggurat_tables(&zig);
    hc_rng base;
    hc_seed(&base, seed);
    for (int64_t r = 0; r < first; r++) hc_jump(&base);

    for (int64_t r = 0; r < count; r++) {
        hc_rng g = base;
        hc_jump(&base);
        double *sum = sums + r * n_out;
        double *on = on_steps + r * n_dampers;
        double *trace = history ? history + r * steps * n_out : NULL;
        for (int64_t i = 0; i < n_out; i++) sum[i] = 0.0;
        for (int64_t j = 0; j < n_dampers; j++) on[j] = 0.0;

        for (int64_t i = 0; i < n; i++) z[i] = hc_normal(&g, &zig);
        hc_multiply(n, n, initial, z, x);
        /* No step taken yet: the first increment is zero, which Eq. 5 counts as on. */
        for (int64_t j = 0; j < n_dampers; j++) previous[j] = hc_dot(n, deflection + j * n, x);

        for (int64_t k = 0; k < burn_in + steps; k++) {
            int64_t mode = 0;
            for (int64_t j = 0; j < n_dampers; j++) {
                const double v1 = hc_dot(n, corner + j * n, x);
                double v12;
                if (increment[j]) {
                    const double now = hc_dot(n, deflection + j * n, x);
                    v12 = now - previous[j];
                    previous[j] = now;
                } else {
                    v12 = hc_dot(n, relative + j * n, x);
                }
                if (v1 * v12 >= 0.0) mode |= (int64_t)1 << j;
            }
            if (k >= burn_in) {
                hc_record(n, n_out, out_rows + mode * n_out * n, x, sum,
                    trace ? trace + (k - burn_in) * n_out : NULL);
                for (int64_t j = 0; j < n_dampers; j++) on[j] += (double)((mode >> j) & 1);
            }
            for (int64_t i = 0; i < n_noise; i++) z[i] = hc_normal(&g, &zig);
            const double *P = phi + mode * n * n;
            const double *L = noise + mode * n * n_noise;
            for (int64_t i = 0; i < n; i++)
                next[i] = hc_dot(n, P + i * n, x) + hc_dot(n_noise, L + i * n_noise, z);
            memcpy(x, next, (size_t)n * sizeof(double));
        }
    }
    return 0;
}

/* The same chain under a delayed road: the lagging inputs meet the profile
 * `delay` steps after the leading ones (tau = delay * dt exactly), under the
 * linear law (one mode).  Each step draws one interval of the road noise and
 * makes of it two increments, jointly Gaussian (noise, 2n x n_noise: rows
 * 0..n-1 the leading inputs' increment f, rows n..2n-1 the lagging inputs'
 * r): f goes into this step, r into the step `delay` later, kept until then
 * in a ring of `delay` increments.  So x_(k+1) = phi x_k + f_k + r_(k-delay)
 * is the exact sampling of the continuous system.  The ring starts with
 * fresh draws of r and x from `initial` (the burn-in forgets both).  `ring`
 * holds delay * n doubles of the caller's.  0 on success, 1 on bad sizes. */
int halfcar_simulate_delayed(int64_t n, int64_t n_noise, int64_t n_out, int64_t delay,
    const double *phi, const double *noise, const double *out_rows, const double *initial,
    int64_t burn_in, int64_t steps, uint64_t seed, int64_t first, int64_t count,
    double *ring, double *sums, double *history)
{
    if (n < 1 || n > HC_SIM_MAX_ORDER || n_noise < 0 || n_noise > 2 * n || n_out < 0
        || delay < 1 || burn_in < 0 || steps < 0 || first < 0 || count < 0)
        return 1;
    double x[HC_SIM_MAX_ORDER], next[HC_SIM_MAX_ORDER], z[2 * HC_SIM_MAX_ORDER];
    hc_ziggurat zig;
    hc_ziggurat_tables(&zig);
    hc_rng base;
    hc_seed(&base, seed);
    for (int64_t r = 0; r < first; r++) hc_jump(&base);

    for (int64_t r = 0; r < count; r++) {
        hc_rng g = base;
        hc_jump(&base);
        double *sum = sums + r * n_out;
        double *trace = history ? history + r * steps * n_out : NULL;
        for (int64_t i = 0; i < n_out; i++) sum[i] = 0.0;
        for (int64_t i = 0; i < n; i++) z[i] = hc_normal(&g, &zig);
        hc_multiply(n, n, initial, z, x);
        for (int64_t slot = 0; slot < delay; slot++) {
            for (int64_t i = 0; i < n_noise; i++) z[i] = hc_normal(&g, &zig);
            for (int64_t i = 0; i < n; i++)
                ring[slot * n + i] = hc_dot(n_noise, noise + (n + i) * n_noise, z);
        }
        for (int64_t k = 0; k < burn_in + steps; k++) {
            if (k >= burn_in)
                hc_record(n, n_out, out_rows, x, sum, trace ? trace + (k - burn_in) * n_out : NULL);
            double *pending = ring + (k % delay) * n; /* r drawn `delay` steps ago */
            for (int64_t i = 0; i < n_noise; i++) z[i] = hc_normal(&g, &zig);
            for (int64_t i = 0; i < n; i++)
                next[i] = hc_dot(n, phi + i * n, x) + hc_dot(n_noise, noise + i * n_noise, z)
                    + pending[i];
            for (int64_t i = 0; i < n; i++) /* this interval's lagging increment */
                pending[i] = hc_dot(n_noise, noise + (n + i) * n_noise, z);
            memcpy(x, next, (size_t)n * sizeof(double));
        }
    }
    return 0;
}
