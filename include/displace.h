/* displace.h - the one public header of libdisplace.
 *
 * libdisplace renders the displacement effect of SPEC.md: a quad subdivided
 * into a vertex grid, every vertex moved along +z by a height map, shaded per
 * pixel with an environment reflection, a fresnel blend and an RGBA decal;
 * or any mesh subdivided and displaced (SPEC 9). It also writes the displaced
 * surface as mesh files. Two backends take the same scene: the CPU renderer
 * and OpenGL 3.3 (headless EGL).
 *
 * Conventions (after sokol_gfx.h):
 *   - every public name starts with dsp_, private ones with dsp__;
 *   - a zero-initialised desc struct means "the SPEC defaults"; where zero is
 *     a legal value but not the default, a bit of dsp_scene.zero_is_value
 *     says the 0 is meant;
 *   - enums have 0 = default;
 *   - memory is owned by the caller: images and meshes are borrowed for the
 *     call, never kept by address (a renderer's caches compare their
 *     content, so an image edited in place or a struct reused for new
 *     pixels gives the frame of the new pixels), the output buffer is the
 *     caller's; for the quad grid a renderer allocates only when it is
 *     created or the scene grows, never per frame (a mesh whose displacement
 *     changes is subdivided again, with its own buffers).
 *
 * Threads: every function may be called from any thread. Functions that
 * take no dsp_renderer (loading, writing, baking, the animation helpers,
 * dsp_build_info, the built-in assets, which are made once) may run
 * concurrently with each other and with renderers, provided no two calls
 * share an output. A dsp_renderer serves one call at a time: a render call
 * made while another thread is in one on the same renderer returns
 * DSP_ERR_BUSY at once and touches nothing (its frame, error line and
 * stage times stay the other call's). dsp_renderer_destroy must not run
 * concurrently with any call on the same renderer. Different renderers are
 * independent and may render at the same time.
 *
 * Minimal use:
 *     dsp_renderer *r;
 *     dsp_renderer_create(&(dsp_renderer_desc){0}, &r);
 *     dsp_scene scene = {0};                 // built-in scene, 1280x720
 *     uint8_t *rgba = malloc(1280 * 720 * 4);
 *     dsp_render(r, &scene, rgba);           // RGBA8, row 0 at the top
 *     dsp_renderer_destroy(r);
 */
#ifndef DISPLACE_H
#define DISPLACE_H

#include <stdbool.h>
#include <stddef.h>
#include <stdint.h>

#ifdef __cplusplus
extern "C" {
#endif

#define DSP_VERSION_MAJOR 0
#define DSP_VERSION_MINOR 2
#define DSP_VERSION_PATCH 0
#define DSP_VERSION_STRING "0.2.0"
/* The version of the library linked (DSP_VERSION_STRING is the header's). */
const char *dsp_version(void);
/* One line on what this build can run: the CPU kernels (the one this CPU
 * takes first) and the backends compiled in. A constant string, made once. */
const char *dsp_build_info(void);

/* Result codes; dsp_result_str() gives a one-line English text for each. */
typedef enum dsp_result {
    DSP_OK = 0,
    DSP_ERR_INVALID_ARG,   /* a parameter is NaN, out of range or inconsistent */
    DSP_ERR_IO,            /* a file could not be opened, read or written */
    DSP_ERR_FORMAT,        /* not an image we read, or a corrupt / truncated one */
    DSP_ERR_UNSUPPORTED,   /* a valid file using a feature we do not read */
    DSP_ERR_TOO_LARGE,     /* an image side or pixel count above the limits */
    DSP_ERR_NOMEM,         /* an allocation failed */
    DSP_ERR_BUSY,          /* the renderer is in a call on another thread */
    DSP_RESULT_COUNT
} dsp_result;

const char *dsp_result_str(dsp_result r);

/* ---- resource limits ------------------------------------------------------- */

/* The largest single allocation the library makes for a big thing (a
 * decoded image, a mesh, a subdivision, the displaced grid, a renderer's
 * sample image), checked before allocating: a file that declares more is
 * refused with DSP_ERR_TOO_LARGE instead of exhausting memory. It bounds
 * each buffer, not their sum: a program that wants a total sets its own
 * process limit as well (the displace program's --max-memory sets both).
 * Process-wide; default 4 GiB; 0 restores the default. */
#define DSP_DEFAULT_ALLOCATION_LIMIT (4ull << 30)
void dsp_set_allocation_limit(uint64_t bytes);
uint64_t dsp_allocation_limit(void);

/* Outputs are written to a temporary file beside the target and renamed
 * when complete. This removes the temporary files of the writes in
 * progress; it is async-signal-safe, for a SIGINT / SIGTERM / SIGHUP handler
 * that then exits (the displace command does so). */
void dsp_remove_temporaries(void);

/* ---- inputs an output must not replace -------------------------------------
 * With the guard on (it is off until asked for), every file the library
 * opens for reading - images, meshes and each file a mesh names (glTF
 * buffers and images, OBJ material libraries) - is remembered by device and
 * inode, and so is each file given to dsp_guard_add(); every later write of
 * the library (dsp_write_png, dsp_write_image, dsp_mesh_write,
 * dsp_bake_grid) whose target is one of them, by any name, fails with
 * DSP_ERR_INVALID_ARG and writes nothing. Process-wide; any thread. */
void dsp_guard_inputs(bool on);
/* Remembers one more input (a file the program read itself: a scene file,
 * an audio track), when the guard is on. */
void dsp_guard_add(const char *path);
/* The name a remembered input was read by when path is that file, by any
 * name; NULL when it is none (valid for the process's life). */
const char *dsp_guard_check(const char *path);

/* ---- images ------------------------------------------------------------ */

/* Limits on loaded images (SPEC 1 inputs). A file declaring more is refused
 * before anything is allocated. */
#define DSP_MAX_IMAGE_SIDE   16384
#define DSP_MAX_IMAGE_PIXELS (64u * 1024u * 1024u)

/* A linear float RGBA image, row 0 at the top, values as read (PNG/JPEG
 * normalised to [0,1]; Radiance .hdr may exceed 1); or, as a height map
 * only, one float a pixel (channels 1: the luma, dsp_image_to_height), or
 * the file's own 16-bit samples (channels 1, samples16). */
typedef struct dsp_image {
    int width, height;
    float *rgba;          /* width * height * 4 floats (channels 1: width * height); NULL with samples16 */
    bool float_samples;   /* decoded from float samples (TIFF float, OpenEXR): not yet in [0, 1] */
    int channels;         /* 0 or 4: RGBA; 1: a height map's luma alone (a quarter of the memory) */
    /* A height map held in its file's 16-bit samples, half the memory of
     * floats (dsp_height_load and dsp_dem_load of a grey 16-bit PNG, or of
     * a DEM band of 8 or 16-bit integers without nodata): width * height
     * samples, channels 1, rgba NULL; pixel k's height is the float
     * ((float)samples16[k] - sample_lo) * sample_k. NULL otherwise. */
    uint16_t *samples16;
    float sample_lo, sample_k;
} dsp_image;

/* Loads PNG (any colour type, 8/16 bit), JPEG, Radiance .hdr, TIFF (8/16-bit
 * or float) or OpenEXR (scanline), told by the file's signature. On failure *out is zeroed and, when err is not NULL, a
 * one-line message naming the file is written to err. */
dsp_result dsp_image_load(const char *path, dsp_image *out, char *err, size_t err_size);
/* A height map: dsp_image_load() and then dsp_image_to_height(), except
 * that a PNG (row by row) and a DEM (band 1, through GDAL) are decoded
 * straight to the one float a pixel, never held as RGBA (a 16384^2 map:
 * 1 GiB, not 4). */
dsp_result dsp_height_load(const char *path, dsp_image *out, char *err, size_t err_size);
/* Same, from memory; `name` is used in messages only. */
dsp_result dsp_image_load_memory(const void *data, size_t size, const char *name,
                                 dsp_image *out, char *err, size_t err_size);
void dsp_image_free(dsp_image *img);
/* Pixel k's height in a one-channel height map (channels 1), whichever
 * way it is held: rgba[k], or samples16[k] by the formula above. */
float dsp_image_height(const dsp_image *img, size_t k);
/* Maps RGB values range[0] .. range[1] to 0 .. 1; with range NULL, a float
 * image is mapped from its own min .. max (others are left alone). */
void dsp_image_normalize(dsp_image *img, const float range[2]);
/* Keeps only what a height map is read for: each pixel's luma (SPEC 1,
 * 0.2126 R + 0.7152 G + 0.0722 B, in float as the grid takes it), one float
 * a pixel (channels 1), the memory given back. A quad's grid and a mesh
 * displace by it as by the RGBA image; it cannot be a logo, environment or
 * background. */
dsp_result dsp_image_to_height(dsp_image *img);

/* ---- DEMs: georeferenced rasters ---------------------------------------------
 * Height rasters as GIS tools write them, read through GDAL (opened on first
 * use): GeoTIFF of any sample type (Int16, UInt16, Int32, Float32, Float64),
 * SRTM .hgt, ESRI ASCII grids (.asc), USGS .dem, ESRI .bil; band 1, as float
 * heights (float_samples; dsp_image_load: R = G = B). dsp_image_load() and
 * dsp_height_load() read them too (a
 * signed TIFF, or any of those names its own decoders do not take), without
 * the georeference. nodata and NaN samples take the height of the nearest
 * valid pixel (4-neighbour steps); no valid sample is DSP_ERR_FORMAT. Never
 * a network or virtual path (/vsi..., scheme://): DSP_ERR_IO. */
typedef struct dsp_georef {
    bool valid;            /* a north-up geotransform (pixel centre (i, j) at X = t0 + (i + 0.5) t1,
                              Y = t3 + (j + 0.5) t5) */
    double transform[6];   /* GDAL's geotransform, t2 = t4 = 0 */
    char *crs_wkt;         /* the projected CRS in metres as WKT (malloc'd), NULL when none is named */
    long nodata_filled;    /* pixels that were nodata or NaN */
} dsp_georef;

/* Heights (channels 1) and georeference of a DEM; a name GDAL is not asked
 * for (.png, .exr, ...) is dsp_height_load() with no georeference, and so is
 * a TIFF without one. Heights that come as 16-bit samples stay so, half
 * the memory of floats: a band of 8 or 16-bit integers without nodata, or
 * a grey 16-bit PNG, gives samples16 (rgba NULL; dsp_image's formula gives
 * the same floats dsp_height_load() does), and so does a window of such a
 * band with no nodata in it. A geographic CRS (degrees), a linear unit other than the
 * metre, or a rotated transform is refused (DSP_ERR_UNSUPPORTED) with the
 * gdalwarp call that makes the raster readable. */
dsp_result dsp_dem_load(const char *path, dsp_image *heights, dsp_georef *geo, char *err, size_t err_size);
void dsp_georef_free(dsp_georef *geo);

/* DEMs too big to hold are read a window at a time (a tile of a bake on
 * each machine): dsp_dem_describe() reads the raster a strip of rows at a
 * time for its size, the range of its valid heights and its georeference;
 * dsp_dem_load_window() reads pixels x .. x + w - 1, y .. y + h - 1 with
 * the nodata filled exactly as dsp_dem_load() fills the whole raster (from
 * a margin read around the window, widened up to 1024 pixels; past that
 * DSP_ERR_UNSUPPORTED). Georeferenced GDAL rasters (GeoTIFF, .hgt, .asc, ...)
 * only, of up to DSP_MAX_DEM_SIDE a side. */
#define DSP_MAX_DEM_SIDE 65536
typedef struct dsp_dem_info {
    int width, height;
    float lo, hi;          /* the least and greatest valid height */
    long nodata;           /* samples that are nodata or not a number */
} dsp_dem_info;
dsp_result dsp_dem_describe(const char *path, dsp_dem_info *info, dsp_georef *geo, char *err, size_t err_size);
dsp_result dsp_dem_load_window(const char *path, int x, int y, int w, int h, dsp_image *heights, char *err,
                               size_t err_size);

/* Writes an RGBA8 buffer as an opaque 8-bit RGB PNG, atomically: a temporary
 * file in the same folder is renamed over `path` only once complete. */
dsp_result dsp_write_png(const char *path, const uint8_t *rgba, int width, int height,
                         char *err, size_t err_size);

typedef struct dsp_write_desc {
    int depth;     /* PNG: 0 or 8 bits a channel, or 16 */
    int quality;   /* JPEG: 0 = 90, else 1 .. 100 */
} dsp_write_desc;

/* Writes float RGBA (as dsp_render_float gives it; A is ignored) to path,
 * atomically, in the format of its extension: .png (8 bits, SPEC 6
 * rounding, or 16: clamped, (int)(65535 x + 0.5)), .jpg or .jpeg (the 8-bit
 * values, 4:4:4 from quality 90), .exr (R G B as 32-bit float, unclamped,
 * ZIP); "-" writes PNG to standard output. Another extension is
 * DSP_ERR_INVALID_ARG. desc may be NULL. */
dsp_result dsp_write_image(const char *path, const float *rgba, int width, int height, const dsp_write_desc *desc,
                           char *err, size_t err_size);

/* ---- the scene ----------------------------------------------------------- */

typedef struct dsp_vec3 { float x, y, z; } dsp_vec3;

/* ---- meshes (SPEC 9) ------------------------------------------------------ */

/* An indexed triangle mesh; all arrays owned by the mesh (dsp_mesh_free). */
typedef struct dsp_mesh {
    uint32_t nverts, ntris;
    float *pos;       /* 3 per vertex */
    float *nrm;       /* 3 per vertex */
    float *uv;        /* 2 per vertex, v downwards (row 0 of an image at v = 0); NULL: none */
    uint32_t *idx;    /* 3 per triangle, counter-clockwise seen from outside */
} dsp_mesh;

/* Limits: a loaded mesh, and the triangles subdivision may make. */
#define DSP_MAX_MESH_TRIANGLES (64u * 1024u * 1024u)
#define DSP_MAX_SUBDIV 8

/* Loads Wavefront OBJ, PLY (ASCII, binary) or glTF 2.0 (.gltf, .glb) through
 * assimp: polygons triangulated, node transforms applied, identical vertices
 * welded, missing normals computed (area-weighted). */
dsp_result dsp_mesh_load(const char *path, dsp_mesh *out, char *err, size_t err_size);
/* Same, from memory; `hint` is the format's extension ("obj", "ply", "glb",
 * "gltf"), `name` is used in messages only. */
dsp_result dsp_mesh_load_memory(const void *data, size_t size, const char *hint, const char *name,
                                dsp_mesh *out, char *err, size_t err_size);
void dsp_mesh_free(dsp_mesh *m);

/* SPEC 9: `levels` uniform subdivisions (x4 triangles each), then every
 * vertex moved along its normalised interpolated normal by
 * strength * (h(u, v) - midlevel), h bilinear with wrapping; normals of the
 * result area-weighted. Vertices at the same position move together (UV or
 * normal seams do not open cracks). Needs uv. */
dsp_result dsp_mesh_displace(const dsp_mesh *in, int levels, const dsp_image *height, float strength,
                             float midlevel, dsp_mesh *out, char *err, size_t err_size);

/* Simplifies m in place with meshoptimizer (borders locked) to at most
 * max_triangles (0: no count) and an error of max_error in world units (0:
 * none); *error gets meshoptimizer's estimate of the error reached. */
dsp_result dsp_mesh_simplify(dsp_mesh *m, uint32_t max_triangles, float max_error, double *error,
                             char *err, size_t err_size);

/* Writes OBJ, binary PLY, binary STL or glTF 2.0 binary (.glb), chosen by
 * the name's extension, atomically. Indexed where the format allows, with
 * normals and uv (not in STL). */
dsp_result dsp_mesh_write(const char *path, const dsp_mesh *m, char *err, size_t err_size);

typedef enum dsp_background {
    DSP_BACKGROUND_DEFAULT = 0,  /* the colour (0.06, 0.06, 0.08) */
    DSP_BACKGROUND_COLOR,        /* background_color */
    DSP_BACKGROUND_ENV,          /* the environment seen by the camera */
    DSP_BACKGROUND_IMAGE         /* background_image stretched over the output */
} dsp_background;

/* The narrowest field of view, degrees: below it the projection's focal
 * length (1 / tan(fov / 2)) leaves the range where window coordinates are
 * representable. */
#define DSP_MIN_FOV 0.001f

/* Everything one frame depends on. One rule for what is not given: a field
 * left 0 (NULL, a zero vector, DSP_BACKGROUND_DEFAULT) takes the default
 * written beside it; NULL images are the built-in procedural assets. The four
 * fields whose 0 is also a value one may want (no displacement, a black
 * material, no fresnel term, the eye at the origin) take it as that value
 * when their bit is in zero_is_value. Images are borrowed for the call. */
enum {
    DSP_ZERO_STRENGTH = 1 << 0,
    DSP_ZERO_MATERIAL = 1 << 1,
    DSP_ZERO_FRESNEL_SCALE = 1 << 2,
    DSP_ZERO_EYE = 1 << 3,
    DSP_ZERO_ALL = 15
};
typedef struct dsp_scene {
    const dsp_image *height_map;  /* luma of RGB is the height */
    const dsp_image *logo;        /* decal: RGB value, A mask; sets the quad aspect */
    const dsp_image *env;         /* equirect 2:1, or cube map strip 1:6 / cross 4:3 */
    float env_yaw;                /* degrees about +y */

    dsp_background background;
    dsp_vec3 background_color;    /* DSP_BACKGROUND_COLOR */
    const dsp_image *background_image; /* DSP_BACKGROUND_IMAGE */

    dsp_vec3 material;            /* default (1.00, 0.98, 0.53); DSP_ZERO_MATERIAL: black */
    float strength;               /* default 0.05; DSP_ZERO_STRENGTH: flat */
    float midlevel;               /* default 0 */
    float fresnel_bias;           /* default 0 */
    float fresnel_scale;          /* default 1; DSP_ZERO_FRESNEL_SCALE: 0 */
    float fresnel_power;          /* default 2; must be > 0 */
    float alpha_cutoff;           /* default 0, in [0, 1] */

    int grid_x, grid_y;           /* 0 = the height map's width / height */
    const dsp_mesh *mesh;         /* instead of the quad: a mesh with uv (SPEC 9), */
    int subdiv;                   /* subdivided this many times, then displaced */

    dsp_vec3 eye;                 /* default eye(time) of SPEC 4; DSP_ZERO_EYE: the origin */
    dsp_vec3 target;              /* default origin */
    dsp_vec3 up;                  /* default (0, 1, 0) */
    float fov_deg;                /* default 60; else in [DSP_MIN_FOV, 180) */
    float near_plane, far_plane;  /* default 0.1, 16 */
    float time;                   /* seconds */
    dsp_vec3 rotate_deg;          /* pitch, yaw, roll */

    int width, height;            /* default 1280 x 720 */
    int samples;                  /* default 1: one a pixel; 4, 9, 16: SPEC 10 supersampling on a
                                     2x2, 3x3 or 4x4 grid (the larger image within the size limit) */
    unsigned zero_is_value;       /* DSP_ZERO_* bits, above */
} dsp_scene;

/* Limits checked by dsp_scene_check(). */
#define DSP_MAX_GRID_SIDE   4096
#define DSP_MAX_OUTPUT_SIDE 16384

/* Fills `out` with the output size the scene renders at. */
void dsp_scene_size(const dsp_scene *scene, int *width, int *height);

/* The scene as the library reads it: `in` with every default made
 * explicit (SPEC values) and zero_is_value = DSP_ZERO_ALL: size, grid (the
 * height map's, or the built-in's), strength, material, fresnel scale and
 * power, eye (the path eye(time) of SPEC 4), up, fov, near and far, the
 * background colour, one sample. Images stay as given (NULL: the built-in). A program reads its
 * defaults here instead of repeating them; note that the resolved eye no
 * longer follows `time`. */
void dsp_scene_resolve(const dsp_scene *in, dsp_scene *out);

/* Validates every field; on failure writes one line naming the field. */
dsp_result dsp_scene_check(const dsp_scene *scene, char *err, size_t err_size);

/* ---- baking the displaced grid to a mesh file ------------------------------ */

#define DSP_MAX_BAKE_GRID_SIDE 16384

typedef enum dsp_bake_xy {
    DSP_BAKE_XY_DEFAULT = 0,   /* SPEC 3: x in [-1, 1], y in [-aspect, aspect] (y up), uv as SPEC 3 */
    DSP_BAKE_XY_PIXELS,        /* hmm's convention: x = column i, y = (NY - 1) - row j (pixels, y up),
                                  z unchanged (strength x (h - midlevel)); integers, exact in every
                                  format */
    DSP_BAKE_XY_CRS            /* a DEM's own coordinates (desc.georef): the centre of pixel (i, j) at
                                  X = t0 + (i + 0.5) t1, Y = t3 + (j + 0.5) t5, in double in OBJ and
                                  PLY, as the node's translation in .glb (not STL: its float32 would
                                  round a UTM northing to half metres); z as always
                                  (the displace program makes it the height in metres x --z-scale).
                                  The CRS is written beside the mesh as NAME.prj */
} dsp_bake_xy;

typedef struct dsp_bake_desc {
    float base;              /* > 0: a solid: walls and a flat bottom this far below the lowest point */
    /* Simplification (any of the three): a height-field triangulation of
     * the grid, by greedy insertion then decimation, vertices on grid points. */
    float max_error;         /* > 0: at most this vertical error at every grid vertex, as a
                                fraction of the [0, 1] height scale (before strength), like hmm */
    uint32_t max_triangles;  /* > 0: at most this many triangles (the top surface) */
    uint32_t max_vertices;   /* > 0: at most this many vertices (the top surface) */
    /* tiles_x > 0: bake only tile (tile_x, tile_y) of a tiles_x x tiles_y
     * split of the grid (0-based, tiles share their border rows and
     * columns); positions and uv stay those of the whole grid, and with
     * max_error the borders are simplified on their own, so tiles baked
     * apart join without cracks. Simplified tiles need max_error only. */
    int tile_x, tile_y, tiles_x, tiles_y;
    bool delaunay;           /* simplified: keep the triangulation Delaunay (greedy insertion, no
                                decimation): better-shaped triangles, more of them */
    dsp_bake_xy xy;          /* the positions' x and y */
    const dsp_georef *georef;   /* DSP_BAKE_XY_CRS: the DEM's */
    /* window: the scene's height map is a window of the map
     * (dsp_dem_load_window), its pixel (0, 0) the map's (window_x,
     * window_y); the scene's grid_x, grid_y are the map's size. For
     * simplified tiles (max_error), of maps up to DSP_MAX_DEM_SIDE a side:
     * the window holds the tile and one pixel around it (within the map).
     * map_range: the least and greatest height of the whole map after
     * normalisation (base needs the lowest). */
    bool window;
    int window_x, window_y;
    float map_range[2];
    void (*progress)(void *user, double fraction);   /* optional */
    void *user;
} dsp_bake_desc;

/* The pixels of a map_w x map_h map that the bake of desc's tile reads
 * (the tile and the pixel around it, within the map): the window to give
 * dsp_dem_load_window and desc->window_x, window_y. DSP_ERR_INVALID_ARG
 * when desc names no tile of such a map. */
dsp_result dsp_bake_window(const dsp_bake_desc *desc, int map_w, int map_h, int *x, int *y, int *w, int *h);

typedef struct dsp_bake_stats {
    uint64_t vertices, triangles;
    int simplified;
    double max_error;        /* measured against the dense grid, in height-scale units */
    double thin_share;       /* simplified: the share of triangles whose smallest angle is under 5
                                degrees, in the grid's plane (pixels) */
} dsp_bake_stats;

/* Writes the displaced grid of `scene` (height map, grid, strength,
 * midlevel, logo aspect; SPEC 3 positions and normals, uv) to path: OBJ,
 * binary PLY, binary STL or .glb by its extension, atomically. Without
 * simplification the grid is streamed row by row (memory does not grow with
 * the grid). */
dsp_result dsp_bake_grid(const dsp_scene *scene, const dsp_bake_desc *desc, const char *path,
                         dsp_bake_stats *stats, char *err, size_t err_size);

/* ---- the renderer -------------------------------------------------------- */

typedef enum dsp_backend {
    DSP_BACKEND_DEFAULT = 0,   /* the CPU renderer */
    DSP_BACKEND_CPU,
    DSP_BACKEND_GL             /* OpenGL 3.3 core, headless through EGL. On Mesa's llvmpipe with
                                  glibc, mallopt(M_TRIM_THRESHOLD, 256 << 20) at start-up keeps the
                                  driver's per-frame memory in the heap (the displace program does):
                                  a 1080p frame without it spends 70 ms in page faults */
} dsp_backend;

typedef struct dsp_renderer_desc {
    int threads;          /* CPU: 0 = all online CPUs; 1 = render on the calling thread. The
                             workers sleep between frames; when another process holds a core
                             (a worker keeps the frame waiting), frames run on the calling
                             thread alone for a while */
    dsp_backend backend;  /* GL: see below */
} dsp_renderer_desc;

typedef struct dsp_renderer dsp_renderer;

/* GL renderers share one EGL display, made by the first and never
 * terminated; each has its own context, current only inside the library's
 * calls: every GL call saves the calling thread's current EGL display,
 * context, draw and read surfaces and bound API, and puts them back before
 * it returns. So a GL renderer may be used from any thread (one call at a
 * time), created and destroyed in any order beside others, and beside the
 * caller's own GL or GLES contexts. Without a GL 3.3 core context
 * dsp_renderer_create gives DSP_ERR_UNSUPPORTED, with the reason in err. */
dsp_result dsp_renderer_create(const dsp_renderer_desc *desc, dsp_renderer **out, char *err, size_t err_size);
void dsp_renderer_destroy(dsp_renderer *r);
int dsp_renderer_threads(const dsp_renderer *r);
dsp_backend dsp_renderer_backend(const dsp_renderer *r);
/* What draws the frames: "cpu", or the GL driver's renderer string (as
 * "llvmpipe (LLVM 15.0.6, 256 bits)"). */
const char *dsp_renderer_device(const dsp_renderer *r);
/* Whether this build has the backend (GL: libepoxy was found when it was
 * built). */
bool dsp_backend_built(dsp_backend backend);
/* The GLSL the GL backend runs: the vertex stage (0) or the pixel stage
 * (1) of the effect, as it follows the context's #version line and the
 * variant's #defines (BACKGROUND_PASS, BG_KIND, ENV_CUBE); "" for another
 * stage. The same text on the desktop (GLSL 3.30) and on WebGL2 (ES 3.00). */
const char *dsp_gl_shader(int stage);

/* Renders one frame into `rgba` (width * height * 4 bytes, row 0 at the top,
 * A = 255). The displaced grid is kept between calls and recomputed only when
 * the height map, grid, strength or midlevel change. The image is identical
 * for every thread count. */
dsp_result dsp_render(dsp_renderer *r, const dsp_scene *scene, uint8_t *rgba);

/* GL only: the same triangles as dsp_render() with no effect (depth-tested,
 * coloured by their normal), every one of them: the most the driver
 * allows, the baseline `displace bench` times the effect against.
 * DSP_ERR_UNSUPPORTED on the CPU backend. */
dsp_result dsp_render_plain(dsp_renderer *r, const dsp_scene *scene, uint8_t *rgba);

/* The same frame as linear float RGBA (width * height * 4 floats, A = 1):
 * each pixel's value before SPEC 6's clamping and rounding (with samples,
 * their mean), so it may exceed 1; dsp_render's bytes are these rounded. */
dsp_result dsp_render_float(dsp_renderer *r, const dsp_scene *scene, float *rgba);

/* The line that explains the last failed dsp_render or dsp_render_float
 * call (the scene's field and range, the memory it needed, the backend's
 * trouble); "" after a success. Valid until the next call. */
const char *dsp_renderer_error(const dsp_renderer *r);

/* Per-stage wall time of the last dsp_render call, in milliseconds. */
typedef struct dsp_stage_times {
    double displace_ms;  /* displacement + normals (0 when reused) */
    double vertex_ms;    /* vertex stage */
    double bin_ms;       /* clipping, setup and binning */
    double raster_ms;    /* tile rasterization and shading */
} dsp_stage_times;

void dsp_renderer_stage_times(const dsp_renderer *r, dsp_stage_times *out);

/* ---- animation ----------------------------------------------------------- */

/* What changes with time in an animation of the effect, every value a
 * function of the frame's time alone (any frame renders on its own): the
 * strength's pulse on a beat or from an envelope (dsp_bass_envelope), the
 * rotation and the environment's yaw from the scene's to an end over the
 * duration, a fade. Zero is off, and fps 0 is 30. */
typedef struct dsp_animation {
    double start;            /* time of frame 0, seconds */
    double duration;         /* seconds; 0: none (the ranges and the fade need one) */
    double fps;              /* frames per second */
    float pulse_bpm;         /* > 0: strength S (1 + e^(-5 phase)) on each beat of the time */
    const float *envelope;   /* else S (1 + envelope[frame]) where given */
    int envelope_frames;
    int fade;                /* from white over the first second, to black over the last */
    int rotate_range;        /* rotate_deg -> rotate_end over the duration */
    dsp_vec3 rotate_end;
    int yaw_range;           /* env_yaw -> yaw_end over the duration */
    float yaw_end;
} dsp_animation;

/* Time of frame k: (float)(start + k / fps). */
float dsp_animation_time(const dsp_animation *a, long frame);
/* Frames in the duration: round(duration fps), at least 1. */
long dsp_animation_frames(const dsp_animation *a);
/* The scene at time t: base with the animated fields replaced. */
void dsp_animation_scene(const dsp_animation *a, const dsp_scene *base, float t, dsp_scene *out);
/* Fades a frame of time t: RGBA8 (rounded), or float RGBA (1 is white). */
void dsp_animation_fade(const dsp_animation *a, float t, uint8_t *rgba, size_t pixels);
void dsp_animation_fade_float(const dsp_animation *a, float t, float *rgba, size_t pixels);
/* The bass envelope of mono samples at `rate`, a value a frame at fps:
 * low-passed at 150 Hz, RMS over each frame's 1/fps window, normalised to
 * its maximum, then h = 0.8 h + 0.2 x frame by frame; *out is malloc'd
 * (free it), *frames its length. On failure *out is NULL and err says why. */
dsp_result dsp_bass_envelope(const float *mono, long samples, double rate, double fps, float **out, int *frames,
                             char *err, size_t err_size);

/* The built-in assets (SPEC 1: "the implementation's own choice"), generated
 * on first use and owned by the library. */
const dsp_image *dsp_builtin_height(void);
const dsp_image *dsp_builtin_logo(void);
const dsp_image *dsp_builtin_env(void);

#ifdef __cplusplus
}
#endif
#endif
