/* bake.c - `displace bake`: the displaced grid, or a subdivided and
 * displaced mesh, written as OBJ, binary PLY, binary STL or .glb. */
#include <math.h>
#include <stdio.h>
#include <string.h>
#include <strings.h>
#include <unistd.h>

#include "commands.h"
#include "options.h"

static void bar(void *user, double fraction)
{
    (void)user;
    enum { WIDTH = 30 };
    char b[WIDTH + 1];
    for (int i = 0; i < WIDTH; i++) b[i] = i < (int)(fraction * WIDTH) ? '#' : '.';
    b[WIDTH] = 0;
    fprintf(stderr, "\r[%s] %3.0f%% ", b, fraction * 100);
    if (fraction >= 1.0) fputc('\n', stderr);
}

int cmd_bake(int argc, char **argv)
{
    cli_options o;
    int rc = cli_parse(argc, argv, 2, CLI_BAKE, "bake", &o);
    if (rc == -1) {
        printf("Usage: displace bake [options] -o OUT.obj|OUT.ply|OUT.stl|OUT.glb\n\n"
               "Writes the displaced surface as a mesh: the quad grid of SPEC 3 (streamed row by row,\n"
               "grids up to 16384x16384), or with --mesh a mesh subdivided and displaced (SPEC 9).\n"
               "Indexed with normals and uv, except STL (triangles only). Written atomically.\n\n");
        cli_print_options(CLI_BAKE);
        return 0;
    }
    if (rc) return rc;
    if (!o.output) {
        fprintf(stderr, "displace bake: -o OUT.obj|.ply|.stl|.glb is required\n");
        return EXIT_USAGE;
    }
    const char *dot = strrchr(o.output, '.');
    if (!dot || (strcasecmp(dot, ".obj") && strcasecmp(dot, ".ply") && strcasecmp(dot, ".stl") &&
                 strcasecmp(dot, ".glb"))) {
        fprintf(stderr, "displace bake: -o %s: expected a .obj, .ply, .stl or .glb name\n", o.output);
        return EXIT_USAGE;
    }
    if ((rc = cli_prepare(&o, "bake"))) {
        cli_options_free(&o);
        return rc;
    }
    char err[512];
    dsp_bake_stats st = {0};
    dsp_result r;
    const dsp_image *hm = o.scene.height_map ? o.scene.height_map : dsp_builtin_height();
    dsp_scene defaults;
    dsp_scene_resolve(&o.scene, &defaults);
    float strength = defaults.strength;
    if (!o.quiet && isatty(2)) o.bake.progress = bar;
    if (o.scene.mesh) {
        dsp_mesh d;
        r = dsp_mesh_displace(o.scene.mesh, o.scene.subdiv, hm, strength, o.scene.midlevel, &d, err, sizeof err);
        if (r == DSP_OK && (o.bake.max_error > 0 || o.bake.max_triangles)) {
            r = dsp_mesh_simplify(&d, o.bake.max_triangles, o.bake.max_error * fabsf(strength), &st.max_error,
                                  err, sizeof err);
            st.simplified = 1;
            if (strength != 0) st.max_error /= fabsf(strength);
        }
        if (r == DSP_OK) r = dsp_mesh_write(o.output, &d, err, sizeof err);
        st.vertices = d.nverts;
        st.triangles = d.ntris;
        dsp_mesh_free(&d);
    } else {
        r = dsp_bake_grid(&o.scene, &o.bake, o.output, &st, err, sizeof err);
    }
    if (r != DSP_OK) {
        fprintf(stderr, "displace bake: %s\n", err);
        rc = r == DSP_ERR_INVALID_ARG ? EXIT_USAGE : EXIT_FAIL;
    } else {
        printf("%s: %llu vertices, %llu triangles", o.output, (unsigned long long)st.vertices,
               (unsigned long long)st.triangles);
        if (st.simplified && o.bake.xy == DSP_BAKE_XY_CRS)
            printf(", max error %.6g m (measured)", st.max_error * o.height_unit_m);
        else if (st.simplified)
            printf(", max error %.6g of the height scale%s", st.max_error,
                   o.scene.mesh ? " (meshoptimizer's estimate)" : " (measured)");
        if (st.simplified && !o.scene.mesh) printf(", %.1f%% under 5 degrees", 100.0 * st.thin_share);
        printf("\n");
    }
    cli_options_free(&o);
    return rc;
}
