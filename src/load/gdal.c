/* gdal.c - rasters through GDAL: DEMs as they come (GeoTIFF of any sample
 * type, SRTM .hgt, ESRI ASCII grids, USGS DEM, ESRI .bil), the first band
 * read as float, with their georeference. GDAL is opened on first use, like
 * assimp, never linked. What it may read is narrowed twice: only the file
 * drivers below (none of which names another resource; VRT, the network
 * and archive drivers are not among them), and never a name GDAL reads as
 * a virtual file system or a URL (/vsi..., scheme://). GDAL writes no
 * sidecar (.aux.xml) and says nothing on stderr: its last message is the
 * cause in ours.
 *
 * nodata and NaN samples never become spikes: each takes the height of the
 * nearest valid pixel (4-neighbour steps, the first found on a tie, scan
 * order), so the bound of a bake holds on every pixel; a raster with no
 * valid sample is refused. Georeference (dsp_dem_load only): a north-up
 * geotransform (no rotation) in a projected CRS in metres; geographic CRSs
 * (degrees), other linear units and rotated transforms are refused with
 * the gdalwarp line that fixes them. Does not resample, reproject or read
 * more than band 1. */
#include <gdal/cpl_conv.h>
#include <gdal/cpl_string.h>
#include <gdal/gdal.h>
#include <gdal/ogr_srs_api.h>
#include <math.h>
#include <pthread.h>
#include <stdlib.h>
#include <string.h>
#include <strings.h>
#include <unistd.h>

#include "core/dynlib.h"
#include "core/file.h"
#include "core/heights.h"
#include "core/limits.h"
#include "load/decode.h"

#define GDAL_FUNCS(X)                                                                                          \
    X(GDALAllRegister) X(GDALOpenEx) X(GDALClose) X(GDALGetRasterXSize) X(GDALGetRasterYSize)                  \
    X(GDALGetRasterCount) X(GDALGetRasterBand) X(GDALRasterIO) X(GDALGetGeoTransform) X(GDALGetProjectionRef)  \
    X(GDALGetRasterNoDataValue) X(CPLSetConfigOption) X(CPLGetLastErrorMsg) X(CPLErrorReset) X(CPLSetErrorHandler) \
    X(CPLQuietErrorHandler) X(OSRNewSpatialReference) X(OSRDestroySpatialReference) X(OSRIsGeographic)          \
    X(OSRIsProjected) X(OSRGetLinearUnits) X(GDALGetFileList) X(CSLDestroy) X(GDALGetBlockSize)          \
    X(GDALGetRasterDataType) X(GDALGetDataTypeSizeBytes)
DSP__DYNLIB(gdal, DSP_SONAME_GDAL, GDAL_FUNCS)

static const char *const drivers[] = {"GTiff", "COG", "SRTMHGT", "AAIGrid", "USGSDEM", "EHdr", NULL};

int dsp__gdal_name(const char *path)
{
    static const char *const ext[] = {"tif", "tiff", "hgt", "asc", "dem", "bil"};
    const char *slash = strrchr(path, '/'), *dot = strrchr(slash ? slash : path, '.');
    for (size_t k = 0; dot && k < sizeof ext / sizeof *ext; k++)
        if (!strcasecmp(dot + 1, ext[k])) return 1;
    return 0;
}

static pthread_once_t setup_once = PTHREAD_ONCE_INIT;
static void setup(void)
{
    gdal.CPLSetErrorHandler(gdal.CPLQuietErrorHandler);
    gdal.CPLSetConfigOption("GDAL_PAM_ENABLED", "NO");      /* no .aux.xml written beside an input */
    gdal.CPLSetConfigOption("GDAL_CACHEMAX", "16");         /* MB of blocks: we read each once, in order
                                                               (its default, 5% of RAM, would hold more
                                                               of a large raster than a tile needs) */
    gdal.CPLSetConfigOption("GDAL_HTTP_TIMEOUT", "1");      /* and were a network driver reached: no wait */
    gdal.CPLSetConfigOption("CPL_VSIL_CURL_ALLOWED_EXTENSIONS", "none");
    gdal.GDALAllRegister();
}

/* The nearest valid height into every invalid pixel (mask 0) of an image
 * of ch floats a pixel (the height first): a breadth-first search from
 * every valid pixel at once, seeded in scan order, 4-neighbour steps, so a
 * pixel takes the first found of its nearest. dist, when given, gets each
 * pixel's number of steps (0: valid). The count filled, or -1 when none is
 * valid (or no memory: -2). */
static long fill_invalid(float *px, int ch, int w, int h, uint8_t *valid, uint32_t *dist)
{
    size_t n = (size_t)w * h, head = 0, tail = 0;
    uint32_t *queue = dsp__malloc_big(sizeof *queue * (n ? n : 1));
    if (!queue) return -2;
    for (size_t k = 0; k < n; k++)
        if (valid[k]) {
            queue[tail++] = (uint32_t)k;
            if (dist) dist[k] = 0;
        }
    long filled = (long)(n - tail);
    if (tail == 0) { free(queue); return -1; }
    while (head < tail) {
        uint32_t k = queue[head++];
        int x = (int)(k % (uint32_t)w), y = (int)(k / (uint32_t)w);
        const int nb[4][2] = {{x - 1, y}, {x + 1, y}, {x, y - 1}, {x, y + 1}};
        for (int d = 0; d < 4; d++) {
            if (nb[d][0] < 0 || nb[d][1] < 0 || nb[d][0] >= w || nb[d][1] >= h) continue;
            size_t m = (size_t)nb[d][1] * w + (size_t)nb[d][0];
            if (valid[m]) continue;
            valid[m] = 1;
            px[(size_t)ch * m] = px[(size_t)ch * k];
            if (dist) dist[m] = dist[k] + 1;
            queue[tail++] = (uint32_t)m;
        }
    }
    free(queue);
    return filled;
}

/* Whether sample v counts: finite, not nodata, not absurd. */
static inline int is_valid(float v, int has_nodata, float nodata)
{
    return isfinite(v) && !(has_nodata && v == nodata) && fabsf(v) < 1e30f;
}

/* The georeference of ds: 0 when it has a usable one or none at all; else
 * the refusal. */
static dsp_result georeference(GDALDatasetH ds, const char *path, dsp_georef *geo, char *err, size_t n)
{
    double t[6];
    if (gdal.GDALGetGeoTransform(ds, t) != CE_None) return DSP_OK;   /* plain raster: pixels */
    for (int k = 0; k < 6; k++)
        if (!isfinite(t[k])) return dsp__fail(err, n, DSP_ERR_FORMAT, "%s: its geotransform is not finite", path);
    if (t[2] != 0 || t[4] != 0)
        return dsp__fail(err, n, DSP_ERR_UNSUPPORTED, "%s: a rotated or sheared geotransform: make it north-up "
                         "first (gdalwarp in.tif out.tif)", path);
    if (!(t[1] > 0) || !(t[5] < 0))
        return dsp__fail(err, n, DSP_ERR_UNSUPPORTED, "%s: pixels of %g x %g: only north-up rasters (width > 0, "
                         "height < 0) are read; gdalwarp in.tif out.tif makes one", path, t[1], t[5]);
    const char *wkt = gdal.GDALGetProjectionRef(ds);
    if (wkt && *wkt) {
        OGRSpatialReferenceH srs = gdal.OSRNewSpatialReference(wkt);
        if (!srs) return dsp__fail(err, n, DSP_ERR_FORMAT, "%s: its coordinate system does not parse", path);
        char *unit = NULL;
        int geographic = gdal.OSRIsGeographic(srs), projected = gdal.OSRIsProjected(srs);
        double metres = projected ? gdal.OSRGetLinearUnits(srs, &unit) : 0;
        char unit_name[64];
        snprintf(unit_name, sizeof unit_name, "%s", unit ? unit : "?");
        gdal.OSRDestroySpatialReference(srs);
        if (geographic)
            return dsp__fail(err, n, DSP_ERR_UNSUPPORTED, "%s: a geographic coordinate system (degrees): project it "
                             "to metres first (gdalwarp -t_srs EPSG:32632 in.tif out.tif, your UTM zone)", path);
        if (!projected)
            return dsp__fail(err, n, DSP_ERR_UNSUPPORTED, "%s: a coordinate system that is not projected", path);
        if (fabs(metres - 1.0) > 1e-9)
            return dsp__fail(err, n, DSP_ERR_UNSUPPORTED, "%s: a coordinate system in %s (%g m): only metres are "
                             "read (gdalwarp -t_srs with a metric CRS)", path, unit_name, metres);
        if (!(geo->crs_wkt = strdup(wkt))) return dsp__fail(err, n, DSP_ERR_NOMEM, "%s: out of memory", path);
    }
    memcpy(geo->transform, t, sizeof t);
    geo->valid = true;
    return DSP_OK;
}

/* Opens path as a raster of one band or more, remembered as an input with
 * its sidecars; the dataset or NULL with the reason. */
static GDALDatasetH open_raster(const char *path, char *err, size_t n, dsp_result *why)
{
    if (!strncmp(path, "/vsi", 4) || strstr(path, "://")) {
        *why = dsp__fail(err, n, DSP_ERR_IO, "%s: not a local file (GDAL's virtual and network paths are not read)", path);
        return NULL;
    }
    int fd = dsp__open_input(path, err, n, why);   /* a regular file, remembered as an input */
    if (fd < 0) return NULL;
    close(fd);
    if (!dsp__dynlib_open(&gdal_lib, path, "reading DEMs", err, n)) { *why = DSP_ERR_UNSUPPORTED; return NULL; }
    pthread_once(&setup_once, setup);
    gdal.CPLErrorReset();
    GDALDatasetH ds = gdal.GDALOpenEx(path, GDAL_OF_RASTER | GDAL_OF_READONLY, drivers, NULL, NULL);
    if (!ds) {
        const char *msg = gdal.CPLGetLastErrorMsg();
        *why = dsp__fail(err, n, DSP_ERR_FORMAT, "%s: cannot read as a raster%s%s", path, msg && *msg ? ": " : "",
                         msg ? msg : "");
        return NULL;
    }
    char **files = gdal.GDALGetFileList(ds);   /* the raster and its sidecars (.prj, .hdr): all inputs */
    for (char **f = files; f && *f; f++) dsp_guard_add(*f);
    gdal.CSLDestroy(files);
    if (gdal.GDALGetRasterCount(ds) < 1) {
        *why = dsp__fail(err, n, DSP_ERR_FORMAT, "%s: a raster without bands", path);
        gdal.GDALClose(ds);
        return NULL;
    }
    /* GDAL reads a block at a time as the file declares it, of every band
     * where they are interleaved: a block far larger than the raster's
     * first band (a strip of 2^16 rows over 40, or 40,000 bands) is a bomb */
    GDALRasterBandH band = gdal.GDALGetRasterBand(ds, 1);
    int bx = 0, by = 0;
    gdal.GDALGetBlockSize(band, &bx, &by);
    uint64_t w = (uint64_t)gdal.GDALGetRasterXSize(ds), h = (uint64_t)gdal.GDALGetRasterYSize(ds);
    uint64_t block = (uint64_t)(bx > 0 ? bx : 1) * (uint64_t)(by > 0 ? by : 1) *
                     (uint64_t)gdal.GDALGetDataTypeSizeBytes(gdal.GDALGetRasterDataType(band)) *
                     (uint64_t)gdal.GDALGetRasterCount(ds);
    if (block > 8 * w * h + (1u << 20) || !dsp__fits_memory(block)) {
        *why = dsp__fail(err, n, DSP_ERR_FORMAT, "%s: blocks of %dx%d samples x %d bands, far larger than its "
                         "%llux%llu raster", path, bx, by, gdal.GDALGetRasterCount(ds), (unsigned long long)w,
                         (unsigned long long)h);
        gdal.GDALClose(ds);
        return NULL;
    }
    return ds;
}

/* Band 1's samples in columns x .. x + w - 1 of rows y .. y + h - 1 into
 * px, ch floats a pixel (the height first). */
static dsp_result read_rows(GDALDatasetH ds, const char *path, int x, int y, int w, int h, float *px, int ch,
                            char *err, size_t n)
{
    GDALRasterBandH band = gdal.GDALGetRasterBand(ds, 1);
    if (!band || gdal.GDALRasterIO(band, GF_Read, x, y, w, h, px, w, h, GDT_Float32, 4 * ch, 4 * ch * w) != CE_None)
        return dsp__fail(err, n, DSP_ERR_FORMAT, "%s: cannot read its samples: %s", path, gdal.CPLGetLastErrorMsg());
    return DSP_OK;
}

static float nodata_of(GDALDatasetH ds, int *has)
{
    *has = 0;
    return (float)gdal.GDALGetRasterNoDataValue(gdal.GDALGetRasterBand(ds, 1), has);
}

/* Band 1's w x h samples from (x, y) as out's samples16, when they are 8 or
 * 16-bit integers and none is nodata: *got 1 (a signed band biased by
 * 32768, sample_lo taking it back; the heights are the floats
 * read_rows() gives, to the bit). Integers with nodata among them: *got 2,
 * out holds them as those floats (one float a pixel), the holes still to
 * fill, so that they are not read twice. Else *got 0 and out empty. */
static dsp_result read_samples16(GDALDatasetH ds, const char *path, int x, int y, int w, int h, dsp_image *out,
                                 int *got, char *err, size_t n)
{
    *got = 0;
    GDALRasterBandH band = gdal.GDALGetRasterBand(ds, 1);
    GDALDataType t = gdal.GDALGetRasterDataType(band);
    if (t != GDT_Byte && t != GDT_UInt16 && t != GDT_Int16) return DSP_OK;
    dsp_result r = dsp__image_alloc16(out, w, h, path, err, n);
    if (r != DSP_OK) return r;
    const int sgn = t == GDT_Int16;
    uint16_t *s = out->samples16;
    if (gdal.GDALRasterIO(band, GF_Read, x, y, w, h, s, w, h, sgn ? GDT_Int16 : GDT_UInt16, 2, 2 * (GSpacing)w) != CE_None) {
        dsp_image_free(out);
        return dsp__fail(err, n, DSP_ERR_FORMAT, "%s: cannot read its samples: %s", path, gdal.CPLGetLastErrorMsg());
    }
    const size_t count = (size_t)w * (size_t)h;
    if (sgn)
        for (size_t k = 0; k < count; k++) s[k] ^= 0x8000;   /* two's complement + 32768 */
    out->sample_lo = sgn ? 32768.0f : 0.0f;
    int has = 0;
    float nd = nodata_of(ds, &has);
    size_t hole = 0;
    while (has && hole < count && dsp__sample16(s[hole], out->sample_lo, 1.0f) != nd) hole++;
    out->float_samples = true;
    *got = 1;
    if (!has || hole == count) return DSP_OK;
    float *f = dsp__malloc_big(sizeof(float) * count);   /* a hole: filled, in floats */
    if (!f) {
        dsp_image_free(out);
        return dsp__fail(err, n, DSP_ERR_NOMEM, "%s: out of memory", path);
    }
    for (size_t k = 0; k < count; k++) f[k] = dsp__sample16(s[k], out->sample_lo, 1.0f);
    free(out->samples16);
    *out = (dsp_image){.width = w, .height = h, .rgba = f, .channels = 1, .float_samples = true};
    *got = 2;
    return DSP_OK;
}

/* Marks px's valid samples and fills the others (fill_invalid). */
static dsp_result fill_nodata(GDALDatasetH ds, const char *path, float *px, int ch, int w, int h, uint32_t *dist,
                              long *filled, char *err, size_t n)
{
    int has = 0;
    float nd = nodata_of(ds, &has);
    uint8_t *valid = dsp__malloc_big((size_t)w * h);
    if (!valid) return dsp__fail(err, n, DSP_ERR_NOMEM, "%s: out of memory", path);
    for (size_t k = 0; k < (size_t)w * h; k++) valid[k] = (uint8_t)is_valid(px[(size_t)ch * k], has, nd);
    *filled = fill_invalid(px, ch, w, h, valid, dist);
    free(valid);
    if (*filled == -1) return dsp__fail(err, n, DSP_ERR_FORMAT, "%s: every sample is nodata or not a number", path);
    if (*filled < 0) return dsp__fail(err, n, DSP_ERR_NOMEM, "%s: out of memory", path);
    return DSP_OK;
}

dsp_result dsp__gdal_load(const char *path, dsp_image *out, dsp_georef *geo, int height_only, char *err, size_t n)
{
    memset(out, 0, sizeof *out);
    dsp_result r;
    GDALDatasetH ds = open_raster(path, err, n, &r);
    if (!ds) return r;
    int w = gdal.GDALGetRasterXSize(ds), h = gdal.GDALGetRasterYSize(ds);
    const int ch = height_only ? 1 : 4;
    long filled = 0;
    if (w > DSP_MAX_IMAGE_SIDE || h > DSP_MAX_IMAGE_SIDE || (uint64_t)w * (uint64_t)h > DSP_MAX_IMAGE_PIXELS)
        r = dsp__fail(err, n, DSP_ERR_UNSUPPORTED, "%s: %dx%d pixels, over what is read whole (%d a side, %u pixels): "
                      "bake it as tiles with --max-error, which read a window each", path, w, h, DSP_MAX_IMAGE_SIDE,
                      DSP_MAX_IMAGE_PIXELS);
    if (r == DSP_OK && geo) r = georeference(ds, path, geo, err, n);
    int got16 = 0;
    if (r == DSP_OK && height_only == DSP__HEIGHT16) r = read_samples16(ds, path, 0, 0, w, h, out, &got16, err, n);
    if (r == DSP_OK && !got16) r = dsp__image_alloc(out, w, h, ch, path, err, n);
    if (r == DSP_OK && !got16) r = read_rows(ds, path, 0, 0, w, h, out->rgba, ch, err, n);   /* straight into the height, or R of RGBA */
    if (r == DSP_OK && got16 != 1) r = fill_nodata(ds, path, out->rgba, ch, w, h, NULL, &filled, err, n);
    if (r == DSP_OK && geo) geo->nodata_filled = filled;
    gdal.GDALClose(ds);
    if (r != DSP_OK) {
        dsp_image_free(out);
        if (geo) dsp_georef_free(geo);
        return r;
    }
    for (size_t k = 0; k < (size_t)w * h && ch == 4; k++) {
        float *p = out->rgba + 4 * k;
        p[1] = p[2] = p[0];
        p[3] = 1.0f;
    }
    out->float_samples = true;
    return DSP_OK;
}

/* Rows a strip at a time: never more than STRIP rows of the raster held. */
enum { STRIP = 64 };

dsp_result dsp__gdal_describe(const char *path, dsp_dem_info *info, dsp_georef *geo, char *err, size_t n)
{
    memset(info, 0, sizeof *info);
    memset(geo, 0, sizeof *geo);
    dsp_result r;
    GDALDatasetH ds = open_raster(path, err, n, &r);
    if (!ds) return r;
    int w = gdal.GDALGetRasterXSize(ds), h = gdal.GDALGetRasterYSize(ds), has = 0;
    float nd = nodata_of(ds, &has), lo = INFINITY, hi = -INFINITY, *strip = NULL;
    if (w < 2 || h < 2 || w > DSP_MAX_DEM_SIDE || h > DSP_MAX_DEM_SIDE)
        r = dsp__fail(err, n, DSP_ERR_UNSUPPORTED, "%s: %d x %d pixels: a DEM is 2 .. %d a side", path, w, h,
                      DSP_MAX_DEM_SIDE);
    else r = georeference(ds, path, geo, err, n);
    if (r == DSP_OK && !(strip = dsp__malloc_big(sizeof(float) * (size_t)w * STRIP)))
        r = dsp__fail(err, n, DSP_ERR_NOMEM, "%s: out of memory", path);
    uint64_t bad = 0;
    for (int y = 0; r == DSP_OK && y < h; y += STRIP) {
        int rows = h - y < STRIP ? h - y : STRIP;
        r = read_rows(ds, path, 0, y, w, rows, strip, 1, err, n);
        for (size_t k = 0; r == DSP_OK && k < (size_t)w * rows; k++) {
            float v = strip[k];
            if (!is_valid(v, has, nd)) { bad++; continue; }
            lo = v < lo ? v : lo;
            hi = v > hi ? v : hi;
        }
    }
    free(strip);
    if (r == DSP_OK && !(lo <= hi)) r = dsp__fail(err, n, DSP_ERR_FORMAT, "%s: every sample is nodata or not a number", path);
    gdal.GDALClose(ds);
    if (r != DSP_OK) { dsp_georef_free(geo); return r; }
    *info = (dsp_dem_info){w, h, lo, hi, bad};
    geo->nodata_filled = (long)bad;
    return DSP_OK;
}

/* The widest margin read around a window for its nodata fill. */
#define FILL_MARGIN_MAX 1024

/* Whether every pixel of the window (wx, wy, ww, wh inside region R of
 * rw x rh at rx, ry, in a raster of W x H) is filled exactly as in the
 * whole raster: its fill steps d, and one more, stay inside R, so no pixel
 * beyond R is as near or nearer, or on a path to it (sides of R on the
 * raster's border have nothing beyond). */
static int window_exact(const uint32_t *dist, int rx, int ry, int rw, int rh, int wx, int wy, int ww, int wh, int W, int H)
{
    for (int y = wy; y < wy + wh; y++)
        for (int x = wx; x < wx + ww; x++) {
            uint32_t d = dist[(size_t)(y - ry) * rw + (x - rx)];
            if (!d) continue;
            int64_t room = INT64_MAX;
            if (rx > 0) room = x - rx + 1 < room ? x - rx + 1 : room;
            if (ry > 0) room = y - ry + 1 < room ? y - ry + 1 : room;
            if (rx + rw < W) room = rx + rw - x < room ? rx + rw - x : room;
            if (ry + rh < H) room = ry + rh - y < room ? ry + rh - y : room;
            if ((int64_t)d + 1 >= room) return 0;
        }
    return 1;
}

dsp_result dsp__gdal_load_window(const char *path, int x, int y, int w, int h, dsp_image *out, char *err, size_t n)
{
    memset(out, 0, sizeof *out);
    dsp_result r;
    GDALDatasetH ds = open_raster(path, err, n, &r);
    if (!ds) return r;
    int W = gdal.GDALGetRasterXSize(ds), H = gdal.GDALGetRasterYSize(ds);
    if (x < 0 || y < 0 || w < 1 || h < 1 || x > W - w || y > H - h) {
        gdal.GDALClose(ds);
        return dsp__fail(err, n, DSP_ERR_INVALID_ARG, "%s: window %dx%d at %d,%d is outside its %dx%d pixels", path, w,
                         h, x, y, W, H);
    }
    int exact = 0;
    r = read_samples16(ds, path, x, y, w, h, out, &exact, err, n);   /* no hole in it: its samples, no fill */
    if (r == DSP_OK && exact == 1) {
        gdal.GDALClose(ds);
        return DSP_OK;
    }
    dsp_image_free(out);   /* holes: filled from a margin around the window */
    exact = 0;
    if (r == DSP_OK) r = dsp__image_alloc(out, w, h, 1, path, err, n);
    /* a margin that grows until the fill is the whole raster's */
    for (int margin = 16; r == DSP_OK && !exact && margin <= FILL_MARGIN_MAX; margin *= 8) {
        int rx = x - margin < 0 ? 0 : x - margin, ry = y - margin < 0 ? 0 : y - margin;
        int rw = (x + w + margin > W ? W : x + w + margin) - rx, rh = (y + h + margin > H ? H : y + h + margin) - ry;
        size_t rn = (size_t)rw * rh;
        float *px = dsp__fits_memory(13 * rn) ? dsp__malloc_big(sizeof(float) * rn) : NULL;   /* and the fill's 9 */
        uint32_t *dist = px ? dsp__malloc_big(sizeof(uint32_t) * rn) : NULL;
        long filled = 0;
        if (!dist) r = dsp__fail(err, n, DSP_ERR_NOMEM, "%s: out of memory for a %dx%d window", path, rw, rh);
        if (r == DSP_OK) r = read_rows(ds, path, rx, ry, rw, rh, px, 1, err, n);
        if (r == DSP_OK) r = fill_nodata(ds, path, px, 1, rw, rh, dist, &filled, err, n);
        if (r == DSP_ERR_FORMAT && filled == -1) {   /* none valid near: a wider margin may hold some */
            free(px);
            free(dist);
            r = DSP_OK;
            continue;
        }
        if (r == DSP_OK && (exact = window_exact(dist, rx, ry, rw, rh, x, y, w, h, W, H)))
            for (int j = 0; j < h; j++)
                memcpy(out->rgba + (size_t)j * w, px + (size_t)(y - ry + j) * rw + (x - rx), sizeof(float) * (size_t)w);
        free(px);
        free(dist);
    }
    if (r == DSP_OK && !exact)
        r = dsp__fail(err, n, DSP_ERR_UNSUPPORTED, "%s: nodata runs over %d pixels across the window's edge (read "
                      "the whole raster)", path, FILL_MARGIN_MAX);
    gdal.GDALClose(ds);
    if (r != DSP_OK) { dsp_image_free(out); return r; }
    out->float_samples = true;
    return DSP_OK;
}

void dsp_georef_free(dsp_georef *geo)
{
    if (!geo) return;
    free(geo->crs_wkt);
    memset(geo, 0, sizeof *geo);
}
