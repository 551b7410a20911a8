/* lanes.h - the widest float vectors of a kernel build, for loops over
 * pixels that keep each channel in its own vector: DSP__LANES = 16 in the
 * AVX-512 build, 8 elsewhere (AVX2 registers, SSE2 or SIMD128 pairs), in
 * the GCC/Clang vector extension; and the 4 x 4 transposes between RGBA
 * texels (dsp__v4, one a pixel) and channel planes. Branch-free helpers
 * only; the rasterizer's fixed eight-lane blocks are core/simd.h. */
#ifndef DSP_LANES_H
#define DSP_LANES_H

#include <stdint.h>
#include <string.h>

#include "sample/sample.h"   /* dsp__v4 */

#if defined(__AVX512F__)
#define DSP__LANES 16
#else
#define DSP__LANES 8
#endif
typedef float dsp__vf __attribute__((vector_size(4 * DSP__LANES)));
typedef int32_t dsp__vi __attribute__((vector_size(4 * DSP__LANES)));

static inline dsp__vf dsp__vf_load(const float *p)
{
    dsp__vf r;
    memcpy(&r, p, sizeof r);
    return r;
}
static inline dsp__vf dsp__vf_set1(float x) { return (dsp__vf){0} + x; }
/* m ? a : b, lane by lane (m: every bit of a lane set or clear) */
static inline dsp__vf dsp__vf_sel(dsp__vi m, dsp__vf a, dsp__vf b)
{
    return (dsp__vf)(((dsp__vi)a & m) | ((dsp__vi)b & ~m));
}

/* Four vectors of four-float groups transposed: group j of lane block q
 * (lanes 4q .. 4q + 3) of out[i] is element i of group q of the j-th
 * input. From texels joined as g[j] = texels j, j + 4, .. it gives the
 * R, G, B, A planes; from the planes it gives those g[j] back. */
#if DSP__LANES == 16
#define DSP__Q4(a, b, c, d) a, b, c, d, 4 + a, 4 + b, 4 + c, 4 + d, 8 + a, 8 + b, 8 + c, 8 + d, 12 + a, 12 + b, 12 + c, 12 + d
#else
#define DSP__Q4(a, b, c, d) a, b, c, d, 4 + a, 4 + b, 4 + c, 4 + d
#endif
#define DSP__L DSP__LANES
static inline void dsp__transpose4(dsp__vf a, dsp__vf b, dsp__vf c, dsp__vf d, dsp__vf out[4])
{
    dsp__vf t0 = __builtin_shufflevector(a, b, DSP__Q4(0, DSP__L, 1, DSP__L + 1));
    dsp__vf t1 = __builtin_shufflevector(a, b, DSP__Q4(2, DSP__L + 2, 3, DSP__L + 3));
    dsp__vf t2 = __builtin_shufflevector(c, d, DSP__Q4(0, DSP__L, 1, DSP__L + 1));
    dsp__vf t3 = __builtin_shufflevector(c, d, DSP__Q4(2, DSP__L + 2, 3, DSP__L + 3));
    out[0] = __builtin_shufflevector(t0, t2, DSP__Q4(0, 1, DSP__L, DSP__L + 1));
    out[1] = __builtin_shufflevector(t0, t2, DSP__Q4(2, 3, DSP__L + 2, DSP__L + 3));
    out[2] = __builtin_shufflevector(t1, t3, DSP__Q4(0, 1, DSP__L, DSP__L + 1));
    out[3] = __builtin_shufflevector(t1, t3, DSP__Q4(2, 3, DSP__L + 2, DSP__L + 3));
}
#undef DSP__Q4
#undef DSP__L

/* The RGBA planes of DSP__LANES texels: plane c, lane k = channel c of
 * px[k]. The texels are joined in registers: 16-byte stores read back as
 * one wider load are not forwarded. */
static inline void dsp__planes_of(const dsp__v4 *px, dsp__vf planes[4])
{
    typedef float v8f_ __attribute__((vector_size(32)));
    dsp__vf g[4];
    for (int j = 0; j < 4; j++) {
        v8f_ lo = __builtin_shufflevector(px[j], px[j + 4], 0, 1, 2, 3, 4, 5, 6, 7);
#if DSP__LANES == 16
        v8f_ hi = __builtin_shufflevector(px[j + 8], px[j + 12], 0, 1, 2, 3, 4, 5, 6, 7);
        g[j] = __builtin_shufflevector(lo, hi, 0, 1, 2, 3, 4, 5, 6, 7, 8, 9, 10, 11, 12, 13, 14, 15);
#else
        g[j] = lo;
#endif
    }
    dsp__transpose4(g[0], g[1], g[2], g[3], planes);
}

/* The texels of the planes: dsp__planes_of() undone. */
static inline void dsp__texels_of(const dsp__vf planes[4], dsp__v4 *px)
{
    dsp__vf g[4];
    dsp__transpose4(planes[0], planes[1], planes[2], planes[3], g);
    for (int j = 0; j < 4; j++)
        for (int q = 0; q < DSP__LANES / 4; q++) memcpy(&px[4 * q + j], (const float *)&g[j] + 4 * q, 16);
}

#endif
