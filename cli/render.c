/* render.c - `displace render`: one frame of the effect to a PNG. With the
 * animation flags it renders the frame of `animate` at --time. */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <strings.h>

#include "anim.h"
#include "commands.h"

int cmd_render(int argc, char **argv)
{
    cli_options o;
    int rc = cli_parse(argc, argv, 2, CLI_RENDER, "render", &o);
    if (rc == -1) {
        printf("Usage: displace render [options] -o OUT.png\n\n"
               "Renders one frame of the displacement effect (SPEC.md) to an 8-bit RGB PNG.\n"
               "The file is written atomically: it appears complete or not at all.\n\n");
        cli_print_options(CLI_RENDER);
        return 0;
    }
    if (rc) return rc;
    if (!o.output) {
        fprintf(stderr, "displace render: -o OUT.png is required\n");
        return EXIT_USAGE;
    }
    const char *dot = strrchr(o.output, '.');
    if (strcmp(o.output, "-") && (!dot || strcasecmp(dot, ".png"))) {
        fprintf(stderr, "displace render: -o %s: render writes PNG: a .png name, or - for stdout\n", o.output);
        return EXIT_USAGE;
    }
    if ((rc = cli_prepare(&o, "render"))) {
        cli_options_free(&o);
        return rc;
    }
    dsp_scene scene;
    cli_anim_scene(&o.anim, &o.scene, o.scene.time, &scene);
    int w, h;
    dsp_scene_size(&scene, &w, &h);
    uint8_t *rgba = malloc((size_t)w * h * 4);
    dsp_renderer *r = cli_renderer(&o, o.threads, "render");
    if (!r) {
        free(rgba);
        cli_options_free(&o);
        return EXIT_FAIL;
    }
    dsp_result res = rgba ? dsp_render(r, &scene, rgba) : DSP_ERR_NOMEM;
    char err[512];
    if (res != DSP_OK) {
        fprintf(stderr, "displace render: %s\n", dsp_result_str(res));
        rc = EXIT_FAIL;
    } else {
        cli_anim_fade(&o.anim, scene.time, rgba, (size_t)w * h);
        if (dsp_write_png(o.output, rgba, w, h, err, sizeof err) != DSP_OK) {
            fprintf(stderr, "displace render: %s\n", err);
            rc = EXIT_FAIL;
        }
    }
    dsp_renderer_destroy(r);
    free(rgba);
    cli_options_free(&o);
    return rc;
}
