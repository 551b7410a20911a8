/* scenes.c - see scenes.h. */
#include <stdio.h>
#include <stdlib.h>
#include <unistd.h>

#include "scenes.h"

dsp_image make_image(int w, int h, void (*fn)(int x, int y, int w, int h, float *rgba))
{
    dsp_image img = {.width = w, .height = h, .rgba = malloc(sizeof(float) * 4 * w * h)};
    for (int y = 0; y < h; y++)
        for (int x = 0; x < w; x++) fn(x, y, w, h, img.rgba + ((size_t)y * w + x) * 4);
    return img;
}

static void face_colour(int face, int x, int y, int s, float *p)
{
    static const float base[6][3] = {{1, 0.2f, 0.2f}, {0.2f, 1, 0.2f}, {0.2f, 0.2f, 1},
                                     {1, 1, 0.2f}, {0.2f, 1, 1}, {1, 0.2f, 1}};
    float gx = (float)x / (s - 1), gy = (float)y / (s - 1);
    int line = x % 8 == 0 || y % 8 == 0;
    for (int c = 0; c < 3; c++) p[c] = base[face][c] * (0.4f + 0.6f * (c == 0 ? gx : gy)) + (line ? 0.3f : 0);
    p[3] = 1;
}

dsp_image make_cube(int s, int cross)
{
    int w = cross ? 4 * s : s, h = cross ? 3 * s : 6 * s;
    dsp_image img = {.width = w, .height = h, .rgba = calloc((size_t)w * h * 4, sizeof(float))};
    static const int cell[6][2] = {{2, 1}, {0, 1}, {1, 0}, {1, 2}, {1, 1}, {3, 1}};
    for (int f = 0; f < 6; f++) {
        int ox = cross ? cell[f][0] * s : 0, oy = cross ? cell[f][1] * s : f * s;
        for (int y = 0; y < s; y++)
            for (int x = 0; x < s; x++) face_colour(f, x, y, s, img.rgba + ((size_t)(oy + y) * w + ox + x) * 4);
    }
    return img;
}

static void alpha_ramp(int x, int y, int w, int h, float *rgba)
{
    (void)y; (void)h;
    rgba[0] = rgba[1] = rgba[2] = 0.3f;
    rgba[3] = (float)x / (float)(w - 1);
}

dsp_image make_alpha_ramp(int s) { return make_image(s, s, alpha_ramp); }

int load_shared(const char *name, dsp_image *img)
{
    char path[1024], err[512];
    snprintf(path, sizeof path, "%s/%s", DSP_SHARED_DATA, name);
    if (access(path, R_OK) != 0) {   /* required: a missing file fails the test, never skips it */
        fprintf(stderr, "FAILED: %s not found (the tests need ../shared/data)\n", path);
        exit(1);
    }
    if (dsp_image_load(path, img, err, sizeof err) != DSP_OK) {
        fprintf(stderr, "FAILED: cannot load %s: %s\n", path, err);
        exit(1);
    }
    return 1;
}
