/* test_raster.c - rasterizer rules through the real vertex stage, binning
 * and triangle setup (its lanes and scalar), with a +1 counter variant of
 * the tile loop: full
 * screen covered exactly once, fans with vertices on pixel centres, the flat
 * 256x256 grid seen at an angle, and near/far clipping of a ground plane. */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "check.h"
#include "core/lanes.h"
#include "core/simd.h"
#include "raster/setup.h"

/* +1 on every covered lane of a block of n lanes (raster_loop.h's layout:
 * the first half at p, the second at p + h). */
static void count_lanes(uint8_t *count, const int32_t *in, int n, int p, int h)
{
    for (int l = 0; l < n; l++)
        if (in[l]) count[l < n / 2 ? p + l : p + h + l - n / 2]++;
}
static void count_block(uint8_t *count, const dsp__setup *S, int lane, v8i in, int p, int h, v8f x, v8f y)
{
    (void)S; (void)lane; (void)x; (void)y;
    count_lanes(count, (const int32_t *)&in, 8, p, h);
}
/* The same for the 8 x 2 blocks of sixteen lanes. */
static void count_block16(uint8_t *count, const dsp__setup *S, int lane, v16i in, int p, int h, v16f x, v16f y)
{
    (void)S; (void)lane; (void)x; (void)y;
    count_lanes(count, (const int32_t *)&in, 16, p, h);
}

static void no_group_state(uint8_t *count, const float *const uv[][3], const dsp__binjob *job, const uint32_t *items,
                           int n)
{
    (void)count; (void)uv; (void)job; (void)items; (void)n;
}

#define DSP__RASTER_NAME raster_count
#define DSP__RASTER_CTX uint8_t *
#define DSP__RASTER_GROUP no_group_state
#define DSP__RASTER_FRAGMENT count_block
#include "raster/raster_loop.h"
/* and with the 8 x 2 blocks of the AVX-512 build (here in this build's
 * registers): every count below is checked to be the same from both */
#define DSP__RASTER_NAME raster_count16
#define DSP__RASTER_CTX uint8_t *
#define DSP__RASTER_GROUP no_group_state
#define DSP__RASTER_FRAGMENT count_block
#define DSP__RASTER_FRAGMENT16 count_block16
#include "raster/raster_loop.h"

enum { W = 160, H = 120 };

static dsp__frame make_frame(int w, int h, mat4 view_proj)
{
    dsp__frame f;
    memset(&f, 0, sizeof f);
    f.width = w; f.height = h;
    f.tiles_x = (w + DSP__TILE - 1) / DSP__TILE;
    f.tiles_y = (h + DSP__TILE - 1) / DSP__TILE;
    f.view_proj = view_proj;
    f.model = dsp__model_rotation(0, 0, 0);
    f.guard_x = 2.0f * DSP__GUARD_PX / (float)w - 1.0f;
    f.guard_y = 2.0f * DSP__GUARD_PX / (float)h - 1.0f;
    f.fresnel_scale = 1; f.fresnel_power = 2;
    return f;
}

/* Runs vertex stage, binning over `njobs` jobs and the counting raster. */
static void coverage(dsp__surface *g, const dsp__frame *fin, int njobs, uint8_t *count)
{
    dsp__frame frame = *fin, *f = &frame;
    uint8_t *classes = malloc(g->ntris);
    memset(classes, DSP__MASK_OPAQUE, g->ntris);
    frame.tri_class = classes;
    dsp__verts v;
    memset(&v, 0, sizeof v);
    dsp__verts_reserve(&v, g->nverts);
    v.uv = g->uv;
    dsp__kernels_select()->vertex_stage(&v, g, f, 0, g->nverts);
    dsp__binjob *jobs = calloc((size_t)njobs, sizeof *jobs);
    int ntiles = f->tiles_x * f->tiles_y;
    for (int j = 0; j < njobs; j++) {
        dsp__binjob_reserve(&jobs[j], ntiles);
        jobs[j].tri_begin = g->ntris * (uint32_t)j / (uint32_t)njobs;
        jobs[j].tri_end = g->ntris * (uint32_t)(j + 1) / (uint32_t)njobs;
        dsp__bin_triangles(&jobs[j], &v, g->idx, f);
    }
    memset(count, 0, (size_t)f->width * f->height);
    uint8_t tile[DSP__VIS_STRIDE], tile16[DSP__VIS_STRIDE];   /* with the padding the blocks may touch */
    int differ = 0;
    for (int t = 0; t < ntiles; t++) {
        int tx0 = (t % f->tiles_x) * DSP__TILE, ty0 = (t / f->tiles_x) * DSP__TILE;
        int tx1 = tx0 + DSP__TILE - 1 < f->width - 1 ? tx0 + DSP__TILE - 1 : f->width - 1;
        int ty1 = ty0 + DSP__TILE - 1 < f->height - 1 ? ty0 + DSP__TILE - 1 : f->height - 1;
        memset(tile, 0, sizeof tile);
        raster_count(f, &v, g->idx, jobs, njobs, t, tile);
        memset(tile16, 0, sizeof tile16);
        raster_count16(f, &v, g->idx, jobs, njobs, t, tile16);
        differ += memcmp(tile, tile16, DSP__TILE * DSP__TILE) != 0;
        for (int py = ty0; py <= ty1; py++)
            for (int px = tx0; px <= tx1; px++)
                count[py * f->width + px] = tile[(py - ty0) * DSP__TILE + px - tx0];
    }
    CHECK(differ == 0, "8 x 2 blocks cover other pixels than 8 x 1 ones in %d tiles", differ);
    for (int j = 0; j < njobs; j++) dsp__binjob_free(&jobs[j]);
    free(jobs);
    free(classes);
    dsp__verts_free(&v);
}

/* A mesh in a dsp__surface, positions given directly (the vertex stage only
 * reads positions, normals and uv). */
static void mesh(dsp__surface *g, int nverts, const float (*p)[3], int ntris, const uint32_t *tris)
{
    memset(g, 0, sizeof *g);
    g->nverts = nverts;
    g->ntris = (uint32_t)ntris;
    for (int k = 0; k < 3; k++) {
        g->pos[k] = malloc(sizeof(float) * nverts);
        g->nrm[k] = calloc((size_t)nverts, sizeof(float));
    }
    g->uv = calloc((size_t)nverts * 2, sizeof(float));
    for (int i = 0; i < nverts; i++) {
        for (int k = 0; k < 3; k++) g->pos[k][i] = p[i][k];
        g->nrm[2][i] = 1;
    }
    g->idx = malloc(sizeof(uint32_t) * 3 * ntris);
    memcpy(g->idx, tris, sizeof(uint32_t) * 3 * ntris);
}

static mat4 identity(void) { mat4 m = {{{1, 0, 0, 0}, {0, 1, 0, 0}, {0, 0, 1, 0}, {0, 0, 0, 1}}}; return m; }

static void test_full_screen(void)
{
    /* With an identity view-projection, positions are NDC. Two splits of the
     * screen into two triangles, both windings. */
    const float p[4][3] = {{-1, -1, 0}, {1, -1, 0}, {-1, 1, 0}, {1, 1, 0}};
    const uint32_t a[6] = {0, 1, 2, 2, 1, 3}, b[6] = {0, 3, 1, 0, 2, 3};
    const uint32_t *splits[2] = {a, b};
    uint8_t *count = malloc(W * H);
    for (int s = 0; s < 2; s++) {
        dsp__surface g;
        mesh(&g, 4, p, 2, splits[s]);
        dsp__frame f = make_frame(W, H, identity());
        coverage(&g, &f, 1 + s, count);
        int bad = 0;
        for (int i = 0; i < W * H; i++) bad += count[i] != 1;
        CHECK(bad == 0, "split %d: %d pixels not covered exactly once", s, bad);
        dsp__surface_free(&g);
    }
    free(count);
}

/* A fan whose vertices sit exactly on pixel centres and edges: every shared
 * edge passes through pixel centres, where only the fill rule decides. */
static void test_fan(void)
{
    enum { N = 13 };
    float p[N + 1][3];
    uint32_t tris[N * 3];
    double cxw = 80.5, cyw = 60.5;              /* window coordinates */
    p[0][0] = (float)(cxw / W * 2 - 1); p[0][1] = (float)(1 - cyw / H * 2); p[0][2] = 0;
    for (int i = 0; i < N; i++) {
        double ang = 2 * 3.14159265358979 * i / N + (i % 3) * 0.1;
        double r = 30 + 15 * (i % 2);
        double xw = floor(cxw + r * cos(ang)) + 0.5, yw = floor(cyw + r * sin(ang)) + (i % 4 ? 0.5 : 0);
        p[i + 1][0] = (float)(xw / W * 2 - 1); p[i + 1][1] = (float)(1 - yw / H * 2); p[i + 1][2] = 0;
        tris[i * 3] = 0; tris[i * 3 + 1] = (uint32_t)(i + 1); tris[i * 3 + 2] = (uint32_t)((i + 1) % N + 1);
        if (i % 2) { uint32_t t = tris[i * 3 + 1]; tris[i * 3 + 1] = tris[i * 3 + 2]; tris[i * 3 + 2] = t; }
    }
    dsp__surface g;
    mesh(&g, N + 1, (const float (*)[3])p, N, tris);
    dsp__frame f = make_frame(W, H, identity());
    uint8_t *count = malloc(W * H);
    coverage(&g, &f, 3, count);
    int twice = 0, holes = 0;
    /* Inside the fan: the centre's neighbourhood of radius 28 is always in. */
    for (int y = 0; y < H; y++)
        for (int x = 0; x < W; x++) {
            twice += count[y * W + x] > 1;
            double dx = x + 0.5 - cxw, dy = y + 0.5 - cyw;
            if (dx * dx + dy * dy < 26.0 * 26.0) holes += count[y * W + x] == 0;
        }
    CHECK(twice == 0, "fan: %d pixels covered twice", twice);
    CHECK(holes == 0, "fan: %d holes inside", holes);
    dsp__surface_free(&g);
    free(count);
}

/* Signed distance in pixels from (x, y) to the line a->b (positive left). */
static double side(const double a[2], const double b[2], double x, double y)
{
    double ex = b[0] - a[0], ey = b[1] - a[1];
    return (ex * (y - a[1]) - ey * (x - a[0])) / sqrt(ex * ex + ey * ey);
}

static void test_grid_at_angle(void)
{
    dsp__surface g;
    memset(&g, 0, sizeof g);
    dsp__grid_reserve(&g, 256, 256);
    g.quad_aspect = 1.0f;
    dsp_image flat = {.width = 2, .height = 2, .rgba = (float[16]){0}};
    dsp__grid_displace_rows(&g, &flat, 0, 256);
    dsp__grid_normal_rows(&g, 0, 256);
    int w = 320, h = 240;
    vec3 eye = v3(0.9f, 1.1f, 1.4f);
    mat4 view = dsp__look_at(eye, v3(0, 0, 0), v3(0, 1, 0));
    mat4 proj = dsp__perspective(60, (float)w / h, 0.1f, 16);
    mat4 vp = dsp__mat4_mul(&proj, &view);
    dsp__frame f = make_frame(w, h, vp);
    uint8_t *count = malloc((size_t)w * h);
    coverage(&g, &f, 2, count);
    /* The outline: the four corners projected (in double). */
    double c[4][2];
    const float corner[4][2] = {{-1, 1}, {1, 1}, {1, -1}, {-1, -1}};
    for (int k = 0; k < 4; k++) {
        double x = corner[k][0], y = corner[k][1], cl[4];
        for (int r = 0; r < 4; r++) cl[r] = vp.m[0][r] * x + vp.m[1][r] * y + vp.m[3][r];
        c[k][0] = (cl[0] / cl[3] + 1) / 2 * w;
        c[k][1] = (1 - cl[1] / cl[3]) / 2 * h;
    }
    double orient = side(c[0], c[1], c[2][0], c[2][1]) > 0 ? 1 : -1;
    int twice = 0, holes = 0, spill = 0, inside = 0;
    for (int y = 0; y < h; y++)
        for (int x = 0; x < w; x++) {
            double md = 1e9;
            for (int k = 0; k < 4; k++) {
                double d = orient * side(c[k], c[(k + 1) % 4], x + 0.5, y + 0.5);
                if (d < md) md = d;
            }
            int n = count[y * w + x];
            twice += n > 1;
            if (md > 0.01) { holes += n == 0; inside++; }
            if (md < -0.01) spill += n != 0;
        }
    CHECK(inside > 10000, "grid covers only %d pixels", inside);
    CHECK(twice == 0, "grid: %d pixels covered twice", twice);
    CHECK(holes == 0, "grid: %d holes inside the outline", holes);
    CHECK(spill == 0, "grid: %d pixels covered outside the outline", spill);
    dsp__surface_free(&g);
    free(count);
}

/* A ground plane y = -0.5 reaching behind the eye: clipped by near and far,
 * it covers exactly the pixels whose view ray meets it at depth [near, far]. */
static void test_near_far_clip(void)
{
    const float p[4][3] = {{-200, -0.5f, 200}, {200, -0.5f, 200}, {-200, -0.5f, -200}, {200, -0.5f, -200}};
    const uint32_t tris[6] = {0, 1, 2, 2, 1, 3};
    dsp__surface g;
    mesh(&g, 4, p, 2, tris);
    int w = 200, h = 150;
    float n = 0.1f, fa = 16.0f, fov = 70.0f;
    mat4 view = dsp__look_at(v3(0, 0, 0), v3(0, 0, -1), v3(0, 1, 0));
    mat4 proj = dsp__perspective(fov, (float)w / h, n, fa);
    mat4 vp = dsp__mat4_mul(&proj, &view);
    dsp__frame f = make_frame(w, h, vp);
    uint8_t *count = malloc((size_t)w * h);
    coverage(&g, &f, 1, count);
    double t = tan(fov * 3.14159265358979 / 360.0);
    int wrong = 0, covered = 0, empty = 0;
    for (int y = 0; y < h; y++)
        for (int x = 0; x < w; x++) {
            double dy = (1 - 2.0 * (y + 0.5) / h) * t;   /* ray (., dy, -1) */
            int expect = -1;                              /* -1: too close to call */
            if (dy < 0) {
                double depth = -0.5 / dy;
                if (depth > n * 1.01 && depth < fa * 0.99) expect = 1;
                else if (depth > fa * 1.01) expect = 0;
            } else if (dy > 1e-3) expect = 0;
            int got = count[y * w + x];
            if (expect >= 0 && got != expect) wrong++;
            covered += expect == 1;
            empty += expect == 0;
            if (got > 1) wrong++;
        }
    CHECK(covered > 1000 && empty > 1000, "scene too small: %d / %d", covered, empty);
    CHECK(wrong == 0, "ground plane: %d pixels wrong", wrong);
    dsp__surface_free(&g);

    /* Near plane only: a triangle from in front of the eye to behind it. */
    const float q[3][3] = {{-0.3f, -0.2f, -2.0f}, {0.3f, -0.2f, -2.0f}, {0.0f, -0.2f, 3.0f}};
    const uint32_t one[3] = {0, 1, 2};
    mesh(&g, 3, q, 1, one);
    coverage(&g, &f, 1, count);
    int bottom = 0, top = 0;
    for (int x = 0; x < w; x++) {
        bottom += count[(h - 1) * w + x];
        top += count[x];
    }
    CHECK(bottom > 0, "near-clipped triangle does not reach the bottom row");
    CHECK(top == 0, "near-clipped triangle wraps to the top row (%d)", top);
    dsp__surface_free(&g);
    free(count);
}

/* Which triangle owns a pixel centre on a shared edge: the top-left rule
 * gives a horizontal edge to the triangle below it (its top edge) and a
 * vertical one to the triangle right of it (its left edge); watertightness
 * alone would not tell the rule from its mirror. Window coordinates. */
static int covered_on(const double (*tri)[2], int row, int col)
{
    float p[3][3];
    for (int k = 0; k < 3; k++) {
        p[k][0] = (float)(tri[k][0] / W * 2 - 1);
        p[k][1] = (float)(1 - tri[k][1] / H * 2);
        p[k][2] = 0;
    }
    const uint32_t idx[3] = {0, 1, 2};
    dsp__surface g;
    mesh(&g, 3, (const float (*)[3])p, 1, idx);
    dsp__frame f = make_frame(W, H, identity());
    uint8_t *count = malloc(W * H);
    coverage(&g, &f, 1, count);
    int n = 0;
    for (int i = 0; i < (row >= 0 ? W : H); i++) n += row >= 0 ? count[row * W + i] : count[i * W + col];
    free(count);
    dsp__surface_free(&g);
    return n;
}

static void test_fill_rule_owner(void)
{
    const double below[3][2] = {{30.5, 40.5}, {70.5, 40.5}, {50.5, 60.5}};
    const double above[3][2] = {{30.5, 40.5}, {50.5, 20.5}, {70.5, 40.5}};
    const double right[3][2] = {{50.5, 70.5}, {50.5, 110.5}, {80.5, 90.5}};
    const double left[3][2] = {{50.5, 70.5}, {20.5, 90.5}, {50.5, 110.5}};
    int nb = covered_on(below, 40, -1), na = covered_on(above, 40, -1);
    int nr = covered_on(right, -1, 50), nl = covered_on(left, -1, 50);
    /* 41 centres lie on each edge; the end vertices also touch the other
     * edges, whose own rule decides them, so "nearly all" and "none" */
    CHECK(nb >= 39 && na == 0, "horizontal edge at row 40: %d centres to the triangle below, %d above "
                               "(top edges own them)", nb, na);
    CHECK(nr >= 39 && nl == 0, "vertical edge at column 50: %d centres to the triangle right, %d left "
                               "(left edges own them)", nr, nl);
}

/* The vector helpers of this build against their definitions: the 8 x 8
 * transpose of setup's vertex records, the weights' clamp at 0 (NaN to 0),
 * the visibility buffer's masked stores of a row of eight (h = 4) and of a
 * 4 x 2 block, and core/lanes.h's texel / plane transposes (8 or 16 lanes). */
static void test_vector_helpers(void)
{
    v8f rows[8], cols[8];
    for (int i = 0; i < 8; i++)
        for (int j = 0; j < 8; j++) rows[i][j] = (float)(8 * i + j);
    v8f_transpose8(rows, cols);
    int bad = 0;
    for (int i = 0; i < 8; i++)
        for (int j = 0; j < 8; j++) bad += cols[j][i] != (float)(8 * i + j);
    CHECK(bad == 0, "v8f_transpose8: %d of 64 entries not the transpose", bad);

    const v8f in = {-1.0f, -0.0f, 0.0f, 2.0f, __builtin_nanf(""), -__builtin_inff(), __builtin_inff(), 1e-30f};
    const v8f want = {0.0f, 0.0f, 0.0f, 2.0f, 0.0f, 0.0f, __builtin_inff(), 1e-30f};
    const v8f got = v8f_max0(in);
    bad = 0;
    for (int l = 0; l < 8; l++) bad += !(got[l] == want[l]);
    CHECK(bad == 0, "v8f_max0: %d lanes not max(x, 0) with NaN to 0", bad);

    for (int h = 4; h <= DSP__TILE; h += DSP__TILE - 4) {
        float mem[2 * DSP__TILE + 8];
        for (int k = 0; k < (int)(sizeof mem / sizeof *mem); k++) mem[k] = -1.0f;
        const v8i mask = {0, -1, -1, 0, -1, 0, 0, -1};
        const v8f x = {10, 11, 12, 13, 14, 15, 16, 17};
        v8f_store2_masked(mem + 4, h, mask, x);
        bad = 0;
        for (int k = 0; k < (int)(sizeof mem / sizeof *mem); k++) {
            const int l = k - 4 >= 0 && k - 4 < 4 ? k - 4 : k - 4 - h >= 0 && k - 4 - h < 4 ? 4 + k - 4 - h : -1;
            const float expect = l >= 0 && mask[l] ? x[l] : -1.0f;
            bad += mem[k] != expect;
        }
        CHECK(bad == 0, "v8f_store2_masked, h = %d: %d floats wrong", h, bad);
        const v8f back = v8f_load2(mem + 4, h);
        bad = 0;
        for (int l = 0; l < 8; l++) bad += back[l] != (mask[l] ? x[l] : -1.0f);
        CHECK(bad == 0, "v8f_load2, h = %d: %d lanes wrong", h, bad);
    }

    /* the sixteen-lane helpers of the 8 x 2 blocks */
    {
        float mem[2 * DSP__TILE + 16];
        for (int k = 0; k < (int)(sizeof mem / sizeof *mem); k++) mem[k] = -1.0f;
        v16i mask;
        v16f x, in16;
        for (int l = 0; l < 16; l++) {
            mask[l] = (l * 7 + 3) % 5 < 2 ? -1 : 0;
            x[l] = (float)(20 + l);
            in16[l] = l % 4 == 0 ? -1.0f - (float)l : l % 4 == 1 ? __builtin_nanf("") : l % 4 == 2 ? -0.0f : (float)l;
        }
        v16f_store2_masked(mem + 4, DSP__TILE, mask, x);
        bad = 0;
        for (int k = 0; k < (int)(sizeof mem / sizeof *mem); k++) {
            const int l = k - 4 >= 0 && k - 4 < 8 ? k - 4 : k - 4 - DSP__TILE >= 0 && k - 4 - DSP__TILE < 8 ? 8 + k - 4 - DSP__TILE : -1;
            bad += mem[k] != (l >= 0 && mask[l] ? x[l] : -1.0f);
        }
        CHECK(bad == 0, "v16f_store2_masked: %d floats wrong", bad);
        const v16f back = v16f_load2(mem + 4, DSP__TILE);
        bad = 0;
        for (int l = 0; l < 16; l++) bad += back[l] != (mask[l] ? x[l] : -1.0f);
        CHECK(bad == 0, "v16f_load2: %d lanes wrong", bad);
        const v16f m0 = v16f_max0(in16);
        bad = 0;
        for (int l = 0; l < 16; l++) bad += !(m0[l] == (l % 4 == 3 ? (float)l : 0.0f));
        CHECK(bad == 0, "v16f_max0: %d lanes not max(x, 0) with NaN to 0", bad);
        int any_bad = 0;
        for (int l = 0; l < 16; l++) {
            v16i one = {0};
            one[l] = -1;
            any_bad += !v16i_any(one);
        }
        CHECK(any_bad == 0 && !v16i_any((v16i){0}), "v16i_any misses %d single lanes", any_bad);
    }

    dsp__v4 px[DSP__LANES], again[DSP__LANES];
    dsp__vf planes[4];
    for (int k = 0; k < DSP__LANES; k++) px[k] = (dsp__v4){(float)k, 100.0f + k, 200.0f + k, 300.0f + k};
    dsp__planes_of(px, planes);
    bad = 0;
    for (int c = 0; c < 4; c++)
        for (int k = 0; k < DSP__LANES; k++) bad += planes[c][k] != 100.0f * c + k;
    CHECK(bad == 0, "dsp__planes_of (%d lanes): %d entries not channel c of texel k", DSP__LANES, bad);
    dsp__texels_of(planes, again);
    CHECK(!memcmp(px, again, sizeof px), "dsp__texels_of does not undo dsp__planes_of (%d lanes)", DSP__LANES);
}

int main(void)
{
#if defined(DSP__BUILD_AVX512)   /* this build runs the AVX-512 raster loop the library ships */
    __builtin_cpu_init();
    if (!__builtin_cpu_supports("avx512f") || !__builtin_cpu_supports("avx512vl") ||
        !__builtin_cpu_supports("avx512bw") || !__builtin_cpu_supports("avx512dq")) {
        printf("SKIP: this CPU has no AVX-512 (the other loops are tested by test_raster, test_raster_avx2)\n");
        return 77;
    }
#elif defined(DSP__BUILD_AVX2)   /* this build runs the AVX2 raster loop the library ships */
    __builtin_cpu_init();
    if (!__builtin_cpu_supports("avx2") || !__builtin_cpu_supports("fma")) {
        printf("SKIP: this CPU has no AVX2 (the portable loop is tested by test_raster)\n");
        return 77;
    }
#endif
    test_vector_helpers();
    test_fill_rule_owner();
    test_full_screen();
    test_fan();
    test_grid_at_angle();
    test_near_far_clip();
    return check_report("test_raster");
}
