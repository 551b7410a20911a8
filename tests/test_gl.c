/* test_gl.c - the OpenGL backend against the CPU backend, to the SPEC
 * section 8 tolerances, on scenes like the reference test's: rotations,
 * strengths, 16-bit and non-square maps, a grid unlike the map, cube maps
 * (cross and strip), every background, near clipping, a mesh, and one
 * renderer through them all, so what it keeps between frames is checked. Without a GL
 * 3.3 context it skips (exit 77), unless DSP_REQUIRE_GL is set (CI). */
#include <stdlib.h>
#include <string.h>

#include "check.h"
#include "reference.h"
#include "scenes.h"

static dsp_renderer *cpu, *gl;

static void compare(const char *name, dsp_scene s)
{
    if (!s.width) { s.width = 256; s.height = 160; }
    size_t n = (size_t)s.width * s.height * 4;
    uint8_t *a = malloc(n), *b = malloc(n);
    dsp_result ra = dsp_render(cpu, &s, a), rb = dsp_render(gl, &s, b);
    CHECK(ra == DSP_OK && rb == DSP_OK, "%s: cpu %s, gl %s", name, dsp_result_str(ra), dsp_result_str(rb));
    double psnr, within;
    ref_compare(a, b, s.width, s.height, &psnr, &within);
    printf("%-28s PSNR %6.2f dB, %.4f%% within 2/255\n", name, psnr, within * 100);
    CHECK(psnr >= 40.0, "%s: PSNR %.2f dB below 40", name, psnr);
    CHECK(within >= 0.995, "%s: only %.4f%% of pixels within 2/255", name, within * 100);
    long differ = 0;   /* the scene must show something: not all background */
    for (long p = 0; p < (long)s.width * s.height; p++) differ += memcmp(b + p * 4, b, 3) != 0;
    CHECK(differ > s.width * s.height / 20, "%s: image is nearly uniform", name);
    const char *dump = getenv("DSP_TEST_DUMP");
    if (dump) {
        char path[1024];
        snprintf(path, sizeof path, "%s/gl-%s.png", dump, name);
        dsp_write_png(path, b, s.width, s.height, NULL, 0);
    }
    free(a);
    free(b);
}

int main(void)
{
    dsp_result e = dsp_renderer_create(&(dsp_renderer_desc){.backend = DSP_BACKEND_GL}, &gl, NULL, 0);
    if (e != DSP_OK) {
        printf("SKIP: no OpenGL 3.3 context (%s)\n", dsp_result_str(e));
        return getenv("DSP_REQUIRE_GL") ? 1 : 77;
    }
    CHECK(dsp_renderer_backend(gl) == DSP_BACKEND_GL, "backend");
    dsp_renderer_create(&(dsp_renderer_desc){.threads = 2}, &cpu, NULL, 0);
    dsp_image cross = make_cube(48, 1), strip = make_cube(40, 0), earth = {0}, bricks = {0}, ferris = {0}, sky = {0};
    dsp_image dresden = {0};
    compare("builtin, t=0", (dsp_scene){0});
    compare("builtin, big strength", (dsp_scene){.time = 2.1f, .strength = 0.25f});
    compare("rotated, fresnel", (dsp_scene){.rotate_deg = {-20, 30, 15}, .time = 1.3f, .strength = 0.15f,
                                            .fresnel_bias = 0.1f, .fresnel_scale = 0.9f, .fresnel_power = 3});
    compare("grid 97x61, env yaw", (dsp_scene){.grid_x = 97, .grid_y = 61, .env_yaw = 75, .time = 0.4f});
    compare("back face", (dsp_scene){.rotate_deg = {0, 160, 0}});
    compare("cube cross, bg env", (dsp_scene){.env = &cross, .background = DSP_BACKGROUND_ENV, .time = 0.8f,
                                              .env_yaw = 30});
    compare("cube strip, rotated", (dsp_scene){.env = &strip, .background = DSP_BACKGROUND_ENV,
                                               .rotate_deg = {40, 20, 0}});
    /* every pixel-shader variant (background kind x environment layout) */
    compare("cube cross, colour bg", (dsp_scene){.env = &cross, .time = 1.1f});
    compare("near clipping", (dsp_scene){.eye = {0.25f, -0.3f, 0.22f}, .target = {0, 0.2f, 0},
                                         .fov_deg = 100, .near_plane = 0.2f, .strength = 0.2f});
    compare("cutoff 0.5, odd size", (dsp_scene){.alpha_cutoff = 0.5f, .width = 203, .height = 117});
    /* the triangles the mask leaves, made again for what changed alone:
     * the cutoff lowered (a high one leaves fewer), then the logo */
    dsp_image ramp = make_alpha_ramp(64);
    compare("alpha ramp, cutoff 0.7", (dsp_scene){.logo = &ramp, .alpha_cutoff = 0.7f, .time = 0.6f});
    compare("alpha ramp, cutoff 0.1", (dsp_scene){.logo = &ramp, .alpha_cutoff = 0.1f, .time = 0.6f});
    if (load_shared("decal-ferris.png", &ferris))
        compare("ferris logo, same grid", (dsp_scene){.logo = &ferris, .time = 0.6f});
    if (load_shared("height-earth-gebco-16bit.png", &earth) && load_shared("env-dresden-square-1k.hdr", &dresden))
        compare("16-bit earth, HDR env", (dsp_scene){.height_map = &earth, .env = &dresden, .grid_x = 180,
                                                     .grid_y = 120, .strength = 0.6f,
                                                     .midlevel = 0.45f, .background = DSP_BACKGROUND_ENV});
    if (load_shared("disp-bricks102-ambientcg.jpg", &bricks) && ferris.rgba)
        compare("bricks, ferris, cutoff", (dsp_scene){.height_map = &bricks, .logo = &ferris, .grid_x = 200,
                                                      .grid_y = 100, .alpha_cutoff = 0.5f, .strength = 0.08f,
                                                      .rotate_deg = {-20, 0, 0}});
    load_shared("env-daysky046a-ambientcg-1k.jpg", &sky);
    if (sky.rgba) {
        compare("background image", (dsp_scene){.background = DSP_BACKGROUND_IMAGE, .background_image = &sky,
                                                .width = 300, .height = 200, .time = 3.0f});
        compare("cube strip, background image", (dsp_scene){.env = &strip, .background = DSP_BACKGROUND_IMAGE,
                                                            .background_image = &sky, .time = 0.5f});
    }
    /* a mesh: the shared cube of the mesh tests, subdivided */
    dsp_mesh tri;
    memset(&tri, 0, sizeof tri);
    float pos[12] = {-1, -1, 0, 1, -1, 0, 1, 1, 0.3f, -1, 1, 0}, nrm[12] = {0, 0, 1, 0, 0, 1, 0, 0, 1, 0, 0, 1};
    float uv[8] = {0, 1, 1, 1, 1, 0, 0, 0};
    uint32_t idx[6] = {0, 1, 2, 0, 2, 3};
    tri = (dsp_mesh){.nverts = 4, .ntris = 2, .pos = pos, .nrm = nrm, .uv = uv, .idx = idx};
    compare("mesh, subdiv 4", (dsp_scene){.mesh = &tri, .subdiv = 4, .strength = 0.2f,
                                          .time = 0.7f, .background = DSP_BACKGROUND_ENV});
    compare("9 samples, cube bg, odd size", (dsp_scene){.samples = 9, .env = &cross, .width = 203, .height = 117,
                                                        .background = DSP_BACKGROUND_ENV, .time = 0.8f});
    if (earth.rgba && dresden.rgba)
        compare("16 samples, HDR env", (dsp_scene){.samples = 16, .height_map = &earth, .env = &dresden,
                                                   .width = 160, .height = 100, .grid_x = 180, .grid_y = 120,
                                                   .strength = 0.6f, .midlevel = 0.45f,
                                                   .background = DSP_BACKGROUND_ENV});
    dsp_image *all[] = {&ramp, &cross, &strip, &earth, &bricks, &ferris, &sky, &dresden};
    for (size_t i = 0; i < sizeof all / sizeof *all; i++) dsp_image_free(all[i]);
    dsp_renderer_destroy(gl);
    dsp_renderer_destroy(cpu);
    return check_report("test_gl");
}
