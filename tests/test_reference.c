/* test_reference.c - the fast renderer against the scalar reference renderer
 * of reference.c, to the SPEC section 8 tolerances, on scenes that cover
 * rotations, strengths, 16-bit and non-square maps, a grid unlike the map,
 * HDR and cube-map environments, back faces, near clipping and every kind of
 * background. */
#include <stdlib.h>
#include <string.h>

#include "check.h"
#include "reference.h"
#include "scenes.h"

static dsp_renderer *renderer;

/* floor: this scene's own PSNR bound, a few dB under what this build
 * measures on both kernels (48-96 dB, printed): the SPEC's 40 dB is the
 * contract, and a bug that costs a scene half its quality (a half-texel
 * shift took one from 93 to 46 dB) must not hide under it. */
static double compare_scene(const char *name, double floor, dsp_scene s, int quiet);
static void compare(const char *name, double floor, dsp_scene s) { compare_scene(name, floor, s, 0); }

/* Quiet: SPEC 8 alone (no content asked: the view may miss the quad),
 * printed only where it fails. Returns the PSNR. */
static double compare_scene(const char *name, double floor, dsp_scene s, int quiet)
{
    if (!s.height_map) s.height_map = dsp_builtin_height();
    if (!s.logo) s.logo = dsp_builtin_logo();
    if (!s.env) s.env = dsp_builtin_env();
    if (!s.width) { s.width = 256; s.height = 160; }
    uint8_t *fast = malloc((size_t)s.width * s.height * 4), *ref = malloc((size_t)s.width * s.height * 4);
    dsp_result r = dsp_render(renderer, &s, fast);
    CHECK(r == DSP_OK, "%s: render failed: %s", name, dsp_result_str(r));
    CHECK(ref_render(&s, ref) == 0, "%s: reference failed", name);
    double psnr, within;
    ref_compare(fast, ref, s.width, s.height, &psnr, &within);
    if (!quiet || psnr < floor || within < 0.995)
        printf("%-28s PSNR %6.2f dB, %.4f%% within 2/255\n", name, psnr, within * 100);
    CHECK(psnr >= 40.0, "%s: PSNR %.2f dB below 40", name, psnr);
    CHECK(psnr >= floor, "%s: PSNR %.2f dB below this scene's %.0f", name, psnr, floor);
    CHECK(within >= 0.995, "%s: only %.4f%% of pixels within 2/255", name, within * 100);
    const char *dump = getenv("DSP_TEST_DUMP");   /* a folder: write both images */
    if (dump) {
        char path[1024];
        snprintf(path, sizeof path, "%s/%s-fast.png", dump, name);
        dsp_write_png(path, fast, s.width, s.height, NULL, 0);
        snprintf(path, sizeof path, "%s/%s-ref.png", dump, name);
        dsp_write_png(path, ref, s.width, s.height, NULL, 0);
    }
    if (quiet) { free(fast); free(ref); return psnr; }
    /* The scene must show something: not all background. */
    long differ = 0;
    for (long p = 0; p < (long)s.width * s.height; p++)
        differ += memcmp(fast + p * 4, fast, 3) != 0;
    CHECK(differ > s.width * s.height / 20, "%s: image is nearly uniform", name);
    free(fast);
    free(ref);
    return psnr;
}

/* xorshift64: the same scenes on every run and machine */
static uint64_t sweep_state = 0x9e3779b97f4a7c15u;
static float uniform(float a, float b)
{
    sweep_state ^= sweep_state << 13;
    sweep_state ^= sweep_state >> 7;
    sweep_state ^= sweep_state << 17;
    return a + (b - a) * (float)((double)(sweep_state >> 11) / 9007199254740992.0);
}

/* n scenes with every SPEC parameter drawn at random (the views, the
 * surface, fresnel, material, clipping planes, backgrounds, environment
 * layouts and yaw, grids unlike the map, supersampling), against the
 * reference: scenes no one chose, as the checks from outside use. No alpha
 * cutoff: where the mask flips on an edge SPEC 8 allows any difference, and
 * on a small image a few such pixels take PSNR under 40 dB. */
static void sweep(int n, const dsp_image *cross, const dsp_image *strip, const dsp_image *ramp)
{
    double lowest = 1e9;
    for (int i = 0; i < n; i++) {
        dsp_scene s = {.height_map = dsp_builtin_height(), .logo = uniform(0, 1) < 0.3f ? ramp : dsp_builtin_logo()};
        float e = uniform(0, 1);
        s.env = e < 0.25f ? cross : e < 0.5f ? strip : dsp_builtin_env();
        s.width = 48 + (int)uniform(0, 160);
        s.height = 32 + (int)uniform(0, 120);
        s.time = uniform(0, 20);
        if (uniform(0, 1) < 0.5f) s.strength = uniform(0.001f, 0.4f);
        if (uniform(0, 1) < 0.3f) s.midlevel = uniform(0, 1);
        if (uniform(0, 1) < 0.4f) {
            s.fresnel_bias = uniform(0, 0.5f);
            s.fresnel_scale = uniform(0.1f, 2);
            s.fresnel_power = uniform(0.2f, 6);
        }
        if (uniform(0, 1) < 0.4f) s.rotate_deg = (dsp_vec3){uniform(-180, 180), uniform(-180, 180), uniform(-180, 180)};
        if (uniform(0, 1) < 0.3f) s.env_yaw = uniform(-360, 360);
        if (uniform(0, 1) < 0.3f) s.fov_deg = uniform(10, 150);
        if (uniform(0, 1) < 0.4f) s.eye = (dsp_vec3){uniform(-2, 2), uniform(-2, 2), uniform(-2, 2)};
        if (uniform(0, 1) < 0.3f) { s.grid_x = 2 + (int)uniform(0, 300); s.grid_y = 2 + (int)uniform(0, 300); }
        float b = uniform(0, 1);
        s.background = b < 0.3f ? DSP_BACKGROUND_ENV : b < 0.6f ? DSP_BACKGROUND_COLOR : DSP_BACKGROUND_DEFAULT;
        if (s.background == DSP_BACKGROUND_COLOR) s.background_color = (dsp_vec3){uniform(0, 1), uniform(0, 1), uniform(0, 1)};
        if (uniform(0, 1) < 0.2f) s.material = (dsp_vec3){uniform(0, 2), uniform(0, 2), uniform(0, 2)};
        if (uniform(0, 1) < 0.2f) {
            s.near_plane = uniform(0.01f, 1);
            s.far_plane = s.near_plane + uniform(0.5f, 5);
        }
        float k = uniform(0, 1);
        s.samples = k < 0.15f ? 4 : k < 0.25f ? 9 : 1;
        char name[64];
        snprintf(name, sizeof name, "random scene %d", i);
        double psnr = compare_scene(name, 40, s, 1);
        lowest = psnr < lowest ? psnr : lowest;
    }
    printf("%d random scenes: lowest PSNR %.2f dB\n", n, lowest);
}

int main(void)
{
    if (dsp_renderer_create(&(dsp_renderer_desc){.threads = 2}, &renderer, NULL, 0) != DSP_OK) return 1;
    dsp_image earth = {0}, bricks = {0}, ferris = {0}, dresden = {0}, beach = {0}, sky = {0};
    dsp_image cross = make_cube(48, 1), strip = make_cube(40, 0);

    compare("builtin, t=0", 75, (dsp_scene){0});
    compare("builtin, t=2.1, big strength", 75, (dsp_scene){.time = 2.1f, .strength = 0.25f});
    compare("rotated, fresnel", 45, (dsp_scene){.rotate_deg = {-20, 30, 15}, .time = 1.3f, .strength = 0.15f,
                                            .fresnel_bias = 0.1f, .fresnel_scale = 0.9f, .fresnel_power = 3});
    compare("grid 97x61, env yaw", 85, (dsp_scene){.grid_x = 97, .grid_y = 61, .env_yaw = 75, .time = 0.4f});
    compare("back face", 85, (dsp_scene){.rotate_deg = {0, 160, 0}, .background = DSP_BACKGROUND_COLOR,
                                     .background_color = {0.3f, 0.5f, 0.2f}});
    compare("cube cross, bg env", 75, (dsp_scene){.env = &cross, .background = DSP_BACKGROUND_ENV, .time = 0.8f,
                                              .env_yaw = 30});
    compare("cube strip, rotated", 80, (dsp_scene){.env = &strip, .background = DSP_BACKGROUND_ENV,
                                               .rotate_deg = {40, 20, 0}, .strength = 0.1f});
    compare("near clipping, wide fov", 80, (dsp_scene){.eye = {0.25f, -0.3f, 0.22f},
                                                   .target = {0.0f, 0.2f, 0.0f}, .fov_deg = 100, .near_plane = 0.2f,
                                                   .strength = 0.2f});
    compare("far clipping", 50, (dsp_scene){.eye = {0, -2.5f, 1.2f}, .far_plane = 2.6f,
                                        .near_plane = 1.0f});
    if (load_shared("height-earth-gebco-16bit.png", &earth) && load_shared("env-dresden-square-1k.hdr", &dresden))
        compare("16-bit earth, HDR env", 66, (dsp_scene){.height_map = &earth, .env = &dresden, .grid_x = 180,
                                                     .grid_y = 120, .strength = 0.6f,
                                                     .midlevel = 0.45f, .env_yaw = 40, .time = 0.6f,
                                                     .background = DSP_BACKGROUND_ENV});
    if (load_shared("disp-bricks102-ambientcg.jpg", &bricks) && load_shared("decal-ferris.png", &ferris) &&
        load_shared("env-spiaggia-di-mondello-1k-tonemapped.png", &beach))
        compare("bricks, ferris logo, cutoff", 77, (dsp_scene){.height_map = &bricks, .logo = &ferris, .env = &beach,
                                                           .grid_x = 200, .grid_y = 100, .alpha_cutoff = 0.5f,
                                                           .strength = 0.08f,
                                                           .rotate_deg = {-20, 0, 0}});
    if (load_shared("env-daysky046a-ambientcg-1k.jpg", &sky))
        compare("background image, 300x200", 72, (dsp_scene){.background = DSP_BACKGROUND_IMAGE,
                                                         .background_image = &sky, .width = 300, .height = 200,
                                                         .time = 3.0f, .material = {0.7f, 0.8f, 1.0f}});
    /* 0 as a value, where its bit says so: a flat quad, fresnel F = bias
     * (the reference reads the bits on its own); without the bits the same
     * zeros are the defaults. */
    compare("zeros as values", 75, (dsp_scene){.zero_is_value = DSP_ZERO_STRENGTH | DSP_ZERO_FRESNEL_SCALE,
                                               .fresnel_bias = 0.4f, .time = 0.9f, .width = 160, .height = 120});
    compare("zeros as defaults", 75, (dsp_scene){.fresnel_bias = 0.4f, .time = 0.9f, .width = 160, .height = 120});
    /* what the renderer keeps between frames (the mask's triangle classes)
     * made again for what changed alone: a lower cutoff, then a new logo */
    dsp_image ramp = make_alpha_ramp(64);
    compare("alpha ramp, cutoff 0.7", 45, (dsp_scene){.logo = &ramp, .alpha_cutoff = 0.7f, .time = 0.6f});
    compare("alpha ramp, cutoff 0.1", 45, (dsp_scene){.logo = &ramp, .alpha_cutoff = 0.1f, .time = 0.6f});
    compare("builtin logo, same grid", 60, (dsp_scene){.alpha_cutoff = 0.1f, .time = 0.6f});
    sweep(120, &cross, &strip, &ramp);
    dsp_image_free(&ramp);
    /* SPEC 10: the mean of k x k samples before clamping (the HDR scene's
     * highlights are over 1: clamping first gives another image). */
    compare("4 samples", 64, (dsp_scene){.samples = 4, .time = 2.1f, .strength = 0.25f});
    compare("9 samples, cube bg, odd size", 80, (dsp_scene){.samples = 9, .env = &cross, .width = 203, .height = 117,
                                                            .background = DSP_BACKGROUND_ENV, .time = 0.8f});
    if (earth.rgba && dresden.rgba)
        compare("16 samples, HDR env", 70, (dsp_scene){.samples = 16, .height_map = &earth, .env = &dresden,
                                                       .width = 160, .height = 100, .grid_x = 180, .grid_y = 120,
                                                       .strength = 0.6f, .midlevel = 0.45f,
                                                       .time = 0.6f, .background = DSP_BACKGROUND_ENV});
    if (sky.rgba)
        compare("4 samples, background image", 77, (dsp_scene){.samples = 4, .background = DSP_BACKGROUND_IMAGE,
                                                               .background_image = &sky, .width = 150, .height = 100,
                                                               .time = 3.0f});
    dsp_scene z, d;
    dsp_scene_resolve(&(dsp_scene){.zero_is_value = DSP_ZERO_ALL}, &z);
    dsp_scene_resolve(&(dsp_scene){0}, &d);
    CHECK(z.strength == 0 && z.fresnel_scale == 0 && z.material.y == 0 && z.eye.z == 0 && d.strength == 0.05f &&
              d.fresnel_scale == 1 && d.material.y == 0.98f && d.eye.z == 1.5f,
          "zero_is_value: zeros kept with their bits, defaults without");
    /* dsp_scene_resolve: the same scene with every default explicit renders
     * the same frame, bit for bit. */
    const dsp_scene plain[] = {{.time = 1.3f, .width = 96, .height = 64},
                               {.env = &cross, .background = DSP_BACKGROUND_ENV, .samples = 4, .width = 80, .height = 60},
                               {.grid_x = 33, .grid_y = 17, .rotate_deg = {10, 20, 0}, .width = 64, .height = 64}};
    for (size_t k = 0; k < sizeof plain / sizeof *plain; k++) {
        dsp_scene r;
        dsp_scene_resolve(&plain[k], &r);
        size_t bytes = (size_t)r.width * r.height * 4;
        uint8_t *a = malloc(bytes), *b = malloc(bytes);
        CHECK(r.zero_is_value == DSP_ZERO_ALL && r.fov_deg > 0 && r.grid_x > 0 && r.width == plain[k].width,
              "resolved scene %zu: defaults not explicit", k);
        CHECK(dsp_render(renderer, &plain[k], a) == DSP_OK && dsp_render(renderer, &r, b) == DSP_OK &&
                  !memcmp(a, b, bytes), "resolved scene %zu renders another frame", k);
        free(a);
        free(b);
    }
    dsp_image *all[] = {&earth, &bricks, &ferris, &dresden, &beach, &sky, &cross, &strip};
    for (size_t i = 0; i < sizeof all / sizeof *all; i++) dsp_image_free(all[i]);
    dsp_renderer_destroy(renderer);
    return check_report("test_reference");
}
