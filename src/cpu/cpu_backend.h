/* cpu_backend.h - the CPU backend behind dsp_renderer (render.c): the same
 * resolved scene and frame as the GL backend, drawn by the pipeline of
 * src/ (pipeline.h) on a pool of threads. */
#ifndef DSP_CPU_BACKEND_H
#define DSP_CPU_BACKEND_H

#include "pipeline.h"
#include "scene.h"

typedef struct dsp__cpu dsp__cpu;

dsp_result dsp__cpu_create(int threads, dsp__cpu **out);
void dsp__cpu_destroy(dsp__cpu *c);
int dsp__cpu_threads(const dsp__cpu *c);
/* Draws frame f (width x height of the k x k larger image) of scene s,
 * resolved as v: to the out_w x out_h rgba, or to the floats out_f (then
 * f->samples is given: out_f itself for one sample); with k > 1 and
 * f->samples the samples are resolved after the tiles, else in them. */
dsp_result dsp__cpu_render(dsp__cpu *c, const dsp__resolved *rs, dsp__frame *f, uint8_t *rgba,
                           float *out_f, int out_w, int out_h, dsp_stage_times *times);

#endif
