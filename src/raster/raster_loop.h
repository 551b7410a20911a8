/* raster_loop.h - template of a tile's rasterization loop: the tile's bins
 * in SPEC order, setup DSP__SETUP_W triangles at a time (setup.h), and
 * coverage, eight or sixteen pixel centres (lanes) at a time. Include
 * after defining four names (the template passes everything they use as
 * arguments):
 *   DSP__RASTER_NAME      the function's name
 *   DSP__RASTER_CTX       the type of its last parameter, ctx
 *   DSP__RASTER_GROUP     a function called after each group's setup:
 *                           void (DSP__RASTER_CTX ctx, const float *const uv[][3],
 *                                 const dsp__binjob *job, const uint32_t *items, int n)
 *                         for triangles l < n (lane l of the setup): uv[l],
 *                         their vertices' texture coordinates, items[l], their
 *                         bin items in job
 *   DSP__RASTER_FRAGMENT  a function called for each block with a covered
 *                         centre:
 *                           void (DSP__RASTER_CTX ctx, const dsp__setup *S, int l,
 *                                 v8i in, int p, int h, v8f x, v8f y)
 *                         S, l: the setup and its lane (setup.h); in: the
 *                         covered lanes; p: tile index of lane 0 (lanes 0-3
 *                         are at p + 0..3, lanes 4-7 at p + h + 0..3); x, y:
 *                         each lane's pixel minus (px0, py0)
 * and optionally
 *   DSP__RASTER_FRAGMENT16  the same for 8 x 2 blocks, sixteen lanes:
 *                           void (DSP__RASTER_CTX ctx, const dsp__setup *S, int l,
 *                                 v16i in, int p, int h, v16f x, v16f y)
 *                         lanes 0-7 at p + 0..7, lanes 8-15 at p + h + 0..7
 * raster.c instantiates the visibility-buffer variant, the tests a +1
 * counter, so both run the same setup and coverage code.
 *
 * Blocks are 8 x 1 pixels, or 4 x 2 (two 2x2 quads) when the triangle's
 * pixels fit one column of four: most grid triangles span 2 to 5 pixels a
 * side. With DSP__RASTER_FRAGMENT16 (the AVX-512 build: one register), a
 * triangle wider than that and more than a row tall has 8 x 2 blocks: at
 * 1080p the blocks with a covered centre are 64% as many (59% at 4K, 75%
 * at 720p). Columns start at multiples of 4, so every block reads and
 * writes the visibility buffer in the same aligned runs of four floats,
 * and a load finds an earlier triangle's store at its exact address
 * (store-to-load forwarding; runs overlapping by a few floats would stall
 * it).
 *
 * Lanes outside the triangle's pixel box fail an edge test: a centre outside
 * a triangle's bounding box is outside the triangle. Where the box was cut
 * by the tile, lanes may fall in the visibility buffer's spare row or past
 * the screen's edge, which nothing reads; only lanes past the tile's right
 * edge (which would wrap to the next row) are masked off.
 *
 * Edges of small triangles (setup.h) are int32 lanes; others, up to the
 * guard band, have values below 2^50 (pipeline.h bounds them by 2^49, a lane
 * is at most 16 pixels, 16 * 2^32, past the box), exact in double lanes. */
#define DSP__BLOCK_W 8
#include "raster/blocks.h"
#if defined(DSP__RASTER_FRAGMENT16)
#define DSP__BLOCK_W 16
#include "raster/blocks.h"
#endif

/* A small triangle's blocks, with their shape a constant in each copy of
 * blocks.h's loops: no test of it in each block (2% at 720p to 4K). */
static void DSP__CAT(DSP__RASTER_NAME, _small)(const dsp__setup *S, int l, int tx0, int ty0, DSP__RASTER_CTX ctx)
{
    dsp__blocks b;
    dsp__blocks_init(&b, S, l, tx0);
#if defined(DSP__RASTER_FRAGMENT16)
    if (b.h == 4 && b.ny > 0) {   /* more than a row tall */
        DSP__CAT(DSP__RASTER_NAME, _blocks16)(S, l, &b, tx0, ty0, DSP__TILE, ctx);   /* 8 x 2 */
        return;
    }
#endif
    if (b.h == 4) DSP__CAT(DSP__RASTER_NAME, _blocks8)(S, l, &b, tx0, ty0, 4, ctx);   /* 8 x 1 */
    else DSP__CAT(DSP__RASTER_NAME, _blocks8)(S, l, &b, tx0, ty0, DSP__TILE, ctx);   /* 4 x 2 */
}

static void DSP__CAT(DSP__RASTER_NAME, _large)(const dsp__setup *S, int l, const dsp__edges64 *E, int tx0, int ty0,
                                               DSP__RASTER_CTX ctx)
{
    dsp__blocks b;
    dsp__blocks_init(&b, S, l, tx0);
    /* lanes 0-3 (_l) lie in the block's first row, lanes 4-7 (_h) may not */
    const v4d xl = __builtin_convertvector(__builtin_shufflevector(b.lx, b.lx, 0, 1, 2, 3), v4d) + b.ox0;
    const v4d xh = __builtin_convertvector(__builtin_shufflevector(b.lx, b.lx, 4, 5, 6, 7), v4d) + b.ox0;
    const v4d yh = __builtin_convertvector(__builtin_shufflevector(b.ly, b.ly, 4, 5, 6, 7), v4d);
    const double sx0 = (double)E->sx[0], sx1 = (double)E->sx[1], sx2 = (double)E->sx[2];
    const double sy0 = (double)E->sy[0], sy1 = (double)E->sy[1], sy2 = (double)E->sy[2];
    v4d c0l = (double)E->e[0] + xl * sx0, c0h = (double)E->e[0] + xh * sx0 + yh * sy0;
    v4d c1l = (double)E->e[1] + xl * sx1, c1h = (double)E->e[1] + xh * sx1 + yh * sy1;
    v4d c2l = (double)E->e[2] + xl * sx2, c2h = (double)E->e[2] + xh * sx2 + yh * sy2;
    const int p0 = (b.py0 - ty0) * DSP__TILE + b.px0 - tx0, h = b.h, prow = b.bh * DSP__TILE;
    for (int ox = b.ox0; ox <= b.nx; ox += b.bw) {
        v4d e0l = c0l, e1l = c1l, e2l = c2l, e0h = c0h, e1h = c1h, e2h = c2h;
        const v8i cols = b.lx + ox <= b.last;
        const v8f x = b.fx + (float)ox;
        int p = p0 + ox;
        for (int oy = 0; oy <= b.ny; oy += b.bh, p += prow) {
            v8i in = v8i_join((e0l >= 0.0) & (e1l >= 0.0) & (e2l >= 0.0), (e0h >= 0.0) & (e1h >= 0.0) & (e2h >= 0.0)) &
                     cols;
            if (v8i_any(in)) DSP__RASTER_FRAGMENT(ctx, S, l, in, p, h, x, b.fy + (float)oy);
            e0l += b.bh * sy0; e1l += b.bh * sy1; e2l += b.bh * sy2;
            e0h += b.bh * sy0; e1h += b.bh * sy1; e2h += b.bh * sy2;
        }
        c0l += b.bw * sx0; c1l += b.bw * sx1; c2l += b.bw * sx2;
        c0h += b.bw * sx0; c1h += b.bw * sx1; c2h += b.bw * sx2;
    }
}

static void DSP__RASTER_NAME(const dsp__frame *f, const dsp__verts *v, const uint32_t *idx, const dsp__binjob *jobs,
                             int njobs, int tile, DSP__RASTER_CTX ctx)
{
    int tx0 = (tile % f->tiles_x) * DSP__TILE, ty0 = (tile / f->tiles_x) * DSP__TILE;
    int tx1 = tx0 + DSP__TILE - 1 < f->width - 1 ? tx0 + DSP__TILE - 1 : f->width - 1;
    int ty1 = ty0 + DSP__TILE - 1 < f->height - 1 ? ty0 + DSP__TILE - 1 : f->height - 1;
    dsp__edges64 E = {{0}, {0}, {0}};   /* of the current large triangle */
    for (int j = 0; j < njobs; j++) {
        const dsp__binjob *job = &jobs[j];
        const dsp__bin *bin = &job->bins[tile];
        for (uint32_t k0 = 0; k0 < bin->count; k0 += DSP__SETUP_W) {
            int n = bin->count - k0 < DSP__SETUP_W ? (int)(bin->count - k0) : DSP__SETUP_W;
            const dsp__rvert *tris[DSP__SETUP_W][3];
            const float *uvs[DSP__SETUP_W][3];
            for (int l = 0; l < n; l++) dsp__tri_verts(v, idx, job, bin->items[k0 + l], tris[l], uvs[l]);
            dsp__setup S;
            dsp__raster_setup(tris, n, tx0, ty0, tx1, ty1, &S);
            DSP__RASTER_GROUP(ctx, uvs, job, bin->items + k0, n);
            for (int l = 0; l < n; l++) {
                const dsp__rvert *const *t = tris[l];
                if (!S.ok[l] || (S.ok[l] < 0 && !dsp__setup_large(t, tx0, ty0, tx1, ty1, &S, l, &E))) continue;
                if (S.ok[l] > 0) DSP__CAT(DSP__RASTER_NAME, _small)(&S, l, tx0, ty0, ctx);
                else DSP__CAT(DSP__RASTER_NAME, _large)(&S, l, &E, tx0, ty0, ctx);
            }
        }
    }
}
#undef DSP__RASTER_NAME
#undef DSP__RASTER_CTX
#undef DSP__RASTER_FRAGMENT
#undef DSP__RASTER_FRAGMENT16
#undef DSP__RASTER_GROUP
