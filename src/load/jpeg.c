/* jpeg.c - JPEG decoding through libjpeg(-turbo) with its default settings
 * (SPEC 6). Greyscale stays one channel, everything else is decoded to RGB;
 * CMYK is refused. A truncated file (libjpeg's "premature end" warnings, also
 * when a marker such as an appended EOI cuts the data short) is an error, not
 * a grey-padded image. A progressive file of more than MAX_SCANS scans is
 * refused: each scan is a pass over the whole image, and a small file of
 * thousands of them decodes for minutes (real encoders write about ten). */
#include <setjmp.h>
#include <stddef.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include <jerror.h>
#include <jpeglib.h>

#include "load/decode.h"

enum { MAX_SCANS = 500 };

typedef struct jpeg_ctx {
    struct jpeg_error_mgr mgr;
    struct jpeg_progress_mgr progress;
    jmp_buf jump;
    const char *name;
    char *err;
    size_t err_size;
    dsp_result code;
} jpeg_ctx;

static void on_error(j_common_ptr cinfo)
{
    jpeg_ctx *c = (jpeg_ctx *)cinfo->err;
    char msg[JMSG_LENGTH_MAX];
    cinfo->err->format_message(cinfo, msg);
    if (c->code == DSP_OK)
        c->code = dsp__fail(c->err, c->err_size, DSP_ERR_FORMAT, "%s: corrupt JPEG: %s", c->name, msg);
    longjmp(c->jump, 1);
}

/* Warnings are ignored as libjpeg's defaults do, except for truncation. */
static void on_message(j_common_ptr cinfo, int level)
{
    if (level < 0 && (cinfo->err->msg_code == JWRN_JPEG_EOF || cinfo->err->msg_code == JWRN_HIT_MARKER))
        on_error(cinfo);
}

static void on_progress(j_common_ptr cinfo)
{
    const j_decompress_ptr d = (j_decompress_ptr)cinfo;
    jpeg_ctx *c = (jpeg_ctx *)cinfo->err;
    if (d->input_scan_number <= MAX_SCANS) return;
    c->code = dsp__fail(c->err, c->err_size, DSP_ERR_FORMAT, "%s: JPEG of more than %d scans refused", c->name,
                        MAX_SCANS);
    longjmp(c->jump, 1);
}

dsp_result dsp__decode_jpeg(const unsigned char *data, size_t size, const char *name,
                            dsp_image *out, char *err, size_t err_size)
{
    memset(out, 0, sizeof *out);   /* the error paths free it */
    struct jpeg_decompress_struct cinfo;
    jpeg_ctx c;
    JSAMPLE *volatile row = NULL;
    cinfo.err = jpeg_std_error(&c.mgr);
    c.mgr.error_exit = on_error;
    c.mgr.emit_message = on_message;
    c.name = name; c.err = err; c.err_size = err_size; c.code = DSP_OK;
    if (setjmp(c.jump)) {
        jpeg_destroy_decompress(&cinfo);
        free(row);
        dsp_image_free(out);
        return c.code;
    }
    jpeg_create_decompress(&cinfo);
    c.progress.progress_monitor = on_progress;
    cinfo.progress = &c.progress;
    jpeg_mem_src(&cinfo, data, (unsigned long)size);
    jpeg_read_header(&cinfo, TRUE);
    if (cinfo.jpeg_color_space == JCS_CMYK || cinfo.jpeg_color_space == JCS_YCCK) {
        c.code = dsp__fail(err, err_size, DSP_ERR_UNSUPPORTED, "%s: CMYK JPEG is not supported", name);
        longjmp(c.jump, 1);
    }
    cinfo.out_color_space = cinfo.jpeg_color_space == JCS_GRAYSCALE ? JCS_GRAYSCALE : JCS_RGB;
    c.code = dsp__image_alloc(out, (long)cinfo.image_width, (long)cinfo.image_height, 4, name,
                              err, err_size);
    if (c.code != DSP_OK) longjmp(c.jump, 1);
    jpeg_start_decompress(&cinfo);
    int n = cinfo.output_components;
    row = malloc((size_t)cinfo.output_width * n);
    if (!row) {
        c.code = dsp__fail(err, err_size, DSP_ERR_NOMEM, "%s: out of memory", name);
        longjmp(c.jump, 1);
    }
    while (cinfo.output_scanline < cinfo.output_height) {
        JSAMPLE *rp = row;
        float *dst = out->rgba + (size_t)cinfo.output_scanline * out->width * 4;
        jpeg_read_scanlines(&cinfo, &rp, 1);
        for (JDIMENSION x = 0; x < cinfo.output_width; x++, dst += 4) {
            const JSAMPLE *s = row + x * n;
            dst[0] = s[0] / 255.0f;
            dst[1] = s[n == 3 ? 1 : 0] / 255.0f;
            dst[2] = s[n == 3 ? 2 : 0] / 255.0f;
            dst[3] = 1.0f;
        }
    }
    jpeg_finish_decompress(&cinfo);
    jpeg_destroy_decompress(&cinfo);
    free(row);
    return DSP_OK;
}
