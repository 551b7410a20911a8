/* exr.c - OpenEXR height maps through OpenEXRCore (the C API): the first
 * part, scanline storage, channels Y, or R G B (A), or the first channel,
 * decoded to float and kept as they are (dsp_image_normalize maps them to
 * [0, 1]). From memory, through a custom read function. */
#include <openexr.h>
#include <stdlib.h>
#include <string.h>

#include "load/decode.h"

typedef struct mem { const unsigned char *d; size_t size; } mem;

static int64_t mem_read(exr_const_context_t c, void *user, void *buf, uint64_t sz, uint64_t off,
                        exr_stream_error_func_ptr_t error_cb)
{
    (void)c; (void)error_cb;
    const mem *m = user;
    if (off >= m->size) return 0;
    uint64_t k = sz < m->size - off ? sz : m->size - off;
    memcpy(buf, m->d + off, (size_t)k);
    return (int64_t)k;
}

static int64_t mem_size(exr_const_context_t c, void *user) { (void)c; return (int64_t)((const mem *)user)->size; }
static void quiet(exr_const_context_t c, exr_result_t code, const char *msg) { (void)c; (void)code; (void)msg; }

dsp_result dsp__decode_exr(const unsigned char *data, size_t size, const char *name, dsp_image *out,
                           char *err, size_t n)
{
    memset(out, 0, sizeof *out);   /* the error paths free it */
    mem m = {data, size};
    exr_context_initializer_t init = EXR_DEFAULT_CONTEXT_INITIALIZER;
    init.user_data = &m;
    init.read_fn = mem_read;
    init.size_fn = mem_size;
    init.error_handler_fn = quiet;
    exr_context_t ctx = NULL;
    if (exr_start_read(&ctx, name, &init) != EXR_ERR_SUCCESS)
        return dsp__fail(err, n, DSP_ERR_FORMAT, "%s: corrupt OpenEXR", name);
    dsp_result r = DSP_OK;
    exr_storage_t storage;
    exr_attr_box2i_t dw;
    const exr_attr_chlist_t *ch = NULL;
    int32_t lines = 0, chunks = 0;
    if (exr_get_storage(ctx, 0, &storage) || exr_get_data_window(ctx, 0, &dw) || exr_get_channels(ctx, 0, &ch) ||
        exr_get_scanlines_per_chunk(ctx, 0, &lines) || exr_get_chunk_count(ctx, 0, &chunks) || !ch ||
        ch->num_channels < 1 || lines < 1) {
        exr_finish(&ctx);
        return dsp__fail(err, n, DSP_ERR_FORMAT, "%s: corrupt OpenEXR header", name);
    }
    if (storage != EXR_STORAGE_SCANLINE) {
        exr_finish(&ctx);
        return dsp__fail(err, n, DSP_ERR_UNSUPPORTED, "%s: tiled or deep OpenEXR is not supported", name);
    }
    long w = (long)dw.max.x - dw.min.x + 1, h = (long)dw.max.y - dw.min.y + 1;
    r = dsp__image_alloc(out, w, h, 4, name, err, n);
    if (r != DSP_OK) { exr_finish(&ctx); return r; }
    out->float_samples = 1;
    for (long i = 0; i < w * h; i++) out->rgba[i * 4 + 3] = 1.0f;
    /* Which output slot each channel fills: Y -> grey, R G B A, else the first. */
    int slot[64], have_y = 0, have_rgb = 0;
    for (int c = 0; c < ch->num_channels && c < 64; c++) {
        const char *cn = ch->entries[c].name.str;
        slot[c] = -1;
        if (!strcmp(cn, "Y")) { slot[c] = 4; have_y = 1; }
        else if (!strcmp(cn, "R")) { slot[c] = 0; have_rgb = 1; }
        else if (!strcmp(cn, "G")) slot[c] = 1;
        else if (!strcmp(cn, "B")) slot[c] = 2;
        else if (!strcmp(cn, "A")) slot[c] = 3;
    }
    if (!have_y && !have_rgb) slot[0] = 4;
    float *plane = malloc(sizeof(float) * (size_t)w * lines * 5);
    exr_decode_pipeline_t dec = EXR_DECODE_PIPELINE_INITIALIZER;
    int inited = 0;
    for (int32_t k = 0; plane && r == DSP_OK && k < chunks; k++) {
        exr_chunk_info_t ci;
        if (exr_read_scanline_chunk_info(ctx, 0, dw.min.y + k * lines, &ci) != EXR_ERR_SUCCESS) { r = DSP_ERR_FORMAT; break; }
        if (!inited) {
            if (exr_decoding_initialize(ctx, 0, &ci, &dec) != EXR_ERR_SUCCESS) { r = DSP_ERR_FORMAT; break; }
            inited = 1;
        } else if (exr_decoding_update(ctx, 0, &ci, &dec) != EXR_ERR_SUCCESS) { r = DSP_ERR_FORMAT; break; }
        for (int c = 0; c < dec.channel_count; c++) {
            exr_coding_channel_info_t *o = &dec.channels[c];
            int s = c < 64 ? slot[c] : -1;
            if (s < 0 || o->x_samples != 1 || o->y_samples != 1) { o->decode_to_ptr = NULL; continue; }
            o->decode_to_ptr = (uint8_t *)(plane + (size_t)s * w * lines);
            o->user_pixel_stride = 4;
            o->user_line_stride = (int32_t)(4 * w);
            o->user_data_type = EXR_PIXEL_FLOAT;
            o->user_bytes_per_element = 4;
        }
        if (exr_decoding_choose_default_routines(ctx, 0, &dec) != EXR_ERR_SUCCESS ||
            exr_decoding_run(ctx, 0, &dec) != EXR_ERR_SUCCESS) { r = DSP_ERR_FORMAT; break; }
        for (int y = 0; y < ci.height; y++) {
            long row = ci.start_y - dw.min.y + y;
            if (row < 0 || row >= h) continue;
            for (long x = 0; x < w; x++) {
                float *o = out->rgba + ((size_t)row * w + x) * 4;
                size_t p = (size_t)y * w + x, pl = (size_t)w * lines;
                if (have_y || !have_rgb) o[0] = o[1] = o[2] = plane[4 * pl + p];
                else { o[0] = plane[p]; o[1] = plane[pl + p]; o[2] = plane[2 * pl + p]; }
                for (int c = 0; c < dec.channel_count && c < 64; c++) if (slot[c] == 3) o[3] = plane[3 * pl + p];
            }
        }
    }
    if (inited) exr_decoding_destroy(ctx, &dec);
    exr_finish(&ctx);
    free(plane);
    if (!plane && r == DSP_OK) r = dsp__fail(err, n, DSP_ERR_NOMEM, "%s: out of memory", name);
    if (r != DSP_OK) {
        dsp_image_free(out);
        if (r == DSP_ERR_FORMAT) dsp__fail(err, n, r, "%s: corrupt or truncated OpenEXR data", name);
    }
    return r;
}
