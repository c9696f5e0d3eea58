/* Definitions shared by the hand-written and the generated C of halfcar. */
#ifndef HC_COMMON_H
#define HC_COMMON_H

#include <math.h>
#include <stdint.h>

#define HC_PI 3.14159265358979323846

/* Numpy allows at most 64 dimensions. */
#define HC_MAX_NDIM 64

/* Points per block: the block kernels run over contiguous runs of this many
 * points, which the compiler vectorises. */
#define HC_BLOCK 256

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
static inline double hc_checked(int computable, double fallback, double value)
{
    const int plausible = (value >= 0.0) & (value < INFINITY);
    const double checked = plausible ? value : NAN;
    return computable ? checked : fallback;
}

#endif
