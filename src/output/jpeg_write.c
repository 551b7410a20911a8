/* jpeg_write.c - baseline JPEG through libjpeg from float RGBA: the SPEC 6
 * bytes, quality 1..100, chroma kept whole (4:4:4) from quality 90 up and
 * halved both ways (4:2:0) below, as image editors do. Written atomically. */
#include <setjmp.h>
#include <stddef.h>
#include <stdio.h>
#include <stdlib.h>

#include <jpeglib.h>   /* after stdio.h: it uses FILE and size_t */
#include <jerror.h>

#include "output/atomic.h"
#include "output/image_write.h"
#include "pipeline.h"

typedef struct sink {
    struct jpeg_error_mgr mgr;
    jmp_buf jump;
} sink;

static void on_error(j_common_ptr c) { longjmp(((sink *)(void *)c->err)->jump, 1); }
static void on_message(j_common_ptr c) { (void)c; }

/* Returns 0 on success. */
static int encode(FILE *fp, const float *rgba, int w, int h, int quality)
{
    struct jpeg_compress_struct c;
    sink s;
    JSAMPLE *volatile row = NULL;
    c.err = jpeg_std_error(&s.mgr);
    s.mgr.error_exit = on_error;
    s.mgr.output_message = on_message;
    if (setjmp(s.jump)) {
        jpeg_destroy_compress(&c);
        free(row);
        return -1;
    }
    jpeg_create_compress(&c);
    jpeg_stdio_dest(&c, fp);
    c.image_width = (JDIMENSION)w;
    c.image_height = (JDIMENSION)h;
    c.input_components = 3;
    c.in_color_space = JCS_RGB;
    jpeg_set_defaults(&c);
    jpeg_set_quality(&c, quality, TRUE);
    if (quality >= 90) c.comp_info[0].h_samp_factor = c.comp_info[0].v_samp_factor = 1;
    row = malloc((size_t)w * 3);
    if (!row) ERREXIT(&c, JERR_OUT_OF_MEMORY);
    jpeg_start_compress(&c, TRUE);
    for (int y = 0; y < h; y++) {
        const float *src = rgba + (size_t)y * w * 4;
        for (int x = 0; x < w; x++)
            for (int k = 0; k < 3; k++) row[x * 3 + k] = dsp__unorm8(src[x * 4 + k]);
        JSAMPROW rows[1] = {row};
        jpeg_write_scanlines(&c, rows, 1);
    }
    jpeg_finish_compress(&c);
    jpeg_destroy_compress(&c);
    free(row);
    return 0;
}

dsp_result dsp__write_jpeg(const char *path, const float *rgba, int w, int h, int quality, char *err, size_t n)
{
    if (!path || !rgba || w < 1 || h < 1 || w > 65500 || h > 65500 || quality < 1 || quality > 100)
        return dsp__fail(err, n, DSP_ERR_INVALID_ARG, "write JPEG: invalid arguments");
    dsp__atomic a;
    dsp_result r = dsp__atomic_open(&a, path, err, n);
    if (r != DSP_OK) return r;
    return dsp__atomic_close(&a, encode(a.f, rgba, w, h, quality) == 0, err, n);
}
