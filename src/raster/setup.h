/* setup.h - triangle setup for the tile rasterizer, eight triangles at a
 * time: the pixel box within the tile, three integer edge functions with
 * their fill-rule bias, and the weight planes for interpolation, in the
 * lanes of a dsp__setup8 that the pixel loop (raster_loop.h) reads lane by
 * lane. A tile's bin holds runs of neighbouring grid triangles, nearly all
 * small, and scalar setup was a third of the rasterizer's work; the rare
 * large triangle gets int64 edges from a scalar setup.
 *
 * Coverage uses integer edge functions on the snapped vertices (exact,
 * watertight, top-left fill rule); interpolation uses weight planes from the
 * unsnapped positions, so attributes do not move with the 1/256-pixel
 * snapping. */
#ifndef DSP_RASTER_SETUP_H
#define DSP_RASTER_SETUP_H

/* The top-left fill rule, once for scalars and vector lanes: an edge going
 * up the screen (y down), or a horizontal one going right, owns the pixel
 * centres on it. Its edge function's bias is 0 where it does and 1 where
 * not, so that e >= 0 keeps exactly the centres it owns. (A comparison is
 * 1 in a scalar and -1 in a lane: adding 1 and keeping bit 0 gives the
 * bias from either.) */
#define DSP__FILL_BIAS(dx, dy) (((((dy) < 0) | (((dy) == 0) & ((dx) > 0))) + 1) & 1)

#include <math.h>

#include "core/simd.h"
#include "pipeline.h"

/* A snapped triangle at most 2^14 sub-pixels (64 pixels) wide and high has
 * |dx|, |dy| <= 2^14 on every edge; the rasterizer evaluates edges at pixel
 * centres at most 3 pixels before and 16 after its box, so |p - a| < 2^14 +
 * 16 * 256 < 2^15, and |E| <= 2 * 2^14 * 2^15 + 1 < 2^31: int32 holds it. */
#define DSP__SMALL_SPAN (1 << 14)

/* Eight set-up triangles, structure of arrays. Edge k belongs to the
 * clockwise-ordered triangle; its value at the centre of pixel (px0, py0),
 * minus its fill-rule bias, is e[k], and a pixel centre is inside when all
 * three are >= 0. Weights of vertices 1 and 2 (index order) at pixel
 * (px0 + X, py0 + Y) are w = c + dx X + dy Y; window depth is linear in
 * them, the same way. */
typedef struct dsp__setup8 {
    int ok[8];                     /* 1: set up; 0: covers no pixel centre here; -1: large (dsp__edges64) */
    int32_t px0[8], py0[8], px1[8], py1[8];   /* pixels to visit, inclusive */
    int32_t e[3][8], sx[3][8], sy[3][8];      /* per pixel step in x and y */
    float w1c[8], w1dx[8], w1dy[8], w2c[8], w2dx[8], w2dy[8];
    float zc[8], zdx[8], zdy[8];
    float iw[3][8];
    float attr[3][DSP__RV_ATTR][8];           /* R and F: vertex 0's, then 1's and 2's minus 0's */
} dsp__setup8;

/* The edges of a large triangle (any size in the guard band; bounds in
 * pipeline.h). */
typedef struct dsp__edges64 { int64_t e[3], sx[3], sy[3]; } dsp__edges64;


/* dsp__snap() of eight lanes (the same rounding: w * 256 is exact). */
static inline v8i dsp__snap8(v8f w)
{
    v8f s = w * (float)DSP__SUBPIXEL + 0.5f;
    v8i i = __builtin_convertvector(s, v8i);
    return i + (__builtin_convertvector(i, v8f) > s);   /* floor: -1 where truncation went up */
}

/* Weight planes and depth plane of lanes from positions wx, wy (pixels) of
 * the three vertices, at the centres of pixels (px0, py0). */
static inline void dsp__planes8(dsp__setup8 *S, const v8f wx[3], const v8f wy[3], const v8f z[3], v8i px0,
                                v8i py0)
{
    const v8f fcx = __builtin_convertvector(px0, v8f) + 0.5f, fcy = __builtin_convertvector(py0, v8f) + 0.5f;
    v8f x1 = wx[1] - wx[0], y1 = wy[1] - wy[0], x2 = wx[2] - wx[0], y2 = wy[2] - wy[0];
    v8f area = x1 * y2 - y1 * x2;
    v8i nonzero = area != 0.0f;
    v8f r = v8f_select(nonzero, 1.0f / v8f_select(nonzero, area, v8f_set1(1.0f)), v8f_set1(0.0f));
    v8f qx = fcx - wx[0], qy = fcy - wy[0];
    /* w1 = cross(q, e2) / area, w2 = cross(e1, q) / area */
    v8f w1dx = y2 * r, w1dy = -x2 * r, w2dx = -y1 * r, w2dy = x1 * r;
    v8f w1c = (qx * y2 - qy * x2) * r, w2c = (x1 * qy - y1 * qx) * r;
    v8f dz1 = z[1] - z[0], dz2 = z[2] - z[0];
    v8f zc = z[0] + w1c * dz1 + w2c * dz2, zdx = w1dx * dz1 + w2dx * dz2, zdy = w1dy * dz1 + w2dy * dz2;
    memcpy(S->w1c, &w1c, 32); memcpy(S->w1dx, &w1dx, 32); memcpy(S->w1dy, &w1dy, 32);
    memcpy(S->w2c, &w2c, 32); memcpy(S->w2dx, &w2dx, 32); memcpy(S->w2dy, &w2dy, 32);
    memcpy(S->zc, &zc, 32); memcpy(S->zdx, &zdx, 32); memcpy(S->zdy, &zdy, 32);
}

/* Snapped x, y of the three vertices to the box, edges and planes of the
 * lanes; `small` lanes only (the others' coordinates must be zero here, so
 * that no product overflows). Positions wx, wy are replaced by the snapped
 * ones where the unsnapped triangle has no area (a sliver that has area
 * only after snapping). */
static inline void dsp__setup8_lanes(dsp__setup8 *S, v8i x[3], v8i y[3], v8f wx[3], v8f wy[3], const v8f z[3],
                                     int rx0, int ry0, int rx1, int ry1)
{
    v8i minx = v8i_min(x[0], v8i_min(x[1], x[2])), maxx = v8i_max(x[0], v8i_max(x[1], x[2]));
    v8i miny = v8i_min(y[0], v8i_min(y[1], y[2])), maxy = v8i_max(y[0], v8i_max(y[1], y[2]));
    v8i area = (x[1] - x[0]) * (y[2] - y[0]) - (y[1] - y[0]) * (x[2] - x[0]);
    /* Both faces are drawn: the edges of the clockwise order, vertices 1
     * and 2 swapped where area < 0. */
    v8i neg = area < 0;
    v8i ex[3] = {x[0], v8i_select(neg, x[2], x[1]), v8i_select(neg, x[1], x[2])};
    v8i ey[3] = {y[0], v8i_select(neg, y[2], y[1]), v8i_select(neg, y[1], y[2])};
    /* The pixels whose centres (p * 256 + 128) lie in the box (as dsp__pixel_box) */
    const int32_t half = DSP__SUBPIXEL / 2;
    v8i px0 = v8i_max((minx - half + DSP__SUBPIXEL - 1) >> DSP__SUBPIXEL_BITS, v8i_set1(rx0));
    v8i py0 = v8i_max((miny - half + DSP__SUBPIXEL - 1) >> DSP__SUBPIXEL_BITS, v8i_set1(ry0));
    v8i px1 = v8i_min((maxx - half) >> DSP__SUBPIXEL_BITS, v8i_set1(rx1));
    v8i py1 = v8i_min((maxy - half) >> DSP__SUBPIXEL_BITS, v8i_set1(ry1));
    v8i live = (area != 0) & (px0 <= px1) & (py0 <= py1);
    v8i cx = px0 * DSP__SUBPIXEL + half, cy = py0 * DSP__SUBPIXEL + half;
    /* Boxes of at most 2 x 2 pixels (most triangles at 640 x 480): which of
     * the (up to) four centres each edge keeps, so that a triangle covering
     * none skips the pixel loop. */
    const v8i wide = px1 > px0, tall = py1 > py0;
    v8i c00 = v8i_set1(-1), c10 = wide, c01 = tall, c11 = wide & tall;
    for (int k = 0; k < 3; k++) {
        /* E_k(p) = (b.x-a.x)(p.y-a.y) - (b.y-a.y)(p.x-a.x), a, b = vertices k+1, k+2 */
        int a = (k + 1) % 3, b = (k + 2) % 3;
        v8i dx = ex[b] - ex[a], dy = ey[b] - ey[a];
        v8i e = dx * (cy - ey[a]) - dy * (cx - ex[a]) - DSP__FILL_BIAS(dx, dy);
        v8i sx = -dy * DSP__SUBPIXEL, sy = dx * DSP__SUBPIXEL;
        memcpy(S->e[k], &e, 32); memcpy(S->sx[k], &sx, 32); memcpy(S->sy[k], &sy, 32);
        c00 &= e >= 0;
        c10 &= e + sx >= 0;
        c01 &= e + sy >= 0;
        c11 &= e + sx + sy >= 0;
    }
    const v8i tiny = (px1 - px0 <= 1) & (py1 - py0 <= 1);
    live &= ~tiny | c00 | c10 | c01 | c11;
    v8i flat = ~(v8f_abs((wx[1] - wx[0]) * (wy[2] - wy[0]) - (wy[1] - wy[0]) * (wx[2] - wx[0])) > 0.0f);
    if (v8i_any(flat & live)) {
        const float k = 1.0f / (float)DSP__SUBPIXEL;
        for (int v = 0; v < 3; v++) {
            wx[v] = v8f_select(flat, __builtin_convertvector(x[v], v8f) * k, wx[v]);
            wy[v] = v8f_select(flat, __builtin_convertvector(y[v], v8f) * k, wy[v]);
        }
    }
    dsp__planes8(S, wx, wy, z, px0, py0);
    memcpy(S->px0, &px0, 32); memcpy(S->py0, &py0, 32); memcpy(S->px1, &px1, 32); memcpy(S->py1, &py1, 32);
    memcpy(S->ok, &live, 32);   /* -1 / 0 for now */
}

/* The large triangle of lane l again, with int64 edges into E; returns 0
 * when it covers no pixel centre of [rx0, rx1] x [ry0, ry1]. */
static inline int dsp__setup_large(const dsp__rvert *const t[3], int rx0, int ry0, int rx1, int ry1,
                                   dsp__setup8 *S, int l, dsp__edges64 *E)
{
    int32_t tx[3] = {dsp__snap(t[0]->wx), dsp__snap(t[1]->wx), dsp__snap(t[2]->wx)};
    int32_t ty[3] = {dsp__snap(t[0]->wy), dsp__snap(t[1]->wy), dsp__snap(t[2]->wy)};
    int64_t area = dsp__area2(tx, ty);
    if (area == 0) return 0;
    int o1 = area < 0 ? 2 : 1, o2 = area < 0 ? 1 : 2;
    int32_t x[3] = {tx[0], tx[o1], tx[o2]}, y[3] = {ty[0], ty[o1], ty[o2]};
    int box[4];
    dsp__pixel_box(x, y, box);
    int px0 = box[0] > rx0 ? box[0] : rx0, py0 = box[1] > ry0 ? box[1] : ry0;
    int px1 = box[2] < rx1 ? box[2] : rx1, py1 = box[3] < ry1 ? box[3] : ry1;
    if (px0 > px1 || py0 > py1) return 0;
    S->px0[l] = px0; S->py0[l] = py0; S->px1[l] = px1; S->py1[l] = py1;
    const int32_t half = DSP__SUBPIXEL / 2;
    int32_t cx = px0 * DSP__SUBPIXEL + half, cy = py0 * DSP__SUBPIXEL + half;
    for (int k = 0; k < 3; k++) {
        int a = (k + 1) % 3, b = (k + 2) % 3;
        int32_t dx = x[b] - x[a], dy = y[b] - y[a];
        E->e[k] = (int64_t)dx * (cy - y[a]) - (int64_t)dy * (cx - x[a]) - DSP__FILL_BIAS(dx, dy);
        E->sx[k] = -(int64_t)dy * DSP__SUBPIXEL;
        E->sy[k] = (int64_t)dx * DSP__SUBPIXEL;
    }
    /* planes in all lanes from this triangle, kept in lane l only */
    dsp__setup8 one;
    v8f wx[3], wy[3], z[3];
    int flat = !(fabsf((t[1]->wx - t[0]->wx) * (t[2]->wy - t[0]->wy) - (t[1]->wy - t[0]->wy) * (t[2]->wx - t[0]->wx)) > 0.0f);
    for (int v = 0; v < 3; v++) {
        wx[v] = v8f_set1(flat ? (float)tx[v] / (float)DSP__SUBPIXEL : t[v]->wx);
        wy[v] = v8f_set1(flat ? (float)ty[v] / (float)DSP__SUBPIXEL : t[v]->wy);
        z[v] = v8f_set1(t[v]->z);
    }
    dsp__planes8(&one, wx, wy, z, v8i_set1(px0), v8i_set1(py0));
    S->w1c[l] = one.w1c[0]; S->w1dx[l] = one.w1dx[0]; S->w1dy[l] = one.w1dy[0];
    S->w2c[l] = one.w2c[0]; S->w2dx[l] = one.w2dx[0]; S->w2dy[l] = one.w2dy[0];
    S->zc[l] = one.zc[0]; S->zdx[l] = one.zdx[0]; S->zdy[l] = one.zdy[0];
    return 1;
}

/* Sets up triangles t[0..n), 1 <= n <= 8, for the pixels of [rx0, rx1] x
 * [ry0, ry1]: S->ok[l] as in dsp__setup8. */
static inline void dsp__raster_setup8(const dsp__rvert *const t[][3], int n, int rx0, int ry0, int rx1, int ry1,
                                      dsp__setup8 *S)
{
    v8i x[3], y[3];
    v8f wx[3], wy[3], z[3], a0[DSP__RV_ATTR];
    _Static_assert(sizeof(dsp__rvert) == 32 && DSP__RV_ATTR == 4, "a vertex record is eight floats");
    for (int v = 0; v < 3; v++) {
        /* vertex v of the eight triangles (the last repeated past n), its
         * fields as lanes */
        v8f rec[8], field[8];
        for (int l = 0; l < 8; l++) rec[l] = v8f_loadu(t[l < n ? l : n - 1][v]);
        v8f_transpose8(rec, field);
        wx[v] = field[0];
        wy[v] = field[1];
        z[v] = field[2];
        memcpy(S->iw[v], &field[3], 32);
        /* vertex 0's fields, and the others' differences from them; one
         * 32-byte store a field: a wider copy would load across two of the
         * transpose's 32-byte stores, which are not forwarded */
        for (int k = 0; k < DSP__RV_ATTR; k++) {
            if (!v) a0[k] = field[4 + k];
            const v8f a = v ? field[4 + k] - a0[k] : a0[k];
            memcpy(S->attr[v][k], &a, 32);
        }
        x[v] = dsp__snap8(wx[v]);
        y[v] = dsp__snap8(wy[v]);
    }
    v8i minx = v8i_min(x[0], v8i_min(x[1], x[2])), maxx = v8i_max(x[0], v8i_max(x[1], x[2]));
    v8i miny = v8i_min(y[0], v8i_min(y[1], y[2])), maxy = v8i_max(y[0], v8i_max(y[1], y[2]));
    const v8i small = (maxx - minx <= DSP__SMALL_SPAN) & (maxy - miny <= DSP__SMALL_SPAN);
    for (int v = 0; v < 3; v++) { x[v] &= small; y[v] &= small; }
    dsp__setup8_lanes(S, x, y, wx, wy, z, rx0, ry0, rx1, ry1);
    for (int l = 0; l < n; l++) S->ok[l] = small[l] ? S->ok[l] != 0 : -1;   /* -1: dsp__setup_large() */
}

/* The block layout raster_loop.h walks a lane's box with. */
typedef struct dsp__blocks {
    int px0, py0;
    int ox0;                       /* first column, -3..0 from px0: a multiple of 4 in the tile */
    int nx, ny;                    /* last pixel of the box, from (px0, py0) */
    int bw, bh, h;                 /* block size; lanes 4-7 are h floats after lanes 0-3 */
    int last;                      /* last column in the tile, from px0 */
    v8i lx, ly;                    /* each lane's pixel in the block */
    v8f fx, fy;
} dsp__blocks;

static inline void dsp__blocks_init(dsp__blocks *b, const dsp__setup8 *S, int l, int tx0)
{
    b->px0 = S->px0[l];
    b->py0 = S->py0[l];
    b->ox0 = (b->px0 & ~3) - b->px0;
    b->nx = S->px1[l] - b->px0;
    b->ny = S->py1[l] - b->py0;
    int wide = b->nx - b->ox0 >= 4;
    b->bw = wide ? 8 : 4;
    b->bh = wide ? 1 : 2;
    b->h = wide ? 4 : DSP__TILE;
    b->last = tx0 + DSP__TILE - 1 - b->px0;
    b->lx = wide ? (v8i){0, 1, 2, 3, 4, 5, 6, 7} : (v8i){0, 1, 2, 3, 0, 1, 2, 3};
    b->ly = wide ? (v8i){0, 0, 0, 0, 0, 0, 0, 0} : (v8i){0, 0, 0, 0, 1, 1, 1, 1};
    b->fx = __builtin_convertvector(b->lx, v8f);
    b->fy = __builtin_convertvector(b->ly, v8f);
}

#define DSP__CAT_(a, b) a##b
#define DSP__CAT(a, b) DSP__CAT_(a, b)

#endif
