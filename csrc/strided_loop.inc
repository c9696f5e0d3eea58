#ifndef HC_RESULT_GROUP
#define HC_RESULT_GROUP(r) 1u
#endif
#ifndef HC_LOOP_BLOCK
#define HC_LOOP_BLOCK HC_BLOCK
#endif

/* The loop that walks broadcast arguments by their strides, block by block.
 *
 * Included by each generated kernel file as a template, after it defines:
 *   HC_LOOP_NAME       name of the function to define
 *   HC_BLOCK_FUNCTION  static int f(int64_t count, const double *const *args,
 *                                   const double *admissible,
 *                                   double *const *results, unsigned groups):
 *                      `count` points from contiguous arguments to contiguous
 *                      results, each NaN where admissible[i] is 0
 *                      (admissible.h); only the results of the groups in the
 *                      mask `groups` need be written; returns nonzero if any
 *                      result it wrote may be NaN or +inf
 *   HC_RESULT_GROUP(r) optional: the mask bit of result r's group (default 1u,
 *                      one group); a call computes the groups it selects
 *   HC_LOOP_BLOCK      optional: the most points of one block (default
 *                      HC_BLOCK); a kernel with many results per point takes
 *                      fewer, so that its buffers stay small
 *   HC_ARG_DOMAINS     int[HC_N_ARGS]: HC_REAL, HC_POSITIVE or HC_SCALE per argument
 *   HC_MAGNITUDE_LO, HC_MAGNITUDE_HI  the model's admissible magnitudes
 *   HC_N_ARGS          number of scalar arguments of one point
 *   HC_N_RESULTS       number of results of one point
 *
 * Arguments: args[k] points at argument k's element [0, ..., 0] and
 * arg_strides[k * ndim + d] is its byte stride along dimension d of the
 * broadcast shape (0 where it is broadcast: no argument is ever copied to
 * the broadcast shape).  Points are numbered by their flat C-order index;
 * this call evaluates those in [start, stop).  The point with index i writes
 * result sel[s] to out[s * out_stride_sel + i * out_stride_point] (strides in
 * doubles), and counts[0] and counts[1] grow by the number of NaN and +inf
 * results written.
 *
 * Threads: with next == NULL the call evaluates all of [start, stop) itself.
 * Otherwise *next is a counter shared by every thread of one evaluation
 * (first set to start): each call takes chunks of HC_CHUNK points from it
 * until none is left, so a thread that the machine slows down simply takes
 * fewer chunks.  Every thread gets the same [start, stop) and the same
 * decisions (streaming or not), and every point is computed by the same
 * instructions wherever it falls, so the split never changes a result.
 *
 * flags: HC_ARGUMENTS_ADMISSIBLE says the caller has checked every element
 * of every argument (<model>_arguments_admissible), so the per-block
 * admissibility pass is skipped and every point is inside the model.
 *
 * Along the last dimension, runs of up to HC_LOOP_BLOCK points go to the block
 * function: a contiguous argument is passed in place, any other is first
 * gathered (or, if broadcast, filled) into a small buffer.  Results go to a
 * buffer in L1 and are then copied out: with full-width streaming stores
 * when `out` is contiguous along the points and the call writes more than
 * HC_STREAM_BYTES (result_store.h), element by element otherwise.  NaN and
 * +inf are counted only in the blocks whose kernel said it wrote some.
 *
 * Built with HC_NO_CHECKS (a measurement build only, see hc_common.h) the
 * admissibility pass and the counting are left out.
 *
 * Returns 0, or -1 if the arguments are inconsistent (nothing is written).
 */

#define HC_RANGE_FUNCTION HC_CAT(HC_LOOP_NAME, _range)

static void HC_RANGE_FUNCTION(int64_t ndim, const int64_t *shape, const char *const *args,
                              const int64_t *arg_strides, int64_t start, int64_t stop,
                              int64_t n_sel, const int64_t *sel, double *out,
                              int64_t out_stride_sel, int64_t out_stride_point, int64_t *counts,
                              int stream, int checked, unsigned groups)
{
    int64_t index[HC_MAX_NDIM] = {0};
    int64_t inner = 1;
    double arg_buffer[HC_N_ARGS][HC_LOOP_BLOCK];
    double result_buffer[HC_N_RESULTS][HC_LOOP_BLOCK];
    double admissible[HC_LOOP_BLOCK];
    double filled_with[HC_N_ARGS];
    int filled[HC_N_ARGS] = {0};
    int64_t width;

    if (ndim > 0)
        inner = shape[ndim - 1];
    /* No block is longer than this: buffers are filled only that far. */
    width = inner < HC_LOOP_BLOCK ? inner : HC_LOOP_BLOCK;
    /* Multi-index of the first point's row (all but the last dimension). */
    for (int64_t d = ndim - 2, row = start / inner; d >= 0; d--) {
        index[d] = row % shape[d];
        row /= shape[d];
    }
#ifdef HC_NO_CHECKS
    checked = 1;
#endif
    if (checked)
        for (int64_t i = 0; i < width; i++)
            admissible[i] = 1.0;

    for (int64_t flat = start, j0 = start % inner; flat < stop; j0 = 0) {
        const char *row_base[HC_N_ARGS];
        int64_t step[HC_N_ARGS];
        const int64_t row_end = flat - j0 + inner < stop ? flat - j0 + inner : stop;
        for (int k = 0; k < HC_N_ARGS; k++) {
            const char *ptr = args[k];
            for (int64_t d = 0; d + 1 < ndim; d++)
                ptr += index[d] * arg_strides[k * ndim + d];
            row_base[k] = ptr;
            step[k] = ndim > 0 ? arg_strides[k * ndim + ndim - 1] : 0;
        }
        for (int64_t j = j0; flat < row_end; ) {
            const int64_t count = row_end - flat < HC_LOOP_BLOCK ? row_end - flat : HC_LOOP_BLOCK;
            const double *in[HC_N_ARGS];
            double *res[HC_N_RESULTS];
            int problems;
            for (int k = 0; k < HC_N_ARGS; k++) {
                const char *first = row_base[k] + j * step[k];
                if (step[k] == (int64_t)sizeof(double)) {
                    in[k] = (const double *)first;
                    continue;
                }
                if (step[k] == 0) {
                    /* Broadcast along the row: fill once, refill only on change. */
                    const double value = *(const double *)first;
                    if (!filled[k] || !(filled_with[k] == value)) {
                        for (int64_t i = 0; i < width; i++)
                            arg_buffer[k][i] = value;
                        filled[k] = value == value; /* NaN never matches: refill */
                        filled_with[k] = value;
                    }
                } else {
                    for (int64_t i = 0; i < count; i++)
                        arg_buffer[k][i] = *(const double *)(first + i * step[k]);
                    filled[k] = 0;
                }
                in[k] = arg_buffer[k];
            }
            for (int r = 0; r < HC_N_RESULTS; r++)
                res[r] = result_buffer[r];
#ifndef HC_NO_CHECKS
            if (!checked)
                hc_admissible_block(HC_N_ARGS, HC_ARG_DOMAINS, HC_MAGNITUDE_LO,
                                    HC_MAGNITUDE_HI, in, step, count, admissible);
#endif
            problems = HC_BLOCK_FUNCTION(count, in, admissible, res, groups);
            for (int64_t s = 0; s < n_sel; s++) {
                const double *result = result_buffer[sel[s]];
                double *target = out + s * out_stride_sel + flat * out_stride_point;
                if (stream)
                    hc_stream_copy(target, result, count);
                else if (out_stride_point == 1)
                    memcpy(target, result, (size_t)count * sizeof(double));
                else
                    for (int64_t i = 0; i < count; i++)
                        target[i * out_stride_point] = result[i];
#ifndef HC_NO_CHECKS
                if (problems)
                    hc_count_problems(result, count, counts);
#endif
            }
            (void)problems;
            flat += count;
            j += count;
        }
        /* Advance the multi-index over all but the last dimension. */
        for (int64_t d = ndim - 2; d >= 0; d--) {
            if (++index[d] < shape[d])
                break;
            index[d] = 0;
        }
    }
}

int HC_LOOP_NAME(int64_t ndim, const int64_t *shape, const char *const *args,
                 const int64_t *arg_strides, int64_t start, int64_t stop,
                 int64_t n_sel, const int64_t *sel, double *out,
                 int64_t out_stride_sel, int64_t out_stride_point, int64_t *counts,
                 int64_t *next, int64_t flags)
{
    int64_t total = 1;
    int stream = out_stride_point == 1;
    const int checked = (flags & HC_ARGUMENTS_ADMISSIBLE) != 0;
    unsigned groups = 0;

    /* A result may be selected more than once (numpy's fancy indexing: a
     * name given twice is its value twice), so n_sel is not bounded by
     * HC_N_RESULTS; each selected index is. */
    if (ndim < 0 || ndim > HC_MAX_NDIM || n_sel < 0)
        return -1;
    for (int64_t s = 0; s < n_sel; s++) {
        if (sel[s] < 0 || sel[s] >= HC_N_RESULTS)
            return -1;
    }
    for (int64_t d = 0; d < ndim; d++) {
        if (shape[d] < 0)
            return -1;
        total *= shape[d];
    }
    if (start < 0 || stop > total || start > stop)
        return -1;
    if (start == stop)
        return 0;
    for (int64_t s = 0; s < n_sel; s++)
        groups |= HC_RESULT_GROUP(sel[s]);
    /* Decided on the whole evaluation, so that every thread decides alike. */
    stream &= (double)n_sel * (double)(stop - start) * sizeof(double) >= HC_STREAM_BYTES;
    if (next == NULL) {
        HC_RANGE_FUNCTION(ndim, shape, args, arg_strides, start, stop, n_sel, sel, out,
                          out_stride_sel, out_stride_point, counts, stream, checked,
                              groups);
    } else {
        for (;;) {
            const int64_t first = hc_take_chunk(next, HC_CHUNK);
            if (first >= stop)
                break;
            HC_RANGE_FUNCTION(ndim, shape, args, arg_strides, first,
                              stop - first < HC_CHUNK ? stop : first + HC_CHUNK, n_sel, sel,
                              out, out_stride_sel, out_stride_point, counts, stream, checked,
                              groups);
        }
    }
    if (stream)
        hc_stream_fence();
    return 0;
}

/* One point, its arguments values[0 .. HC_N_ARGS - 1]: the loop above on a
 * 0-d shape, with less for the caller to set up (a scalar call from Python,
 * where every argument and object costs).  Returns how many of its n_sel
 * results are NaN or +inf (the caller tells which from the results), or -1
 * if the arguments are inconsistent (nothing is written). */
int64_t HC_CAT(HC_LOOP_NAME, _point)(const double *values, int64_t n_sel, const int64_t *sel,
                                     double *out)
{
    const char *args[HC_N_ARGS];
    const int64_t shape[1] = {1};
    const int64_t strides[HC_N_ARGS] = {0};
    int64_t counts[2] = {0, 0};
    for (int k = 0; k < HC_N_ARGS; k++)
        args[k] = (const char *)(values + k);
    if (HC_LOOP_NAME(0, shape, args, strides, 0, 1, n_sel, sel, out, 1, 1, counts, NULL, 0))
        return -1;
    return counts[0] + counts[1];
}

#undef HC_RANGE_FUNCTION
#undef HC_RESULT_GROUP
#undef HC_LOOP_BLOCK
#undef HC_LOOP_NAME
#undef HC_BLOCK_FUNCTION
#undef HC_N_ARGS
#undef HC_N_RESULTS
#undef HC_ARG_DOMAINS
#undef HC_MAGNITUDE_LO
#undef HC_MAGNITUDE_HI

