/* setup.c - triangle setup for the tile rasterizer (setup.h): the pixel box
 * within the tile, the three integer edge functions with their fill-rule
 * bias, and the weight planes used for interpolation. Per triangle, so it
 * is built once; the per-pixel loops are in raster.c. */
#include <math.h>

#include "raster/setup.h"

/* Edge a->b is top or left (y down, clockwise triangle): it owns the pixel
 * centres lying exactly on it. */
static int top_left(int32_t dx, int32_t dy) { return dy < 0 || (dy == 0 && dx > 0); }

/* max - min of three snapped coordinates */
static int32_t span3(const int32_t v[3])
{
    int32_t lo = v[0] < v[1] ? v[0] : v[1], hi = v[0] < v[1] ? v[1] : v[0];
    return (hi > v[2] ? hi : v[2]) - (lo < v[2] ? lo : v[2]);
}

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
    s->small = span3(x) <= DSP__SMALL_SPAN && span3(y) <= DSP__SMALL_SPAN;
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
    float dz1 = t[1]->z - t[0]->z, dz2 = t[2]->z - t[0]->z;
    s->zc = t[0]->z + s->w1c * dz1 + s->w2c * dz2;
    s->zdx = s->w1dx * dz1 + s->w2dx * dz2;
    s->zdy = s->w1dy * dz1 + s->w2dy * dz2;
    for (int k = 0; k < 3; k++) s->iw[k] = t[k]->iw;
    return 1;
}
