/* png_write.c - dsp_write_png(): 8-bit RGB PNG through libpng, written to a
 * temporary file beside the target and renamed over it only when complete,
 * so a failed or interrupted write never leaves a half-written output. */
#include <errno.h>
#include <png.h>
#include <setjmp.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <unistd.h>

#include "core/error.h"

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
    size_t len = strlen(path);
    char *tmp = malloc(len + 16);
    if (!tmp) return dsp__fail(err, n, DSP_ERR_NOMEM, "%s: out of memory", path);
    snprintf(tmp, len + 16, "%s.tmp.XXXXXX", path);
    int fd = mkstemp(tmp);
    if (fd < 0) {
        dsp_result r = dsp__fail(err, n, DSP_ERR_IO, "%s: cannot write: %s", path, strerror(errno));
        free(tmp);
        return r;
    }
    /* mkstemp makes the file 0600; give it the mode a plain fopen would. */
    mode_t mask = umask(0);
    umask(mask);
    fchmod(fd, 0666 & ~mask);
    FILE *fp = fdopen(fd, "wb");
    errno = 0;
    int ok = fp && encode(fp, rgba, w, h) == 0 && fflush(fp) == 0;
    int saved = errno;
    if (fp ? fclose(fp) != 0 : close(fd) != 0) ok = 0;
    if (ok && rename(tmp, path) != 0) { ok = 0; saved = errno; }
    if (!ok) {
        unlink(tmp);
        free(tmp);
        return dsp__fail(err, n, DSP_ERR_IO, "%s: cannot write: %s", path,
                         saved ? strerror(saved) : "write failed");
    }
    free(tmp);
    return DSP_OK;
}
