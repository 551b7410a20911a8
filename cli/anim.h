/* anim.h - the time-dependent parameters of `animate` (and of `render` given
 * the same flags): beat or audio pulse of the strength, START:END ranges of
 * the rotation and environment yaw, the fade. Every value is a function of
 * the frame's time alone, so any frame can be rendered on its own. */
#ifndef DSP_CLI_ANIM_H
#define DSP_CLI_ANIM_H

#include <stddef.h>
#include <stdint.h>

#include "options.h"

/* Time of frame k: (float)(start + k / fps). */
float cli_anim_time(const cli_anim *a, long k);
/* Number of frames in the duration: round(duration fps), at least 1. */
long cli_anim_frames(const cli_anim *a);
/* The scene at time t: base with the animated fields replaced. */
void cli_anim_scene(const cli_anim *a, const dsp_scene *base, float t, dsp_scene *out);
/* Fades an RGBA8 image for time t (no-op without --fade). */
void cli_anim_fade(const cli_anim *a, float t, uint8_t *rgba, size_t pixels);
/* The same on float RGBA (1 is white). */
void cli_anim_fade_float(const cli_anim *a, float t, float *rgba, size_t pixels);

/* The bass envelope of a sound file: low-passed at 150 Hz, RMS over each
 * frame's 1/fps window, normalised to its maximum, then h = 0.8 h + 0.2 x
 * frame by frame. Returns the number of frames (0 on error, with errno). */
int cli_bass_envelope(const float *mono, long samples, double rate, double fps, float **out);
/* Loads --pulse-audio through libsndfile; prints one line on failure. */
int cli_anim_load_audio(cli_anim *a, const char *cmd);
/* The length of an audio file in seconds (0, or EXIT_FAIL with a message). */
int cli_anim_audio_seconds(const char *path, const char *cmd, double *seconds);

#endif
