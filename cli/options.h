/* options.h - the options shared by `render`, `animate` and `bench`: strict
 * parsing of every SPEC flag into a dsp_scene, the animation flags, and the
 * loading of the files they name. */
#ifndef DSP_CLI_OPTIONS_H
#define DSP_CLI_OPTIONS_H

#include <stdio.h>

#include "displace.h"

enum { EXIT_USAGE = 2, EXIT_FAIL = 1 };

typedef enum cli_mode { CLI_RENDER, CLI_ANIMATE, CLI_BENCH, CLI_BAKE, CLI_VIEW } cli_mode;

/* What changes with time: the library's animation (dsp_animation). */
typedef dsp_animation cli_anim;

typedef struct cli_options {
    cli_mode mode;
    dsp_scene scene;
    cli_anim anim;
    const char *height_path, *logo_path, *env_path, *background_path, *output, *mesh_path;
    const char *pulse_audio;  /* --pulse-audio WAV: its envelope is anim.envelope */
    int audio_fd;             /* the audio, opened once (-1: not yet): analysed and muxed alike */
    dsp_image height, logo, env, background;
    dsp_mesh mesh;
    int has_height_range;
    float height_range[2];   /* --height-range LO,HI */
    dsp_bake_desc bake;      /* bake: --base, --max-error, --max-triangles, --max-vertices, --tile(s), --xy */
    int tile_given, xy_given, midlevel_given;
    dsp_georef geo;          /* bake: the height map's georeference (dsp_dem_load) */
    dsp_dem_info dem;        /* bake of a tile: the whole DEM, when only the tile's window is read */
    float z_scale;           /* bake --z-scale (0: 1), CRS positions */
    float max_error_m;       /* bake --max-error 2m: metres (0: not given so) */
    double height_unit_m;    /* with --xy crs: metres of the normalised height scale's 1 */
    int threads;             /* 0 = all online CPUs */
    int max_memory_mb;       /* --max-memory, 0: not given */
    dsp_backend backend;     /* --backend cpu|gl */
    int frames;              /* bench: frames per case, 0 = default */
    int json;                /* bench */
    int first, last;         /* animate --frames A-B, last = -1: to the end */
    int verbose, quiet;      /* animate, bake */
    int pause, screenshot_after;   /* view: start paused; save -o after N frames and exit */
    dsp_write_desc write;    /* render: --depth, --quality */
    char **owned;            /* the tokens of --scene files, which the paths above point into */
    int nowned, scene_depth;
    int size_given, threads_given, time_given;
} cli_options;

/* A row of the one table of flags (options.c): the name and its other
 * spelling, the commands (1 << cli_mode) taking it, whether it takes a
 * value, its help (the value's name, the text, the section) and its
 * parser. */
typedef struct cli_flag {
    const char *name, *alias;
    unsigned modes;
    int takes_value;
    const char *metavar, *help, *section;
    /* reads the value (NULL for a switch) into o; EXIT_USAGE after a line */
    int (*parse)(const char *flag, const char *val, cli_options *o, cli_mode mode, const char *cmd);
} cli_flag;
/* The row of a flag ("--strength") for mode, else another command's, else
 * NULL. */
const cli_flag *cli_find_flag(const char *name, cli_mode mode);

/* --scene FILE.json (scene_file.c): its keys, the flags' names without
 * "--", as argv tokens ("--strength", "0.1", ...) for `mode`; paths in it
 * relative to the file's folder. Returns 0, or an exit status after one
 * error line naming the file and key. */
int cli_scene_tokens(const char *path, cli_mode mode, const char *cmd, char ***tokens, int *count);
/* Writes base (o's scene as the viewer changed it, before the animation),
 * o's inputs and animation and time t to path as a scene file, atomically,
 * and prints to `cmdline` (when not NULL) the render command of the same
 * frame. 0 on success, else one error line. */
int cli_scene_save(const char *path, const cli_options *o, const dsp_scene *base, double t, FILE *cmdline);

/* The help of every flag a mode takes, by section, from the table. */
/* Every flag a command takes, a line each, from the table cli_parse reads:
 * what `displace __flags CMD` prints for the shell completion. */
void cli_print_flags(cli_mode mode);
void cli_print_options(cli_mode mode);

/* Parses argv[first..argc). Prints one error line and returns EXIT_USAGE on a
 * bad flag or value; 0 when fine; -1 when --help was asked for. */
int cli_parse(int argc, char **argv, int first, cli_mode mode, const char *cmd, cli_options *o);

/* Loads the named files and the WAV, checks the scene; prints one line on
 * failure and returns the exit status (0 when fine). */
int cli_prepare(cli_options *o, const char *cmd);
void cli_options_free(cli_options *o);
/* The renderer the options ask for; prints one line and returns NULL when it
 * cannot be made (no GL context, say). */
dsp_renderer *cli_renderer(const cli_options *o, int threads, const char *cmd);
/* A frame buffer of `bytes` (NULL when out of memory; free() it), on a
 * 64-byte boundary: the CPU renderer writes rows so aligned with whole-line
 * streaming stores (4K, 1 thread: 22.5 -> 22.1 ms against malloc's 16). */
void *cli_frame_alloc(size_t bytes);

#endif
