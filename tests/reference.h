/* reference.h - a slow, plainly written scalar renderer of SPEC sections 1-8 and 10,
 * in double precision, kept in tests/ to check the fast renderer. It shares
 * no rendering code with src/: its own sampling, environment lookups,
 * matrices, clipping (near and far only) and rasterization (every pixel of
 * each triangle's box, unsnapped edge functions with the top-left rule). */
#ifndef DSP_REFERENCE_H
#define DSP_REFERENCE_H

#include <stdint.h>

#include "displace.h"

/* Renders `s` (images must all be given: no built-in fallback) into rgba,
 * s->width x s->height x 4 bytes. Returns 0 on success. */
int ref_render(const dsp_scene *s, uint8_t *rgba);

/* SPEC 8: PSNR over all RGB samples and the fraction of pixels whose every
 * channel is within 2/255. */
void ref_compare(const uint8_t *a, const uint8_t *b, int w, int h, double *psnr, double *within2);

#endif
