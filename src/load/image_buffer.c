/* image_buffer.c - the dsp_image itself: its size check and allocation
 * (for every decoder; floats, or a height map's 16-bit samples), its
 * release, and the transforms done in place: normalisation of float
 * samples and the luma a height map keeps. Reads
 * no file and knows no format. */
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "core/heights.h"
#include "core/limits.h"
#include "core/mathx.h"
#include "load/decode.h"

dsp_result dsp__check_size(long w, long h, int channels, const char *name, char *err, size_t err_size)
{
    if (w <= 0 || h <= 0)
        return dsp__fail(err, err_size, DSP_ERR_FORMAT, "%s: image has a side of 0 (%ldx%ld)",
                         name, w, h);
    if (w > DSP_MAX_IMAGE_SIDE || h > DSP_MAX_IMAGE_SIDE ||
        (unsigned long long)w * (unsigned long long)h > DSP_MAX_IMAGE_PIXELS)
        return dsp__fail(err, err_size, DSP_ERR_TOO_LARGE,
                         "%s: image is %ldx%ld, above the limit (sides up to %d, %u pixels)",
                         name, w, h, DSP_MAX_IMAGE_SIDE, DSP_MAX_IMAGE_PIXELS);
    const uint64_t bytes = (uint64_t)w * (uint64_t)h * 4 * (uint64_t)channels;
    if (!dsp__fits_memory(bytes))
        return dsp__fail(err, err_size, DSP_ERR_TOO_LARGE, "%s: a %ldx%ld image needs %llu MiB, above the memory limit",
                         name, w, h, (unsigned long long)(bytes >> 20));
    return DSP_OK;
}

dsp_result dsp__image_alloc(dsp_image *img, long w, long h, int channels, const char *name,
                            char *err, size_t err_size)
{
    memset(img, 0, sizeof *img);
    dsp_result r = dsp__check_size(w, h, channels, name, err, err_size);
    if (r != DSP_OK) return r;
    img->rgba = dsp__malloc_big((size_t)w * (size_t)h * (size_t)channels * sizeof(float));
    img->channels = channels;
    if (!img->rgba)
        return dsp__fail(err, err_size, DSP_ERR_NOMEM, "%s: out of memory for a %ldx%ld image",
                         name, w, h);
    img->width = (int)w;
    img->height = (int)h;
    return DSP_OK;
}

dsp_result dsp__image_alloc16(dsp_image *img, long w, long h, const char *name, char *err, size_t err_size)
{
    memset(img, 0, sizeof *img);
    dsp_result r = dsp__check_size(w, h, 1, name, err, err_size);
    if (r != DSP_OK) return r;
    if (!(img->samples16 = dsp__malloc_big((size_t)w * (size_t)h * sizeof(uint16_t))))
        return dsp__fail(err, err_size, DSP_ERR_NOMEM, "%s: out of memory for a %ldx%ld image", name, w, h);
    img->channels = 1;
    img->width = (int)w;
    img->height = (int)h;
    img->sample_k = 1.0f;
    return DSP_OK;
}

void dsp_image_free(dsp_image *img)
{
    if (!img) return;
    free(img->rgba);
    free(img->samples16);
    memset(img, 0, sizeof *img);
}

float dsp_image_height(const dsp_image *img, size_t k) { return dsp__height_value(img, k); }

/* A height map's samples as floats (rgba), for what cannot be folded into
 * sample_lo and sample_k; 0 when out of memory (the samples kept). */
static int samples_to_float(dsp_image *img)
{
    size_t n = (size_t)img->width * img->height;
    float *f = dsp__malloc_big(sizeof(float) * (n ? n : 1));
    if (!f) return 0;
    for (size_t k = 0; k < n; k++) f[k] = dsp__height_value(img, k);
    free(img->samples16);
    img->samples16 = NULL;
    img->rgba = f;
    return 1;
}

/* dsp_image_normalize of samples: ((float)s - lo) * k with k 1 (integer
 * heights, a DEM's) and an integer r0, then - r0 and * kn, is ((float)s -
 * (lo + r0)) * kn to the bit (lo + r0 an exact integer below 2^24, and
 * both ways round the same difference once): so folded; otherwise the
 * samples become floats first. */
static int normalize16(dsp_image *img, const float *range)
{
    float lo = range ? range[0] : INFINITY, hi = range ? range[1] : -INFINITY;
    size_t n = (size_t)img->width * img->height;
    if (!range) {
        uint16_t a = UINT16_MAX, b = 0;
        for (size_t k = 0; k < n; k++) {
            uint16_t s = img->samples16[k];
            a = s < a ? s : a;
            b = s > b ? s : b;
        }
        lo = dsp__sample16(a, img->sample_lo, img->sample_k);
        hi = dsp__sample16(b, img->sample_lo, img->sample_k);
    }
    float kn = hi > lo ? 1.0f / (hi - lo) : 0.0f;
    if (img->sample_k == 1.0f && lo == floorf(lo) && fabsf(img->sample_lo + lo) < 16777216.0f) {
        img->sample_lo += lo;
        img->sample_k = kn;
        img->float_samples = false;
        return 1;
    }
    if (!samples_to_float(img)) return 0;
    float r[2] = {lo, hi};
    dsp_image_normalize(img, r);
    return 1;
}

void dsp_image_normalize(dsp_image *img, const float range[2])
{
    if (!img || (!range && !img->float_samples)) return;
    if (img->samples16) {
        if (!normalize16(img, range)) img->float_samples = false;   /* out of memory: left as it is */
        return;
    }
    if (!img->rgba) return;
    size_t n = (size_t)img->width * img->height;
    int ch = img->channels == 1 ? 1 : 4, colours = ch == 1 ? 1 : 3;
    float lo = range ? range[0] : INFINITY, hi = range ? range[1] : -INFINITY;
    for (size_t i = 0; !range && i < n; i++)
        for (int c = 0; c < colours; c++) {
            float v = img->rgba[i * ch + c];
            if (isfinite(v)) { lo = v < lo ? v : lo; hi = v > hi ? v : hi; }
        }
    float k = hi > lo ? 1.0f / (hi - lo) : 0.0f;
    for (size_t i = 0; i < n; i++)
        for (int c = 0; c < colours; c++) {
            float v = (img->rgba[i * ch + c] - lo) * k;
            img->rgba[i * ch + c] = isfinite(v) ? v : 0.0f;
        }
    img->float_samples = false;
}

dsp_result dsp_image_to_height(dsp_image *img)
{
    if (!img || (!img->rgba && !img->samples16)) return DSP_ERR_INVALID_ARG;
    if (img->channels == 1) return DSP_OK;
    size_t n = (size_t)img->width * img->height;
    float *p = img->rgba;
    for (size_t i = 0; i < n; i++) p[i] = dsp__luma(p + 4 * i);   /* in place: i's luma lands at or before its RGBA */
    float *small = dsp__realloc_big(p, sizeof(float) * (n ? n : 1));
    img->rgba = small ? small : p;   /* a failed shrink keeps the block: still right */
    img->channels = 1;
    return DSP_OK;
}
