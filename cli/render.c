/* render.c - `displace render`: one frame of the effect to an image file,
 * its format by the name: 8-bit PNG from the renderer's bytes, or 16-bit
 * PNG, JPEG and OpenEXR from its floats (dsp_render_float). With the
 * animation flags it renders the frame of `animate` at --time. */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <strings.h>

#include "anim.h"
#include "commands.h"

static int has_ext(const char *path, const char *ext)
{
    const char *dot = strrchr(path, '.');
    return dot && !strcasecmp(dot, ext);
}

int cmd_render(int argc, char **argv)
{
    cli_options o;
    int rc = cli_parse(argc, argv, 2, CLI_RENDER, "render", &o);
    if (rc == -1) {
        printf("Usage: displace render [options] -o OUT.png|OUT.jpg|OUT.exr\n\n"
               "Renders one frame of the displacement effect (SPEC.md) to an image, its format by\n"
               "the name: PNG (8-bit RGB; - is PNG on stdout), JPEG, or OpenEXR (linear float\n"
               "RGB, the values before clamping and rounding: highlights over 1 are kept).\n"
               "The file is written atomically: it appears complete or not at all.\n\n");
        cli_print_options(CLI_RENDER);
        return 0;
    }
    if (rc) return rc;
    if (!o.output) {
        fprintf(stderr, "displace render: -o OUT.png is required\n");
        return EXIT_USAGE;
    }
    int png = !strcmp(o.output, "-") || has_ext(o.output, ".png");
    int jpeg = has_ext(o.output, ".jpg") || has_ext(o.output, ".jpeg"), exr = has_ext(o.output, ".exr");
    const char *misfit = !png && !jpeg && !exr            ? "render writes .png, .jpg, .jpeg or .exr (or - for PNG on stdout)"
                         : o.write.depth == 16 && !png   ? "--depth 16 is for PNG"
                         : o.write.quality && !jpeg       ? "--quality is for JPEG"
                                                          : NULL;
    if (misfit) {
        fprintf(stderr, "displace render: -o %s: %s\n", o.output, misfit);
        cli_options_free(&o);
        return EXIT_USAGE;
    }
    if ((rc = cli_prepare(&o, "render"))) {
        cli_options_free(&o);
        return rc;
    }
    dsp_scene scene;
    dsp_animation_scene(&o.anim, &o.scene, o.scene.time, &scene);
    int w, h;
    dsp_scene_size(&scene, &w, &h);
    const int bytes = png && o.write.depth != 16;
    void *px = cli_frame_alloc((size_t)w * h * 4 * (bytes ? 1 : sizeof(float)));
    dsp_renderer *r = cli_renderer(&o, o.threads, "render");
    if (!r) {
        free(px);
        cli_options_free(&o);
        return EXIT_FAIL;
    }
    dsp_result res = !px ? DSP_ERR_NOMEM : bytes ? dsp_render(r, &scene, px) : dsp_render_float(r, &scene, px);
    char err[512];
    if (res != DSP_OK) {
        fprintf(stderr, "displace render: %s\n", px ? dsp_renderer_error(r) : dsp_result_str(res));
        rc = EXIT_FAIL;
    } else {
        if (bytes) {
            dsp_animation_fade(&o.anim, scene.time, px, (size_t)w * h);
            res = dsp_write_png(o.output, px, w, h, err, sizeof err);
        } else {
            dsp_animation_fade_float(&o.anim, scene.time, px, (size_t)w * h);
            res = dsp_write_image(o.output, px, w, h, &o.write, err, sizeof err);
        }
        if (res != DSP_OK) {
            fprintf(stderr, "displace render: %s\n", err);
            rc = EXIT_FAIL;
        }
    }
    dsp_renderer_destroy(r);
    free(px);
    cli_options_free(&o);
    return rc;
}
