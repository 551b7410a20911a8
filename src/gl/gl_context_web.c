/* gl_context_web.c - the GL backend's context (gl_context.h) in the
 * browser: WebGL2 (OpenGL ES 3.0) through emscripten, on the page's canvas
 * with id "dsp-gl" (it may be hidden: the backend draws into its own
 * framebuffer and reads the frame back). Float textures are RGBA32F where
 * OES_texture_float_linear lets them be filtered, else RGBA16F; cube maps
 * are filtered seamlessly across faces (GLES 3 has no other way; SPEC 7
 * clamps per face, so texels at a face's edge may differ). */
#include <emscripten/html5.h>
#include <stdlib.h>

#include "gl/gl_api.h"
#include "gl/gl_context.h"

struct dsp__glc { EMSCRIPTEN_WEBGL_CONTEXT_HANDLE ctx; int float_linear; };

const char dsp__glc_glsl_header[] = "#version 300 es\nprecision highp float;\nprecision highp int;\n";

dsp__glc *dsp__glc_create(dsp__glc_saved *caller, const char **why)
{
    caller->ctx = (void *)(intptr_t)emscripten_webgl_get_current_context();
    EmscriptenWebGLContextAttributes a;
    emscripten_webgl_init_context_attributes(&a);
    a.majorVersion = 2;
    a.minorVersion = 0;
    a.alpha = a.depth = a.stencil = a.antialias = 0;
    EMSCRIPTEN_WEBGL_CONTEXT_HANDLE ctx = emscripten_webgl_create_context("#dsp-gl", &a);
    dsp__glc *c = ctx > 0 ? calloc(1, sizeof *c) : NULL;
    if (!c || emscripten_webgl_make_context_current(ctx) != EMSCRIPTEN_RESULT_SUCCESS) {
        *why = ctx > 0 ? "out of memory" : "no WebGL2 context on the canvas #dsp-gl";
        if (ctx > 0) emscripten_webgl_destroy_context(ctx);
        free(c);
        return NULL;
    }
    c->ctx = ctx;
    c->float_linear = emscripten_webgl_enable_extension(ctx, "OES_texture_float_linear");
    emscripten_webgl_enable_extension(ctx, "EXT_color_buffer_float");   /* RGBA32F frames for SPEC 10 */
    return c;
}

int dsp__glc_enter(dsp__glc *c, dsp__glc_saved *caller)
{
    caller->ctx = (void *)(intptr_t)emscripten_webgl_get_current_context();
    return emscripten_webgl_make_context_current(c->ctx) == EMSCRIPTEN_RESULT_SUCCESS;
}

void dsp__glc_leave(dsp__glc *c, const dsp__glc_saved *caller)
{
    (void)c;
    emscripten_webgl_make_context_current((EMSCRIPTEN_WEBGL_CONTEXT_HANDLE)(intptr_t)caller->ctx);
}

void dsp__glc_destroy(dsp__glc *c)
{
    if (!c) return;
    emscripten_webgl_destroy_context(c->ctx);
    free(c);
}

unsigned dsp__glc_float_texture(const dsp__glc *c) { return c->float_linear ? GL_RGBA32F : GL_RGBA16F; }
