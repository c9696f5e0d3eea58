/* The loop that walks broadcast arguments by their strides.
 *
 * Included by each generated kernel file as a template, after it defines:
 *   HC_LOOP_NAME   name of the function to define
 *   HC_POINT       static inline void HC_POINT(const double *args, double *results)
 *   HC_N_ARGS      number of scalar arguments of one point
 *   HC_N_RESULTS   number of results of one point
 *
 * Arguments: args[k] points at argument k's element [0, ..., 0] and
 * arg_strides[k * ndim + d] is its byte stride along dimension d of the
 * broadcast shape (0 where it is broadcast: a scalar never is copied).  The
 * point with flat C-order index i writes result sel[s] to
 * out[s * out_stride_sel + i * out_stride_point] (strides in doubles), so the
 * caller chooses which results it wants and their layout.
 *
 * Returns 0, or -1 if the arguments are inconsistent (nothing is written).
 */

int HC_LOOP_NAME(int64_t ndim, const int64_t *shape, const char *const *args,
                 const int64_t *arg_strides, int64_t n_sel, const int64_t *sel,
                 double *out, int64_t out_stride_sel, int64_t out_stride_point)
{
    int64_t index[HC_MAX_NDIM] = {0};
    const char *base[HC_N_ARGS];
    int64_t inner_stride[HC_N_ARGS];
    int64_t inner = 1, outer = 1;

    if (ndim < 0 || ndim > HC_MAX_NDIM || n_sel < 0)
        return -1;
    for (int64_t s = 0; s < n_sel; s++)
        if (sel[s] < 0 || sel[s] >= HC_N_RESULTS)
            return -1;
    for (int64_t d = 0; d < ndim; d++) {
        if (shape[d] < 0)
            return -1;
        if (shape[d] == 0)
            return 0;
        if (d < ndim - 1)
            outer *= shape[d];
    }
    if (ndim > 0)
        inner = shape[ndim - 1];
    for (int k = 0; k < HC_N_ARGS; k++)
        inner_stride[k] = ndim > 0 ? arg_strides[k * ndim + ndim - 1] : 0;

    for (int64_t o = 0; o < outer; o++) {
        for (int k = 0; k < HC_N_ARGS; k++) {
            const char *ptr = args[k];
            for (int64_t d = 0; d + 1 < ndim; d++)
                ptr += index[d] * arg_strides[k * ndim + d];
            base[k] = ptr;
        }
        for (int64_t j = 0; j < inner; j++) {
            double point[HC_N_ARGS];
            double results[HC_N_RESULTS];
            int64_t flat = o * inner + j;
            for (int k = 0; k < HC_N_ARGS; k++) {
                const double *value = (const double *)(base[k] + j * inner_stride[k]);
                point[k] = *value;
            }
            HC_POINT(point, results);
            for (int64_t s = 0; s < n_sel; s++)
                out[s * out_stride_sel + flat * out_stride_point] = results[sel[s]];
        }
        /* Advance the multi-index over all but the last dimension. */
        for (int64_t d = ndim - 2; d >= 0; d--) {
            if (++index[d] < shape[d])
                break;
            index[d] = 0;
        }
    }
    return 0;
}

#undef HC_LOOP_NAME
#undef HC_POINT
#undef HC_N_ARGS
#undef HC_N_RESULTS
