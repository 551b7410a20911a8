/* render.h - what the front end (render.c) offers the command line beyond
 * the public API: the GL backend's plain draw, the baseline `displace bench
 * --backend gl` times the effect against, and the name of its device. */
#ifndef DSP_RENDER_H
#define DSP_RENDER_H

#include "displace.h"

/* The scene's displaced surface drawn by the GL backend with no effect
 * (depth-tested, coloured by its normal) into rgba, as dsp_render() would
 * draw the effect. DSP_ERR_UNSUPPORTED on the CPU backend. */
dsp_result dsp__render_plain(dsp_renderer *r, const dsp_scene *s, uint8_t *rgba);

/* 1 when this build has the GL backend (libepoxy was found), 0 when
 * gl_none.c stands in for it. */
int dsp__gl_built(void);

/* What draws the frames: "cpu", or the GL driver's renderer string (as
 * "llvmpipe (LLVM 15.0.6, 256 bits)"), which `displace bench` prints. */
const char *dsp__renderer_device(const dsp_renderer *r);

#endif
