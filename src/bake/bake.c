/* bake.c - dsp_bake_grid(): the displaced grid of SPEC 3 (or one tile of
 * it) as mesh files, and dsp_mesh_simplify() of general meshes.
 *
 *   grid source    vertices and triangles made on demand from a small cache
 *                  of displaced rows, so a 16384^2 grid streams in O(width)
 *                  memory;
 *   lean source    the height-field triangulation of terrain/ over the
 *                  grid's heights: vertices on grid points, normals of the
 *                  simplified surface; its vertical error (the worst of its
 *                  triangles' scans over every grid point) is reported;
 *   solid source   wraps a top surface with walls down to a flat bottom and
 *                  a bottom fan: a watertight 2-manifold, outward winding.
 *
 * General meshes are simplified by meshoptimizer (not a height field). */
#include <float.h>
#include <meshoptimizer.h>
#include <stdlib.h>
#include <string.h>
#include <strings.h>

#include "core/limits.h"
#include "output/atomic.h"
#include "output/mesh_write.h"
#include "pipeline.h"
#include "scene.h"
#include "terrain/terrain.h"

/* ---- the grid as a source ---- */

enum { ZROWS = 8 };

typedef struct grid_src {
    const dsp_image *height_map;
    int nx, ny;                /* the whole grid */
    int i0, j0, w, h;          /* the tile baked: w x h vertices from (i0, j0) */
    float quad_aspect, strength, mid;
    dsp_bake_xy xy;            /* PIXELS: x = i, y = ny - 1 - j; CRS: x = i step[0], y = j step[1] (from the
                                  origin the writer is given: pixel (0, 0)'s centre) */
    double step[2];
    float *z[ZROWS];           /* displaced z of cached rows */
    int zrow[ZROWS];
    unsigned long zuse[ZROWS], clock;
    int last;                  /* slot of the last row asked for */
    float *nrm;                /* normals of row nrm_row */
    int nrm_row;
} grid_src;

static const float *grid_z(grid_src *g, int j)
{
    if (g->zrow[g->last] == j) return g->z[g->last];   /* the common case: same row again */
    int victim = 0;
    for (int s = 0; s < ZROWS; s++) {
        if (g->zrow[s] == j) { g->zuse[s] = ++g->clock; g->last = s; return g->z[s]; }
        if (g->zuse[s] < g->zuse[victim]) victim = s;
    }
    dsp__grid_height_row(g->height_map, g->nx, g->ny, j, 0, g->nx, g->z[victim]);
    for (int i = 0; i < g->nx; i++) g->z[victim][i] = g->strength * (g->z[victim][i] - g->mid);
    g->zrow[victim] = j;
    g->zuse[victim] = ++g->clock;
    g->last = victim;
    return g->z[victim];
}

/* x, y of grid point (i, j): SPEC 3's quad, or pixels (integers: exact in
 * every format up to 2^24). */
static void grid_xy(const grid_src *g, int i, int j, float pos[2])
{
    if (g->xy == DSP_BAKE_XY_PIXELS) {
        pos[0] = (float)i;
        pos[1] = (float)(g->ny - 1 - j);
        return;
    }
    if (g->xy == DSP_BAKE_XY_CRS) {
        pos[0] = (float)(g->step[0] * i);
        pos[1] = (float)(g->step[1] * j);
        return;
    }
    float u = (float)i / (float)(g->nx - 1), v = (float)j / (float)(g->ny - 1);
    pos[0] = 2.0f * u - 1.0f;
    pos[1] = g->quad_aspect - 2.0f * g->quad_aspect * v;
}

/* The normal of SPEC 3 (central differences, one-sided at the border) from
 * the heights at the four neighbours: T = P(i+1, j) - P(i-1, j), B =
 * P(i, j-1) - P(i, j+1); dx, dy are T's x and B's y (2 cells, or 1 at the
 * border), tz, bz their z. */
static void central_normal(const grid_src *g, int cells_x, int cells_y, float tz, float bz, float n[3])
{
    float tx = 2.0f * (float)cells_x / (float)(g->nx - 1);
    float by = 2.0f * g->quad_aspect * (float)cells_y / (float)(g->ny - 1);
    if (g->xy == DSP_BAKE_XY_PIXELS) { tx = (float)cells_x; by = (float)cells_y; }
    if (g->xy == DSP_BAKE_XY_CRS) { tx = (float)(g->step[0] * cells_x); by = (float)(-g->step[1] * cells_y); }
    n[0] = -tz * by; n[1] = -tx * bz; n[2] = tx * by;
}

static void grid_vertex(void *ctx, uint64_t k, float pos[3], float nrm[3], float uv[2])
{
    grid_src *g = ctx;
    uint32_t kk = (uint32_t)k, i = (uint32_t)g->i0 + kk % (uint32_t)g->w;   /* < 2^32 vertices */
    uint32_t j = (uint32_t)g->j0 + kk / (uint32_t)g->w;
    grid_xy(g, (int)i, (int)j, pos);
    pos[2] = grid_z(g, (int)j)[i];
    if (uv) { uv[0] = (float)i / (float)(g->nx - 1); uv[1] = (float)j / (float)(g->ny - 1); }
    if (!nrm) return;
    int jj = (int)j;
    if (g->xy != DSP_BAKE_XY_DEFAULT) {
        int il = i > 0, ir = (int)i < g->nx - 1, ju = jj > 0, jd = jj < g->ny - 1;
        const float *z = grid_z(g, jj);
        float tz = z[i + (uint32_t)ir] - z[i - (uint32_t)il];
        float bz = grid_z(g, jj - ju)[i] - grid_z(g, jj + jd)[i];
        central_normal(g, il + ir, ju + jd, tz, bz, nrm);
        float len = sqrtf(nrm[0] * nrm[0] + nrm[1] * nrm[1] + nrm[2] * nrm[2]);
        for (int c = 0; c < 3; c++) nrm[c] /= len;
        return;
    }
    if (g->nrm_row != jj) {
        const float *up = grid_z(g, jj > 0 ? jj - 1 : jj), *mid = grid_z(g, jj);
        const float *dn = grid_z(g, jj + 1 < g->ny ? jj + 1 : jj);
        dsp__grid_normal_row(g->nx, g->ny, g->quad_aspect, jj, up, mid, dn, g->nrm, g->nrm + 1, g->nrm + 2, 3);
        g->nrm_row = jj;
    }
    memcpy(nrm, g->nrm + 3 * (size_t)i, sizeof(float) * 3);
}

/* Triangle t in SPEC 3 order: cell (i, j) = t / 2, two per cell. */
static void grid_triangle(void *ctx, uint64_t t, uint32_t idx[3])
{
    const grid_src *g = ctx;
    uint64_t cell = t / 2, cols = (uint64_t)g->w - 1;
    uint32_t a = (uint32_t)((cell / cols) * (uint64_t)g->w + cell % cols), b = a + (uint32_t)g->w;
    if (t % 2 == 0) { idx[0] = a; idx[1] = b; idx[2] = a + 1; }
    else { idx[0] = a + 1; idx[1] = b; idx[2] = b + 1; }
}

/* ---- a top surface closed into a solid ---- */

typedef struct solid_src {
    const dsp__mesh_src *top;
    const uint32_t *ring;      /* border vertices of top, clockwise seen from +z */
    uint64_t nring;
    float zbot;
    float centre[2], centre_uv[2];   /* of the bottom fan: the middle of the (tile's) rectangle */
} solid_src;

static void solid_vertex(void *ctx, uint64_t k, float pos[3], float nrm[3], float uv[2])
{
    const solid_src *s = ctx;
    if (k < s->top->nverts) { s->top->vertex(s->top->ctx, k, pos, nrm, uv); return; }
    k -= s->top->nverts;
    if (k < s->nring) {
        s->top->vertex(s->top->ctx, s->ring[k], pos, NULL, uv);
    } else {                   /* the centre of the bottom */
        pos[0] = s->centre[0];
        pos[1] = s->centre[1];
        if (uv) { uv[0] = s->centre_uv[0]; uv[1] = s->centre_uv[1]; }
    }
    pos[2] = s->zbot;
    if (nrm) { nrm[0] = nrm[1] = 0.0f; nrm[2] = -1.0f; }
}

static void solid_triangle(void *ctx, uint64_t t, uint32_t idx[3])
{
    const solid_src *s = ctx;
    if (t < s->top->ntris) { s->top->triangle(s->top->ctx, t, idx); return; }
    t -= s->top->ntris;
    uint32_t bot = (uint32_t)s->top->nverts, centre = bot + (uint32_t)s->nring;
    uint64_t r = t < 2 * s->nring ? t / 2 : t - 2 * s->nring, r1 = (r + 1) % s->nring;
    uint32_t a = s->ring[r], b = s->ring[r1], a2 = bot + (uint32_t)r, b2 = bot + (uint32_t)r1;
    if (t >= 2 * s->nring) { idx[0] = centre; idx[1] = a2; idx[2] = b2; }   /* bottom, facing -z */
    else if (t % 2 == 0) { idx[0] = a; idx[1] = b; idx[2] = b2; }          /* walls, facing out */
    else { idx[0] = a; idx[1] = b2; idx[2] = a2; }
}

/* The border of an nx x ny grid, clockwise seen from +z (y up): top row to
 * the right, right column down, bottom row to the left, left column up. */
static uint32_t *grid_ring(int nx, int ny, uint64_t *count)
{
    uint64_t n = 2ull * (uint64_t)nx + 2ull * (uint64_t)ny - 4, k = 0;
    uint32_t *ring = malloc(sizeof *ring * n);
    if (!ring) return NULL;
    for (int i = 0; i < nx; i++) ring[k++] = (uint32_t)i;
    for (int j = 1; j < ny; j++) ring[k++] = (uint32_t)(j * nx + nx - 1);
    for (int i = nx - 2; i >= 0; i--) ring[k++] = (uint32_t)((ny - 1) * nx + i);
    for (int j = ny - 2; j >= 1; j--) ring[k++] = (uint32_t)(j * nx);
    *count = n;
    return ring;
}

/* The same walk over the border vertices of a lean mesh: every vertex on a
 * side of the w x h rectangle, ordered by its distance along the walk. */
static uint32_t *lean_ring(const dsp__terrain *t, int w, int h, uint64_t *count)
{
    uint64_t W = (uint64_t)w - 1, H = (uint64_t)h - 1, n = 0;
    uint32_t *at = malloc(sizeof *at * 2 * (W + H));     /* the vertex at each place of the walk */
    if (!at) return NULL;
    memset(at, 0xff, sizeof *at * 2 * (W + H));
    for (uint32_t k = 0; k < t->nverts; k++) {
        uint64_t x = t->xy[2 * k], y = t->xy[2 * k + 1], d;
        if (y == 0) d = x;
        else if (x == W) d = W + y;
        else if (y == H) d = W + H + (W - x);
        else if (x == 0) d = 2 * W + H + (H - y);
        else continue;
        at[d] = k;
    }
    for (uint64_t d = 0; d < 2 * (W + H); d++)
        if (at[d] != UINT32_MAX) at[n++] = at[d];
    *count = n;
    return at;
}

/* ---- the lean surface ---- */

typedef struct lean_src {
    const grid_src *g;
    const dsp__terrain *t;
    dsp__heights h;            /* the tile's heights, its point (0, 0) first */
    float *nrm;                /* 3 a vertex */
} lean_src;

static void lean_position(const lean_src *l, uint32_t k, float pos[3], float uv[2])
{
    const grid_src *g = l->g;
    uint32_t x = l->t->xy[2 * k], y = l->t->xy[2 * k + 1];
    grid_xy(g, g->i0 + (int)x, g->j0 + (int)y, pos);
    pos[2] = g->strength * (dsp__height_at(&l->h, (int)x, (int)y) - g->mid);
    if (uv) { uv[0] = (float)(g->i0 + (int)x) / (float)(g->nx - 1); uv[1] = (float)(g->j0 + (int)y) / (float)(g->ny - 1); }
}

static void lean_vertex(void *ctx, uint64_t k, float pos[3], float nrm[3], float uv[2])
{
    const lean_src *l = ctx;
    lean_position(l, (uint32_t)k, pos, uv);
    if (nrm) memcpy(nrm, l->nrm + 3 * k, sizeof(float) * 3);
}

static void lean_triangle(void *ctx, uint64_t t, uint32_t idx[3])
{
    const lean_src *l = ctx;
    memcpy(idx, l->t->idx + 3 * t, sizeof(uint32_t) * 3);
}

/* Normals of the simplified surface: area-weighted sums of its faces. On
 * the borders of a tile, the normal of SPEC 3 instead (central differences
 * over the whole grid, from the margin of the heights), which both tiles
 * of a border compute alike. */
static void lean_normals(lean_src *l, int tiled)
{
    const dsp__terrain *t = l->t;
    const grid_src *g = l->g;
    memset(l->nrm, 0, sizeof(float) * 3 * t->nverts);
    for (uint32_t f = 0; f < t->ntris; f++) {
        float p[3][3];
        for (int c = 0; c < 3; c++) lean_position(l, t->idx[3 * f + c], p[c], NULL);
        float e1[3] = {p[1][0] - p[0][0], p[1][1] - p[0][1], p[1][2] - p[0][2]};
        float e2[3] = {p[2][0] - p[0][0], p[2][1] - p[0][1], p[2][2] - p[0][2]};
        float n[3] = {e1[1] * e2[2] - e1[2] * e2[1], e1[2] * e2[0] - e1[0] * e2[2], e1[0] * e2[1] - e1[1] * e2[0]};
        for (int c = 0; c < 3; c++)
            for (int a = 0; a < 3; a++) l->nrm[3 * t->idx[3 * f + c] + a] += n[a];
    }
    for (uint32_t k = 0; k < t->nverts; k++) {
        float *n = l->nrm + 3 * k;
        int x = (int)t->xy[2 * k], y = (int)t->xy[2 * k + 1];
        if (tiled && (x == 0 || y == 0 || x == g->w - 1 || y == g->h - 1)) {
            /* T = P(i+1, j) - P(i-1, j), B = P(i, j-1) - P(i, j+1), clamped to the grid */
            int i = g->i0 + x, j = g->j0 + y;
            int il = i > 0, ir = i < g->nx - 1, ju = j > 0, jd = j < g->ny - 1;
            const dsp__heights *h = &l->h;
            float tz = g->strength * (dsp__height_at(h, x + ir, y) - dsp__height_at(h, x - il, y));
            float bz = g->strength * (dsp__height_at(h, x, y - ju) - dsp__height_at(h, x, y + jd));
            central_normal(g, il + ir, ju + jd, tz, bz, n);
        }
        float len = sqrtf(n[0] * n[0] + n[1] * n[1] + n[2] * n[2]);
        if (len > 0) { n[0] /= len; n[1] /= len; n[2] /= len; }
        else { n[0] = n[1] = 0.0f; n[2] = 1.0f; }
    }
}

/* The tile's heights h(u, v) before strength, with a margin of one point
 * on every side (clamped at the grid's border) for the normals. */
static float *tile_heights(const grid_src *g, size_t *stride)
{
    size_t s = (size_t)g->w + 2, rows = (size_t)g->h + 2;
    float *h = dsp__fits_memory(sizeof(float) * s * rows) ? dsp__malloc_big(sizeof(float) * s * rows) : NULL;
    if (!h) return NULL;
    int left = g->i0 > 0, right = g->i0 + g->w < g->nx;   /* whether the margin columns are in the grid */
    for (size_t r = 0; r < rows; r++) {
        int j = g->j0 + (int)r - 1;
        float *row = h + r * s;
        dsp__grid_height_row(g->height_map, g->nx, g->ny, j < 0 ? 0 : j >= g->ny ? g->ny - 1 : j, g->i0 - left,
                             g->i0 + g->w + right, row + 1 - left);
        if (!left) row[0] = row[1];
        if (!right) row[s - 1] = row[s - 2];
    }
    *stride = s;
    return h;
}

/* The share of t's triangles whose smallest angle, in the grid's plane, is
 * under 5 degrees: each corner's angle from its two sides' cross and dot
 * products (integers, exact), tan = |cross| / dot. */
static double thin_share(const dsp__terrain *t)
{
    const double tan5 = tan(5.0 * 3.14159265358979323846 / 180.0);
    uint64_t thin = 0;
    for (uint32_t f = 0; f < t->ntris; f++) {
        int64_t x[3], y[3];
        for (int c = 0; c < 3; c++) { x[c] = t->xy[2 * t->idx[3 * f + c]]; y[c] = t->xy[2 * t->idx[3 * f + c] + 1]; }
        for (int c = 0; c < 3; c++) {   /* the angle at corner c: tan = |cross| / dot */
            int64_t ax = x[(c + 1) % 3] - x[c], ay = y[(c + 1) % 3] - y[c];
            int64_t bx = x[(c + 2) % 3] - x[c], by = y[(c + 2) % 3] - y[c];
            double cross = fabs((double)(ax * by - ay * bx)), dot = (double)(ax * bx + ay * by);
            if (dot > 0 && cross < tan5 * dot) { thin++; break; }
        }
    }
    return t->ntris ? (double)thin / (double)t->ntris : 0.0;
}

/* NAME.prj beside a mesh (its extension replaced); malloc'd, NULL when out
 * of memory. */
static char *prj_name(const char *mesh_path)
{
    size_t len = strlen(mesh_path);
    const char *dot = strrchr(mesh_path, '.');
    char *prj = malloc(len + 8);
    if (!prj) return NULL;
    size_t stem = dot && !strchr(dot, '/') ? (size_t)(dot - mesh_path) : len;
    memcpy(prj, mesh_path, stem);
    strcpy(prj + stem, ".prj");
    return prj;
}

/* The CRS beside the mesh: NAME.prj, the WKT as GIS tools read it; atomic
 * like the mesh. */
static dsp_result write_prj(const char *mesh_path, const char *wkt, char *err, size_t n)
{
    char *prj = prj_name(mesh_path);
    if (!prj) return dsp__fail(err, n, DSP_ERR_NOMEM, "out of memory");
    dsp__atomic a;
    dsp_result r = dsp__atomic_open(&a, prj, err, n);
    if (r == DSP_OK) {
        int ok = fputs(wkt, a.f) >= 0 && fputc('\n', a.f) != EOF;
        r = dsp__atomic_close(&a, ok, err, n);
    }
    free(prj);
    return r;
}

/* ---- the front end ---- */

typedef struct progress_map { void (*fn)(void *, double); void *user; double from, to; } progress_map;

static void mapped_progress(void *user, double f)
{
    const progress_map *m = user;
    m->fn(m->user, m->from + (m->to - m->from) * f);
}

/* Tile (tile_x, tile_y) of the desc's split of a grid of nx x ny points:
 * tile I spans columns I (NX-1) / NI .. (I+1) (NX-1) / NI, rows alike (so
 * neighbours share their border). */
static void tile_rect(const dsp_bake_desc *d, int nx, int ny, int *i0, int *j0, int *w, int *h)
{
    int64_t cx = nx - 1, cy = ny - 1;
    *i0 = (int)(d->tile_x * cx / d->tiles_x);
    *w = (int)((d->tile_x + 1) * cx / d->tiles_x) - *i0 + 1;
    *j0 = (int)(d->tile_y * cy / d->tiles_y);
    *h = (int)((d->tile_y + 1) * cy / d->tiles_y) - *j0 + 1;
}

dsp_result dsp_bake_window(const dsp_bake_desc *d, int map_w, int map_h, int *x, int *y, int *w, int *h)
{
    *x = *y = *w = *h = 0;
    if (!d || map_w < 2 || map_h < 2 || d->tiles_x < 1 || d->tiles_y < 1 || d->tiles_x > map_w - 1 ||
        d->tiles_y > map_h - 1 || d->tile_x < 0 || d->tile_y < 0 || d->tile_x >= d->tiles_x || d->tile_y >= d->tiles_y)
        return DSP_ERR_INVALID_ARG;
    int i0, j0, tw, th;
    tile_rect(d, map_w, map_h, &i0, &j0, &tw, &th);
    *x = i0 - (i0 > 0);
    *y = j0 - (j0 > 0);
    *w = i0 + tw + (i0 + tw < map_w) - *x;
    *h = j0 + th + (j0 + th < map_h) - *y;
    return DSP_OK;
}

static dsp_result check(const dsp__resolved *rs, const dsp_bake_desc *d, char *err, size_t n)
{
    if (!rs->height_map) return dsp__fail(err, n, DSP_ERR_NOMEM, "out of memory for the built-in assets");
    /* simplified tiles hold a tile's share: maps as large as a DEM may be */
    int tiles = d->tiles_x > 0 && d->max_error > 0, side = tiles ? DSP_MAX_DEM_SIDE : DSP_MAX_BAKE_GRID_SIDE;
    if (rs->grid_x < 2 || rs->grid_y < 2 || rs->grid_x > side || rs->grid_y > side)
        return dsp__fail(err, n, DSP_ERR_INVALID_ARG, "grid: %dx%d is outside 2x2 .. %dx%d%s", rs->grid_x, rs->grid_y,
                         side, side, tiles ? "" : " (more with --max-error tiles)");
    if (d->window && !tiles)
        return dsp__fail(err, n, DSP_ERR_INVALID_ARG, "window: a window of the map is baked as simplified tiles only "
                         "(max_error, tiles)");
    if (d->window && !(isfinite(d->map_range[0]) && isfinite(d->map_range[1]) && d->map_range[0] <= d->map_range[1]))
        return dsp__fail(err, n, DSP_ERR_INVALID_ARG, "window: map_range is not lo <= hi");
    if (!isfinite(rs->strength) || fabsf(rs->strength) > 1e4f || !isfinite(rs->midlevel) || fabsf(rs->midlevel) > 1e4f)
        return dsp__fail(err, n, DSP_ERR_INVALID_ARG, "strength, midlevel: must be finite, |x| <= 10000");
    if (!(d->base >= 0.0f && d->base <= 1e6f)) return dsp__fail(err, n, DSP_ERR_INVALID_ARG, "base: must be >= 0");
    if (d->xy != DSP_BAKE_XY_DEFAULT && d->xy != DSP_BAKE_XY_PIXELS && d->xy != DSP_BAKE_XY_CRS)
        return dsp__fail(err, n, DSP_ERR_INVALID_ARG, "xy: %d is not a dsp_bake_xy", (int)d->xy);
    if (d->xy == DSP_BAKE_XY_CRS && (!d->georef || !d->georef->valid))
        return dsp__fail(err, n, DSP_ERR_INVALID_ARG, "xy: CRS positions need a georeferenced DEM (dsp_dem_load)");
    if (!(d->max_error >= 0.0f && d->max_error < 1.0f))
        return dsp__fail(err, n, DSP_ERR_INVALID_ARG, "max-error: must be in (0, 1)");
    if (d->max_triangles == 1 || (d->max_vertices && d->max_vertices < 4))
        return dsp__fail(err, n, DSP_ERR_INVALID_ARG, "max-triangles, max-vertices: at least 2 triangles, 4 vertices");
    if (d->tiles_x || d->tiles_y || d->tile_x || d->tile_y) {
        if (d->tiles_x < 1 || d->tiles_y < 1 || d->tiles_x > rs->grid_x - 1 || d->tiles_y > rs->grid_y - 1)
            return dsp__fail(err, n, DSP_ERR_INVALID_ARG, "tiles: %dx%d tiles of a %dx%d grid: each from 1 to the cells",
                             d->tiles_x, d->tiles_y, rs->grid_x, rs->grid_y);
        if (d->tile_x < 0 || d->tile_y < 0 || d->tile_x >= d->tiles_x || d->tile_y >= d->tiles_y)
            return dsp__fail(err, n, DSP_ERR_INVALID_ARG, "tile: %d,%d is outside 0,0 .. %d,%d", d->tile_x, d->tile_y,
                             d->tiles_x - 1, d->tiles_y - 1);
        if (d->max_triangles || d->max_vertices)
            return dsp__fail(err, n, DSP_ERR_INVALID_ARG,
                             "tile: simplified tiles take --max-error only (a budget would differ per tile)");
        int64_t tw = (rs->grid_x - 2) / d->tiles_x + 2, th = (rs->grid_y - 2) / d->tiles_y + 2;   /* the largest */
        if (tiles && (tw > DSP__TERRAIN_MAX_SIDE || th > DSP__TERRAIN_MAX_SIDE))
            return dsp__fail(err, n, DSP_ERR_INVALID_ARG, "tiles: %dx%d tiles of a %dx%d grid are up to %lldx%lld "
                             "points: at most %d a side (more tiles)", d->tiles_x, d->tiles_y, rs->grid_x, rs->grid_y,
                             (long long)tw, (long long)th, DSP__TERRAIN_MAX_SIDE);
    }
    return DSP_OK;
}

dsp_result dsp_bake_grid(const dsp_scene *s, const dsp_bake_desc *desc, const char *path, dsp_bake_stats *stats,
                         char *err, size_t n)
{
    dsp_bake_desc d = desc ? *desc : (dsp_bake_desc){0};
    dsp_bake_stats st = {0};
    dsp__resolved rs;
    dsp__scene_resolve_surface(s, &rs);
    dsp_result r = check(&rs, &d, err, n);
    if (r != DSP_OK) return r;
    if (!dsp__mesh_format(path))
        return dsp__fail(err, n, DSP_ERR_INVALID_ARG, "%s: not a mesh name (.obj, .ply, .stl, .glb)", path);
    const char *dot = strrchr(path, '.');
    if (d.xy == DSP_BAKE_XY_CRS && !strcasecmp(dot, ".stl"))
        return dsp__fail(err, n, DSP_ERR_INVALID_ARG, "%s: STL holds float32 positions, half-metre steps at a "
                         "UTM northing: bake CRS positions to .obj, .ply or .glb (or give --xy pixels)", path);
    if (d.xy == DSP_BAKE_XY_CRS && d.georef->crs_wkt) {   /* the .prj too must replace no input, before a byte */
        char *prj = prj_name(path);
        const char *input = prj ? dsp_guard_check(prj) : NULL;
        if (input) r = dsp__fail(err, n, DSP_ERR_INVALID_ARG, "%s: is the input %s: refusing to replace it", prj, input);
        free(prj);
        if (r != DSP_OK) return r;
    }

    grid_src g = {rs.height_map, rs.grid_x, rs.grid_y, 0, 0, rs.grid_x, rs.grid_y,
                  rs.quad_aspect, rs.strength, rs.midlevel, d.xy, {0, 0}, {0}, {0}, {0}, 0, 0, NULL, -1};
    double origin[3] = {0, 0, 0};
    if (d.xy == DSP_BAKE_XY_CRS) {
        const double *t = d.georef->transform;
        g.step[0] = t[1];
        g.step[1] = t[5];
        origin[0] = t[0] + 0.5 * t[1];
        origin[1] = t[3] + 0.5 * t[5];
    }
    int tiled = d.tiles_x > 0;
    if (tiled) tile_rect(&d, g.nx, g.ny, &g.i0, &g.j0, &g.w, &g.h);
    if (d.window) {            /* the tile and its margin (tile_heights) in the window */
        const dsp_image *w = g.height_map;
        int x0, y0, ww, wh;
        dsp_bake_window(&d, g.nx, g.ny, &x0, &y0, &ww, &wh);
        if (w->channels != 1 || d.window_x < 0 || d.window_y < 0 || d.window_x > x0 || d.window_y > y0 ||
            (int64_t)d.window_x + w->width < x0 + ww || (int64_t)d.window_y + w->height < y0 + wh ||
            (int64_t)d.window_x + w->width > g.nx || (int64_t)d.window_y + w->height > g.ny)
            return dsp__fail(err, n, DSP_ERR_INVALID_ARG, "window: %dx%d heights at %d,%d do not hold pixels %d,%d .. "
                             "%d,%d of the %dx%d map (one channel)", w->width, w->height, d.window_x, d.window_y, x0,
                             y0, x0 + ww - 1, y0 + wh - 1, g.nx, g.ny);
    }
    int ok = (g.nrm = malloc(sizeof(float) * 3 * (size_t)g.nx)) != NULL;
    for (int k = 0; k < ZROWS; k++) { g.zrow[k] = -1; ok &= (g.z[k] = malloc(sizeof(float) * (size_t)g.nx)) != NULL; }
    uint64_t nv = (uint64_t)g.w * (uint64_t)g.h, nt = 2ull * (uint64_t)(g.w - 1) * (uint64_t)(g.h - 1);
    dsp__mesh_src top = {nv, nt, 1, &g, grid_vertex, grid_triangle, NULL, NULL, 0, {0}};
    float *hts = NULL;
    uint32_t *ring = NULL;
    dsp__terrain lean = {0};
    lean_src ls = {&g, &lean, {0}, NULL};
    float zmin = FLT_MAX;
    int simplify = d.max_error > 0 || d.max_triangles || d.max_vertices;
    if (!ok) { r = dsp__fail(err, n, DSP_ERR_NOMEM, "bake: out of memory"); goto done; }

    if (simplify) {
        /* The whole grid of a height map's own size, held as its luma: the
         * heights are the map's rows themselves (SPEC 3's texel (i, j)
         * exactly; no copy, and no margin: only tiles' borders read one);
         * so are a window's (the grid is the map's size, and the window
         * holds the tile's margin but where the grid ends). */
        const dsp_image *hm = g.height_map;
        size_t hstride = 0;
        if (!tiled && hm->channels == 1 && g.nx == hm->width && g.ny == hm->height) {
            ls.h = dsp__heights_of(hm);
        } else if (d.window) {         /* the window's own rows: it holds the tile and its margin */
            ls.h = dsp__heights_shift(dsp__heights_of(hm), g.i0 - d.window_x, g.j0 - d.window_y);
        } else if ((hts = tile_heights(&g, &hstride))) {
            ls.h = (dsp__heights){hts + hstride + 1, NULL, (ptrdiff_t)hstride, 0.0f, 0.0f};
        } else {
            r = dsp__fail(err, n, DSP_ERR_NOMEM, "bake: the %dx%d heights do not fit in memory (or --max-memory)", g.w, g.h);
            goto done;
        }
        progress_map pm = {d.progress, d.user, 0.0, 0.8};
        dsp__terrain_desc td = {ls.h, g.w, g.h, d.max_error, d.max_triangles, d.max_vertices,
                                tiled, d.delaunay, d.progress ? mapped_progress : NULL, &pm};
        if ((r = dsp__terrain_build(&td, &lean, err, n)) != DSP_OK) goto done;
        st.max_error = lean.max_error;
        st.thin_share = thin_share(&lean);
        if (!(ls.nrm = dsp__malloc_big(sizeof(float) * 3 * (lean.nverts ? lean.nverts : 1)))) {
            r = dsp__fail(err, n, DSP_ERR_NOMEM, "bake: out of memory");
            goto done;
        }
        lean_normals(&ls, tiled);
        top = (dsp__mesh_src){lean.nverts, lean.ntris, 1, &ls, lean_vertex, lean_triangle, NULL, NULL, 0, {0}};
        st.simplified = 1;
    }
    solid_src solid;
    dsp__mesh_src out = top;
    if (d.base > 0) {
        /* one pass over the rows of the whole grid, so tiles agree on it;
         * from a window, the map's range (z is monotonic in the height) */
        if (d.window) zmin = fminf(g.strength * (d.map_range[0] - g.mid), g.strength * (d.map_range[1] - g.mid));
        for (int j = 0; j < g.ny && !d.window; j++) {
            const float *z = grid_z(&g, j);
            for (int i = 0; i < g.nx; i++) zmin = fminf(zmin, z[i]);
        }
        uint64_t nring;
        ring = simplify ? lean_ring(&lean, g.w, g.h, &nring) : grid_ring(g.w, g.h, &nring);
        if (!ring) { r = dsp__fail(err, n, DSP_ERR_NOMEM, "bake: out of memory"); goto done; }
        float cu = ((float)g.i0 + 0.5f * (float)(g.w - 1)) / (float)(g.nx - 1);
        float cv = ((float)g.j0 + 0.5f * (float)(g.h - 1)) / (float)(g.ny - 1);
        float cxy[2] = {2.0f * cu - 1.0f, g.quad_aspect - 2.0f * g.quad_aspect * cv};
        if (g.xy == DSP_BAKE_XY_PIXELS) { cxy[0] = (float)g.i0 + 0.5f * (float)(g.w - 1); cxy[1] = (float)(g.ny - 1 - g.j0) - 0.5f * (float)(g.h - 1); }
        if (g.xy == DSP_BAKE_XY_CRS) {
            cxy[0] = (float)(g.step[0] * ((double)g.i0 + 0.5 * (g.w - 1)));
            cxy[1] = (float)(g.step[1] * ((double)g.j0 + 0.5 * (g.h - 1)));
        }
        solid = (solid_src){&top, ring, nring, zmin - d.base, {cxy[0], cxy[1]}, {cu, cv}};
        out = (dsp__mesh_src){top.nverts + nring + 1, top.ntris + 3 * nring, 1, &solid, solid_vertex, solid_triangle,
                              NULL, NULL, 0, {0}};
    }
    /* The write is all of the progress, or its last 20% after simplifying. */
    progress_map pw = {d.progress, d.user, st.simplified ? 0.8 : 0.0, 1.0};
    if (d.progress) { out.progress = mapped_progress; out.user = &pw; }
    memcpy(out.origin, origin, sizeof origin);
    r = dsp__write_mesh_src(path, &out, err, n);
    if (r == DSP_OK && d.xy == DSP_BAKE_XY_CRS && d.georef->crs_wkt) r = write_prj(path, d.georef->crs_wkt, err, n);
    st.vertices = out.nverts;
    st.triangles = out.ntris;
    if (d.progress && r == DSP_OK) d.progress(d.user, 1.0);
done:
    for (int k = 0; k < ZROWS; k++) free(g.z[k]);
    free(g.nrm); free(hts); free(ring); free(ls.nrm);
    dsp__terrain_free(&lean);
    if (stats) *stats = st;
    return r;
}

dsp_result dsp_mesh_simplify(dsp_mesh *m, uint32_t max_triangles, float max_error, double *error, char *err, size_t n)
{
    uint32_t *dst = dsp__malloc_big(sizeof(uint32_t) * 3 * (m->ntris ? m->ntris : 1));
    if (!dst) return dsp__fail(err, n, DSP_ERR_NOMEM, "simplify: out of memory");
    float scale = meshopt_simplifyScale(m->pos, m->nverts, 12), reached = 0;
    size_t target = max_triangles && max_triangles < m->ntris ? 3 * (size_t)max_triangles : 3 * (size_t)m->ntris;
    if (!max_triangles) target = 0;
    float target_error = max_error > 0 && scale > 0 ? max_error / scale : FLT_MAX;
    size_t count = meshopt_simplify(dst, m->idx, 3 * (size_t)m->ntris, m->pos, m->nverts, 12, target, target_error,
                                    meshopt_SimplifyLockBorder, &reached);
    memcpy(m->idx, dst, sizeof(uint32_t) * count);
    m->ntris = (uint32_t)(count / 3);
    free(dst);
    /* Drop the vertices no triangle uses any more (order kept). */
    uint32_t *remap = dsp__malloc_big(sizeof(uint32_t) * (m->nverts ? m->nverts : 1)), used = 0;
    if (!remap) return dsp__fail(err, n, DSP_ERR_NOMEM, "simplify: out of memory");
    memset(remap, 0xff, sizeof(uint32_t) * m->nverts);
    for (size_t k = 0; k < count; k++) remap[m->idx[k]] = 0;
    for (uint32_t v = 0; v < m->nverts; v++) {
        if (remap[v]) continue;
        memmove(m->pos + 3 * (size_t)used, m->pos + 3 * (size_t)v, sizeof(float) * 3);
        memmove(m->nrm + 3 * (size_t)used, m->nrm + 3 * (size_t)v, sizeof(float) * 3);
        if (m->uv) memmove(m->uv + 2 * (size_t)used, m->uv + 2 * (size_t)v, sizeof(float) * 2);
        remap[v] = used++;
    }
    for (size_t k = 0; k < count; k++) m->idx[k] = remap[m->idx[k]];
    m->nverts = used;
    free(remap);
    if (error) *error = (double)reached * scale;
    return DSP_OK;
}
