/* Definitions shared by the hand-written and the generated C of halfcar. */
#ifndef HC_COMMON_H
#define HC_COMMON_H

#include <math.h>
#include <stdint.h>
#include <string.h>

#define HC_PI 3.14159265358979323846

/* Numpy allows at most 64 dimensions. */
#define HC_MAX_NDIM 64

/* Points per block: the block kernels run over contiguous runs of this many
 * points, which the compiler vectorises. */
#define HC_BLOCK 256

/* Points a thread takes at a time from an evaluation's shared counter
 * (strided_loop.inc): small enough that two threads finish together on a
 * machine where one is slowed down, large enough that taking one is free;
 * a multiple of 8, so chunks keep the output's alignment to 64 bytes. */
#define HC_CHUNK (1 << 14)

/* Flags of a strided loop call: every element of every argument was
 * checked admissible by the caller (<model>_arguments_admissible). */
#define HC_ARGUMENTS_ADMISSIBLE 1

#if defined(__GNUC__) || defined(__clang__)
#define HC_MAYBE_UNUSED __attribute__((unused))
#else
#define HC_MAYBE_UNUSED
#endif

/* A truth value (0 or 1) as wide as a double: a kernel loop that mixes
 * 32-bit ints with doubles is vectorised at the ints' width, two registers
 * per double, and spills (half_car_4dof's loop took 1.7x as long). */
typedef int64_t hc_flag;

#define HC_CAT_(a, b) a##b
#define HC_CAT(a, b) HC_CAT_(a, b)

/* The first point of the next chunk of `chunk` points from *next. */
static inline int64_t hc_take_chunk(int64_t *next, int64_t chunk)
{
#if defined(__GNUC__) || defined(__clang__)
    return __atomic_fetch_add(next, chunk, __ATOMIC_RELAXED);
#else
#error "an atomic fetch-and-add is needed for the threads' shared counter"
#endif
}

/* Every block kernel comes plain (a*b + c) and fused (fma(a, b, c)), the
 * same mathematics; hc_use_fused() says which to run.  Fused is faster and
 * rounds less, and because fma() means one rounding on every code path, each
 * point gets the same bits wherever it falls in a block or a thread's share.
 *
 * On x86-64 Linux with GCC the fused kernels (and the admissibility pass of
 * admissible.h) are compiled for AVX-512 and AVX2+FMA and one is picked at
 * load time (target_clones); the fused one is
 * used only where the CPU has AVX2 and FMA, else the plain one, compiled for
 * baseline x86-64.  Elsewhere fused is used where the compiler says the
 * target has FMA, so that fma() is an instruction and not a library call. */
#if defined(__GNUC__) && !defined(__clang__) && __GNUC__ >= 11 && defined(__x86_64__) \
    && defined(__linux__)
#define HC_SIMD_CLONES \
    __attribute__((target_clones("arch=x86-64-v4", "arch=x86-64-v3", "default")))
static inline int hc_use_fused(void)
{
    return __builtin_cpu_supports("avx2") && __builtin_cpu_supports("fma");
}
#else
#define HC_SIMD_CLONES
#if defined(__FMA__) || defined(__aarch64__) || defined(__ARM_FEATURE_FMA)
static inline int hc_use_fused(void) { return 1; }
#else
static inline int hc_use_fused(void) { return 0; }
#endif
#endif

/* The iterations of a block loop are independent and its arrays never
 * overlap: without saying so, the compiler would need a run-time alias check
 * per pair of arrays, more than it is willing to emit, and would not
 * vectorise at all. */
#if defined(__clang__)
#define HC_INDEPENDENT_ITERATIONS _Pragma("clang loop vectorize(assume_safety)")
#elif defined(__GNUC__)
#define HC_INDEPENDENT_ITERATIONS _Pragma("GCC ivdep")
#else
#define HC_INDEPENDENT_ITERATIONS
#endif

/* The mean-square result rules: NaN outside the model's domain; +inf where
 * the system is not asymptotically stable; otherwise the value, unless it
 * overflowed or rounding made it negative, which gives NaN so that it can
 * never pass for a plausible number.  The verdict is per point (fallback is
 * what a point that is not computable gets); hc_checked applies it to each
 * of the point's results.  Selects, not branches: they run inside the
 * vectorised block loops. */
static inline double hc_checked(hc_flag computable, double fallback, double value)
{
#ifdef HC_NO_CHECKS
    (void)computable;
    (void)fallback;
    return value;
#else
    const hc_flag plausible = (value >= 0.0) & (value < INFINITY);
    const double checked = plausible ? value : NAN;
    return computable ? checked : fallback;
#endif
}

static inline uint64_t hc_bits(double x)
{
    uint64_t u;
    memcpy(&u, &x, sizeof u);
    return u;
}

/* What a block kernel keeps of each point (hc_keep_verdict) so that it can
 * apply hc_checked after its loop, and only in a block where some point
 * needs it:
 *   status[i]  1 where D(s) is Hurwitz (the point is computable if also
 *              admissible), 0 where it is not (+inf), -1 where there is no
 *              verdict (NaN);
 *   sum[i]     the sum of its raw values: NaN or +inf where one of them is
 *              (each is >= 0 unless negative, NaN or +inf), or where finite
 *              ones overflow it;
 *   signs[i]   the OR of their bit patterns: the sign bit is set where one
 *              is negative (or -0, which the rules leave as it is).
 * With the block's admissible[] (1.0 where every argument is admissible),
 * that is what hc_checked needs: computable = admissible & status == 1,
 * fallback = +inf where admissible & status == 0, else NaN.  Where every
 * point is computable, every sum finite and no sign bit set, every result
 * passes hc_checked unchanged: the block's results are final as the loop
 * wrote them.  Otherwise hc_apply_verdict gives each what hc_checked gives
 * it, so the results are the same bits either way.  In the loop this costs
 * an add and an OR per result, and a 64-bit store per point, instead of
 * compares and selects per result (which share the pipes of the
 * multiplications). */
typedef struct {
    int64_t status[HC_BLOCK];
    double sum[HC_BLOCK];
    uint64_t signs[HC_BLOCK];
} hc_verdict;

static inline void hc_keep_verdict(hc_verdict *v, int64_t i, hc_flag status, double sum,
                                   uint64_t signs)
{
#ifdef HC_NO_CHECKS
    (void)v, (void)i, (void)status, (void)sum, (void)signs;
#else
    v->status[i] = status;
    v->sum[i] = sum;
    v->signs[i] = signs;
#endif
}

/* Nonzero if some point of the block's first `count` breaks a rule. */
static inline int hc_verdict_needed(const hc_verdict *v, const double *admissible, int64_t count)
{
#ifdef HC_NO_CHECKS
    (void)v, (void)admissible, (void)count;
    return 0;
#else
    uint64_t any = 0;
    for (int64_t i = 0; i < count; i++) {
        const hc_flag fine = (admissible[i] != 0.0) & (v->status[i] == 1) & (v->sum[i] < INFINITY);
        any |= fine ? v->signs[i] : UINT64_C(1) << 63;
    }
    return (any >> 63) != 0;
#endif
}

/* result[i] = hc_checked(computable, fallback, result[i]) for the first
 * `count` points, from the block's admissible[] and what hc_keep_verdict kept. */
static inline void hc_apply_verdict(const hc_verdict *v, const double *admissible, int64_t count,
                                    double *restrict result)
{
    for (int64_t i = 0; i < count; i++) {
        const hc_flag inside = admissible[i] != 0.0;
        const double fallback = (inside & (v->status[i] == 0)) ? INFINITY : NAN;
        result[i] = hc_checked(inside & (v->status[i] == 1), fallback, result[i]);
    }
}

/* HC_NO_CHECKS builds kernels without any of the rules above (no
 * admissibility, no stability verdict, no NaN/+inf counting), to measure
 * what the rules cost (benchmarks/throughput.py).  Never installed: on a point
 * outside the model it gives whatever the arithmetic gives. */

#endif
