/* view.c - `displace view`: the effect in a window (SDL2), in real time: the
 * camera path and the pulse of `animate`, the keys of the original effect
 * browser, its on-screen display and settings panel (view_panel.c, drawn
 * by overlay.c). Either backend renders into RGBA that is streamed into an
 * SDL texture. State changes are printed on stdout, one line each, so
 * scripts (and the tests, through xdotool) can follow them. */
#include <SDL2/SDL.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "anim.h"
#include "commands.h"
#include "lazy_lib.h"
#include "overlay.h"
#include "view_panel.h"

#define SDL_FUNCS(X) \
    X(SDL_CreateRenderer) X(SDL_CreateTexture) X(SDL_CreateWindow) X(SDL_DestroyRenderer) \
    X(SDL_DestroyTexture) X(SDL_DestroyWindow) X(SDL_GetCurrentVideoDriver) X(SDL_GetError) \
    X(SDL_GetPerformanceCounter) X(SDL_GetPerformanceFrequency) X(SDL_Init) X(SDL_PollEvent) X(SDL_Quit) \
    X(SDL_RenderClear) X(SDL_RenderCopy) X(SDL_RenderPresent) X(SDL_RenderReadPixels) X(SDL_SetHint) \
    X(SDL_SetWindowTitle) X(SDL_UpdateTexture) X(SDL_WasInit) X(SDL_GetMouseState)
CLI_LAZY_LIB(sdl, DSP_SONAME_SDL2, SDL_FUNCS)

static const char keys_help[] =
    "Keys: H, F1 display | F2 keys | G shaders | Tab, Left, Right parameters | Space pause | R reset |\n"
    "      Up, Down strength | [ ] fresnel power | B background | E environment yaw +15 |\n"
    "      S screenshot PNG | Ctrl+S save the scene | Esc, Q quit | drag: orbit | wheel: zoom\n";

enum { PANEL_X = 10, PANEL_Y = 8, PANEL_W = 420 };

/* The parameter row under window point (x, y), or -1. */
static int row_at(const view_state *v, int skip, int x, int y)
{
    if (!v->overlay || v->page != VIEW_PAGE_PARAMS || skip <= 0 || x < 0 || x > PANEL_W) return -1;
    int line = (y - PANEL_Y) / skip - 1;   /* line 0: the status */
    return y >= PANEL_Y && line >= 0 && line < VIEW_PARAMS ? line : -1;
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

/* The window, its renderer and what the loop keeps between frames. */
typedef struct viewer {
    cli_options *o;
    dsp_renderer *r;
    SDL_Window *win;
    SDL_Renderer *sr;
    SDL_Texture *tex;
    uint8_t *rgba;
    int w, h;
    cli_overlay *ov;
    view_state v;
    int line_h, drag_row;          /* the overlay's line height (from its first draw), the row dragged */
    int drag_set;                  /* the drag began on the row's slider: it sets the value where it is */
    double frame_ms, fps;
    uint64_t freq, last, title_at;
    long frames, shots, scenes, since_title;
} viewer;

/* One key; the line it prints into `line`. 0: quit. */
static int on_key(viewer *vw, const SDL_Keysym *key, char *line, size_t n)
{
    view_state *v = &vw->v;
    const cli_options *o = vw->o;
    SDL_Keycode k = key->sym;
    int shift = (key->mod & KMOD_SHIFT) != 0;
    if (k == SDLK_ESCAPE || k == SDLK_q) return 0;
    if (k == SDLK_SPACE) {
        v->paused = !v->paused;
        snprintf(line, n, "%s", v->paused ? "paused" : "running");
    } else if (k == SDLK_r) {
        view_reset(v, o);
        snprintf(line, n, "reset");
    } else if (k == SDLK_UP || k == SDLK_DOWN) {
        v->live.strength *= k == SDLK_UP ? 1.25f : 0.8f;
        dsp_scene given;
        dsp_scene_resolve(&o->scene, &given);
        snprintf(line, n, "strength x%.3f", v->live.strength / given.strength);
    } else if (k == SDLK_LEFTBRACKET || k == SDLK_RIGHTBRACKET) {
        v->live.fresnel_power = fmaxf(0.25f, v->live.fresnel_power + (k == SDLK_RIGHTBRACKET ? 0.25f : -0.25f));
        snprintf(line, n, "fresnel power %.2f", v->live.fresnel_power);
    } else if (k == SDLK_b) {
        view_change(v, o, VIEW_PARAMS - 1, 1, line, n);
    } else if (k == SDLK_e) {
        float add = fmodf(v->live.env_yaw - o->scene.env_yaw + 15.0f, 360.0f);
        v->live.env_yaw = o->scene.env_yaw + add;
        snprintf(line, n, "env yaw +%.0f", add);
    } else if (k == SDLK_TAB) {
        v->selected = (v->selected + (shift ? VIEW_PARAMS - 1 : 1)) % VIEW_PARAMS;
        snprintf(line, n, "select %s", view_param_name(v->selected));
    } else if (k == SDLK_LEFT || k == SDLK_RIGHT) {
        view_change(v, o, v->selected, (k == SDLK_RIGHT ? 1.0f : -1.0f) * (shift ? 10.0f : 1.0f), line, n);
    } else if (k == SDLK_h || k == SDLK_F1) {
        v->overlay = vw->ov && !v->overlay;
        snprintf(line, n, "%s", !vw->ov ? "overlay unavailable" : v->overlay ? "overlay on" : "overlay off");
    } else if (k == SDLK_F2) {
        v->page = v->page == VIEW_PAGE_KEYS ? VIEW_PAGE_PARAMS : VIEW_PAGE_KEYS;
        v->overlay = vw->ov != NULL;
        snprintf(line, n, "page %s", v->page == VIEW_PAGE_KEYS ? "keys" : "parameters");
    } else if (k == SDLK_g) {      /* GLSL vertex, GLSL pixel, the formulas, back */
        v->page = v->page == VIEW_PAGE_GLSL_VERTEX ? VIEW_PAGE_GLSL_PIXEL
                  : v->page == VIEW_PAGE_GLSL_PIXEL ? VIEW_PAGE_SHADERS
                  : v->page == VIEW_PAGE_SHADERS    ? VIEW_PAGE_PARAMS
                                                    : VIEW_PAGE_GLSL_VERTEX;
        v->overlay = vw->ov != NULL;
        snprintf(line, n, "page %s", v->page == VIEW_PAGE_GLSL_VERTEX ? "glsl vertex"
                                     : v->page == VIEW_PAGE_GLSL_PIXEL ? "glsl pixel"
                                     : v->page == VIEW_PAGE_SHADERS    ? "shaders"
                                                                       : "parameters");
    } else if (k == SDLK_s && (key->mod & KMOD_CTRL)) {
        char path[64];
        snprintf(path, sizeof path, "displace-view-%ld.json", vw->scenes++);
        dsp_scene b;
        cli_options saved = *o;
        view_base(v, o, &b, &saved.anim);
        if (cli_scene_save(path, &saved, &b, (float)v->t, stdout) == 0) printf("scene %s\n", path);
    } else if (k == SDLK_s) {
        char path[64];
        snprintf(path, sizeof path, "displace-view-%ld.png", vw->shots++);
        screenshot(vw->sr, vw->w, vw->h, o->output ? o->output : path);
    }
    return 1;
}

/* A drag that starts off the panel orbits the camera, from where it is now. */
static void orbit(viewer *vw, int dx, int dy)
{
    view_state *v = &vw->v;
    if (!v->orbit) {
        dsp_scene s, now;
        view_scene(v, vw->o, &s);
        dsp_scene_resolve(&s, &now);
        dsp_vec3 e = now.eye;
        dsp_vec3 d = {e.x - s.target.x, e.y - s.target.y, e.z - s.target.z};
        v->orbit_dist = sqrtf(d.x * d.x + d.y * d.y + d.z * d.z);
        v->orbit_yaw = atan2f(d.x, d.z);
        v->orbit_pitch = asinf(d.y / (v->orbit_dist > 0 ? v->orbit_dist : 1));
        v->orbit = 1;
    }
    v->orbit_yaw -= (float)dx * 0.01f;
    v->orbit_pitch = fmaxf(-1.5f, fminf(1.5f, v->orbit_pitch + (float)dy * 0.01f));
}

/* Where x falls along a row's slider, 0 .. 1 (cell k's centre at
 * k / (cells - 1)); off the slider -1, or with `clamp` (a drag that began
 * on it) its nearer end. */
static float slider_at(const viewer *vw, int x, int clamp)
{
    int cell = vw->ov ? cli_overlay_advance(vw->ov) : 0;
    if (cell <= 0) return -1;
    float c = (float)(x - PANEL_X) / (float)cell - (float)VIEW_SLIDER_COL;
    if (!clamp && (c < 0 || c >= (float)VIEW_SLIDER_W)) return -1;
    float f = (c - 0.5f) / (float)(VIEW_SLIDER_W - 1);
    return f < 0 ? 0 : f > 1 ? 1 : f;
}

/* Clicks and the wheel on the panel select and change a parameter (a click
 * or drag on a row's slider sets it there, a drag elsewhere on the row
 * moves it by steps); off the panel, a drag orbits and the wheel zooms. */
static void on_mouse(viewer *vw, const SDL_Event *ev, char *line, size_t n)
{
    view_state *v = &vw->v;
    if (ev->type == SDL_MOUSEBUTTONDOWN && ev->button.button == SDL_BUTTON_LEFT) {
        vw->drag_row = row_at(v, vw->line_h, ev->button.x, ev->button.y);
        float f = vw->drag_row >= 0 ? slider_at(vw, ev->button.x, 0) : -1;
        vw->drag_set = f >= 0;
        if (vw->drag_row >= 0 && vw->drag_row != v->selected) {
            v->selected = vw->drag_row;
            snprintf(line, n, "select %s", view_param_name(v->selected));
        }
        if (vw->drag_set) {    /* the selection's line first, then the value's */
            if (*line) puts(line);
            view_set(v, vw->o, vw->drag_row, f, line, n);
        }
    } else if (ev->type == SDL_MOUSEBUTTONUP && ev->button.button == SDL_BUTTON_LEFT) {
        vw->drag_row = -1;
    } else if (ev->type == SDL_MOUSEMOTION && (ev->motion.state & SDL_BUTTON_LMASK)) {
        if (vw->drag_row < 0) orbit(vw, ev->motion.xrel, ev->motion.yrel);
        else if (vw->drag_set) view_set(v, vw->o, vw->drag_row, slider_at(vw, ev->motion.x, 1), line, n);
        else if (ev->motion.xrel) view_change(v, vw->o, vw->drag_row, (float)ev->motion.xrel / 4.0f, line, n);
    } else if (ev->type == SDL_MOUSEWHEEL) {
        int mx = 0, my = 0;
        sdl.SDL_GetMouseState(&mx, &my);
        int row = row_at(v, vw->line_h, mx, my);
        if (row >= 0) {
            v->selected = row;
            view_change(v, vw->o, row, (float)ev->wheel.y, line, n);
        } else if (v->orbit) {
            v->orbit_dist = fmaxf(0.2f, v->orbit_dist * powf(0.9f, (float)ev->wheel.y));
        }
    }
}

/* Renders, draws the display over it and shows it; the title carries the
 * frame rate, twice a second. Returns 0, or an exit status that ends the
 * loop (-1: the scripted capture is done). */
static int frame(viewer *vw)
{
    view_state *v = &vw->v;
    uint64_t now = sdl.SDL_GetPerformanceCounter();
    if (!v->paused) v->t += (double)(now - vw->last) / (double)vw->freq;
    vw->last = now;
    dsp_scene s;
    view_scene(v, vw->o, &s);
    uint64_t r0 = sdl.SDL_GetPerformanceCounter();
    if (dsp_render(vw->r, &s, vw->rgba) != DSP_OK) {
        fprintf(stderr, "displace view: %s\n", dsp_renderer_error(vw->r));
        return EXIT_FAIL;
    }
    vw->frame_ms = 0.9 * vw->frame_ms + 0.1 * 1e3 * (double)(sdl.SDL_GetPerformanceCounter() - r0) / (double)vw->freq;
    if (v->overlay) {
        char status[160], text[VIEW_MAX_LINES][160];
        const char *lines[VIEW_MAX_LINES];
        int threads = dsp_renderer_threads(vw->r);
        snprintf(status, sizeof status, "%.1f frames/s  %.1f ms  |  %s, %d thread%s  |  %dx%d%s", vw->fps,
                 vw->frame_ms, dsp_renderer_backend(vw->r) == DSP_BACKEND_GL ? "gl" : "cpu", threads,
                 threads > 1 ? "s" : "", vw->w, vw->h, s.samples > 1 ? ", samples" : "");
        int hl, n = view_lines(v, vw->o, status, text, &hl);
        for (int i = 0; i < n; i++) lines[i] = text[i];
        vw->line_h = cli_overlay_draw(vw->ov, vw->rgba, vw->w, vw->h, PANEL_X, PANEL_Y, lines, n, hl);
    }
    sdl.SDL_UpdateTexture(vw->tex, NULL, vw->rgba, vw->w * 4);
    sdl.SDL_RenderClear(vw->sr);
    sdl.SDL_RenderCopy(vw->sr, vw->tex, NULL, NULL);
    int rc = 0;
    if (vw->o->screenshot_after && vw->frames + 1 == vw->o->screenshot_after)
        rc = screenshot(vw->sr, vw->w, vw->h, vw->o->output) ? -1 : EXIT_FAIL;
    sdl.SDL_RenderPresent(vw->sr);
    vw->frames++;
    vw->since_title++;
    if ((double)(now - vw->title_at) / (double)vw->freq >= 0.5) {
        char title[96];
        vw->fps = vw->since_title * (double)vw->freq / (double)(now - vw->title_at);
        snprintf(title, sizeof title, "displace - %.1f frames/s%s", vw->fps, v->paused ? " (paused)" : "");
        sdl.SDL_SetWindowTitle(vw->win, title);
        vw->title_at = now;
        vw->since_title = 0;
    }
    return rc;
}

/* SDL, the window, its software renderer (only a blit, and no GL context
 * of SDL's to get in the way of the GL backend's own EGL one) and the
 * streamed texture. 0, or an exit status after one line. */
static int open_window(viewer *vw)
{
    char err[256];
    if (!cli_lazy_open(&sdl_lib, err, sizeof err)) {
        fprintf(stderr, "displace view: a window %s\n", err);
        return EXIT_FAIL;
    }
    sdl.SDL_SetHint(SDL_HINT_FRAMEBUFFER_ACCELERATION, "0");   /* no GLX behind the window surface */
    if (sdl.SDL_Init(SDL_INIT_VIDEO) != 0 || (strcmp(sdl.SDL_GetCurrentVideoDriver(), "x11") &&
                                              strcmp(sdl.SDL_GetCurrentVideoDriver(), "wayland"))) {
        fprintf(stderr, "displace view: cannot open the display (%s)\n",
                sdl.SDL_WasInit(SDL_INIT_VIDEO) ? sdl.SDL_GetCurrentVideoDriver() : sdl.SDL_GetError());
        return EXIT_FAIL;
    }
    int w = vw->w, h = vw->h;
    vw->win = sdl.SDL_CreateWindow("displace", SDL_WINDOWPOS_CENTERED, SDL_WINDOWPOS_CENTERED, w, h, 0);
    vw->sr = vw->win ? sdl.SDL_CreateRenderer(vw->win, -1, SDL_RENDERER_SOFTWARE) : NULL;
    vw->tex = vw->sr ? sdl.SDL_CreateTexture(vw->sr, SDL_PIXELFORMAT_RGBA32, SDL_TEXTUREACCESS_STREAMING, w, h) : NULL;
    vw->rgba = cli_frame_alloc((size_t)w * h * 4);
    if (!vw->tex) fprintf(stderr, "displace view: cannot open a %dx%d window (%s)\n", w, h, sdl.SDL_GetError());
    return vw->tex && vw->rgba ? 0 : EXIT_FAIL;
}

static void close_window(viewer *vw)
{
    cli_overlay_close(vw->ov);
    free(vw->rgba);
    if (vw->tex) sdl.SDL_DestroyTexture(vw->tex);
    if (vw->sr) sdl.SDL_DestroyRenderer(vw->sr);
    if (vw->win) sdl.SDL_DestroyWindow(vw->win);
    if (sdl_lib.ok) sdl.SDL_Quit();
}

int cmd_view(int argc, char **argv)
{
    cli_options o;
    int rc = cli_parse(argc, argv, 2, CLI_VIEW, "view", &o);
    if (rc == -1) {
        printf("Usage: displace view [options]\n\n"
               "Shows the effect in a window in real time (X11 or Wayland): the camera path and\n"
               "the pulse of `animate`. An on-screen display (H) shows frames/s, frame time,\n"
               "backend and size, and a panel of every live parameter with its value and key:\n"
               "select one with Tab or a click, change it with Left/Right, the wheel or a drag.\n"
               "F2 lists the keys, G shows the effect's per-vertex and per-pixel formulas with\n"
               "the current values, Ctrl+S saves the state as a scene file (--scene).\n\n%s\n", keys_help);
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
    /* A window needs X11 or Wayland; SDL would otherwise try the console
     * (KMS/DRM) or silently draw nowhere. */
    const char *x = getenv("DISPLAY"), *wl = getenv("WAYLAND_DISPLAY");
    if ((!x || !*x) && (!wl || !*wl)) {
        fprintf(stderr, "displace view: no display (neither DISPLAY nor WAYLAND_DISPLAY is set); "
                        "use displace render or animate without one\n");
        cli_options_free(&o);
        return EXIT_FAIL;
    }
    viewer vw = {.o = &o, .drag_row = -1};
    dsp_scene_size(&o.scene, &vw.w, &vw.h);
    /* The renderer first: SDL's video start-up leaves EGL in a state where the
     * GL backend's context cannot be made afterwards. */
    if (!(vw.r = cli_renderer(&o, o.threads, "view"))) {
        cli_options_free(&o);
        return EXIT_FAIL;
    }
    if (!(rc = open_window(&vw))) {
        if (!o.screenshot_after) fputs(keys_help, stdout);
        fflush(stdout);
        char err[256];
        vw.ov = cli_overlay_open(13, err, sizeof err);
        if (!vw.ov) fprintf(stderr, "%s: no on-screen display\n", err);
        /* the display is on, but not for a scripted capture (--screenshot-after) */
        vw.v.overlay = vw.ov && !o.screenshot_after;
        view_reset(&vw.v, &o);
        vw.freq = sdl.SDL_GetPerformanceFrequency();
        vw.last = vw.title_at = sdl.SDL_GetPerformanceCounter();
        for (int running = 1; running && !rc;) {
            SDL_Event ev;
            while (running && sdl.SDL_PollEvent(&ev)) {
                char line[160] = "";
                if (ev.type == SDL_QUIT) running = 0;
                else if (ev.type == SDL_KEYDOWN) running = on_key(&vw, &ev.key.keysym, line, sizeof line);
                else on_mouse(&vw, &ev, line, sizeof line);
                if (line[0]) puts(line);
                fflush(stdout);
            }
            if (running) rc = frame(&vw);
        }
        if (rc < 0) rc = 0;   /* the capture was written */
    }
    close_window(&vw);
    dsp_renderer_destroy(vw.r);
    cli_options_free(&o);
    return rc;
}
