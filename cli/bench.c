/* bench.c - `displace bench`: median ms/frame and frames/s of the renderer
 * for static geometry (the displaced grid reused) and animated geometry (the
 * strength pulses, so displacement and normals are recomputed every frame),
 * with per-stage medians; on GL also the plain draw of the same animated
 * triangles (dsp_render_plain), the most the driver allows, and the ratio. A
 * benchmark, not a test: it asserts nothing. */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>
#include <unistd.h>

#include "commands.h"
#include "options.h"

enum { STATIC, ANIMATED, PLAIN };
static const char *const mode_name[] = {"static", "animated", "plain"};

typedef struct result {
    int w, h, threads, mode, frames;
    double median_ms, stage_ms[4];
} result;

static double now_ms(void)
{
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return (double)ts.tv_sec * 1e3 + (double)ts.tv_nsec * 1e-6;
}

static int cmp_double(const void *a, const void *b)
{
    double x = *(const double *)a, y = *(const double *)b;
    return (x > y) - (x < y);
}

static double median(double *v, int n)
{
    qsort(v, (size_t)n, sizeof *v, cmp_double);
    return n % 2 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
}

/* Renders `frames` frames after a warm-up; returns 0 or an exit status. */
static int run_case(dsp_renderer *r, const dsp_scene *base, result *res)
{
    dsp_scene s = *base;
    s.width = res->w;
    s.height = res->h;
    uint8_t *rgba = cli_frame_alloc((size_t)res->w * res->h * 4);
    double *t = malloc((size_t)res->frames * 5 * sizeof *t);
    if (!rgba || !t) { free(rgba); free(t); return EXIT_FAIL; }
    dsp_scene defaults;
    dsp_scene_resolve(base, &defaults);
    float strength = defaults.strength;
    const int warmup = 3;
    for (int k = -warmup; k < res->frames; k++) {
        s.time = base->time + (float)(k + warmup) / 60.0f;
        if (res->mode != STATIC)   /* a beat-like pulse: new geometry every frame */
            s.strength = strength * (0.75f + 0.25f * (float)((k + warmup) % 8) / 7.0f);
        double t0 = now_ms();
        dsp_result e = res->mode == PLAIN ? dsp_render_plain(r, &s, rgba) : dsp_render(r, &s, rgba);
        double t1 = now_ms();
        if (e != DSP_OK) {
            fprintf(stderr, "displace bench: %s\n", dsp_renderer_error(r));
            free(rgba); free(t);
            return EXIT_FAIL;
        }
        if (k < 0) continue;
        dsp_stage_times st;
        dsp_renderer_stage_times(r, &st);
        t[k] = t1 - t0;
        t[res->frames * 1 + k] = st.displace_ms;
        t[res->frames * 2 + k] = st.vertex_ms;
        t[res->frames * 3 + k] = st.bin_ms;
        t[res->frames * 4 + k] = st.raster_ms;
    }
    res->median_ms = median(t, res->frames);
    for (int i = 0; i < 4; i++) res->stage_ms[i] = median(t + res->frames * (i + 1), res->frames);
    free(rgba);
    free(t);
    return 0;
}

int cmd_bench(int argc, char **argv)
{
    cli_options o;
    int rc = cli_parse(argc, argv, 2, CLI_BENCH, "bench", &o);
    if (rc == -1) {
        printf("Usage: displace bench [options]\n\n"
               "Times the renderer (--backend cpu or gl) on the scene the options describe\n"
               "(default: the built-in one, 256x256 grid) at 640x480, 1280x720 and 1920x1080,\n"
               "with 1 thread and all, for static and animated geometry, after a warm-up;\n"
               "prints median ms/frame, frames/s and the median time of each stage (--size\n"
               "and --threads: only that size and thread count). On GL it also times a plain\n"
               "draw of the same triangles, all of them (per-frame vertex buffer, depth test,\n"
               "one varying, no effect), and prints the effect's time over it.\n\n");
        cli_print_options(CLI_BENCH);
        return 0;
    }
    if (rc || (rc = cli_prepare(&o, "bench"))) {
        cli_options_free(&o);
        return rc;
    }
    static const int sizes[3][2] = {{640, 480}, {1280, 720}, {1920, 1080}};
    long cpus = sysconf(_SC_NPROCESSORS_ONLN);
    int all = cpus < 1 ? 1 : (cpus > 256 ? 256 : (int)cpus);
    int thread_list[2] = {1, all}, nthreads = all > 1 && o.backend != DSP_BACKEND_GL ? 2 : 1;
    if (o.threads_given) { thread_list[0] = o.threads; nthreads = 1; }
    int frames = o.frames ? o.frames : 30;
    const dsp_image *hm = o.scene.height_map ? o.scene.height_map : dsp_builtin_height();
    int gx = o.scene.grid_x ? o.scene.grid_x : hm->width, gy = o.scene.grid_y ? o.scene.grid_y : hm->height;

    result results[3 * 3 * 2];
    int n = 0;
    const char *backend = o.backend == DSP_BACKEND_GL ? "gl" : "cpu";
    char device[128] = "cpu";
    for (int ti = 0; ti < nthreads && !rc; ti++) {
        dsp_renderer *r = cli_renderer(&o, thread_list[ti], "bench");
        if (!r) {
            rc = EXIT_FAIL;
            break;
        }
        snprintf(device, sizeof device, "%s", dsp_renderer_device(r));
        for (char *c = device; *c; c++)   /* it goes into JSON as it is */
            if (*c == '"' || *c == '\\' || (unsigned char)*c < 32) *c = '?';
        for (int si = 0; si < 3 && !rc; si++) {
            int w = o.size_given ? o.scene.width : sizes[si][0], h = o.size_given ? o.scene.height : sizes[si][1];
            for (int mode = STATIC; mode <= (o.backend == DSP_BACKEND_GL ? PLAIN : ANIMATED) && !rc; mode++) {
                result *res = &results[n++];
                memset(res, 0, sizeof *res);
                res->w = w; res->h = h; res->threads = thread_list[ti]; res->mode = mode; res->frames = frames;
                rc = run_case(r, &o.scene, res);
            }
            if (o.size_given) break;
        }
        dsp_renderer_destroy(r);
    }
    if (!rc && o.json) {
        printf("[");
        for (int i = 0; i < n; i++) {
            const result *r = &results[i];
            printf("%s\n  {\"backend\": \"%s\", \"device\": \"%s\", \"size\": \"%dx%d\", \"grid\": \"%dx%d\", \"threads\": %d, \"mode\": \"%s\", "
                   "\"frames\": %d, \"median_ms\": %.4f, \"fps\": %.2f, \"stages_ms\": {\"displace\": %.4f, "
                   "\"vertex\": %.4f, \"bin\": %.4f, \"raster\": %.4f}}",
                   i ? "," : "", backend, device, r->w, r->h, gx, gy, r->threads, mode_name[r->mode], r->frames,
                   r->median_ms, 1000.0 / r->median_ms, r->stage_ms[0], r->stage_ms[1], r->stage_ms[2],
                   r->stage_ms[3]);
        }
        printf("\n]\n");
    } else if (!rc) {
        printf("displace bench: %s backend", backend);
        if (o.backend == DSP_BACKEND_GL) printf(" (%s)", device);
        printf(", grid %dx%d, %d frames per case after 3 warm-up, median\n\n", gx, gy, frames);
        printf("%-10s %7s %-8s %10s %9s | %9s %8s %8s %8s\n", "size", "threads", "mode", "ms/frame", "frames/s",
               "displace", "vertex", "bin", "raster");
        for (int i = 0; i < n; i++) {
            const result *r = &results[i];
            char size[32];
            snprintf(size, sizeof size, "%dx%d", r->w, r->h);
            printf("%-10s %7d %-8s %10.3f %9.1f | %9.3f %8.3f %8.3f %8.3f\n", size, r->threads,
                   mode_name[r->mode], r->median_ms, 1000.0 / r->median_ms, r->stage_ms[0],
                   r->stage_ms[1], r->stage_ms[2], r->stage_ms[3]);
        }
        /* each plain row follows the animated one of its size */
        const char *sep = "\neffect over the plain draw: ";
        for (int i = 0; i < n; i++)
            if (results[i].mode == PLAIN) {
                printf("%s%dx%d animated / plain %.2f", sep, results[i].w, results[i].h,
                       results[i - 1].median_ms / results[i].median_ms);
                sep = ", ";
            }
        if (o.backend == DSP_BACKEND_GL) printf("\n");
    }
    cli_options_free(&o);
    return rc;
}
