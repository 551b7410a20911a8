/* view.c - `displace view`: the effect in a window (SDL2), in real time: the
 * camera path and the pulse of `animate`, frames/s in the title, the keys of
 * the original effect browser. Either backend renders into RGBA that is
 * streamed into an SDL texture. State changes are printed on stdout, one
 * line each, so scripts (and the tests, through xdotool) can follow them. */
#include <SDL2/SDL.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "anim.h"
#include "commands.h"
#include "core/dynlib.h"

#define SDL_FUNCS(X) \
    X(SDL_CreateRenderer) X(SDL_CreateTexture) X(SDL_CreateWindow) X(SDL_DestroyRenderer) \
    X(SDL_DestroyTexture) X(SDL_DestroyWindow) X(SDL_GetCurrentVideoDriver) X(SDL_GetError) \
    X(SDL_GetPerformanceCounter) X(SDL_GetPerformanceFrequency) X(SDL_Init) X(SDL_PollEvent) X(SDL_Quit) \
    X(SDL_RenderClear) X(SDL_RenderCopy) X(SDL_RenderPresent) X(SDL_RenderReadPixels) X(SDL_SetHint) \
    X(SDL_SetWindowTitle) X(SDL_UpdateTexture) X(SDL_WasInit)
DSP__DYNLIB(sdl, DSP_SONAME_SDL2, SDL_FUNCS)

static const char keys_help[] =
    "Keys: Space pause | R reset | Esc, Q quit | Up, Down strength | [ ] fresnel power |\n"
    "      B background | E environment yaw +15 | S screenshot PNG | Ctrl+S save the scene |\n"
    "      drag: orbit | wheel: zoom\n";

typedef struct view_state {
    double t;
    int paused, orbit, bg;          /* bg: 0 colour, 1 env, 2 image (when given) */
    float strength_k, power, yaw_add;
    float orbit_yaw, orbit_pitch, orbit_dist;
} view_state;

static void reset(view_state *v, const cli_options *o)
{
    v->t = o->scene.time;
    v->paused = o->pause;
    v->orbit = 0;
    v->bg = o->scene.background == DSP_BACKGROUND_ENV ? 1 : o->scene.background == DSP_BACKGROUND_IMAGE ? 2 : 0;
    v->strength_k = 1.0f;
    v->power = o->scene.fresnel_power > 0 ? o->scene.fresnel_power : 2.0f;
    v->yaw_add = 0;
}

/* The scene as the viewer changed it, before the animation: what Ctrl+S
 * saves, so that `render --scene` animates it the same way. */
static void base_at(const view_state *v, const cli_options *o, dsp_scene *b)
{
    *b = o->scene;
    b->has_strength = true;
    b->strength = (o->scene.has_strength ? o->scene.strength : 0.05f) * v->strength_k;
    b->fresnel_power = v->power;
    b->env_yaw += v->yaw_add;
    b->background = v->bg == 1 ? DSP_BACKGROUND_ENV : v->bg == 2 ? DSP_BACKGROUND_IMAGE : DSP_BACKGROUND_COLOR;
    if (v->bg == 0 && o->scene.background != DSP_BACKGROUND_COLOR) b->background = DSP_BACKGROUND_DEFAULT;
    if (v->orbit) {
        b->has_eye = true;
        b->eye.x = b->target.x + v->orbit_dist * cosf(v->orbit_pitch) * sinf(v->orbit_yaw);
        b->eye.y = b->target.y + v->orbit_dist * sinf(v->orbit_pitch);
        b->eye.z = b->target.z + v->orbit_dist * cosf(v->orbit_pitch) * cosf(v->orbit_yaw);
    }
}

static void scene_at(const view_state *v, const cli_options *o, dsp_scene *s)
{
    dsp_scene b;
    base_at(v, o, &b);
    cli_anim o2 = o->anim;   /* an environment yaw range turns from where E left it */
    o2.yaw_end += v->yaw_add;
    cli_anim_scene(&o2, &b, (float)v->t, s);
}

static int screenshot(SDL_Renderer *sr, int w, int h, const char *path)
{
    uint8_t *px = malloc((size_t)w * h * 4);
    char err[512];
    int ok = px && sdl.SDL_RenderReadPixels(sr, NULL, SDL_PIXELFORMAT_RGBA32, px, w * 4) == 0 &&
             dsp_write_png(path, px, w, h, err, sizeof err) == DSP_OK;
    if (ok) printf("screenshot %s\n", path);
    else fprintf(stderr, "displace view: screenshot %s failed\n", path);
    free(px);
    return ok;
}

int cmd_view(int argc, char **argv)
{
    cli_options o;
    int rc = cli_parse(argc, argv, 2, CLI_VIEW, "view", &o);
    if (rc == -1) {
        printf("Usage: displace view [options]\n\n"
               "Shows the effect in a window in real time (X11 or Wayland): the camera path and\n"
               "the pulse of `animate`, frames/s in the title.\n\n%s\n"
               "  --backend cpu|gl        the renderer (default cpu)\n"
               "  --pulse BPM, --pulse-audio FILE.wav, --fps N   as for animate\n"
               "  --pause                 start paused (at --time)\n"
               "  --screenshot-after N -o FILE.png\n"
               "                          show N frames, write the window's pixels, exit\n"
               "  -o FILE.png             where S saves (default displace-view-N.png)\n\n", keys_help);
        cli_print_options(CLI_VIEW);
        return 0;
    }
    if (rc) return rc;
    if (o.screenshot_after && !o.output) {
        fprintf(stderr, "displace view: --screenshot-after needs -o FILE.png\n");
        return EXIT_USAGE;
    }
    if ((rc = cli_prepare(&o, "view"))) {
        cli_options_free(&o);
        return rc;
    }
    int w, h;
    dsp_scene_size(&o.scene, &w, &h);
    /* A window needs X11 or Wayland; SDL would otherwise try the console
     * (KMS/DRM) or silently draw nowhere. */
    const char *x = getenv("DISPLAY"), *wl = getenv("WAYLAND_DISPLAY");
    if ((!x || !*x) && (!wl || !*wl)) {
        fprintf(stderr, "displace view: no display (neither DISPLAY nor WAYLAND_DISPLAY is set); "
                        "use displace render or animate without one\n");
        cli_options_free(&o);
        return EXIT_FAIL;
    }
    /* The renderer first: SDL's video start-up leaves EGL in a state where the
     * GL backend's context cannot be made afterwards. */
    dsp_renderer *r = cli_renderer(&o, o.threads, "view");
    if (!r) {
        cli_options_free(&o);
        return EXIT_FAIL;
    }
    char err[256];
    if (!dsp__dynlib_open(&sdl_lib, "displace view", "a window", err, sizeof err)) {
        fprintf(stderr, "%s\n", err);
        dsp_renderer_destroy(r);
        cli_options_free(&o);
        return EXIT_FAIL;
    }
    sdl.SDL_SetHint(SDL_HINT_FRAMEBUFFER_ACCELERATION, "0");   /* no GLX behind the window surface */
    if (sdl.SDL_Init(SDL_INIT_VIDEO) != 0 || (strcmp(sdl.SDL_GetCurrentVideoDriver(), "x11") &&
                                          strcmp(sdl.SDL_GetCurrentVideoDriver(), "wayland"))) {
        fprintf(stderr, "displace view: cannot open the display (%s)\n",
                sdl.SDL_WasInit(SDL_INIT_VIDEO) ? sdl.SDL_GetCurrentVideoDriver() : sdl.SDL_GetError());
        sdl.SDL_Quit();
        dsp_renderer_destroy(r);
        cli_options_free(&o);
        return EXIT_FAIL;
    }
    SDL_Window *win = sdl.SDL_CreateWindow("displace", SDL_WINDOWPOS_CENTERED, SDL_WINDOWPOS_CENTERED, w, h, 0);
    /* The software renderer: only a blit, and no GL context of SDL's to get in
     * the way of the GL backend's own (EGL). */
    SDL_Renderer *sr = win ? sdl.SDL_CreateRenderer(win, -1, SDL_RENDERER_SOFTWARE) : NULL;
    SDL_Texture *tex = sr ? sdl.SDL_CreateTexture(sr, SDL_PIXELFORMAT_RGBA32, SDL_TEXTUREACCESS_STREAMING, w, h) : NULL;
    uint8_t *rgba = malloc((size_t)w * h * 4);
    if (!tex) fprintf(stderr, "displace view: cannot open a %dx%d window (%s)\n", w, h, sdl.SDL_GetError());
    if (!tex || !rgba) {
        rc = EXIT_FAIL;
        goto done;
    }
    if (!o.screenshot_after) fputs(keys_help, stdout);
    fflush(stdout);
    view_state v;
    reset(&v, &o);
    uint64_t freq = sdl.SDL_GetPerformanceFrequency(), last = sdl.SDL_GetPerformanceCounter(), title_at = last;
    long frames = 0, shots = 0, scenes = 0, since_title = 0;
    for (int running = 1; running;) {
        SDL_Event ev;
        while (sdl.SDL_PollEvent(&ev)) {
            if (ev.type == SDL_QUIT) running = 0;
            else if (ev.type == SDL_KEYDOWN) {
                SDL_Keycode k = ev.key.keysym.sym;
                if (k == SDLK_ESCAPE || k == SDLK_q) running = 0;
                else if (k == SDLK_SPACE) { v.paused = !v.paused; printf("%s\n", v.paused ? "paused" : "running"); }
                else if (k == SDLK_r) { reset(&v, &o); printf("reset\n"); }
                else if (k == SDLK_UP || k == SDLK_DOWN) {
                    v.strength_k *= k == SDLK_UP ? 1.25f : 0.8f;
                    printf("strength x%.3f\n", v.strength_k);
                } else if (k == SDLK_LEFTBRACKET || k == SDLK_RIGHTBRACKET) {
                    v.power = fmaxf(0.25f, v.power + (k == SDLK_RIGHTBRACKET ? 0.25f : -0.25f));
                    printf("fresnel power %.2f\n", v.power);
                } else if (k == SDLK_b) {
                    v.bg = (v.bg + 1) % (o.scene.background_image ? 3 : 2);
                    printf("background %s\n", v.bg == 0 ? "colour" : v.bg == 1 ? "env" : "image");
                } else if (k == SDLK_e) {
                    v.yaw_add = fmodf(v.yaw_add + 15.0f, 360.0f);
                    printf("env yaw +%.0f\n", v.yaw_add);
                } else if (k == SDLK_s && (ev.key.keysym.mod & KMOD_CTRL)) {
                    char path[64];
                    snprintf(path, sizeof path, "displace-view-%ld.json", scenes++);
                    dsp_scene b;
                    base_at(&v, &o, &b);
                    cli_anim a = o.anim;
                    a.yaw_end += v.yaw_add;
                    cli_options saved = o;
                    saved.anim = a;
                    if (cli_scene_save(path, &saved, &b, (float)v.t, stdout) == 0) printf("scene %s\n", path);
                } else if (k == SDLK_s) {
                    char path[64];
                    snprintf(path, sizeof path, "displace-view-%ld.png", shots++);
                    screenshot(sr, w, h, o.output ? o.output : path);
                }
                fflush(stdout);
            } else if (ev.type == SDL_MOUSEMOTION && (ev.motion.state & SDL_BUTTON_LMASK)) {
                if (!v.orbit) {   /* start from where the camera is now */
                    dsp_scene s;
                    scene_at(&v, &o, &s);
                    dsp_vec3 e = s.has_eye ? s.eye
                                           : (dsp_vec3){1.25f * sinf((float)v.t), 1.25f * cosf((float)v.t * 0.5f), 1.5f};
                    dsp_vec3 d = {e.x - s.target.x, e.y - s.target.y, e.z - s.target.z};
                    v.orbit_dist = sqrtf(d.x * d.x + d.y * d.y + d.z * d.z);
                    v.orbit_yaw = atan2f(d.x, d.z);
                    v.orbit_pitch = asinf(d.y / (v.orbit_dist > 0 ? v.orbit_dist : 1));
                    v.orbit = 1;
                }
                v.orbit_yaw -= (float)ev.motion.xrel * 0.01f;
                v.orbit_pitch = fmaxf(-1.5f, fminf(1.5f, v.orbit_pitch + (float)ev.motion.yrel * 0.01f));
            } else if (ev.type == SDL_MOUSEWHEEL && v.orbit) {
                v.orbit_dist = fmaxf(0.2f, v.orbit_dist * powf(0.9f, (float)ev.wheel.y));
            }
        }
        uint64_t now = sdl.SDL_GetPerformanceCounter();
        if (!v.paused) v.t += (double)(now - last) / (double)freq;
        last = now;
        dsp_scene s;
        scene_at(&v, &o, &s);
        dsp_result e = dsp_render(r, &s, rgba);
        if (e != DSP_OK) {
            fprintf(stderr, "displace view: %s\n", dsp_result_str(e));
            rc = EXIT_FAIL;
            break;
        }
        sdl.SDL_UpdateTexture(tex, NULL, rgba, w * 4);
        sdl.SDL_RenderClear(sr);
        sdl.SDL_RenderCopy(sr, tex, NULL, NULL);
        if (o.screenshot_after && frames + 1 == o.screenshot_after) {
            rc = screenshot(sr, w, h, o.output) ? 0 : EXIT_FAIL;
            running = 0;
        }
        sdl.SDL_RenderPresent(sr);
        frames++;
        since_title++;
        if ((double)(now - title_at) / (double)freq >= 0.5) {
            char title[96];
            snprintf(title, sizeof title, "displace - %.1f frames/s%s", since_title * (double)freq / (double)(now - title_at),
                     v.paused ? " (paused)" : "");
            sdl.SDL_SetWindowTitle(win, title);
            title_at = now;
            since_title = 0;
        }
    }
done:
    free(rgba);
    dsp_renderer_destroy(r);
    if (tex) sdl.SDL_DestroyTexture(tex);
    if (sr) sdl.SDL_DestroyRenderer(sr);
    if (win) sdl.SDL_DestroyWindow(win);
    sdl.SDL_Quit();
    cli_options_free(&o);
    return rc;
}
