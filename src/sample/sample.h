/* sample.h - texture sampling of SPEC 1, 6, 7 and 9, the one copy: bilinear
 * filtering with clamp or repeat on each axis, the equirectangular and
 * cube-map environment lookups. Straight (not premultiplied) alpha, each
 * channel filtered on its own; texel coordinates put texel centres at
 * integers.
 *
 * The n-point functions are the implementation: branch-free loops over
 * arrays that the compiler vectorizes across points, inline here so that
 * the row kernel (shade/shade_row.c, built portable and AVX2) compiles them
 * into its own loops. The one-point functions (the rasterizer's mask, mesh
 * displacement, the tests) call them with n = 1, so the code the tests
 * check is the code the renderer runs. It knows nothing of the pipeline:
 * every function takes an image and coordinates. */
#ifndef DSP_SAMPLE_H
#define DSP_SAMPLE_H

#include <string.h>
#if defined(__AVX512F__) && defined(__AVX512DQ__)
#include <immintrin.h>
#endif

#include "core/mathx.h"

/* Four floats, one RGBA texel; GCC/Clang vector extension, so a bilinear
 * tap is one load and its weights apply to all channels at once. */
typedef float dsp__v4 __attribute__((vector_size(16)));

typedef enum dsp__wrap { DSP__CLAMP = 0, DSP__REPEAT } dsp__wrap;

/* The most points a call takes (a tile row). */
enum { DSP__SAMPLE_MAX = 64 };

static inline dsp__v4 dsp__load4(const float *p)
{
    dsp__v4 r;
    memcpy(&r, p, sizeof r);
    return r;
}

/* Texel pairs for n coordinates over `size` texels: the float offsets of
 * texels i and i + 1 (index times `scale`) and the weight of the second.
 * Clamped to the edge (NaN to -1), or repeating (NaN and |x| > 1e7 to
 * -1e7). Plain min / max steps, so that the loops vectorize. */
static inline void dsp__pairs(const float *x, int n, int size, int scale, dsp__wrap wrap, int *i0, int *i1, float *w)
{
    const float fs = (float)size, inv = 1.0f / fs;
    if (wrap == DSP__REPEAT) {
        for (int k = 0; k < n; k++) {
            float v = x[k];
            v = v > -1e7f ? v : -1e7f;
            v = v < 1e7f ? v : 1e7f;
            v -= fs * (float)dsp__ifloor(v * inv);   /* [0, size] */
            int a = dsp__ifloor(v);
            w[k] = v - (float)a;
            a = a >= size ? a - size : a;
            a = a > 0 ? a : 0;
            int b = a + 1;
            b = b >= size ? b - size : b;
            i0[k] = a * scale;
            i1[k] = b * scale;
        }
        return;
    }
    for (int k = 0; k < n; k++) {
        float v = x[k];
        v = v > -1.0f ? v : -1.0f;
        v = v < fs ? v : fs;
        int a = dsp__ifloor(v);                      /* -1 .. size */
        w[k] = v - (float)a;
        int b = a + 1;
        a = a > 0 ? a : 0;
        a = a < size - 1 ? a : size - 1;
        b = b < size - 1 ? b : size - 1;
        i0[k] = a * scale;
        i1[k] = b * scale;
    }
}

#if defined(__AVX512F__) && defined(__AVX512DQ__)
/* Two usual taps at offsets f0, f1 (dsp__taps) in one 16-lane register, the
 * second in lanes 8-15: the same operations on the same values as the
 * 8-lane loop there, so the same bits; wx, wy: each tap's weights in its
 * eight lanes. */
static inline __m512 dsp__tap2(const float *base, const float *below, int f0, int f1, __m512 wx, __m512 wy)
{
    const __m512 ab = _mm512_insertf32x8(_mm512_castps256_ps512(_mm256_loadu_ps(base + f0)),
                                         _mm256_loadu_ps(base + f1), 1);
    const __m512 cd = _mm512_insertf32x8(_mm512_castps256_ps512(_mm256_loadu_ps(below + f0)),
                                         _mm256_loadu_ps(below + f1), 1);
    const __m512 col = _mm512_fmadd_ps(_mm512_sub_ps(cd, ab), wy, ab);
    const __m512 right = _mm512_shuffle_f32x4(col, col, _MM_SHUFFLE(2, 3, 0, 1));
    return _mm512_fmadd_ps(_mm512_sub_ps(right, col), wx, col);   /* lanes 0-3 and 8-11 */
}
#endif

/* Bilinear RGBA of n points (x, y) of the w x h rectangle at texel
 * (ox, oy) of img; n <= DSP__SAMPLE_MAX. */
static inline void dsp__taps(const dsp_image *img, int ox, int oy, int w, int h, const float *x, const float *y,
                             int n, dsp__wrap wx, dsp__wrap wy, dsp__v4 *out)
{
    int xa[DSP__SAMPLE_MAX], xb[DSP__SAMPLE_MAX], ya[DSP__SAMPLE_MAX], yb[DSP__SAMPLE_MAX];
    float fx[DSP__SAMPLE_MAX], fy[DSP__SAMPLE_MAX];
    dsp__pairs(x, n, w, 4, wx, xa, xb, fx);
    dsp__pairs(y, n, h, img->width * 4, wy, ya, yb, fy);
    /* The usual tap, each row's pair of texels neighbours in memory and
     * the rows one apart, reads one offset and tests its sign (fast[], -1
     * otherwise), its rows' pairs two 32-byte loads: 15 instructions a tap
     * where the general one takes 21. Both filter down the columns first,
     * both at once, then across. */
    int o0[DSP__SAMPLE_MAX], o1[DSP__SAMPLE_MAX], dx[DSP__SAMPLE_MAX], fast[DSP__SAMPLE_MAX];
    const int stride = img->width * 4;
    for (int k = 0; k < n; k++) {
        o0[k] = ya[k] + xa[k];
        o1[k] = yb[k] + xa[k];
        dx[k] = xb[k] - xa[k];
        fast[k] = ((dx[k] == 4) & (yb[k] - ya[k] == stride)) ? o0[k] : -1;   /* the usual 2 x 2 block */
    }
    const float *base = img->rgba + ((size_t)oy * img->width + ox) * 4, *below = h > 1 ? base + stride : base;
    int k = 0;
#if defined(__AVX512F__) && defined(__AVX512DQ__)
    /* The AVX-512 build: 16 usual taps a step, two to a register (10
     * instructions a tap where the loop below takes 13), four to a 64-byte
     * store; the weights of the 16 points are loaded once and each tap's
     * picked by a permute. From the first step with a point that is not
     * the usual block (the wrap column, a clamped edge: rare), the loop
     * below takes the rest. */
    const __m512i four = _mm512_set_epi32(27, 26, 25, 24, 19, 18, 17, 16, 11, 10, 9, 8, 3, 2, 1, 0);
    for (; k + 16 <= n; k += 16) {
        if (_mm512_movepi32_mask(_mm512_loadu_si512(fast + k))) break;   /* some fast[] < 0 */
        const __m512 wy16 = _mm512_loadu_ps(fy + k), wx16 = _mm512_loadu_ps(fx + k);
#pragma GCC unroll 4
        for (int j = 0; j < 16; j += 4) {
            const int *f = fast + k + j;
            /* taps j, j + 1 (p0) and j + 2, j + 3 (p1): each one's weight in its eight lanes */
            const __m512i p0 = _mm512_set_epi32(j + 1, j + 1, j + 1, j + 1, j + 1, j + 1, j + 1, j + 1,
                                                j, j, j, j, j, j, j, j);
            const __m512i p1 = _mm512_add_epi32(p0, _mm512_set1_epi32(2));
            const __m512 r0 = dsp__tap2(base, below, f[0], f[1], _mm512_permutexvar_ps(p0, wx16),
                                        _mm512_permutexvar_ps(p0, wy16));
            const __m512 r1 = dsp__tap2(base, below, f[2], f[3], _mm512_permutexvar_ps(p1, wx16),
                                        _mm512_permutexvar_ps(p1, wy16));
            _mm512_storeu_ps((float *)&out[k + j], _mm512_permutex2var_ps(r0, four, r1));
        }
    }
#endif
    typedef float v8f_ __attribute__((vector_size(32)));
#pragma GCC unroll 4   /* the loop's own instructions are a third of a tap's */
    for (; k < n; k++) {
        v8f_ ab, cd;
        const int f = fast[k];
        if (f >= 0) {
            memcpy(&ab, base + f, 32);
            memcpy(&cd, below + f, 32);
        } else {   /* a wrap or clamp column, or a clamped edge row */
            const float *r0 = base + o0[k], *r1 = base + o1[k];
            ab = __builtin_shufflevector(dsp__load4(r0), dsp__load4(r0 + dx[k]), 0, 1, 2, 3, 4, 5, 6, 7);
            cd = __builtin_shufflevector(dsp__load4(r1), dsp__load4(r1 + dx[k]), 0, 1, 2, 3, 4, 5, 6, 7);
        }
        const v8f_ col = ab + (cd - ab) * fy[k];   /* texels a c, b d down the columns */
        const dsp__v4 left = __builtin_shufflevector(col, col, 0, 1, 2, 3);
        const dsp__v4 right = __builtin_shufflevector(col, col, 4, 5, 6, 7);
        out[k] = left + (right - left) * fx[k];
    }
}

/* atan2 to within 1e-7 rad (Abramowitz & Stegun 4.4.49, error 2e-8, on
 * [0, 1] after octant reduction), branch-free; atan2(0, 0) = 0 as SPEC 7
 * asks. The GL backend's GLSL uses the same polynomial. */
static inline float dsp__atan2(float y, float x)
{
    float ax = fabsf(x), ay = fabsf(y);
    float hi = ax > ay ? ax : ay, lo = ax > ay ? ay : ax;
    float a = hi > 0.0f ? lo / (hi > 0.0f ? hi : 1.0f) : 0.0f, s = a * a;
    float r = a * (1.0f + s * (-0.3333314528f + s * (0.1999355085f + s * (-0.1420889944f +
              s * (0.1065626393f + s * (-0.0752896400f + s * (0.0429096138f +
              s * (-0.0161657367f + s * 0.0028662257f))))))));
    r = ay > ax ? 0.5f * DSP_PI - r : r;
    r = x < 0.0f ? DSP_PI - r : r;
    return y < 0.0f ? -r : r;
}

typedef enum dsp__env_layout { DSP__ENV_EQUIRECT = 0, DSP__ENV_STRIP, DSP__ENV_CROSS } dsp__env_layout;

typedef struct dsp__env {
    const dsp_image *img;
    dsp__env_layout layout;
    int face;            /* cube face side S */
    int origin[6][2];    /* top-left texel of each face, order +X -X +Y -Y +Z -Z */
    mat3 turn;           /* Ry(-yaw) */
    int turned;          /* turn is not exactly the identity (a yaw, however small) */
} dsp__env;

dsp__env_layout dsp__env_layout_of(int width, int height);
void dsp__env_init(dsp__env *env, const dsp_image *img, float yaw_deg);
/* A cube map at direction d, already turned by the yaw (sample.c). */
dsp__v4 dsp__env_cube(const dsp__env *env, vec3 d);

/* env(d) of SPEC 7 for n directions (RGB in lanes 0-2); d need not be
 * normalised; n <= DSP__SAMPLE_MAX. */
static inline void dsp__env_n(const dsp__env *env, const float *dx, const float *dy, const float *dz, int n,
                              dsp__v4 *out)
{
    const mat3 *m = &env->turn;
    if (env->layout != DSP__ENV_EQUIRECT) {
        for (int k = 0; k < n; k++) out[k] = dsp__env_cube(env, mat3_mul(m, v3(dx[k], dy[k], dz[k])));
        return;
    }
    /* s = 0.5 + atan2(x, -z) / 2 pi and t = acos(y / |d|) / pi, the latter
     * as atan2(|d.xz|, y): no normalisation, no cancellation at the poles. */
    float s[DSP__SAMPLE_MAX], t[DSP__SAMPLE_MAX];
    const float W = (float)env->img->width, H = (float)env->img->height;
    /* No yaw (the default): the identity turn is skipped (1 x + 0 y + 0 z
     * is x exactly for the finite directions the callers pass). */
    float tx[DSP__SAMPLE_MAX], ty[DSP__SAMPLE_MAX], tz[DSP__SAMPLE_MAX];
    if (env->turned) {
        for (int k = 0; k < n; k++) {
            tx[k] = m->m[0][0] * dx[k] + m->m[1][0] * dy[k] + m->m[2][0] * dz[k];
            ty[k] = m->m[0][1] * dx[k] + m->m[1][1] * dy[k] + m->m[2][1] * dz[k];
            tz[k] = m->m[0][2] * dx[k] + m->m[1][2] * dy[k] + m->m[2][2] * dz[k];
        }
        dx = tx; dy = ty; dz = tz;
    }
    for (int k = 0; k < n; k++) {
        float x = dx[k], y = dy[k], z = dz[k];
        float h = sqrtf(x * x + z * z);
        float u = 0.5f + dsp__atan2(x, -z) * (0.5f / DSP_PI);
        float v = ((h == 0.0f) & (y == 0.0f)) ? 0.5f : dsp__atan2(h, y) * (1.0f / DSP_PI);
        s[k] = u * W - 0.5f;
        t[k] = v * H - 0.5f;
    }
    dsp__taps(env->img, 0, 0, env->img->width, env->img->height, s, t, n, DSP__REPEAT, DSP__CLAMP, out);
}

/* One point: the functions above with n = 1. */
static inline dsp__v4 dsp__sample(const dsp_image *img, float x, float y, dsp__wrap wx, dsp__wrap wy)
{
    dsp__v4 out;
    dsp__taps(img, 0, 0, img->width, img->height, &x, &y, 1, wx, wy, &out);
    return out;
}

static inline dsp__v4 dsp__env_sample(const dsp__env *env, vec3 d)
{
    dsp__v4 out;
    dsp__env_n(env, &d.x, &d.y, &d.z, 1, &out);
    return out;
}

/* The same as plain floats, for the tests. */
void dsp__sample_rgba(const dsp_image *img, float x, float y, dsp__wrap wx, dsp__wrap wy, float out[4]);
float dsp__sample_channel_clamp(const dsp_image *img, int channel, float x, float y);
void dsp__env_lookup(const dsp__env *env, vec3 d, float out[3]);

#endif
