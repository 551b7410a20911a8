/* texture.h - texture sampling of SPEC 1, 6 and 7: bilinear filtering with
 * clamp or wrap, the equirectangular and cube-map environment lookups.
 * Straight (not premultiplied) alpha, each channel filtered on its own.
 * Texel coordinates here put texel centres at integers. The hot pieces are
 * inline: the shading loops call them per pixel. */
#ifndef DSP_TEXTURE_H
#define DSP_TEXTURE_H

#include <string.h>

#include "core/mathx.h"

/* Four floats, one RGBA texel; GCC/Clang vector extension, so a bilinear
 * tap is one load and its weights apply to all channels at once. */
typedef float dsp__v4 __attribute__((vector_size(16)));

typedef enum dsp__wrap { DSP__CLAMP = 0, DSP__REPEAT } dsp__wrap;

static inline dsp__v4 dsp__load4(const float *p)
{
    dsp__v4 r;
    memcpy(&r, p, sizeof r);
    return r;
}

/* Texel column (or row) pair and weight for coordinate x over n texels. */
static inline int dsp__texel_pair(float x, int n, dsp__wrap w, int *i1, float *frac)
{
    if (w == DSP__REPEAT) {
        x -= (float)n * floorf(x * (1.0f / (float)n));   /* now in [0, n], NaN stays */
        if (!(x >= 0.0f && x < (float)n)) x = 0.0f;
        int i = (int)x;
        *frac = x - (float)i;
        *i1 = i + 1 == n ? 0 : i + 1;
        return i;
    }
    x = x > -1.0f ? (x < (float)n ? x : (float)n) : -1.0f;   /* NaN -> -1 */
    float f = floorf(x);
    int i = (int)f;
    *frac = x - f;
    *i1 = i + 1 > n - 1 ? n - 1 : i + 1;
    return i < 0 ? 0 : (i > n - 1 ? n - 1 : i);
}

/* Bilinear RGBA over the w x h rectangle at texel (ox, oy) of img. */
static inline dsp__v4 dsp__bilinear_rect(const dsp_image *img, int ox, int oy, int w, int h,
                                         float x, float y, dsp__wrap wx, dsp__wrap wy)
{
    int xb, yb;
    float fx, fy;
    int xa = dsp__texel_pair(x, w, wx, &xb, &fx), ya = dsp__texel_pair(y, h, wy, &yb, &fy);
    const float *r0 = img->rgba + ((size_t)(ya + oy) * img->width + ox) * 4;
    const float *r1 = img->rgba + ((size_t)(yb + oy) * img->width + ox) * 4;
    dsp__v4 a = dsp__load4(r0 + xa * 4), b = dsp__load4(r0 + xb * 4);
    dsp__v4 c = dsp__load4(r1 + xa * 4), d = dsp__load4(r1 + xb * 4);
    dsp__v4 top = a + (b - a) * fx, bot = c + (d - c) * fx;
    return top + (bot - top) * fy;
}

static inline dsp__v4 dsp__sample(const dsp_image *img, float x, float y, dsp__wrap wx, dsp__wrap wy)
{
    return dsp__bilinear_rect(img, 0, 0, img->width, img->height, x, y, wx, wy);
}

/* atan2 to within 1e-7 rad (Abramowitz & Stegun 4.4.49, error 2e-8, on
 * [0, 1] after octant reduction); atan2(0, 0) = 0 as SPEC 7 asks. */
static inline float dsp__atan2(float y, float x)
{
    float ax = fabsf(x), ay = fabsf(y);
    float hi = ax > ay ? ax : ay, lo = ax > ay ? ay : ax;
    float a = hi > 0.0f ? lo / hi : 0.0f, s = a * a;
    float r = a * (1.0f + s * (-0.3333314528f + s * (0.1999355085f + s * (-0.1420889944f +
              s * (0.1065626393f + s * (-0.0752896400f + s * (0.0429096138f +
              s * (-0.0161657367f + s * 0.0028662257f))))))));
    if (ay > ax) r = 0.5f * DSP_PI - r;
    if (x < 0.0f) r = DSP_PI - r;
    return y < 0.0f ? -r : r;
}

typedef enum dsp__env_layout { DSP__ENV_EQUIRECT = 0, DSP__ENV_STRIP, DSP__ENV_CROSS } dsp__env_layout;

typedef struct dsp__env {
    const dsp_image *img;
    dsp__env_layout layout;
    int face;            /* cube face side S */
    int origin[6][2];    /* top-left texel of each face, order +X -X +Y -Y +Z -Z */
    mat3 turn;           /* Ry(-yaw) */
} dsp__env;

dsp__env_layout dsp__env_layout_of(int width, int height);
void dsp__env_init(dsp__env *env, const dsp_image *img, float yaw_deg);
dsp__v4 dsp__env_cube(const dsp__env *env, vec3 d);

/* env(d) of SPEC 7 (RGB in lanes 0-2); d need not be normalised. */
static inline dsp__v4 dsp__env_sample(const dsp__env *env, vec3 d)
{
    d = mat3_mul(&env->turn, d);
    if (env->layout != DSP__ENV_EQUIRECT) return dsp__env_cube(env, d);
    /* s = 0.5 + atan2(x, -z) / 2 pi and t = acos(y / |d|) / pi, the latter
     * as atan2(|d.xz|, y): no normalisation, no cancellation at the poles. */
    float h = sqrtf(d.x * d.x + d.z * d.z);
    float s = 0.5f + dsp__atan2(d.x, -d.z) * (0.5f / DSP_PI);
    float t = (h == 0.0f && d.y == 0.0f) ? 0.5f : dsp__atan2(h, d.y) * (1.0f / DSP_PI);
    const dsp_image *img = env->img;
    return dsp__sample(img, s * (float)img->width - 0.5f, t * (float)img->height - 0.5f, DSP__REPEAT,
                       DSP__CLAMP);
}

/* Scalar conveniences, for tests and one-off lookups. */
void dsp__sample_rgba(const dsp_image *img, float x, float y, dsp__wrap wx, dsp__wrap wy, float out[4]);
float dsp__sample_channel_clamp(const dsp_image *img, int channel, float x, float y);
void dsp__env_lookup(const dsp__env *env, vec3 d, float out[3]);

#endif
