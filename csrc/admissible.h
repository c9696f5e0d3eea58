/* Which points' arguments the kernels can evaluate, block by block.
 *
 * A parameter is admissible when it is finite and, for a positive-domain
 * one (mass, inertia, length), > 0; for a nonnegative one (a damper's
 * coefficient, a dissipation), >= 0.  Its magnitude must also lie within the
 * model's [lo, hi] (or be exactly 0): the generated polynomials have bounded
 * degree D, and lo = 1/hi = 2^(-1000/D) keeps every product of D parameters
 * inside the double range, so no intermediate overflows or underflows.  S0
 * only scales the result and needs just to be finite and >= 0.
 *
 * Broadcast arguments are checked once per block, varying ones element by
 * element in short loops the compiler vectorises; the kernels then read one
 * mask value per point instead of checking every argument themselves.
 */
#ifndef HC_ADMISSIBLE_H
#define HC_ADMISSIBLE_H

#include "hc_common.h"

#define HC_REAL 0
#define HC_POSITIVE 1
#define HC_SCALE 2
#define HC_NONNEGATIVE 3

static inline int hc_admissible(double x, int domain, double lo, double hi)
{
    const double a = fabs(x);
    const int in_range = (a >= lo) & (a <= hi);
    if (domain == HC_POSITIVE)
        return (x > 0.0) & in_range;
    if (domain == HC_SCALE)
        return (x >= 0.0) & (x < INFINITY);
    if (domain == HC_NONNEGATIVE)
        return (x == 0.0) | ((x > 0.0) & in_range);
    return (x == 0.0) | in_range;
}

/* mask[i] = 1.0 where every argument of point i is admissible, else 0.0. */
HC_SIMD_CLONES HC_MAYBE_UNUSED
static void hc_admissible_block(int n_args, const int *domains, double lo, double hi,
                                       const double *const *in, const int64_t *step,
                                       int64_t count, double *restrict mask)
{
    int all = 1;
    for (int k = 0; k < n_args; k++)
        if (step[k] == 0)
            all &= hc_admissible(in[k][0], domains[k], lo, hi);
    for (int64_t i = 0; i < count; i++)
        mask[i] = all ? 1.0 : 0.0;
    for (int k = 0; k < n_args; k++) {
        const double *restrict x = in[k];
        if (step[k] == 0 || !all)
            continue;
        if (domains[k] == HC_POSITIVE) {
            for (int64_t i = 0; i < count; i++)
                mask[i] = ((x[i] > 0.0) & (x[i] >= lo) & (x[i] <= hi)) ? mask[i] : 0.0;
        } else if (domains[k] == HC_SCALE) {
            for (int64_t i = 0; i < count; i++)
                mask[i] = ((x[i] >= 0.0) & (x[i] < INFINITY)) ? mask[i] : 0.0;
        } else if (domains[k] == HC_NONNEGATIVE) {
            for (int64_t i = 0; i < count; i++)
                mask[i] = ((x[i] == 0.0) | ((x[i] >= lo) & (x[i] <= hi))) ? mask[i] : 0.0;
        } else {
            for (int64_t i = 0; i < count; i++) {
                const double a = fabs(x[i]);
                mask[i] = ((x[i] == 0.0) | ((a >= lo) & (a <= hi))) ? mask[i] : 0.0;
            }
        }
    }
}

/* 1 if every element of every argument is admissible, so that a call can
 * skip the per-block pass (HC_ARGUMENTS_ADMISSIBLE in strided_loop.inc).
 * Each argument is walked over its own elements only (its dimensions of
 * nonzero stride), not over the broadcast shape: a 2000 x 2000 grid built
 * from two axes is 4000 checks, not 4e6.  Stops at the first bad element.
 * (Unused in a kernel file without <model>_arguments_admissible: the road's.) */
HC_MAYBE_UNUSED static int hc_arguments_admissible(int n_args, const int *domains, double lo,
                                                   double hi, int64_t ndim, const int64_t *shape,
                                                   const char *const *args,
                                                   const int64_t *strides)
{
    for (int64_t d = 0; d < ndim; d++)
        if (shape[d] == 0)
            return 1;
    for (int k = 0; k < n_args; k++) {
        int64_t dims[HC_MAX_NDIM], extent[HC_MAX_NDIM], index[HC_MAX_NDIM];
        int64_t n = 0, run = 1, step = 0;
        for (int64_t d = 0; d < ndim; d++) {
            if (strides[k * ndim + d] != 0 && shape[d] > 1) {
                dims[n] = strides[k * ndim + d];
                extent[n] = shape[d];
                index[n] = 0;
                n++;
            }
        }
        if (n > 0) { /* the innermost walked dimension is the run */
            n--;
            run = extent[n];
            step = dims[n];
        }
        for (;;) {
            const char *base = args[k];
            int ok = 1;
            for (int64_t d = 0; d < n; d++)
                base += index[d] * dims[d];
            if (step == (int64_t)sizeof(double)) {
                const double *x = (const double *)base;
                for (int64_t i = 0; i < run; i++)
                    ok &= hc_admissible(x[i], domains[k], lo, hi);
            } else {
                for (int64_t i = 0; i < run; i++)
                    ok &= hc_admissible(*(const double *)(base + i * step), domains[k], lo, hi);
            }
            if (!ok)
                return 0;
            int64_t d = n - 1;
            for (; d >= 0; d--) {
                if (++index[d] < extent[d])
                    break;
                index[d] = 0;
            }
            if (d < 0)
                break;
        }
    }
    return 1;
}

#endif
