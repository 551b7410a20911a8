/* view_panel.h - the viewer's state and its settings panel, apart from the
 * window: the live scene every key, drag and wheel edits (the scene before
 * the animation, which Ctrl+S saves), the table of live parameters, and the
 * text of the overlay's pages. No SDL here. */
#ifndef DSP_CLI_VIEW_PANEL_H
#define DSP_CLI_VIEW_PANEL_H

#include "options.h"

typedef struct view_state {
    double t;
    int paused, orbit, bg;          /* bg: 0 colour, 1 env, 2 image (when given) */
    dsp_scene live;                 /* o's scene as edited, before the animation */
    float pulse_bpm;
    float orbit_yaw, orbit_pitch, orbit_dist;
    int overlay, page, selected;    /* page: VIEW_PAGE_* */
} view_state;

/* G turns the shaders' pages: the GL backend's GLSL, vertex then pixel
 * stage, then the SPEC's formulas with the current values. */
enum { VIEW_PAGE_PARAMS, VIEW_PAGE_KEYS, VIEW_PAGE_GLSL_VERTEX, VIEW_PAGE_GLSL_PIXEL, VIEW_PAGE_SHADERS,
       VIEW_PARAMS = 17, VIEW_MAX_LINES = 40 };
/* A row of the parameters' page: "> NAME(13) [SLIDER] VALUE RANGE"; the
 * slider's cells are the columns VIEW_SLIDER_COL .. + VIEW_SLIDER_W - 1. */
enum { VIEW_SLIDER_COL = 17, VIEW_SLIDER_W = 16 };

void view_reset(view_state *v, const cli_options *o);
/* The live scene with the orbit's eye, and the animation as edited (the
 * pulse, an environment yaw range turned with the yaw). */
void view_base(const view_state *v, const cli_options *o, dsp_scene *base, cli_anim *anim);
/* The scene of the frame at v->t. */
void view_scene(const view_state *v, const cli_options *o, dsp_scene *s);
/* Changes parameter `row` by `steps` steps (fractions: a drag); writes the
 * line to print ("fov 61.000"). */
void view_change(view_state *v, const cli_options *o, int row, float steps, char *line, size_t n);
const char *view_param_name(int row);
/* Sets parameter `row` to `fraction` (0 .. 1) of its range: a click or a
 * drag on its slider. */
void view_set(view_state *v, const cli_options *o, int row, float fraction, char *line, size_t n);
/* The overlay's lines for the page: the status line (fps, frame ms, backend,
 * threads, size) first. Returns the count; *highlight the selected row's
 * line or -1. */
int view_lines(const view_state *v, const cli_options *o, const char *status, char lines[][160], int *highlight);

#endif
