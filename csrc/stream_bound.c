/* Bounds for benchmarks/throughput.py, in the same build as the kernels.
 *
 * halfcar_stream_fill: the write bound of the kernels' output path,
 * dst[0 .. count) = value through the same streaming stores as a kernel's
 * results (result_store.h), from a block in L1 like a kernel's result buffer.
 *
 * halfcar_dependent_adds: the clock, for the instruction-slot bound: n
 * additions each of which needs the one before, one cycle apiece on every
 * x86-64 core, so that n over the call's time is the core's cycles per
 * second as it runs (turbo included).  0 and no work elsewhere.
 */
#include <stdint.h>

#include "halfcar_api.h"
#include "hc_common.h"
#include "result_store.h"

void halfcar_stream_fill(double *dst, int64_t count, double value)
{
    double block[HC_BLOCK];
    for (int64_t i = 0; i < HC_BLOCK; i++)
        block[i] = value;
    for (int64_t i = 0; i < count; i += HC_BLOCK)
        hc_stream_copy(dst + i, block, count - i < HC_BLOCK ? count - i : HC_BLOCK);
    hc_stream_fence();
}

uint64_t halfcar_dependent_adds(int64_t n)
{
    uint64_t x = 0;
#if defined(__x86_64__) && (defined(__GNUC__) || defined(__clang__))
    /* 32 per loop iteration: the loop's own counter and branch run on the
     * other ALUs, beside the chain. */
    for (int64_t i = 0; i + 32 <= n; i += 32)
        __asm__ volatile(".rept 32\n\tadd $1, %0\n\t.endr" : "+r"(x));
#else
    (void)n;
#endif
    return x;
}
