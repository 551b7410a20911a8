/* own_buffers.c - a height map made in memory, no file: the image is the
 * caller's buffer, borrowed by the scene for the call.
 *
 *     own_buffers OUT.png HEIGHT.png
 *
 * Renders rings of heights on a 128 x 128 grid to OUT.png, and writes the
 * height map itself to HEIGHT.png (its values are multiples of 1/255, so
 * `displace render --height HEIGHT.png --size 320x240` gives OUT.png again). */
#include <displace.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>

enum { SIDE = 128 };

int main(int argc, char **argv)
{
    if (argc != 3) {
        fprintf(stderr, "usage: %s OUT.png HEIGHT.png\n", argv[0]);
        return 2;
    }
    float *texels = malloc(sizeof(float) * 4 * SIDE * SIDE);
    uint8_t *grey = malloc(4 * SIDE * SIDE), *rgba = malloc(320 * 240 * 4);
    if (!texels || !grey || !rgba) { fprintf(stderr, "out of memory\n"); return 1; }
    for (int y = 0; y < SIDE; y++)
        for (int x = 0; x < SIDE; x++) {
            double r = hypot(x - 63.5, y - 63.5);
            int k = (int)lround(127.5 + 127.5 * cos(r * 0.3));    /* 0 .. 255 */
            float *t = texels + 4 * (y * SIDE + x);
            t[0] = t[1] = t[2] = (float)k * (1.0f / 255.0f);      /* as a PNG loader reads it back */
            t[3] = 1.0f;
            uint8_t *g = grey + 4 * (y * SIDE + x);
            g[0] = g[1] = g[2] = (uint8_t)k;
            g[3] = 255;
        }
    dsp_image height = {.width = SIDE, .height = SIDE, .rgba = texels};   /* ours, borrowed */
    dsp_scene scene = {.height_map = &height, .width = 320, .height = 240};
    char err[256] = "";
    dsp_renderer *r = NULL;
    dsp_result res = dsp_renderer_create(&(dsp_renderer_desc){0}, &r, err, sizeof err);
    if (res == DSP_OK) res = dsp_render(r, &scene, rgba);
    if (res == DSP_OK) res = dsp_write_png(argv[1], rgba, 320, 240, err, sizeof err);
    if (res == DSP_OK) res = dsp_write_png(argv[2], grey, SIDE, SIDE, err, sizeof err);
    if (res != DSP_OK) fprintf(stderr, "%s\n", err[0] ? err : dsp_result_str(res));
    dsp_renderer_destroy(r);
    free(texels); free(grey); free(rgba);
    return res == DSP_OK ? 0 : 1;
}
