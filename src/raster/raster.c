/* raster.c - tile rasterization: for each triangle binned to a tile (in SPEC
 * order), integer edge functions on the 8-bit sub-pixel grid with the
 * top-left fill rule, screen-linear depth with test LESS, then the logo mask
 * (a fragment whose logo alpha <= cutoff is discarded before it can write
 * depth). Survivors go to the visibility buffer as (triangle, perspective
 * weights); colour is computed afterwards, once per pixel, by shade.c. */
#include <math.h>
#include <string.h>

#include "raster/setup.h"

/* Edge a->b is top or left (y down, clockwise triangle): it owns the pixel
 * centres lying exactly on it. */
static int top_left(int32_t dx, int32_t dy) { return dy < 0 || (dy == 0 && dx > 0); }

/* Weight planes of vertices 1 and 2 from positions (x, y) in pixels, taken
 * relative to vertex 0; returns 0 when the area is zero. */
static int weight_planes(const float x[3], const float y[3], float cx, float cy, dsp__raster_setup *s)
{
    float x1 = x[1] - x[0], y1 = y[1] - y[0], x2 = x[2] - x[0], y2 = y[2] - y[0];
    float area = x1 * y2 - y1 * x2;
    if (!(fabsf(area) > 0.0f)) return 0;
    float r = 1.0f / area, px = cx - x[0], py = cy - y[0];
    /* w1 = cross(p, e2) / area, w2 = cross(e1, p) / area */
    s->w1dx = y2 * r;  s->w1dy = -x2 * r;
    s->w2dx = -y1 * r; s->w2dy = x1 * r;
    s->w1c = (px * y2 - py * x2) * r;
    s->w2c = (x1 * py - y1 * px) * r;
    return 1;
}

int dsp__raster_setup_triangle(const dsp__rvert *const t[3], int rx0, int ry0, int rx1, int ry1,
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
    s->px0 = box[0] > rx0 ? box[0] : rx0;
    s->py0 = box[1] > ry0 ? box[1] : ry0;
    s->px1 = box[2] < rx1 ? box[2] : rx1;
    s->py1 = box[3] < ry1 ? box[3] : ry1;
    if (s->px0 > s->px1 || s->py0 > s->py1) return 0;

    /* E_k(p) = (b.x-a.x)(p.y-a.y) - (b.y-a.y)(p.x-a.x), a, b = vertices k+1, k+2. */
    const int32_t half = DSP__SUBPIXEL / 2;
    int32_t cx = s->px0 * DSP__SUBPIXEL + half, cy = s->py0 * DSP__SUBPIXEL + half;
    for (int k = 0; k < 3; k++) {
        int a = (k + 1) % 3, b = (k + 2) % 3;
        int32_t dx = x[b] - x[a], dy = y[b] - y[a];
        s->e_row[k] = (int64_t)dx * (cy - y[a]) - (int64_t)dy * (cx - x[a]) - (top_left(dx, dy) ? 0 : 1);
        s->step_x[k] = -(int64_t)dy * DSP__SUBPIXEL;
        s->step_y[k] = (int64_t)dx * DSP__SUBPIXEL;
    }
    /* Interpolation from the unsnapped positions; a sliver that has area
     * only after snapping falls back to the snapped ones. */
    float fcx = (float)s->px0 + 0.5f, fcy = (float)s->py0 + 0.5f;
    float wx[3] = {t[0]->wx, t[1]->wx, t[2]->wx}, wy[3] = {t[0]->wy, t[1]->wy, t[2]->wy};
    if (!weight_planes(wx, wy, fcx, fcy, s)) {
        const float k = 1.0f / (float)DSP__SUBPIXEL;
        float sx[3] = {tx[0] * k, tx[1] * k, tx[2] * k}, sy[3] = {ty[0] * k, ty[1] * k, ty[2] * k};
        weight_planes(sx, sy, fcx, fcy, s);
    }
    for (int k = 0; k < 3; k++) { s->z[k] = t[k]->z; s->iw[k] = t[k]->iw; }
    return 1;
}

typedef struct frag_ctx {
    const dsp__frame *f;
    dsp__vis *vis;
    int test_mask;                 /* DSP__MASK_TEST: sample alpha per fragment */
    /* attribute k = a0[k] + b1 d1[k] + b2 d2[k], b perspective weights */
    float a0[DSP__NATTR], d1[DSP__NATTR], d2[DSP__NATTR];
} frag_ctx;

/* One fragment: depth LESS, then the mask, then the visibility buffer. */
static inline void fragment(const dsp__raster_setup *s, frag_ctx *c, int p, int px, int py)
{
    /* Screen-space weights; depth is linear in them (no division before
     * the depth test). A pixel that snapping adds at an edge may have a
     * weight slightly below 0: depth extrapolates by a hair there, the
     * attributes use weights clamped to >= 0. */
    float x = (float)(px - s->px0), y = (float)(py - s->py0);
    float w1 = s->w1c + s->w1dx * x + s->w1dy * y, w2 = s->w2c + s->w2dx * x + s->w2dy * y;
    float z = s->z[0] + w1 * (s->z[1] - s->z[0]) + w2 * (s->z[2] - s->z[0]);
    dsp__vis *vis = c->vis;
    if (!(z < vis->z[p])) return;
    float w0 = 1.0f - w1 - w2;
    w0 = w0 > 0.0f ? w0 : 0.0f;
    w1 = w1 > 0.0f ? w1 : 0.0f;
    w2 = w2 > 0.0f ? w2 : 0.0f;
    float q0 = w0 * s->iw[0], q1 = w1 * s->iw[1], q2 = w2 * s->iw[2];
    float r = 1.0f / (q0 + q1 + q2);
    float b1 = q1 * r, b2 = q2 * r;
    float a[DSP__NATTR];
    for (int k = 0; k < DSP__NATTR; k++) a[k] = c->a0[k] + b1 * c->d1[k] + b2 * c->d2[k];
    if (c->test_mask) {
        const dsp_image *logo = c->f->logo;
        float alpha = dsp__sample_channel_clamp(logo, 3, a[DSP__A_U] * logo->width - 0.5f,
                                                a[DSP__A_V] * logo->height - 0.5f);
        if (!(alpha > c->f->cutoff)) return;
    }
    vis->z[p] = z;
    for (int k = 0; k < DSP__NATTR; k++) vis->attr[k][p] = a[k];
    vis->covered = 1;
}

#define DSP__RASTER_NAME raster_visibility
#define DSP__RASTER_ARGS frag_ctx *c
#define DSP__RASTER_FRAGMENT fragment(s, c, p, px, py)
#include "raster/raster_loop.h"

void dsp__raster_tile(const dsp__frame *f, const dsp__verts *v, const uint32_t *idx,
                      const dsp__binjob *jobs, int njobs, int tile, dsp__vis *vis)
{
    int tx0 = (tile % f->tiles_x) * DSP__TILE, ty0 = (tile / f->tiles_x) * DSP__TILE;
    int tx1 = tx0 + DSP__TILE - 1 < f->width - 1 ? tx0 + DSP__TILE - 1 : f->width - 1;
    int ty1 = ty0 + DSP__TILE - 1 < f->height - 1 ? ty0 + DSP__TILE - 1 : f->height - 1;
    vis->covered = 0;
    uint32_t items = 0;
    for (int j = 0; j < njobs; j++) items += jobs[j].bins[tile].count;
    if (!items) return;   /* nothing here: shade.c fills the background without reading z */
    for (int p = 0; p < DSP__TILE * DSP__TILE; p++) vis->z[p] = 1.0f;
    frag_ctx c = {.f = f, .vis = vis};
    for (int j = 0; j < njobs; j++) {
        const dsp__bin *b = &jobs[j].bins[tile];
        for (uint32_t k = 0; k < b->count; k++) {
            const dsp__rvert *t[3];
            dsp__raster_setup s;
            dsp__tri_verts(v, idx, &jobs[j], b->items[k], t);
            if (!dsp__raster_setup_triangle(t, tx0, ty0, tx1, ty1, &s)) continue;
            for (int a = 0; a < DSP__NATTR; a++) {
                c.a0[a] = t[0]->attr[a];
                c.d1[a] = t[1]->attr[a] - t[0]->attr[a];
                c.d2[a] = t[2]->attr[a] - t[0]->attr[a];
            }
            uint32_t item = b->items[k];
            c.test_mask = (item & DSP__ITEM_CLIPPED ? jobs[j].ctris[item & ~DSP__ITEM_CLIPPED].mask_class
                                                    : f->tri_class[item]) == DSP__MASK_TEST;
            raster_visibility(&s, tx0, ty0, &c);
        }
    }
}
