/* test_terrain.c - lean bakes of height maps (bake --max-error, --max-triangles,
 * --tile), checked from the written files alone, read back by assimp: every
 * vertex on a grid point at the map's own height, every grid point covered
 * by exactly one face (integer areas add up to the rectangle), the vertical
 * error at every grid point within the bound, normals equal to the
 * area-weighted face normals recomputed here, and far fewer triangles than
 * greedy insertion alone (hmm) needs. Tiles baked apart join into one
 * surface whose only open edges are the outer border. None of this calls
 * the code that decided the triangulation. Needs ../shared/data. */
#include <assimp/cimport.h>
#include <assimp/postprocess.h>
#include <assimp/scene.h>
#include <gdal/cpl_conv.h>
#include <gdal/gdal.h>
#include <gdal/ogr_srs_api.h>
#include <math.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include "check.h"
#include "scenes.h"

#define GEBCO DSP_SHARED_DATA "/height-earth-gebco-16bit.png"

static char tmpdir[] = "/tmp/dsp-terrain-XXXXXX";

static const char *tmp(const char *name)
{
    static char buf[4][512];
    static int k;
    k = (k + 1) % 4;
    snprintf(buf[k], sizeof buf[k], "%s/%s", tmpdir, name);
    return buf[k];
}

static dsp_image square_logo;   /* aspect 1: y in [-1, 1] */
static void plane_pixel(int x, int y, int w, int h, float *p);

typedef struct lean {          /* a read-back mesh in grid coordinates */
    unsigned nv, nf;
    int *gi, *gj;              /* grid point of each vertex */
    double *z;                 /* position z / strength + midlevel: the height */
    float *pos, *nrm, *uv;
    unsigned *idx;
} lean;

/* aspect 0: positions in pixels (--xy pixels), x = i, y = ny - 1 - j, on
 * the grid exactly (else the vertex is off the grid); crs_t (not NULL): a
 * DEM's coordinates, pixel centres of that geotransform (a .glb's node
 * translation applied) */
static const double *crs_t;
static int read_lean(const char *path, int nx, int ny, double aspect, double strength, lean *m)
{
    memset(m, 0, sizeof *m);
    const struct aiScene *s = aiImportFile(path, crs_t ? aiProcess_PreTransformVertices : 0);
    if (!s || s->mNumMeshes != 1) { if (s) aiReleaseImport(s); return 0; }
    const struct aiMesh *a = s->mMeshes[0];
    m->nv = a->mNumVertices;
    m->nf = a->mNumFaces;
    m->gi = malloc(sizeof(int) * m->nv); m->gj = malloc(sizeof(int) * m->nv);
    m->z = malloc(sizeof(double) * m->nv);
    m->pos = malloc(sizeof(float) * 3 * m->nv); m->nrm = calloc(3 * (size_t)m->nv, sizeof(float));
    m->uv = calloc(2 * (size_t)m->nv, sizeof(float));
    m->idx = malloc(sizeof(unsigned) * 3 * m->nf);
    for (unsigned v = 0; v < m->nv; v++) {
        const struct aiVector3D *p = &a->mVertices[v];
        if (crs_t) {
            double fi = (p->x - (crs_t[0] + 0.5 * crs_t[1])) / crs_t[1], fj = (p->y - (crs_t[3] + 0.5 * crs_t[5])) / crs_t[5];
            m->gi[v] = fabs(fi - lround(fi)) < 1e-3 ? (int)lround(fi) : -1;
            m->gj[v] = fabs(fj - lround(fj)) < 1e-3 ? (int)lround(fj) : -1;
        } else if (aspect == 0) {
            m->gi[v] = p->x == floor(p->x) ? (int)p->x : -1;
            m->gj[v] = p->y == floor(p->y) ? ny - 1 - (int)p->y : -1;
        } else {
            m->gi[v] = (int)lround((p->x + 1.0) / 2.0 * (nx - 1));
            m->gj[v] = (int)lround((aspect - p->y) / (2.0 * aspect) * (ny - 1));
        }
        m->z[v] = p->z / strength;
        memcpy(m->pos + 3 * v, p, sizeof(float) * 3);
        if (a->mNormals) memcpy(m->nrm + 3 * v, &a->mNormals[v], sizeof(float) * 3);
        if (a->mTextureCoords[0]) {   /* as written: no aiProcess_FlipUVs here */
            m->uv[2 * v] = a->mTextureCoords[0][v].x;
            m->uv[2 * v + 1] = a->mTextureCoords[0][v].y;
        }
    }
    for (unsigned f = 0; f < m->nf; f++)
        for (int c = 0; c < 3; c++) m->idx[3 * f + c] = a->mFaces[f].mIndices[c];
    aiReleaseImport(s);
    return 1;
}

static void free_lean(lean *m)
{
    free(m->gi); free(m->gj); free(m->z); free(m->pos); free(m->nrm); free(m->uv); free(m->idx);
}

typedef struct verdict { double error; long uncovered, twice, off_grid, clockwise; long long area2; } verdict;

/* Walks every face over the grid points in its box with integer edge tests
 * (closed faces), interpolating the vertex heights in double. Grid region:
 * points i0..i0+w-1, j0..j0+h-1 of the map heights hm (width W). */
static verdict judge(const lean *m, const float *hm, int W, int i0, int j0, int w, int h)
{
    verdict r = {0};
    uint8_t *cover = calloc((size_t)w * h, 1);
    for (unsigned v = 0; v < m->nv; v++) {
        int i = m->gi[v], j = m->gj[v];
        if (i < i0 || j < j0 || i >= i0 + w || j >= j0 + h ||
            fabs(m->z[v] - hm[(size_t)j * W + i]) > 1e-6 * fmax(1.0, fabs(hm[(size_t)j * W + i])))   /* float32 z */
            r.off_grid++;
    }
    for (unsigned f = 0; f < m->nf; f++) {
        const unsigned *t = m->idx + 3 * f;
        long long x[3], y[3];
        double z[3];
        for (int c = 0; c < 3; c++) { x[c] = m->gi[t[c]]; y[c] = m->gj[t[c]]; z[c] = m->z[t[c]]; }
        /* counter-clockwise seen from +z is clockwise in (i right, j down) */
        long long d = (x[1] - x[0]) * (y[2] - y[0]) - (y[1] - y[0]) * (x[2] - x[0]);
        if (d >= 0) { r.clockwise++; continue; }
        r.area2 -= d;
        long long lx = x[0], hx = x[0], ly = y[0], hy = y[0];
        for (int c = 1; c < 3; c++) {
            lx = x[c] < lx ? x[c] : lx; hx = x[c] > hx ? x[c] : hx;
            ly = y[c] < ly ? y[c] : ly; hy = y[c] > hy ? y[c] : hy;
        }
        for (long long j = ly; j <= hy; j++)
            for (long long i = lx; i <= hx; i++) {
                long long w0 = (x[2] - x[1]) * (j - y[1]) - (y[2] - y[1]) * (i - x[1]);
                long long w1 = (x[0] - x[2]) * (j - y[2]) - (y[0] - y[2]) * (i - x[2]);
                long long w2 = (x[1] - x[0]) * (j - y[0]) - (y[1] - y[0]) * (i - x[0]);
                if (w0 > 0 || w1 > 0 || w2 > 0) continue;
                double e = fabs(((double)w0 * z[0] + (double)w1 * z[1] + (double)w2 * z[2]) / (double)d -
                                hm[(size_t)j * W + i]);
                if (e > r.error) r.error = e;
                if (i >= i0 && j >= j0 && i < i0 + w && j < j0 + h) cover[(j - j0) * w + (i - i0)] = 1;
            }
    }
    for (long k = 0; k < (long)w * h; k++) r.uncovered += !cover[k];
    free(cover);
    return r;
}

/* Normals against the area-weighted sums of the faces, recomputed here. */
static long bad_normals(const lean *m)
{
    double *acc = calloc(3 * (size_t)m->nv, sizeof(double));
    for (unsigned f = 0; f < m->nf; f++) {
        const float *a = m->pos + 3 * m->idx[3 * f], *b = m->pos + 3 * m->idx[3 * f + 1], *c = m->pos + 3 * m->idx[3 * f + 2];
        double e1[3] = {b[0] - a[0], b[1] - a[1], b[2] - a[2]}, e2[3] = {c[0] - a[0], c[1] - a[1], c[2] - a[2]};
        double n[3] = {e1[1] * e2[2] - e1[2] * e2[1], e1[2] * e2[0] - e1[0] * e2[2], e1[0] * e2[1] - e1[1] * e2[0]};
        for (int k = 0; k < 3; k++)
            for (int q = 0; q < 3; q++) acc[3 * m->idx[3 * f + k] + q] += n[q];
    }
    long bad = 0;
    for (unsigned v = 0; v < m->nv; v++) {
        double *n = acc + 3 * v, l = sqrt(n[0] * n[0] + n[1] * n[1] + n[2] * n[2]);
        for (int q = 0; q < 3; q++) bad += fabs(n[q] / l - m->nrm[3 * v + q]) > 1e-4;
    }
    free(acc);
    return bad;
}

static float *luma(const dsp_image *img)
{
    float *h = malloc(sizeof(float) * (size_t)img->width * img->height);
    for (size_t k = 0; k < (size_t)img->width * img->height; k++) {
        const float *p = img->rgba + 4 * k;
        h[k] = (float)(0.2126 * p[0] + 0.7152 * p[1] + 0.0722 * p[2]);
    }
    return h;
}

/* hmm (Garland-Heckbert greedy insertion) on this map, from the issue's
 * measurements: triangles at E 0.01 and 0.003, error at 50,000 triangles. */
#define HMM_TRIS_0_01 73087
#define HMM_TRIS_0_003 341738
#define HMM_ERR_50K 0.0157
/* ours, as measured (2026-12-22): a change of more than 1% either way
 * fails, so a better triangulator updates these and a worse one is seen.
 * The error at a budget moves with the last bit of the heights (a grey
 * pixel's luma made exactly its grey moved it from 0.0112 to 0.0130, and
 * budgets of 49,990 and 50,010 give 0.0125 and 0.0124 on either): a
 * change of the heights re-measures it. */
#define OURS_TRIS_0_01 37636
#define OURS_TRIS_0_003 195942
#define OURS_ERR_50K 0.0129663
#define OURS_TILES_TRIS 37483
#define OURS_DELAUNAY_TRIS_0_01 58533


static void test_bounds(const dsp_image *img, const float *hm)
{
    const struct { float e; uint32_t n; long most, pinned; } cases[] = {
        {0.01f, 0, HMM_TRIS_0_01 * 6 / 10, OURS_TRIS_0_01}, {0.003f, 0, HMM_TRIS_0_003 * 7 / 10, OURS_TRIS_0_003},
        {0, 50000, 50000, 0}};
    const char *names[] = {"e.ply", "e.glb", "n.obj"};
    dsp_scene s = {.height_map = img, .logo = &square_logo, .strength = 0.2f};
    for (int k = 0; k < 3; k++) {
        dsp_bake_desc b = {.max_error = cases[k].e, .max_triangles = cases[k].n};
        dsp_bake_stats st;
        char err[256];
        CHECK(dsp_bake_grid(&s, &b, tmp(names[k]), &st, err, sizeof err) == DSP_OK, "%s: %s", names[k], err);
        lean m;
        if (!read_lean(tmp(names[k]), img->width, img->height, 1.0, 0.2, &m)) {
            CHECK(0, "%s: assimp cannot read it", names[k]);
            continue;
        }
        verdict r = judge(&m, hm, img->width, 0, 0, img->width, img->height);
        double bound = cases[k].e > 0 ? cases[k].e : HMM_ERR_50K;
        CHECK(r.error <= bound, "%s: error %.7g over the bound %g", names[k], r.error, bound);
        CHECK(fabs(r.error - st.max_error) < 1e-5, "%s: measured %.7g here, %.7g by the baker", names[k], r.error,
              st.max_error);
        CHECK(r.uncovered == 0 && r.clockwise == 0 && r.off_grid == 0, "%s: %ld uncovered, %ld clockwise, %ld off-grid",
              names[k], r.uncovered, r.clockwise, r.off_grid);
        CHECK(r.area2 == 2LL * (img->width - 1) * (img->height - 1), "%s: faces overlap (2 area %lld)", names[k], r.area2);
        CHECK((long)m.nf <= cases[k].most, "%s: %u triangles, want at most %ld", names[k], m.nf, cases[k].most);
        if (cases[k].pinned) CHECK(fabs((double)m.nf / cases[k].pinned - 1) <= 0.01, "%s: %u triangles, %+.2f%% from the pinned %ld",
                                   names[k], m.nf, 100.0 * ((double)m.nf / cases[k].pinned - 1), cases[k].pinned);
        else CHECK(fabs(r.error / OURS_ERR_50K - 1) <= 0.01, "%s: error %.7g, %+.2f%% from the pinned %g", names[k], r.error,
                   100.0 * (r.error / OURS_ERR_50K - 1), OURS_ERR_50K);
        if (!strstr(names[k], ".obj")) CHECK(bad_normals(&m) == 0, "%s: normals are not the faces' area-weighted sums", names[k]);
        printf("%s: %u triangles, error %.6g\n", names[k], m.nf, r.error);
        free_lean(&m);
    }
}

/* 2 x 2 tiles baked apart: their union is one surface, open only at the
 * outer border, and each is within the bound. */
static void test_tiles(const dsp_image *img, const float *hm, float bound, long pinned)
{
    dsp_scene s = {.height_map = img, .logo = &square_logo, .strength = 0.2f};
    lean t[4];
    unsigned nv = 0, nf = 0;
    for (int k = 0; k < 4; k++) {
        dsp_bake_desc b = {.max_error = bound, .tile_x = k % 2, .tile_y = k / 2, .tiles_x = 2, .tiles_y = 2};
        char name[32], err[256];
        snprintf(name, sizeof name, "tile%d.ply", k);
        CHECK(dsp_bake_grid(&s, &b, tmp(name), NULL, err, sizeof err) == DSP_OK, "%s: %s", name, err);
        CHECK(read_lean(tmp(name), img->width, img->height, 1.0, 0.2, &t[k]), "%s: unreadable", name);
        int W = img->width - 1, H = img->height - 1;
        int i0 = (k % 2) * W / 2, j0 = (k / 2) * H / 2;
        verdict r = judge(&t[k], hm, img->width, i0, j0, ((k % 2) + 1) * W / 2 - i0 + 1, ((k / 2) + 1) * H / 2 - j0 + 1);
        CHECK(r.error <= bound && r.uncovered == 0 && r.clockwise == 0 && r.off_grid == 0,
              "%s: error %g, %ld uncovered, %ld clockwise, %ld off-grid", name, r.error, r.uncovered, r.clockwise,
              r.off_grid);
        nv += t[k].nv;
        nf += t[k].nf;
    }
    /* weld by grid point, then count each undirected edge's faces */
    uint64_t *edges = malloc(sizeof *edges * 3 * nf), n = 0;
    for (int k = 0; k < 4; k++)
        for (unsigned f = 0; f < t[k].nf; f++)
            for (int c = 0; c < 3; c++) {
                unsigned a = t[k].idx[3 * f + c], b = t[k].idx[3 * f + (c + 1) % 3];
                uint64_t pa = (uint64_t)t[k].gj[a] * (uint64_t)img->width + (uint64_t)t[k].gi[a];
                uint64_t pb = (uint64_t)t[k].gj[b] * (uint64_t)img->width + (uint64_t)t[k].gi[b];
                edges[n++] = pa < pb ? pa << 32 | pb : pb << 32 | pa;
            }
    int cmp(const void *x, const void *y);
    qsort(edges, n, sizeof *edges, cmp);
    long open_inside = 0, over = 0;
    for (uint64_t i = 0; i < n;) {
        uint64_t j = i;
        while (j < n && edges[j] == edges[i]) j++;
        uint64_t pa = edges[i] >> 32, pb = edges[i] & 0xffffffffu;
        int ax = (int)(pa % (uint64_t)img->width), ay = (int)(pa / (uint64_t)img->width);
        int bx = (int)(pb % (uint64_t)img->width), by = (int)(pb / (uint64_t)img->width);
        int W = img->width - 1, H = img->height - 1;
        int outer = (ax == bx && (ax == 0 || ax == W)) || (ay == by && (ay == 0 || ay == H));
        if (j - i == 1 && !outer) open_inside++;
        if (j - i > 2) over++;
        i = j;
    }
    CHECK(open_inside == 0, "joined tiles: %ld open edges inside (cracks)", open_inside);
    CHECK(over == 0, "joined tiles: %ld edges with more than two faces", over);
    if (pinned) CHECK(fabs((double)nf / pinned - 1) <= 0.01, "tiles: %u triangles, pinned %ld", nf, pinned);
    printf("tiles: %u vertices, %u triangles in 4 tiles\n", nv, nf);
    /* a grid point in two or more tiles (their shared border) has the same
     * position, normal and uv in each, bit for bit */
    uint64_t *at = malloc(sizeof *at * nv);
    n = 0;
    for (int k = 0; k < 4; k++)
        for (unsigned v = 0; v < t[k].nv; v++)
            at[n++] = ((uint64_t)t[k].gj[v] * (uint64_t)img->width + (uint64_t)t[k].gi[v]) << 24 | (uint64_t)k << 20 | v;
    qsort(at, n, sizeof *at, cmp);
    long shared = 0, differ = 0;
    for (uint64_t i = 1; i < n; i++) {
        if (at[i] >> 24 != at[i - 1] >> 24) continue;
        const lean *a = &t[(at[i - 1] >> 20) & 15], *b = &t[(at[i] >> 20) & 15];
        unsigned va = (unsigned)(at[i - 1] & 0xfffff), vb = (unsigned)(at[i] & 0xfffff);
        shared++;
        differ += memcmp(a->pos + 3 * va, b->pos + 3 * vb, 12) || memcmp(a->nrm + 3 * va, b->nrm + 3 * vb, 12) ||
                  memcmp(a->uv + 2 * va, b->uv + 2 * vb, 8);
    }
    CHECK(shared > 20 && differ == 0, "tile borders: %ld of %ld shared vertices differ in position, normal or uv",
          differ, shared);
    free(at);
    free(edges);
    for (int k = 0; k < 4; k++) free_lean(&t[k]);
}

int cmp(const void *x, const void *y)
{
    uint64_t a = *(const uint64_t *)x, b = *(const uint64_t *)y;
    return (a > b) - (a < b);
}

/* A plane is two triangles at any bound; a budget of 2 is the corners. */
static void plane_pixel(int x, int y, int w, int h, float *p)
{
    (void)w; (void)h;
    p[0] = p[1] = p[2] = 0.2f + 0.003f * (float)x + 0.001f * (float)y;
    p[3] = 1;
}

static void test_plane(void)
{
    dsp_image img = make_image(97, 61, plane_pixel);
    dsp_scene s = {.height_map = &img};
    dsp_bake_desc b = {.max_error = 1e-4f};
    dsp_bake_stats st;
    CHECK(dsp_bake_grid(&s, &b, tmp("plane.ply"), &st, NULL, 0) == DSP_OK && st.triangles == 2 && st.vertices == 4,
          "plane: %llu triangles", (unsigned long long)st.triangles);
    dsp_image_free(&img);
}

/* Maps of awkward sizes (primes, SRTM's 1201, strips, a 10000-wide one):
 * white noise, where a vertex that blends two pixels is off by far more
 * than the tolerance. Every vertex must be at its pixel's height and the
 * bound hold against the map itself, in SPEC 3 coordinates and in pixels. */
static unsigned noise_seed;
static void noise_pixel(int x, int y, int w, int h, float *p)
{
    (void)x; (void)y; (void)w; (void)h;
    noise_seed = noise_seed * 1664525u + 1013904223u;
    p[0] = p[1] = p[2] = (float)(noise_seed >> 8) / 16777216.0f;
    p[3] = 1;
}

static void test_awkward(void)
{
    const struct { int w, h; float e; } maps[] = {
        {97, 61, 0.01f}, {1201, 23, 0.01f}, {10000, 40, 0.001f}, {777, 13, 0.03f}, {13, 913, 0.01f}, {3601, 7, 0.01f}};
    for (size_t k = 0; k < sizeof maps / sizeof *maps; k++) {
        noise_seed = (unsigned)k + 1;
        dsp_image img = make_image(maps[k].w, maps[k].h, noise_pixel);
        float *hm = luma(&img);
        dsp_scene s = {.height_map = &img, .logo = &square_logo, .strength = 0.5f};
        for (int pixels = 0; pixels < 2; pixels++) {
            dsp_bake_desc b = {.max_error = maps[k].e, .xy = pixels ? DSP_BAKE_XY_PIXELS : DSP_BAKE_XY_DEFAULT};
            const char *name = tmp(pixels ? "awk.stl" : "awk.ply");
            char err[256];
            dsp_bake_stats st;
            CHECK(dsp_bake_grid(&s, &b, name, &st, err, sizeof err) == DSP_OK, "%dx%d: %s", maps[k].w, maps[k].h, err);
            lean m;
            if (!read_lean(name, img.width, img.height, pixels ? 0 : 1.0, 0.5, &m)) {
                CHECK(0, "%dx%d: assimp cannot read it", maps[k].w, maps[k].h);
                continue;
            }
            verdict r = judge(&m, hm, img.width, 0, 0, img.width, img.height);
            CHECK(r.error <= maps[k].e && r.off_grid == 0 && r.uncovered == 0 && r.clockwise == 0,
                  "%dx%d %s, E %g: error %.7g, %ld vertices off their pixel's height, %ld uncovered, %ld clockwise",
                  maps[k].w, maps[k].h, pixels ? "pixels" : "spec", maps[k].e, r.error, r.off_grid, r.uncovered,
                  r.clockwise);
            free_lean(&m);
        }
        free(hm);
        dsp_image_free(&img);
    }
}

/* Interior edges whose far vertex lies strictly inside the circle of the
 * triangle on the other side (exact, integer grid coordinates): 0 for a
 * Delaunay triangulation. */
static long non_delaunay(const lean *m, int W)
{
    uint64_t n = 0;
    /* pairs of faces over an edge, by sorting (edge, face, corner opposite) */
    typedef struct { uint64_t edge; unsigned f; int opp; } he;
    he *h = malloc(sizeof *h * 3 * m->nf);
    for (unsigned f = 0; f < m->nf; f++)
        for (int c = 0; c < 3; c++) {
            unsigned a = m->idx[3 * f + c], b = m->idx[3 * f + (c + 1) % 3];
            uint64_t pa = (uint64_t)m->gj[a] * (uint64_t)W + (uint64_t)m->gi[a], pb = (uint64_t)m->gj[b] * (uint64_t)W + (uint64_t)m->gi[b];
            h[n++] = (he){pa < pb ? pa << 32 | pb : pb << 32 | pa, f, (c + 2) % 3};
        }
    int cmp_he(const void *x, const void *y);
    qsort(h, n, sizeof *h, cmp_he);
    long bad = 0;
    for (uint64_t i = 0; i + 1 < n; i++) {
        if (h[i].edge != h[i + 1].edge) continue;
        const unsigned *t = m->idx + 3 * h[i].f;
        unsigned d = m->idx[3 * h[i + 1].f + h[i + 1].opp];
        long long ax = m->gi[t[0]] - m->gi[d], ay = m->gj[t[0]] - m->gj[d];
        long long bx = m->gi[t[1]] - m->gi[d], by = m->gj[t[1]] - m->gj[d];
        long long cx = m->gi[t[2]] - m->gi[d], cy = m->gj[t[2]] - m->gj[d];
        __int128 det = (__int128)(ax * ax + ay * ay) * (bx * cy - cx * by) - (__int128)(bx * bx + by * by) * (ax * cy - cx * ay) +
                       (__int128)(cx * cx + cy * cy) * (ax * by - bx * ay);
        /* faces are clockwise in (i right, j down): inside is det < 0 there */
        bad += det < 0;
        i++;
    }
    free(h);
    return bad;
}

int cmp_he(const void *x, const void *y)
{
    uint64_t a = *(const uint64_t *)x, b = *(const uint64_t *)y;
    return (a > b) - (a < b);
}

/* The share of faces with an angle under 5 degrees, in the grid's plane. */
static double thin_faces(const lean *m)
{
    long thin = 0;
    for (unsigned f = 0; f < m->nf; f++) {
        double mn = 180;
        for (int c = 0; c < 3; c++) {
            const unsigned *t = m->idx + 3 * f;
            double ax = m->gi[t[(c + 1) % 3]] - m->gi[t[c]], ay = m->gj[t[(c + 1) % 3]] - m->gj[t[c]];
            double bx = m->gi[t[(c + 2) % 3]] - m->gi[t[c]], by = m->gj[t[(c + 2) % 3]] - m->gj[t[c]];
            double ang = fabs(atan2(ax * by - ay * bx, ax * bx + ay * by)) * 180 / 3.14159265358979323846;
            mn = ang < mn ? ang : mn;
        }
        thin += mn < 5;
    }
    return m->nf ? (double)thin / m->nf : 0;
}

/* --delaunay: the bound, a Delaunay triangulation (checked edge by edge),
 * fewer triangles than hmm, and the summary's share of thin ones. */
static void test_delaunay(const dsp_image *img, const float *hm)
{
    dsp_scene s = {.height_map = img, .logo = &square_logo, .strength = 0.2f};
    dsp_bake_desc b = {.max_error = 0.01f, .delaunay = true};
    dsp_bake_stats st;
    char err[256];
    CHECK(dsp_bake_grid(&s, &b, tmp("d.ply"), &st, err, sizeof err) == DSP_OK, "delaunay: %s", err);
    lean m;
    if (!read_lean(tmp("d.ply"), img->width, img->height, 1.0, 0.2, &m)) { CHECK(0, "d.ply: unreadable"); return; }
    verdict r = judge(&m, hm, img->width, 0, 0, img->width, img->height);
    long nd = non_delaunay(&m, img->width);
    double thin = thin_faces(&m);
    printf("d.ply: %u triangles, error %.6g, %ld non-Delaunay edges, %.2f%% thin\n", m.nf, r.error, nd, 100 * thin);
    CHECK(r.error <= 0.01 && r.uncovered == 0 && r.clockwise == 0 && r.off_grid == 0, "delaunay: error %g", r.error);
    CHECK(nd == 0, "delaunay: %ld edges fail the empty-circle test", nd);
    CHECK(m.nf <= HMM_TRIS_0_01 && fabs((double)m.nf / OURS_DELAUNAY_TRIS_0_01 - 1) <= 0.01,
          "delaunay: %u triangles (hmm %d, pinned %d)", m.nf, HMM_TRIS_0_01, OURS_DELAUNAY_TRIS_0_01);
    CHECK(fabs(thin - st.thin_share) < 1e-9 && thin < 0.01, "thin share: %.4f here, %.4f by the baker", thin, st.thin_share);
    /* without --delaunay the decimated mesh is not Delaunay (the check can fail) */
    b.delaunay = false;
    CHECK(dsp_bake_grid(&s, &b, tmp("nd.ply"), &st, err, sizeof err) == DSP_OK, "%s", err);
    lean m2;
    if (read_lean(tmp("nd.ply"), img->width, img->height, 1.0, 0.2, &m2)) {
        CHECK(non_delaunay(&m2, img->width) > 0 && fabs(thin_faces(&m2) - st.thin_share) < 1e-9,
              "the decimated mesh: %ld non-Delaunay edges, thin %.4f / %.4f", non_delaunay(&m2, img->width),
              thin_faces(&m2), st.thin_share);
        free_lean(&m2);
    }
    free_lean(&m);
}

/* ---- DEMs (GDAL) ------------------------------------------------------------
 * Rasters written here through GDAL's own API, read by dsp_dem_load: sample
 * types, the georeference, nodata and NaN filled from the nearest valid
 * pixel, the refusals; then a bake in the DEM's coordinates within 2 m,
 * judged against the heights in metres. */
static int write_dem(const char *path, int w, int h, GDALDataType type, const double *vals, const double *t,
                     int epsg, int has_nodata, double nodata)
{
    GDALAllRegister();
    GDALDatasetH ds = GDALCreate(GDALGetDriverByName("GTiff"), path, w, h, 1, type, NULL);
    if (!ds) return 0;
    if (t) GDALSetGeoTransform(ds, (double *)t);
    if (epsg) {
        OGRSpatialReferenceH srs = OSRNewSpatialReference(NULL);
        char *wkt = NULL;
        if (OSRImportFromEPSG(srs, epsg) == OGRERR_NONE && OSRExportToWkt(srs, &wkt) == OGRERR_NONE)
            GDALSetProjection(ds, wkt);
        CPLFree(wkt);
        OSRDestroySpatialReference(srs);
    }
    GDALRasterBandH b = GDALGetRasterBand(ds, 1);
    if (has_nodata) GDALSetRasterNoDataValue(b, nodata);
    int ok = GDALRasterIO(b, GF_Write, 0, 0, w, h, (void *)vals, w, h, GDT_Float64, 0, 0) == CE_None;
    GDALClose(ds);
    return ok;
}

/* Whether files a and b hold the same bytes. */
static int same_file(const char *a, const char *b)
{
    FILE *f = fopen(a, "rb"), *g = fopen(b, "rb");
    int same = f && g, x = 0, y = 0;
    while (same && (x = getc(f)) == (y = getc(g)) && x != EOF) {}
    same = same && x == y;
    if (f) fclose(f);
    if (g) fclose(g);
    return same;
}

/* Pixel k's height: RGBA's R, or the one value of a height map, floats or
 * 16-bit samples (displace.h's formula). */
static float px(const dsp_image *img, size_t k)
{
    if (img->samples16) return ((float)img->samples16[k] - img->sample_lo) * img->sample_k;
    return img->rgba[k * (img->channels == 1 ? 1 : 4)];
}

/* Every filled pixel holds the height of a valid pixel at the least
 * 4-neighbour distance; valid pixels are as written. */
static long bad_fill(const dsp_image *img, const double *src, const uint8_t *valid)
{
    long bad = 0;
    int w = img->width, h = img->height;
    for (int y = 0; y < h; y++)
        for (int x = 0; x < w; x++) {
            float got = px(img, (size_t)y * w + x);
            if (valid[y * w + x]) { bad += got != (float)src[y * w + x]; continue; }
            int best = 1 << 30, match = 0;
            for (int v = 0; v < h; v++)
                for (int u = 0; u < w; u++) {
                    if (!valid[v * w + u]) continue;
                    int d = abs(u - x) + abs(v - y);
                    if (d < best) { best = d; match = 0; }
                    if (d == best && (float)src[v * w + u] == got) match = 1;
                }
            bad += !match;
        }
    return bad;
}

static void test_dem(void)
{
    enum { W = 97, H = 61 };
    static double src[W * H];
    static uint8_t valid[W * H];
    const double utm[6] = {500000, 30, 0, 5000000, 0, -30};
    long holes = 0;
    for (int y = 0; y < H; y++)
        for (int x = 0; x < W; x++) {
            double v = floor(500 + 300 * sin(x / 9.0) * cos(y / 7.0) + 40 * sin(x * y / 50.0));
            int hole = (x > 40 && x < 46 && y > 20 && y < 24) || (x == 0 && y == 0);
            src[y * W + x] = hole ? -32768 : v;
            valid[y * W + x] = !hole;
            holes += hole;
        }
    const char *tif = tmp("dem.tif");
    CHECK(write_dem(tif, W, H, GDT_Int16, src, utm, 32632, 1, -32768), "cannot write an Int16 GeoTIFF with GDAL");
    dsp_image img;
    dsp_georef geo;
    char err[512];
    dsp_result r = dsp_dem_load(tif, &img, &geo, err, sizeof err);
    CHECK(r == DSP_OK, "Int16 GeoTIFF: %s", err);
    if (r != DSP_OK) return;
    CHECK(img.width == W && img.height == H && geo.valid && !memcmp(geo.transform, utm, sizeof utm) && geo.crs_wkt &&
              strstr(geo.crs_wkt, "UTM zone 32N") && geo.nodata_filled == holes,
          "Int16 GeoTIFF: %dx%d, georef %d, CRS %s, %ld filled of %ld", img.width, img.height, geo.valid,
          geo.crs_wkt ? "named" : "none", geo.nodata_filled, holes);
    CHECK(bad_fill(&img, src, valid) == 0, "nodata: %ld pixels not the nearest valid height", bad_fill(&img, src, valid));
    /* the bake as `displace bake --max-error 2m` makes it: z = metres */
    float *hm = malloc(sizeof(float) * W * H), lo = INFINITY, hi = -INFINITY;
    for (int k = 0; k < W * H; k++) {
        hm[k] = px(&img, (size_t)k);
        lo = fminf(lo, hm[k]);
        hi = fmaxf(hi, hm[k]);
    }
    dsp_image_normalize(&img, NULL);
    dsp_scene s = {.height_map = &img, .strength = hi - lo, .midlevel = -lo / (hi - lo)};
    const char *names[] = {"dem.obj", "dem.ply", "dem.glb"};
    crs_t = utm;
    for (int k = 0; k < 3; k++) {
        dsp_bake_desc b = {.max_error = 2.0f / (hi - lo), .xy = DSP_BAKE_XY_CRS, .georef = &geo};
        dsp_bake_stats st;
        CHECK(dsp_bake_grid(&s, &b, tmp(names[k]), &st, err, sizeof err) == DSP_OK, "%s: %s", names[k], err);
        lean m;
        if (!read_lean(tmp(names[k]), W, H, 1.0, 1.0, &m)) {
            CHECK(0, "%s: assimp cannot read it", names[k]);
            continue;
        }
        verdict v = judge(&m, hm, W, 0, 0, W, H);
        CHECK(v.error <= 2.0 + 1e-3 && v.off_grid == 0 && v.uncovered == 0 && v.clockwise == 0 && m.nf < 2 * (W - 1) * (H - 1),
              "%s: %u triangles, error %.4f m, %ld off their pixel centre or height, %ld uncovered, %ld clockwise",
              names[k], m.nf, v.error, v.off_grid, v.uncovered, v.clockwise);
        free_lean(&m);
    }
    crs_t = NULL;
    FILE *prj = fopen(tmp("dem.prj"), "r");
    char line[256] = "";
    CHECK(prj && fgets(line, sizeof line, prj) && strstr(line, "UTM zone 32N"), "no dem.prj beside the mesh: %s", line);
    if (prj) fclose(prj);
    free(hm);
    dsp_image_free(&img);
    dsp_georef_free(&geo);

    /* sample types; NaN samples (no nodata) filled like nodata */
    const GDALDataType types[] = {GDT_UInt16, GDT_Int32, GDT_Float32, GDT_Float64};
    for (int k = 0; k < 4; k++) {
        for (int i = 0; i < W * H; i++) { src[i] = 100 + (i % 17) * 3 + (i / W); valid[i] = 1; }
        if (types[k] == GDT_Float32) { src[5] = NAN; src[W + 5] = NAN; valid[5] = valid[W + 5] = 0; }
        const char *name = tmp("type.tif");
        CHECK(write_dem(name, W, H, types[k], src, utm, 32632, 0, 0), "write type %d", (int)types[k]);
        r = dsp_dem_load(name, &img, &geo, err, sizeof err);
        CHECK(r == DSP_OK && bad_fill(&img, src, valid) == 0 && geo.nodata_filled == (types[k] == GDT_Float32 ? 2 : 0),
              "sample type %s: %s", GDALGetDataTypeName(types[k]), r == DSP_OK ? "wrong heights" : err);
        CHECK(r != DSP_OK || (types[k] == GDT_UInt16) == (img.samples16 && !img.rgba),
              "sample type %s: held as %s", GDALGetDataTypeName(types[k]), img.samples16 ? "16-bit samples" : "floats");
        dsp_image_free(&img);
        dsp_georef_free(&geo);
    }
    /* A signed 16-bit DEM without nodata is held in its samples, half the
     * floats' memory, and bakes to the bytes of the same heights as floats */
    for (int i = 0; i < W * H; i++) src[i] = floor(-700 + 1500 * sin(i % W / 11.0) * cos(i / W / 8.0) + (i * 7919 % 13));
    const GDALDataType pair[2] = {GDT_Int16, GDT_Float32};
    long sizes[2] = {0, 0};
    for (int k = 0; k < 2; k++) {
        const char *name = tmp(k ? "f32.tif" : "i16.tif");
        CHECK(write_dem(name, W, H, pair[k], src, utm, 32632, 0, 0), "write %s", name);
        r = dsp_dem_load(name, &img, &geo, err, sizeof err);
        CHECK(r == DSP_OK && (k == 0) == (img.samples16 && !img.rgba) && bad_fill(&img, src, valid) == 0,
              "%s: %s, held as %s", name, r == DSP_OK ? "loaded" : err, img.samples16 ? "16-bit samples" : "floats");
        if (r != DSP_OK) continue;
        dsp_image_normalize(&img, NULL);
        dsp_scene s16 = {.height_map = &img, .strength = 0.25f};
        dsp_bake_desc b = {.max_error = 0.003f};
        CHECK(dsp_bake_grid(&s16, &b, tmp(k ? "f32.ply" : "i16.ply"), NULL, err, sizeof err) == DSP_OK, "%s: %s", name, err);
        FILE *f = fopen(tmp(k ? "f32.ply" : "i16.ply"), "rb");
        if (f && !fseek(f, 0, SEEK_END)) sizes[k] = ftell(f);
        if (f) fclose(f);
        dsp_image_free(&img);
        dsp_georef_free(&geo);
    }
    CHECK(sizes[0] > 0 && sizes[0] == sizes[1] && same_file(tmp("i16.ply"), tmp("f32.ply")),
          "Int16 in its samples and Float32 bake different meshes (%ld and %ld bytes)", sizes[0], sizes[1]);
    /* refused: degrees, feet, a rotation, no valid sample; each says why */
    const struct { int epsg; double t[6]; int allnodata; const char *why; } bad[] = {
        {4326, {6, 0.001, 0, 46, 0, -0.001}, 0, "gdalwarp"}, {2227, {6e6, 100, 0, 2e6, 0, -100}, 0, "metres"},
        {32632, {500000, 30, 0.5, 5000000, 0, -30}, 0, "rotated"}, {32632, {500000, 30, 0, 5000000, 0, -30}, 1, "nodata"}};
    for (int k = 0; k < 4; k++) {
        for (int i = 0; i < W * H; i++) src[i] = bad[k].allnodata ? -1 : 100 + i % 7;
        const char *name = tmp("bad.tif");
        CHECK(write_dem(name, W, H, GDT_Int16, src, bad[k].t, bad[k].epsg, bad[k].allnodata, -1), "write bad %d", k);
        err[0] = 0;
        r = dsp_dem_load(name, &img, &geo, err, sizeof err);
        CHECK(r != DSP_OK && strstr(err, bad[k].why) && !img.rgba && !geo.crs_wkt, "bad DEM %d accepted or unexplained: %s",
              k, err);
    }
    /* SRTM .hgt (1201 x 1201, big-endian Int16, geographic): an image for
     * render, refused as a DEM for the bake (degrees) */
    const char *hgt = tmp("N45E006.hgt");
    FILE *f = fopen(hgt, "wb");
    for (int i = 0; f && i < 1201 * 1201; i++) {
        int v = 200 + (i % 1201) / 10 + (i / 1201) / 5;
        fputc(v >> 8, f);
        fputc(v & 255, f);
    }
    if (f) fclose(f);
    r = dsp_image_load(hgt, &img, err, sizeof err);
    CHECK(r == DSP_OK && img.width == 1201 && img.height == 1201 && img.rgba[4 * (1201 * 600 + 700)] == 200 + 70 + 120,
          "SRTM .hgt as an image: %s", r == DSP_OK ? "wrong heights" : err);
    dsp_image_free(&img);
    CHECK(dsp_dem_load(hgt, &img, &geo, err, sizeof err) == DSP_ERR_UNSUPPORTED && strstr(err, "gdalwarp"),
          "SRTM .hgt as a DEM: %s", err);
}

int main(void)
{
    if (!mkdtemp(tmpdir)) return 1;
    dsp_image img;
    char err[256];
    if (dsp_image_load(GEBCO, &img, err, sizeof err) != DSP_OK) {
        fprintf(stderr, "test_terrain: %s: %s (../shared/data is required)\n", GEBCO, err);
        return 1;
    }
    float *hm = luma(&img);
    square_logo = make_image(4, 4, plane_pixel);
    test_plane();
    test_awkward();
    test_dem();
    test_bounds(&img, hm);
    test_delaunay(&img, hm);
    test_tiles(&img, hm, 0.01f, OURS_TILES_TRIS);
    /* white noise: the borders' own simplification (locked) and what the
     * interior's refinement would put there differ */
    noise_seed = 99;
    dsp_image noisy = make_image(97, 61, noise_pixel);
    float *nh = luma(&noisy);
    test_tiles(&noisy, nh, 0.3f, 0);
    free(nh);
    dsp_image_free(&noisy);
    free(hm);
    dsp_image_free(&img);
    dsp_image_free(&square_logo);
    char cmd[600];
    snprintf(cmd, sizeof cmd, "rm -rf %s", tmpdir);
    if (system(cmd) != 0) return 1;
    return check_report("test_terrain");
}
