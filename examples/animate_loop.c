/* animate_loop.c - a loop of frames into numbered PNGs, one renderer for
 * all of them (it allocates once; every frame reuses the displaced grid),
 * the strength pulsing on a beat through the library's animation.
 *
 *     animate_loop DIR FRAMES
 *
 * Frame k is at t = k / 30 s: the same as `displace animate --size 320x240
 * --fps 30 --pulse 120 --duration FRAMES/30 -o DIR/%04d.png`. */
#include <displace.h>
#include <stdio.h>
#include <stdlib.h>

int main(int argc, char **argv)
{
    if (argc != 3 || atoi(argv[2]) < 1) {
        fprintf(stderr, "usage: %s DIR FRAMES\n", argv[0]);
        return 2;
    }
    int frames = atoi(argv[2]);
    dsp_renderer *r;
    char err[256] = "", path[4096];
    dsp_result res = dsp_renderer_create(&(dsp_renderer_desc){0}, &r, err, sizeof err);
    if (res != DSP_OK) {
        fprintf(stderr, "renderer: %s\n", err);
        return 1;
    }
    uint8_t *rgba = malloc(320 * 240 * 4);
    const dsp_animation anim = {.fps = 30, .pulse_bpm = 120, .duration = frames / 30.0};
    const dsp_scene base = {.width = 320, .height = 240};
    for (int k = 0; k < frames && res == DSP_OK && rgba; k++) {
        dsp_scene scene;
        dsp_animation_scene(&anim, &base, dsp_animation_time(&anim, k), &scene);
        res = dsp_render(r, &scene, rgba);
        snprintf(path, sizeof path, "%s/%04d.png", argv[1], k);
        if (res == DSP_OK) res = dsp_write_png(path, rgba, 320, 240, err, sizeof err);
    }
    if (!rgba) res = DSP_ERR_NOMEM;
    if (res != DSP_OK) fprintf(stderr, "%s\n", err[0] ? err : dsp_result_str(res));
    free(rgba);
    dsp_renderer_destroy(r);
    return res == DSP_OK ? 0 : 1;
}
