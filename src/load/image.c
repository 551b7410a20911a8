/* image.c - dsp_image_load(): reads a file whole and hands it to the decoder
 * its signature names; a DEM our decoders do not read (a signed or 64-bit
 * TIFF, .hgt, .asc, .dem, .bil) goes to GDAL (gdal.c). dsp_dem_load(): the
 * same with the georeference. Knows no format's internals. */
#include <errno.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "core/file.h"
#include "core/mathx.h"
#include "core/limits.h"
#include "load/decode.h"

/* A file bigger than this cannot hold an image within the pixel limit in any
 * format we read (uncompressed 16-bit RGBA at the limit is 512 MiB). */
#define DSP__MAX_FILE_BYTES (600L * 1024 * 1024)

/* The format a file's first bytes name; 0 when none of ours. */
enum { SIG_NONE, SIG_PNG, SIG_JPEG, SIG_HDR, SIG_TIFF, SIG_EXR };
static int signature(const unsigned char *d, size_t size)
{
    static const unsigned char png_sig[8] = {0x89, 'P', 'N', 'G', '\r', '\n', 0x1a, '\n'};
    if (size >= 8 && memcmp(d, png_sig, 8) == 0) return SIG_PNG;
    if (size >= 3 && d[0] == 0xff && d[1] == 0xd8 && d[2] == 0xff) return SIG_JPEG;
    if (size >= 2 && d[0] == '#' && d[1] == '?') return SIG_HDR;
    if (size >= 4 && ((d[0] == 'I' && d[1] == 'I' && d[2] == 42 && d[3] == 0) ||
                      (d[0] == 'M' && d[1] == 'M' && d[2] == 0 && d[3] == 42)))
        return SIG_TIFF;
    if (size >= 4 && d[0] == 0x76 && d[1] == 0x2f && d[2] == 0x31 && d[3] == 0x01) return SIG_EXR;
    return SIG_NONE;
}

int dsp__own_signature(const unsigned char *d, size_t size) { return signature(d, size) != SIG_NONE; }

dsp_result dsp_image_load_memory(const void *data, size_t size, const char *name,
                                 dsp_image *out, char *err, size_t err_size)
{
    const unsigned char *d = data;
    memset(out, 0, sizeof *out);
    switch (signature(d, size)) {
    case SIG_PNG: return dsp__decode_png(d, size, name, 0, out, err, err_size);
    case SIG_JPEG: return dsp__decode_jpeg(d, size, name, out, err, err_size);
    case SIG_HDR: return dsp__decode_hdr(d, size, name, out, err, err_size);
    case SIG_TIFF: return dsp__decode_tiff(d, size, name, out, err, err_size);
    case SIG_EXR: return dsp__decode_exr(d, size, name, out, err, err_size);
    }
    return dsp__fail(err, err_size, DSP_ERR_FORMAT,
                     "%s: not a PNG, JPEG, Radiance HDR, TIFF or OpenEXR image", name);
}

/* A file as an image, or as a height map (the luma alone, decoded so where
 * the format allows: a PNG row by row, a raster's band 1 by GDAL). */
static dsp_result load_file(const char *path, int height_only, dsp_image *out, char *err, size_t err_size)
{
    memset(out, 0, sizeof *out);
    unsigned char *buf;
    size_t size;
    dsp_result r = dsp__read_input(path, DSP__MAX_FILE_BYTES, &buf, &size, err, err_size);
    int foreign = 0;   /* no signature of ours: GDAL's word on it beats "not a PNG, JPEG ..." */
    if (r == DSP_OK) {
        if (height_only && signature(buf, size) == SIG_PNG) r = dsp__decode_png(buf, size, path, height_only, out, err, err_size);
        else r = dsp_image_load_memory(buf, size, path, out, err, err_size);
        foreign = r == DSP_ERR_FORMAT && !dsp__own_signature(buf, size);
    }
    free(buf);
    /* not ours to read (a foreign file, or a TIFF of samples we do not take),
     * under a DEM's name: GDAL's; where GDAL fails too, our cause stands
     * unless we had none */
    if ((foreign || r == DSP_ERR_UNSUPPORTED) && dsp__gdal_name(path)) {
        char why[512];
        dsp_result g = dsp__gdal_load(path, out, NULL, height_only, why, sizeof why);
        if (g == DSP_OK || foreign) {
            if (g != DSP_OK && err && err_size) snprintf(err, err_size, "%s", why);
            r = g;
        }
    }
    if (r == DSP_OK && height_only) r = dsp_image_to_height(out);
    return r;
}

dsp_result dsp_image_load(const char *path, dsp_image *out, char *err, size_t err_size)
{
    return load_file(path, 0, out, err, err_size);
}

dsp_result dsp_height_load(const char *path, dsp_image *out, char *err, size_t err_size)
{
    return load_file(path, DSP__HEIGHT, out, err, err_size);
}

dsp_result dsp_dem_load(const char *path, dsp_image *heights, dsp_georef *geo, char *err, size_t err_size)
{
    memset(geo, 0, sizeof *geo);
    if (!dsp__gdal_name(path)) return load_file(path, DSP__HEIGHT16, heights, err, err_size);
    dsp_result r = dsp__gdal_load(path, heights, geo, DSP__HEIGHT16, err, err_size);
    if (r != DSP_OK || geo->valid) return r;
    /* no georeference: an image, read as dsp_height_load reads it (a TIFF's
     * luma, not its first band), where our decoders take it */
    dsp_image own;
    char why[8];
    if (load_file(path, DSP__HEIGHT16, &own, why, sizeof why) == DSP_OK) {
        dsp_image_free(heights);
        *heights = own;
    }
    return DSP_OK;
}

static dsp_result need_dem(const char *path, char *err, size_t n)
{
    if (dsp__gdal_name(path)) return DSP_OK;
    return dsp__fail(err, n, DSP_ERR_UNSUPPORTED, "%s: windows are read from GDAL rasters (.tif .hgt .asc .dem .bil)", path);
}

dsp_result dsp_dem_describe(const char *path, dsp_dem_info *info, dsp_georef *geo, char *err, size_t err_size)
{
    memset(info, 0, sizeof *info);
    memset(geo, 0, sizeof *geo);
    dsp_result r = need_dem(path, err, err_size);
    if (r == DSP_OK) r = dsp__gdal_describe(path, info, geo, err, err_size);
    if (r == DSP_OK && !geo->valid)     /* dsp_dem_load reads such a TIFF with our decoders: not the same heights */
        r = dsp__fail(err, err_size, DSP_ERR_UNSUPPORTED, "%s: no georeference: read it whole (dsp_dem_load)", path);
    if (r != DSP_OK) { memset(info, 0, sizeof *info); dsp_georef_free(geo); }
    return r;
}

dsp_result dsp_dem_load_window(const char *path, int x, int y, int w, int h, dsp_image *heights, char *err,
                               size_t err_size)
{
    memset(heights, 0, sizeof *heights);
    dsp_result r = need_dem(path, err, err_size);
    return r != DSP_OK ? r : dsp__gdal_load_window(path, x, y, w, h, heights, err, err_size);
}
