/* test_analytic.c - images whose colours follow from the SPEC formulas by
 * hand: a flat plate face-on in a constant environment (F constant through
 * bias with scale 0), the decal's full / half intensity, the alpha mask with
 * soft alpha over the background and the cutoff. */
#include <stdlib.h>
#include <string.h>

#include "check.h"
#include "scenes.h"

enum { W = 200, H = 200 };
static float logo_rgb[3] = {0.3f, 0.5f, 0.7f}, logo_alpha_top = 1, logo_alpha_bottom = 1;
static float logo_left_rgb = -1;   /* >= 0: left half uses this decal value */

static void const_env(int x, int y, int w, int h, float *p)
{
    (void)x; (void)y; (void)w; (void)h;
    p[0] = 0.4f; p[1] = 0.6f; p[2] = 0.8f; p[3] = 1;
}

static void flat(int x, int y, int w, int h, float *p)
{
    (void)x; (void)y; (void)w; (void)h;
    p[0] = p[1] = p[2] = 0.5f; p[3] = 1;
}

static void logo_fn(int x, int y, int w, int h, float *p)
{
    for (int c = 0; c < 3; c++) p[c] = (logo_left_rgb >= 0 && x < w / 2) ? logo_left_rgb : logo_rgb[c];
    p[3] = y < h / 2 ? logo_alpha_top : logo_alpha_bottom;
}

static int byte(double c) { return (int)floor((c < 0 ? 0 : c > 1 ? 1 : c) * 255 + 0.5); }

static uint8_t *render(dsp_scene *s, dsp_image *logo)
{
    static dsp_image env, hm;
    if (!env.rgba) { env = make_image(4, 2, const_env); hm = make_image(2, 2, flat); }
    *logo = make_image(64, 64, logo_fn);
    s->height_map = &hm; s->env = &env; s->logo = logo;
    s->width = W; s->height = H;
    s->eye = (dsp_vec3){0, 0, 2};
    s->fresnel_bias = 0.25f; s->fresnel_scale = 0; s->zero_is_value = DSP_ZERO_FRESNEL_SCALE;
    s->material = (dsp_vec3){0.9f, 0.8f, 0.7f};
    s->background = DSP_BACKGROUND_COLOR; s->background_color = (dsp_vec3){0.1f, 0.2f, 0.3f};
    uint8_t *rgba = malloc(W * H * 4);
    dsp_renderer *r;
    dsp_renderer_create(&(dsp_renderer_desc){.threads = 2}, &r, NULL, 0);
    CHECK(dsp_render(r, s, rgba) == DSP_OK, "render");
    dsp_renderer_destroy(r);
    dsp_image_free(logo);
    return rgba;
}

/* Counts pixels of the region (x0..x1, y0..y1) that differ from `want`. */
static int mismatches(const uint8_t *rgba, int x0, int y0, int x1, int y1, const int want[3])
{
    int bad = 0;
    for (int y = y0; y <= y1; y++)
        for (int x = x0; x <= x1; x++)
            for (int c = 0; c < 3; c++) bad += rgba[(y * W + x) * 4 + c] != want[c];
    return bad;
}

int main(void)
{
    const double m[3] = {0.9, 0.8, 0.7}, e[3] = {0.4, 0.6, 0.8}, bg[3] = {0.1, 0.2, 0.3}, F = 0.25;
    /* The quad spans [-1, 1]^2 at distance 2, fov 60: +-1 / (2 tan 30) of the
     * half height, so pixels within 70 of the centre are on it. */
    int c0 = W / 2 - 70, c1 = W / 2 + 69;
    dsp_scene s;
    dsp_image logo;

    /* Plate: shade = C1 + L (C2 - C1), C1 = F m + (1 - F) e m, all opaque. */
    memset(&s, 0, sizeof s);
    uint8_t *img = render(&s, &logo);
    int want[3], bgw[3];
    for (int c = 0; c < 3; c++) {
        double k1 = F * m[c] + (1 - F) * e[c] * m[c];
        want[c] = byte(k1 + logo_rgb[c] * (0.5 * k1 - k1));
        bgw[c] = byte(bg[c]);
    }
    CHECK(mismatches(img, c0, c0, c1, c1, want) == 0, "plate is not (%d %d %d)", want[0], want[1], want[2]);
    CHECK(mismatches(img, 0, 0, 10, 10, bgw) == 0, "corner is not the background");
    free(img);

    /* Decal: left half L = 1 (half intensity), right half L = 0 (full). */
    logo_left_rgb = 1.0f;
    memset(&s, 0, sizeof s);
    logo_rgb[0] = logo_rgb[1] = logo_rgb[2] = 0;
    img = render(&s, &logo);
    int full[3], half[3];
    for (int c = 0; c < 3; c++) {
        double k1 = F * m[c] + (1 - F) * e[c] * m[c];
        full[c] = byte(k1);
        half[c] = byte(0.5 * k1);
    }
    CHECK(mismatches(img, c0, c0, W / 2 - 3, c1, half) == 0, "left half is not C2 (%d %d %d)", half[0], half[1], half[2]);
    CHECK(mismatches(img, W / 2 + 2, c0, c1, c1, full) == 0, "right half is not C1 (%d %d %d)", full[0], full[1], full[2]);
    free(img);

    /* Mask: top alpha 0 (discarded at cutoff 0), bottom alpha 0.5 over bg. */
    logo_left_rgb = -1;
    logo_alpha_top = 0; logo_alpha_bottom = 0.5f;
    memset(&s, 0, sizeof s);
    img = render(&s, &logo);
    int soft[3];
    for (int c = 0; c < 3; c++) {
        double k1 = F * m[c] + (1 - F) * e[c] * m[c];
        soft[c] = byte(0.5 * k1 + 0.5 * bg[c]);
    }
    CHECK(mismatches(img, c0, c0, c1, H / 2 - 3, bgw) == 0, "masked top half shows the surface");
    CHECK(mismatches(img, c0, H / 2 + 2, c1, c1, soft) == 0, "soft bottom half is not (%d %d %d)", soft[0], soft[1], soft[2]);
    free(img);

    /* Cutoff 0.6 removes the alpha-0.5 half too. */
    memset(&s, 0, sizeof s);
    s.alpha_cutoff = 0.6f;
    img = render(&s, &logo);
    CHECK(mismatches(img, 0, 0, W - 1, H - 1, bgw) == 0, "cutoff 0.6 leaves fragments");
    free(img);
    return check_report("test_analytic");
}
