/* options.h - the render options shared by `render` and `bench`: parsing
 * every SPEC flag into a dsp_scene, loading the files it names. */
#ifndef DSP_CLI_OPTIONS_H
#define DSP_CLI_OPTIONS_H

#include "displace.h"

enum { EXIT_USAGE = 2, EXIT_FAIL = 1 };

typedef struct cli_options {
    dsp_scene scene;
    const char *height_path, *logo_path, *env_path, *background_path, *output;
    dsp_image height, logo, env, background;
    int threads;             /* 0 = all online CPUs */
    int frames;              /* bench: 0 = default */
    int json;                /* bench */
    int size_given, threads_given, grid_given;
} cli_options;

/* Text listing the render options, for --help. */
extern const char cli_render_options_help[];

/* Parses argv[first..argc). `extra` enables the bench-only flags. Prints one
 * error line and returns EXIT_USAGE on a bad flag or value; 0 when fine;
 * -1 when --help was asked for. */
int cli_parse(int argc, char **argv, int first, int bench, const char *cmd, cli_options *o);

/* Loads the named files, checks the scene; prints one line on failure and
 * returns the exit status (0 when fine). */
int cli_prepare(cli_options *o, const char *cmd);
void cli_options_free(cli_options *o);

#endif
