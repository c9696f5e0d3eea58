/* Copying a block's results out to the caller's array.
 *
 * Large sweeps write far more than any cache holds, and an ordinary store
 * first reads the line it writes into.  Non-temporal (streaming) stores skip
 * that read and bypass the cache: on a 256 MB output they are about three
 * times faster than ordinary stores.  For outputs that fit in cache they
 * would be slower, so the loop uses them only above HC_STREAM_BYTES.
 */
#ifndef HC_RESULT_STORE_H
#define HC_RESULT_STORE_H

#include <stdint.h>
#include <string.h>

#include "hc_common.h"

#define HC_STREAM_BYTES (8 << 20)

#if defined(__x86_64__) || defined(_M_X64)
#include <emmintrin.h>
#define HC_HAVE_STREAMING 1

static inline void hc_stream_copy(double *dst, const double *src, int64_t count)
{
    int64_t i = 0;
    if (((uintptr_t)dst & 15) != 0 && count > 0) { /* to a 16-byte boundary */
        dst[0] = src[0];
        i = 1;
    }
    for (; i + 1 < count; i += 2)
        _mm_stream_pd(dst + i, _mm_loadu_pd(src + i));
    if (i < count)
        dst[i] = src[i];
}

/* Streaming stores are weakly ordered: fence before the results are read. */
static inline void hc_stream_fence(void) { _mm_sfence(); }

#else
#define HC_HAVE_STREAMING 0

static inline void hc_stream_copy(double *dst, const double *src, int64_t count)
{
    memcpy(dst, src, (size_t)count * sizeof(double));
}

static inline void hc_stream_fence(void) {}
#endif

/* counts[0] += NaN results, counts[1] += +inf results, in a loop that
 * vectorises (integer sums reassociate freely). */
HC_SIMD_CLONES
static void hc_count_problems(const double *restrict result, int64_t count, int64_t *counts)
{
    int64_t nan = 0, inf = 0;
    for (int64_t i = 0; i < count; i++) {
        nan += result[i] != result[i];
        inf += result[i] == INFINITY;
    }
    counts[0] += nan;
    counts[1] += inf;
}

#endif
