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
    /* the group's triangles, lane by lane: whether the mask tests their
     * fragments (DSP__MASK_TEST), and their logo texel coordinates, vertex
     * 0's, then 1's and 2's minus 0's (in the context: behind pointers each
     * would be reloaded after every store to vis) */
    int test_mask[DSP__SETUP_W];
    float uv[3][2][DSP__SETUP_W];
    float logo_w, logo_h;
} frag_ctx;

/* fragments8() for 8-lane blocks; fragments16() for 8 x 2 ones, in the
 * AVX-512 build only (one register: 1080p 8.9 -> 8.6 ms, 4K 26.6 -> 24.4;
 * as two AVX2 registers 10.2 -> 16 ms) */
#define DSP__FRAG_W 8
#include "raster/fragment.h"
#if defined(__AVX512F__)
#define DSP__FRAG_W 16
#include "raster/fragment.h"
#endif

/* Per group: its triangles' mask classes, and their logo texel coordinates
 * (pipeline.h's DSP__A_U, V) all lanes at once. */
static inline void group(frag_ctx *c, const float *const uv[][3], const dsp__binjob *job, const uint32_t *items,
                         int n)
{
    for (int l = 0; l < n; l++) {
        const uint32_t item = items[l];
        c->test_mask[l] = (item & DSP__ITEM_CLIPPED ? job->ctris[item & ~DSP__ITEM_CLIPPED].mask_class
                                                    : c->f->tri_class[item]) == DSP__MASK_TEST;
    }
    dsp__sf u[3], v[3];
    for (int k = 0; k < 3; k++) dsp__uv_fields(uv, n, k, &u[k], &v[k]);
    const dsp__sf d[3][2] = {{u[0] * c->logo_w - 0.5f, v[0] * c->logo_h - 0.5f},
                             {(u[1] - u[0]) * c->logo_w, (v[1] - v[0]) * c->logo_h},
                             {(u[2] - u[0]) * c->logo_w, (v[2] - v[0]) * c->logo_h}};
    memcpy(c->uv, d, sizeof d);
}

#define DSP__RASTER_NAME raster_visibility
#define DSP__RASTER_CTX frag_ctx *
#define DSP__RASTER_GROUP group
#define DSP__RASTER_FRAGMENT fragments8
#if defined(__AVX512F__)
#define DSP__RASTER_FRAGMENT16 fragments16
#endif
#include "raster/raster_loop.h"

void DSP__KERNEL(dsp__raster_tile)(const dsp__frame *f, const dsp__verts *v, const uint32_t *idx,
                                   const dsp__binjob *jobs, int njobs, int tile, dsp__vis *vis)
{
    vis->covered = 0;
    uint32_t items = 0;
    for (int j = 0; j < njobs; j++) items += jobs[j].bins[tile].count;
    if (!items) return;   /* nothing here: shade.c fills the background without reading z */
    for (int p = 0; p < DSP__TILE * DSP__TILE; p++) vis->z[p] = 1.0f;
    frag_ctx c = {.f = f, .vis = vis, .logo_w = (float)f->logo->width, .logo_h = (float)f->logo->height};
    raster_visibility(f, v, idx, jobs, njobs, tile, &c);
}
