/* png.c - PNG decoding through libpng: every colour type and bit depth,
 * palette and tRNS expanded, 16-bit kept. No gamma or colour management
 * (SPEC 1: gAMA, sRGB and ICC chunks are ignored). */
#include <png.h>
#include <setjmp.h>
#include <stdlib.h>
#include <string.h>

#include "core/mathx.h"
#include "load/decode.h"

typedef struct png_ctx {
    const unsigned char *data;
    size_t size, pos;
    const char *name;
    char *err;
    size_t err_size;
    dsp_result code;
    unsigned char *pixels;   /* decoded rows, freed on every exit */
    png_bytep *rows;
    float *line;             /* height_only: one row as RGBA, before its luma */
} png_ctx;

static void on_read(png_structp png, png_bytep out, size_t n)
{
    png_ctx *c = png_get_io_ptr(png);
    if (n > c->size - c->pos) png_error(png, "file is truncated");
    memcpy(out, c->data + c->pos, n);
    c->pos += n;
}

static void on_error(png_structp png, png_const_charp msg)
{
    png_ctx *c = png_get_error_ptr(png);
    if (c->code == DSP_OK)
        c->code = dsp__fail(c->err, c->err_size, DSP_ERR_FORMAT, "%s: corrupt PNG: %s", c->name, msg);
    png_longjmp(png, 1);
}

static void on_warning(png_structp png, png_const_charp msg) { (void)png; (void)msg; }

/* One decoded row to float RGBA: 1-2 channels are grey (+alpha), 3-4 are
 * RGB (+alpha), samples v / (2^depth - 1). */
static inline __attribute__((always_inline)) void convert(const unsigned char *src, float *dst, png_uint_32 w,
                                                          int channels, int wide)
{
    const float scale = 1.0f / (wide ? 65535.0f : 255.0f);
    const int step = wide ? 2 : 1;
    for (png_uint_32 x = 0; x < w; x++, dst += 4, src += channels * step) {
        float v[4] = {0, 0, 0, 1};
        for (int k = 0; k < channels; k++)
            v[k] = (float)(wide ? (unsigned)src[2 * k] << 8 | src[2 * k + 1] : src[k]) * scale;
        if (channels <= 2) {
            dst[0] = dst[1] = dst[2] = v[0];
            dst[3] = channels == 2 ? v[1] : 1.0f;
        } else {
            dst[0] = v[0]; dst[1] = v[1]; dst[2] = v[2];
            dst[3] = channels == 4 ? v[3] : 1.0f;
        }
    }
}

/* The layouts as constants, so that each loop is compiled for its own. */
static void convert_row(const unsigned char *src, float *dst, png_uint_32 w, int channels, int depth)
{
    switch (channels * 2 + (depth == 16)) {
    case 2: convert(src, dst, w, 1, 0); break;
    case 3: convert(src, dst, w, 1, 1); break;
    case 4: convert(src, dst, w, 2, 0); break;
    case 5: convert(src, dst, w, 2, 1); break;
    case 6: convert(src, dst, w, 3, 0); break;
    case 7: convert(src, dst, w, 3, 1); break;
    case 8: convert(src, dst, w, 4, 0); break;
    default: convert(src, dst, w, 4, 1); break;
    }
}

dsp_result dsp__decode_png(const unsigned char *data, size_t size, const char *name, int height_only,
                           dsp_image *out, char *err, size_t err_size)
{
    memset(out, 0, sizeof *out);   /* the error paths free it */
    /* IHDR comes first in every PNG: refuse a huge declared size before
     * libpng reads further (it would otherwise report the missing data). */
    if (size >= 24 && memcmp(data + 12, "IHDR", 4) == 0) {
        long w = (long)((unsigned long)data[16] << 24 | data[17] << 16 | data[18] << 8 | data[19]);
        long h = (long)((unsigned long)data[20] << 24 | data[21] << 16 | data[22] << 8 | data[23]);
        if (w > 0 && h > 0) {
            dsp_result r = dsp__check_size(w, h, height_only ? 1 : 4, name, err, err_size);
            if (r != DSP_OK) return r;
        }
    }
    png_ctx c = {data, size, 0, name, err, err_size, DSP_OK, NULL, NULL, NULL};
    png_ctx *volatile cp = &c;
    png_structp png = png_create_read_struct(PNG_LIBPNG_VER_STRING, &c, on_error, on_warning);
    png_infop info = png ? png_create_info_struct(png) : NULL;
    if (!info) {
        png_destroy_read_struct(&png, NULL, NULL);
        return dsp__fail(err, err_size, DSP_ERR_NOMEM, "%s: out of memory", name);
    }
    if (setjmp(png_jmpbuf(png))) {
        png_destroy_read_struct(&png, &info, NULL);
        free(cp->pixels);
        free(cp->rows);
        free(cp->line);
        dsp_image_free(out);
        return cp->code;
    }
    png_set_read_fn(png, &c, on_read);
    png_set_user_limits(png, 0x7fffffff, 0x7fffffff);   /* our limits: dsp__image_alloc */
    png_read_info(png, info);

    png_uint_32 w = png_get_image_width(png, info), h = png_get_image_height(png, info);
    int type = png_get_color_type(png, info);
    if (type == PNG_COLOR_TYPE_PALETTE) png_set_palette_to_rgb(png);
    if (type == PNG_COLOR_TYPE_GRAY) png_set_expand_gray_1_2_4_to_8(png);
    if (png_get_valid(png, info, PNG_INFO_tRNS)) png_set_tRNS_to_alpha(png);
    int passes = png_set_interlace_handling(png);
    png_read_update_info(png, info);

    int channels = png_get_channels(png, info), depth = png_get_bit_depth(png, info);
    /* a grey 16-bit height map stays in its samples (half the floats'
     * memory), which give the floats' heights: s / 65535 is its luma */
    const int keep16 = height_only == DSP__HEIGHT16 && depth == 16 && channels <= 2;
    c.code = keep16 ? dsp__image_alloc16(out, (long)w, (long)h, name, err, err_size)
                    : dsp__image_alloc(out, (long)w, (long)h, height_only ? 1 : 4, name, err, err_size);
    if (c.code != DSP_OK) png_longjmp(png, 1);
    if (keep16) out->sample_k = 1.0f / 65535.0f;
    size_t row_bytes = png_get_rowbytes(png, info);
    /* An interlaced image needs every row in memory until the last pass; a
     * plain one is read a row at a time into one buffer, converted as it
     * comes (no second copy of the image to fault in). */
    png_uint_32 held = passes > 1 ? h : 1;
    c.pixels = malloc(row_bytes * held);
    png_bytep *rows = c.rows = c.pixels ? malloc(held * sizeof *rows) : NULL;
    float *line = c.line = height_only && !keep16 ? malloc(sizeof(float) * 4 * (w ? w : 1)) : NULL;   /* one RGBA row */
    if (!rows || (height_only && !keep16 && !line)) {
        c.code = dsp__fail(err, err_size, DSP_ERR_NOMEM, "%s: out of memory", name);
        png_longjmp(png, 1);
    }
    for (png_uint_32 y = 0; y < held; y++) rows[y] = c.pixels + y * row_bytes;
    if (passes > 1) png_read_image(png, rows);
    for (png_uint_32 y = 0; y < h; y++) {
        if (passes == 1) png_read_row(png, rows[0], NULL);
        const unsigned char *src = rows[passes > 1 ? y : 0];
        if (keep16) {
            uint16_t *o = out->samples16 + (size_t)y * w;
            for (png_uint_32 x = 0; x < w; x++) o[x] = (uint16_t)(src[2 * channels * x] << 8 | src[2 * channels * x + 1]);
        } else if (!height_only) {
            convert_row(src, out->rgba + (size_t)y * w * 4, w, channels, depth);
        } else {
            convert_row(src, line, w, channels, depth);
            for (png_uint_32 x = 0; x < w; x++) out->rgba[(size_t)y * w + x] = dsp__luma(line + 4 * (size_t)x);
        }
    }
    png_read_end(png, NULL);
    free(rows);
    free(line);
    png_destroy_read_struct(&png, &info, NULL);
    free(c.pixels);
    return DSP_OK;
}
