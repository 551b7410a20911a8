/* setup.h - triangle setup for the tile rasterizer, sixteen triangles at a
 * time in the AVX-512 build and eight elsewhere: the pixel box within the
 * tile, three integer edge functions with their fill-rule bias, and the
 * weight planes for interpolation, in the lanes of a dsp__setup that the
 * pixel loop (raster_loop.h) reads lane by lane. A tile's bin holds runs of
 * neighbouring grid triangles, nearly all small, and scalar setup was a
 * third of the rasterizer's work; the rare large triangle gets int64 edges
 * from a scalar setup.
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

/* The setup's lanes: sixteen triangles at a time in the AVX-512 build (one
 * register a field: the vector work of a triangle's setup halves), eight
 * elsewhere (one AVX2 register, two SSE2 ones). */
#if defined(__AVX512F__)
#define DSP__SETUP_W 16
typedef v16f dsp__sf;
typedef v16i dsp__si;
static inline dsp__si dsp__si_min(dsp__si a, dsp__si b) { return (dsp__si)_mm512_min_epi32((__m512i)a, (__m512i)b); }
static inline dsp__si dsp__si_max(dsp__si a, dsp__si b) { return (dsp__si)_mm512_max_epi32((__m512i)a, (__m512i)b); }
static inline dsp__si dsp__si_select(dsp__si m, dsp__si a, dsp__si b) { return (a & m) | (b & ~m); }
static inline dsp__sf dsp__sf_select(dsp__si m, dsp__sf a, dsp__sf b)
{
    return (dsp__sf)dsp__si_select(m, (dsp__si)a, (dsp__si)b);
}
static inline int dsp__si_any(dsp__si m) { return v16i_any(m); }
#else
#define DSP__SETUP_W 8
typedef v8f dsp__sf;
typedef v8i dsp__si;
static inline dsp__si dsp__si_min(dsp__si a, dsp__si b) { return v8i_min(a, b); }
static inline dsp__si dsp__si_max(dsp__si a, dsp__si b) { return v8i_max(a, b); }
static inline dsp__si dsp__si_select(dsp__si m, dsp__si a, dsp__si b) { return v8i_select(m, a, b); }
static inline dsp__sf dsp__sf_select(dsp__si m, dsp__sf a, dsp__sf b) { return v8f_select(m, a, b); }
static inline int dsp__si_any(dsp__si m) { return v8i_any(m); }
#endif
static inline dsp__sf dsp__sf_set1(float x) { return (dsp__sf){0} + x; }
static inline dsp__si dsp__si_set1(int32_t x) { return (dsp__si){0} + x; }

/* DSP__SETUP_W set-up triangles, structure of arrays. Edge k belongs to the
 * clockwise-ordered triangle; its value at the centre of pixel (px0, py0),
 * minus its fill-rule bias, is e[k], and a pixel centre is inside when all
 * three are >= 0. Weights of vertices 1 and 2 (index order) at pixel
 * (px0 + X, py0 + Y) are w = c + dx X + dy Y; window depth is linear in
 * them, the same way. */
typedef struct dsp__setup {
    int ok[DSP__SETUP_W];                     /* 1: set up; 0: covers no pixel centre here; -1: large (dsp__edges64) */
    int32_t px0[DSP__SETUP_W], py0[DSP__SETUP_W];   /* pixels to visit, inclusive */
    int32_t px1[DSP__SETUP_W], py1[DSP__SETUP_W];
    int32_t e[3][DSP__SETUP_W], sx[3][DSP__SETUP_W], sy[3][DSP__SETUP_W];      /* per pixel step in x and y */
    float w1c[DSP__SETUP_W], w1dx[DSP__SETUP_W], w1dy[DSP__SETUP_W];
    float w2c[DSP__SETUP_W], w2dx[DSP__SETUP_W], w2dy[DSP__SETUP_W];
    float zc[DSP__SETUP_W], zdx[DSP__SETUP_W], zdy[DSP__SETUP_W];
    float iw[3][DSP__SETUP_W];
    float attr[3][DSP__RV_ATTR][DSP__SETUP_W];           /* R and F: vertex 0's, then 1's and 2's minus 0's */
} dsp__setup;

/* The edges of a large triangle (any size in the guard band; bounds in
 * pipeline.h). */
typedef struct dsp__edges64 { int64_t e[3], sx[3], sy[3]; } dsp__edges64;


/* dsp__snap() of the lanes (the same rounding: w * 256 is exact). */
static inline dsp__si dsp__snap_lanes(dsp__sf w)
{
    dsp__sf s = w * (float)DSP__SUBPIXEL + 0.5f;
    dsp__si i = __builtin_convertvector(s, dsp__si);
    return i + (__builtin_convertvector(i, dsp__sf) > s);   /* floor: -1 where truncation went up */
}

/* Weight planes and depth plane of lanes from positions wx, wy (pixels) of
 * the three vertices, at the centres of pixels (px0, py0). */
static inline void dsp__planes(dsp__setup *S, const dsp__sf wx[3], const dsp__sf wy[3], const dsp__sf z[3], dsp__si px0,
                                dsp__si py0)
{
    const dsp__sf fcx = __builtin_convertvector(px0, dsp__sf) + 0.5f;
    const dsp__sf fcy = __builtin_convertvector(py0, dsp__sf) + 0.5f;
    dsp__sf x1 = wx[1] - wx[0], y1 = wy[1] - wy[0], x2 = wx[2] - wx[0], y2 = wy[2] - wy[0];
    dsp__sf area = x1 * y2 - y1 * x2;
    dsp__si nonzero = area != 0.0f;
    dsp__sf r = dsp__sf_select(nonzero, 1.0f / dsp__sf_select(nonzero, area, dsp__sf_set1(1.0f)), dsp__sf_set1(0.0f));
    dsp__sf qx = fcx - wx[0], qy = fcy - wy[0];
    /* w1 = cross(q, e2) / area, w2 = cross(e1, q) / area */
    dsp__sf w1dx = y2 * r, w1dy = -x2 * r, w2dx = -y1 * r, w2dy = x1 * r;
    dsp__sf w1c = (qx * y2 - qy * x2) * r, w2c = (x1 * qy - y1 * qx) * r;
    dsp__sf dz1 = z[1] - z[0], dz2 = z[2] - z[0];
    dsp__sf zc = z[0] + w1c * dz1 + w2c * dz2, zdx = w1dx * dz1 + w2dx * dz2, zdy = w1dy * dz1 + w2dy * dz2;
    const size_t L = sizeof(dsp__sf);
    memcpy(S->w1c, &w1c, L); memcpy(S->w1dx, &w1dx, L); memcpy(S->w1dy, &w1dy, L);
    memcpy(S->w2c, &w2c, L); memcpy(S->w2dx, &w2dx, L); memcpy(S->w2dy, &w2dy, L);
    memcpy(S->zc, &zc, L); memcpy(S->zdx, &zdx, L); memcpy(S->zdy, &zdy, L);
}

/* Snapped x, y of the three vertices to the box, edges and planes of the
 * lanes; `small` lanes only (the others' coordinates must be zero here, so
 * that no product overflows). Positions wx, wy are replaced by the snapped
 * ones where the unsnapped triangle has no area (a sliver that has area
 * only after snapping). */
static inline void dsp__setup_lanes(dsp__setup *S, dsp__si x[3], dsp__si y[3], dsp__sf wx[3], dsp__sf wy[3],
                                    const dsp__sf z[3], int rx0, int ry0, int rx1, int ry1)
{
    dsp__si minx = dsp__si_min(x[0], dsp__si_min(x[1], x[2])), maxx = dsp__si_max(x[0], dsp__si_max(x[1], x[2]));
    dsp__si miny = dsp__si_min(y[0], dsp__si_min(y[1], y[2])), maxy = dsp__si_max(y[0], dsp__si_max(y[1], y[2]));
    dsp__si area = (x[1] - x[0]) * (y[2] - y[0]) - (y[1] - y[0]) * (x[2] - x[0]);
    /* Both faces are drawn: the edges of the clockwise order, vertices 1
     * and 2 swapped where area < 0. */
    dsp__si neg = area < 0;
    dsp__si ex[3] = {x[0], dsp__si_select(neg, x[2], x[1]), dsp__si_select(neg, x[1], x[2])};
    dsp__si ey[3] = {y[0], dsp__si_select(neg, y[2], y[1]), dsp__si_select(neg, y[1], y[2])};
    /* The pixels whose centres (p * 256 + 128) lie in the box (as dsp__pixel_box) */
    const int32_t half = DSP__SUBPIXEL / 2;
    dsp__si px0 = dsp__si_max((minx - half + DSP__SUBPIXEL - 1) >> DSP__SUBPIXEL_BITS, dsp__si_set1(rx0));
    dsp__si py0 = dsp__si_max((miny - half + DSP__SUBPIXEL - 1) >> DSP__SUBPIXEL_BITS, dsp__si_set1(ry0));
    dsp__si px1 = dsp__si_min((maxx - half) >> DSP__SUBPIXEL_BITS, dsp__si_set1(rx1));
    dsp__si py1 = dsp__si_min((maxy - half) >> DSP__SUBPIXEL_BITS, dsp__si_set1(ry1));
    dsp__si live = (area != 0) & (px0 <= px1) & (py0 <= py1);
    dsp__si cx = px0 * DSP__SUBPIXEL + half, cy = py0 * DSP__SUBPIXEL + half;
    /* Boxes of at most 2 x 2 pixels (most triangles at 640 x 480): which of
     * the (up to) four centres each edge keeps, so that a triangle covering
     * none skips the pixel loop. */
    const dsp__si wide = px1 > px0, tall = py1 > py0;
    dsp__si c00 = dsp__si_set1(-1), c10 = wide, c01 = tall, c11 = wide & tall;
    for (int k = 0; k < 3; k++) {
        /* E_k(p) = (b.x-a.x)(p.y-a.y) - (b.y-a.y)(p.x-a.x), a, b = vertices k+1, k+2 */
        int a = (k + 1) % 3, b = (k + 2) % 3;
        dsp__si dx = ex[b] - ex[a], dy = ey[b] - ey[a];
        dsp__si e = dx * (cy - ey[a]) - dy * (cx - ex[a]) - DSP__FILL_BIAS(dx, dy);
        dsp__si sx = -dy * DSP__SUBPIXEL, sy = dx * DSP__SUBPIXEL;
        memcpy(S->e[k], &e, sizeof e); memcpy(S->sx[k], &sx, sizeof sx); memcpy(S->sy[k], &sy, sizeof sy);
        c00 &= e >= 0;
        c10 &= e + sx >= 0;
        c01 &= e + sy >= 0;
        c11 &= e + sx + sy >= 0;
    }
    const dsp__si tiny = (px1 - px0 <= 1) & (py1 - py0 <= 1);
    live &= ~tiny | c00 | c10 | c01 | c11;
    const dsp__sf area_f = (wx[1] - wx[0]) * (wy[2] - wy[0]) - (wy[1] - wy[0]) * (wx[2] - wx[0]);
    dsp__si flat = ~((dsp__sf)((dsp__si)area_f & 0x7fffffff) > 0.0f);   /* not |area| > 0, NaN included */
    if (dsp__si_any(flat & live)) {
        const float k = 1.0f / (float)DSP__SUBPIXEL;
        for (int v = 0; v < 3; v++) {
            wx[v] = dsp__sf_select(flat, __builtin_convertvector(x[v], dsp__sf) * k, wx[v]);
            wy[v] = dsp__sf_select(flat, __builtin_convertvector(y[v], dsp__sf) * k, wy[v]);
        }
    }
    dsp__planes(S, wx, wy, z, px0, py0);
    memcpy(S->px0, &px0, sizeof px0); memcpy(S->py0, &py0, sizeof py0);
    memcpy(S->px1, &px1, sizeof px1); memcpy(S->py1, &py1, sizeof py1);
    memcpy(S->ok, &live, sizeof live);   /* -1 / 0 for now */
}

/* The large triangle of lane l again, with int64 edges into E; returns 0
 * when it covers no pixel centre of [rx0, rx1] x [ry0, ry1]. */
static inline int dsp__setup_large(const dsp__rvert *const t[3], int rx0, int ry0, int rx1, int ry1,
                                   dsp__setup *S, int l, dsp__edges64 *E)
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
    dsp__setup one;
    dsp__sf wx[3], wy[3], z[3];
    int flat = !(fabsf((t[1]->wx - t[0]->wx) * (t[2]->wy - t[0]->wy) - (t[1]->wy - t[0]->wy) * (t[2]->wx - t[0]->wx)) >
                 0.0f);
    for (int v = 0; v < 3; v++) {
        wx[v] = dsp__sf_set1(flat ? (float)tx[v] / (float)DSP__SUBPIXEL : t[v]->wx);
        wy[v] = dsp__sf_set1(flat ? (float)ty[v] / (float)DSP__SUBPIXEL : t[v]->wy);
        z[v] = dsp__sf_set1(t[v]->z);
    }
    dsp__planes(&one, wx, wy, z, dsp__si_set1(px0), dsp__si_set1(py0));
    S->w1c[l] = one.w1c[0]; S->w1dx[l] = one.w1dx[0]; S->w1dy[l] = one.w1dy[0];
    S->w2c[l] = one.w2c[0]; S->w2dx[l] = one.w2dx[0]; S->w2dy[l] = one.w2dy[0];
    S->zc[l] = one.zc[0]; S->zdx[l] = one.zdx[0]; S->zdy[l] = one.zdy[0];
    return 1;
}

/* Vertex v of triangles t[0..n) (the last repeated past n) as lanes: the
 * eight fields of its 32-byte records, each record one load and the
 * fields an 8 x 8 transpose in registers (two, joined, for sixteen). */
static inline void dsp__record_fields(const dsp__rvert *const t[][3], int n, int v, dsp__sf field[8])
{
    v8f rec[8], lo[8];
    for (int l = 0; l < 8; l++) rec[l] = v8f_loadu(t[l < n ? l : n - 1][v]);
    v8f_transpose8(rec, lo);
#if DSP__SETUP_W == 16
    v8f hi[8];
    for (int l = 0; l < 8; l++) rec[l] = v8f_loadu(t[8 + l < n ? 8 + l : n - 1][v]);
    v8f_transpose8(rec, hi);
    for (int i = 0; i < 8; i++)
        field[i] = __builtin_shufflevector(lo[i], hi[i], 0, 1, 2, 3, 4, 5, 6, 7, 8, 9, 10, 11, 12, 13, 14, 15);
#else
    memcpy(field, lo, sizeof lo);
#endif
}

/* Vertex v's texture coordinates of triangles uv[0..n) (the last repeated
 * past n) as lanes: each pair one 8-byte load, joined in registers (lane
 * stores read back as one vector would not be forwarded). */
static inline void dsp__uv_fields(const float *const uv[][3], int n, int v, dsp__sf *u, dsp__sf *w)
{
    typedef float v2f_ __attribute__((vector_size(8)));
    v4f q[DSP__SETUP_W / 2];
    for (int l = 0; l < DSP__SETUP_W; l += 2) {
        v2f_ a, b;
        memcpy(&a, uv[l < n ? l : n - 1][v], sizeof a);
        memcpy(&b, uv[l + 1 < n ? l + 1 : n - 1][v], sizeof b);
        q[l / 2] = __builtin_shufflevector(a, b, 0, 1, 2, 3);   /* u v u v of lanes l, l + 1 */
    }
    v8f o[DSP__SETUP_W / 4];
    for (int i = 0; i < DSP__SETUP_W / 4; i++)
        o[i] = __builtin_shufflevector(q[2 * i], q[2 * i + 1], 0, 1, 2, 3, 4, 5, 6, 7);
#if DSP__SETUP_W == 16
    const v16f lo = __builtin_shufflevector(o[0], o[1], 0, 1, 2, 3, 4, 5, 6, 7, 8, 9, 10, 11, 12, 13, 14, 15);
    const v16f hi = __builtin_shufflevector(o[2], o[3], 0, 1, 2, 3, 4, 5, 6, 7, 8, 9, 10, 11, 12, 13, 14, 15);
    *u = __builtin_shufflevector(lo, hi, 0, 2, 4, 6, 8, 10, 12, 14, 16, 18, 20, 22, 24, 26, 28, 30);
    *w = __builtin_shufflevector(lo, hi, 1, 3, 5, 7, 9, 11, 13, 15, 17, 19, 21, 23, 25, 27, 29, 31);
#else
    *u = __builtin_shufflevector(o[0], o[1], 0, 2, 4, 6, 8, 10, 12, 14);
    *w = __builtin_shufflevector(o[0], o[1], 1, 3, 5, 7, 9, 11, 13, 15);
#endif
}

/* Sets up triangles t[0..n), 1 <= n <= DSP__SETUP_W, for the pixels of
 * [rx0, rx1] x [ry0, ry1]: S->ok[l] as in dsp__setup. */
static inline void dsp__raster_setup(const dsp__rvert *const t[][3], int n, int rx0, int ry0, int rx1, int ry1,
                                     dsp__setup *S)
{
    dsp__si x[3], y[3];
    dsp__sf wx[3], wy[3], z[3], a0[DSP__RV_ATTR];
    _Static_assert(sizeof(dsp__rvert) == 32 && DSP__RV_ATTR == 4, "a vertex record is eight floats");
    for (int v = 0; v < 3; v++) {
        dsp__sf field[8];
        dsp__record_fields(t, n, v, field);
        wx[v] = field[0];
        wy[v] = field[1];
        z[v] = field[2];
        memcpy(S->iw[v], &field[3], sizeof(dsp__sf));
        /* vertex 0's fields, and the others' differences from them; one
         * store a field, from registers (a wider copy of the fields through
         * memory would load across two stores, which are not forwarded) */
        for (int k = 0; k < DSP__RV_ATTR; k++) {
            if (!v) a0[k] = field[4 + k];
            const dsp__sf a = v ? field[4 + k] - a0[k] : a0[k];
            memcpy(S->attr[v][k], &a, sizeof(dsp__sf));
        }
        x[v] = dsp__snap_lanes(wx[v]);
        y[v] = dsp__snap_lanes(wy[v]);
    }
    dsp__si minx = dsp__si_min(x[0], dsp__si_min(x[1], x[2])), maxx = dsp__si_max(x[0], dsp__si_max(x[1], x[2]));
    dsp__si miny = dsp__si_min(y[0], dsp__si_min(y[1], y[2])), maxy = dsp__si_max(y[0], dsp__si_max(y[1], y[2]));
    const dsp__si small = (maxx - minx <= DSP__SMALL_SPAN) & (maxy - miny <= DSP__SMALL_SPAN);
    for (int v = 0; v < 3; v++) { x[v] &= small; y[v] &= small; }
    dsp__setup_lanes(S, x, y, wx, wy, z, rx0, ry0, rx1, ry1);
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

static inline void dsp__blocks_init(dsp__blocks *b, const dsp__setup *S, int l, int tx0)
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
