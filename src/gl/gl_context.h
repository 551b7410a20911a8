/* gl_context.h - where the GL backend's context comes from, and how it is
 * made current without disturbing the caller's: a headless EGL context
 * (gl_context_egl.c) or a WebGL2 one in the browser (gl_context_web.c).
 * The backend calls GL only between dsp__glc_enter and dsp__glc_leave. */
#ifndef DSP_GL_CONTEXT_H
#define DSP_GL_CONTEXT_H

typedef struct dsp__glc dsp__glc;

/* What was current on the calling thread (EGL: display, context, surfaces,
 * bound API; WebGL: the context). */
typedef struct dsp__glc_saved { void *dpy, *ctx, *draw, *read; unsigned api; } dsp__glc_saved;

/* A new context, current, the caller's saved into *caller (give it to
 * dsp__glc_leave); NULL with the reason in *why (the caller's context is
 * current again then). */
dsp__glc *dsp__glc_create(dsp__glc_saved *caller, const char **why);
/* Saves the caller's and makes c current: 0 when it cannot be. */
int dsp__glc_enter(dsp__glc *c, dsp__glc_saved *caller);
/* c released, the caller's back. */
void dsp__glc_leave(dsp__glc *c, const dsp__glc_saved *caller);
/* Destroys c; its GL objects were deleted while it was current. */
void dsp__glc_destroy(dsp__glc *c);

/* The lines before every shader's source: its #version (and precision). */
extern const char dsp__glc_glsl_header[];
/* The internal format of float textures: RGBA32F where the driver filters
 * it, else RGBA16F (WebGL2 without OES_texture_float_linear). */
unsigned dsp__glc_float_texture(const dsp__glc *c);

#endif
