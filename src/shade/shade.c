/* shade.c - shading a tile: row by row through the row kernel chosen for
 * this CPU (shade_row.c); and SPEC 10's resolve of the k x k samples of
 * each pixel to the output bytes. */
#if defined(__SSE2__)
#include <immintrin.h>
#endif

#include "pipeline.h"

void dsp__shade_tile(const dsp__frame *f, int tile, const dsp__vis *vis, uint8_t *rgba)
{
    int tx0 = (tile % f->tiles_x) * DSP__TILE, ty0 = (tile / f->tiles_x) * DSP__TILE;
    int n = f->width - tx0 < DSP__TILE ? f->width - tx0 : DSP__TILE;
    int ty1 = ty0 + DSP__TILE < f->height ? ty0 + DSP__TILE : f->height;
    const dsp__vis *v = vis->covered ? vis : NULL;   /* NULL: the tile has no surface */
    const int k = f->k;
    if (!f->samples && k == 1) {
        for (int py = ty0; py < ty1; py++)
            f->kernels->shade_row(f, v, (py - ty0) * DSP__TILE, tx0, py, n, rgba + ((size_t)py * f->width + tx0) * 4,
                                  NULL);
#if defined(__SSE2__)
        _mm_sfence();   /* the row kernel's streaming stores, before the tile counts as done */
#endif
    } else if (!f->samples) {
        /* k divides the tile side (and the image's, k times the output's):
         * the tile holds whole pixels, resolved k rows of samples at a time. */
        float rows[4 * 4 * DSP__TILE];
        const int out_w = f->width / k;
        for (int py = ty0; py < ty1; py += k) {
            for (int j = 0; j < k; j++)
                f->kernels->shade_row(f, v, (py + j - ty0) * DSP__TILE, tx0, py + j, n, NULL,
                                      rows + j * 4 * DSP__TILE);
            dsp__resolve(rows, 4 * DSP__TILE, k, n / k, 1, rgba + ((size_t)(py / k) * out_w + tx0 / k) * 4, NULL, 0);
        }
    } else {
        for (int py = ty0; py < ty1; py++)
            f->kernels->shade_row(f, v, (py - ty0) * DSP__TILE, tx0, py, n, NULL,
                                  f->samples + ((size_t)py * f->width + tx0) * 4);
    }
}

void dsp__resolve(const float *src, size_t src_stride, int k, int w, int h, uint8_t *dst8, float *dstf,
                  size_t dst_stride)
{
    const float inv = 1.0f / (float)(k * k);
    for (int y = 0; y < h; y++) {
        const float *row = src + (size_t)y * (size_t)k * src_stride;
        for (int x = 0; x < w; x++) {
            float sum[3] = {0, 0, 0};
            for (int j = 0; j < k; j++) {
                const float *p = row + (size_t)j * src_stride + (size_t)x * (size_t)k * 4;
                for (int i = 0; i < k; i++)
                    for (int c = 0; c < 3; c++) sum[c] += p[4 * i + c];
            }
            const size_t o = (size_t)y * dst_stride + (size_t)x * 4;
            for (int c = 0; c < 3; c++) {
                if (dst8) dst8[o + c] = dsp__unorm8(sum[c] * inv);
                else dstf[o + c] = sum[c] * inv;
            }
            if (dst8) dst8[o + 3] = 255;
            else dstf[o + 3] = 1.0f;
        }
    }
}
