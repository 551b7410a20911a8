/* shader_source.c - dsp_gl_shader(): the GLSL of the GL backend
 * (shaders.h) for programs that show it (the viewer's and the web page's
 * shaders panes); in every build, with or without the GL backend. */
#include "displace.h"
#include "gl/shaders.h"

const char *dsp_gl_shader(int stage) { return stage == 1 ? dsp__gl_fs : stage == 0 ? dsp__gl_vs : ""; }
