/* store_row.h - a row of RGBA8 pixels to the output image, for the row
 * shader (shade_row.c) and SPEC 10's per-tile resolve (shade.c). */
#ifndef DSP_SHADE_STORE_ROW_H
#define DSP_SHADE_STORE_ROW_H

#include <stdint.h>
#include <string.h>
#if defined(__SSE2__)
#include <immintrin.h>
#endif

/* A row's n RGBA8 pixels to the image. The image is written once and not
 * read back by the renderer, so where it is aligned the stores stream past
 * the cache: its lines are then not read from memory first (shade.c fences
 * them at the end of the tile): the widest store the kernel build has and
 * the row is aligned to (64 bytes with AVX-512, 32 with AVX), then 16. */
#define DSP__STREAM_RUNS(T, stream)                                                      \
    if (((uintptr_t)dst & (sizeof(T) - 1)) == 0)                                         \
        for (; k + (int)(sizeof(T) / 4) <= n; k += (int)(sizeof(T) / 4)) {               \
            T q;                                                                         \
            memcpy(&q, src + 4 * k, sizeof q);                                           \
            stream((T *)(void *)(dst + 4 * k), q);                                       \
        }
static inline void dsp__store_row(uint8_t *dst, const uint8_t *src, int n)
{
    int k = 0;
#if defined(__AVX512F__)
    DSP__STREAM_RUNS(__m512i, _mm512_stream_si512)
#endif
#if defined(__AVX__)
    DSP__STREAM_RUNS(__m256i, _mm256_stream_si256)
#endif
#if defined(__SSE2__)
    DSP__STREAM_RUNS(__m128i, _mm_stream_si128)
#endif
    memcpy(dst + 4 * k, src + 4 * k, 4 * (size_t)(n - k));
}
#undef DSP__STREAM_RUNS

#endif
