/* render.h - what the front end (render.c) offers the command line beyond
 * the public API: the GL backend's plain draw, the baseline `displace bench
 * --backend gl` times the effect against. */
#ifndef DSP_RENDER_H
#define DSP_RENDER_H

#include "displace.h"

/* The scene's displaced surface drawn by the GL backend with no effect
 * (depth-tested, coloured by its normal) into rgba, as dsp_render() would
 * draw the effect. DSP_ERR_UNSUPPORTED on the CPU backend. */
dsp_result dsp__render_plain(dsp_renderer *r, const dsp_scene *s, uint8_t *rgba);

#endif
