/* raster_loop.h - template of the per-pixel loop over one set-up triangle.
 * Include after defining:
 *   DSP__RASTER_NAME      the function's name
 *   DSP__RASTER_ARGS      its parameters after (s, tx0, ty0)
 *   DSP__RASTER_FRAGMENT  the statement run for each covered pixel centre;
 *                         it sees p (index in the tile), px and py
 * raster.c instantiates the visibility-buffer variant; the tests a +1
 * counter, so both run the same coverage code. */
static void DSP__RASTER_NAME(const dsp__raster_setup *s, int tx0, int ty0, DSP__RASTER_ARGS)
{
    int64_t r0 = s->e_row[0], r1 = s->e_row[1], r2 = s->e_row[2];
    for (int py = s->py0; py <= s->py1; py++) {
        int64_t e0 = r0, e1 = r1, e2 = r2;
        int row = (py - ty0) * DSP__TILE - tx0;
        for (int px = s->px0; px <= s->px1; px++) {
            if ((e0 | e1 | e2) >= 0) {
                int p = row + px;
                DSP__RASTER_FRAGMENT;
            }
            e0 += s->step_x[0]; e1 += s->step_x[1]; e2 += s->step_x[2];
        }
        r0 += s->step_y[0]; r1 += s->step_y[1]; r2 += s->step_y[2];
    }
}
#undef DSP__RASTER_NAME
#undef DSP__RASTER_ARGS
#undef DSP__RASTER_FRAGMENT
