/* png_write.c - PNG files through libpng, written atomically (atomic.h):
 * dsp_write_png() from the renderer's bytes, and 8- or 16-bit RGB from
 * float RGBA for dsp_write_image() (SPEC 6 rounding at 8 bits; 16 bits
 * clamp the same way and round (int)(65535 x + 0.5)). */
#include <png.h>
#include <setjmp.h>
#include <stdlib.h>

#include "output/atomic.h"
#include "output/image_write.h"
#include "pipeline.h"

static void on_error(png_structp png, png_const_charp msg)
{
    (void)msg;
    png_longjmp(png, 1);
}

static void on_warning(png_structp png, png_const_charp msg) { (void)png; (void)msg; }

static uint16_t unorm16(float x)
{
    x = x > 0.0f ? x : 0.0f;   /* NaN goes to 0 */
    x = x < 1.0f ? x : 1.0f;
    return (uint16_t)(int)(x * 65535.0f + 0.5f);
}

/* Encodes bytes (rgba8) or floats (rgbaf, at `depth` bits) to an open file;
 * returns 0 on success. */
static int encode(FILE *fp, const uint8_t *rgba8, const float *rgbaf, int w, int h, int depth)
{
    png_structp png = png_create_write_struct(PNG_LIBPNG_VER_STRING, NULL, on_error, on_warning);
    png_infop info = png ? png_create_info_struct(png) : NULL;
    png_bytep volatile row = NULL;
    if (!info) {
        png_destroy_write_struct(&png, NULL);
        return -1;
    }
    if (setjmp(png_jmpbuf(png))) {
        png_destroy_write_struct(&png, &info);
        free(row);
        return -1;
    }
    png_init_io(png, fp);
    png_set_IHDR(png, info, (png_uint_32)w, (png_uint_32)h, depth, PNG_COLOR_TYPE_RGB, PNG_INTERLACE_NONE,
                 PNG_COMPRESSION_TYPE_DEFAULT, PNG_FILTER_TYPE_DEFAULT);
    png_set_compression_level(png, 6);
    png_write_info(png, info);
    row = malloc((size_t)w * 3 * (depth / 8));
    if (!row) png_error(png, "out of memory");
    for (int y = 0; y < h; y++) {
        const size_t o = (size_t)y * w * 4;
        for (int x = 0; x < w; x++)
            for (int c = 0; c < 3; c++) {
                if (rgba8) row[x * 3 + c] = rgba8[o + x * 4 + c];
                else if (depth == 8) row[x * 3 + c] = dsp__unorm8(rgbaf[o + x * 4 + c]);
                else {   /* big-endian samples */
                    uint16_t v = unorm16(rgbaf[o + x * 4 + c]);
                    row[(x * 3 + c) * 2] = (png_byte)(v >> 8);
                    row[(x * 3 + c) * 2 + 1] = (png_byte)(v & 0xff);
                }
            }
        png_write_row(png, row);
    }
    png_write_end(png, NULL);
    png_destroy_write_struct(&png, &info);
    free(row);
    return 0;
}

static dsp_result write_png(const char *path, const uint8_t *rgba8, const float *rgbaf, int w, int h, int depth,
                            char *err, size_t n)
{
    if (!path || (!rgba8 && !rgbaf) || w < 1 || h < 1)
        return dsp__fail(err, n, DSP_ERR_INVALID_ARG, "write PNG: invalid arguments");
    dsp__atomic a;
    dsp_result r = dsp__atomic_open(&a, path, err, n);
    if (r != DSP_OK) return r;
    return dsp__atomic_close(&a, encode(a.f, rgba8, rgbaf, w, h, depth) == 0, err, n);
}

dsp_result dsp_write_png(const char *path, const uint8_t *rgba, int w, int h, char *err, size_t n)
{
    return write_png(path, rgba, NULL, w, h, 8, err, n);
}

dsp_result dsp__write_png_float(const char *path, const float *rgba, int w, int h, int depth, char *err, size_t n)
{
    return write_png(path, NULL, rgba, w, h, depth, err, n);
}
