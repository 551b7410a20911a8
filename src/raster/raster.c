/* raster.c - tile rasterization: for each triangle binned to a tile (in SPEC
 * order), coverage from setup.h's integer edge functions (top-left fill
 * rule) through the block loop of raster_loop.h, screen-linear depth with
 * test LESS, then the logo mask (a fragment whose logo alpha <= cutoff is
 * discarded before it can write depth). Survivors write depth and their
 * perspective-correct attributes to the visibility buffer; colour is
 * computed afterwards, once per pixel, by shade.c. A kernel: built portable,
 * for AVX2 and for AVX-512 (pipeline.h). */
#include <string.h>

#include "core/simd.h"
#include "raster/setup.h"

typedef struct frag_ctx {
    const dsp__frame *f;
    dsp__vis *vis;
    int test_mask;                 /* DSP__MASK_TEST: sample alpha per fragment */
    float uv[3][2];                /* the vertices' texture coordinates, copied: through pointers
                                    * each would be reloaded after every store to vis */
} frag_ctx;

/* Attribute k of triangle lane l at perspective weights b0, b1, b2: R and
 * F from the setup (pipeline.h's DSP__RV_ATTR first), u and v copied. */
static inline v8f attribute(const frag_ctx *c, const dsp__setup8 *S, int l, int k, v8f b0, v8f b1, v8f b2)
{
    if (k < DSP__RV_ATTR) return b0 * S->attr[0][k][l] + b1 * S->attr[1][k][l] + b2 * S->attr[2][k][l];
    k -= DSP__RV_ATTR;
    return b0 * c->uv[0][k] + b1 * c->uv[1][k] + b2 * c->uv[2][k];
}

/* The logo's alpha at texture coordinates (u, v), bilinear, clamped. */
static inline float logo_alpha(const dsp_image *logo, float u, float v)
{
    return dsp__sample(logo, u * (float)logo->width - 0.5f, v * (float)logo->height - 0.5f, DSP__CLAMP,
                       DSP__CLAMP)[3];
}

/* The covered lanes `in` of one block: depth LESS, then the mask, then the
 * visibility buffer. */
static inline __attribute__((always_inline)) void fragments(const frag_ctx *c, const dsp__setup8 *S, int l, v8i in, int p, int h, v8f x, v8f y)
{
    dsp__vis *vis = c->vis;
    v8f z = S->zc[l] + S->zdx[l] * x + S->zdy[l] * y;   /* no division before the depth test */
    v8f zold = v8f_load2(vis->z + p, h);
    v8i pass = in & (z < zold);   /* rarely empty: no branch, which would be hard to predict */
    /* Screen-space weights. A pixel that snapping adds at an edge may have a
     * weight slightly below 0: depth extrapolates by a hair there, the
     * attributes use weights clamped to >= 0. */
    v8f w1 = S->w1c[l] + S->w1dx[l] * x + S->w1dy[l] * y, w2 = S->w2c[l] + S->w2dx[l] * x + S->w2dy[l] * y;
    v8f w0 = v8f_max0(1.0f - w1 - w2);
    w1 = v8f_max0(w1);
    w2 = v8f_max0(w2);
    v8f q0 = w0 * S->iw[0][l], q1 = w1 * S->iw[1][l], q2 = w2 * S->iw[2][l];
    v8f r = 1.0f / (q0 + q1 + q2);
    v8f b0 = q0 * r, b1 = q1 * r, b2 = q2 * r;
    if (c->test_mask) {
        const dsp__frame *f = c->f;
        v8f u = attribute(c, S, l, DSP__A_U, b0, b1, b2), v = attribute(c, S, l, DSP__A_V, b0, b1, b2);
        for (int i = 0; i < 8; i++)
            if (pass[i] && !(logo_alpha(f->logo, u[i], v[i]) > f->cutoff)) pass[i] = 0;
    }
    v8f_store2_masked(vis->z + p, h, pass, z);
    for (int k = 0; k < DSP__NATTR; k++) {
        v8f_store2_masked(vis->attr[k] + p, h, pass, attribute(c, S, l, k, b0, b1, b2));
    }
    vis->covered = 1;
}

/* Per triangle: its texture coordinates and whether the mask tests each
 * fragment. */
static inline void triangle(frag_ctx *c, const dsp__rvert *const t[3], const float *const uv[3],
                            const dsp__binjob *job, uint32_t item)
{
    (void)t;
    for (int k = 0; k < 3; k++) memcpy(c->uv[k], uv[k], sizeof c->uv[k]);
    c->test_mask = (item & DSP__ITEM_CLIPPED ? job->ctris[item & ~DSP__ITEM_CLIPPED].mask_class
                                             : c->f->tri_class[item]) == DSP__MASK_TEST;
}

#define DSP__RASTER_NAME raster_visibility
#define DSP__RASTER_CTX frag_ctx *
#define DSP__RASTER_TRIANGLE triangle
#define DSP__RASTER_FRAGMENT fragments
#include "raster/raster_loop.h"

void DSP__KERNEL(dsp__raster_tile)(const dsp__frame *f, const dsp__verts *v, const uint32_t *idx,
                                   const dsp__binjob *jobs, int njobs, int tile, dsp__vis *vis)
{
    vis->covered = 0;
    uint32_t items = 0;
    for (int j = 0; j < njobs; j++) items += jobs[j].bins[tile].count;
    if (!items) return;   /* nothing here: shade.c fills the background without reading z */
    for (int p = 0; p < DSP__TILE * DSP__TILE; p++) vis->z[p] = 1.0f;
    frag_ctx c = {.f = f, .vis = vis};
    raster_visibility(f, v, idx, jobs, njobs, tile, &c);
}
