/* mask.c - the SPEC 6 mask decided for a whole triangle from its
 * texture-coordinate box, where the rasterizer can: every bilinear tap in
 * the box above the cutoff (no per-fragment test), every one at or below
 * it (the triangle is discarded), or mixed (each fragment tested). A tap
 * lies between the least and the greatest of the texels it touches. Boxes
 * of up to DSP__MASK_EXACT texels a side (a grid triangle's taps span 2 to
 * 3) read the logo's alpha texel by texel, in place; larger ones read a
 * summary of the alpha in blocks of 2 x 2 texels (min and max of each), at
 * most a quarter as many reads. Blocks for the small boxes too left a
 * third more of the fragment blocks testing alpha (1080p 7.52 -> 7.27 ms),
 * and 8 x 8 blocks a fifth of all of them. */
#include <stdlib.h>

#include "pipeline.h"

int dsp__mask_update(dsp__mask *m, const dsp_image *logo, uint64_t key)
{
    m->logo = logo;                   /* the caller's image at this call: the classifier reads it */
    if (m->logo_key == key && key) return 1;
    int bw = (logo->width + DSP__MASK_BLOCK - 1) / DSP__MASK_BLOCK;
    int bh = (logo->height + DSP__MASK_BLOCK - 1) / DSP__MASK_BLOCK;
    float *lo = malloc(sizeof(float) * 2 * (size_t)bw * bh);
    if (!lo) return 0;
    free(m->min);
    m->min = lo;
    m->max = lo + (size_t)bw * bh;
    m->bw = bw;
    m->bh = bh;
    m->logo_key = key;
    for (int b = 0; b < bw * bh; b++) { m->min[b] = INFINITY; m->max[b] = -INFINITY; }
    for (int y = 0; y < logo->height; y++)
        for (int x = 0; x < logo->width; x++) {
            float a = logo->rgba[((size_t)y * logo->width + x) * 4 + 3];
            int b = (y / DSP__MASK_BLOCK) * bw + x / DSP__MASK_BLOCK;
            if (a < m->min[b]) m->min[b] = a;
            if (a > m->max[b]) m->max[b] = a;
        }
    return 1;
}

void dsp__mask_free(dsp__mask *m)
{
    free(m->min);
    m->min = m->max = NULL;
    m->logo = NULL;
    m->logo_key = 0;
}

/* Texel range [lo, hi] that bilinear taps at coordinates u n - 0.5 for u
 * in [u0, u1] can touch, clamped to the image. */
static void tap_range(float u0, float u1, int n, int *lo, int *hi)
{
    float a = u0 * (float)n - 0.5f, b = u1 * (float)n - 0.5f;
    a = a > -1.0f ? (a < (float)n ? a : (float)n) : -1.0f;
    b = b > -1.0f ? (b < (float)n ? b : (float)n) : -1.0f;
    int i = (int)floorf(a), j = (int)floorf(b) + 1;
    *lo = i < 0 ? 0 : (i > n - 1 ? n - 1 : i);
    *hi = j < 0 ? 0 : (j > n - 1 ? n - 1 : j);
}

/* fminf and fmaxf (a NaN loses to a number), inline: the libm calls were
 * a fifth of this test's instructions, once a triangle. */
static inline float min_num(float a, float b) { return a < b || b != b ? a : b; }
static inline float max_num(float a, float b) { return a > b || b != b ? a : b; }

dsp__mask_class dsp__mask_classify(const dsp__mask *m, float cutoff, const float u[3], const float v[3])
{
    float u0 = min_num(u[0], min_num(u[1], u[2])), u1 = max_num(u[0], max_num(u[1], u[2]));
    float v0 = min_num(v[0], min_num(v[1], v[2])), v1 = max_num(v[0], max_num(v[1], v[2]));
    if (!(u1 - u0 < 2.0f && v1 - v0 < 2.0f)) return DSP__MASK_TEST;   /* NaN or huge */
    int x0, x1, y0, y1;
    tap_range(u0, u1, m->logo->width, &x0, &x1);
    tap_range(v0, v1, m->logo->height, &y0, &y1);
    float lo = INFINITY, hi = -INFINITY;
    if (x1 - x0 < DSP__MASK_EXACT && y1 - y0 < DSP__MASK_EXACT) {
        const float *alpha = m->logo->rgba + 3;
        for (int y = y0; y <= y1; y++)
            for (int x = x0; x <= x1; x++) {
                const float a = alpha[((size_t)y * m->logo->width + x) * 4];
                lo = min_num(lo, a);
                hi = max_num(hi, a);
            }
    } else {
        for (int by = y0 / DSP__MASK_BLOCK; by <= y1 / DSP__MASK_BLOCK; by++)
            for (int bx = x0 / DSP__MASK_BLOCK; bx <= x1 / DSP__MASK_BLOCK; bx++) {
                int b = by * m->bw + bx;
                lo = min_num(lo, m->min[b]);
                hi = max_num(hi, m->max[b]);
            }
    }
    if (lo > cutoff) return DSP__MASK_OPAQUE;
    if (hi <= cutoff) return DSP__MASK_DISCARD;
    return DSP__MASK_TEST;
}

dsp__mask_class dsp__mask_classify_tri(const dsp__mask *m, float cutoff, const dsp__surface *g, uint32_t t)
{
    const uint32_t *tri = g->idx + 3 * (size_t)t;
    float u[3], v[3];
    for (int k = 0; k < 3; k++) { u[k] = g->uv[2 * (size_t)tri[k]]; v[k] = g->uv[2 * (size_t)tri[k] + 1]; }
    return dsp__mask_classify(m, cutoff, u, v);
}
