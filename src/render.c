/* render.c - the front end: dsp_renderer is a backend (cpu/cpu_backend.c
 * or gl/gl_backend.c) behind one interface, and dsp_render() checks and
 * resolves the scene once, describes the frame once (frame.c), keeps the
 * float image SPEC 10 may need, and hands them to the backend. */
#include <stdatomic.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>
#include <unistd.h>

#include "core/error.h"
#include "core/limits.h"
#include "cpu/cpu_backend.h"
#include "gl/gl_backend.h"
#include "pipeline.h"
#include "scene.h"

struct dsp_renderer {
    dsp__cpu *cpu;                 /* one of the two */
    dsp__gl *gl;
    dsp_stage_times times;
    float *samples;                /* SPEC 10: the k x k larger image, float RGBA */
    size_t samples_cap;            /* floats */
    char err[256];                 /* why the last frame failed */
    atomic_flag busy;              /* a call is in progress (on some thread) */
};

dsp_result dsp_renderer_create(const dsp_renderer_desc *desc, dsp_renderer **out, char *err, size_t n)
{
    if (!out) return dsp__fail(err, n, DSP_ERR_INVALID_ARG, "renderer: no place for it (out is NULL)");
    *out = NULL;
    int threads = desc ? desc->threads : 0;
    if (threads < 0 || threads > 256)
        return dsp__fail(err, n, DSP_ERR_INVALID_ARG, "threads: %d is outside 0 .. 256", threads);
    if (desc && (desc->backend < DSP_BACKEND_DEFAULT || desc->backend > DSP_BACKEND_GL))
        return dsp__fail(err, n, DSP_ERR_INVALID_ARG, "backend: %d is not a dsp_backend", (int)desc->backend);
    if (threads == 0) {
        long cpus = sysconf(_SC_NPROCESSORS_ONLN);
        threads = cpus < 1 ? 1 : (cpus > 256 ? 256 : (int)cpus);
    }
    dsp_renderer *r = calloc(1, sizeof *r);
    if (!r) return dsp__fail(err, n, DSP_ERR_NOMEM, "renderer: out of memory");
    atomic_flag_clear(&r->busy);
    int gl = desc && desc->backend == DSP_BACKEND_GL;
    dsp_result e = gl ? dsp__gl_create(&r->gl, err, n) : dsp__cpu_create(threads, &r->cpu);
    if (e != DSP_OK) {
        free(r);
        if (!gl) dsp__fail(err, n, e, "CPU backend: cannot start %d threads: %s", threads, dsp_result_str(e));
        return e;
    }
    if (err && n) err[0] = 0;
    *out = r;
    return DSP_OK;
}

void dsp_renderer_destroy(dsp_renderer *r)
{
    if (!r) return;
    dsp__cpu_destroy(r->cpu);
    dsp__gl_destroy(r->gl);
    free(r->samples);
    free(r);
}

int dsp_renderer_threads(const dsp_renderer *r) { return r->cpu ? dsp__cpu_threads(r->cpu) : 1; }
dsp_backend dsp_renderer_backend(const dsp_renderer *r) { return r->gl ? DSP_BACKEND_GL : DSP_BACKEND_CPU; }
const char *dsp_renderer_device(const dsp_renderer *r) { return r->gl ? dsp__gl_device(r->gl) : "cpu"; }
bool dsp_backend_built(dsp_backend b)
{
    return b == DSP_BACKEND_DEFAULT || b == DSP_BACKEND_CPU || (b == DSP_BACKEND_GL && dsp__gl_built());
}

void dsp_renderer_stage_times(const dsp_renderer *r, dsp_stage_times *out) { *out = r->times; }
const char *dsp_renderer_error(const dsp_renderer *r) { return r->err; }

static double now_ms(void)
{
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return (double)ts.tv_sec * 1e3 + (double)ts.tv_nsec * 1e-6;
}

/* One frame to bytes (rgba) or to floats before clamping (out_f). */
static dsp_result frame(dsp_renderer *r, const dsp_scene *s, uint8_t *rgba, float *out_f, dsp__gl_mode mode)
{
    dsp_result res = dsp_scene_check(s, r->err, sizeof r->err);
    if (res != DSP_OK) return res;
    dsp__resolved rs;
    dsp__scene_resolve(s, &rs);
    /* SPEC 10: the k x k larger image of the same camera, each pixel the
     * mean of its samples: resolved in the CPU's tiles where k divides their
     * side, else (on GL, and for floats) from a float image of all samples;
     * one sample to floats is that image itself. */
    const int out_w = rs.width, out_h = rs.height, k = rs.k;
    rs.width *= k;
    rs.height *= k;
    dsp__frame f;
    dsp__frame_setup(&rs, &f);
    f.k = k;
    if (k == 1 && out_f) {
        f.samples = out_f;
    } else if (k > 1 && (DSP__TILE % k != 0 || r->gl || out_f)) {
        size_t need = (size_t)rs.width * (size_t)rs.height * 4;
        if (need > r->samples_cap) {
            free(r->samples);
            r->samples_cap = 0;
            r->samples = dsp__fits_memory(need * sizeof(float)) ? dsp__malloc_big(need * sizeof(float)) : NULL;
            if (!r->samples)
                return dsp__fail(r->err, sizeof r->err, DSP_ERR_NOMEM, "samples: the %dx%d image of %d samples "
                                 "needs %.0f MB (--max-memory)", rs.width, rs.height, k * k,
                                 (double)need * sizeof(float) / 1e6);
            r->samples_cap = need;
        }
        f.samples = r->samples;
    }
    if (r->cpu && mode == DSP__GL_PLAIN) return DSP_ERR_UNSUPPORTED;
    if (r->cpu) return dsp__cpu_render(r->cpu, &rs, &f, rgba, out_f, out_w, out_h, &r->times);
    double g0 = now_ms();
    dsp_result e = dsp__gl_render(r->gl, &rs, &f, rgba, mode);
    if (e == DSP_OK && k > 1)
        dsp__resolve(f.samples, (size_t)f.width * 4, k, out_w, out_h, rgba, out_f, (size_t)out_w * 4);
    memset(&r->times, 0, sizeof r->times);
    r->times.raster_ms = now_ms() - g0;   /* one number: the GPU's whole frame */
    return e;
}

/* The frame, and a line for a failure that did not say more. One call at a
 * time: a second one, on another thread, leaves everything to the first. */
static dsp_result render(dsp_renderer *r, const dsp_scene *s, uint8_t *rgba, float *out_f, dsp__gl_mode mode)
{
    if (!r || !s || (!rgba && !out_f)) return DSP_ERR_INVALID_ARG;
    if (atomic_flag_test_and_set_explicit(&r->busy, memory_order_acquire)) return DSP_ERR_BUSY;
    r->err[0] = 0;
    dsp_result e = frame(r, s, rgba, out_f, mode);
    if (e != DSP_OK && !r->err[0])
        snprintf(r->err, sizeof r->err, "%s%s", r->gl ? "GL backend: " : "", dsp_result_str(e));
    atomic_flag_clear_explicit(&r->busy, memory_order_release);
    return e;
}

dsp_result dsp_render(dsp_renderer *r, const dsp_scene *s, uint8_t *rgba)
{
    return render(r, s, rgba, NULL, DSP__GL_EFFECT);
}

dsp_result dsp_render_float(dsp_renderer *r, const dsp_scene *s, float *rgba)
{
    return render(r, s, NULL, rgba, DSP__GL_EFFECT);
}

dsp_result dsp_render_plain(dsp_renderer *r, const dsp_scene *s, uint8_t *rgba)
{
    return render(r, s, rgba, NULL, DSP__GL_PLAIN);
}
