/* shade.c - shading a tile: row by row through the row kernel chosen for
 * this CPU (shade_row.c). */
#if defined(__SSE2__)
#include <immintrin.h>
#endif

#include "pipeline.h"

void dsp__shade_tile(const dsp__frame *f, int tile, const dsp__vis *vis, uint8_t *rgba)
{
    int tx0 = (tile % f->tiles_x) * DSP__TILE, ty0 = (tile / f->tiles_x) * DSP__TILE;
    int n = f->width - tx0 < DSP__TILE ? f->width - tx0 : DSP__TILE;
    int ty1 = ty0 + DSP__TILE < f->height ? ty0 + DSP__TILE : f->height;
    for (int py = ty0; py < ty1; py++)   /* vis NULL: the tile has no surface */
        f->kernels->shade_row(f, vis->covered ? vis : NULL, (py - ty0) * DSP__TILE, tx0, py, n,
                              rgba + ((size_t)py * f->width + tx0) * 4);
#if defined(__SSE2__)
    _mm_sfence();   /* the row kernel's streaming stores, before the tile counts as done */
#endif
}
