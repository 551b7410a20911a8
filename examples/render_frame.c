/* render_frame.c - one frame of the effect to a PNG, every result checked.
 *
 *     render_frame OUT.png [LOGO.png]
 *
 * The built-in scene at 640 x 480, time 1 s (the camera follows its path);
 * with LOGO.png, that image is the decal and mask. The same frame as
 * `displace render --size 640x480 --time 1 [--logo LOGO.png] -o OUT.png`. */
#include <displace.h>
#include <stdio.h>
#include <stdlib.h>

int main(int argc, char **argv)
{
    if (argc < 2) {
        fprintf(stderr, "usage: %s OUT.png [LOGO.png]\n", argv[0]);
        return 2;
    }
    char err[256];
    dsp_image logo = {0};
    dsp_scene scene = {.time = 1.0f, .width = 640, .height = 480};   /* zero fields: the SPEC defaults */
    if (argc > 2) {
        if (dsp_image_load(argv[2], &logo, err, sizeof err) != DSP_OK) {
            fprintf(stderr, "%s\n", err);
            return 1;
        }
        scene.logo = &logo;                                            /* borrowed, not copied */
    }
    dsp_renderer *r;
    dsp_result res = dsp_renderer_create(&(dsp_renderer_desc){.threads = 0}, &r, err, sizeof err);   /* 0: all CPUs */
    if (res != DSP_OK) {
        fprintf(stderr, "renderer: %s\n", err);
        dsp_image_free(&logo);
        return 1;
    }
    uint8_t *rgba = malloc((size_t)scene.width * scene.height * 4);    /* the caller's buffer */
    res = rgba ? dsp_render(r, &scene, rgba) : DSP_ERR_NOMEM;
    if (res == DSP_OK) res = dsp_write_png(argv[1], rgba, scene.width, scene.height, err, sizeof err);
    else snprintf(err, sizeof err, "render: %s", dsp_result_str(res));
    if (res != DSP_OK) fprintf(stderr, "%s\n", err);
    free(rgba);
    dsp_renderer_destroy(r);
    dsp_image_free(&logo);
    return res == DSP_OK ? 0 : 1;
}
