/* setup.h - triangle setup for the tile rasterizer. Coverage uses integer
 * edge functions on the snapped vertices (exact, watertight, top-left fill
 * rule); interpolation uses weight planes from the unsnapped positions, so
 * attributes do not move with the 1/256-pixel snapping. */
#ifndef DSP_RASTER_SETUP_H
#define DSP_RASTER_SETUP_H

#include "pipeline.h"

typedef struct dsp__raster_setup {
    int px0, px1, py0, py1;        /* pixels to visit, inclusive */
    /* Edge k of the clockwise-ordered triangle; e_row[k] is its value at
     * pixel (px0, py0) minus its fill-rule bias, so a pixel centre is inside
     * when all three are >= 0. */
    int64_t e_row[3], step_x[3], step_y[3];
    /* Screen-space weights of vertices 1 and 2 (index order) at pixel
     * (px0 + X, py0 + Y): w = c + dx X + dy Y. */
    float w1c, w1dx, w1dy, w2c, w2dx, w2dy;
    float z[3], iw[3];
} dsp__raster_setup;

/* Sets up the triangle of vertices t (index order) for the pixels of
 * [rx0, rx1] x [ry0, ry1]; returns 0 when it covers no pixel centre there
 * (or has zero area). */
int dsp__raster_setup_triangle(const dsp__rvert *const t[3], int rx0, int ry0, int rx1, int ry1,
                               dsp__raster_setup *s);

#endif
