/* shade.c - shading a tile: row by row through the row kernel chosen for
 * this CPU (shade_row.c). */
#include <stdlib.h>
#include <string.h>

#include "pipeline.h"

dsp__shade_row_fn dsp__shade_row_select(void)
{
    const char *force = getenv("DISPLACE_CPU");
    if (force && !strcmp(force, "generic")) return dsp__shade_row_generic;
#if defined(__x86_64__) || defined(__i386__)
    __builtin_cpu_init();
    if (__builtin_cpu_supports("avx2") && __builtin_cpu_supports("fma")) return dsp__shade_row_avx2;
#endif
    return dsp__shade_row_generic;
}

void dsp__shade_tile(const dsp__frame *f, int tile, const dsp__vis *vis, uint8_t *rgba)
{
    int tx0 = (tile % f->tiles_x) * DSP__TILE, ty0 = (tile / f->tiles_x) * DSP__TILE;
    int n = f->width - tx0 < DSP__TILE ? f->width - tx0 : DSP__TILE;
    int ty1 = ty0 + DSP__TILE < f->height ? ty0 + DSP__TILE : f->height;
    for (int py = ty0; py < ty1; py++)
        f->shade_row(f, vis, (py - ty0) * DSP__TILE, tx0, py, n, rgba + ((size_t)py * f->width + tx0) * 4);
}
