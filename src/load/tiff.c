/* tiff.c - TIFF height maps through libtiff: 8/16-bit unsigned samples
 * (normalised as SPEC 1 does for PNG) and 32/64-bit IEEE float (kept as
 * they are: dsp_image_normalize maps them to [0, 1]); 1 to 4 samples a
 * pixel, contiguous, stripped or tiled. From memory, through libtiff's
 * client I/O. */
#include <stdarg.h>
#include <stdlib.h>
#include <string.h>
#include <tiffio.h>

#include "core/dynlib.h"
#include "core/limits.h"
#include "load/decode.h"

#define TIFF_FUNCS(X)                                                                                      \
    X(TIFFSetErrorHandler) X(TIFFSetWarningHandler) X(TIFFClientOpen) X(TIFFGetField) X(TIFFGetFieldDefaulted) \
    X(TIFFClose) X(TIFFIsTiled) X(TIFFTileSize) X(TIFFScanlineSize) X(TIFFReadTile) X(TIFFReadScanline)
DSP__DYNLIB(tiff, DSP_SONAME_TIFF, TIFF_FUNCS)

typedef struct mem { const unsigned char *d; size_t size, pos; } mem;

static tsize_t mem_read(thandle_t h, tdata_t buf, tsize_t n)
{
    mem *m = h;
    size_t left = m->size - m->pos, k = (size_t)n < left ? (size_t)n : left;
    memcpy(buf, m->d + m->pos, k);
    m->pos += k;
    return (tsize_t)k;
}
static tsize_t mem_write(thandle_t h, tdata_t buf, tsize_t n) { (void)h; (void)buf; (void)n; return -1; }
static toff_t mem_seek(thandle_t h, toff_t off, int whence)
{
    mem *m = h;
    uint64_t base = whence == SEEK_SET ? 0 : whence == SEEK_CUR ? m->pos : m->size;
    if (base + off > m->size) return (toff_t)-1;
    m->pos = (size_t)(base + off);
    return m->pos;
}
static int mem_close(thandle_t h) { (void)h; return 0; }
static toff_t mem_size(thandle_t h) { return ((mem *)h)->size; }
static int mem_map(thandle_t h, tdata_t *base, toff_t *size) { (void)h; (void)base; (void)size; return 0; }
static void mem_unmap(thandle_t h, tdata_t base, toff_t size) { (void)h; (void)base; (void)size; }
static void quiet(const char *module, const char *fmt, va_list ap) { (void)module; (void)fmt; (void)ap; }

static float sample(const unsigned char *p, int bits, int fmt)
{
    if (fmt == SAMPLEFORMAT_IEEEFP) {
        if (bits == 32) { float f; memcpy(&f, p, 4); return f; }
        double d; memcpy(&d, p, 8); return (float)d;
    }
    if (bits == 8) return p[0] / 255.0f;
    uint16_t v; memcpy(&v, p, 2); return v / 65535.0f;
}

dsp_result dsp__decode_tiff(const unsigned char *data, size_t size, const char *name, dsp_image *out,
                            char *err, size_t n)
{
    memset(out, 0, sizeof *out);   /* the error paths free it */
    if (!dsp__dynlib_open(&tiff_lib, name, "reading TIFF", err, n)) return DSP_ERR_UNSUPPORTED;
    tiff.TIFFSetErrorHandler(quiet);
    tiff.TIFFSetWarningHandler(quiet);
    mem m = {data, size, 0};
    TIFF *t = tiff.TIFFClientOpen(name, "rm", &m, mem_read, mem_write, mem_seek, mem_close, mem_size, mem_map, mem_unmap);
    if (!t) return dsp__fail(err, n, DSP_ERR_FORMAT, "%s: corrupt TIFF", name);
    uint32_t w = 0, h = 0;
    uint16_t bits = 8, spp = 1, fmt = SAMPLEFORMAT_UINT, planar = PLANARCONFIG_CONTIG;
    tiff.TIFFGetField(t, TIFFTAG_IMAGEWIDTH, &w);
    tiff.TIFFGetField(t, TIFFTAG_IMAGELENGTH, &h);
    tiff.TIFFGetFieldDefaulted(t, TIFFTAG_BITSPERSAMPLE, &bits);
    tiff.TIFFGetFieldDefaulted(t, TIFFTAG_SAMPLESPERPIXEL, &spp);
    tiff.TIFFGetFieldDefaulted(t, TIFFTAG_SAMPLEFORMAT, &fmt);
    tiff.TIFFGetFieldDefaulted(t, TIFFTAG_PLANARCONFIG, &planar);
    int ok_fmt = (fmt == SAMPLEFORMAT_UINT && (bits == 8 || bits == 16)) ||
                 (fmt == SAMPLEFORMAT_IEEEFP && (bits == 32 || bits == 64));
    if (!ok_fmt || spp < 1 || spp > 4 || (planar != PLANARCONFIG_CONTIG && spp > 1)) {
        tiff.TIFFClose(t);
        return dsp__fail(err, n, DSP_ERR_UNSUPPORTED, "%s: TIFF with %u-bit %s samples x %u is not supported", name,
                         bits, fmt == SAMPLEFORMAT_IEEEFP ? "float" : "integer", spp);
    }
    dsp_result r = dsp__image_alloc(out, (long)w, (long)h, 4, name, err, n);
    if (r != DSP_OK) { tiff.TIFFClose(t); return r; }
    out->float_samples = fmt == SAMPLEFORMAT_IEEEFP;
    int tiled = tiff.TIFFIsTiled(t);
    uint32_t tw = w, th = 1;
    if (tiled) { tiff.TIFFGetField(t, TIFFTAG_TILEWIDTH, &tw); tiff.TIFFGetField(t, TIFFTAG_TILELENGTH, &th); }
    tmsize_t bufsize = tiled ? tiff.TIFFTileSize(t) : tiff.TIFFScanlineSize(t);
    size_t bps = bits / 8;
    if (bufsize > 0 && !dsp__fits_memory((uint64_t)bufsize)) {
        tiff.TIFFClose(t);
        dsp_image_free(out);
        return dsp__fail(err, n, DSP_ERR_TOO_LARGE, "%s: a TIFF %s of %lld bytes is over the memory limit", name,
                         tiled ? "tile" : "strip", (long long)bufsize);
    }
    /* A tile covers at most the image rounded up to the next tile in each
     * direction, so one of many times the image's own bytes is made up (a
     * 576-byte file asked for a 3 GB tile); small images keep some room, a
     * 16x16 image in 256x256 tiles being valid. */
    uint64_t image_bytes = (uint64_t)w * h * spp * bps;
    if (tiled && bufsize > 0 && (uint64_t)bufsize > 4 * image_bytes + ((uint64_t)4 << 20)) {
        tiff.TIFFClose(t);
        dsp_image_free(out);
        return dsp__fail(err, n, DSP_ERR_FORMAT, "%s: corrupt TIFF: a tile of %lld bytes for an image of %llu",
                         name, (long long)bufsize, (unsigned long long)image_bytes);
    }
    unsigned char *buf = bufsize > 0 ? malloc((size_t)bufsize) : NULL;
    int ok = buf != NULL && tw > 0 && th > 0;
    for (uint32_t y0 = 0; ok && y0 < h; y0 += th)
        for (uint32_t x0 = 0; ok && x0 < w; x0 += tw) {
            ok = tiled ? tiff.TIFFReadTile(t, buf, x0, y0, 0, 0) >= 0 : tiff.TIFFReadScanline(t, buf, y0, 0) >= 0;
            if ((size_t)tw * th * spp * bps > (size_t)bufsize) ok = 0;
            for (uint32_t y = 0; ok && y < th && y0 + y < h; y++)
                for (uint32_t x = 0; x < tw && x0 + x < w; x++) {
                    const unsigned char *p = buf + ((size_t)y * tw + x) * spp * bps;
                    float *o = out->rgba + ((size_t)(y0 + y) * w + x0 + x) * 4;
                    float v[4] = {0, 0, 0, 1};
                    for (int c = 0; c < spp; c++) v[c] = sample(p + c * bps, bits, fmt);
                    if (spp <= 2) { o[0] = o[1] = o[2] = v[0]; o[3] = spp == 2 ? v[1] : 1.0f; }
                    else { o[0] = v[0]; o[1] = v[1]; o[2] = v[2]; o[3] = spp == 4 ? v[3] : 1.0f; }
                }
        }
    free(buf);
    tiff.TIFFClose(t);
    if (!ok) {
        dsp_image_free(out);
        return dsp__fail(err, n, DSP_ERR_FORMAT, "%s: corrupt or truncated TIFF data", name);
    }
    return DSP_OK;
}
