/* setup.h - triangle setup for the tile rasterizer. Coverage uses integer
 * edge functions on the snapped vertices (exact, watertight, top-left fill
 * rule); interpolation uses weight planes from the unsnapped positions, so
 * attributes do not move with the 1/256-pixel snapping. */
#ifndef DSP_RASTER_SETUP_H
#define DSP_RASTER_SETUP_H

#include "core/simd.h"
#include "pipeline.h"

/* A snapped triangle at most 2^14 sub-pixels (64 pixels) wide and high has
 * |dx|, |dy| <= 2^14 on every edge; the rasterizer evaluates edges at pixel
 * centres at most 3 pixels before and 16 after its box, so |p - a| < 2^14 +
 * 16 * 256 < 2^15, and |E| <= 2 * 2^14 * 2^15 + 1 < 2^31. */
#define DSP__SMALL_SPAN (1 << 14)

typedef struct dsp__raster_setup {
    int px0, px1, py0, py1;        /* pixels to visit, inclusive */
    /* Edge k of the clockwise-ordered triangle; e_row[k] is its value at
     * pixel (px0, py0) minus its fill-rule bias, so a pixel centre is inside
     * when all three are >= 0. */
    int64_t e_row[3], step_x[3], step_y[3];
    /* The snapped triangle spans at most DSP__SMALL_SPAN sub-pixels each
     * way: its edge values fit int32 (raster_loop.h). */
    int small;
    /* Screen-space weights of vertices 1 and 2 (index order) at pixel
     * (px0 + X, py0 + Y): w = c + dx X + dy Y; window depth, linear in
     * them, the same way. */
    float w1c, w1dx, w1dy, w2c, w2dx, w2dy;
    float zc, zdx, zdy;
    float iw[3];
} dsp__raster_setup;

/* Sets up the triangle of vertices t (index order) for the pixels of
 * [rx0, rx1] x [ry0, ry1]; returns 0 when it covers no pixel centre there
 * (or has zero area). */
int dsp__raster_setup_triangle(const dsp__rvert *const t[3], int rx0, int ry0, int rx1, int ry1,
                               dsp__raster_setup *s);

/* The block layout raster_loop.h walks a triangle's box with. */
typedef struct dsp__blocks {
    int ox0;                       /* first column, -3..0 from px0: a multiple of 4 in the tile */
    int nx, ny;                    /* last pixel of the box, from (px0, py0) */
    int bw, bh, h;                 /* block size; lanes 4-7 are h floats after lanes 0-3 */
    int last;                      /* last column in the tile, from px0 */
    v8i lx, ly;                    /* each lane's pixel in the block */
    v8f fx, fy;
} dsp__blocks;

static inline void dsp__blocks_init(dsp__blocks *b, const dsp__raster_setup *s, int tx0)
{
    b->ox0 = (s->px0 & ~3) - s->px0;
    b->nx = s->px1 - s->px0;
    b->ny = s->py1 - s->py0;
    int wide = b->nx - b->ox0 >= 4;
    b->bw = wide ? 8 : 4;
    b->bh = wide ? 1 : 2;
    b->h = wide ? 4 : DSP__TILE;
    b->last = tx0 + DSP__TILE - 1 - s->px0;
    b->lx = wide ? (v8i){0, 1, 2, 3, 4, 5, 6, 7} : (v8i){0, 1, 2, 3, 0, 1, 2, 3};
    b->ly = wide ? (v8i){0, 0, 0, 0, 0, 0, 0, 0} : (v8i){0, 0, 0, 0, 1, 1, 1, 1};
    b->fx = __builtin_convertvector(b->lx, v8f);
    b->fy = __builtin_convertvector(b->ly, v8f);
}

#define DSP__CAT_(a, b) a##b
#define DSP__CAT(a, b) DSP__CAT_(a, b)

#endif
