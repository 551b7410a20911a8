/* bin.c - setup and binning: rejects triangles outside the view, clips the
 * rest against the near and far planes and the guard band (SPEC 4), and
 * appends each triangle to the bin of every 64x64 tile its pixel bounding box
 * touches; a triangle whose three vertices lie in one tile goes there by
 * their codes alone (pipeline.h). Edge functions are not set up here: most
 * triangles cover a few pixels of one tile, so the rasterizer derives them
 * from the three vertices when it meets the triangle, and bins stay 4 bytes
 * a triangle. */
#include <stdlib.h>
#include <string.h>

#include "pipeline.h"

int dsp__binjob_reserve(dsp__binjob *job, int ntiles)
{
    if (job->cap_bins < ntiles) {
        dsp__bin *b = realloc(job->bins, (size_t)ntiles * sizeof *b);
        if (!b) return 0;
        memset(b + job->cap_bins, 0, (size_t)(ntiles - job->cap_bins) * sizeof *b);
        job->bins = b;
        job->cap_bins = ntiles;
    }
    job->nbins = ntiles;
    return 1;
}

void dsp__binjob_free(dsp__binjob *job)
{
    for (int t = 0; t < job->cap_bins; t++) free(job->bins[t].items);
    free(job->bins);
    free(job->ctris);
    memset(job, 0, sizeof *job);
}

static void push(dsp__binjob *job, int tile, uint32_t item)
{
    dsp__bin *b = &job->bins[tile];
    if (b->count == b->cap) {
        uint32_t cap = b->cap ? b->cap * 2 : 256;
        uint32_t *p = realloc(b->items, (size_t)cap * sizeof *p);
        if (!p) { job->nomem = 1; return; }
        b->items = p;
        b->cap = cap;
    }
    b->items[b->count++] = item;
}

/* Bins a triangle by the pixel centres its bounding box can cover. A
 * zero-area triangle is binned all the same: the rasterizer's setup drops
 * it, and here the test would cost more than it saves. */
static void bin_triangle(dsp__binjob *job, const dsp__frame *f, const int32_t x[3],
                         const int32_t y[3], uint32_t item)
{
    int box[4];
    dsp__pixel_box(x, y, box);
    int px0 = box[0] > 0 ? box[0] : 0, py0 = box[1] > 0 ? box[1] : 0;
    int px1 = box[2] < f->width - 1 ? box[2] : f->width - 1;
    int py1 = box[3] < f->height - 1 ? box[3] : f->height - 1;
    if (px0 > px1 || py0 > py1) return;
    int tx0 = px0 >> DSP__TILE_SHIFT, tx1 = px1 >> DSP__TILE_SHIFT;
    int ty0 = py0 >> DSP__TILE_SHIFT, ty1 = py1 >> DSP__TILE_SHIFT;
    if (tx0 == tx1 && ty0 == ty1) {   /* most triangles: one tile */
        push(job, ty0 * f->tiles_x + tx0, item);
        return;
    }
    for (int ty = ty0; ty <= ty1; ty++)
        for (int tx = tx0; tx <= tx1; tx++) push(job, ty * f->tiles_x + tx, item);
}

/* ---- clipping ------------------------------------------------------------ */

/* A polygon vertex while clipping: clip position, attributes, and which of
 * the triangle's vertices it is (-1: made by clipping). */
enum { CV_X, CV_Y, CV_Z, CV_W, CV_ATTR, CV_SRC = CV_ATTR + DSP__NATTR, CV_N };
#define MAX_POLY (3 + 6)

static float plane_dist(const float *p, int plane, const dsp__frame *f)
{
    switch (plane) {
    case 0: return p[CV_Z] + p[CV_W];
    case 1: return p[CV_W] - p[CV_Z];
    case 2: return p[CV_X] + f->guard_x * p[CV_W];
    case 3: return f->guard_x * p[CV_W] - p[CV_X];
    case 4: return p[CV_Y] + f->guard_y * p[CV_W];
    default: return f->guard_y * p[CV_W] - p[CV_Y];
    }
}

/* Sutherland-Hodgman against one plane; returns the new vertex count. */
static int clip_plane(float in[][CV_N], int n, float out[][CV_N], int plane, const dsp__frame *f)
{
    int m = 0;
    for (int i = 0; i < n; i++) {
        const float *a = in[i], *b = in[(i + 1) % n];
        float da = plane_dist(a, plane, f), db = plane_dist(b, plane, f);
        if (da >= 0.0f) memcpy(out[m++], a, sizeof(float) * CV_N);
        if ((da >= 0.0f) != (db >= 0.0f)) {
            float t = da / (da - db);
            for (int k = 0; k < CV_N; k++) out[m][k] = a[k] + (b[k] - a[k]) * t;
            out[m][CV_SRC] = -1.0f;
            m++;
        }
    }
    return m;
}

static int push_ctri(dsp__binjob *job, const dsp__rvert *const v[3], const float *const uv[3], uint8_t mask_class)
{
    if (job->nctris == job->cap_ctris) {
        uint32_t cap = job->cap_ctris ? job->cap_ctris * 2 : 64;
        /* aligned as dsp__rvert asks (64 bytes), which realloc does not promise */
        dsp__ctri *p = aligned_alloc(_Alignof(dsp__ctri), (size_t)cap * sizeof *p);
        if (!p) { job->nomem = 1; return -1; }
        if (job->nctris) memcpy(p, job->ctris, (size_t)job->nctris * sizeof *p);
        free(job->ctris);
        job->ctris = p;
        job->cap_ctris = cap;
    }
    dsp__ctri *t = &job->ctris[job->nctris];
    for (int k = 0; k < 3; k++) {
        t->v[k] = *v[k];
        t->uv[k][0] = uv[k][0];
        t->uv[k][1] = uv[k][1];
    }
    t->mask_class = mask_class;
    return (int)job->nctris++;
}

static void clip_and_bin(dsp__binjob *job, const dsp__verts *v, const uint32_t *tri,
                         unsigned planes, uint8_t mask_class, const dsp__frame *f)
{
    float buf[2][MAX_POLY][CV_N];
    int n = 3, cur = 0;
    for (int k = 0; k < 3; k++) {
        /* The vertex stage keeps the clip position of the vertices that
         * need clipping; the others' is rebuilt from the window position
         * (for the plane distances and the new vertices only: the polygon
         * keeps their records as they are, so edges shared with unclipped
         * triangles stay watertight). */
        const dsp__rvert *r = &v->rv[tri[k]];
        const float *c = v->clip[tri[k]], w = 1.0f / r->iw;
        const int kept = (v->code[tri[k]] & DSP__OUT_CLIP) != 0;
        buf[0][k][CV_SRC] = (float)k;
        buf[0][k][CV_X] = kept ? c[0] : (r->wx / (0.5f * (float)f->width) - 1.0f) * w;
        buf[0][k][CV_Y] = kept ? c[1] : (1.0f - r->wy / (0.5f * (float)f->height)) * w;
        buf[0][k][CV_Z] = kept ? c[2] : (2.0f * r->z - 1.0f) * w;
        buf[0][k][CV_W] = kept ? c[3] : w;
        for (int a = 0; a < DSP__RV_ATTR; a++) buf[0][k][CV_ATTR + a] = r->attr[a];
        for (int a = 0; a < 2; a++) buf[0][k][CV_ATTR + DSP__A_U + a] = v->uv[2 * (size_t)tri[k] + a];
    }
    for (int plane = 0; plane < 6 && n >= 3; plane++) {
        if (!(planes & (1u << plane))) continue;
        n = clip_plane(buf[cur], n, buf[cur ^ 1], plane, f);
        cur ^= 1;
    }
    if (n < 3) return;
    dsp__rvert cv[MAX_POLY];
    int32_t sx[MAX_POLY], sy[MAX_POLY];
    for (int k = 0; k < n; k++) {
        const float *p = buf[cur][k];
        if (p[CV_SRC] >= 0.0f) {
            cv[k] = v->rv[tri[(int)p[CV_SRC]]];
        } else {
            dsp__to_window(f, p[CV_X], p[CV_Y], p[CV_Z], p[CV_W], &cv[k]);
            memcpy(cv[k].attr, p + CV_ATTR, sizeof cv[k].attr);
        }
        sx[k] = dsp__snap(cv[k].wx);
        sy[k] = dsp__snap(cv[k].wy);
    }
    for (int k = 1; k + 1 < n; k++) {
        int32_t x[3] = {sx[0], sx[k], sx[k + 1]}, y[3] = {sy[0], sy[k], sy[k + 1]};
        if (dsp__area2(x, y) == 0) continue;   /* before it takes a slot in ctris */
        const dsp__rvert *const tv[3] = {&cv[0], &cv[k], &cv[k + 1]};
        const float *const tuv[3] = {buf[cur][0] + CV_ATTR + DSP__A_U, buf[cur][k] + CV_ATTR + DSP__A_U,
                                     buf[cur][k + 1] + CV_ATTR + DSP__A_U};
        int id = push_ctri(job, tv, tuv, mask_class);
        if (id >= 0) bin_triangle(job, f, x, y, DSP__ITEM_CLIPPED | (uint32_t)id);
    }
}

void dsp__bin_triangles(dsp__binjob *job, const dsp__verts *v, const uint32_t *idx,
                        const dsp__frame *f)
{
    for (int t = 0; t < job->nbins; t++) job->bins[t].count = 0;
    job->nctris = 0;
    job->nomem = 0;
    for (uint32_t t = job->tri_begin; t < job->tri_end; t++) {
        if (f->tri_class[t] == DSP__MASK_DISCARD) continue;   /* the logo masks it all */
        const uint32_t *tri = idx + 3 * (size_t)t;
        const uint32_t c0 = v->code[tri[0]], c1 = v->code[tri[1]], c2 = v->code[tri[2]];
        const uint32_t tile = c0 >> DSP__CODE_TILE_SHIFT, outside = (1u << DSP__CODE_TILE_SHIFT) - 1;
        if (c0 & c1 & c2 & outside) continue;        /* all outside one plane */
        if (tile && tile == c1 >> DSP__CODE_TILE_SHIFT && tile == c2 >> DSP__CODE_TILE_SHIFT) {
            push(job, (int)tile - 1, t);             /* in one tile (pipeline.h) */
            continue;
        }
        unsigned any = (c0 | c1 | c2) & DSP__OUT_CLIP;
        if (any) {
            clip_and_bin(job, v, tri, any, f->tri_class[t], f);
            continue;
        }
        const dsp__rvert *a = &v->rv[tri[0]], *b = &v->rv[tri[1]], *c = &v->rv[tri[2]];
        int32_t x[3] = {dsp__snap(a->wx), dsp__snap(b->wx), dsp__snap(c->wx)};
        int32_t y[3] = {dsp__snap(a->wy), dsp__snap(b->wy), dsp__snap(c->wy)};
        bin_triangle(job, f, x, y, t);
    }
}
