/* gl_backend.c - the OpenGL backend: OpenGL 3.3 core on a headless EGL
 * context, or OpenGL ES 3.0 on WebGL2 in the browser (gl_context.h; both
 * run the same GL and the same shaders after their #version line); the
 * scene drawn into an RGBA8 (or, for SPEC 10's samples, RGBA32F) + 32-bit
 * float depth framebuffer object and read back. The surface is the CPU's displacement
 * stage (displace/, the same dsp__surface and cache rule): its positions
 * and normals are uploaded when they change, so an animated frame costs one
 * 1.5 MB upload, and the vertex shader does SPEC 5 only. The mask is
 * order-independent: a discarded fragment never writes depth, and the
 * nearest survivor blends itself over the background computed in the same
 * shader. Triangles the logo masks whole (raster/mask.c, as the CPU's
 * binning skips them) are left out of the effect's index buffer: on
 * llvmpipe every triangle costs its 4x4 pixel blocks' shader runs even when
 * all of them discard. The projection is flipped in y so that framebuffer
 * row 0 is the image's top row. DSP__GL_PLAIN draws every triangle with no
 * effect, the baseline `displace bench` measures the backend against. */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "gl/gl_backend.h"
#include "gl/gl_api.h"
#include "gl/gl_context.h"
#include "core/content_key.h"
#include "core/error.h"
#include "gl/shaders.h"
#include "pipeline.h"
#include "scene.h"

typedef struct tex { GLuint id; uint64_t key; int w, h, kind; } tex;   /* key: the content's (content_key.h) */

struct dsp__gl {
    dsp__glc *ctx;                 /* gl_context.h */
    GLuint prog[2][3][2];          /* [background pass][background kind - COLOR][cube env] */
    GLuint prog_plain, vao, vbo_pos, vbo_uv, fbo, rb_color, rb_depth;
    GLuint ibo_all, ibo_shown;     /* every triangle (the plain draw); those the mask leaves (the effect) */
    GLsizei nshown;                /* indices in ibo_shown */
    int fb_w, fb_h, fb_float;
    GLint max_texture, max_renderbuffer;   /* the driver's limits, asked once */
    char device[128];              /* GL_RENDERER */
    dsp__surface surface;          /* the displaced surface, as the CPU backend keeps it */
    unsigned pos_version, uv_version;   /* the grid's, when the buffers were last filled */
    int uploaded;
    dsp__mask mask;                /* of the last logo */
    dsp__mask_key shown_for;       /* what ibo_shown was made for */
    tex logo, env, background;
};

static GLuint compile(GLenum kind, const char *defines, const char *src)
{
    const char *parts[3] = {dsp__glc_glsl_header, defines, src};
    GLuint s = glCreateShader(kind);
    glShaderSource(s, 3, parts, NULL);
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

static GLuint link(const char *vs, const char *fs, const char *defines)
{
    GLuint v = compile(GL_VERTEX_SHADER, "", vs), f = compile(GL_FRAGMENT_SHADER, defines, fs), p = 0;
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

/* The effect's program for a pass, background kind and environment layout,
 * linked when first asked for (0: it did not link). */
static GLuint effect_program(dsp__gl *g, int background_pass, dsp_background bg, int cube)
{
    GLuint *p = &g->prog[background_pass][bg - DSP_BACKGROUND_COLOR][cube];
    if (!*p) {
        char defines[96];
        snprintf(defines, sizeof defines, "#define BACKGROUND_PASS %d\n#define BG_KIND %d\n#define ENV_CUBE %d\n",
                 background_pass, (int)bg, cube);
        *p = link(background_pass ? dsp__gl_vs_background : dsp__gl_vs, dsp__gl_fs, defines);
    }
    return *p;
}

dsp_result dsp__gl_create(dsp__gl **out, char *err, size_t n)
{
    *out = NULL;
    dsp__gl *g = calloc(1, sizeof *g);
    if (!g) return dsp__fail(err, n, DSP_ERR_NOMEM, "GL backend: out of memory");
    dsp__glc_saved caller;
    const char *why = NULL;
    if (!(g->ctx = dsp__glc_create(&caller, &why))) {
        free(g);
        return dsp__fail(err, n, DSP_ERR_UNSUPPORTED, "GL backend: %s", why);
    }
    const GLubyte *name = glGetString(GL_RENDERER);
    snprintf(g->device, sizeof g->device, "%s", name ? (const char *)name : "unknown");
    g->prog_plain = link(dsp__gl_vs_plain, dsp__gl_fs_plain, "");
    if (!g->prog_plain || !effect_program(g, 0, DSP_BACKGROUND_COLOR, 0)) {
        dsp__glc_leave(g->ctx, &caller);
        dsp__fail(err, n, DSP_ERR_UNSUPPORTED, "GL backend: the shaders do not compile on %s", g->device);
        dsp__gl_destroy(g);
        return DSP_ERR_UNSUPPORTED;
    }
    glGenVertexArrays(1, &g->vao);
    GLuint b[4];
    glGenBuffers(4, b);
    g->vbo_pos = b[0]; g->vbo_uv = b[1]; g->ibo_all = b[2]; g->ibo_shown = b[3];
    glGetIntegerv(GL_MAX_TEXTURE_SIZE, &g->max_texture);
    glGetIntegerv(GL_MAX_RENDERBUFFER_SIZE, &g->max_renderbuffer);
    dsp__glc_leave(g->ctx, &caller);
    *out = g;
    return DSP_OK;
}

void dsp__gl_destroy(dsp__gl *g)
{
    if (!g) return;
    dsp__glc_saved caller;
    if (g->ctx && dsp__glc_enter(g->ctx, &caller)) {
        GLuint t[3] = {g->logo.id, g->env.id, g->background.id};
        GLuint b[4] = {g->vbo_pos, g->vbo_uv, g->ibo_all, g->ibo_shown};
        glDeleteTextures(3, t);
        glDeleteBuffers(4, b);
        glDeleteVertexArrays(1, &g->vao);
        glDeleteFramebuffers(1, &g->fbo);
        glDeleteRenderbuffers(1, &g->rb_color);
        glDeleteRenderbuffers(1, &g->rb_depth);
        for (int k = 0; k < 12; k++) glDeleteProgram((&g->prog[0][0][0])[k]);
        glDeleteProgram(g->prog_plain);
        dsp__glc_leave(g->ctx, &caller);
    }
    dsp__glc_destroy(g->ctx);
    dsp__surface_free(&g->surface);
    dsp__mask_free(&g->mask);
    free(g);
}

/* Uploads img (of content key `key`) unless the same content is already
 * there, filtered bilinearly and clamped at the edges: 0 RGBA, 1 RGBA
 * repeating in s (equirectangular), 2 a cube map of SPEC 7's layouts. */
static void upload(const dsp__gl *g, tex *t, const dsp_image *img, uint64_t key, int kind)
{
    const GLenum fmt = dsp__glc_float_texture(g->ctx);
    if (t->id && t->key == key && t->w == img->width && t->h == img->height && t->kind == kind) return;
    if (t->id) glDeleteTextures(1, &t->id);
    glGenTextures(1, &t->id);
    GLenum target = kind == 2 ? GL_TEXTURE_CUBE_MAP : GL_TEXTURE_2D;
    glBindTexture(target, t->id);
    glTexParameteri(target, GL_TEXTURE_MIN_FILTER, GL_LINEAR);
    glTexParameteri(target, GL_TEXTURE_MAG_FILTER, GL_LINEAR);
    glTexParameteri(target, GL_TEXTURE_WRAP_S, kind == 1 ? GL_REPEAT : GL_CLAMP_TO_EDGE);
    glTexParameteri(target, GL_TEXTURE_WRAP_T, GL_CLAMP_TO_EDGE);
    glTexParameteri(target, GL_TEXTURE_WRAP_R, GL_CLAMP_TO_EDGE);
    glPixelStorei(GL_UNPACK_ALIGNMENT, 4);
    if (kind == 2) {
        dsp__env e;
        dsp__env_init(&e, img, 0);
        glPixelStorei(GL_UNPACK_ROW_LENGTH, img->width);
        for (int f = 0; f < 6; f++)
            glTexImage2D(GL_TEXTURE_CUBE_MAP_POSITIVE_X + f, 0, (GLint)fmt, e.face, e.face, 0, GL_RGBA, GL_FLOAT,
                         img->rgba + ((size_t)e.origin[f][1] * img->width + e.origin[f][0]) * 4);
        glPixelStorei(GL_UNPACK_ROW_LENGTH, 0);
    } else {
        glTexImage2D(GL_TEXTURE_2D, 0, (GLint)fmt, img->width, img->height, 0, GL_RGBA, GL_FLOAT, img->rgba);
    }
    t->key = key;
    t->w = img->width;
    t->h = img->height;
    t->kind = kind;
}

/* The displaced surface (the CPU's stage, one thread), uploaded where it
 * changed: positions and normals as six arrays of floats (the grid's own
 * layout, no copy), texture coordinates and triangles with the grid. */
static dsp_result geometry(dsp__gl *g, const dsp__resolved *rs)
{
    dsp__surface *m = &g->surface;
    const dsp_image *sample;
    int displace;
    dsp_result e = dsp__surface_update(m, rs, &sample, &displace);
    if (e != DSP_OK) return e;
    if (displace) {
        dsp__grid_displace_rows(m, sample, 0, m->ny);
        dsp__grid_normal_rows(m, 0, m->ny);
    }
    glBindVertexArray(g->vao);
    const GLsizeiptr n = (GLsizeiptr)m->nverts * (GLsizeiptr)sizeof(float);
    if (!g->uploaded || g->uv_version != m->uv_version) {
        glBindBuffer(GL_ARRAY_BUFFER, g->vbo_uv);
        glBufferData(GL_ARRAY_BUFFER, 2 * n, m->uv, GL_STATIC_DRAW);
        glBindBuffer(GL_ELEMENT_ARRAY_BUFFER, g->ibo_all);
        glBufferData(GL_ELEMENT_ARRAY_BUFFER, (GLsizeiptr)m->ntris * 3 * (GLsizeiptr)sizeof(uint32_t), m->idx,
                     GL_STATIC_DRAW);
        glEnableVertexAttribArray(6);
        glVertexAttribPointer(6, 2, GL_FLOAT, GL_FALSE, 0, NULL);
    }
    if (!g->uploaded || g->uv_version != m->uv_version || g->pos_version != m->pos_version) {
        glBindBuffer(GL_ARRAY_BUFFER, g->vbo_pos);
        glBufferData(GL_ARRAY_BUFFER, 6 * n, NULL, GL_STREAM_DRAW);   /* orphaned: no wait on the last frame */
        for (int k = 0; k < 6; k++) {
            glBufferSubData(GL_ARRAY_BUFFER, k * n, n, k < 3 ? m->pos[k] : m->nrm[k - 3]);
            glEnableVertexAttribArray((GLuint)k);
            glVertexAttribPointer((GLuint)k, 1, GL_FLOAT, GL_FALSE, 0, (const void *)(k * n));
        }
    }
    g->uv_version = m->uv_version;
    g->pos_version = m->pos_version;
    g->uploaded = 1;
    return DSP_OK;
}

/* The effect's triangles: those the logo does not mask whole at this
 * cutoff, in SPEC 3 order (a depth tie between two of them is decided as
 * before), made again when the triangles, the logo or the cutoff change. */
static dsp_result shown_triangles(dsp__gl *g, const dsp__resolved *rs, float cutoff)
{
    const dsp__surface *m = &g->surface;
    dsp__mask_key key = dsp__mask_key_of(m, rs->logo_key, cutoff);
    if (dsp__mask_key_same(g->shown_for, key)) return DSP_OK;
    if (!dsp__mask_update(&g->mask, rs->logo, rs->logo_key)) return DSP_ERR_NOMEM;
    uint32_t *idx = malloc((size_t)m->ntris * 3 * sizeof *idx), n = 0;
    if (!idx) return DSP_ERR_NOMEM;
    for (uint32_t t = 0; t < m->ntris; t++)
        if (dsp__mask_classify_tri(&g->mask, cutoff, m, t) != DSP__MASK_DISCARD) {
            memcpy(idx + n, m->idx + 3 * (size_t)t, 3 * sizeof *idx);
            n += 3;
        }
    glBindBuffer(GL_ELEMENT_ARRAY_BUFFER, g->ibo_shown);
    glBufferData(GL_ELEMENT_ARRAY_BUFFER, (GLsizeiptr)n * (GLsizeiptr)sizeof *idx, idx, GL_STATIC_DRAW);
    free(idx);
    g->nshown = (GLsizei)n;
    g->shown_for = key;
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

static void uniforms(GLuint p, const dsp__frame *f)
{
    glUseProgram(p);
#define LOC(name) glGetUniformLocation(p, name)
    glUniformMatrix3fv(LOC("model"), 1, GL_FALSE, &f->model.m[0][0]);
    mat4 flip = {{{1, 0, 0, 0}, {0, -1, 0, 0}, {0, 0, 1, 0}, {0, 0, 0, 1}}};
    mat4 vp = dsp__mat4_mul(&flip, &f->view_proj);
    glUniformMatrix4fv(LOC("view_proj"), 1, GL_FALSE, &vp.m[0][0]);
    glUniform3f(LOC("eye"), f->eye.x, f->eye.y, f->eye.z);
    glUniform3f(LOC("fresnel"), f->fresnel_bias, f->fresnel_scale, f->fresnel_power);
    glUniformMatrix3fv(LOC("env_turn"), 1, GL_FALSE, &f->env.turn.m[0][0]);
    glUniform3f(LOC("material"), f->material.x, f->material.y, f->material.z);
    glUniform1f(LOC("cutoff"), f->cutoff);
    glUniform3f(LOC("bg_color"), f->background_color.x, f->background_color.y, f->background_color.z);
    glUniform2f(LOC("viewport"), (float)f->width, (float)f->height);
    glUniform3f(LOC("cam_right"), f->cam_right.x, f->cam_right.y, f->cam_right.z);
    glUniform3f(LOC("cam_up"), f->cam_up.x, f->cam_up.y, f->cam_up.z);
    glUniform3f(LOC("cam_fwd"), f->cam_fwd.x, f->cam_fwd.y, f->cam_fwd.z);
    glUniform1f(LOC("tan_half_fov"), f->tan_half_fov);
    glUniform1f(LOC("view_aspect"), f->view_aspect);
    /* texture units: 1 logo, 2 env (2D or cube), 3 background */
    glUniform1i(LOC("logo"), 1);
    glUniform1i(LOC("env_map"), 2);
    glUniform1i(LOC("bg_image"), 3);
#undef LOC
}

/* The frame's textures on their units. */
static void textures(dsp__gl *g, const dsp__resolved *rs, int cube)
{
    glActiveTexture(GL_TEXTURE1);
    upload(g, &g->logo, rs->logo, rs->logo_key, 0);
    glActiveTexture(GL_TEXTURE2);
    upload(g, &g->env, rs->env, dsp__asset_key(rs->env), cube ? 2 : 1);
    if (rs->background_image) {
        glActiveTexture(GL_TEXTURE3);
        upload(g, &g->background, rs->background_image, dsp__image_key(rs->background_image), 0);
    }
}

static dsp_result draw(dsp__gl *g, const dsp__resolved *rs, const dsp__frame *f, uint8_t *rgba, dsp__gl_mode mode);

dsp_result dsp__gl_render(dsp__gl *g, const dsp__resolved *rs, const dsp__frame *f, uint8_t *rgba,
                          dsp__gl_mode mode)
{
    dsp__glc_saved caller;
    dsp_result r = dsp__glc_enter(g->ctx, &caller) ? draw(g, rs, f, rgba, mode) : DSP_ERR_UNSUPPORTED;
    dsp__glc_leave(g->ctx, &caller);
    return r;
}

static dsp_result draw(dsp__gl *g, const dsp__resolved *rs, const dsp__frame *f, uint8_t *rgba, dsp__gl_mode mode)
{
    const GLint max_tex = g->max_texture, max_rb = g->max_renderbuffer;
    const dsp_image *imgs[3] = {rs->logo, rs->env, rs->background_image};
    for (int k = 0; k < 3; k++)
        if (imgs[k] && (imgs[k]->width > max_tex || imgs[k]->height > max_tex)) return DSP_ERR_TOO_LARGE;
    if (f->width > max_rb || f->height > max_rb) return DSP_ERR_TOO_LARGE;
    dsp_result r = geometry(g, rs);
    if (r != DSP_OK) return r;
    framebuffer(g, f->width, f->height, f->samples != NULL);
    glBindFramebuffer(GL_FRAMEBUFFER, g->fbo);
    glViewport(0, 0, f->width, f->height);
    glBindVertexArray(g->vao);
    /* The background everywhere, then the surface over it. A colour is a
     * clear (the float converted to 8 bits as dsp__unorm8 does: rounded). */
    const vec3 bc = f->background_color;
    glClearColor(bc.x, bc.y, bc.z, 1.0f);
    glClearDepth(1.0);
    glClear(GL_COLOR_BUFFER_BIT | GL_DEPTH_BUFFER_BIT);
    int cube = f->env.layout != DSP__ENV_EQUIRECT;
    GLuint p = g->prog_plain, ibo = g->ibo_all;
    GLsizei count = (GLsizei)(3 * g->surface.ntris);
    if (mode == DSP__GL_EFFECT) {
        if ((r = shown_triangles(g, rs, f->cutoff)) != DSP_OK) return r;
        ibo = g->ibo_shown;
        count = g->nshown;
        textures(g, rs, cube);
        if (f->background != DSP_BACKGROUND_COLOR) {
            GLuint pb = effect_program(g, 1, f->background, cube);
            if (!pb) return DSP_ERR_UNSUPPORTED;
            glDisable(GL_DEPTH_TEST);
            uniforms(pb, f);
            glDrawArrays(GL_TRIANGLES, 0, 3);
        }
        if (!(p = effect_program(g, 0, f->background, cube))) return DSP_ERR_UNSUPPORTED;
    }
    glEnable(GL_DEPTH_TEST);
    glDepthFunc(GL_LESS);
    uniforms(p, f);
    glBindBuffer(GL_ELEMENT_ARRAY_BUFFER, ibo);   /* the VAO's */
    glDrawElements(GL_TRIANGLES, count, GL_UNSIGNED_INT, NULL);
    glPixelStorei(GL_PACK_ALIGNMENT, 1);
    if (f->samples) glReadPixels(0, 0, f->width, f->height, GL_RGBA, GL_FLOAT, f->samples);
    else glReadPixels(0, 0, f->width, f->height, GL_RGBA, GL_UNSIGNED_BYTE, rgba);
    return glGetError() == GL_NO_ERROR ? DSP_OK : DSP_ERR_UNSUPPORTED;
}

const char *dsp__gl_device(const dsp__gl *g) { return g->device; }
int dsp__gl_built(void) { return 1; }
