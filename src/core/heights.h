/* heights.h - a height map's values, however the image holds them: one
 * float a pixel (channels 1), or the file's 16-bit samples (samples16,
 * displace.h's formula: ((float)s - sample_lo) * sample_k). One copy of
 * that formula for the grid, meshes, the triangulator and bake; RGBA
 * images are their callers' (the luma). */
#ifndef DSP_CORE_HEIGHTS_H
#define DSP_CORE_HEIGHTS_H

#include <stddef.h>
#include <stdint.h>

#include "displace.h"

static inline float dsp__sample16(uint16_t s, float lo, float k) { return ((float)s - lo) * k; }

/* Pixel k of a one-channel height map. */
static inline float dsp__height_value(const dsp_image *img, size_t k)
{
    return img->samples16 ? dsp__sample16(img->samples16[k], img->sample_lo, img->sample_k) : img->rgba[k];
}

/* A window onto a height map's rows, for the triangulator and bake: point
 * (x, y) at offset y * stride + x from f (floats) or u16 (samples). Offsets
 * may be negative (a tile's margin). */
typedef struct dsp__heights {
    const float *f;
    const uint16_t *u16;
    ptrdiff_t stride;
    float lo, k;                   /* of the samples */
} dsp__heights;

/* The rows of a one-channel height map, its pixel (0, 0) first. */
static inline dsp__heights dsp__heights_of(const dsp_image *img)
{
    if (img->samples16) return (dsp__heights){NULL, img->samples16, img->width, img->sample_lo, img->sample_k};
    return (dsp__heights){img->rgba, NULL, img->width, 0.0f, 0.0f};
}

/* The same heights seen from point (x, y) on: its (0, 0). */
static inline dsp__heights dsp__heights_shift(dsp__heights h, int x, int y)
{
    ptrdiff_t at = (ptrdiff_t)y * h.stride + x;
    if (h.u16) h.u16 += at;
    else h.f += at;
    return h;
}

/* The height at offset `at` from h's (0, 0), and at point (x, y). */
static inline float dsp__height_off(const dsp__heights *h, ptrdiff_t at)
{
    return h->u16 ? dsp__sample16(h->u16[at], h->lo, h->k) : h->f[at];
}

static inline float dsp__height_at(const dsp__heights *h, int x, int y)
{
    return dsp__height_off(h, (ptrdiff_t)y * h->stride + x);
}

#endif
