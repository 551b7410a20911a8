/* gl_context_egl.c - the GL backend's context (gl_context.h) on EGL,
 * headless: on a GPU's EGL device, else Mesa's surfaceless platform, else
 * any EGL device, else the default display, the first that gives an
 * OpenGL 3.3 core context; GL functions loaded by libepoxy. */
#include <epoxy/egl.h>
#include <epoxy/gl.h>
#include <pthread.h>
#include <stdlib.h>
#include <string.h>

#include "gl/gl_context.h"

struct dsp__glc { EGLDisplay dpy; EGLContext ctx; };

const char dsp__glc_glsl_header[] = "#version 330 core\n";

/* ---- the EGL display and the caller's context ------------------------------
 * One display serves every renderer of the process: chosen by the first
 * create that gets a 3.3 core context on it, and never terminated (EGL
 * hands every caller of a device or platform the same display, so a
 * terminate would end the contexts of every other renderer, and of the
 * embedder's own, on it). Each context is current only inside our calls:
 * every entry saves the thread's current display, context, surfaces and
 * bound API, and every exit puts them back, so a renderer can be used
 * from any thread, one call at a time, beside the caller's own GL. */
static pthread_mutex_t display_lock = PTHREAD_MUTEX_INITIALIZER;
static EGLDisplay shared_display = EGL_NO_DISPLAY;

static void save_current(dsp__glc_saved *c)
{
    *c = (dsp__glc_saved){eglGetCurrentDisplay(), eglGetCurrentContext(), eglGetCurrentSurface(EGL_DRAW),
                          eglGetCurrentSurface(EGL_READ), eglQueryAPI()};
}

/* Makes ctx current on this thread (OpenGL API bound); 0 when it cannot be. */
static int enter(EGLDisplay dpy, EGLContext ctx)
{
    return eglBindAPI(EGL_OPENGL_API) && eglMakeCurrent(dpy, EGL_NO_SURFACE, EGL_NO_SURFACE, ctx);
}

/* Ours released (enter bound the OpenGL API), then the caller's API and
 * context back, where there was one. */
static void leave(const dsp__glc_saved *c, EGLDisplay ours)
{
    if (ours != EGL_NO_DISPLAY) eglMakeCurrent(ours, EGL_NO_SURFACE, EGL_NO_SURFACE, EGL_NO_CONTEXT);
    eglBindAPI((EGLenum)c->api);
    if (c->ctx != EGL_NO_CONTEXT) eglMakeCurrent(c->dpy, c->draw, c->read, c->ctx);
}

/* The EGL display of candidate k (EGL_NO_DISPLAY: none there): 0 the first
 * hardware EGL device (Mesa lists its software rasterizer as a device too,
 * marked EGL_MESA_device_software), 1 Mesa's surfaceless platform (a GPU's
 * render node where Mesa drives one, else llvmpipe), 2 any EGL device, 3
 * the default display. */
enum { CANDIDATES = 4 };
static EGLDisplay open_display(int k)
{
    if (k == 1) {
        if (!epoxy_has_egl_extension(EGL_NO_DISPLAY, "EGL_MESA_platform_surfaceless")) return EGL_NO_DISPLAY;
        EGLDisplay d = eglGetPlatformDisplayEXT(EGL_PLATFORM_SURFACELESS_MESA, EGL_DEFAULT_DISPLAY, NULL);
        return d != EGL_NO_DISPLAY && eglInitialize(d, NULL, NULL) ? d : EGL_NO_DISPLAY;
    }
    if (k == 3) {
        EGLDisplay d = eglGetDisplay(EGL_DEFAULT_DISPLAY);
        return d != EGL_NO_DISPLAY && eglInitialize(d, NULL, NULL) ? d : EGL_NO_DISPLAY;
    }
    if (!epoxy_has_egl_extension(EGL_NO_DISPLAY, "EGL_EXT_device_enumeration") ||
        !epoxy_has_egl_extension(EGL_NO_DISPLAY, "EGL_EXT_platform_device"))
        return EGL_NO_DISPLAY;
    EGLDeviceEXT dev[16];
    EGLint n = 0;
    if (!eglQueryDevicesEXT(16, dev, &n)) return EGL_NO_DISPLAY;
    int query = epoxy_has_egl_extension(EGL_NO_DISPLAY, "EGL_EXT_device_query");
    for (EGLint i = 0; i < n; i++) {
        const char *ext = query ? eglQueryDeviceStringEXT(dev[i], EGL_EXTENSIONS) : NULL;
        if (k == 0 && (!ext || strstr(ext, "EGL_MESA_device_software"))) continue;
        EGLDisplay d = eglGetPlatformDisplayEXT(EGL_PLATFORM_DEVICE_EXT, dev[i], NULL);
        if (d != EGL_NO_DISPLAY && eglInitialize(d, NULL, NULL)) return d;
    }
    return EGL_NO_DISPLAY;
}

/* A 3.3 core context on dpy, current; EGL_NO_CONTEXT when there is none. */
static EGLContext new_context(EGLDisplay dpy)
{
    static const EGLint attrs[] = {EGL_CONTEXT_MAJOR_VERSION, 3, EGL_CONTEXT_MINOR_VERSION, 3,
                                   EGL_CONTEXT_OPENGL_PROFILE_MASK, EGL_CONTEXT_OPENGL_CORE_PROFILE_BIT, EGL_NONE};
    if (!eglBindAPI(EGL_OPENGL_API)) return EGL_NO_CONTEXT;
    EGLContext ctx = eglCreateContext(dpy, EGL_NO_CONFIG_KHR, EGL_NO_CONTEXT, attrs);
    if (ctx != EGL_NO_CONTEXT && !enter(dpy, ctx)) {
        eglDestroyContext(dpy, ctx);
        ctx = EGL_NO_CONTEXT;
    }
    return ctx;
}

/* The shared display and a new context on it (current): the first call
 * tries the candidates in order, later ones take the display found. */
static const char *open_context(EGLDisplay *dpy, EGLContext *ctx)
{
    const char *why = NULL;
    pthread_mutex_lock(&display_lock);
    if (shared_display != EGL_NO_DISPLAY) {
        *dpy = shared_display;
        if ((*ctx = new_context(*dpy)) == EGL_NO_CONTEXT) why = "the display in use gives no 3.3 core context now";
    } else {
        int displays = 0;
        for (int k = 0; k < CANDIDATES && *ctx == EGL_NO_CONTEXT; k++) {
            if ((*dpy = open_display(k)) == EGL_NO_DISPLAY) continue;
            displays++;
            if ((*ctx = new_context(*dpy)) != EGL_NO_CONTEXT) shared_display = *dpy;
        }
        if (*ctx == EGL_NO_CONTEXT)
            why = displays ? "no EGL display gives an OpenGL 3.3 core context"
                           : "no EGL display (no GPU device, no Mesa surfaceless platform, no default display)";
    }
    pthread_mutex_unlock(&display_lock);
    return why;
}


dsp__glc *dsp__glc_create(dsp__glc_saved *caller, const char **why)
{
    save_current(caller);
    dsp__glc *c = calloc(1, sizeof *c);
    if (!c) { *why = "out of memory"; return NULL; }
    c->dpy = EGL_NO_DISPLAY;
    c->ctx = EGL_NO_CONTEXT;
    if ((*why = open_context(&c->dpy, &c->ctx))) {
        leave(caller, c->dpy);
        free(c);
        return NULL;
    }
    glDisable(GL_TEXTURE_CUBE_MAP_SEAMLESS);     /* SPEC 7: clamped per face */
    return c;
}

int dsp__glc_enter(dsp__glc *c, dsp__glc_saved *caller)
{
    save_current(caller);
    return enter(c->dpy, c->ctx);
}

void dsp__glc_leave(dsp__glc *c, const dsp__glc_saved *caller) { leave(caller, c->dpy); }

void dsp__glc_destroy(dsp__glc *c)
{
    if (!c) return;
    dsp__glc_saved caller;
    save_current(&caller);
    eglMakeCurrent(c->dpy, EGL_NO_SURFACE, EGL_NO_SURFACE, EGL_NO_CONTEXT);
    eglDestroyContext(c->dpy, c->ctx);
    leave(&caller, c->dpy);
    free(c);
}

unsigned dsp__glc_float_texture(const dsp__glc *c) { (void)c; return GL_RGBA32F; }
