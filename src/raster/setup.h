/* setup.h - triangle setup for the tile rasterizer: the pixel box within the
 * tile, three integer edge functions with their fill-rule bias, the weight
 * planes for interpolation and the block layout the pixel loop walks
 * (raster_loop.h). Coverage uses integer
 * edge functions on the snapped vertices (exact, watertight, top-left fill
 * rule); interpolation uses weight planes from the unsnapped positions, so
 * attributes do not move with the 1/256-pixel snapping. */
#ifndef DSP_RASTER_SETUP_H
#define DSP_RASTER_SETUP_H

#include <math.h>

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
     * way: its edge values fit int32 (raster_loop.h), and setup fills these
     * instead of the three above. */
    int small;
    int32_t e32[3], sx32[3], sy32[3];
    /* Screen-space weights of vertices 1 and 2 (index order) at pixel
     * (px0 + X, py0 + Y): w = c + dx X + dy Y; window depth, linear in
     * them, the same way. */
    float w1c, w1dx, w1dy, w2c, w2dx, w2dy;
    float zc, zdx, zdy;
    float iw[3];
} dsp__raster_setup;

/* Edge a->b is top or left (y down, clockwise triangle): it owns the pixel
 * centres lying exactly on it. */
static inline int dsp__top_left(int32_t dx, int32_t dy) { return dy < 0 || (dy == 0 && dx > 0); }

/* max - min of three snapped coordinates */
static inline int32_t dsp__span3(const int32_t v[3])
{
    int32_t lo = v[0] < v[1] ? v[0] : v[1], hi = v[0] < v[1] ? v[1] : v[0];
    return (hi > v[2] ? hi : v[2]) - (lo < v[2] ? lo : v[2]);
}

/* Weight planes of vertices 1 and 2 from positions (x, y) in pixels, taken
 * relative to vertex 0; returns 0 (planes all zero) when the area is zero. */
static inline int dsp__weight_planes(const float x[3], const float y[3], float cx, float cy, dsp__raster_setup *s)
{
    float x1 = x[1] - x[0], y1 = y[1] - y[0], x2 = x[2] - x[0], y2 = y[2] - y[0];
    float area = x1 * y2 - y1 * x2;
    int ok = fabsf(area) > 0.0f;
    float r = ok ? 1.0f / area : 0.0f, px = cx - x[0], py = cy - y[0];
    /* w1 = cross(p, e2) / area, w2 = cross(e1, p) / area */
    s->w1dx = y2 * r;  s->w1dy = -x2 * r;
    s->w2dx = -y1 * r; s->w2dy = x1 * r;
    s->w1c = (px * y2 - py * x2) * r;
    s->w2c = (x1 * py - y1 * px) * r;
    return ok;
}

/* Sets up the triangle of vertices t (index order) for the pixels of
 * [rx0, rx1] x [ry0, ry1]; returns 0 when it covers no pixel centre there
 * (or has zero area). Inline: the tile loop (raster.c) runs it per binned
 * triangle, and keeps the result in registers. */
static inline int dsp__raster_setup_triangle(const dsp__rvert *const t[3], int rx0, int ry0, int rx1, int ry1,
                                             dsp__raster_setup *s)
{
    int32_t tx[3] = {t[0]->sx, t[1]->sx, t[2]->sx}, ty[3] = {t[0]->sy, t[1]->sy, t[2]->sy};
    int64_t area = dsp__area2(tx, ty);
    if (area == 0) return 0;
    /* Both faces are drawn: walk the edges of the clockwise order. */
    int o1 = area < 0 ? 2 : 1, o2 = area < 0 ? 1 : 2;
    int32_t x[3] = {tx[0], tx[o1], tx[o2]}, y[3] = {ty[0], ty[o1], ty[o2]};

    int box[4];
    dsp__pixel_box(x, y, box);
    s->small = dsp__span3(x) <= DSP__SMALL_SPAN && dsp__span3(y) <= DSP__SMALL_SPAN;
    s->px0 = box[0] > rx0 ? box[0] : rx0;
    s->py0 = box[1] > ry0 ? box[1] : ry0;
    s->px1 = box[2] < rx1 ? box[2] : rx1;
    s->py1 = box[3] < ry1 ? box[3] : ry1;
    if (s->px0 > s->px1 || s->py0 > s->py1) return 0;

    /* E_k(p) = (b.x-a.x)(p.y-a.y) - (b.y-a.y)(p.x-a.x), a, b = vertices k+1, k+2;
     * in int32 for small triangles (DSP__SMALL_SPAN), else int64. */
    const int32_t half = DSP__SUBPIXEL / 2;
    int32_t cx = s->px0 * DSP__SUBPIXEL + half, cy = s->py0 * DSP__SUBPIXEL + half;
    for (int k = 0; k < 3; k++) {
        int a = (k + 1) % 3, b = (k + 2) % 3;
        int32_t dx = x[b] - x[a], dy = y[b] - y[a], bias = !dsp__top_left(dx, dy);
        if (s->small) {
            s->e32[k] = dx * (cy - y[a]) - dy * (cx - x[a]) - bias;
            s->sx32[k] = -dy * DSP__SUBPIXEL;
            s->sy32[k] = dx * DSP__SUBPIXEL;
        } else {
            s->e_row[k] = (int64_t)dx * (cy - y[a]) - (int64_t)dy * (cx - x[a]) - bias;
            s->step_x[k] = -(int64_t)dy * DSP__SUBPIXEL;
            s->step_y[k] = (int64_t)dx * DSP__SUBPIXEL;
        }
    }
    /* Interpolation from the unsnapped positions; a sliver that has area
     * only after snapping falls back to the snapped ones. */
    float fcx = (float)s->px0 + 0.5f, fcy = (float)s->py0 + 0.5f;
    float wx[3] = {t[0]->wx, t[1]->wx, t[2]->wx}, wy[3] = {t[0]->wy, t[1]->wy, t[2]->wy};
    if (!dsp__weight_planes(wx, wy, fcx, fcy, s)) {
        const float k = 1.0f / (float)DSP__SUBPIXEL;
        float sx[3] = {tx[0] * k, tx[1] * k, tx[2] * k}, sy[3] = {ty[0] * k, ty[1] * k, ty[2] * k};
        dsp__weight_planes(sx, sy, fcx, fcy, s);
    }
    float dz1 = t[1]->z - t[0]->z, dz2 = t[2]->z - t[0]->z;
    s->zc = t[0]->z + s->w1c * dz1 + s->w2c * dz2;
    s->zdx = s->w1dx * dz1 + s->w2dx * dz2;
    s->zdy = s->w1dy * dz1 + s->w2dy * dz2;
    for (int k = 0; k < 3; k++) s->iw[k] = t[k]->iw;
    return 1;
}

/* ---- eight at a time -------------------------------------------------------
 * The same setup for up to eight small triangles in the lanes of vectors:
 * a tile's bin holds runs of neighbouring grid triangles, nearly all small,
 * and per-triangle scalar setup was a third of the rasterizer's work. Lanes
 * whose triangle is not small are left to dsp__raster_setup_triangle(). */

static inline v8i dsp__v8i_min(v8i a, v8i b) { v8i m = a < b; return (a & m) | (b & ~m); }
static inline v8i dsp__v8i_max(v8i a, v8i b) { v8i m = a > b; return (a & m) | (b & ~m); }
static inline v8i dsp__v8i_sel(v8i m, v8i a, v8i b) { return (a & m) | (b & ~m); }

/* Lane values of the vertices t[0..n)[v]: field FIELD of type T. */
#define DSP__GATHER8(T, FIELD, v, out)                                                           \
    do {                                                                                         \
        T g_[8];                                                                                 \
        for (int l_ = 0; l_ < 8; l_++) g_[l_] = t[l_ < n ? l_ : n - 1][v]->FIELD;                \
        memcpy(&(out), g_, sizeof g_);                                                           \
    } while (0)

/* Sets up triangles t[0..n), 1 <= n <= 8, for the pixels of [rx0, rx1] x
 * [ry0, ry1]: ok[l] = 1 and s[l] filled, 0 when the triangle covers no pixel
 * centre there (or has zero area), -1 when it is not small. */
static inline void dsp__raster_setup8(const dsp__rvert *const t[][3], int n, int rx0, int ry0, int rx1, int ry1,
                                      dsp__raster_setup s[8], int ok[8])
{
    v8i x[3], y[3];
    v8f wx[3], wy[3], z[3], iw[3];
    for (int v = 0; v < 3; v++) {
        DSP__GATHER8(int32_t, sx, v, x[v]);
        DSP__GATHER8(int32_t, sy, v, y[v]);
        DSP__GATHER8(float, wx, v, wx[v]);
        DSP__GATHER8(float, wy, v, wy[v]);
        DSP__GATHER8(float, z, v, z[v]);
        DSP__GATHER8(float, iw, v, iw[v]);
    }
    v8i minx = dsp__v8i_min(x[0], dsp__v8i_min(x[1], x[2])), maxx = dsp__v8i_max(x[0], dsp__v8i_max(x[1], x[2]));
    v8i miny = dsp__v8i_min(y[0], dsp__v8i_min(y[1], y[2])), maxy = dsp__v8i_max(y[0], dsp__v8i_max(y[1], y[2]));
    const v8i small = (maxx - minx <= DSP__SMALL_SPAN) & (maxy - miny <= DSP__SMALL_SPAN);
    /* Other lanes go to the scalar setup; zero their coordinates here so
     * that no product below can overflow. */
    for (int v = 0; v < 3; v++) { x[v] &= small; y[v] &= small; }
    v8i area = (x[1] - x[0]) * (y[2] - y[0]) - (y[1] - y[0]) * (x[2] - x[0]);
    /* Clockwise order for the edges: swap vertices 1 and 2 where area < 0. */
    v8i neg = area < 0;
    v8i ex[3] = {x[0], dsp__v8i_sel(neg, x[2], x[1]), dsp__v8i_sel(neg, x[1], x[2])};
    v8i ey[3] = {y[0], dsp__v8i_sel(neg, y[2], y[1]), dsp__v8i_sel(neg, y[1], y[2])};
    const int32_t half = DSP__SUBPIXEL / 2;
    v8i px0 = dsp__v8i_max((minx - half + DSP__SUBPIXEL - 1) >> DSP__SUBPIXEL_BITS, v8i_set1(rx0));
    v8i py0 = dsp__v8i_max((miny - half + DSP__SUBPIXEL - 1) >> DSP__SUBPIXEL_BITS, v8i_set1(ry0));
    v8i px1 = dsp__v8i_min((maxx - half) >> DSP__SUBPIXEL_BITS, v8i_set1(rx1));
    v8i py1 = dsp__v8i_min((maxy - half) >> DSP__SUBPIXEL_BITS, v8i_set1(ry1));
    v8i live = (area != 0) & (px0 <= px1) & (py0 <= py1);
    v8i cx = px0 * DSP__SUBPIXEL + half, cy = py0 * DSP__SUBPIXEL + half;
    v8i e[3], sx[3], sy[3];
    for (int k = 0; k < 3; k++) {
        int a = (k + 1) % 3, b = (k + 2) % 3;
        v8i dx = ex[b] - ex[a], dy = ey[b] - ey[a];
        v8i top_left = (dy < 0) | ((dy == 0) & (dx > 0));
        e[k] = dx * (cy - ey[a]) - dy * (cx - ex[a]) - (~top_left & 1);
        sx[k] = -dy * DSP__SUBPIXEL;
        sy[k] = dx * DSP__SUBPIXEL;
    }
    /* Weight planes from the unsnapped positions, or the snapped ones for a
     * sliver that has area only after snapping. */
    const v8f fcx = __builtin_convertvector(px0, v8f) + 0.5f, fcy = __builtin_convertvector(py0, v8f) + 0.5f;
    v8f x1 = wx[1] - wx[0], y1 = wy[1] - wy[0], x2 = wx[2] - wx[0], y2 = wy[2] - wy[0];
    v8i flat = ~(v8f_abs(x1 * y2 - y1 * x2) > 0.0f);
    if (v8i_any(flat & live)) {
        const float k = 1.0f / (float)DSP__SUBPIXEL;
        for (int v = 0; v < 3; v++) {
            wx[v] = v8f_select(flat, __builtin_convertvector(x[v], v8f) * k, wx[v]);
            wy[v] = v8f_select(flat, __builtin_convertvector(y[v], v8f) * k, wy[v]);
        }
        x1 = wx[1] - wx[0]; y1 = wy[1] - wy[0]; x2 = wx[2] - wx[0]; y2 = wy[2] - wy[0];
    }
    v8f area_f = x1 * y2 - y1 * x2;
    v8i nonzero = area_f != 0.0f;
    v8f r = v8f_select(nonzero, 1.0f / v8f_select(nonzero, area_f, v8f_set1(1.0f)), v8f_set1(0.0f));
    v8f qx = fcx - wx[0], qy = fcy - wy[0];
    v8f w1dx = y2 * r, w1dy = -x2 * r, w2dx = -y1 * r, w2dy = x1 * r;
    v8f w1c = (qx * y2 - qy * x2) * r, w2c = (x1 * qy - y1 * qx) * r;
    v8f dz1 = z[1] - z[0], dz2 = z[2] - z[0];
    v8f zc = z[0] + w1c * dz1 + w2c * dz2, zdx = w1dx * dz1 + w2dx * dz2, zdy = w1dy * dz1 + w2dy * dz2;
    for (int l = 0; l < n; l++) {
        ok[l] = !small[l] ? -1 : live[l] != 0;
        dsp__raster_setup *o = &s[l];
        o->px0 = px0[l]; o->py0 = py0[l]; o->px1 = px1[l]; o->py1 = py1[l];
        o->small = 1;
        for (int k = 0; k < 3; k++) { o->e32[k] = e[k][l]; o->sx32[k] = sx[k][l]; o->sy32[k] = sy[k][l]; }
        o->w1c = w1c[l]; o->w1dx = w1dx[l]; o->w1dy = w1dy[l];
        o->w2c = w2c[l]; o->w2dx = w2dx[l]; o->w2dy = w2dy[l];
        o->zc = zc[l]; o->zdx = zdx[l]; o->zdy = zdy[l];
        o->iw[0] = iw[0][l]; o->iw[1] = iw[1][l]; o->iw[2] = iw[2][l];
    }
}
#undef DSP__GATHER8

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
