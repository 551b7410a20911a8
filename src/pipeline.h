/* pipeline.h - the plain data passed between the pipeline stages:
 *
 *   displace/         height map -> displaced surface (positions, normals, uv)
 *   vertex/           surface -> per-vertex window position, R, F, outcode + tile
 *   bin/bin.c         triangles -> near/far/guard-band clipping -> tile bins
 *   raster/raster.c   one tile: coverage, depth, mask -> visibility buffer
 *   shade/shade.c     visibility buffer -> pixel stage -> RGBA8
 *
 * Arrays are structure-of-arrays but for the rasterizer's vertex records
 * (dsp__rvert), allocated when the renderer is created or the scene grows,
 * and reused frame after frame.
 */
#ifndef DSP_PIPELINE_H
#define DSP_PIPELINE_H

#include <stdint.h>

#include "core/mathx.h"
#include "sample/sample.h"

/* ---- fixed point --------------------------------------------------------
 * Window positions are snapped to 1/256 pixel (8 sub-pixel bits). The guard
 * band clips every triangle to |x_w|, |y_w| <= DSP__GUARD_PX = 30000 < 2^15,
 * so a snapped coordinate is below 2^23 in magnitude, a coordinate difference
 * below 2^24, and an edge function (two products of differences) below 2^49:
 * edge functions are evaluated in int64_t, exactly. */
#define DSP__SUBPIXEL_BITS 8
#define DSP__SUBPIXEL (1 << DSP__SUBPIXEL_BITS)
#define DSP__GUARD_PX 30000.0f

/* Screen tiles: 64 x 64 pixels, rasterized and shaded by one thread each. */
#define DSP__TILE_SHIFT 6
#define DSP__TILE (1 << DSP__TILE_SHIFT)

/* Interpolated attributes: reflected view vector R (3), fresnel F, and the
 * logo's texel coordinates u W - 0.5, v H - 0.5 (texel centres at
 * integers, as sample.h takes them), scaled per vertex: the mask and the
 * shading then read them as they are. */
enum { DSP__A_RX, DSP__A_RY, DSP__A_RZ, DSP__A_F, DSP__A_U, DSP__A_V, DSP__NATTR };

/* Outcodes: planes that need clipping, then viewport planes that only reject. */
enum {
    DSP__OUT_NEAR = 1, DSP__OUT_FAR = 2,
    DSP__OUT_GX0 = 4, DSP__OUT_GX1 = 8, DSP__OUT_GY0 = 16, DSP__OUT_GY1 = 32,
    DSP__OUT_CLIP = 63,
    DSP__OUT_X0 = 64, DSP__OUT_X1 = 128, DSP__OUT_Y0 = 256, DSP__OUT_Y1 = 512
};

/* The displaced surface in model space and its triangles: the quad's grid
 * of nx x ny vertices (SPEC 3), or a mesh (SPEC 9; nx = ny = 0). */
typedef struct dsp__surface {
    int nx, ny, nverts;
    uint32_t ntris;
    float *pos[3], *nrm[3];
    float *uv;                     /* u, v interleaved: the rasterizer reads a vertex's pair at once */
    float *h;                      /* height samples h(u, v), before strength and midlevel */
    uint32_t *idx;                 /* 3 per triangle, in SPEC 3 order */
    /* what the displaced positions were computed from: content keys
     * (core/content_key.h), never the caller's addresses */
    uint64_t height_key, mesh_key; /* mesh_key 0: the quad's grid */
    float quad_aspect, strength, midlevel;
    int subdiv;
    unsigned uv_version;           /* changes whenever uv or triangles change */
    unsigned pos_version;          /* changes whenever positions or normals change */
} dsp__surface;

/* A vertex as the rasterizer reads it: 32 bytes, two a cache line (the
 * grid's neighbours share lines; structure of arrays would touch eight lines
 * per vertex). Its snapped position is dsp__snap() of wx, wy (exact: the
 * scale is a power of two), its texture coordinates are the grid's (uv),
 * constant, and its clip-space position is kept only where it needs
 * clipping (dsp__verts.clip). Vertices made by clipping have the same
 * form. */
enum { DSP__RV_ATTR = DSP__A_U };   /* attributes in the record: R and F */
typedef struct dsp__rvert {
    _Alignas(32) float wx;         /* window position, unsnapped */
    float wy;
    float z, iw;                   /* window depth, 1 / w */
    float attr[DSP__RV_ATTR];      /* DSP__A_RX .. DSP__A_F */
} dsp__rvert;

/* A vertex's code: its outcode in the low bits, and from bit
 * DSP__CODE_TILE_SHIFT up 1 + the index of the screen tile whose
 * sub-pixel square [64 * 256 tx, 64 * 256 (tx + 1)) x [.. ty ..] holds its
 * snapped position (0: none, or it needs clipping). A triangle whose three
 * vertices share a tile has its pixel box in that tile (the box's pixel
 * centres lie between the vertices), so binning needs nothing more: most
 * triangles are binned without reading their vertices' records. 20 bits
 * hold the 65536 tiles of the largest image (DSP_MAX_OUTPUT_SIDE). */
#define DSP__CODE_TILE_SHIFT 12

/* Vertex stage output, one entry per grid vertex. */
typedef struct dsp__verts {
    int cap;
    uint32_t *code;
    dsp__rvert *rv;
    float (*clip)[4];              /* clip-space x, y, z, w, written only where the outcode needs clipping */
    const float *uv;               /* the grid's texture coordinates, interleaved (set per frame) */
} dsp__verts;

/* A triangle made by clipping. */
typedef struct dsp__ctri { dsp__rvert v[3]; float uv[3][2]; uint8_t mask_class; } dsp__ctri;

/* A bin item is a triangle index, or DSP__ITEM_CLIPPED | index into the
 * binning job's clipped triangles. */
#define DSP__ITEM_CLIPPED 0x80000000u

typedef struct dsp__bin { uint32_t *items; uint32_t count, cap; } dsp__bin;

/* One binning job: a contiguous range of triangles, its own bins and clipped
 * triangles. Tiles read the jobs in order, so each tile sees its triangles in
 * SPEC order whatever the number of jobs. */
typedef struct dsp__binjob {
    uint32_t tri_begin, tri_end;
    dsp__bin *bins;                /* one per tile */
    int nbins, cap_bins;
    dsp__ctri *ctris;
    uint32_t nctris, cap_ctris;
    int nomem;
} dsp__binjob;

/* The logo's alpha in blocks, and the largest box read texel by texel:
 * see raster/mask.c. */
#define DSP__MASK_BLOCK 2
#define DSP__MASK_EXACT 4
typedef struct dsp__mask {
    const dsp_image *logo;         /* what it was built from, at this call */
    uint64_t logo_key;             /* its content key (0: none yet) */
    int bw, bh;
    float *min, *max;              /* per block */
} dsp__mask;
typedef enum dsp__mask_class { DSP__MASK_TEST = 0, DSP__MASK_OPAQUE, DSP__MASK_DISCARD } dsp__mask_class;
/* What a backend's triangle classes were made for (the CPU keeps them per
 * triangle for its binning, GL as the index buffer of those not discarded):
 * they change with the triangles, the logo and the cutoff, not with the
 * animation. A NULL logo matches nothing (a resolved scene always has one). */
typedef struct dsp__mask_key { unsigned uv_version; uint64_t logo_key; float cutoff; } dsp__mask_key;
static inline dsp__mask_key dsp__mask_key_of(const dsp__surface *g, uint64_t logo_key, float cutoff)
{
    return (dsp__mask_key){g->uv_version, logo_key, cutoff};
}
static inline int dsp__mask_key_same(dsp__mask_key a, dsp__mask_key b)
{
    return a.logo_key && a.uv_version == b.uv_version && a.logo_key == b.logo_key && a.cutoff == b.cutoff;
}

typedef struct dsp__frame dsp__frame;
typedef struct dsp__vis dsp__vis;
typedef struct dsp__kernels dsp__kernels;

/* Everything the pixel stage and the rasterizer read, fixed for a frame. */
struct dsp__frame {
    int width, height, tiles_x, tiles_y;
    mat4 view_proj;
    mat3 model;
    vec3 eye;
    float guard_x, guard_y;        /* guard band, in NDC units */
    vec3 cam_right, cam_up, cam_fwd; /* camera basis, for background rays */
    float tan_half_fov, view_aspect; /* width / height of the image */
    dsp__env env;
    const dsp_image *logo;
    const dsp__mask *mask;
    const uint8_t *tri_class;      /* dsp__mask_class of each triangle */
    vec3 material;
    float fresnel_bias, fresnel_scale, fresnel_power, cutoff;
    dsp_background background;     /* never DEFAULT here */
    vec3 background_color;
    const dsp_image *background_image;
    uint8_t background_rgba8[4];   /* the colour background as output bytes */
    const dsp__kernels *kernels;
    /* SPEC 10: k x k samples a pixel; width and height above are those of
     * the k times larger image. Where k divides the tile side, each tile
     * resolves its own pixels; otherwise (and on GL) the samples go to this
     * float RGBA image of that size, resolved after the last tile. */
    int k;
    float *samples;
};

struct dsp__resolved;
/* The frame of the resolved scene rs (frame.c): everything above but the
 * CPU backend's own fields (mask, tri_class, kernels) and SPEC 10's k and
 * samples, which the front end sets. */
void dsp__frame_setup(const struct dsp__resolved *rs, dsp__frame *f);

/* SPEC 6 rounding of one channel: clamp to [0, 1] (NaN to 0), then
 * (int)(255 x + 0.5). */
static inline uint8_t dsp__unorm8(float x)
{
    x = x > 0.0f ? x : 0.0f;
    x = x < 1.0f ? x : 1.0f;
    return (uint8_t)(int)(x * 255.0f + 0.5f);
}

/* SPEC 10: w x h output pixels, each the mean of its k x k samples (float
 * RGBA rows of k w samples, src_stride floats apart), to rows dst_stride
 * values apart: rounded as above to dst8 (alpha 255), or as floats to dstf
 * (alpha 1). */
void dsp__resolve(const float *src, size_t src_stride, int k, int w, int h, uint8_t *dst8, float *dstf,
                  size_t dst_stride);

/* Per-thread visibility buffer of one tile: depth and the interpolated
 * attributes of the nearest surviving fragment; z = 1 (the clear value,
 * which test LESS never writes) means no surface. Each array has a spare
 * row and 8 floats more for the masked-off lanes of the rasterizer's pixel
 * blocks (raster_loop.h), which read and write back what they find. */
#define DSP__VIS_STRIDE (DSP__TILE * (DSP__TILE + 1) + 8)
struct dsp__vis {
    float z[DSP__VIS_STRIDE];
    float attr[DSP__NATTR][DSP__VIS_STRIDE];
    int covered;                   /* some pixel has a surface */
};

/* ---- kernels --------------------------------------------------------------
 * The hot loops (vertex/vertex_stage.c, raster/raster.c, shade/shade_row.c,
 * and terrain/tin.c for bakes) are compiled three times: portable, with
 * AVX2 + FMA (DSP__BUILD_AVX2), and with AVX-512 F/VL/BW/DQ on top
 * (DSP__BUILD_AVX512: the same source, the rasterizer's blocks 8 lanes or
 * 16 (8 x 2), with 32 vector registers and masked moves, the shader's steps
 * 16 lanes (core/lanes.h) and 512-bit loops where the compiler finds them);
 * DSP__KERNEL names each build's copy and kernels.c picks one set at run
 * time. */
#if defined(DSP__BUILD_AVX512)
#define DSP__KERNEL(name) name##_avx512
#elif defined(DSP__BUILD_AVX2)
#define DSP__KERNEL(name) name##_avx2
#else
#define DSP__KERNEL(name) name##_generic
#endif

struct dsp__terrain_desc;
struct dsp__terrain;

#define DSP__DECLARE_KERNELS(suffix)                                                              \
    void dsp__vertex_stage_##suffix(dsp__verts *v, const dsp__surface *g, const dsp__frame *f,      \
                                    int begin, int end);                                          \
    void dsp__raster_tile_##suffix(const dsp__frame *f, const dsp__verts *v, const uint32_t *idx, \
                                   const dsp__binjob *jobs, int njobs, int tile, dsp__vis *vis);  \
    void dsp__shade_row_##suffix(const dsp__frame *f, const dsp__vis *vis, int p0, int px0, int py, \
                                 int n, uint8_t *dst, float *fdst, int sum_k);                   \
    dsp_result dsp__terrain_tin_##suffix(const struct dsp__terrain_desc *d, struct dsp__terrain *out);
DSP__DECLARE_KERNELS(generic)
DSP__DECLARE_KERNELS(avx2)
DSP__DECLARE_KERNELS(avx512)

struct dsp__kernels {
    const char *name;
    /* Vertices [begin, end) of the grid (SPEC 5). */
    void (*vertex_stage)(dsp__verts *v, const dsp__surface *g, const dsp__frame *f, int begin, int end);
    /* Rasterizes tile `tile` into vis (SPEC 4 coverage, depth, mask). */
    void (*raster_tile)(const dsp__frame *f, const dsp__verts *v, const uint32_t *idx, const dsp__binjob *jobs,
                        int njobs, int tile, dsp__vis *vis);
    /* n pixels of a tile row: vis entries p0.. (vis NULL: no surface in the
     * tile), pixels (px0.., py), RGBA8 to dst (SPEC 6), or with fdst the
     * float RGBA before clamping (SPEC 10's samples); with sum_k > 1 (px0 a
     * multiple of it), fdst holds n / sum_k running sums instead, each of
     * sum_k neighbouring columns, in SPEC 10's order (dsp__resolve's): the
     * first row of a pixel (py % sum_k == 0) starts them. */
    void (*shade_row)(const dsp__frame *f, const dsp__vis *vis, int p0, int px0, int py, int n, uint8_t *dst,
                      float *fdst, int sum_k);
    /* A height field triangulated in one piece (terrain/terrain.h). */
    dsp_result (*terrain_tin)(const struct dsp__terrain_desc *d, struct dsp__terrain *out);
};

/* The set for this CPU (the widest it runs); DISPLACE_CPU=generic, avx2 or
 * avx512 in the environment forces one (the tests check each the CPU has
 * against the reference renderer; one it lacks falls back). */
const dsp__kernels *dsp__kernels_select(void);

/* Twice the signed area of a snapped triangle; > 0 when it runs clockwise on
 * the screen (y down). */
static inline int64_t dsp__area2(const int32_t x[3], const int32_t y[3])
{
    return (int64_t)(x[1] - x[0]) * (y[2] - y[0]) - (int64_t)(y[1] - y[0]) * (x[2] - x[0]);
}

/* The pixels whose centres (p * 256 + 128) lie in the triangle's bounding
 * box, inclusive; empty when px0 > px1 or py0 > py1. */
static inline void dsp__pixel_box(const int32_t x[3], const int32_t y[3], int box[4])
{
    int32_t minx = x[0], maxx = x[0], miny = y[0], maxy = y[0];
    for (int k = 1; k < 3; k++) {
        if (x[k] < minx) minx = x[k];
        if (x[k] > maxx) maxx = x[k];
        if (y[k] < miny) miny = y[k];
        if (y[k] > maxy) maxy = y[k];
    }
    const int32_t half = DSP__SUBPIXEL / 2;
    box[0] = (minx - half + DSP__SUBPIXEL - 1) >> DSP__SUBPIXEL_BITS;
    box[1] = (miny - half + DSP__SUBPIXEL - 1) >> DSP__SUBPIXEL_BITS;
    box[2] = (maxx - half) >> DSP__SUBPIXEL_BITS;
    box[3] = (maxy - half) >> DSP__SUBPIXEL_BITS;
}

/* The snapped window coordinate (round half up) of w (SPEC 4). */
static inline int32_t dsp__snap(float w) { return dsp__ifloor(w * (float)DSP__SUBPIXEL + 0.5f); }

/* Clip space to window (SPEC 4): x, y (unsnapped), depth, 1/w. */
static inline void dsp__to_window(const dsp__frame *f, float cx, float cy, float cz, float cw, dsp__rvert *o)
{
    float r = 1.0f / cw;
    o->iw = r;
    o->wx = (cx * r + 1.0f) * (0.5f * (float)f->width);
    o->wy = (1.0f - cy * r) * (0.5f * (float)f->height);
    o->z = (cz * r + 1.0f) * 0.5f;
}

/* The three vertices of a binned triangle, in index order, and their
 * texture coordinates. */
static inline void dsp__tri_verts(const dsp__verts *v, const uint32_t *idx, const dsp__binjob *job,
                                  uint32_t item, const dsp__rvert *out[3], const float *uv[3])
{
    if (item & DSP__ITEM_CLIPPED) {
        const dsp__ctri *t = &job->ctris[item & ~DSP__ITEM_CLIPPED];
        for (int k = 0; k < 3; k++) { out[k] = &t->v[k]; uv[k] = t->uv[k]; }
    } else {
        const uint32_t *tri = idx + 3 * (size_t)item;
        for (int k = 0; k < 3; k++) { out[k] = &v->rv[tri[k]]; uv[k] = v->uv + 2 * (size_t)tri[k]; }
    }
}

/* displace/surface.c */
void dsp__surface_free(dsp__surface *g);
/* Brings g to the surface of the frame (s, v): a mesh is displaced here;
 * for the quad, *displace says whether its rows must be displaced and then
 * their normals computed (by the caller, on its threads: grid.c below),
 * sampling the heights from *sample first, or with the samples kept when it
 * is NULL. */
struct dsp__resolved;
dsp_result dsp__surface_update(dsp__surface *g, const struct dsp__resolved *rs,
                               const dsp_image **sample, int *displace);

/* displace/grid.c: the quad's grid */
int dsp__grid_reserve(dsp__surface *g, int nx, int ny);
/* Positions of rows [row0, row1), sampling the heights from `height`
 * first, or with the samples of the last call when it is NULL. */
void dsp__grid_displace_rows(dsp__surface *g, const dsp_image *height, int row0, int row1);
/* Normals of rows [row0, row1), once all positions are in place. */
void dsp__grid_normal_rows(dsp__surface *g, int row0, int row1);
/* One row on its own, for streaming bakes: the heights h(u, v) of row j,
 * columns [i0, i1) (before strength), and the normals of row j from the displaced z of rows
 * j - 1, j, j + 1 (clamped), written to ox, oy, oz with a stride. */
void dsp__grid_height_row(const dsp_image *height, int nx, int ny, int j, int i0, int i1, float *h);
void dsp__grid_normal_row(int nx, int ny, float aspect, int j, const float *z_up, const float *z,
                          const float *z_down, float *ox, float *oy, float *oz, int stride);

/* vertex/vertex.c */
int dsp__verts_reserve(dsp__verts *v, int n);
void dsp__verts_free(dsp__verts *v);

/* bin/bin.c */
int dsp__binjob_reserve(dsp__binjob *job, int ntiles);
void dsp__binjob_free(dsp__binjob *job);
void dsp__bin_triangles(dsp__binjob *job, const dsp__verts *v, const uint32_t *idx,
                        const dsp__frame *f);

/* raster/mask.c */
/* Makes m the summary of logo (whose content key is key) unless it is
 * already; 0: out of memory. */
int dsp__mask_update(dsp__mask *m, const dsp_image *logo, uint64_t key);
void dsp__mask_free(dsp__mask *m);
/* How the mask treats a triangle with these vertex texture coordinates. */
dsp__mask_class dsp__mask_classify(const dsp__mask *m, float cutoff, const float u[3], const float v[3]);
/* The same for triangle t of g. */
dsp__mask_class dsp__mask_classify_tri(const dsp__mask *m, float cutoff, const dsp__surface *g, uint32_t t);

/* shade/shade.c: shades tile t from vis into the RGBA8 image. */
void dsp__shade_tile(const dsp__frame *f, int tile, const dsp__vis *vis, uint8_t *rgba);

#endif
