/* gl_backend.c - the OpenGL 3.3 core backend: a headless EGL context
 * (surfaceless platform, else the first EGL device, else the default
 * display) with functions loaded by libepoxy; the scene drawn into an
 * RGBA8 + 32-bit float depth framebuffer object and read back. The grid is a
 * static vertex buffer of (i, j) and the height map a texture: the vertex
 * shader displaces, so an animated frame changes only uniforms. Meshes are
 * displaced on the CPU (SPEC 9) and uploaded. The mask is order-independent:
 * a discarded fragment never writes depth, and the nearest survivor blends
 * itself over the background computed in the same shader. The projection is
 * flipped in y so that framebuffer row 0 is the image's top row. */
#include <epoxy/egl.h>
#include <epoxy/gl.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "gl/gl_backend.h"
#include "gl/shaders.h"
#include "pipeline.h"
#include "scene.h"

typedef struct tex { GLuint id; const dsp_image *src; int w, h, kind; } tex;

struct dsp__gl {
    EGLDisplay dpy;
    EGLContext ctx;
    GLuint prog, prog_bg, vao, vbo[3], ibo, fbo, rb_color, rb_depth;
    int fb_w, fb_h, fb_float;
    GLsizei nidx;
    /* what the vertex buffers hold */
    int grid_x, grid_y;
    const dsp_mesh *mesh;
    int subdiv;
    const dsp_image *mesh_height;
    float mesh_strength, mesh_midlevel;
    tex height, logo, env, background;
};

static EGLDisplay open_display(void)
{
    if (epoxy_has_egl_extension(EGL_NO_DISPLAY, "EGL_MESA_platform_surfaceless")) {
        EGLDisplay d = eglGetPlatformDisplayEXT(EGL_PLATFORM_SURFACELESS_MESA, EGL_DEFAULT_DISPLAY, NULL);
        if (d != EGL_NO_DISPLAY && eglInitialize(d, NULL, NULL)) return d;
    }
    if (epoxy_has_egl_extension(EGL_NO_DISPLAY, "EGL_EXT_device_enumeration")) {
        EGLDeviceEXT dev[8];
        EGLint n = 0;
        if (eglQueryDevicesEXT(8, dev, &n) && n > 0) {
            EGLDisplay d = eglGetPlatformDisplayEXT(EGL_PLATFORM_DEVICE_EXT, dev[0], NULL);
            if (d != EGL_NO_DISPLAY && eglInitialize(d, NULL, NULL)) return d;
        }
    }
    EGLDisplay d = eglGetDisplay(EGL_DEFAULT_DISPLAY);
    return d != EGL_NO_DISPLAY && eglInitialize(d, NULL, NULL) ? d : EGL_NO_DISPLAY;
}

static GLuint compile(GLenum kind, const char *src)
{
    GLuint s = glCreateShader(kind);
    glShaderSource(s, 1, &src, NULL);
    glCompileShader(s);
    GLint ok = 0;
    glGetShaderiv(s, GL_COMPILE_STATUS, &ok);
    if (!ok) {
        char log[2048];
        glGetShaderInfoLog(s, sizeof log, NULL, log);
        fprintf(stderr, "displace: GLSL: %s\n", log);
        glDeleteShader(s);
        return 0;
    }
    return s;
}

static GLuint link(const char *vs, const char *fs)
{
    GLuint v = compile(GL_VERTEX_SHADER, vs), f = compile(GL_FRAGMENT_SHADER, fs), p = 0;
    if (v && f) {
        p = glCreateProgram();
        glAttachShader(p, v);
        glAttachShader(p, f);
        glLinkProgram(p);
        GLint ok = 0;
        glGetProgramiv(p, GL_LINK_STATUS, &ok);
        if (!ok) { glDeleteProgram(p); p = 0; }
    }
    if (v) glDeleteShader(v);
    if (f) glDeleteShader(f);
    return p;
}

dsp_result dsp__gl_create(dsp__gl **out)
{
    *out = NULL;
    dsp__gl *g = calloc(1, sizeof *g);
    if (!g) return DSP_ERR_NOMEM;
    g->dpy = open_display();
    static const EGLint attrs[] = {EGL_CONTEXT_MAJOR_VERSION, 3, EGL_CONTEXT_MINOR_VERSION, 3,
                                   EGL_CONTEXT_OPENGL_PROFILE_MASK, EGL_CONTEXT_OPENGL_CORE_PROFILE_BIT, EGL_NONE};
    if (g->dpy == EGL_NO_DISPLAY || !eglBindAPI(EGL_OPENGL_API) ||
        !(g->ctx = eglCreateContext(g->dpy, EGL_NO_CONFIG_KHR, EGL_NO_CONTEXT, attrs)) ||
        !eglMakeCurrent(g->dpy, EGL_NO_SURFACE, EGL_NO_SURFACE, g->ctx)) {
        dsp__gl_destroy(g);
        return DSP_ERR_UNSUPPORTED;
    }
    g->prog = link(dsp__gl_vs, dsp__gl_fs);
    g->prog_bg = link(dsp__gl_vs_background, dsp__gl_fs);
    if (!g->prog || !g->prog_bg) {
        dsp__gl_destroy(g);
        return DSP_ERR_UNSUPPORTED;
    }
    glGenVertexArrays(1, &g->vao);
    glGenBuffers(3, g->vbo);
    glGenBuffers(1, &g->ibo);
    glDisable(GL_TEXTURE_CUBE_MAP_SEAMLESS);     /* SPEC 7: clamped per face */
    *out = g;
    return DSP_OK;
}

void dsp__gl_destroy(dsp__gl *g)
{
    if (!g) return;
    if (g->ctx) {
        eglMakeCurrent(g->dpy, EGL_NO_SURFACE, EGL_NO_SURFACE, g->ctx);
        GLuint t[4] = {g->height.id, g->logo.id, g->env.id, g->background.id};
        glDeleteTextures(4, t);
        glDeleteBuffers(3, g->vbo);
        glDeleteBuffers(1, &g->ibo);
        glDeleteVertexArrays(1, &g->vao);
        glDeleteFramebuffers(1, &g->fbo);
        glDeleteRenderbuffers(1, &g->rb_color);
        glDeleteRenderbuffers(1, &g->rb_depth);
        glDeleteProgram(g->prog);
        glDeleteProgram(g->prog_bg);
        eglMakeCurrent(g->dpy, EGL_NO_SURFACE, EGL_NO_SURFACE, EGL_NO_CONTEXT);
        eglDestroyContext(g->dpy, g->ctx);
    }
    if (g->dpy != EGL_NO_DISPLAY) eglTerminate(g->dpy);
    free(g);
}

static void tex_params(GLenum target, GLint filter)
{
    glTexParameteri(target, GL_TEXTURE_MIN_FILTER, filter);
    glTexParameteri(target, GL_TEXTURE_MAG_FILTER, filter);
    glTexParameteri(target, GL_TEXTURE_WRAP_S, GL_CLAMP_TO_EDGE);
    glTexParameteri(target, GL_TEXTURE_WRAP_T, GL_CLAMP_TO_EDGE);
    glTexParameteri(target, GL_TEXTURE_WRAP_R, GL_CLAMP_TO_EDGE);
}

/* Uploads img unless it is the one already there. kind: 0 RGBA, 1 luma
 * (height), 2 cube map (SPEC 7 layouts). */
static void upload(tex *t, const dsp_image *img, int kind)
{
    if (t->id && t->src == img && t->w == img->width && t->h == img->height && t->kind == kind) return;
    if (t->id) glDeleteTextures(1, &t->id);
    glGenTextures(1, &t->id);
    glPixelStorei(GL_UNPACK_ALIGNMENT, 4);
    if (kind == 2) {
        dsp__env e;
        dsp__env_init(&e, img, 0);
        glBindTexture(GL_TEXTURE_CUBE_MAP, t->id);
        tex_params(GL_TEXTURE_CUBE_MAP, GL_LINEAR);
        glPixelStorei(GL_UNPACK_ROW_LENGTH, img->width);
        for (int f = 0; f < 6; f++)
            glTexImage2D(GL_TEXTURE_CUBE_MAP_POSITIVE_X + f, 0, GL_RGBA32F, e.face, e.face, 0, GL_RGBA, GL_FLOAT,
                         img->rgba + ((size_t)e.origin[f][1] * img->width + e.origin[f][0]) * 4);
        glPixelStorei(GL_UNPACK_ROW_LENGTH, 0);
    } else {
        glBindTexture(GL_TEXTURE_2D, t->id);
        tex_params(GL_TEXTURE_2D, GL_NEAREST);
        if (kind == 1) {
            size_t n = (size_t)img->width * img->height;
            float *l = malloc(n * sizeof *l);
            for (size_t i = 0; l && i < n; i++)
                l[i] = 0.2126f * img->rgba[4 * i] + 0.7152f * img->rgba[4 * i + 1] + 0.0722f * img->rgba[4 * i + 2];
            glTexImage2D(GL_TEXTURE_2D, 0, GL_R32F, img->width, img->height, 0, GL_RED, GL_FLOAT, l);
            free(l);
        } else {
            glTexImage2D(GL_TEXTURE_2D, 0, GL_RGBA32F, img->width, img->height, 0, GL_RGBA, GL_FLOAT, img->rgba);
        }
    }
    t->src = img;
    t->w = img->width;
    t->h = img->height;
    t->kind = kind;
}

static void buffer(GLuint vbo, GLenum target, size_t bytes, const void *data)
{
    glBindBuffer(target, vbo);
    glBufferData(target, (GLsizeiptr)bytes, data, GL_STATIC_DRAW);
}

/* The grid (i, j) and its triangles in SPEC 3 order, or the displaced mesh. */
static dsp_result geometry(dsp__gl *g, const dsp_scene *s, const dsp__resolved *v)
{
    glBindVertexArray(g->vao);
    if (!s->mesh) {
        if (!g->mesh && g->grid_x == v->grid_x && g->grid_y == v->grid_y) return DSP_OK;
        dsp__grid grid;
        memset(&grid, 0, sizeof grid);
        if (!dsp__grid_reserve(&grid, v->grid_x, v->grid_y)) return DSP_ERR_NOMEM;
        float *ij = malloc(sizeof(float) * 3 * (size_t)grid.nverts);
        if (!ij) { dsp__grid_free(&grid); return DSP_ERR_NOMEM; }
        for (int n = 0; n < grid.nverts; n++) {
            ij[3 * n] = (float)(n % grid.nx);
            ij[3 * n + 1] = (float)(n / grid.nx);
            ij[3 * n + 2] = 0.0f;
        }
        buffer(g->vbo[0], GL_ARRAY_BUFFER, sizeof(float) * 3 * grid.nverts, ij);
        buffer(g->ibo, GL_ELEMENT_ARRAY_BUFFER, sizeof(uint32_t) * 3 * grid.ntris, grid.idx);
        g->nidx = (GLsizei)(3 * grid.ntris);
        free(ij);
        dsp__grid_free(&grid);
        g->grid_x = v->grid_x;
        g->grid_y = v->grid_y;
        g->mesh = NULL;
    } else {
        if (g->mesh == s->mesh && g->subdiv == s->subdiv && g->mesh_height == v->height &&
            g->mesh_strength == v->strength && g->mesh_midlevel == s->midlevel)
            return DSP_OK;
        dsp__grid m;
        memset(&m, 0, sizeof m);
        dsp_result r = dsp__grid_set_mesh(&m, s->mesh, s->subdiv, v->height, v->strength, s->midlevel);
        if (r != DSP_OK) return r;
        float *a = malloc(sizeof(float) * 8 * (size_t)m.nverts);
        if (!a) { dsp__grid_free(&m); return DSP_ERR_NOMEM; }
        for (int k = 0; k < 3; k++)
            for (int n = 0; n < m.nverts; n++) {
                a[3 * n + k] = m.pos[k][n];
                a[3 * (size_t)m.nverts + 3 * n + k] = m.nrm[k][n];
            }
        memcpy(a + 6 * (size_t)m.nverts, m.uv, sizeof(float) * 2 * (size_t)m.nverts);
        buffer(g->vbo[0], GL_ARRAY_BUFFER, sizeof(float) * 3 * m.nverts, a);
        buffer(g->vbo[1], GL_ARRAY_BUFFER, sizeof(float) * 3 * m.nverts, a + 3 * (size_t)m.nverts);
        buffer(g->vbo[2], GL_ARRAY_BUFFER, sizeof(float) * 2 * m.nverts, a + 6 * (size_t)m.nverts);
        buffer(g->ibo, GL_ELEMENT_ARRAY_BUFFER, sizeof(uint32_t) * 3 * m.ntris, m.idx);
        g->nidx = (GLsizei)(3 * m.ntris);
        free(a);
        dsp__grid_free(&m);
        g->mesh = s->mesh;
        g->subdiv = s->subdiv;
        g->mesh_height = v->height;
        g->mesh_strength = v->strength;
        g->mesh_midlevel = s->midlevel;
        g->grid_x = g->grid_y = 0;
    }
    const int comps[3] = {3, 3, 2};
    for (int k = 0; k < 3; k++) {
        glBindBuffer(GL_ARRAY_BUFFER, g->vbo[k]);
        if (s->mesh || k == 0) {
            glEnableVertexAttribArray((GLuint)k);
            glVertexAttribPointer((GLuint)k, comps[k], GL_FLOAT, GL_FALSE, 0, NULL);
        } else {
            glDisableVertexAttribArray((GLuint)k);
        }
    }
    return DSP_OK;
}

/* RGBA8, or RGBA32F for SPEC 10's samples (kept unclamped for the mean). */
static void framebuffer(dsp__gl *g, int w, int h, int floats)
{
    if (g->fbo && g->fb_w == w && g->fb_h == h && g->fb_float == floats) return;
    if (!g->fbo) {
        glGenFramebuffers(1, &g->fbo);
        glGenRenderbuffers(1, &g->rb_color);
        glGenRenderbuffers(1, &g->rb_depth);
    }
    glBindRenderbuffer(GL_RENDERBUFFER, g->rb_color);
    glRenderbufferStorage(GL_RENDERBUFFER, floats ? GL_RGBA32F : GL_RGBA8, w, h);
    glBindRenderbuffer(GL_RENDERBUFFER, g->rb_depth);
    glRenderbufferStorage(GL_RENDERBUFFER, GL_DEPTH_COMPONENT32F, w, h);
    glBindFramebuffer(GL_FRAMEBUFFER, g->fbo);
    glFramebufferRenderbuffer(GL_FRAMEBUFFER, GL_COLOR_ATTACHMENT0, GL_RENDERBUFFER, g->rb_color);
    glFramebufferRenderbuffer(GL_FRAMEBUFFER, GL_DEPTH_ATTACHMENT, GL_RENDERBUFFER, g->rb_depth);
    g->fb_w = w;
    g->fb_h = h;
    g->fb_float = floats;
}

static void uniforms(GLuint p, const dsp__frame *f, const dsp_scene *s, const dsp__resolved *v, int grid_mode)
{
    glUseProgram(p);
#define LOC(name) glGetUniformLocation(p, name)
    glUniform1i(LOC("grid_mode"), grid_mode);
    glUniform2i(LOC("grid"), v->grid_x, v->grid_y);
    glUniform1f(LOC("aspect"), v->aspect);
    glUniform1f(LOC("strength"), v->strength);
    glUniform1f(LOC("midlevel"), s->midlevel);
    glUniformMatrix3fv(LOC("model"), 1, GL_FALSE, &f->model.m[0][0]);
    mat4 flip = {{{1, 0, 0, 0}, {0, -1, 0, 0}, {0, 0, 1, 0}, {0, 0, 0, 1}}};
    mat4 vp = dsp__mat4_mul(&flip, &f->view_proj);
    glUniformMatrix4fv(LOC("view_proj"), 1, GL_FALSE, &vp.m[0][0]);
    glUniform3f(LOC("eye"), f->eye.x, f->eye.y, f->eye.z);
    glUniform3f(LOC("fresnel"), f->fresnel_bias, f->fresnel_scale, f->fresnel_power);
    glUniform1i(LOC("env_layout"), f->env.layout != DSP__ENV_EQUIRECT);
    glUniformMatrix3fv(LOC("env_turn"), 1, GL_FALSE, &f->env.turn.m[0][0]);
    glUniform3f(LOC("material"), f->material.x, f->material.y, f->material.z);
    glUniform1f(LOC("cutoff"), f->cutoff);
    glUniform1i(LOC("bg_kind"), (int)f->background);
    glUniform3f(LOC("bg_color"), f->background_color.x, f->background_color.y, f->background_color.z);
    glUniform2f(LOC("viewport"), (float)f->width, (float)f->height);
    glUniform3f(LOC("cam_right"), f->cam_right.x, f->cam_right.y, f->cam_right.z);
    glUniform3f(LOC("cam_up"), f->cam_up.x, f->cam_up.y, f->cam_up.z);
    glUniform3f(LOC("cam_fwd"), f->cam_fwd.x, f->cam_fwd.y, f->cam_fwd.z);
    glUniform1f(LOC("tan_half_fov"), f->tan_half_fov);
    glUniform1f(LOC("aspect_wh"), f->aspect);
    /* texture units: 0 height, 1 logo, 2 env 2D, 3 env cube, 4 background */
    glUniform1i(LOC("height"), 0);
    glUniform1i(LOC("logo"), 1);
    glUniform1i(LOC("env2d"), 2);
    glUniform1i(LOC("env_cube"), 3);
    glUniform1i(LOC("bg_image"), 4);
#undef LOC
}

dsp_result dsp__gl_render(dsp__gl *g, const dsp_scene *s, const dsp__resolved *v, const dsp__frame *f, uint8_t *rgba)
{
    if (!eglMakeCurrent(g->dpy, EGL_NO_SURFACE, EGL_NO_SURFACE, g->ctx)) return DSP_ERR_UNSUPPORTED;
    GLint max_tex = 0, max_rb = 0;
    glGetIntegerv(GL_MAX_TEXTURE_SIZE, &max_tex);
    glGetIntegerv(GL_MAX_RENDERBUFFER_SIZE, &max_rb);
    const dsp_image *imgs[4] = {v->height, v->logo, v->env, s->background_image};
    for (int k = 0; k < 4; k++)
        if (imgs[k] && (imgs[k]->width > max_tex || imgs[k]->height > max_tex)) return DSP_ERR_TOO_LARGE;
    if (f->width > max_rb || f->height > max_rb) return DSP_ERR_TOO_LARGE;
    dsp_result r = geometry(g, s, v);
    if (r != DSP_OK) return r;
    glActiveTexture(GL_TEXTURE0);
    upload(&g->height, v->height, 1);
    glActiveTexture(GL_TEXTURE1);
    upload(&g->logo, v->logo, 0);
    int cube = f->env.layout != DSP__ENV_EQUIRECT;
    glActiveTexture(cube ? GL_TEXTURE3 : GL_TEXTURE2);
    upload(&g->env, v->env, cube ? 2 : 0);
    if (s->background_image) {
        glActiveTexture(GL_TEXTURE4);
        upload(&g->background, s->background_image, 0);
    }
    /* every unit bound, so that no sampler reads an unbound unit */
    glActiveTexture(GL_TEXTURE0); glBindTexture(GL_TEXTURE_2D, g->height.id);
    glActiveTexture(GL_TEXTURE1); glBindTexture(GL_TEXTURE_2D, g->logo.id);
    glActiveTexture(GL_TEXTURE2); glBindTexture(GL_TEXTURE_2D, cube ? g->logo.id : g->env.id);
    glActiveTexture(GL_TEXTURE3); glBindTexture(GL_TEXTURE_CUBE_MAP, cube ? g->env.id : 0);
    glActiveTexture(GL_TEXTURE4); glBindTexture(GL_TEXTURE_2D, s->background_image ? g->background.id : g->logo.id);
    framebuffer(g, f->width, f->height, f->samples != NULL);
    glBindFramebuffer(GL_FRAMEBUFFER, g->fbo);
    glViewport(0, 0, f->width, f->height);
    glBindVertexArray(g->vao);
    /* the background everywhere, then the surface over it */
    glDisable(GL_DEPTH_TEST);
    uniforms(g->prog_bg, f, s, v, 0);
    glUniform1i(glGetUniformLocation(g->prog_bg, "background_pass"), 1);
    glDrawArrays(GL_TRIANGLES, 0, 3);
    glClearDepth(1.0);
    glClear(GL_DEPTH_BUFFER_BIT);
    glEnable(GL_DEPTH_TEST);
    glDepthFunc(GL_LESS);
    uniforms(g->prog, f, s, v, s->mesh == NULL);
    glUniform1i(glGetUniformLocation(g->prog, "background_pass"), 0);
    glDrawElements(GL_TRIANGLES, g->nidx, GL_UNSIGNED_INT, NULL);
    glPixelStorei(GL_PACK_ALIGNMENT, 1);
    if (f->samples) glReadPixels(0, 0, f->width, f->height, GL_RGBA, GL_FLOAT, f->samples);
    else glReadPixels(0, 0, f->width, f->height, GL_RGBA, GL_UNSIGNED_BYTE, rgba);
    return glGetError() == GL_NO_ERROR ? DSP_OK : DSP_ERR_UNSUPPORTED;
}
