/* bake.c - dsp_bake_grid(): the displaced grid of SPEC 3 as mesh files.
 *
 *   grid source    vertices and triangles made on demand from a small cache
 *                  of displaced rows, so a 16384^2 grid streams in O(width)
 *                  memory;
 *   solid source   wraps a top surface with walls down to a flat bottom and
 *                  a bottom fan: a watertight 2-manifold, outward winding;
 *   simplify       meshoptimizer with locked borders; the vertical error is
 *                  then measured against the dense grid (each grid vertex
 *                  against the simplified triangle over it), and the target
 *                  tightened until the measured error meets the bound. */
#include <float.h>
#include <meshoptimizer.h>
#include <stdlib.h>
#include <string.h>

#include "output/mesh_write.h"
#include "pipeline.h"
#include "scene.h"

/* ---- the grid as a source ---- */

enum { ZROWS = 8 };

typedef struct grid_src {
    const dsp_image *height;
    int nx, ny;
    float aspect, strength, mid;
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
    dsp__grid_height_row(g->height, g->nx, g->ny, j, g->z[victim]);
    for (int i = 0; i < g->nx; i++) g->z[victim][i] = g->strength * (g->z[victim][i] - g->mid);
    g->zrow[victim] = j;
    g->zuse[victim] = ++g->clock;
    g->last = victim;
    return g->z[victim];
}

static void grid_vertex(void *ctx, uint64_t k, float pos[3], float nrm[3], float uv[2])
{
    grid_src *g = ctx;
    uint32_t kk = (uint32_t)k, i = kk % (uint32_t)g->nx, j = kk / (uint32_t)g->nx;   /* < 2^32 vertices */
    float u = (float)i / (float)(g->nx - 1), v = (float)j / (float)(g->ny - 1);
    pos[0] = 2.0f * u - 1.0f;
    pos[1] = g->aspect - 2.0f * g->aspect * v;
    pos[2] = grid_z(g, (int)j)[i];
    if (uv) { uv[0] = u; uv[1] = v; }
    if (!nrm) return;
    if (g->nrm_row != (int)j) {
        int jj = (int)j;
        const float *up = grid_z(g, jj > 0 ? jj - 1 : jj), *mid = grid_z(g, jj);
        const float *dn = grid_z(g, jj + 1 < g->ny ? jj + 1 : jj);
        dsp__grid_normal_row(g->nx, g->ny, g->aspect, jj, up, mid, dn, g->nrm, g->nrm + 1, g->nrm + 2, 3);
        g->nrm_row = jj;
    }
    memcpy(nrm, g->nrm + 3 * (size_t)i, sizeof(float) * 3);
}

/* Triangle t in SPEC 3 order: cell (i, j) = t / 2, two per cell. */
static void grid_triangle(void *ctx, uint64_t t, uint32_t idx[3])
{
    const grid_src *g = ctx;
    uint64_t cell = t / 2, cols = (uint64_t)g->nx - 1;
    uint32_t a = (uint32_t)((cell / cols) * (uint64_t)g->nx + cell % cols), b = a + (uint32_t)g->nx;
    if (t % 2 == 0) { idx[0] = a; idx[1] = b; idx[2] = a + 1; }
    else { idx[0] = a + 1; idx[1] = b; idx[2] = b + 1; }
}

/* ---- a top surface closed into a solid ---- */

typedef struct solid_src {
    const dsp__mesh_src *top;
    const uint32_t *ring;      /* border vertices of top, clockwise seen from +z */
    uint64_t nring;
    float zbot;
} solid_src;

static void solid_vertex(void *ctx, uint64_t k, float pos[3], float nrm[3], float uv[2])
{
    const solid_src *s = ctx;
    if (k < s->top->nverts) { s->top->vertex(s->top->ctx, k, pos, nrm, uv); return; }
    k -= s->top->nverts;
    if (k < s->nring) {
        s->top->vertex(s->top->ctx, s->ring[k], pos, NULL, uv);
    } else {                   /* the centre of the bottom */
        pos[0] = pos[1] = 0.0f;
        if (uv) uv[0] = uv[1] = 0.5f;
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
static uint32_t *grid_ring(int nx, int ny, const uint32_t *remap, uint64_t *count)
{
    uint64_t n = 2ull * (uint64_t)nx + 2ull * (uint64_t)ny - 4, k = 0;
    uint32_t *ring = malloc(sizeof *ring * n);
    if (!ring) return NULL;
    for (int i = 0; i < nx; i++) ring[k++] = (uint32_t)i;
    for (int j = 1; j < ny; j++) ring[k++] = (uint32_t)(j * nx + nx - 1);
    for (int i = nx - 2; i >= 0; i--) ring[k++] = (uint32_t)((ny - 1) * nx + i);
    for (int j = ny - 2; j >= 1; j--) ring[k++] = (uint32_t)(j * nx);
    if (remap)
        for (uint64_t r = 0; r < n; r++) ring[r] = remap[ring[r]];
    *count = n;
    return ring;
}

/* ---- simplification ---- */

/* Max |h_simplified - h_dense| over the grid vertices, in height units:
 * every simplified triangle is walked over the grid lattice it covers (its
 * vertices are grid vertices, so (i, j) are its plane coordinates). */
static double vertical_error(const float *z, int nx, int ny, const uint32_t *idx, size_t nidx, float strength,
                             uint64_t *uncovered)
{
    double worst = 0.0;
    uint8_t *seen = calloc((size_t)nx * ny, 1);
    for (size_t t = 0; t < nidx; t += 3) {
        double x[3], y[3], zz[3];
        for (int k = 0; k < 3; k++) {
            x[k] = (double)(idx[t + k] % (uint32_t)nx);
            y[k] = (double)(idx[t + k] / (uint32_t)nx);
            zz[k] = z[idx[t + k]];
        }
        double area = (x[1] - x[0]) * (y[2] - y[0]) - (y[1] - y[0]) * (x[2] - x[0]);
        if (area == 0) continue;
        int i0 = (int)fmin(x[0], fmin(x[1], x[2])), i1 = (int)fmax(x[0], fmax(x[1], x[2]));
        int j0 = (int)fmin(y[0], fmin(y[1], y[2])), j1 = (int)fmax(y[0], fmax(y[1], y[2]));
        for (int j = j0; j <= j1; j++)
            for (int i = i0; i <= i1; i++) {
                double w1 = ((x[0] - x[2]) * (j - y[2]) - (y[0] - y[2]) * (i - x[2])) / area;
                double w2 = ((x[1] - x[0]) * (j - y[0]) - (y[1] - y[0]) * (i - x[0])) / area;
                double w0 = 1 - w1 - w2;
                if (w0 < -1e-9 || w1 < -1e-9 || w2 < -1e-9) continue;
                /* w1 goes with vertex 1 through the edge 2 -> 0, w2 with vertex 2 */
                double zi = w0 * zz[0] + w1 * zz[1] + w2 * zz[2];
                double e = fabs(zi - z[(size_t)j * nx + i]);
                if (e > worst) worst = e;
                if (seen) seen[(size_t)j * nx + i] = 1;
            }
    }
    *uncovered = 0;
    for (size_t k = 0; seen && k < (size_t)nx * ny; k++) *uncovered += !seen[k];
    free(seen);
    return strength != 0.0f ? worst / fabs((double)strength) : 0.0;
}

typedef struct compact_src {     /* the simplified top: a subset of grid vertices */
    grid_src *grid;
    const uint32_t *old_id;      /* compact -> grid vertex */
    const uint32_t *idx;
    uint64_t nverts, ntris;
} compact_src;

static void compact_vertex(void *ctx, uint64_t k, float pos[3], float nrm[3], float uv[2])
{
    compact_src *c = ctx;
    grid_vertex(c->grid, c->old_id[k], pos, nrm, uv);
}

static void compact_triangle(void *ctx, uint64_t t, uint32_t idx[3])
{
    const compact_src *c = ctx;
    memcpy(idx, c->idx + 3 * t, sizeof(uint32_t) * 3);
}

/* ---- the front end ---- */

typedef struct progress_map { void (*fn)(void *, double); void *user; double from; } progress_map;

static void mapped_progress(void *user, double f)
{
    const progress_map *m = user;
    m->fn(m->user, m->from + (1.0 - m->from) * f);
}

static dsp_result check(const dsp_scene *s, const dsp__resolved *v, const dsp_bake_desc *d, char *err, size_t n)
{
    if (!v->height || !v->logo) return dsp__fail(err, n, DSP_ERR_NOMEM, "out of memory for the built-in assets");
    if (v->grid_x < 2 || v->grid_y < 2 || v->grid_x > DSP_MAX_BAKE_GRID_SIDE || v->grid_y > DSP_MAX_BAKE_GRID_SIDE)
        return dsp__fail(err, n, DSP_ERR_INVALID_ARG, "grid: %dx%d is outside 2x2 .. %dx%d", v->grid_x, v->grid_y,
                         DSP_MAX_BAKE_GRID_SIDE, DSP_MAX_BAKE_GRID_SIDE);
    if (!isfinite(v->strength) || fabsf(v->strength) > 1e4f || !isfinite(s->midlevel) || fabsf(s->midlevel) > 1e4f)
        return dsp__fail(err, n, DSP_ERR_INVALID_ARG, "strength, midlevel: must be finite, |x| <= 10000");
    if (!(d->base >= 0.0f && d->base <= 1e6f)) return dsp__fail(err, n, DSP_ERR_INVALID_ARG, "base: must be >= 0");
    if (!(d->max_error >= 0.0f && d->max_error <= 1.0f))
        return dsp__fail(err, n, DSP_ERR_INVALID_ARG, "max-error: must be in [0, 1]");
    if ((d->max_error > 0 || d->max_triangles) &&
        (v->grid_x > DSP_MAX_SIMPLIFY_GRID_SIDE || v->grid_y > DSP_MAX_SIMPLIFY_GRID_SIDE))
        return dsp__fail(err, n, DSP_ERR_TOO_LARGE, "simplification holds the grid in memory: grids up to %dx%d",
                         DSP_MAX_SIMPLIFY_GRID_SIDE, DSP_MAX_SIMPLIFY_GRID_SIDE);
    return DSP_OK;
}

dsp_result dsp_bake_grid(const dsp_scene *s, const dsp_bake_desc *desc, const char *path, dsp_bake_stats *stats,
                         char *err, size_t n)
{
    dsp_bake_desc d = desc ? *desc : (dsp_bake_desc){0};
    dsp_bake_stats st = {0};
    dsp__resolved v;
    dsp__scene_resolve(s, &v);
    dsp_result r = check(s, &v, &d, err, n);
    if (r != DSP_OK) return r;
    if (!dsp__mesh_format(path))
        return dsp__fail(err, n, DSP_ERR_INVALID_ARG, "%s: not a mesh name (.obj, .ply, .stl, .glb)", path);

    grid_src g = {v.height, v.grid_x, v.grid_y, (float)v.logo->height / (float)v.logo->width, v.strength,
                  s->midlevel, {0}, {0}, {0}, 0, 0, NULL, -1};
    int ok = (g.nrm = malloc(sizeof(float) * 3 * (size_t)g.nx)) != NULL;
    for (int k = 0; k < ZROWS; k++) { g.zrow[k] = -1; ok &= (g.z[k] = malloc(sizeof(float) * (size_t)g.nx)) != NULL; }
    uint64_t nv = (uint64_t)g.nx * (uint64_t)g.ny, nt = 2ull * (uint64_t)(g.nx - 1) * (uint64_t)(g.ny - 1);
    dsp__mesh_src grid = {nv, nt, 1, &g, grid_vertex, grid_triangle, NULL, NULL}, top = grid;
    float *zall = NULL, *xyz = NULL;
    uint32_t *idx = NULL, *simple = NULL, *remap = NULL, *old_id = NULL, *ring = NULL;
    compact_src cs = {&g, NULL, NULL, 0, 0};
    float zmin = FLT_MAX;
    if (!ok) { r = dsp__fail(err, n, DSP_ERR_NOMEM, "bake: out of memory"); goto done; }

    if (d.max_error > 0 || d.max_triangles) {
        /* The whole grid in memory: positions for meshoptimizer, z for the error. */
        zall = malloc(sizeof(float) * nv);
        xyz = malloc(sizeof(float) * 3 * nv);
        idx = malloc(sizeof(uint32_t) * 3 * nt);
        simple = malloc(sizeof(uint32_t) * 3 * nt);
        if (!zall || !xyz || !idx || !simple) { r = dsp__fail(err, n, DSP_ERR_NOMEM, "bake: out of memory"); goto done; }
        for (uint64_t k = 0; k < nv; k++) {
            grid_vertex(&g, k, xyz + 3 * k, NULL, NULL);
            zall[k] = xyz[3 * k + 2];
            zmin = fminf(zmin, zall[k]);
        }
        for (uint64_t t = 0; t < nt; t++) grid_triangle(&g, t, idx + 3 * t);
        if (d.progress) d.progress(d.user, 0.2);
        float scale = meshopt_simplifyScale(xyz, nv, 12);
        double bound = d.max_error > 0 ? (double)d.max_error : INFINITY;
        size_t target = d.max_triangles ? 3 * (size_t)(d.max_triangles < nt ? d.max_triangles : nt) : 0;
        /* meshoptimizer's error is a distance relative to the mesh's extent:
         * start from the vertical bound in world units and tighten until the
         * measured vertical error is within it. */
        float target_error = d.max_error > 0 ? (float)(d.max_error * fabs((double)v.strength) / (double)scale) : FLT_MAX;
        size_t count = 0;
        for (int attempt = 0; attempt < 24; attempt++) {
            count = meshopt_simplify(simple, idx, 3 * nt, xyz, nv, 12, target, target_error,
                                     meshopt_SimplifyLockBorder, NULL);
            uint64_t uncovered;
            st.max_error = vertical_error(zall, g.nx, g.ny, simple, count, v.strength, &uncovered);
            if ((st.max_error <= bound && uncovered == 0) || count == 3 * nt) break;
            if (attempt == 23) { memcpy(simple, idx, sizeof(uint32_t) * 3 * nt); count = 3 * nt; st.max_error = 0; }
            target_error *= 0.5f;
            if (target_error > 1e30f) target_error = 1.0f;
        }
        if (d.progress) d.progress(d.user, 0.6);
        /* Keep only the vertices in use, in grid order. */
        remap = malloc(sizeof(uint32_t) * nv);
        old_id = malloc(sizeof(uint32_t) * nv);
        if (!remap || !old_id) { r = dsp__fail(err, n, DSP_ERR_NOMEM, "bake: out of memory"); goto done; }
        memset(remap, 0xff, sizeof(uint32_t) * nv);
        for (size_t k = 0; k < count; k++) remap[simple[k]] = 0;
        uint32_t used = 0;
        for (uint64_t k = 0; k < nv; k++)
            if (remap[k] == 0) { old_id[used] = (uint32_t)k; remap[k] = used++; }
        for (size_t k = 0; k < count; k++) simple[k] = remap[simple[k]];
        cs.old_id = old_id;
        cs.idx = simple;
        cs.nverts = used;
        cs.ntris = count / 3;
        top = (dsp__mesh_src){cs.nverts, cs.ntris, 1, &cs, compact_vertex, compact_triangle, NULL, NULL};
        st.simplified = 1;
    }
    solid_src solid;
    dsp__mesh_src out = top;
    if (d.base > 0) {
        if (zmin == FLT_MAX)       /* not yet known: one pass over the rows */
            for (int j = 0; j < g.ny; j++) {
                const float *z = grid_z(&g, j);
                for (int i = 0; i < g.nx; i++) zmin = fminf(zmin, z[i]);
            }
        uint64_t nring;
        ring = grid_ring(g.nx, g.ny, st.simplified ? remap : NULL, &nring);
        if (!ring) { r = dsp__fail(err, n, DSP_ERR_NOMEM, "bake: out of memory"); goto done; }
        solid = (solid_src){&top, ring, nring, zmin - d.base};
        out = (dsp__mesh_src){top.nverts + nring + 1, top.ntris + 3 * nring, 1, &solid, solid_vertex, solid_triangle,
                              NULL, NULL};
    }
    /* The write is all of the progress, or its last 40% after simplifying. */
    progress_map pm = {d.progress, d.user, st.simplified ? 0.6 : 0.0};
    if (d.progress) { out.progress = mapped_progress; out.user = &pm; }
    r = dsp__write_mesh_src(path, &out, err, n);
    st.vertices = out.nverts;
    st.triangles = out.ntris;
    if (d.progress && r == DSP_OK) d.progress(d.user, 1.0);
done:
    for (int k = 0; k < ZROWS; k++) free(g.z[k]);
    free(g.nrm); free(zall); free(xyz); free(idx); free(simple); free(remap); free(old_id); free(ring);
    if (stats) *stats = st;
    return r;
}

dsp_result dsp_mesh_simplify(dsp_mesh *m, uint32_t max_triangles, float max_error, double *error, char *err, size_t n)
{
    uint32_t *dst = malloc(sizeof(uint32_t) * 3 * (m->ntris ? m->ntris : 1));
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
    uint32_t *remap = malloc(sizeof(uint32_t) * (m->nverts ? m->nverts : 1)), used = 0;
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
