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
 * them at the end of the tile); 32 bytes a store where the kernel build has
 * AVX. */
static inline void dsp__store_row(uint8_t *dst, const uint8_t *src, int n)
{
    int k = 0;
#if defined(__AVX__)
    if (((uintptr_t)dst & 31) == 0)
        for (; k + 8 <= n; k += 8) {
            __m256i q;
            memcpy(&q, src + 4 * k, 32);
            _mm256_stream_si256((__m256i *)(void *)(dst + 4 * k), q);
        }
#endif
#if defined(__SSE2__)
    if (((uintptr_t)dst & 15) == 0)
        for (; k + 4 <= n; k += 4) {
            __m128i q;
            memcpy(&q, src + 4 * k, 16);
            _mm_stream_si128((__m128i *)(void *)(dst + 4 * k), q);
        }
#endif
    memcpy(dst + 4 * k, src + 4 * k, 4 * (size_t)(n - k));
}

#endif
