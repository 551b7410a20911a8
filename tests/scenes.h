/* scenes.h - test inputs shared by the image tests: images made in memory
 * (constant, ramps, cube maps with distinct faces) and the real images of
 * ../shared/data, loaded by name. */
#ifndef DSP_SCENES_H
#define DSP_SCENES_H

#include "displace.h"

/* w x h image filled by fn(x, y, rgba). */
dsp_image make_image(int w, int h, void (*fn)(int x, int y, int w, int h, float *rgba));
/* A cube map with a different colour and a grid on each face, face side s;
 * cross (4:3) or strip (1:6). */
dsp_image make_cube(int s, int cross);
/* An s x s logo of decal 0.3 whose alpha rises from 0 at the left column
 * to 1 at the right: every cutoff masks a different share of the quad. */
dsp_image make_alpha_ramp(int s);
/* Loads ../shared/data/NAME (returns 1); a missing or unreadable file ends
 * the test with a failure: the data is required, never skipped. */
int load_shared(const char *name, dsp_image *img);

#endif
