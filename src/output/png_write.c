/* png_write.c - dsp_write_png(): 8-bit RGB PNG through libpng, written
 * atomically (atomic.h). */
#include <png.h>
#include <setjmp.h>
#include <stdlib.h>

#include "output/atomic.h"

static void on_error(png_structp png, png_const_charp msg)
{
    (void)msg;
    png_longjmp(png, 1);
}

static void on_warning(png_structp png, png_const_charp msg) { (void)png; (void)msg; }

/* Encodes to an open file; returns 0 on success. */
static int encode(FILE *fp, const uint8_t *rgba, int w, int h)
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
    png_set_IHDR(png, info, (png_uint_32)w, (png_uint_32)h, 8, PNG_COLOR_TYPE_RGB, PNG_INTERLACE_NONE,
                 PNG_COMPRESSION_TYPE_DEFAULT, PNG_FILTER_TYPE_DEFAULT);
    png_set_compression_level(png, 6);
    png_write_info(png, info);
    row = malloc((size_t)w * 3);
    if (!row) png_error(png, "out of memory");
    for (int y = 0; y < h; y++) {
        const uint8_t *src = rgba + (size_t)y * w * 4;
        for (int x = 0; x < w; x++) {
            row[x * 3 + 0] = src[x * 4 + 0];
            row[x * 3 + 1] = src[x * 4 + 1];
            row[x * 3 + 2] = src[x * 4 + 2];
        }
        png_write_row(png, row);
    }
    png_write_end(png, NULL);
    png_destroy_write_struct(&png, &info);
    free(row);
    return 0;
}

dsp_result dsp_write_png(const char *path, const uint8_t *rgba, int w, int h, char *err, size_t n)
{
    if (!path || !rgba || w < 1 || h < 1)
        return dsp__fail(err, n, DSP_ERR_INVALID_ARG, "write PNG: invalid arguments");
    dsp__atomic a;
    dsp_result r = dsp__atomic_open(&a, path, err, n);
    if (r != DSP_OK) return r;
    return dsp__atomic_close(&a, encode(a.f, rgba, w, h) == 0, err, n);
}
