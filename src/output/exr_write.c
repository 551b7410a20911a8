/* exr_write.c - OpenEXR through OpenEXRCore (the C API) from float RGBA:
 * one scanline part, channels R G B as 32-bit float (the values as given:
 * linear, not clamped), ZIP compression, written atomically through a
 * custom write function (the library seeks back to place its offset
 * table, so the output must be a file). */
#define _FILE_OFFSET_BITS 64
#include <openexr.h>
#include <stdio.h>
#include <string.h>

#include "output/atomic.h"
#include "output/image_write.h"

static int64_t file_write(exr_const_context_t c, void *user, const void *buf, uint64_t sz, uint64_t off,
                          exr_stream_error_func_ptr_t error_cb)
{
    (void)c; (void)error_cb;
    FILE *f = user;
    if (fseeko(f, (off_t)off, SEEK_SET) != 0 || fwrite(buf, 1, (size_t)sz, f) != sz) return -1;
    return (int64_t)sz;
}

static void quiet(exr_const_context_t c, exr_result_t code, const char *msg) { (void)c; (void)code; (void)msg; }

/* Returns 0 on success. */
static int encode(FILE *fp, const char *path, const float *rgba, int w, int h)
{
    exr_context_initializer_t init = EXR_DEFAULT_CONTEXT_INITIALIZER;
    init.user_data = fp;
    init.write_fn = file_write;
    init.error_handler_fn = quiet;
    exr_context_t ctx = NULL;
    if (exr_start_write(&ctx, path, EXR_WRITE_FILE_DIRECTLY, &init) != EXR_ERR_SUCCESS) return -1;
    int part = 0, ok = 1;
    ok = exr_add_part(ctx, "rgb", EXR_STORAGE_SCANLINE, &part) == EXR_ERR_SUCCESS &&
         exr_initialize_required_attr_simple(ctx, part, w, h, EXR_COMPRESSION_ZIP) == EXR_ERR_SUCCESS;
    static const char *const names[3] = {"R", "G", "B"};
    for (int c = 0; ok && c < 3; c++)
        ok = exr_add_channel(ctx, part, names[c], EXR_PIXEL_FLOAT, EXR_PERCEPTUALLY_LINEAR, 1, 1) == EXR_ERR_SUCCESS;
    int32_t lines = 1;
    ok = ok && exr_write_header(ctx) == EXR_ERR_SUCCESS && exr_get_scanlines_per_chunk(ctx, part, &lines) == EXR_ERR_SUCCESS;
    exr_encode_pipeline_t enc = EXR_ENCODE_PIPELINE_INITIALIZER;
    int started = 0;
    for (int y = 0; ok && y < h; y += lines) {
        exr_chunk_info_t ci;
        ok = exr_write_scanline_chunk_info(ctx, part, y, &ci) == EXR_ERR_SUCCESS &&
             (started ? exr_encoding_update(ctx, part, &ci, &enc) : exr_encoding_initialize(ctx, part, &ci, &enc)) ==
                 EXR_ERR_SUCCESS;
        for (int i = 0; ok && i < enc.channel_count; i++) {   /* stored in name order: B, G, R */
            exr_coding_channel_info_t *ch = &enc.channels[i];
            int comp = !strcmp(ch->channel_name, "R") ? 0 : !strcmp(ch->channel_name, "G") ? 1 : 2;
            ch->encode_from_ptr = (const uint8_t *)(rgba + (size_t)ci.start_y * w * 4 + comp);
            ch->user_pixel_stride = 4 * sizeof(float);
            ch->user_line_stride = (int32_t)(4 * sizeof(float) * (size_t)w);
            ch->user_bytes_per_element = sizeof(float);
            ch->user_data_type = EXR_PIXEL_FLOAT;
        }
        if (ok && !started) ok = exr_encoding_choose_default_routines(ctx, part, &enc) == EXR_ERR_SUCCESS;
        started = started || ok;
        ok = ok && exr_encoding_run(ctx, part, &enc) == EXR_ERR_SUCCESS;
    }
    if (started) exr_encoding_destroy(ctx, &enc);
    return exr_finish(&ctx) == EXR_ERR_SUCCESS && ok ? 0 : -1;
}

dsp_result dsp__write_exr(const char *path, const float *rgba, int w, int h, char *err, size_t n)
{
    if (!path || !rgba || w < 1 || h < 1) return dsp__fail(err, n, DSP_ERR_INVALID_ARG, "write OpenEXR: invalid arguments");
    dsp__atomic a;
    dsp_result r = dsp__atomic_open(&a, path, err, n);
    if (r != DSP_OK) return r;
    return dsp__atomic_close(&a, encode(a.f, path, rgba, w, h) == 0, err, n);
}
