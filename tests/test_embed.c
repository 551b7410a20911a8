/* test_embed.c [cpu] - libdisplace as an embedding program meets it,
 * through the public header only:
 *   - frames reflect the pixels at the call: an image struct reused for new
 *     pixels, a height map, environment or logo (alpha and colour) edited in
 *     place, a mesh edited in place: each frame equals a fresh renderer's,
 *     byte for byte, on the CPU and the GL backend;
 *   - one renderer called from two threads at once: every frame is either
 *     exactly its scene's or DSP_ERR_BUSY, never a wrong one;
 *   - dsp_build_info() and the built-in assets from several threads;
 *   - GL renderers that coexist: two made, the first destroyed, the second
 *     still renders; the caller's own EGL context, surfaces and API stay
 *     current across create, render and destroy;
 *   - errors: dsp_renderer_create and dsp_bass_envelope say why.
 * With the argument "cpu" the GL part is left out (the ThreadSanitizer
 * build: Mesa is not instrumented). Without a GL 3.3 context the GL part
 * fails when DSP_REQUIRE_GL is set (CI), else it is skipped. */
#ifdef DSP_TEST_EGL   /* the GL part: built where the library has its GL backend */
#include <epoxy/egl.h>
#endif
#include <math.h>
#include <pthread.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include "check.h"
#include "displace.h"

enum { W = 200, H = 150, FRAME = W * H * 4 };

static uint8_t *fresh_frame(dsp_backend backend, const dsp_scene *s)
{
    dsp_renderer *r = NULL;
    uint8_t *out = malloc(FRAME);
    if (dsp_renderer_create(&(dsp_renderer_desc){.threads = 2, .backend = backend}, &r, NULL, 0) != DSP_OK ||
        dsp_render(r, s, out) != DSP_OK)
        memset(out, 0, FRAME);
    dsp_renderer_destroy(r);
    return out;
}

/* r's frame of s against a fresh renderer's: the bytes that differ. */
static long stale_bytes(dsp_renderer *r, dsp_backend backend, const dsp_scene *s)
{
    uint8_t *a = malloc(FRAME), *b = fresh_frame(backend, s);
    long n = dsp_render(r, s, a) == DSP_OK ? 0 : FRAME;
    for (long i = 0; n < FRAME && i < FRAME; i++) n += a[i] != b[i];
    free(a);
    free(b);
    return n;
}

static dsp_image noise(int w, int h, unsigned seed)
{
    dsp_image img = {.width = w, .height = h, .rgba = malloc(sizeof(float) * 4 * (size_t)w * h), .channels = 4};
    for (int i = 0; i < w * h; i++) {
        seed = seed * 1664525u + 1013904223u;
        float v = (float)(seed >> 8) / 16777216.0f;
        img.rgba[4 * i] = img.rgba[4 * i + 1] = img.rgba[4 * i + 2] = v;
        img.rgba[4 * i + 3] = (float)((i % w) * 2 % w) / (float)w;   /* an alpha ramp, twice */
    }
    return img;
}

/* Every way an embedder changes what it lends, on one renderer. */
static void test_fresh(dsp_backend backend, const char *name)
{
    dsp_renderer *r = NULL;
    CHECK(dsp_renderer_create(&(dsp_renderer_desc){.threads = 2, .backend = backend}, &r, NULL, 0) == DSP_OK,
          "%s: create", name);
    if (!r) return;
    dsp_image map = noise(64, 48, 1), logo = noise(32, 32, 7), env = noise(64, 32, 9);
    for (int i = 0; i < 32 * 32; i++) logo.rgba[4 * i + 3] = (i % 32) < 16 ? 0.2f : 0.9f;
    dsp_scene s = {.width = W, .height = H, .height_map = &map, .strength = 0.2f, .time = 0.7f};
    CHECK(stale_bytes(r, backend, &s) == 0, "%s: the first frame", name);

    dsp_image next = noise(64, 48, 2);       /* the same struct, the next map's pixels */
    float *old = map.rgba;
    map.rgba = next.rgba;
    long n = stale_bytes(r, backend, &s);
    CHECK(n == 0, "%s: a reused image struct: %ld bytes stale", name, n);
    map.rgba = old;
    free(next.rgba);
    (void)stale_bytes(r, backend, &s);
    for (int i = 0; i < 64 * 48 * 4; i++) map.rgba[i] = 1.0f - map.rgba[i];   /* edited in place */
    n = stale_bytes(r, backend, &s);
    CHECK(n == 0, "%s: a height map edited in place: %ld bytes stale", name, n);

    s.env = &env;
    s.background = DSP_BACKGROUND_ENV;
    (void)stale_bytes(r, backend, &s);
    for (int i = 0; i < 64 * 32 * 4; i++) env.rgba[i] *= 0.5f;
    n = stale_bytes(r, backend, &s);
    CHECK(n == 0, "%s: an environment edited in place: %ld bytes stale", name, n);

    s.logo = &logo;
    s.alpha_cutoff = 0.5f;
    (void)stale_bytes(r, backend, &s);
    for (int i = 0; i < 32 * 32; i++) logo.rgba[4 * i + 3] = 1.1f - logo.rgba[4 * i + 3];   /* alpha */
    n = stale_bytes(r, backend, &s);
    CHECK(n == 0, "%s: a logo's alpha edited in place: %ld bytes stale", name, n);
    for (int i = 0; i < 32 * 32; i++) logo.rgba[4 * i] = 1.0f - logo.rgba[4 * i];             /* colour */
    n = stale_bytes(r, backend, &s);
    CHECK(n == 0, "%s: a logo's colour edited in place: %ld bytes stale", name, n);

    /* a mesh edited in place: a quad of two triangles, one corner moved */
    float pos[12] = {-1, -1, 0, 1, -1, 0, 1, 1, 0, -1, 1, 0}, nrm[12] = {0, 0, 1, 0, 0, 1, 0, 0, 1, 0, 0, 1};
    float uv[8] = {0, 1, 1, 1, 1, 0, 0, 0};
    uint32_t idx[6] = {0, 1, 2, 0, 2, 3};
    dsp_mesh quad = {4, 2, pos, nrm, uv, idx};
    dsp_scene ms = {.width = W, .height = H, .mesh = &quad, .subdiv = 3, .height_map = &map, .time = 0.3f};
    (void)stale_bytes(r, backend, &ms);
    pos[6] = 0.4f;
    n = stale_bytes(r, backend, &ms);
    CHECK(n == 0, "%s: a mesh edited in place: %ld bytes stale", name, n);
    dsp_renderer_destroy(r);
    free(map.rgba);
    free(logo.rgba);
    free(env.rgba);
}

/* ---- one renderer, two threads ------------------------------------------- */

enum { SCENES = 4, CALLS = 40 };
static dsp_renderer *shared;
static uint8_t *truth[SCENES];
static int wrong, busy, done;
static pthread_mutex_t tally = PTHREAD_MUTEX_INITIALIZER;

static dsp_scene scene_k(int k)
{
    return (dsp_scene){.width = W, .height = H, .time = 0.4f * (float)k, .strength = 0.05f + 0.03f * (float)k,
                       .grid_x = 64 + 8 * k, .grid_y = 64};
}

static void *hammer(void *arg)
{
    int first = *(int *)arg;
    uint8_t *out = malloc(FRAME);
    for (int c = 0; c < CALLS; c++) {
        int k = (first + c) % SCENES;
        dsp_scene s = scene_k(k);
        dsp_result e = dsp_render(shared, &s, out);
        pthread_mutex_lock(&tally);
        if (e == DSP_ERR_BUSY) busy++;
        else if (e != DSP_OK || memcmp(out, truth[k], FRAME)) wrong++;
        else done++;
        pthread_mutex_unlock(&tally);
    }
    free(out);
    return NULL;
}

static void *ask_info(void *arg)
{
    const char **line = arg;
    line[0] = dsp_build_info();
    line[1] = (const char *)dsp_builtin_env();
    line[2] = (const char *)dsp_builtin_height();
    return NULL;
}

static void test_threads(void)
{
    for (int k = 0; k < SCENES; k++) {
        dsp_scene s = scene_k(k);
        truth[k] = fresh_frame(DSP_BACKEND_CPU, &s);
    }
    CHECK(dsp_renderer_create(&(dsp_renderer_desc){.threads = 2}, &shared, NULL, 0) == DSP_OK, "create");
    pthread_t t[2];
    int first[2] = {0, 1};
    for (int i = 0; i < 2; i++) pthread_create(&t[i], NULL, hammer, &first[i]);
    for (int i = 0; i < 2; i++) pthread_join(t[i], NULL);
    printf("two threads on one renderer: %d frames right, %d busy, %d wrong\n", done, busy, wrong);
    CHECK(wrong == 0, "%d wrong frames from one renderer on two threads", wrong);
    CHECK(done + busy == 2 * CALLS && done >= CALLS, "%d done, %d busy", done, busy);
    dsp_renderer_destroy(shared);
    for (int k = 0; k < SCENES; k++) free(truth[k]);

    const char *lines[4][3];
    pthread_t q[4];
    for (int i = 0; i < 4; i++) pthread_create(&q[i], NULL, ask_info, lines[i]);
    for (int i = 0; i < 4; i++) pthread_join(q[i], NULL);
    for (int i = 1; i < 4; i++)
        CHECK(!strcmp(lines[i][0], lines[0][0]) && lines[i][1] == lines[0][1] && lines[i][2] == lines[0][2],
              "build info or built-ins differ between threads");
}

/* ---- GL beside others -------------------------------------------------------- */
#ifdef DSP_TEST_EGL

static int gl_available(void)
{
    dsp_renderer *r = NULL;
    char err[256];
    if (dsp_renderer_create(&(dsp_renderer_desc){.backend = DSP_BACKEND_GL}, &r, err, sizeof err) != DSP_OK) {
        printf("no GL 3.3 context: %s\n", err);
        CHECK(err[0] != 0, "a failed GL create says nothing");
        return 0;
    }
    dsp_renderer_destroy(r);
    return 1;
}

static void test_gl_coexists(void)
{
    dsp_renderer *a = NULL, *b = NULL;
    dsp_scene s = {.width = W, .height = H};
    uint8_t *truth_gl = fresh_frame(DSP_BACKEND_GL, &s), *out = malloc(FRAME);
    dsp_renderer_create(&(dsp_renderer_desc){.backend = DSP_BACKEND_GL}, &a, NULL, 0);
    dsp_renderer_create(&(dsp_renderer_desc){.backend = DSP_BACKEND_GL}, &b, NULL, 0);
    CHECK(a && b, "two GL renderers");
    dsp_renderer_destroy(a);
    dsp_result e = b ? dsp_render(b, &s, out) : DSP_ERR_UNSUPPORTED;
    CHECK(e == DSP_OK && !memcmp(out, truth_gl, FRAME), "the second GL renderer after the first went: %s",
          dsp_result_str(e));
    dsp_renderer_destroy(b);

    /* the embedder's own context (GLES 2 on a pbuffer of the same display) */
    EGLDisplay dpy = eglGetPlatformDisplayEXT(EGL_PLATFORM_SURFACELESS_MESA, EGL_DEFAULT_DISPLAY, NULL);
    EGLConfig cfg;
    EGLint ncfg = 0;
    static const EGLint cattr[] = {EGL_SURFACE_TYPE, EGL_PBUFFER_BIT, EGL_RENDERABLE_TYPE, EGL_OPENGL_ES2_BIT,
                                   EGL_NONE};
    static const EGLint sattr[] = {EGL_WIDTH, 16, EGL_HEIGHT, 16, EGL_NONE};
    static const EGLint xattr[] = {EGL_CONTEXT_CLIENT_VERSION, 2, EGL_NONE};
    int have = dpy != EGL_NO_DISPLAY && eglInitialize(dpy, NULL, NULL) &&
               eglChooseConfig(dpy, cattr, &cfg, 1, &ncfg) && ncfg == 1 && eglBindAPI(EGL_OPENGL_ES_API);
    EGLSurface surf = have ? eglCreatePbufferSurface(dpy, cfg, sattr) : EGL_NO_SURFACE;
    EGLContext ctx = surf != EGL_NO_SURFACE ? eglCreateContext(dpy, cfg, EGL_NO_CONTEXT, xattr) : EGL_NO_CONTEXT;
    CHECK(ctx != EGL_NO_CONTEXT && eglMakeCurrent(dpy, surf, surf, ctx), "the embedder's own EGL context");
    const char *step[3] = {"create", "render", "destroy"};
    dsp_renderer *c = NULL;
    for (int k = 0; k < 3 && ctx != EGL_NO_CONTEXT; k++) {
        if (k == 0) dsp_renderer_create(&(dsp_renderer_desc){.backend = DSP_BACKEND_GL}, &c, NULL, 0);
        if (k == 1) CHECK(c && dsp_render(c, &s, out) == DSP_OK && !memcmp(out, truth_gl, FRAME), "render");
        if (k == 2) dsp_renderer_destroy(c);
        CHECK(eglGetCurrentContext() == ctx && eglGetCurrentDisplay() == dpy &&
                  eglGetCurrentSurface(EGL_DRAW) == surf && eglGetCurrentSurface(EGL_READ) == surf &&
                  eglQueryAPI() == EGL_OPENGL_ES_API,
              "the caller's context is not current after %s", step[k]);
    }
    if (ctx != EGL_NO_CONTEXT) {
        eglMakeCurrent(dpy, EGL_NO_SURFACE, EGL_NO_SURFACE, EGL_NO_CONTEXT);
        eglDestroyContext(dpy, ctx);
        eglDestroySurface(dpy, surf);
    }
    /* with nothing current before, nothing is current after */
    dsp_renderer_create(&(dsp_renderer_desc){.backend = DSP_BACKEND_GL}, &c, NULL, 0);
    if (c) dsp_render(c, &s, out);
    CHECK(eglGetCurrentContext() == EGL_NO_CONTEXT, "a GL renderer left its context current");
    dsp_renderer_destroy(c);
    free(out);
    free(truth_gl);
}

#endif

/* A height map reduced to its luma (dsp_image_to_height) renders and bakes
 * what the RGBA map does, byte for byte, and a mesh displaces alike; it is
 * refused as a logo. */
/* Whether scenes a and b bake (desc d) to the same bytes: 1, 0, or -1 when
 * a bake failed (err says why). */
static int same_bakes(const dsp_scene *a, const dsp_scene *b, const dsp_bake_desc *d, char *err, size_t n)
{
    char dir[] = "/tmp/dsp-embed-XXXXXX", pa[64], pb[64];
    if (!mkdtemp(dir)) return snprintf(err, n, "mkdtemp failed"), -1;
    snprintf(pa, sizeof pa, "%s/a.ply", dir);
    snprintf(pb, sizeof pb, "%s/b.ply", dir);
    int same = -1;
    if (dsp_bake_grid(a, d, pa, NULL, err, n) == DSP_OK && dsp_bake_grid(b, d, pb, NULL, err, n) == DSP_OK) {
        FILE *x = fopen(pa, "rb"), *y = fopen(pb, "rb");
        same = x && y;
        for (int c1 = 0, c2 = 0; same && c1 != EOF;) { c1 = fgetc(x); c2 = fgetc(y); same = c1 == c2; }
        if (x) fclose(x);
        if (y) fclose(y);
    }
    unlink(pa);
    unlink(pb);
    rmdir(dir);
    return same;
}

/* A unit quad with uv, subdivided 3 times and displaced by height. */
static dsp_result displace_quad(const dsp_image *height, dsp_mesh *out, char *err, size_t n)
{
    float pos[12] = {-1, -1, 0, 1, -1, 0, 1, 1, 0, -1, 1, 0}, nrm[12] = {0, 0, 1, 0, 0, 1, 0, 0, 1, 0, 0, 1};
    float uv[8] = {0, 1, 1, 1, 1, 0, 0, 0};
    uint32_t idx[6] = {0, 1, 2, 0, 2, 3};
    dsp_mesh quad = {4, 2, pos, nrm, uv, idx};
    return dsp_mesh_displace(&quad, 3, height, 0.3f, 0, out, err, n);
}

static void test_height_only(void)
{
    dsp_image rgba = noise(61, 37, 5), luma = noise(61, 37, 5);
    for (int i = 0; i < 61 * 37; i++) { rgba.rgba[4 * i] *= 0.7f; luma.rgba[4 * i] *= 0.7f; }   /* R apart from G, B */
    CHECK(dsp_image_to_height(&luma) == DSP_OK && luma.channels == 1, "to_height");
    dsp_scene a = {.width = W, .height = H, .height_map = &rgba, .strength = 0.3f, .time = 0.9f}, b = a;
    b.height_map = &luma;
    uint8_t *fa = fresh_frame(DSP_BACKEND_CPU, &a), *fb = fresh_frame(DSP_BACKEND_CPU, &b);
    CHECK(!memcmp(fa, fb, FRAME), "a luma-only height map renders differently");
    free(fa);
    free(fb);
    char err[256];
    dsp_bake_desc d = {.max_error = 0.01f};
    int same = same_bakes(&a, &b, &d, err, sizeof err);
    CHECK(same >= 0, "bake: %s", err);
    CHECK(same, "a luma-only height map bakes differently");
    dsp_mesh ma, mb;
    CHECK(displace_quad(&rgba, &ma, err, sizeof err) == DSP_OK && displace_quad(&luma, &mb, err, sizeof err) == DSP_OK &&
              ma.nverts == mb.nverts,
          "mesh displace: %s", err);
    double worst = 0;
    for (uint32_t k = 0; k < 3 * ma.nverts && ma.nverts == mb.nverts; k++) worst = fmax(worst, fabs(ma.pos[k] - mb.pos[k]));
    CHECK(worst < 1e-6, "a luma-only height map displaces a mesh %g apart", worst);
    dsp_mesh_free(&ma);
    dsp_mesh_free(&mb);
    dsp_scene c = {.logo = &luma};
    CHECK(dsp_scene_check(&c, err, sizeof err) == DSP_ERR_INVALID_ARG && strstr(err, "logo"), "a 1-channel logo: %s", err);
    free(rgba.rgba);
    free(luma.rgba);
}

/* dsp_scene_check refuses each bad field, naming it; its neighbours pass. */
static void test_scene_check(void)
{
    const struct { dsp_scene s; const char *field; } bad[] = {
        {{.fov_deg = 180}, "fov"},          {{.fov_deg = 179.999999f}, "fov"},   /* the float 180 */
        {{.fov_deg = 0.0009f}, "fov"},      {{.fov_deg = -60}, "fov"},
        {{.near_plane = -1}, "near"},       {{.near_plane = 2, .far_plane = 2}, "far"},
        {{.strength = NAN}, "strength"},    {{.alpha_cutoff = 1.5f}, "cutoff"},
        {{.samples = 3}, "samples"},        {{.width = 20000, .height = 10}, "size"},
        {{.grid_x = 1, .grid_y = 9}, "grid"},
    };
    const dsp_scene good[] = {{.fov_deg = 179.9f}, {.fov_deg = 0.001f}, {.alpha_cutoff = 1}, {.samples = 16}};
    char err[256];
    for (size_t k = 0; k < sizeof bad / sizeof *bad; k++) {
        err[0] = 0;
        dsp_result e = dsp_scene_check(&bad[k].s, err, sizeof err);
        CHECK(e == DSP_ERR_INVALID_ARG && strstr(err, bad[k].field), "bad %s accepted or unnamed: %s (%s)",
              bad[k].field, dsp_result_str(e), err);
    }
    for (size_t k = 0; k < sizeof good / sizeof *good; k++)
        CHECK(dsp_scene_check(&good[k], err, sizeof err) == DSP_OK, "good scene %zu refused: %s", k, err);
}

static void test_errors(void)
{
    dsp_renderer *r = NULL;
    char err[256] = "";
    CHECK(dsp_renderer_create(&(dsp_renderer_desc){.threads = 999}, &r, err, sizeof err) == DSP_ERR_INVALID_ARG &&
              !r && strstr(err, "threads"),
          "threads 999: %s", err);
    float *env = NULL, mono[64] = {0};
    int frames = -1;
    CHECK(dsp_bass_envelope(mono, 64, 0.0, 30, &env, &frames, err, sizeof err) == DSP_ERR_INVALID_ARG && !env &&
              frames == 0 && strstr(err, "rate"),
          "bass envelope at 0 Hz: %s", err);
    CHECK(dsp_bass_envelope(mono, 64, 8000, 30, &env, &frames, err, sizeof err) == DSP_OK && env && frames == 1,
          "bass envelope of 64 samples: %d frames", frames);
    free(env);
    CHECK(DSP_VERSION_MAJOR * 10000 + DSP_VERSION_MINOR * 100 + DSP_VERSION_PATCH > 0 &&
              !strcmp(dsp_version(), DSP_VERSION_STRING),
          "version %s against the header's %s", dsp_version(), DSP_VERSION_STRING);
}

/* A height map in 16-bit samples (displace.h's formula) renders, bakes and
 * displaces a mesh to the bytes of the floats that formula gives. */
static void test_samples16(void)
{
    enum { MW = 53, MH = 41 };
    dsp_image s16 = {.width = MW, .height = MH, .channels = 1, .samples16 = malloc(sizeof(uint16_t) * MW * MH),
                     .sample_lo = 1000.0f, .sample_k = 1.0f / 60000.0f};
    dsp_image f32 = {.width = MW, .height = MH, .channels = 1, .rgba = malloc(sizeof(float) * MW * MH)};
    unsigned seed = 9;
    for (int i = 0; i < MW * MH; i++) {
        seed = seed * 1664525u + 1013904223u;
        s16.samples16[i] = (uint16_t)(1000 + (seed >> 16) % 60000);
        f32.rgba[i] = ((float)s16.samples16[i] - s16.sample_lo) * s16.sample_k;
    }
    dsp_scene a = {.width = W, .height = H, .height_map = &s16, .strength = 0.3f, .time = 0.9f}, b = a;
    b.height_map = &f32;
    uint8_t *fa = fresh_frame(DSP_BACKEND_CPU, &a), *fb = fresh_frame(DSP_BACKEND_CPU, &b);
    CHECK(fa && fb && !memcmp(fa, fb, FRAME), "a height map in 16-bit samples renders differently");
    free(fa);
    free(fb);
    char err[256];
    for (int k = 0; k < 2; k++) {   /* the lean mesh, then the full grid */
        dsp_bake_desc d = {.max_error = k ? 0.0f : 0.01f};
        int same = same_bakes(&a, &b, &d, err, sizeof err);
        CHECK(same >= 0, "bake: %s", err);
        CHECK(same, "a height map in 16-bit samples bakes differently (%s)", k ? "grid" : "lean");
    }
    dsp_mesh ma, mb;
    CHECK(displace_quad(&s16, &ma, err, sizeof err) == DSP_OK && displace_quad(&f32, &mb, err, sizeof err) == DSP_OK &&
              ma.nverts == mb.nverts && !memcmp(ma.pos, mb.pos, sizeof(float) * 3 * ma.nverts),
          "a height map in 16-bit samples displaces a mesh differently: %s", err);
    dsp_mesh_free(&ma);
    dsp_mesh_free(&mb);
    dsp_scene c = {.logo = &s16};   /* samples are a height map's alone */
    CHECK(dsp_scene_check(&c, err, sizeof err) == DSP_ERR_INVALID_ARG && strstr(err, "16-bit"), "a 16-bit logo: %s", err);
    dsp_image_free(&s16);
    dsp_image_free(&f32);
}

int main(int argc, char **argv)
{
    int cpu_only = argc > 1 && !strcmp(argv[1], "cpu");
    test_errors();
    test_scene_check();
    test_height_only();
    test_samples16();
    test_fresh(DSP_BACKEND_CPU, "cpu");
    test_threads();
#ifdef DSP_TEST_EGL
    if (!cpu_only) {
        if (gl_available()) {
            test_fresh(DSP_BACKEND_GL, "gl");
            test_gl_coexists();
        } else {
            CHECK(!getenv("DSP_REQUIRE_GL"), "DSP_REQUIRE_GL is set and there is no GL context");
        }
    }
#else
    (void)cpu_only;
    CHECK(!getenv("DSP_REQUIRE_GL"), "DSP_REQUIRE_GL is set and this build has no GL backend");
#endif
    return check_report("test_embed");
}
