/* bake_terrain.c - a height map baked to a lean mesh within a vertical
 * error, every result checked.
 *
 *     bake_terrain HEIGHT.png OUT.ply|.obj|.stl|.glb MAX_ERROR
 *
 * MAX_ERROR is a fraction of the 0..1 height scale (before strength), like
 * `displace bake --height HEIGHT.png --max-error E -o OUT`, which gives the
 * same file. */
#include <displace.h>
#include <stdio.h>
#include <stdlib.h>

int main(int argc, char **argv)
{
    if (argc != 4) {
        fprintf(stderr, "usage: %s HEIGHT.png OUT.ply MAX_ERROR\n", argv[0]);
        return 2;
    }
    char err[256];
    dsp_image height;
    if (dsp_image_load(argv[1], &height, err, sizeof err) != DSP_OK) {
        fprintf(stderr, "%s\n", err);
        return 1;
    }
    dsp_scene scene = {.height_map = &height};             /* the grid defaults to the map's size */
    dsp_bake_desc bake = {.max_error = (float)atof(argv[3])};
    dsp_bake_stats stats;
    dsp_result res = dsp_bake_grid(&scene, &bake, argv[2], &stats, err, sizeof err);
    if (res == DSP_OK)
        printf("%s: %llu vertices, %llu triangles, max error %.6g\n", argv[2], (unsigned long long)stats.vertices,
               (unsigned long long)stats.triangles, stats.max_error);
    else
        fprintf(stderr, "%s\n", err);
    dsp_image_free(&height);
    return res == DSP_OK ? 0 : 1;
}
