/* blocks.h - template of raster_loop.h's loops over a small triangle's
 * blocks for one block width, DSP__BLOCK_W = 8 lanes (8 x 1 blocks with
 * h = 4, 4 x 2 with h = DSP__TILE) or 16 (8 x 2, h = DSP__TILE), calling
 * DSP__RASTER_FRAGMENT or DSP__RASTER_FRAGMENT16 for each block with a
 * covered centre; h is theirs, the offset of the block's second half. The
 * block's shape follows from the width and h, which the callers pass as
 * constants: each copy's lane patterns fold, and the visibility buffer's
 * loads and stores take one path. Defines <name>_blocks<W>(); include from
 * raster_loop.h. */
#define DSP__BU DSP__CAT(DSP__CAT(v, DSP__BLOCK_W), u)
#define DSP__BI DSP__CAT(DSP__CAT(v, DSP__BLOCK_W), i)
#define DSP__BF DSP__CAT(DSP__CAT(v, DSP__BLOCK_W), f)
#if DSP__BLOCK_W == 16
#define DSP__BFRAGMENT DSP__RASTER_FRAGMENT16
#define DSP__BIOTA {0, 1, 2, 3, 4, 5, 6, 7, 8, 9, 10, 11, 12, 13, 14, 15}
#else
#define DSP__BFRAGMENT DSP__RASTER_FRAGMENT
#define DSP__BIOTA {0, 1, 2, 3, 4, 5, 6, 7}
#endif

/* Blocks go column by column (a triangle's pixels are disjoint, so the
 * order within one does not matter); most triangles have one column. */
static inline __attribute__((always_inline)) void DSP__CAT(DSP__CAT(DSP__RASTER_NAME, _blocks), DSP__BLOCK_W)(
    const dsp__setup *S, int l, const dsp__blocks *b, int tx0, int ty0, const int h, DSP__RASTER_CTX ctx)
{
    /* bw lanes a row (8 but in a 4 x 2 block), bh rows */
    const int bw = DSP__BLOCK_W == 16 || h == 4 ? 8 : 4, bh = DSP__BLOCK_W / bw;
    const DSP__BI iota = DSP__BIOTA, lx = iota & (bw - 1), ly = iota >> (bw == 8 ? 3 : 2);
    const DSP__BF fx = __builtin_convertvector(lx, DSP__BF), fy = __builtin_convertvector(ly, DSP__BF);
    /* Edge values in uint32 lanes, read as int32 for the sign: they stay
     * in int32 range (setup.h), and unsigned arithmetic sidesteps a GCC 12
     * miscompile of signed vector adds in these loops under
     * -fsanitize=signed-integer-overflow (the CI's UBSan build). */
    const uint32_t sx0 = (uint32_t)S->sx[0][l], sx1 = (uint32_t)S->sx[1][l], sx2 = (uint32_t)S->sx[2][l];
    const uint32_t sy0 = (uint32_t)S->sy[0][l], sy1 = (uint32_t)S->sy[1][l], sy2 = (uint32_t)S->sy[2][l];
    const DSP__BU ux = (DSP__BU)(lx + b->ox0), uy = (DSP__BU)ly;
    DSP__BU c0 = (uint32_t)S->e[0][l] + ux * sx0 + uy * sy0;
    DSP__BU c1 = (uint32_t)S->e[1][l] + ux * sx1 + uy * sy1;
    DSP__BU c2 = (uint32_t)S->e[2][l] + ux * sx2 + uy * sy2;
    const int p0 = (b->py0 - ty0) * DSP__TILE + b->px0 - tx0, prow = bh * DSP__TILE;
    if (b->nx - b->ox0 < bw && b->ny < bh) {   /* one block (most triangles at 640 x 480) */
        const int ox = b->ox0;
        DSP__BI in = ((DSP__BI)(c0 | c1 | c2) >= 0) & (lx + ox <= b->last);
        if (DSP__CAT(DSP__BI, _any)(in)) DSP__BFRAGMENT(ctx, S, l, in, p0 + ox, h, fx + (float)ox, fy);
        return;
    }
    const uint32_t dy0 = (uint32_t)bh * sy0, dy1 = (uint32_t)bh * sy1, dy2 = (uint32_t)bh * sy2;
    for (int ox = b->ox0; ox <= b->nx; ox += bw) {
        DSP__BU e0 = c0, e1 = c1, e2 = c2;
        const DSP__BI cols = lx + ox <= b->last;
        const DSP__BF x = fx + (float)ox;
        int p = p0 + ox;
        for (int oy = 0; oy <= b->ny; oy += bh, p += prow) {
            DSP__BI in = ((DSP__BI)(e0 | e1 | e2) >= 0) & cols;
            if (DSP__CAT(DSP__BI, _any)(in)) DSP__BFRAGMENT(ctx, S, l, in, p, h, x, fy + (float)oy);
            e0 += dy0; e1 += dy1; e2 += dy2;
        }
        c0 += (uint32_t)bw * sx0; c1 += (uint32_t)bw * sx1; c2 += (uint32_t)bw * sx2;
    }
}

#undef DSP__BU
#undef DSP__BI
#undef DSP__BF
#undef DSP__BFRAGMENT
#undef DSP__BIOTA
#undef DSP__BLOCK_W
