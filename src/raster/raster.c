/* raster.c - tile rasterization: for each triangle binned to a tile (in SPEC
 * order), integer edge functions on the 8-bit sub-pixel grid with the
 * top-left fill rule, screen-linear depth with test LESS, then the logo mask
 * (a fragment whose logo alpha <= cutoff is discarded before it can write
 * depth). Survivors go to the visibility buffer as (triangle, perspective
 * weights); colour is computed afterwards, once per pixel, by shade.c. */
#include <string.h>

#include "raster/setup.h"

void dsp__raster_load(const dsp__verts *v, const uint32_t *idx, const dsp__binjob *job,
                      uint32_t item, int32_t x[3], int32_t y[3], float z[3], float iw[3])
{
    if (item & DSP__ITEM_CLIPPED) {
        const dsp__ctri *t = &job->ctris[item & ~DSP__ITEM_CLIPPED];
        for (int k = 0; k < 3; k++) {
            x[k] = t->v[k].sx; y[k] = t->v[k].sy; z[k] = t->v[k].sz; iw[k] = t->v[k].iw;
        }
    } else {
        const uint32_t *tri = idx + 3 * (size_t)item;
        for (int k = 0; k < 3; k++) {
            uint32_t n = tri[k];
            x[k] = v->sx[n]; y[k] = v->sy[n]; z[k] = v->sz[n]; iw[k] = v->iw[n];
        }
    }
}

/* Edge a->b is top or left (y down, clockwise triangle): it owns the pixel
 * centres lying exactly on it. */
static int top_left(int32_t dx, int32_t dy) { return dy < 0 || (dy == 0 && dx > 0); }

int dsp__raster_setup_triangle(const int32_t xin[3], const int32_t yin[3], const float z[3],
                               const float iw[3], int rx0, int ry0, int rx1, int ry1,
                               dsp__raster_setup *s)
{
    int64_t area = dsp__area2(xin, yin);
    if (area == 0) return 0;
    /* Both faces are drawn: make the triangle clockwise on screen, and
     * remember to give the weights back in index order. */
    int sw = area < 0, o1 = sw ? 2 : 1, o2 = sw ? 1 : 2;
    int32_t x[3] = {xin[0], xin[o1], xin[o2]}, y[3] = {yin[0], yin[o1], yin[o2]};
    s->swapped = sw;
    if (sw) area = -area;

    int box[4];
    dsp__pixel_box(x, y, box);
    s->px0 = box[0] > rx0 ? box[0] : rx0;
    s->py0 = box[1] > ry0 ? box[1] : ry0;
    s->px1 = box[2] < rx1 ? box[2] : rx1;
    s->py1 = box[3] < ry1 ? box[3] : ry1;
    if (s->px0 > s->px1 || s->py0 > s->py1) return 0;

    /* E_k(p) = (b.x-a.x)(p.y-a.y) - (b.y-a.y)(p.x-a.x), a, b = vertices
     * k+1, k+2; its value over the area is the screen weight of vertex k. */
    const int32_t half = DSP__SUBPIXEL / 2;
    int32_t cx = s->px0 * DSP__SUBPIXEL + half, cy = s->py0 * DSP__SUBPIXEL + half;
    for (int k = 0; k < 3; k++) {
        int a = (k + 1) % 3, b = (k + 2) % 3;
        int32_t dx = x[b] - x[a], dy = y[b] - y[a];
        s->bias[k] = top_left(dx, dy) ? 0 : 1;
        s->e_row[k] = (int64_t)dx * (cy - y[a]) - (int64_t)dy * (cx - x[a]) - s->bias[k];
        s->step_x[k] = -(int64_t)dy * DSP__SUBPIXEL;
        s->step_y[k] = (int64_t)dx * DSP__SUBPIXEL;
    }
    s->inv_area = 1.0f / (float)area;
    s->z0 = z[0];
    s->dz1 = z[o1] - z[0];
    s->dz2 = z[o2] - z[0];
    s->iw[0] = iw[0]; s->iw[1] = iw[o1]; s->iw[2] = iw[o2];
    return 1;
}

typedef struct frag_ctx {
    const dsp__frame *f;
    dsp__vis *vis;
    uint32_t item;
    uint16_t job;
    float u[3], v[3];   /* texture coordinates, index order (mask only) */
} frag_ctx;

/* One fragment: depth LESS, then the mask, then the visibility buffer. */
static inline void fragment(const dsp__raster_setup *s, frag_ctx *c, int p, int64_t e0, int64_t e1,
                            int64_t e2)
{
    float w0 = (float)(e0 + s->bias[0]), w1 = (float)(e1 + s->bias[1]), w2 = (float)(e2 + s->bias[2]);
    float z = s->z0 + (w1 * s->dz1 + w2 * s->dz2) * s->inv_area;
    dsp__vis *vis = c->vis;
    if (!(z < vis->z[p])) return;
    float q0 = w0 * s->iw[0], q1 = w1 * s->iw[1], q2 = w2 * s->iw[2];
    float r = 1.0f / (q0 + q1 + q2);
    float b1 = (s->swapped ? q2 : q1) * r, b2 = (s->swapped ? q1 : q2) * r;
    if (c->f->logo_masks) {
        const dsp_image *logo = c->f->logo;
        float tu = dsp__interp(c->u, b1, b2), tv = dsp__interp(c->v, b1, b2);
        float a = dsp__sample_channel_clamp(logo, 3, tu * logo->width - 0.5f, tv * logo->height - 0.5f);
        if (!(a > c->f->cutoff)) return;
    }
    vis->z[p] = z;
    vis->b1[p] = b1;
    vis->b2[p] = b2;
    vis->item[p] = c->item;
    vis->job[p] = c->job;
}

#define DSP__RASTER_NAME raster_visibility
#define DSP__RASTER_ARGS frag_ctx *c
#define DSP__RASTER_FRAGMENT fragment(s, c, p, e0, e1, e2)
#include "raster/raster_loop.h"

void dsp__raster_tile(const dsp__frame *f, const dsp__verts *v, const uint32_t *idx,
                      const dsp__binjob *jobs, int njobs, int tile, dsp__vis *vis)
{
    int tx0 = (tile % f->tiles_x) * DSP__TILE, ty0 = (tile / f->tiles_x) * DSP__TILE;
    int tx1 = tx0 + DSP__TILE - 1 < f->width - 1 ? tx0 + DSP__TILE - 1 : f->width - 1;
    int ty1 = ty0 + DSP__TILE - 1 < f->height - 1 ? ty0 + DSP__TILE - 1 : f->height - 1;
    for (int p = 0; p < DSP__TILE * DSP__TILE; p++) vis->z[p] = 1.0f;
    memset(vis->job, 0xff, sizeof vis->job);
    frag_ctx c = {f, vis, 0, 0, {0, 0, 0}, {0, 0, 0}};
    for (int j = 0; j < njobs; j++) {
        const dsp__bin *b = &jobs[j].bins[tile];
        c.job = (uint16_t)j;
        for (uint32_t k = 0; k < b->count; k++) {
            int32_t x[3], y[3];
            float z[3], iw[3];
            dsp__raster_setup s;
            c.item = b->items[k];
            dsp__raster_load(v, idx, &jobs[j], c.item, x, y, z, iw);
            if (!dsp__raster_setup_triangle(x, y, z, iw, tx0, ty0, tx1, ty1, &s)) continue;
            if (f->logo_masks) {
                dsp__tri_attr(v, idx, &jobs[j], c.item, DSP__A_U, c.u);
                dsp__tri_attr(v, idx, &jobs[j], c.item, DSP__A_V, c.v);
            }
            raster_visibility(&s, tx0, ty0, &c);
        }
    }
}
