/* halfcar_api.h: the extension's entry points that no one model owns.
 *
 * Hand-written.  generated/halfcar_kernels.h includes it beside each
 * model's own header (generated/<model>.h), and derive/render.py copies the
 * declarations between the two cffi markers below into the cffi cdef
 * (generated/halfcar_kernels.cdef), so they are written once, here.  No
 * model's kernel includes this file, so a new model leaves every other
 * model's objects as they were.
 */
#ifndef HALFCAR_API_H
#define HALFCAR_API_H

#include <stdint.h>

/* cffi: begin */
/* The manifest (generated/manifest.json) these kernels were generated with. */
const char *halfcar_manifest_json(void);

/* A model's equations document: Markdown (latex = 0) or LaTeX; NULL if unknown. */
const char *halfcar_document(const char *model, int latex);

/* The time-domain simulator (csrc/simulate.c): sums of squared outputs of
 * realisations first .. first + count - 1 of a switched, exactly discretised
 * linear system; see there for the arrays.  0 on success, 1 on bad sizes. */
int halfcar_simulate(int64_t n, int64_t n_noise, int64_t n_out, int64_t n_dampers,
    const double *phi, const double *noise, const double *out_rows, const double *initial,
    const double *corner, const double *deflection, const double *relative,
    const int32_t *increment, int64_t burn_in, int64_t steps, uint64_t seed, int64_t first,
    int64_t count, double *sums, double *on_steps, double *history);

/* The same chain under a delayed road, the linear law (csrc/simulate.c): the
 * lagging inputs' increments wait `delay` steps in `ring` (delay * n doubles). */
int halfcar_simulate_delayed(int64_t n, int64_t n_noise, int64_t n_out, int64_t delay,
    const double *phi, const double *noise, const double *out_rows, const double *initial,
    int64_t burn_in, int64_t steps, uint64_t seed, int64_t first, int64_t count,
    double *ring, double *sums, double *history);

/* integral |N(jw)/D(jw)|^2 dw by Astrom's recursion (csrc/astrom.h), for
 * D(s) = d[0] s^n + ... + d[n] and N(s) = e[0] + ... + e[n-1] s^(n-1):
 * +inf where D is not Hurwitz, NaN where n is outside 1..32. */
double halfcar_integral(int64_t n, const double *d, const double *e);
/* dst[0 .. count) = value through the kernels' streaming stores
 * (csrc/stream_bound.c): the benchmark's write bound. */
void halfcar_stream_fill(double *dst, int64_t count, double value);
/* n dependent one-cycle additions (csrc/stream_bound.c): the benchmark's
 * clock; returns the count done, 0 where there is no such routine. */
uint64_t halfcar_dependent_adds(int64_t n);
/* cffi: end */

#endif
