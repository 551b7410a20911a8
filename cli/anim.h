/* anim.h - the audio behind --pulse-audio: its length, and its bass
 * envelope for the library's animation (dsp_animation, dsp_bass_envelope). */
#ifndef DSP_CLI_ANIM_H
#define DSP_CLI_ANIM_H

#include <stddef.h>
#include <stdint.h>

#include "options.h"

/* Loads --pulse-audio through libsndfile; prints one line on failure. *fd
 * is the audio's descriptor: -1 opens path (and keeps it there), else that
 * file is read again from its start. */
int cli_anim_load_audio(cli_anim *a, const char *path, const char *cmd, int *fd);
/* The length of an audio file in seconds (0, or EXIT_FAIL with a message);
 * *fd as above. */
int cli_anim_audio_seconds(const char *path, const char *cmd, int *fd, double *seconds);

#endif
