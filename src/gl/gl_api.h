/* gl_api.h - the GL the backend is written against: OpenGL 3.3 core loaded
 * by libepoxy, or OpenGL ES 3.0 in the browser (WebGL2, emscripten). The
 * backend keeps to their common part. */
#ifndef DSP_GL_API_H
#define DSP_GL_API_H

#ifdef __EMSCRIPTEN__
#include <GLES3/gl3.h>
#define glClearDepth(d) glClearDepthf((GLfloat)(d))   /* GLES names it so */
#else
#include <epoxy/gl.h>
#endif

#endif
