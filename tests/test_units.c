/* test_units.c - unit tests of the pipeline's math against hand-computed
 * values: matrices and camera, corner-aligned height sampling, normals of
 * tilted planes, the vertex stage (R and the fresnel term), bilinear
 * wrap/clamp, the equirectangular and cube-map lookups of SPEC 7, and the
 * thread pool's task hand-out. */
#include <stdlib.h>
#include <string.h>

#include "check.h"
#include "core/dynlib.h"
#include "core/limits.h"
#include "core/pool.h"
#include "pipeline.h"
#include "scenes.h"

static vec3 apply4(const mat4 *m, vec3 p, float *w)
{
    float r[4];
    for (int k = 0; k < 4; k++) r[k] = m->m[0][k] * p.x + m->m[1][k] * p.y + m->m[2][k] * p.z + m->m[3][k];
    *w = r[3];
    return v3(r[0], r[1], r[2]);
}

static void test_matrices(void)
{
    /* Pitch first, then yaw, then roll; right-hand rule. */
    mat3 rx = dsp__model_rotation(90, 0, 0), ry = dsp__model_rotation(0, 90, 0), rz = dsp__model_rotation(0, 0, 90);
    vec3 a = mat3_mul(&rx, v3(0, 1, 0)), b = mat3_mul(&ry, v3(0, 0, 1)), c = mat3_mul(&rz, v3(1, 0, 0));
    CHECK_NEAR(a.z, 1, 1e-6); CHECK_NEAR(a.y, 0, 1e-6);   /* Rx(90): +y -> +z */
    CHECK_NEAR(b.x, 1, 1e-6); CHECK_NEAR(b.z, 0, 1e-6);   /* Ry(90): +z -> +x */
    CHECK_NEAR(c.y, 1, 1e-6); CHECK_NEAR(c.x, 0, 1e-6);   /* Rz(90): +x -> +y */
    mat3 m = dsp__model_rotation(90, 90, 0);                /* +y -> +z -> +x */
    vec3 d = mat3_mul(&m, v3(0, 1, 0));
    CHECK_NEAR(d.x, 1, 1e-6); CHECK_NEAR(d.y, 0, 1e-6); CHECK_NEAR(d.z, 0, 1e-6);
    mat3 e = dsp__env_rotation(90);                         /* Ry(-90): +x -> +z */
    vec3 f = mat3_mul(&e, v3(1, 0, 0));
    CHECK_NEAR(f.z, 1, 1e-6); CHECK_NEAR(f.x, 0, 1e-6);

    /* Look-at: the target lands on the -z axis at the eye's distance. */
    mat4 view = dsp__look_at(v3(3, 0, 4), v3(0, 0, 0), v3(0, 1, 0));
    float w;
    vec3 t = apply4(&view, v3(0, 0, 0), &w);
    CHECK_NEAR(t.x, 0, 1e-6); CHECK_NEAR(t.y, 0, 1e-6); CHECK_NEAR(t.z, -5, 1e-5); CHECK_NEAR(w, 1, 0);
    vec3 upv = apply4(&view, v3(0, 1, 0), &w);   /* world up stays up */
    CHECK_NEAR(upv.y, 1, 1e-6);
    /* Perspective: near maps to NDC z = -1, far to +1; fov edge to y = 1. */
    mat4 p = dsp__perspective(90, 2.0f, 0.5f, 10);
    vec3 n = apply4(&p, v3(0, 0, -0.5f), &w);
    CHECK_NEAR(n.z / w, -1, 1e-6);
    vec3 fa = apply4(&p, v3(0, 0, -10), &w);
    CHECK_NEAR(fa.z / w, 1, 1e-5);
    vec3 edge = apply4(&p, v3(2, 1, -1), &w);    /* tan(45) = 1, aspect 2 */
    CHECK_NEAR(edge.y / w, 1, 1e-6); CHECK_NEAR(edge.x / w, 1, 1e-6);
}

static void ramp(int x, int y, int w, int h, float *p)
{
    (void)y; (void)h;
    p[0] = p[1] = p[2] = (float)x / (float)(w - 1);
    p[3] = 1;
}

static void coded(int x, int y, int w, int h, float *p)
{
    (void)h;
    /* a different luma per texel, via distinct channels */
    p[0] = (float)(y * w + x) / 16.0f; p[1] = 0.5f * p[0]; p[2] = 1.0f - p[0]; p[3] = 1;
}

static float luma(const float *p) { return 0.2126f * p[0] + 0.7152f * p[1] + 0.0722f * p[2]; }

static void test_heights_and_normals(void)
{
    dsp_image img = make_image(3, 2, coded);
    dsp__surface g;
    memset(&g, 0, sizeof g);
    /* Grid = map: vertex (i, j) takes texel (i, j) exactly. */
    dsp__grid_reserve(&g, 3, 2);
    g.quad_aspect = 0.5f; g.strength = 2.0f; g.midlevel = 0.25f;
    dsp__grid_displace_rows(&g, &img, 0, 2);
    for (int j = 0; j < 2; j++)
        for (int i = 0; i < 3; i++) {
            float h = luma(img.rgba + (j * 3 + i) * 4);
            CHECK_NEAR(g.pos[2][j * 3 + i], 2.0f * (h - 0.25f), 1e-6);
            CHECK_NEAR(g.pos[0][j * 3 + i], -1 + i, 1e-6);           /* x = 2u - 1 */
            CHECK_NEAR(g.pos[1][j * 3 + i], 0.5f - j, 1e-6);         /* y = a - 2av */
        }
    /* Grid 5x3: midpoints are averages of neighbouring texels. */
    dsp__grid_reserve(&g, 5, 3);
    g.quad_aspect = 0.5f; g.strength = 1.0f; g.midlevel = 0;
    dsp__grid_displace_rows(&g, &img, 0, 3);
    float h00 = luma(img.rgba), h10 = luma(img.rgba + 4), h01 = luma(img.rgba + 12), h11 = luma(img.rgba + 16);
    CHECK_NEAR(g.pos[2][1], 0.5f * (h00 + h10), 1e-6);                  /* (1, 0) */
    CHECK_NEAR(g.pos[2][5 + 1], 0.25f * (h00 + h10 + h01 + h11), 1e-6);  /* (1, 1) */
    dsp_image_free(&img);

    /* A ramp in u: z = s u = s (x + 1) / 2, so N = normalize(-s/2, 0, 1)
     * everywhere, the one-sided borders included. */
    dsp_image r = make_image(17, 9, ramp);
    dsp__grid_reserve(&g, 17, 9);
    g.quad_aspect = 0.75f; g.strength = 0.8f; g.midlevel = 0;
    dsp__grid_displace_rows(&g, &r, 0, 9);
    dsp__grid_normal_rows(&g, 0, 9);
    vec3 want = v3_normalize(v3(-0.4f, 0, 1));
    int bad = 0;
    for (int n = 0; n < g.nverts; n++)
        bad += fabsf(g.nrm[0][n] - want.x) > 1e-5f || fabsf(g.nrm[1][n]) > 1e-5f || fabsf(g.nrm[2][n] - want.z) > 1e-5f;
    CHECK(bad == 0, "%d normals of the u ramp differ from (%g, 0, %g)", bad, want.x, want.z);
    dsp_image_free(&r);

    /* A flat map gives +z. */
    dsp_image flat = make_image(4, 4, ramp);
    for (int k = 0; k < 16; k++) flat.rgba[k * 4] = flat.rgba[k * 4 + 1] = flat.rgba[k * 4 + 2] = 0.3f;
    dsp__grid_reserve(&g, 6, 6);
    g.strength = 1; g.quad_aspect = 1;
    dsp__grid_displace_rows(&g, &flat, 0, 6);
    dsp__grid_normal_rows(&g, 0, 6);
    CHECK_NEAR(g.nrm[2][14], 1, 1e-7); CHECK_NEAR(g.nrm[0][14], 0, 1e-7);
    dsp_image_free(&flat);
    /* Triangle order of SPEC 3, cell (0, 0) of a 6-wide grid. */
    CHECK(g.idx[0] == 0 && g.idx[1] == 6 && g.idx[2] == 1 && g.idx[3] == 1 && g.idx[4] == 6 && g.idx[5] == 7,
          "cell 0 triangles %u %u %u / %u %u %u", g.idx[0], g.idx[1], g.idx[2], g.idx[3], g.idx[4], g.idx[5]);
    dsp__surface_free(&g);
}

/* One vertex at the origin, normal +z, seen from `eye`. */
static void vertex_at(vec3 eye, float bias, float scale, float power, float *F, vec3 *R)
{
    dsp__surface g;
    memset(&g, 0, sizeof g);
    dsp__grid_reserve(&g, 2, 2);
    for (int n = 0; n < 4; n++) {
        g.pos[0][n] = g.pos[1][n] = g.pos[2][n] = 0;
        g.nrm[0][n] = g.nrm[1][n] = 0;
        g.nrm[2][n] = 1;
    }
    dsp__frame f;
    memset(&f, 0, sizeof f);
    f.width = f.height = 64;
    f.model = dsp__model_rotation(0, 0, 0);
    f.eye = eye;
    f.guard_x = f.guard_y = 100;
    mat4 view = dsp__look_at(eye, v3(0, 0, 0), fabsf(eye.y) > 0.9f * v3_len(eye) ? v3(1, 0, 0) : v3(0, 1, 0));
    mat4 proj = dsp__perspective(60, 1, 0.1f, 16);
    f.view_proj = dsp__mat4_mul(&proj, &view);
    f.fresnel_bias = bias; f.fresnel_scale = scale; f.fresnel_power = power;
    dsp__verts v;
    memset(&v, 0, sizeof v);
    dsp__verts_reserve(&v, 4);
    dsp__kernels_select()->vertex_stage(&v, &g, &f, 0, 4);
    *F = v.rv[0].attr[DSP__A_F];
    *R = v3(v.rv[0].attr[DSP__A_RX], v.rv[0].attr[DSP__A_RY], v.rv[0].attr[DSP__A_RZ]);
    dsp__verts_free(&v);
    dsp__surface_free(&g);
}

static void test_vertex_stage(void)
{
    float F;
    vec3 R;
    vertex_at(v3(0, 0, 2), 0, 1, 2, &F, &R);          /* face-on: c = 1 */
    CHECK_NEAR(F, 0, 1e-6);
    CHECK_NEAR(R.z, 1, 1e-6);
    vertex_at(v3(0, sqrtf(3.0f), 1), 0.1f, 0.8f, 3, &F, &R);   /* 60 degrees: c = 0.5 */
    CHECK_NEAR(F, 0.1 + 0.8 * 0.125, 1e-6);
    CHECK_NEAR(R.y, -0.8660254, 1e-6); CHECK_NEAR(R.z, 0.5, 1e-6);   /* mirrored about N */
    vertex_at(v3(0, 0, -2), 0.3f, 0.5f, 2, &F, &R);   /* back face: c = -1, F = bias + scale */
    CHECK_NEAR(F, 0.8, 1e-6);
    vertex_at(v3(0, 0, -2), 0.7f, 0.5f, 2, &F, &R);   /* clamped to 1 */
    CHECK_NEAR(F, 1.0, 0);
    vertex_at(v3(0, 0, 2), -0.5f, 1, 2, &F, &R);      /* clamped to 0 */
    CHECK_NEAR(F, 0.0, 0);
}

static void test_bilinear(void)
{
    float px[4 * 4] = {0, 0, 0, 1, 1, 0, 0, 1, 2, 0, 0, 1, 3, 0, 0, 1};
    dsp_image img = {.width = 4, .height = 1, .rgba = px};
    float o[4];
    dsp__sample_rgba(&img, -0.5f, 0, DSP__CLAMP, DSP__CLAMP, o);
    CHECK_NEAR(o[0], 0, 0);
    dsp__sample_rgba(&img, -0.5f, 0, DSP__REPEAT, DSP__CLAMP, o);
    CHECK_NEAR(o[0], 1.5, 1e-6);                       /* texels 3 and 0 */
    dsp__sample_rgba(&img, 3.5f, 0, DSP__REPEAT, DSP__CLAMP, o);
    CHECK_NEAR(o[0], 1.5, 1e-6);
    dsp__sample_rgba(&img, 3.5f, 0, DSP__CLAMP, DSP__CLAMP, o);
    CHECK_NEAR(o[0], 3, 0);
    dsp__sample_rgba(&img, 1.25f, 7.0f, DSP__CLAMP, DSP__CLAMP, o);
    CHECK_NEAR(o[0], 1.25, 1e-6);
    CHECK_NEAR(dsp__sample_channel_clamp(&img, 0, 2.75f, -3), 2.75, 1e-6);
    CHECK_NEAR(dsp__sample_channel_clamp(&img, 3, 2.75f, 0), 1, 0);
}

static void index_texel(int x, int y, int w, int h, float *p)
{
    (void)h;
    p[0] = (float)x; p[1] = (float)y; p[2] = (float)(y * w + x); p[3] = 1;
}

static void test_equirect(void)
{
    dsp_image img = make_image(8, 4, index_texel);
    dsp__env env;
    dsp__env_init(&env, &img, 0);
    CHECK(env.layout == DSP__ENV_EQUIRECT, "8x4 is equirect");
    float o[3];
    /* -z: s = 0.5, t = 0.5 -> texel coords (3.5, 1.5), columns 3/4, rows 1/2. */
    dsp__env_lookup(&env, v3(0, 0, -1), o);
    CHECK_NEAR(o[0], 3.5, 1e-5); CHECK_NEAR(o[1], 1.5, 1e-5);
    /* +x: s = 0.75 -> x = 5.5; +z: s = 1 -> x = 7.5, wrapping to columns 7/0. */
    dsp__env_lookup(&env, v3(1, 0, 0), o);
    CHECK_NEAR(o[0], 5.5, 1e-5); CHECK_NEAR(o[1], 1.5, 1e-5);
    dsp__env_lookup(&env, v3(-1, 0, 0), o);
    CHECK_NEAR(o[0], 1.5, 1e-5);
    dsp__env_lookup(&env, v3(0, 0, 1), o);
    CHECK_NEAR(o[0], 3.5, 1e-4);                        /* (7 + 0) / 2 */
    /* +y: t = 0, row -0.5 clamps to row 0; atan2(0, 0) = 0 so s = 0.5. */
    dsp__env_lookup(&env, v3(0, 1, 0), o);
    CHECK_NEAR(o[1], 0, 1e-6); CHECK_NEAR(o[0], 3.5, 1e-5);
    dsp__env_lookup(&env, v3(0, -1, 0), o);
    CHECK_NEAR(o[1], 3, 1e-6); CHECK_NEAR(o[0], 3.5, 1e-5);
    /* Yaw 90: looking along +x reads what -z... d' = Ry(-90) (1,0,0) = +z. */
    dsp__env_init(&env, &img, 90);
    dsp__env_lookup(&env, v3(-1, 0, 0), o);
    CHECK_NEAR(o[0], 3.5, 1e-4);                        /* d' = -z: the centre */
    dsp_image_free(&img);
}

static void test_cube(void)
{
    /* Face side 2: a face centre reads the average of the face's 4 texels. */
    for (int cross = 0; cross < 2; cross++) {
        dsp_image img = make_image(cross ? 8 : 2, cross ? 6 : 12, index_texel);
        dsp__env env;
        dsp__env_init(&env, &img, 0);
        CHECK(env.layout == (cross ? DSP__ENV_CROSS : DSP__ENV_STRIP), "layout by aspect");
        /* Left-handed lookup c = (x, y, -z): -z looks at +Z, +z at -Z. */
        const vec3 dirs[6] = {{1, 0, 0}, {-1, 0, 0}, {0, 1, 0}, {0, -1, 0}, {0, 0, -1}, {0, 0, 1}};
        static const int cell[6][2] = {{2, 1}, {0, 1}, {1, 0}, {1, 2}, {1, 1}, {3, 1}};
        for (int f = 0; f < 6; f++) {
            float o[3];
            dsp__env_lookup(&env, dirs[f], o);
            float cx = cross ? cell[f][0] * 2 + 0.5f : 0.5f, cy = cross ? cell[f][1] * 2 + 0.5f : f * 2 + 0.5f;
            CHECK(fabsf(o[0] - cx) < 1e-5f && fabsf(o[1] - cy) < 1e-5f, "%s face %d: got texel (%g, %g), want (%g, %g)",
                  cross ? "cross" : "strip", f, o[0], o[1], cx, cy);
        }
        dsp_image_free(&img);
    }
    /* Orientation inside a face (side 4, cross): up-right of the view centre
     * reads the +Z face's upper right quadrant: s = 0.75, t = 0.25 -> (2.5, 0.5). */
    dsp_image img = make_image(16, 12, index_texel);
    dsp__env env;
    dsp__env_init(&env, &img, 0);
    float o[3];
    dsp__env_lookup(&env, v3(0.5f, 0.5f, -1), o);
    CHECK_NEAR(o[0], 4 + 2.5, 1e-5); CHECK_NEAR(o[1], 4 + 0.5, 1e-5);
    /* +Y face: looking up with +x to the right: c = (0.5, 1, 0.5) -> sc = x, tc = z' */
    dsp__env_lookup(&env, v3(0.5f, 1, -0.5f), o);        /* c = (0.5, 1, 0.5): s = .75, t = .75 */
    CHECK_NEAR(o[0], 4 + 2.5, 1e-5); CHECK_NEAR(o[1], 0 + 2.5, 1e-5);
    /* Ties pick z, then y, then x. */
    dsp__env_lookup(&env, v3(1, 1, -1), o);               /* |x|=|y|=|z|: +Z, corner s=1,t=0 */
    CHECK(o[0] >= 4 && o[0] <= 8 && o[1] >= 4 && o[1] <= 8, "tie went to face at (%g, %g)", o[0], o[1]);
    dsp__env_lookup(&env, v3(1, 1, 0), o);                /* |x|=|y|: +Y */
    CHECK(o[0] >= 4 && o[0] <= 8 && o[1] >= 0 && o[1] <= 4, "x/y tie went to (%g, %g)", o[0], o[1]);
    dsp_image_free(&img);
}

/* Every task runs exactly once, with owned segments (some empty) or one
 * shared run, on any number of threads. */
typedef struct pool_ctx { int runs[200]; int workers; } pool_ctx;

static void count_task(void *p, int task, int worker)
{
    pool_ctx *c = p;
    __atomic_fetch_add(&c->runs[task], 1, __ATOMIC_RELAXED);
    if (worker < 0 || worker >= c->workers) __atomic_fetch_add(&c->runs[199], 1000, __ATOMIC_RELAXED);
}

static void test_pool(void)
{
    for (int threads = 1; threads <= 5; threads++) {
        dsp__pool *pool = dsp__pool_create(threads);
        CHECK(pool != NULL, "pool of %d", threads);
        if (!pool) continue;
        for (int mode = 0; mode < 3; mode++)
            for (int ntasks = 0; ntasks <= 150; ntasks += 37) {
                pool_ctx c = {.workers = threads};
                int first[6];
                for (int w = 0; w <= threads; w++)   /* even, or all to the last worker */
                    first[w] = mode == 1 ? ntasks * w / threads : (w == threads ? ntasks : 0);
                if (mode == 0) dsp__pool_run(pool, count_task, &c, ntasks);
                else dsp__pool_run_owned(pool, count_task, &c, ntasks, first);
                int bad = c.runs[199] != 0;
                for (int t = 0; t < ntasks; t++) bad += c.runs[t] != 1;
                for (int t = ntasks; t < 199; t++) bad += c.runs[t] != 0;
                CHECK(bad == 0, "%d threads, mode %d, %d tasks: %d tasks run other than once", threads, mode, ntasks,
                      bad);
            }
        dsp__pool_destroy(pool);
    }
}

/* Opening on first use: all functions or none, the failure named. */
static void test_dynlib(void)
{
    static const char *const good[] = {"cos", "sin"}, *const bad[] = {"cos", "dsp_no_such_function"};
    void *t[2] = {NULL, NULL};
    dsp__dynlib libm = {"libm.so.6", good, t, 2, 0};
    char err[256] = "";
    CHECK(dsp__dynlib_open(&libm, "x", "maths", err, sizeof err) && t[0] && t[1], "libm.so.6: %s", err);
    double (*c)(double);
    memcpy(&c, &t[0], sizeof c);
    CHECK(c && c(0.0) == 1.0, "cos from the table");
    dsp__dynlib part = {"libm.so.6", bad, t, 2, 0}, none = {"libdsp-missing.so.9", good, t, 2, 0};
    CHECK(!dsp__dynlib_open(&part, "x", "maths", err, sizeof err), "a missing function is a failure");
    CHECK(!dsp__dynlib_open(&none, "in.tif", "reading TIFF", err, sizeof err) &&
              !strcmp(err, "in.tif: reading TIFF needs libdsp-missing.so.9, which cannot be loaded (is its package "
                           "installed?)"),
          "message: %s", err);
    CHECK(!dsp__dynlib_open(&none, "again", "x", err, sizeof err) && strstr(err, "again: x needs"),
          "a failure is remembered and named again: %s", err);
}

/* Big buffers: usable over their whole size, grown with their contents. */
static void test_big_buffers(void)
{
    size_t n = (5u << 20) + 123;
    unsigned char *p = dsp__malloc_big(n);
    CHECK(p != NULL, "malloc_big");
    if (!p) return;
    for (size_t i = 0; i < n; i++) p[i] = (unsigned char)(i * 7);
    unsigned char *q = dsp__realloc_big(p, 3 * n);
    CHECK(q != NULL, "realloc_big");
    if (!q) { free(p); return; }
    size_t bad = 0;
    for (size_t i = 0; i < n; i++) bad += q[i] != (unsigned char)(i * 7);
    memset(q + n, 1, 2 * n);
    CHECK(bad == 0, "%zu bytes changed by realloc_big", bad);
    free(q);
}

int main(void)
{
    test_dynlib();
    test_big_buffers();
    test_matrices();
    test_heights_and_normals();
    test_vertex_stage();
    test_bilinear();
    test_equirect();
    test_cube();
    test_pool();
    return check_report("test_units");
}
