/* fuzz_dem.c - libFuzzer harness of DEMs read through GDAL: the first byte
 * picks a DEM name (.asc, .tif, .hgt, .dem, .bil, with an .hdr or .prj
 * beside for some), the rest is the file, loaded by dsp_dem_load as the
 * bake does and by dsp_image_load as render does. A .bil or .asc gets its
 * sidecar from the same bytes (the header GDAL looks for beside it). The
 * oracle of windowed reads: where dsp_dem_describe and dsp_dem_load take
 * the raster, a window (placed by the last bytes) is either refused or
 * holds exactly the whole raster's pixels there, nodata fill included;
 * and describe's range is the whole load's. */
#include <stdint.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include "displace.h"
#include "scratch.h"

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size);

static const char *const names[] = {"a.asc", "a.tif", "N45E006.hgt", "a.dem", "a.bil", "a.ASC", "a.tiff"};

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    const char *dir = scratch_dir("dem");
    if (size < 1) return 0;
    int k = data[0] % (int)(sizeof names / sizeof *names);
    char path[128], side[128] = "";
    snprintf(path, sizeof path, "%s/%s", dir, names[k]);
    scratch_put(path, data + 1, size - 1);
    if (!strcmp(names[k], "a.bil") || !strcmp(names[k], "a.asc")) {   /* a sidecar from the first half */
        snprintf(side, sizeof side, "%s/a.%s", dir, names[k][2] == 'b' ? "hdr" : "prj");
        scratch_put(side, data + 1, (size - 1) / 2);
    }
    char err[256];
    dsp_image img;
    dsp_georef geo;
    if (dsp_dem_load(path, &img, &geo, err, sizeof err) == DSP_OK) {
        dsp_dem_info info;
        dsp_georef g2;
        if (img.channels == 1 && dsp_dem_describe(path, &info, &g2, err, sizeof err) == DSP_OK) {
            float lo = INFINITY, hi = -INFINITY;
            for (size_t i = 0; i < (size_t)img.width * img.height; i++) {
                lo = fminf(lo, dsp_image_height(&img, i));
                hi = fmaxf(hi, dsp_image_height(&img, i));
            }
            if (info.width != img.width || info.height != img.height || info.lo != lo || info.hi != hi) abort();
            const uint8_t *t = data + size - (size > 4 ? 4 : size - 1);
            int ww = 1 + t[0] % img.width, wh = 1 + t[1 % (data + size - t)] % img.height;
            int wx = t[2 % (data + size - t)] % (img.width - ww + 1), wy = t[3 % (data + size - t)] % (img.height - wh + 1);
            dsp_image win;
            if (dsp_dem_load_window(path, wx, wy, ww, wh, &win, err, sizeof err) == DSP_OK) {
                for (int y = 0; y < wh; y++)
                    for (int x = 0; x < ww; x++) {
                        float a = dsp_image_height(&win, (size_t)y * ww + x);
                        float b = dsp_image_height(&img, (size_t)(wy + y) * img.width + wx + x);
                        if (memcmp(&a, &b, sizeof a)) abort();   /* a window's fill is not the whole raster's */
                    }
                dsp_image_free(&win);
            }
            dsp_georef_free(&g2);
        }
        dsp_image_free(&img);
        dsp_georef_free(&geo);
    }
    if (dsp_image_load(path, &img, err, sizeof err) == DSP_OK) dsp_image_free(&img);
    unlink(path);
    if (side[0]) unlink(side);
    return 0;
}
