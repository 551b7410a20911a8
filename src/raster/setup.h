/* setup.h - triangle setup for the tile rasterizer: integer edge functions on
 * the snapped vertices, top-left fill rule, the pixel range inside a
 * rectangle, and the depth / perspective terms the fragments need. */
#ifndef DSP_RASTER_SETUP_H
#define DSP_RASTER_SETUP_H

#include "pipeline.h"

typedef struct dsp__raster_setup {
    int px0, px1, py0, py1;        /* pixels to visit, inclusive */
    /* Edge k is opposite vertex k (after the swap below); e_row[k] is its
     * value at pixel (px0, py0) minus its fill-rule bias, so a pixel centre
     * is inside when all three are >= 0. */
    int64_t e_row[3], step_x[3], step_y[3], bias[3];
    float inv_area, z0, dz1, dz2, iw[3];
    int swapped;                   /* vertices 1 and 2 were exchanged */
} dsp__raster_setup;

/* Sets up a triangle for the pixels of [rx0, rx1] x [ry0, ry1]; returns 0
 * when it covers no pixel centre there (or has zero area). */
int dsp__raster_setup_triangle(const int32_t x[3], const int32_t y[3], const float z[3],
                               const float iw[3], int rx0, int ry0, int rx1, int ry1,
                               dsp__raster_setup *s);

/* Loads a binned triangle's snapped positions, depths and 1/w. */
void dsp__raster_load(const dsp__verts *v, const uint32_t *idx, const dsp__binjob *job,
                      uint32_t item, int32_t x[3], int32_t y[3], float z[3], float iw[3]);

#endif
