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

#if (defined(__x86_64__) || defined(_M_X64)) && (defined(__GNUC__) || defined(__clang__))
#include <immintrin.h>
#define HC_HAVE_STREAMING 1

/* dst[0 .. count) = src[0 .. count) with streaming stores as wide as the CPU
 * has (64 bytes with AVX-512, else 32 or 16): the ordinary stores up to the
 * first aligned address and after the last full vector are a few per block.
 * Each width is compiled for its own instruction set and picked at run time. */
#define HC_STREAM_COPY(NAME, TARGET, WIDTH, STREAM)                                       \
    __attribute__((target(TARGET))) static void NAME(double *dst, const double *src,       \
                                                     int64_t count)                        \
    {                                                                                      \
        int64_t i = 0;                                                                     \
        while (i < count && ((uintptr_t)(dst + i) & (WIDTH * sizeof(double) - 1)) != 0) { \
            dst[i] = src[i];                                                               \
            i++;                                                                           \
        }                                                                                  \
        for (; i + WIDTH <= count; i += WIDTH)                                             \
            STREAM;                                                                        \
        for (; i < count; i++)                                                             \
            dst[i] = src[i];                                                               \
    }
HC_STREAM_COPY(hc_stream_copy_512, "avx512f", 8, _mm512_stream_pd(dst + i, _mm512_loadu_pd(src + i)))
HC_STREAM_COPY(hc_stream_copy_256, "avx", 4, _mm256_stream_pd(dst + i, _mm256_loadu_pd(src + i)))
HC_STREAM_COPY(hc_stream_copy_128, "sse2", 2, _mm_stream_pd(dst + i, _mm_loadu_pd(src + i)))
#undef HC_STREAM_COPY

static inline void hc_stream_copy(double *dst, const double *src, int64_t count)
{
    if (__builtin_cpu_supports("avx512f"))
        hc_stream_copy_512(dst, src, count);
    else if (__builtin_cpu_supports("avx"))
        hc_stream_copy_256(dst, src, count);
    else
        hc_stream_copy_128(dst, src, count);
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
HC_SIMD_CLONES HC_MAYBE_UNUSED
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
