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
#include "core/limits.h"
#include "load/decode.h"

#define GDAL_FUNCS(X)                                                                                          \
    X(GDALAllRegister) X(GDALOpenEx) X(GDALClose) X(GDALGetRasterXSize) X(GDALGetRasterYSize)                  \
    X(GDALGetRasterCount) X(GDALGetRasterBand) X(GDALRasterIO) X(GDALGetGeoTransform) X(GDALGetProjectionRef)  \
    X(GDALGetRasterNoDataValue) X(CPLSetConfigOption) X(CPLGetLastErrorMsg) X(CPLErrorReset) X(CPLSetErrorHandler) \
    X(CPLQuietErrorHandler) X(OSRNewSpatialReference) X(OSRDestroySpatialReference) X(OSRIsGeographic)          \
    X(OSRIsProjected) X(OSRGetLinearUnits) X(GDALGetFileList) X(CSLDestroy)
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
    gdal.CPLSetConfigOption("GDAL_HTTP_TIMEOUT", "1");      /* and were a network driver reached: no wait */
    gdal.CPLSetConfigOption("CPL_VSIL_CURL_ALLOWED_EXTENSIONS", "none");
    gdal.GDALAllRegister();
}

/* The nearest valid height into every invalid pixel (mask 0) of an image
 * of ch floats a pixel (the height first); the count filled, or -1 when
 * none is valid (or no memory: -2). */
static long fill_invalid(float *px, int ch, int w, int h, uint8_t *valid)
{
    size_t n = (size_t)w * h, head = 0, tail = 0;
    uint32_t *queue = dsp__malloc_big(sizeof *queue * (n ? n : 1));
    if (!queue) return -2;
    for (size_t k = 0; k < n; k++)
        if (valid[k]) queue[tail++] = (uint32_t)k;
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
            queue[tail++] = (uint32_t)m;
        }
    }
    free(queue);
    return filled;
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

dsp_result dsp__gdal_load(const char *path, dsp_image *out, dsp_georef *geo, int height_only, char *err, size_t n)
{
    memset(out, 0, sizeof *out);
    if (!strncmp(path, "/vsi", 4) || strstr(path, "://"))
        return dsp__fail(err, n, DSP_ERR_IO, "%s: not a local file (GDAL's virtual and network paths are not read)",
                         path);
    dsp_result r;
    int fd = dsp__open_input(path, err, n, &r);   /* a regular file, remembered as an input */
    if (fd < 0) return r;
    close(fd);
    if (!dsp__dynlib_open(&gdal_lib, path, "reading DEMs", err, n)) return DSP_ERR_UNSUPPORTED;
    pthread_once(&setup_once, setup);
    gdal.CPLErrorReset();
    GDALDatasetH ds = gdal.GDALOpenEx(path, GDAL_OF_RASTER | GDAL_OF_READONLY, drivers, NULL, NULL);
    if (!ds) {
        const char *why = gdal.CPLGetLastErrorMsg();
        return dsp__fail(err, n, DSP_ERR_FORMAT, "%s: cannot read as a raster%s%s", path, why && *why ? ": " : "",
                         why ? why : "");
    }
    char **files = gdal.GDALGetFileList(ds);   /* the raster and its sidecars (.prj, .hdr): all inputs */
    for (char **f = files; f && *f; f++) dsp_guard_add(*f);
    gdal.CSLDestroy(files);
    int w = gdal.GDALGetRasterXSize(ds), h = gdal.GDALGetRasterYSize(ds);
    uint8_t *valid = NULL;
    if (gdal.GDALGetRasterCount(ds) < 1) r = dsp__fail(err, n, DSP_ERR_FORMAT, "%s: a raster without bands", path);
    else r = dsp__image_alloc(out, w, h, height_only ? 1 : 4, path, err, n);
    const int ch = height_only ? 1 : 4;
    if (r == DSP_OK && geo) r = georeference(ds, path, geo, err, n);
    if (r == DSP_OK && !(valid = dsp__malloc_big((size_t)w * h)))
        r = dsp__fail(err, n, DSP_ERR_NOMEM, "%s: out of memory", path);
    GDALRasterBandH band = r == DSP_OK ? gdal.GDALGetRasterBand(ds, 1) : NULL;
    /* band 1 straight into the height, or R of RGBA rows */
    if (band && gdal.GDALRasterIO(band, GF_Read, 0, 0, w, h, out->rgba, w, h, GDT_Float32, 4 * ch, 4 * ch * w) != CE_None)
        r = dsp__fail(err, n, DSP_ERR_FORMAT, "%s: cannot read its samples: %s", path, gdal.CPLGetLastErrorMsg());
    if (r == DSP_OK) {
        int has_nodata = 0;
        double nodata = gdal.GDALGetRasterNoDataValue(band, &has_nodata);
        float nd = (float)nodata;
        for (size_t k = 0; k < (size_t)w * h; k++) {
            float v = out->rgba[(size_t)ch * k];
            valid[k] = isfinite(v) && !(has_nodata && v == nd) && fabsf(v) < 1e30f;
        }
        long filled = fill_invalid(out->rgba, ch, w, h, valid);
        if (filled == -1) r = dsp__fail(err, n, DSP_ERR_FORMAT, "%s: every sample is nodata or not a number", path);
        else if (filled < 0) r = dsp__fail(err, n, DSP_ERR_NOMEM, "%s: out of memory", path);
        else if (geo) geo->nodata_filled = filled;
    }
    free(valid);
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

void dsp_georef_free(dsp_georef *geo)
{
    if (!geo) return;
    free(geo->crs_wkt);
    memset(geo, 0, sizeof *geo);
}
