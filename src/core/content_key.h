/* content_key.h - 64-bit keys of an image's or a mesh's content (XXH3 of
 * the samples, seeded with the sizes), for the caches that must notice any
 * change the caller made. 0 is the key of NULL; any other key is odd. */
#ifndef DSP_CONTENT_KEY_H
#define DSP_CONTENT_KEY_H

#include <stdint.h>

#include "displace.h"

uint64_t dsp__image_key(const dsp_image *img);
uint64_t dsp__mesh_key(const dsp_mesh *m);
/* As dsp__image_key, but a built-in asset's key is computed once
 * (assets/builtin.c). */
uint64_t dsp__asset_key(const dsp_image *img);

#endif
