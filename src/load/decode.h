/* decode.h - the image decoders behind dsp_image_load_memory(). Each one
 * takes a whole file in memory, checks the declared size against the limits
 * before allocating, and returns float RGBA (SPEC 1: v / (2^b - 1), missing
 * alpha 1, no colour management). Messages start with the file's name. */
#ifndef DSP_DECODE_H
#define DSP_DECODE_H

#include "core/error.h"

/* height_only: the luma alone (channels 1), never the RGBA image whole;
 * DSP__HEIGHT16 (dsp_dem_load's): 16-bit grey samples kept as they are
 * (samples16), the floats otherwise */
enum { DSP__HEIGHT = 1, DSP__HEIGHT16 = 2 };
dsp_result dsp__decode_png(const unsigned char *data, size_t size, const char *name, int height_only,
                           dsp_image *out, char *err, size_t err_size);
dsp_result dsp__decode_jpeg(const unsigned char *data, size_t size, const char *name,
                            dsp_image *out, char *err, size_t err_size);
dsp_result dsp__decode_tiff(const unsigned char *data, size_t size, const char *name,
                            dsp_image *out, char *err, size_t err_size);
dsp_result dsp__decode_exr(const unsigned char *data, size_t size, const char *name,
                           dsp_image *out, char *err, size_t err_size);
dsp_result dsp__decode_hdr(const unsigned char *data, size_t size, const char *name,
                           dsp_image *out, char *err, size_t err_size);

/* gdal.c: whether a name is one GDAL is asked for (.tif .tiff .hgt .asc
 * .dem .bil), and the loader: band 1 as R = G = B, float samples, nodata
 * filled; with geo, the georeference too (or the refusal of one we do not
 * read). */
int dsp__gdal_name(const char *path);
/* Whether data starts as one of the formats our decoders read. */
int dsp__own_signature(const unsigned char *data, size_t size);
dsp_result dsp__gdal_load(const char *path, dsp_image *out, dsp_georef *geo, int height_only, char *err, size_t n);
dsp_result dsp__gdal_describe(const char *path, dsp_dem_info *info, dsp_georef *geo, char *err, size_t n);
dsp_result dsp__gdal_load_window(const char *path, int x, int y, int w, int h, dsp_image *out, char *err, size_t n);

/* Checks w x h of `channels` floats a pixel against the limits, before
 * anything is allocated. */
dsp_result dsp__check_size(long w, long h, int channels, const char *name, char *err, size_t err_size);
/* dsp__check_size, then allocates the image (channels 4, or a height's 1). */
dsp_result dsp__image_alloc(dsp_image *img, long w, long h, int channels, const char *name,
                            char *err, size_t err_size);
/* A one-channel height map of 16-bit samples (samples16), sample_lo 0 and
 * sample_k 1, after the same size check. */
dsp_result dsp__image_alloc16(dsp_image *img, long w, long h, const char *name, char *err, size_t err_size);

#endif
