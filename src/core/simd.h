/* simd.h - eight-lane vectors for the rasterizer's pixel blocks (and
 * sixteen-lane ones for the 8 x 2 blocks of the AVX-512 build), written
 * with the GCC/Clang vector extension so one source serves every kernel
 * build: SSE2 pairs in the portable one, single AVX2 registers in the others.
 * Lane masks are v8i (v16i) with every bit of a lane set (true) or clear. */
#ifndef DSP_SIMD_H
#define DSP_SIMD_H

#include <stdint.h>
#include <string.h>
#if defined(__SSE2__)
#include <immintrin.h>   /* the __v4di / __v4sf types of the builtins below */
#endif

typedef float v4f __attribute__((vector_size(16)));
typedef float v8f __attribute__((vector_size(32)));
typedef int32_t v8i __attribute__((vector_size(32)));
typedef uint32_t v8u __attribute__((vector_size(32)));
typedef double v4d __attribute__((vector_size(32)));
typedef int64_t v4l __attribute__((vector_size(32)));
typedef int32_t v4i __attribute__((vector_size(16)));

/* Eight floats at p as one 32-byte load (a memcpy of 32 bytes is expanded
 * as two 16-byte moves through memory, whose wide reload then waits). */
typedef float dsp__v8f_mem __attribute__((vector_size(32), may_alias, aligned(4)));
static inline v8f v8f_loadu(const void *p) { return *(const dsp__v8f_mem *)p; }

static inline v8f v8f_set1(float x) { return (v8f){x, x, x, x, x, x, x, x}; }
static inline v8i v8i_set1(int32_t x) { return (v8i){x, x, x, x, x, x, x, x}; }
static inline v8u v8u_set1(uint32_t x) { return (v8u){x, x, x, x, x, x, x, x}; }

/* mask ? a : b */
static inline v8f v8f_select(v8i mask, v8f a, v8f b)
{
#ifdef __AVX__
    return __builtin_ia32_blendvps256(b, a, (v8f)mask);
#else
    return (v8f)(((v8i)a & mask) | ((v8i)b & ~mask));
#endif
}
static inline v8i v8i_select(v8i mask, v8i a, v8i b) { return (a & mask) | (b & ~mask); }
static inline v8i v8i_min(v8i a, v8i b) { return v8i_select(a < b, a, b); }
static inline v8i v8i_max(v8i a, v8i b) { return v8i_select(a > b, a, b); }
static inline v8f v8f_abs(v8f a) { return (v8f)((v8i)a & 0x7fffffff); }
/* max(a, 0), NaN to 0 (MAXPS returns its second operand when either is NaN). */
static inline v8f v8f_max0(v8f a)
{
#ifdef __AVX__
    return __builtin_ia32_maxps256(a, v8f_set1(0.0f));
#else
    return (v8f)((v8i)a & (a > 0.0f));
#endif
}

/* The 8 x 8 transpose of rows r[0..7]: lane j of out[i] is r[j][i] (the
 * fields of eight 32-byte records as eight vectors: 24 shuffles in
 * registers, where eight lanes gathered one by one through memory would
 * wait on their stores). */
static inline void v8f_transpose8(const v8f r[8], v8f out[8])
{
    v8f t[8], u[8];
    for (int i = 0; i < 4; i++) {
        t[2 * i] = __builtin_shufflevector(r[2 * i], r[2 * i + 1], 0, 8, 1, 9, 4, 12, 5, 13);
        t[2 * i + 1] = __builtin_shufflevector(r[2 * i], r[2 * i + 1], 2, 10, 3, 11, 6, 14, 7, 15);
    }
    for (int i = 0; i < 2; i++)
        for (int k = 0; k < 2; k++) {
            v8f a = t[4 * i + k], b = t[4 * i + 2 + k];
            u[4 * i + 2 * k] = __builtin_shufflevector(a, b, 0, 1, 8, 9, 4, 5, 12, 13);
            u[4 * i + 2 * k + 1] = __builtin_shufflevector(a, b, 2, 3, 10, 11, 6, 7, 14, 15);
        }
    for (int i = 0; i < 4; i++) {
        out[i] = __builtin_shufflevector(u[i], u[4 + i], 0, 1, 2, 3, 8, 9, 10, 11);
        out[4 + i] = __builtin_shufflevector(u[i], u[4 + i], 4, 5, 6, 7, 12, 13, 14, 15);
    }
}

/* Lanes 0-3 from lo, 4-7 from hi (masks of 64-bit lanes to 32-bit ones). */
static inline v8i v8i_join(v4l lo, v4l hi)
{
    return __builtin_shufflevector(__builtin_convertvector(lo, v4i), __builtin_convertvector(hi, v4i), 0, 1, 2,
                                   3, 4, 5, 6, 7);
}

static inline int v8i_any(v8i m)
{
#ifdef __AVX__
    return !__builtin_ia32_ptestz256((__v4di)m, (__v4di)m);
#elif defined(__SSE2__)
    v4i lo = __builtin_shufflevector(m, m, 0, 1, 2, 3), hi = __builtin_shufflevector(m, m, 4, 5, 6, 7);
    return __builtin_ia32_movmskps((__v4sf)(lo | hi)) != 0;
#else
    uint64_t q[4];
    memcpy(q, &m, sizeof q);
    return (q[0] | q[1] | q[2] | q[3]) != 0;
#endif
}

/* Eight floats as two runs of four: lanes 0-3 at p, lanes 4-7 at p + h
 * (h = 4: eight in a row; h = a row's stride: a 4 x 2 block). */
static inline v8f v8f_load2(const float *p, int h)
{
    v4f lo, hi;
    memcpy(&lo, p, 16);
    memcpy(&hi, p + h, 16);
    return __builtin_shufflevector(lo, hi, 0, 1, 2, 3, 4, 5, 6, 7);   /* in registers, not via memory */
}

static inline void v8f_store2(float *p, int h, v8f x)
{
    v4f lo = __builtin_shufflevector(x, x, 0, 1, 2, 3), hi = __builtin_shufflevector(x, x, 4, 5, 6, 7);
    memcpy(p, &lo, 16);
    memcpy(p + h, &hi, 16);
}

/* v8f_store2 of the lanes of x where mask is set; the others keep what
 * memory holds (AVX: masked stores, no load of the old values; one store
 * when h = 4, the eight lanes a row, where two and a shuffle were). */
static inline void v8f_store2_masked(float *p, int h, v8i mask, v8f x)
{
#if defined(__AVX512VL__) && defined(__AVX512DQ__)
    /* under a mask register */
    const __mmask8 m = _mm256_movepi32_mask((__m256i)mask);
    if (h == 4) {
        _mm256_mask_storeu_ps(p, m, (__m256)x);
        return;
    }
    v4f lo = __builtin_shufflevector(x, x, 0, 1, 2, 3), hi = __builtin_shufflevector(x, x, 4, 5, 6, 7);
    _mm_mask_storeu_ps(p, m, (__m128)lo);
    _mm_mask_storeu_ps(p + h, (__mmask8)(m >> 4), (__m128)hi);
#elif defined(__AVX__)
    if (h == 4) {
        __builtin_ia32_maskstoreps256((__v8sf *)(void *)p, (__v8si)mask, (__v8sf)x);
        return;
    }
    v4i mlo = __builtin_shufflevector(mask, mask, 0, 1, 2, 3), mhi = __builtin_shufflevector(mask, mask, 4, 5, 6, 7);
    v4f lo = __builtin_shufflevector(x, x, 0, 1, 2, 3), hi = __builtin_shufflevector(x, x, 4, 5, 6, 7);
    __builtin_ia32_maskstoreps((__v4sf *)(void *)p, (__v4si)mlo, (__v4sf)lo);
    __builtin_ia32_maskstoreps((__v4sf *)(void *)(p + h), (__v4si)mhi, (__v4sf)hi);
#else
    v8f_store2(p, h, v8f_select(mask, x, v8f_load2(p, h)));
#endif
}

/* ---- sixteen lanes: the rasterizer's 8 x 2 blocks (raster_loop.h) ------
 * Lanes 0-7 are a row of eight pixels, lanes 8-15 the row below, h floats
 * further. One AVX-512 register each; two AVX2 or four SSE2 registers in
 * the other builds (the tests run them there too). */
typedef float v16f __attribute__((vector_size(64)));
typedef int32_t v16i __attribute__((vector_size(64)));
typedef uint32_t v16u __attribute__((vector_size(64)));

static inline int v16i_any(v16i m)
{
#if defined(__AVX512F__)
    return _mm512_test_epi32_mask((__m512i)m, (__m512i)m) != 0;
#else
    v8i lo = __builtin_shufflevector(m, m, 0, 1, 2, 3, 4, 5, 6, 7);
    v8i hi = __builtin_shufflevector(m, m, 8, 9, 10, 11, 12, 13, 14, 15);
    return v8i_any(lo | hi);
#endif
}

/* max(a, 0), NaN to 0, as v8f_max0 */
static inline v16f v16f_max0(v16f a)
{
#if defined(__AVX512F__)
    return (v16f)_mm512_max_ps((__m512)a, _mm512_setzero_ps());
#else
    v8f lo = __builtin_shufflevector(a, a, 0, 1, 2, 3, 4, 5, 6, 7);
    v8f hi = __builtin_shufflevector(a, a, 8, 9, 10, 11, 12, 13, 14, 15);
    lo = v8f_max0(lo);
    hi = v8f_max0(hi);
    return __builtin_shufflevector(lo, hi, 0, 1, 2, 3, 4, 5, 6, 7, 8, 9, 10, 11, 12, 13, 14, 15);
#endif
}

/* Two rows of eight floats: lanes 0-7 at p, 8-15 at p + h. */
static inline v16f v16f_load2(const float *p, int h)
{
    v8f lo = v8f_loadu(p), hi = v8f_loadu(p + h);
    return __builtin_shufflevector(lo, hi, 0, 1, 2, 3, 4, 5, 6, 7, 8, 9, 10, 11, 12, 13, 14, 15);
}

/* v16f_load2's layout, the lanes of x where mask is set; the others keep
 * what memory holds (one masked 32-byte store a row: under a mask register
 * with AVX-512, VMASKMOVPS with AVX). */
static inline void v16f_store2_masked(float *p, int h, v16i mask, v16f x)
{
    const v8f lo = __builtin_shufflevector(x, x, 0, 1, 2, 3, 4, 5, 6, 7);
    const v8f hi = __builtin_shufflevector(x, x, 8, 9, 10, 11, 12, 13, 14, 15);
#if defined(__AVX512F__) && defined(__AVX512VL__) && defined(__AVX512DQ__)
    const __mmask16 m = _mm512_movepi32_mask((__m512i)mask);
    _mm256_mask_storeu_ps(p, (__mmask8)m, (__m256)lo);
    _mm256_mask_storeu_ps(p + h, (__mmask8)(m >> 8), (__m256)hi);
#else
    const v8i mlo = __builtin_shufflevector(mask, mask, 0, 1, 2, 3, 4, 5, 6, 7);
    const v8i mhi = __builtin_shufflevector(mask, mask, 8, 9, 10, 11, 12, 13, 14, 15);
    v8f_store2_masked(p, 4, mlo, lo);
    v8f_store2_masked(p + h, 4, mhi, hi);
#endif
}

#endif
