/* The write bound of the kernels' output path, for benchmarks/throughput.py:
 * dst[0 .. count) = value through the same streaming stores as a kernel's
 * results (result_store.h), from a block in L1 like a kernel's result buffer. */
#include <stdint.h>

#include "hc_common.h"
#include "result_store.h"

void halfcar_stream_fill(double *dst, int64_t count, double value);

void halfcar_stream_fill(double *dst, int64_t count, double value)
{
    double block[HC_BLOCK];
    for (int64_t i = 0; i < HC_BLOCK; i++)
        block[i] = value;
    for (int64_t i = 0; i < count; i += HC_BLOCK)
        hc_stream_copy(dst + i, block, count - i < HC_BLOCK ? count - i : HC_BLOCK);
    hc_stream_fence();
}
