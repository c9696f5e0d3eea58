/* Which points' arguments the kernels can evaluate, block by block.
 *
 * A parameter is admissible when it is finite and, for a positive-domain
 * one (mass, inertia, length), > 0.  Its magnitude must also lie within the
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

static inline int hc_admissible(double x, int domain, double lo, double hi)
{
    const double a = fabs(x);
    const int in_range = (a >= lo) & (a <= hi);
    if (domain == HC_POSITIVE)
        return (x > 0.0) & in_range;
    if (domain == HC_SCALE)
        return (x >= 0.0) & (x < INFINITY);
    return (x == 0.0) | in_range;
}

/* mask[i] = 1.0 where every argument of point i is admissible, else 0.0. */
HC_SIMD_CLONES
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
        } else {
            for (int64_t i = 0; i < count; i++) {
                const double a = fabs(x[i]);
                mask[i] = ((x[i] == 0.0) | ((a >= lo) & (a <= hi))) ? mask[i] : 0.0;
            }
        }
    }
}

#endif
