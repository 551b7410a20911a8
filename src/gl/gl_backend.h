/* gl_backend.h - the OpenGL backend behind dsp_renderer (render.c): the same
 * resolved scene and frame as the CPU pipeline, drawn by GL. Without
 * libepoxy at build time, gl_none.c stands in and refuses. */
#ifndef DSP_GL_BACKEND_H
#define DSP_GL_BACKEND_H

#include "pipeline.h"
#include "scene.h"

typedef struct dsp__gl dsp__gl;

/* DSP_ERR_UNSUPPORTED, with the reason in err: no GL 3.3 core context. */
dsp_result dsp__gl_create(dsp__gl **out, char *err, size_t n);
/* 1 when this build has the GL backend (libepoxy was found), 0 when
 * gl_none.c stands in for it. */
int dsp__gl_built(void);
void dsp__gl_destroy(dsp__gl *g);
const char *dsp__gl_device(const dsp__gl *g);   /* the driver's GL_RENDERER */
/* EFFECT: the frame of the SPEC. PLAIN: all the triangles, depth-tested,
 * coloured by their normal and nothing else: the plain draw that `displace
 * bench` times the effect against on the same driver. */
typedef enum dsp__gl_mode { DSP__GL_EFFECT, DSP__GL_PLAIN } dsp__gl_mode;
dsp_result dsp__gl_render(dsp__gl *g, const dsp__resolved *rs, const dsp__frame *f,
                          uint8_t *rgba, dsp__gl_mode mode);

#endif
