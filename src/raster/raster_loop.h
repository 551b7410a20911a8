/* raster_loop.h - template of the coverage loop over one set-up triangle,
 * eight pixel centres (lanes) at a time. Include after defining:
 *   DSP__RASTER_NAME      the function's name
 *   DSP__RASTER_CTX       the type of its last parameter, `ctx`
 *   DSP__RASTER_FRAGMENT  the statement run for each block with a covered
 *                         centre; it sees `in` (v8i lane mask), `p` (tile
 *                         index of lane 0: lanes 0-3 are at p + 0..3, lanes
 *                         4-7 at p + h + 0..3) and `x`, `y` (v8f: each lane's
 *                         pixel minus (px0, py0))
 * raster.c instantiates the visibility-buffer variant, the tests a +1
 * counter, so both run the same coverage code.
 *
 * Blocks are 8 x 1 pixels, or 4 x 2 (two 2x2 quads) when the triangle's
 * pixels fit one column of four: most grid triangles span 2 to 5 pixels a
 * side. Columns start at multiples of 4, so every block reads and writes the
 * visibility buffer in the same aligned runs of four floats, and a load finds
 * an earlier triangle's store at its exact address (store-to-load
 * forwarding; runs overlapping by a few floats would stall it).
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
static void DSP__CAT(DSP__RASTER_NAME, _small)(const dsp__raster_setup *s, int tx0, int ty0, DSP__RASTER_CTX ctx)
{
    dsp__blocks b;
    dsp__blocks_init(&b, s, tx0);
    const int32_t sx0 = (int32_t)s->step_x[0], sx1 = (int32_t)s->step_x[1], sx2 = (int32_t)s->step_x[2];
    const int32_t sy0 = (int32_t)s->step_y[0], sy1 = (int32_t)s->step_y[1], sy2 = (int32_t)s->step_y[2];
    const v8i lx = b.lx + b.ox0;
    v8i r0 = (int32_t)s->e_row[0] + lx * sx0 + b.ly * sy0;
    v8i r1 = (int32_t)s->e_row[1] + lx * sx1 + b.ly * sy1;
    v8i r2 = (int32_t)s->e_row[2] + lx * sx2 + b.ly * sy2;
    for (int oy = 0; oy <= b.ny; oy += b.bh) {
        v8i e0 = r0, e1 = r1, e2 = r2;
        int p = (s->py0 + oy - ty0) * DSP__TILE + s->px0 + b.ox0 - tx0;
        for (int ox = b.ox0; ox <= b.nx; ox += b.bw, p += b.bw) {
            v8i in = ((e0 | e1 | e2) >= 0) & (b.lx + ox <= b.last);
            if (v8i_any(in)) {
                const int h = b.h;
                const v8f x = b.fx + (float)ox, y = b.fy + (float)oy;
                DSP__RASTER_FRAGMENT;
            }
            e0 += b.bw * sx0; e1 += b.bw * sx1; e2 += b.bw * sx2;
        }
        r0 += b.bh * sy0; r1 += b.bh * sy1; r2 += b.bh * sy2;
    }
}

static void DSP__CAT(DSP__RASTER_NAME, _large)(const dsp__raster_setup *s, int tx0, int ty0, DSP__RASTER_CTX ctx)
{
    dsp__blocks b;
    dsp__blocks_init(&b, s, tx0);
    /* lanes 0-3 (_l) lie in the block's first row, lanes 4-7 (_h) may not */
    const v4d xl = __builtin_convertvector(__builtin_shufflevector(b.lx, b.lx, 0, 1, 2, 3), v4d) + b.ox0;
    const v4d xh = __builtin_convertvector(__builtin_shufflevector(b.lx, b.lx, 4, 5, 6, 7), v4d) + b.ox0;
    const v4d yh = __builtin_convertvector(__builtin_shufflevector(b.ly, b.ly, 4, 5, 6, 7), v4d);
    const double sx0 = (double)s->step_x[0], sx1 = (double)s->step_x[1], sx2 = (double)s->step_x[2];
    const double sy0 = (double)s->step_y[0], sy1 = (double)s->step_y[1], sy2 = (double)s->step_y[2];
    v4d r0l = (double)s->e_row[0] + xl * sx0, r0h = (double)s->e_row[0] + xh * sx0 + yh * sy0;
    v4d r1l = (double)s->e_row[1] + xl * sx1, r1h = (double)s->e_row[1] + xh * sx1 + yh * sy1;
    v4d r2l = (double)s->e_row[2] + xl * sx2, r2h = (double)s->e_row[2] + xh * sx2 + yh * sy2;
    for (int oy = 0; oy <= b.ny; oy += b.bh) {
        v4d e0l = r0l, e1l = r1l, e2l = r2l, e0h = r0h, e1h = r1h, e2h = r2h;
        int p = (s->py0 + oy - ty0) * DSP__TILE + s->px0 + b.ox0 - tx0;
        for (int ox = b.ox0; ox <= b.nx; ox += b.bw, p += b.bw) {
            v8i in = v8i_join((e0l >= 0.0) & (e1l >= 0.0) & (e2l >= 0.0), (e0h >= 0.0) & (e1h >= 0.0) & (e2h >= 0.0)) &
                     (b.lx + ox <= b.last);
            if (v8i_any(in)) {
                const int h = b.h;
                const v8f x = b.fx + (float)ox, y = b.fy + (float)oy;
                DSP__RASTER_FRAGMENT;
            }
            e0l += b.bw * sx0; e1l += b.bw * sx1; e2l += b.bw * sx2;
            e0h += b.bw * sx0; e1h += b.bw * sx1; e2h += b.bw * sx2;
        }
        r0l += b.bh * sy0; r1l += b.bh * sy1; r2l += b.bh * sy2;
        r0h += b.bh * sy0; r1h += b.bh * sy1; r2h += b.bh * sy2;
    }
}

static void DSP__RASTER_NAME(const dsp__raster_setup *s, int tx0, int ty0, DSP__RASTER_CTX ctx)
{
    if (s->small) DSP__CAT(DSP__RASTER_NAME, _small)(s, tx0, ty0, ctx);
    else DSP__CAT(DSP__RASTER_NAME, _large)(s, tx0, ty0, ctx);
}
#undef DSP__RASTER_NAME
#undef DSP__RASTER_CTX
#undef DSP__RASTER_FRAGMENT
