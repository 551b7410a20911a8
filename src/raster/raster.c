/* raster.c - tile rasterization: for each triangle binned to a tile (in SPEC
 * order), integer edge functions on the 8-bit sub-pixel grid with the
 * top-left fill rule, screen-linear depth with test LESS, then the logo mask
 * (a fragment whose logo alpha <= cutoff is discarded before it can write
 * depth). Survivors go to the visibility buffer as (triangle, perspective
 * weights); colour is computed afterwards, once per pixel, by shade.c. */
#include <string.h>

#include "pipeline.h"

typedef struct setup {
    int32_t x[3], y[3];
    float z[3], iw[3];
} setup;

static void load_triangle(const dsp__verts *v, const uint32_t *idx, const dsp__binjob *job,
                          uint32_t item, setup *s)
{
    if (item & DSP__ITEM_CLIPPED) {
        const dsp__ctri *t = &job->ctris[item & ~DSP__ITEM_CLIPPED];
        for (int k = 0; k < 3; k++) {
            s->x[k] = t->v[k].sx; s->y[k] = t->v[k].sy;
            s->z[k] = t->v[k].sz; s->iw[k] = t->v[k].iw;
        }
    } else {
        const uint32_t *tri = idx + 3 * (size_t)item;
        for (int k = 0; k < 3; k++) {
            uint32_t n = tri[k];
            s->x[k] = v->sx[n]; s->y[k] = v->sy[n];
            s->z[k] = v->sz[n]; s->iw[k] = v->iw[n];
        }
    }
}

/* Edge a->b is top or left (y down, clockwise triangle): it owns the pixel
 * centres lying exactly on it. */
static int top_left(int32_t dx, int32_t dy) { return dy < 0 || (dy == 0 && dx > 0); }

static void raster_triangle(const dsp__frame *f, const dsp__verts *v, const uint32_t *idx,
                            const dsp__binjob *job, int jobno, uint32_t item, int tx, int ty,
                            dsp__vis *vis)
{
    setup s;
    load_triangle(v, idx, job, item, &s);
    int64_t area = dsp__area2(s.x, s.y);
    if (area == 0) return;
    /* Both faces are drawn: make the triangle clockwise, and remember to
     * give the weights back in index order. */
    int swapped = area < 0;
    if (swapped) {
        int32_t t;
        float u;
        t = s.x[1]; s.x[1] = s.x[2]; s.x[2] = t;
        t = s.y[1]; s.y[1] = s.y[2]; s.y[2] = t;
        u = s.z[1]; s.z[1] = s.z[2]; s.z[2] = u;
        u = s.iw[1]; s.iw[1] = s.iw[2]; s.iw[2] = u;
        area = -area;
    }
    /* Pixel range: the bounding box's pixel centres inside this tile. */
    const int32_t half = DSP__SUBPIXEL / 2;
    int32_t minx = s.x[0], maxx = s.x[0], miny = s.y[0], maxy = s.y[0];
    for (int k = 1; k < 3; k++) {
        if (s.x[k] < minx) minx = s.x[k];
        if (s.x[k] > maxx) maxx = s.x[k];
        if (s.y[k] < miny) miny = s.y[k];
        if (s.y[k] > maxy) maxy = s.y[k];
    }
    int px0 = (minx - half + DSP__SUBPIXEL - 1) >> DSP__SUBPIXEL_BITS;
    int px1 = (maxx - half) >> DSP__SUBPIXEL_BITS;
    int py0 = (miny - half + DSP__SUBPIXEL - 1) >> DSP__SUBPIXEL_BITS;
    int py1 = (maxy - half) >> DSP__SUBPIXEL_BITS;
    int tx0 = tx * DSP__TILE, ty0 = ty * DSP__TILE;
    int tx1 = tx0 + DSP__TILE - 1, ty1 = ty0 + DSP__TILE - 1;
    if (tx1 > f->width - 1) tx1 = f->width - 1;
    if (ty1 > f->height - 1) ty1 = f->height - 1;
    if (px0 < tx0) px0 = tx0;
    if (py0 < ty0) py0 = ty0;
    if (px1 > tx1) px1 = tx1;
    if (py1 > ty1) py1 = ty1;
    if (px0 > px1 || py0 > py1) return;

    /* Edge k is opposite vertex k: E_k(p) = (b.x-a.x)(p.y-a.y) - (b.y-a.y)(p.x-a.x)
     * for a, b = vertices k+1, k+2. The weight of vertex k is E_k / area. */
    int64_t e_row[3], step_x[3], step_y[3], bias[3];
    int32_t cx = px0 * DSP__SUBPIXEL + half, cy = py0 * DSP__SUBPIXEL + half;
    for (int k = 0; k < 3; k++) {
        int a = (k + 1) % 3, b = (k + 2) % 3;
        int32_t dx = s.x[b] - s.x[a], dy = s.y[b] - s.y[a];
        bias[k] = top_left(dx, dy) ? 0 : 1;
        e_row[k] = (int64_t)dx * (cy - s.y[a]) - (int64_t)dy * (cx - s.x[a]) - bias[k];
        step_x[k] = -(int64_t)dy * DSP__SUBPIXEL;
        step_y[k] = (int64_t)dx * DSP__SUBPIXEL;
    }
    float inv_area = 1.0f / (float)area;
    float dz1 = s.z[1] - s.z[0], dz2 = s.z[2] - s.z[0];
    float u[3] = {0, 0, 0}, vv[3] = {0, 0, 0};
    if (f->logo_masks) {
        dsp__tri_attr(v, idx, job, item, DSP__A_U, u);
        dsp__tri_attr(v, idx, job, item, DSP__A_V, vv);
    }
    for (int py = py0; py <= py1; py++) {
        int64_t e0 = e_row[0], e1 = e_row[1], e2 = e_row[2];
        int row = (py - ty0) * DSP__TILE - tx0;
        for (int px = px0; px <= px1; px++) {
            if ((e0 | e1 | e2) >= 0) {
                float w0 = (float)(e0 + bias[0]), w1 = (float)(e1 + bias[1]), w2 = (float)(e2 + bias[2]);
                float z = s.z[0] + (w1 * dz1 + w2 * dz2) * inv_area;
                int p = row + px;
                if (z < vis->z[p]) {
                    float q0 = w0 * s.iw[0], q1 = w1 * s.iw[1], q2 = w2 * s.iw[2];
                    float r = 1.0f / (q0 + q1 + q2);
                    float b1 = (swapped ? q2 : q1) * r, b2 = (swapped ? q1 : q2) * r;
                    int keep = 1;
                    if (f->logo_masks) {
                        float tu = dsp__interp(u, b1, b2), tv = dsp__interp(vv, b1, b2);
                        float a = dsp__sample_channel_clamp(f->logo, 3, tu * f->logo->width - 0.5f,
                                                            tv * f->logo->height - 0.5f);
                        keep = a > f->cutoff;
                    }
                    if (keep) {
                        vis->z[p] = z;
                        vis->b1[p] = b1;
                        vis->b2[p] = b2;
                        vis->item[p] = item;
                        vis->job[p] = (uint16_t)jobno;
                    }
                }
            }
            e0 += step_x[0]; e1 += step_x[1]; e2 += step_x[2];
        }
        for (int k = 0; k < 3; k++) e_row[k] += step_y[k];
    }
}

void dsp__raster_tile(const dsp__frame *f, const dsp__verts *v, const uint32_t *idx,
                      const dsp__binjob *jobs, int njobs, int tile, dsp__vis *vis)
{
    int tx = tile % f->tiles_x, ty = tile / f->tiles_x;
    for (int p = 0; p < DSP__TILE * DSP__TILE; p++) vis->z[p] = 1.0f;
    memset(vis->job, 0xff, sizeof vis->job);
    for (int j = 0; j < njobs; j++) {
        const dsp__bin *b = &jobs[j].bins[tile];
        for (uint32_t k = 0; k < b->count; k++)
            raster_triangle(f, v, idx, &jobs[j], j, b->items[k], tx, ty, vis);
    }
}
