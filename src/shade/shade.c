/* shade.c - shading a tile: row by row through the row kernel chosen for
 * this CPU (shade_row.c); and SPEC 10's resolve of the k x k samples of
 * each pixel to the output bytes. */
#if defined(__SSE2__)
#include <immintrin.h>
#endif

#include <string.h>

#include "pipeline.h"
#include "shade/store_row.h"

#if defined(__SSE2__)
/* The mean of a pixel's samples (sum times inv = 1 / k^2), rounded as
 * dsp__unorm8 does (max, min, multiply, add, truncate: the same operations,
 * so the same bits; max(NaN, 0) is 0 in both), as four int32 lanes. */
static inline __m128i mean_q(__m128 sum, __m128 inv)
{
    const __m128 c = _mm_min_ps(_mm_max_ps(_mm_mul_ps(sum, inv), _mm_setzero_ps()), _mm_set1_ps(1.0f));
    return _mm_cvttps_epi32(_mm_add_ps(_mm_mul_ps(c, _mm_set1_ps(255.0f)), _mm_set1_ps(0.5f)));
}

/* A pixel's bytes, alpha 255 (RGBA in memory order). */
static inline uint32_t mean_rgba8(__m128 sum, __m128 inv)
{
    __m128i q = mean_q(sum, inv);
    q = _mm_packus_epi16(_mm_packs_epi32(q, q), q);
    return (uint32_t)_mm_cvtsi128_si32(q) | 0xff000000u;
}
#endif

/* n pixels' bytes from their sums (shade_row's sum_k), times inv = 1 / k^2. */
static void resolve_sums(const float *sums, int n, float inv, uint8_t *dst)
{
    int x = 0;
#if defined(__SSE2__)
    const __m128 vinv = _mm_set1_ps(inv);
    for (; x + 4 <= n; x += 4) {   /* four pixels packed at once */
        __m128i q[4];
        for (int i = 0; i < 4; i++) q[i] = mean_q(_mm_loadu_ps(sums + 4 * (x + i)), vinv);
        __m128i b = _mm_packus_epi16(_mm_packs_epi32(q[0], q[1]), _mm_packs_epi32(q[2], q[3]));
        _mm_storeu_si128((__m128i *)(void *)(dst + 4 * x), _mm_or_si128(b, _mm_set1_epi32((int)0xff000000u)));
    }
    for (; x < n; x++) {
        const uint32_t px = mean_rgba8(_mm_loadu_ps(sums + 4 * x), vinv);
        memcpy(dst + 4 * x, &px, 4);
    }
#else
    for (; x < n; x++) {
        for (int c = 0; c < 3; c++) dst[4 * x + c] = dsp__unorm8(sums[4 * x + c] * inv);
        dst[4 * x + 3] = 255;
    }
#endif
}

/* Bit x: column x < n of a visibility row has a surface (a tile row is 64
 * columns: one bit each). */
_Static_assert(DSP__TILE == 64, "covered() packs a tile row into 64 bits");
static inline uint64_t covered(const float *z, int n)
{
    uint64_t m = 0;
#if defined(__SSE2__)
    const __m128 one = _mm_set1_ps(1.0f);
    for (int x = 0; x < DSP__TILE; x += 4)
        m |= (uint64_t)_mm_movemask_ps(_mm_cmplt_ps(_mm_loadu_ps(z + x), one)) << x;
#else
    for (int x = 0; x < DSP__TILE; x++) m |= (uint64_t)(z[x] < 1.0f) << x;
#endif
    return n < 64 ? m & ((UINT64_C(1) << n) - 1) : m;
}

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
                                  NULL, 0);
#if defined(__SSE2__)
        _mm_sfence();   /* the row kernel's streaming stores, before the tile counts as done */
#endif
    } else if (!f->samples) {
        /* k divides the tile side (and the image's, k times the output's):
         * the tile holds whole pixels, resolved k rows of samples at a time.
         * With a colour background, the pixels left and right of the rows'
         * covered span are that colour (the mean of k^2 equal values) and
         * only the span is shaded and resolved. */
        float sums[4 * DSP__TILE];
        const int out_w = f->width / k, colour = f->background == DSP_BACKGROUND_COLOR;
        for (int py = ty0; py < ty1; py += k) {
            int s0 = 0, s1 = n;   /* the sample columns shaded, whole pixels */
            if (colour) {
                uint64_t m = 0;
                for (int j = 0; v && j < k; j++) m |= covered(v->z + (py + j - ty0) * DSP__TILE, n);
                s0 = m ? __builtin_ctzll(m) / k * k : n;
                s1 = m ? (63 - __builtin_clzll(m)) / k * k + k : n;
            }
            uint32_t line[DSP__TILE];   /* the output row's pixels (the colour, the span over it) */
            uint32_t bg;
            memcpy(&bg, f->background_rgba8, 4);
            for (int x = 0; x < n / k; x++) line[x] = bg;
            if (s0 < s1) {
                for (int j = 0; j < k; j++)
                    f->kernels->shade_row(f, v, (py + j - ty0) * DSP__TILE + s0, tx0 + s0, py + j, s1 - s0, NULL,
                                          sums, k);
                resolve_sums(sums, (s1 - s0) / k, 1.0f / (float)(k * k), (uint8_t *)(line + s0 / k));
            }
            dsp__store_row(rgba + ((size_t)(py / k) * out_w + tx0 / k) * 4, (const uint8_t *)line, n / k);
        }
#if defined(__SSE2__)
        _mm_sfence();
#endif
    } else {
        for (int py = ty0; py < ty1; py++)
            f->kernels->shade_row(f, v, (py - ty0) * DSP__TILE, tx0, py, n, NULL,
                                  f->samples + ((size_t)py * f->width + tx0) * 4, 0);
    }
}

void dsp__resolve(const float *src, size_t src_stride, int k, int w, int h, uint8_t *dst8, float *dstf,
                  size_t dst_stride)
{
    const float inv = 1.0f / (float)(k * k);
    for (int y = 0; y < h; y++) {
        const float *row = src + (size_t)y * (size_t)k * src_stride;
#if defined(__SSE2__)
        if (dst8) {   /* the four channels at once, in the order below */
            uint8_t *out = dst8 + (size_t)y * dst_stride;
            for (int x = 0; x < w; x++) {
                __m128 sum = _mm_setzero_ps();
                for (int j = 0; j < k; j++) {
                    const float *p = row + (size_t)j * src_stride + (size_t)x * (size_t)k * 4;
                    for (int i = 0; i < k; i++) sum = _mm_add_ps(sum, _mm_loadu_ps(p + 4 * i));
                }
                uint32_t px = mean_rgba8(sum, _mm_set1_ps(inv));
                memcpy(out + 4 * (size_t)x, &px, 4);
            }
            continue;
        }
#endif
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
