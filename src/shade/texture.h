/* texture.h - texture sampling of SPEC 1, 6 and 7: bilinear filtering with
 * clamp or wrap, the equirectangular and cube-map environment lookups.
 * Straight (not premultiplied) alpha, each channel filtered on its own.
 * Texel coordinates here put texel centres at integers. */
#ifndef DSP_TEXTURE_H
#define DSP_TEXTURE_H

#include "core/mathx.h"

typedef enum dsp__wrap { DSP__CLAMP = 0, DSP__REPEAT } dsp__wrap;

/* Bilinear RGBA at texel coordinates (x, y). */
void dsp__sample_rgba(const dsp_image *img, float x, float y, dsp__wrap wx, dsp__wrap wy,
                      float out[4]);
/* Bilinear on one channel (0..3), clamp to edge. */
float dsp__sample_channel_clamp(const dsp_image *img, int channel, float x, float y);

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
/* env(d) of SPEC 7, RGB; d need not be normalised. */
void dsp__env_lookup(const dsp__env *env, vec3 d, float out[3]);

#endif
