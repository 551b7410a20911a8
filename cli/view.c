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
#include "core/dynlib.h"
#include "overlay.h"
#include "view_panel.h"

#define SDL_FUNCS(X) \
    X(SDL_CreateRenderer) X(SDL_CreateTexture) X(SDL_CreateWindow) X(SDL_DestroyRenderer) \
    X(SDL_DestroyTexture) X(SDL_DestroyWindow) X(SDL_GetCurrentVideoDriver) X(SDL_GetError) \
    X(SDL_GetPerformanceCounter) X(SDL_GetPerformanceFrequency) X(SDL_Init) X(SDL_PollEvent) X(SDL_Quit) \
    X(SDL_RenderClear) X(SDL_RenderCopy) X(SDL_RenderPresent) X(SDL_RenderReadPixels) X(SDL_SetHint) \
    X(SDL_SetWindowTitle) X(SDL_UpdateTexture) X(SDL_WasInit) X(SDL_GetMouseState)
DSP__DYNLIB(sdl, DSP_SONAME_SDL2, SDL_FUNCS)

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
    cli_overlay *ov = NULL;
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
    ov = cli_overlay_open(13, err, sizeof err);
    if (!ov) fprintf(stderr, "%s: no on-screen display\n", err);
    /* the display is on, but not for a scripted capture (--screenshot-after) */
    view_state v = {.overlay = ov && !o.screenshot_after};
    view_reset(&v, &o);
    int line_h = 0, drag_row = -1;   /* the overlay's line height, known from its first draw */
    double frame_ms = 0, fps = 0;
    uint64_t freq = sdl.SDL_GetPerformanceFrequency(), last = sdl.SDL_GetPerformanceCounter(), title_at = last;
    long frames = 0, shots = 0, scenes = 0, since_title = 0;
    for (int running = 1; running;) {
        SDL_Event ev;
        char line[160] = "";
        while (sdl.SDL_PollEvent(&ev)) {
            line[0] = 0;
            if (ev.type == SDL_QUIT) running = 0;
            else if (ev.type == SDL_KEYDOWN) {
                SDL_Keycode k = ev.key.keysym.sym;
                int shift = (ev.key.keysym.mod & KMOD_SHIFT) != 0;
                if (k == SDLK_ESCAPE || k == SDLK_q) running = 0;
                else if (k == SDLK_SPACE) { v.paused = !v.paused; snprintf(line, sizeof line, "%s", v.paused ? "paused" : "running"); }
                else if (k == SDLK_r) { view_reset(&v, &o); snprintf(line, sizeof line, "reset"); }
                else if (k == SDLK_UP || k == SDLK_DOWN) {
                    v.live.strength *= k == SDLK_UP ? 1.25f : 0.8f;
                    dsp_scene given;
                    dsp_scene_resolve(&o.scene, &given);
                    snprintf(line, sizeof line, "strength x%.3f", v.live.strength / given.strength);
                } else if (k == SDLK_LEFTBRACKET || k == SDLK_RIGHTBRACKET) {
                    v.live.fresnel_power = fmaxf(0.25f, v.live.fresnel_power + (k == SDLK_RIGHTBRACKET ? 0.25f : -0.25f));
                    snprintf(line, sizeof line, "fresnel power %.2f", v.live.fresnel_power);
                } else if (k == SDLK_b) {
                    view_change(&v, &o, VIEW_PARAMS - 1, 1, line, sizeof line);
                } else if (k == SDLK_e) {
                    float add = fmodf(v.live.env_yaw - o.scene.env_yaw + 15.0f, 360.0f);
                    v.live.env_yaw = o.scene.env_yaw + add;
                    snprintf(line, sizeof line, "env yaw +%.0f", add);
                } else if (k == SDLK_TAB) {
                    v.selected = (v.selected + (shift ? VIEW_PARAMS - 1 : 1)) % VIEW_PARAMS;
                    snprintf(line, sizeof line, "select %s", view_param_name(v.selected));
                } else if (k == SDLK_LEFT || k == SDLK_RIGHT) {
                    view_change(&v, &o, v.selected, (k == SDLK_RIGHT ? 1.0f : -1.0f) * (shift ? 10.0f : 1.0f), line,
                                sizeof line);
                } else if (k == SDLK_h || k == SDLK_F1) {
                    v.overlay = ov && !v.overlay;
                    snprintf(line, sizeof line, "%s", !ov ? "overlay unavailable" : v.overlay ? "overlay on" : "overlay off");
                } else if (k == SDLK_F2 || k == SDLK_g) {
                    int page = k == SDLK_F2 ? VIEW_PAGE_KEYS : VIEW_PAGE_SHADERS;
                    v.page = v.page == page ? VIEW_PAGE_PARAMS : page;
                    v.overlay = ov != NULL;
                    snprintf(line, sizeof line, "page %s", v.page == VIEW_PAGE_KEYS ? "keys" : v.page == VIEW_PAGE_SHADERS ? "shaders" : "parameters");
                } else if (k == SDLK_s && (ev.key.keysym.mod & KMOD_CTRL)) {
                    char path[64];
                    snprintf(path, sizeof path, "displace-view-%ld.json", scenes++);
                    dsp_scene b;
                    cli_options saved = o;
                    view_base(&v, &o, &b, &saved.anim);
                    if (cli_scene_save(path, &saved, &b, (float)v.t, stdout) == 0) printf("scene %s\n", path);
                } else if (k == SDLK_s) {
                    char path[64];
                    snprintf(path, sizeof path, "displace-view-%ld.png", shots++);
                    screenshot(sr, w, h, o.output ? o.output : path);
                }
            } else if (ev.type == SDL_MOUSEBUTTONDOWN && ev.button.button == SDL_BUTTON_LEFT) {
                drag_row = row_at(&v, line_h, ev.button.x, ev.button.y);
                if (drag_row >= 0 && drag_row != v.selected) {
                    v.selected = drag_row;
                    snprintf(line, sizeof line, "select %s", view_param_name(v.selected));
                }
            } else if (ev.type == SDL_MOUSEBUTTONUP && ev.button.button == SDL_BUTTON_LEFT) {
                drag_row = -1;
            } else if (ev.type == SDL_MOUSEMOTION && (ev.motion.state & SDL_BUTTON_LMASK) && drag_row >= 0) {
                if (ev.motion.xrel) view_change(&v, &o, drag_row, (float)ev.motion.xrel / 4.0f, line, sizeof line);
            } else if (ev.type == SDL_MOUSEMOTION && (ev.motion.state & SDL_BUTTON_LMASK)) {
                if (!v.orbit) {   /* start from where the camera is now */
                    dsp_scene s, now;
                    view_scene(&v, &o, &s);
                    dsp_scene_resolve(&s, &now);
                    dsp_vec3 e = now.eye;
                    dsp_vec3 d = {e.x - s.target.x, e.y - s.target.y, e.z - s.target.z};
                    v.orbit_dist = sqrtf(d.x * d.x + d.y * d.y + d.z * d.z);
                    v.orbit_yaw = atan2f(d.x, d.z);
                    v.orbit_pitch = asinf(d.y / (v.orbit_dist > 0 ? v.orbit_dist : 1));
                    v.orbit = 1;
                }
                v.orbit_yaw -= (float)ev.motion.xrel * 0.01f;
                v.orbit_pitch = fmaxf(-1.5f, fminf(1.5f, v.orbit_pitch + (float)ev.motion.yrel * 0.01f));
            } else if (ev.type == SDL_MOUSEWHEEL) {
                int mx = 0, my = 0;
                sdl.SDL_GetMouseState(&mx, &my);
                int row = row_at(&v, line_h, mx, my);
                if (row >= 0) {
                    v.selected = row;
                    view_change(&v, &o, row, (float)ev.wheel.y, line, sizeof line);
                } else if (v.orbit) {
                    v.orbit_dist = fmaxf(0.2f, v.orbit_dist * powf(0.9f, (float)ev.wheel.y));
                }
            }
            if (line[0]) puts(line);
            fflush(stdout);
        }
        uint64_t now = sdl.SDL_GetPerformanceCounter();
        if (!v.paused) v.t += (double)(now - last) / (double)freq;
        last = now;
        dsp_scene s;
        view_scene(&v, &o, &s);
        uint64_t r0 = sdl.SDL_GetPerformanceCounter();
        dsp_result e = dsp_render(r, &s, rgba);
        if (e != DSP_OK) {
            fprintf(stderr, "displace view: %s\n", dsp_renderer_error(r));
            rc = EXIT_FAIL;
            break;
        }
        frame_ms = 0.9 * frame_ms + 0.1 * 1e3 * (double)(sdl.SDL_GetPerformanceCounter() - r0) / (double)freq;
        if (v.overlay) {
            char status[160], text[VIEW_MAX_LINES][160];
            const char *lines[VIEW_MAX_LINES];
            snprintf(status, sizeof status, "%.1f frames/s  %.1f ms  |  %s, %d thread%s  |  %dx%d%s", fps, frame_ms,
                     dsp_renderer_backend(r) == DSP_BACKEND_GL ? "gl" : "cpu", dsp_renderer_threads(r),
                     dsp_renderer_threads(r) > 1 ? "s" : "", w, h, s.samples > 1 ? ", samples" : "");
            int hl, n = view_lines(&v, &o, status, text, &hl);
            for (int i = 0; i < n; i++) lines[i] = text[i];
            line_h = cli_overlay_draw(ov, rgba, w, h, PANEL_X, PANEL_Y, lines, n, hl);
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
            fps = since_title * (double)freq / (double)(now - title_at);
            snprintf(title, sizeof title, "displace - %.1f frames/s%s", fps, v.paused ? " (paused)" : "");
            sdl.SDL_SetWindowTitle(win, title);
            title_at = now;
            since_title = 0;
        }
    }
done:
    cli_overlay_close(ov);
    free(rgba);
    dsp_renderer_destroy(r);
    if (tex) sdl.SDL_DestroyTexture(tex);
    if (sr) sdl.SDL_DestroyRenderer(sr);
    if (win) sdl.SDL_DestroyWindow(win);
    sdl.SDL_Quit();
    cli_options_free(&o);
    return rc;
}
