/* builtin.c - the built-in default scene (SPEC 1: the implementation's own
 * choice), made procedurally on first use:
 *   height 256x256  a round medallion: bevelled rim, raised field, the word
 *                   DISPLACE embossed across it;
 *   logo   256x256  the medallion's soft-edged disc as alpha; decal 0 on the
 *                   letters and rim (full colour), rays of 1 in the field;
 *   env    512x256  equirectangular HDR: dusk sky, sun, soft boxes and a
 *                   checkered floor, so reflections and relief read.
 * Nothing here is part of the SPEC math; comparisons always pass files. */
#include <math.h>
#include <pthread.h>
#include <stdlib.h>
#include <string.h>

#include "core/content_key.h"
#include "core/mathx.h"
#include "scene.h"

#define SIDE DSP__BUILTIN_SIDE

static const char *const glyphs[8][7] = {
    {"11110", "10001", "10001", "10001", "10001", "10001", "11110"},  /* D */
    {"11111", "00100", "00100", "00100", "00100", "00100", "11111"},  /* I */
    {"01111", "10000", "10000", "01110", "00001", "00001", "11110"},  /* S */
    {"11110", "10001", "10001", "11110", "10000", "10000", "10000"},  /* P */
    {"10000", "10000", "10000", "10000", "10000", "10000", "11111"},  /* L */
    {"01110", "10001", "10001", "11111", "10001", "10001", "10001"},  /* A */
    {"01111", "10000", "10000", "10000", "10000", "10000", "01111"},  /* C */
    {"11111", "10000", "10000", "11110", "10000", "10000", "11111"},  /* E */
};

static float smoothstep(float a, float b, float x)
{
    float t = (x - a) / (b - a);
    t = t < 0 ? 0 : (t > 1 ? 1 : t);
    return t * t * (3 - 2 * t);
}

/* The lettering as a soft 0..1 mask: 4-pixel cells, box-blurred twice. */
static void lettering(float *mask)
{
    enum { CELL = 4, COLS = 8 * 6 - 1 };
    int x0 = (SIDE - COLS * CELL) / 2, y0 = (SIDE - 7 * CELL) / 2;
    float *tmp = calloc(SIDE * SIDE, sizeof *tmp);
    memset(mask, 0, SIDE * SIDE * sizeof *mask);
    for (int y = 0; y < 7 * CELL; y++)
        for (int x = 0; x < COLS * CELL; x++) {
            int col = x / CELL, letter = col / 6, gx = col % 6;
            if (gx < 5 && glyphs[letter][y / CELL][gx] == '1') mask[(y0 + y) * SIDE + x0 + x] = 1.0f;
        }
    if (!tmp) return;
    for (int pass = 0; pass < 6; pass++) {   /* separable blur, radius 1, x then y */
        float *src = pass % 2 ? tmp : mask, *dst = pass % 2 ? mask : tmp;
        int dx = pass % 2 ? 0 : 1, dy = pass % 2 ? 1 : 0;
        for (int y = 0; y < SIDE; y++)
            for (int x = 0; x < SIDE; x++) {
                float s = 0;
                for (int k = -1; k <= 1; k++) {
                    int xx = x + k * dx, yy = y + k * dy;
                    if (xx >= 0 && xx < SIDE && yy >= 0 && yy < SIDE) s += src[yy * SIDE + xx];
                }
                dst[y * SIDE + x] = s / 3.0f;
            }
    }
    free(tmp);
}

static dsp_image height_img, logo_img, env_img;

static void make_height_and_logo(void)
{
    float *letters = malloc(SIDE * SIDE * sizeof *letters);
    height_img.rgba = malloc(SIDE * SIDE * 4 * sizeof(float));
    logo_img.rgba = malloc(SIDE * SIDE * 4 * sizeof(float));
    if (!letters || !height_img.rgba || !logo_img.rgba) {
        free(letters); free(height_img.rgba); free(logo_img.rgba);
        height_img.rgba = logo_img.rgba = NULL;
        return;
    }
    lettering(letters);
    for (int y = 0; y < SIDE; y++)
        for (int x = 0; x < SIDE; x++) {
            float dx = x - 127.5f, dy = y - 127.5f, r = sqrtf(dx * dx + dy * dy);
            float theta = atan2f(dy, dx), l = letters[y * SIDE + x];
            float disc = 1.0f - smoothstep(117.0f, 123.0f, r);
            float rim = smoothstep(100.0f, 106.0f, r) * (1.0f - smoothstep(112.0f, 119.0f, r));
            float dome = 0.30f + 0.10f * (1.0f - (r / 100.0f) * (r / 100.0f));   /* a low dome */
            float h = disc * (r < 100.0f ? dome : 0.30f) + 0.45f * rim + 0.55f * l;
            float *hp = height_img.rgba + (y * SIDE + x) * 4;
            hp[0] = hp[1] = hp[2] = h;
            hp[3] = 1.0f;
            float rays = smoothstep(-0.3f, 0.3f, sinf(theta * 12.0f)) * (r < 100.0f);
            float decal = rays * (1.0f - l) * (1.0f - rim) * 0.85f;
            float *lp = logo_img.rgba + (y * SIDE + x) * 4;
            lp[0] = decal; lp[1] = decal; lp[2] = decal * 0.7f;
            lp[3] = disc;
        }
    free(letters);
    height_img.width = height_img.height = SIDE;
    logo_img.width = logo_img.height = SIDE;
}

/* A soft-edged rectangle in (azimuth, elevation), 1 inside. */
static float box(float az, float el, float az0, float el0, float half_az, float half_el)
{
    float da = fabsf(remainderf(az - az0, 2.0f * DSP_PI)), de = fabsf(el - el0);
    return (1.0f - smoothstep(half_az * 0.8f, half_az, da)) * (1.0f - smoothstep(half_el * 0.7f, half_el, de));
}

/* Radiance of the built-in environment in direction d (unit): a dusk sky
 * over a warm floor, a sun, and studio soft boxes, several of them low
 * behind the default camera where the plate's reflections look. */
static vec3 env_radiance(vec3 d)
{
    float el = asinf(d.y < -1 ? -1 : (d.y > 1 ? 1 : d.y)), az = atan2f(d.x, -d.z);
    vec3 c;
    if (d.y >= 0.0f) {
        float t = powf(d.y, 0.45f);
        c = v3_add(v3_scale(v3(1.5f, 0.95f, 0.60f), 1 - t), v3_scale(v3(0.08f, 0.16f, 0.45f), t));
    } else {
        float t = powf(-d.y, 0.6f);
        c = v3_add(v3_scale(v3(0.55f, 0.40f, 0.28f), 1 - t), v3_scale(v3(0.05f, 0.04f, 0.035f), t));
    }
    vec3 sun = v3_normalize(v3(0.45f, 0.35f, 0.82f));
    float cs = v3_dot(d, sun);
    c = v3_add(c, v3_scale(v3(40.0f, 34.0f, 26.0f), smoothstep(0.9985f, 0.9992f, cs)));
    c = v3_add(c, v3_scale(v3(1.0f, 0.75f, 0.5f), powf(cs > 0 ? cs : 0, 48.0f)));
    static const float boxes[][5] = {
        /* azimuth, elevation, half widths, brightness */
        {DSP_PI, -0.55f, 0.50f, 0.08f, 1.2f},  {DSP_PI, -0.85f, 0.35f, 0.06f, 1.0f},
        {2.3f, -0.30f, 0.18f, 0.25f, 4.0f},    {-2.3f, -0.30f, 0.18f, 0.25f, 4.0f},
        {0.0f, 0.30f, 0.60f, 0.12f, 3.0f},     {1.4f, 0.20f, 0.15f, 0.35f, 2.5f},
        {-1.4f, 0.20f, 0.15f, 0.35f, 2.5f}};
    for (size_t i = 0; i < sizeof boxes / sizeof *boxes; i++) {
        float k = box(az, el, boxes[i][0], boxes[i][1], boxes[i][2], boxes[i][3]) * boxes[i][4];
        c = v3_add(c, v3(k, k, k * 1.05f));
    }
    return c;
}

static void make_env(void)
{
    enum { W = 512, H = 256 };
    env_img.rgba = malloc(W * H * 4 * sizeof(float));
    if (!env_img.rgba) return;
    for (int y = 0; y < H; y++)
        for (int x = 0; x < W; x++) {
            /* inverse of SPEC 7: s -> azimuth atan2(x, -z), t -> polar angle */
            float phi = ((x + 0.5f) / W - 0.5f) * 2.0f * DSP_PI, th = (y + 0.5f) / H * DSP_PI;
            vec3 d = v3(sinf(th) * sinf(phi), cosf(th), -sinf(th) * cosf(phi));
            vec3 c = env_radiance(d);
            float *p = env_img.rgba + (y * W + x) * 4;
            p[0] = c.x; p[1] = c.y; p[2] = c.z; p[3] = 1.0f;
        }
    env_img.width = W;
    env_img.height = H;
}

/* Made on first use, each only when asked for (a bake needs no environment). */
static pthread_once_t surface_once = PTHREAD_ONCE_INIT, env_once = PTHREAD_ONCE_INIT;

const dsp_image *dsp_builtin_height(void)
{
    pthread_once(&surface_once, make_height_and_logo);
    return height_img.rgba ? &height_img : NULL;
}
const dsp_image *dsp_builtin_logo(void)
{
    pthread_once(&surface_once, make_height_and_logo);
    return logo_img.rgba ? &logo_img : NULL;
}
const dsp_image *dsp_builtin_env(void) { pthread_once(&env_once, make_env); return env_img.rgba ? &env_img : NULL; }

/* The built-ins never change once made: their content keys are taken once
 * (each after its own pthread_once, so the key is of the finished image). */
static uint64_t height_key, logo_key, env_key;
static pthread_once_t surface_key_once = PTHREAD_ONCE_INIT, env_key_once = PTHREAD_ONCE_INIT;
static void key_surface(void) { height_key = dsp__image_key(&height_img); logo_key = dsp__image_key(&logo_img); }
static void key_env(void) { env_key = dsp__image_key(&env_img); }

uint64_t dsp__asset_key(const dsp_image *img)
{
    if (img && (img == &height_img || img == &logo_img)) {
        pthread_once(&surface_key_once, key_surface);
        return img == &height_img ? height_key : logo_key;
    }
    if (img && img == &env_img) {
        pthread_once(&env_key_once, key_env);
        return env_key;
    }
    return dsp__image_key(img);
}
