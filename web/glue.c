/* glue.c - the web page's door into libdisplace, built by emscripten
 * (scripts/web.sh): a CPU renderer and, where the page's canvas #dsp-gl
 * gives a WebGL2 context, a GL one, on the page's thread; a scene the page
 * sets a parameter at a time by the flags' names; frames into a buffer the
 * page reads. The public API, as an embedder would use it, and the
 * library's own .hdr decoder (the page decodes PNG and JPEG with the
 * browser and hands RGBA8 in). */
#include <emscripten/emscripten.h>
#include <stdlib.h>
#include <string.h>

#include "displace.h"
#include "load/decode.h"

static dsp_renderer *renderers[2];   /* CPU, GL */
static dsp_scene base;            /* every live parameter explicit, the eye following the time */
static dsp_animation anim;
static dsp_image height, logo, env;
static uint8_t *frame;
static size_t frame_bytes;
static char message[256];

static dsp_image *slot_of(int kind) { return kind == 0 ? &height : kind == 1 ? &logo : &env; }

/* The scene takes the images the page gave (NULL: the built-ins). */
static void attach(void)
{
    base.height_map = height.rgba ? &height : NULL;
    base.logo = logo.rgba ? &logo : NULL;
    base.env = env.rgba ? &env : NULL;
}

/* The defaults of every parameter the page shows, as the viewer's panel. */
static void reset(void)
{
    dsp_scene resolved, none = {0};
    dsp_scene_resolve(&none, &resolved);
    memset(&base, 0, sizeof base);
    base.zero_is_value = DSP_ZERO_STRENGTH | DSP_ZERO_FRESNEL_SCALE | DSP_ZERO_MATERIAL;
    base.strength = resolved.strength;
    base.fresnel_scale = resolved.fresnel_scale;
    base.fresnel_power = resolved.fresnel_power;
    base.material = resolved.material;
    base.fov_deg = resolved.fov_deg;
    attach();
    memset(&anim, 0, sizeof anim);
}

/* The renderer of backend 0 (CPU) or 1 (GL, WebGL2): "" when it is there,
 * else why not. */
EMSCRIPTEN_KEEPALIVE const char *web_init(int gl)
{
    if (!renderers[gl]) {
        dsp_renderer_desc d = {.threads = 1, .backend = gl ? DSP_BACKEND_GL : DSP_BACKEND_CPU};
        if (dsp_renderer_create(&d, &renderers[gl], message, sizeof message) != DSP_OK) return message;
    }
    static int ready;
    if (!ready) reset();
    ready = 1;
    return "";
}

EMSCRIPTEN_KEEPALIVE const char *web_device(int gl) { return renderers[gl] ? dsp_renderer_device(renderers[gl]) : ""; }

/* The GLSL the GL backend runs, vertex (0) or pixel stage (1), after the
 * #version line and the variant's defines. */
EMSCRIPTEN_KEEPALIVE const char *web_shader(int stage) { return dsp_gl_shader(stage); }

EMSCRIPTEN_KEEPALIVE void web_reset(void) { reset(); }

/* Sets parameter `name` (a flag's name; a vector's parts as NAME-x ...);
 * 0 when there is no such parameter. Values are checked by the render. */
EMSCRIPTEN_KEEPALIVE int web_set(const char *name, double value)
{
    const float v = (float)value;
    static const struct { const char *name; size_t at; } floats[] = {
        {"strength", offsetof(dsp_scene, strength)},       {"midlevel", offsetof(dsp_scene, midlevel)},
        {"fresnel-bias", offsetof(dsp_scene, fresnel_bias)}, {"fresnel-scale", offsetof(dsp_scene, fresnel_scale)},
        {"fresnel-power", offsetof(dsp_scene, fresnel_power)}, {"material-r", offsetof(dsp_scene, material.x)},
        {"material-g", offsetof(dsp_scene, material.y)},   {"material-b", offsetof(dsp_scene, material.z)},
        {"cutoff", offsetof(dsp_scene, alpha_cutoff)},     {"env-yaw", offsetof(dsp_scene, env_yaw)},
        {"rotate-pitch", offsetof(dsp_scene, rotate_deg.x)}, {"rotate-yaw", offsetof(dsp_scene, rotate_deg.y)},
        {"rotate-roll", offsetof(dsp_scene, rotate_deg.z)}, {"fov", offsetof(dsp_scene, fov_deg)},
        {"eye-x", offsetof(dsp_scene, eye.x)},             {"eye-y", offsetof(dsp_scene, eye.y)},
        {"eye-z", offsetof(dsp_scene, eye.z)},
    };
    for (size_t k = 0; k < sizeof floats / sizeof *floats; k++)
        if (!strcmp(name, floats[k].name)) {
            memcpy((char *)&base + floats[k].at, &v, sizeof v);
            return 1;
        }
    if (!strcmp(name, "pulse")) anim.pulse_bpm = v;
    else if (!strcmp(name, "background")) base.background = value >= 1 ? DSP_BACKGROUND_ENV : DSP_BACKGROUND_DEFAULT;
    else return 0;
    return 1;
}

/* The image the page decoded (RGBA, row 0 at the top, 8 or 16 bits a
 * sample: the browser's decoder or png16.js) as the height map (kind 0),
 * the logo (1) or the environment (2); w = 0 restores the built-in. The
 * values as our PNG decoder gives them: v * (1 / (2^bits - 1)). */
EMSCRIPTEN_KEEPALIVE const char *web_image(int kind, int w, int h, int bits, const void *rgba)
{
    dsp_image img = {0};
    if (w > 0 && h > 0) {   /* the previous image stays when this one cannot be had */
        if ((size_t)w * h > DSP_MAX_IMAGE_PIXELS || w > DSP_MAX_IMAGE_SIDE || h > DSP_MAX_IMAGE_SIDE) return "over the image limit";
        if (!(img.rgba = malloc(sizeof(float) * 4 * (size_t)w * h))) return "out of memory";
        const size_t n = 4 * (size_t)w * h;
        if (bits == 16) {
            const uint16_t *v = rgba;
            for (size_t k = 0; k < n; k++) img.rgba[k] = (float)v[k] * (1.0f / 65535.0f);
        } else {
            const uint8_t *v = rgba;
            for (size_t k = 0; k < n; k++) img.rgba[k] = (float)v[k] * (1.0f / 255.0f);
        }
        img.width = w;
        img.height = h;
        img.channels = 4;
    }
    dsp_image_free(slot_of(kind));
    *slot_of(kind) = img;
    attach();
    return "";
}

/* A Radiance .hdr file (its bytes) decoded by the library's own decoder
 * (load/hdr.c, the one `displace` uses, with its size limits) into slot
 * `kind` as web_image; "" or the reason, the slot unchanged then. */
EMSCRIPTEN_KEEPALIVE const char *web_hdr(int kind, const uint8_t *data, int size, const char *name)
{
    dsp_image img;
    if (dsp__decode_hdr(data, (size_t)size, name, &img, message, sizeof message) != DSP_OK) return message;
    dsp_image_free(slot_of(kind));
    *slot_of(kind) = img;
    attach();
    return "";
}

/* Renders the frame of time t at w x h on backend gl (web_init first); the
 * RGBA8 pixels, or NULL with web_error() saying why. follow_eye 0: the eye
 * set by eye-x .. eye-z. */
EMSCRIPTEN_KEEPALIVE const uint8_t *web_frame(int w, int h, double t, int follow_eye, int gl)
{
    dsp_renderer *renderer = renderers[gl != 0];
    if (!renderer) {
        strcpy(message, "that renderer is not there");
        return NULL;
    }
    size_t need = (size_t)w * (size_t)h * 4;
    if (w < 1 || h < 1 || w > 4096 || h > 4096) {
        strcpy(message, "size: 1x1 .. 4096x4096");
        return NULL;
    }
    if (need > frame_bytes) {
        uint8_t *p = realloc(frame, need);
        if (!p) { strcpy(message, "out of memory"); return NULL; }
        frame = p;
        frame_bytes = need;
    }
    dsp_scene b = base, s;
    b.width = w;
    b.height = h;
    b.time = (float)t;
    if (follow_eye) b.eye = (dsp_vec3){0, 0, 0};
    dsp_animation_scene(&anim, &b, (float)t, &s);
    if (dsp_render(renderer, &s, frame) != DSP_OK) {
        strncpy(message, dsp_renderer_error(renderer), sizeof message - 1);
        return NULL;
    }
    return frame;
}

EMSCRIPTEN_KEEPALIVE const char *web_error(void) { return message; }
EMSCRIPTEN_KEEPALIVE const char *web_build(void) { return dsp_build_info(); }
