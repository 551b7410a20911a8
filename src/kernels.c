/* kernels.c - picks the build of the hot loops for this CPU (pipeline.h). */
#include <pthread.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "pipeline.h"
#include "gl/gl_backend.h"

static const dsp__kernels generic = {"generic", dsp__vertex_stage_generic, dsp__raster_tile_generic,
                                     dsp__shade_row_generic, dsp__terrain_tin_generic};
#if defined(__x86_64__) || defined(__i386__)
#define DSP__X86 1
static const dsp__kernels avx2 = {"avx2", dsp__vertex_stage_avx2, dsp__raster_tile_avx2, dsp__shade_row_avx2,
                                  dsp__terrain_tin_avx2};
static const dsp__kernels avx512 = {"avx512", dsp__vertex_stage_avx512, dsp__raster_tile_avx512,
                                    dsp__shade_row_avx512, dsp__terrain_tin_avx512};
#else                          /* one build (WebAssembly: SIMD128 from the portable vectors) */
#define DSP__X86 0
#endif

#ifdef __EMSCRIPTEN__
#define GL_LINE ", gl (WebGL2)"
#else
#define GL_LINE ", gl (OpenGL 3.3, EGL)"
#endif

/* Written once (DISPLACE_CPU is read at the first call), then only read:
 * any thread may ask. */
static char build_line[128];
static pthread_once_t build_once = PTHREAD_ONCE_INIT;
static void make_build_line(void)
{
    const char *chosen = dsp__kernels_select()->name, *all[3] = {"avx512", "avx2", "generic"}, *others[2] = {"", ""};
    for (int k = 0, n = 0; k < 3 && DSP__X86; k++)
        if (strcmp(all[k], chosen)) others[n++] = all[k];
    snprintf(build_line, sizeof build_line, "kernels: %s (this CPU)%s%s%s%s; backends: cpu%s", chosen,
             DSP__X86 ? ", " : "", others[0], DSP__X86 ? ", " : "", others[1],
             dsp__gl_built() ? GL_LINE : "");
}

const char *dsp_build_info(void)
{
    pthread_once(&build_once, make_build_line);
    return build_line;
}

const dsp__kernels *dsp__kernels_select(void)
{
    const char *force = getenv("DISPLACE_CPU");
    if (force && !strcmp(force, "generic")) return &generic;
#if DSP__X86
    __builtin_cpu_init();
    int has_avx2 = __builtin_cpu_supports("avx2") && __builtin_cpu_supports("fma");
    int has_avx512 = has_avx2 && __builtin_cpu_supports("avx512f") && __builtin_cpu_supports("avx512vl") &&
                     __builtin_cpu_supports("avx512bw") && __builtin_cpu_supports("avx512dq");
    if (has_avx512 && !(force && !strcmp(force, "avx2"))) return &avx512;
    if (has_avx2) return &avx2;
#endif
    return &generic;
}
