/* view_panel.c - see view_panel.h. */
#include <math.h>
#include <stdio.h>
#include <string.h>

#include "anim.h"
#include "view_panel.h"

void view_reset(view_state *v, const cli_options *o)
{
    int overlay = v->overlay, page = v->page, selected = v->selected;   /* R resets the scene, not the display */
    memset(v, 0, sizeof *v);
    v->overlay = overlay;
    v->page = page;
    v->selected = selected;
    v->t = o->scene.time;
    v->paused = o->pause;
    v->bg = o->scene.background == DSP_BACKGROUND_ENV ? 1 : o->scene.background == DSP_BACKGROUND_IMAGE ? 2 : 0;
    v->pulse_bpm = o->anim.pulse_bpm;
    /* every live parameter explicit, at the library's default when not
     * given (the eye, though, keeps following the time) */
    dsp_scene d;
    dsp_scene_resolve(&o->scene, &d);
    dsp_scene *s = &v->live;
    *s = o->scene;
    s->zero_is_value |= DSP_ZERO_STRENGTH | DSP_ZERO_FRESNEL_SCALE | DSP_ZERO_MATERIAL;
    s->strength = d.strength;
    s->fresnel_scale = d.fresnel_scale;
    s->fresnel_power = d.fresnel_power;
    s->material = d.material;
    s->fov_deg = d.fov_deg;
}

void view_base(const view_state *v, const cli_options *o, dsp_scene *b, cli_anim *a)
{
    *b = v->live;
    b->background = v->bg == 1 ? DSP_BACKGROUND_ENV : v->bg == 2 ? DSP_BACKGROUND_IMAGE : DSP_BACKGROUND_COLOR;
    if (v->bg == 0 && o->scene.background != DSP_BACKGROUND_COLOR) b->background = DSP_BACKGROUND_DEFAULT;
    if (v->orbit) {
        b->zero_is_value |= DSP_ZERO_EYE;
        b->eye.x = b->target.x + v->orbit_dist * cosf(v->orbit_pitch) * sinf(v->orbit_yaw);
        b->eye.y = b->target.y + v->orbit_dist * sinf(v->orbit_pitch);
        b->eye.z = b->target.z + v->orbit_dist * cosf(v->orbit_pitch) * cosf(v->orbit_yaw);
    }
    *a = o->anim;
    a->yaw_end += v->live.env_yaw - o->scene.env_yaw;
    a->pulse_bpm = v->pulse_bpm;
}

void view_scene(const view_state *v, const cli_options *o, dsp_scene *s)
{
    dsp_scene b;
    cli_anim a;
    view_base(v, o, &b, &a);
    dsp_animation_scene(&a, &b, (float)v->t, s);
}

/* ---- the table of live parameters ---- */

typedef struct param { const char *name, *keys; float step, lo, hi; } param;

static const param params[VIEW_PARAMS] = {
    {"strength", "Up Down", 0.005f, 0, 0.1f},    {"midlevel", "", 0.02f, -1, 1},
    {"fresnel bias", "", 0.02f, -1, 1},          {"fresnel scale", "", 0.05f, 0, 4},
    {"fresnel power", "[ ]", 0.25f, 0.25f, 16},  {"material r", "", 0.02f, 0, 2},
    {"material g", "", 0.02f, 0, 2},             {"material b", "", 0.02f, 0, 2},
    {"cutoff", "", 0.02f, 0, 1},                 {"env yaw", "E", 5, -360, 360},
    {"pitch", "", 5, -180, 180},                 {"yaw", "", 5, -180, 180},
    {"roll", "", 5, -180, 180},                  {"fov", "", 1, 5, 150},
    {"time", "Space", 0.05f, -1e6f, 1e6f},       {"pulse bpm", "", 5, 0, 600},
    {"background", "B", 1, 0, 2},
};

const char *view_param_name(int row) { return params[row].name; }

/* The value of a row as a float slot; NULL for time (a double) and the
 * background (a choice). */
static float *slot(view_state *v, int row)
{
    dsp_scene *s = &v->live;
    float *p[VIEW_PARAMS] = {&s->strength, &s->midlevel, &s->fresnel_bias, &s->fresnel_scale, &s->fresnel_power,
                             &s->material.x, &s->material.y, &s->material.z, &s->alpha_cutoff, &s->env_yaw,
                             &s->rotate_deg.x, &s->rotate_deg.y, &s->rotate_deg.z, &s->fov_deg, NULL, &v->pulse_bpm,
                             NULL};
    return p[row];
}

static float value(const view_state *v, int row)
{
    if (row == 14) return (float)v->t;
    if (row == 16) return (float)v->bg;
    return *slot((view_state *)v, row);
}

void view_change(view_state *v, const cli_options *o, int row, float steps, char *line, size_t n)
{
    const param *p = &params[row];
    if (row == 16) {   /* background: colour, env, image (when one was given) */
        int kinds = o->scene.background_image ? 3 : 2, d = steps > 0 ? 1 : -1;
        v->bg = ((v->bg + d) % kinds + kinds) % kinds;
        snprintf(line, n, "background %s", v->bg == 0 ? "colour" : v->bg == 1 ? "env" : "image");
        return;
    }
    if (row == 15 && o->pulse_audio) {   /* the audio drives the pulse */
        snprintf(line, n, "pulse bpm: off (--pulse-audio)");
        return;
    }
    float x = value(v, row) + steps * p->step;
    x = x < p->lo ? p->lo : x > p->hi ? p->hi : x;
    if (row == 14) v->t = x;
    else *slot(v, row) = x;
    snprintf(line, n, "%s %.4g", p->name, x);
}

/* Sets parameter `row` to the point `fraction` (0 .. 1) along its range,
 * a thousandth of the range at a time (the background: the nearest of its
 * choices); the time has no range to point into. */
void view_set(view_state *v, const cli_options *o, int row, float fraction, char *line, size_t n)
{
    const param *p = &params[row];
    fraction = fraction < 0 ? 0 : fraction > 1 ? 1 : fraction;
    if (row == 14 || (row == 15 && o->pulse_audio)) { view_change(v, o, row, 0, line, n); return; }
    if (row == 16) {
        int kinds = o->scene.background_image ? 3 : 2;
        v->bg = (int)lroundf(fraction * (float)(kinds - 1));
        snprintf(line, n, "background %s", v->bg == 0 ? "colour" : v->bg == 1 ? "env" : "image");
        return;
    }
    float unit = (p->hi - p->lo) / 1000.0f, x = p->lo + roundf(fraction * 1000.0f) * unit;
    *slot(v, row) = x;
    snprintf(line, n, "%s %.4g", p->name, x);
}

/* A row's slider: VIEW_SLIDER_W cells, '#' at the value's place in the
 * range, '=' before it. */
static void slider(char *out, float x, float lo, float hi)
{
    int at = (int)lroundf((x - lo) / (hi - lo) * (float)(VIEW_SLIDER_W - 1));
    at = at < 0 ? 0 : at >= VIEW_SLIDER_W ? VIEW_SLIDER_W - 1 : at;
    for (int k = 0; k < VIEW_SLIDER_W; k++) out[k] = k < at ? '=' : k == at ? '#' : '-';
    out[VIEW_SLIDER_W] = 0;
}

int view_lines(const view_state *v, const cli_options *o, const char *status, char lines[][160], int *highlight)
{
    int n = 0;
    *highlight = -1;
    snprintf(lines[n++], 160, "%s", status);
    if (v->page == VIEW_PAGE_KEYS) {
        static const char *const keys[] = {
            "Keys and mouse:",
            "  H, F1        hide / show this display",
            "  F2           this page / the parameters    G  the GLSL, the formulas",
            "  Tab, S-Tab   select a parameter; the mouse: click its line",
            "  Left Right   change it (Shift: 10 steps); wheel or drag on the panel",
            "  Up Down      strength x1.25 / x0.8    [ ]  fresnel power",
            "  B            background               E  environment yaw +15",
            "  Space        pause                    R  reset",
            "  S            screenshot PNG           Ctrl+S  save the scene (.json)",
            "  drag         orbit the camera         wheel   zoom",
            "  Esc, Q       quit",
        };
        for (size_t k = 0; k < sizeof keys / sizeof *keys; k++) snprintf(lines[n++], 160, "%s", keys[k]);
        return n;
    }
    if (v->page == VIEW_PAGE_GLSL_VERTEX || v->page == VIEW_PAGE_GLSL_PIXEL) {
        /* the source a line each; the pixel stage from its output on
         * (main(); the functions above it named) */
        int pixel = v->page == VIEW_PAGE_GLSL_PIXEL, skip = 0;
        const char *src = dsp_gl_shader(pixel), *from = pixel ? strstr(src, "out vec4 color;") : NULL;
        for (const char *c = src; from && c < from; c++) skip += *c == '\n';
        snprintf(lines[n++], 160, "GLSL of the GL backend, %s stage (G: %s)%s", pixel ? "pixel" : "vertex",
                 pixel ? "the formulas" : "the pixel stage", skip ? "" : ":");
        if (skip) snprintf(lines[n++], 160, "  ... %d lines above: bilinear(), atan2p(), env(), background()", skip);
        for (const char *c = src; *c && n < VIEW_MAX_LINES;) {
            const char *e = strchr(c, '\n');
            int len = e ? (int)(e - c) : (int)strlen(c);
            if (skip > 0) skip--;
            else snprintf(lines[n++], 160, "  %.*s", len > 150 ? 150 : len, c);
            c = e ? e + 1 : c + len;
        }
        return n;
    }
    if (v->page == VIEW_PAGE_SHADERS) {
        const dsp_scene *s = &v->live;
        static const char *const fmt[] = {
            "Per vertex (SPEC 3, 5):",
            "  P  = (2u - 1, a - 2a v, %.4g (h(u, v) - %.4g))",
            "  N  = normalize(T x B)  central differences of P",
            "  V  = normalize(eye - P)   R = 2 (N.V) N - V",
            "  F  = clamp(%.3g + %.3g (1 - N.V)^%.3g, 0, 1)",
            "Per pixel (SPEC 6, 7):",
            "  E  = env(R, yaw %.4g) * M,   M = (%.3g, %.3g, %.3g)",
            "  C1 = F M + (1 - F) E     C2 = C1 / 2",
            "  L  = logo(u, v)          C = C1 + L.rgb (C2 - C1)",
            "  out = L.a > %.3g ? bg + L.a (C - bg) : bg",
        };
        snprintf(lines[n++], 160, "%s", fmt[0]);
        snprintf(lines[n++], 160, fmt[1], s->strength, s->midlevel);
        snprintf(lines[n++], 160, "%s", fmt[2]);
        snprintf(lines[n++], 160, "%s", fmt[3]);
        snprintf(lines[n++], 160, fmt[4], s->fresnel_bias, s->fresnel_scale, s->fresnel_power);
        snprintf(lines[n++], 160, "%s", fmt[5]);
        snprintf(lines[n++], 160, fmt[6], s->env_yaw, s->material.x, s->material.y, s->material.z);
        snprintf(lines[n++], 160, "%s", fmt[7]);
        snprintf(lines[n++], 160, "%s", fmt[8]);
        snprintf(lines[n++], 160, fmt[9], s->alpha_cutoff);
        return n;
    }
    for (int row = 0; row < VIEW_PARAMS; row++) {
        const param *p = &params[row];
        char val[32], bar[VIEW_SLIDER_W + 1], range[32];
        int kinds = o->scene.background_image ? 3 : 2;
        if (row == 16) snprintf(val, sizeof val, "%s", v->bg == 0 ? "colour" : v->bg == 1 ? "env" : "image");
        else if (row == 14) snprintf(val, sizeof val, "%.2f%s", v->t, v->paused ? " (p)" : "");
        else if (row == 15 && o->pulse_audio) snprintf(val, sizeof val, "audio");
        else snprintf(val, sizeof val, row == 0 ? "%.3f" : "%.4g", value(v, row));
        if (row == 14) memset(bar, ' ', VIEW_SLIDER_W), bar[VIEW_SLIDER_W] = 0;   /* time: no range */
        else if (row == 16) slider(bar, (float)v->bg, 0, (float)(kinds - 1));
        else slider(bar, value(v, row), p->lo, p->hi);
        if (row == 14) snprintf(range, sizeof range, "Space");
        else if (row == 16) snprintf(range, sizeof range, "%s", kinds == 3 ? "col env img" : "colour env");
        else snprintf(range, sizeof range, row == 0 ? "%.3f-%.3f" : "%g..%g", p->lo, p->hi);
        if (row == v->selected) *highlight = n;
        snprintf(lines[n++], 160, "%c %-13s [%s] %-8s %s", row == v->selected ? '>' : ' ', p->name, bar, val, range);
    }
    snprintf(lines[n++], 160, "  H hide   F2 keys   G shaders   Ctrl+S save");
    return n;
}
