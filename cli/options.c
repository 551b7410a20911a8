/* options.c - strict parsing of the render flags: a number must be the whole
 * argument and finite, lists have exactly their count of items, and every
 * error is one line naming the flag. Range checks belong to
 * dsp_scene_check(), so the library and the CLI refuse the same scenes. */
#include <ctype.h>
#include <dirent.h>
#include <errno.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/resource.h>
#include <sys/stat.h>
#include <unistd.h>

#include "anim.h"
#include "options.h"

/* The scene file whose keys are being parsed, for the messages (NULL: the
 * command line). */
static const char *parse_origin;

static int bad(const char *cmd, const char *flag, const char *what, const char *value)
{
    if (parse_origin) fprintf(stderr, "displace %s: %s: %s: %s (got \"%s\")\n", cmd, parse_origin, flag + 2, what, value);
    else fprintf(stderr, "displace %s: %s: %s (got \"%s\")\n", cmd, flag, what, value);
    return EXIT_USAGE;
}

/* strtod and strtol skip leading blanks; a value is the whole argument, so
 * a blank at its start (or an item's) is refused like one at its end. */
static int blank(const char *s) { return isspace((unsigned char)*s); }

/* Parses exactly n comma-separated finite numbers. */
static int parse_floats(const char *s, float *out, int n)
{
    const char *p = s;
    for (int i = 0; i < n; i++) {
        char *end;
        if (blank(p)) return 0;
        errno = 0;
        double d = strtod(p, &end);
        if (end == p || errno == ERANGE || !isfinite(d) || fabs(d) > 3.0e38) return 0;
        out[i] = (float)d;
        p = end;
        if (i + 1 < n) {
            if (*p != ',') return 0;
            p++;
        }
    }
    return *p == 0;
}

/* Parses "AxB" of two positive ints up to `max`. */
static int parse_dims(const char *s, int *a, int *b, long max)
{
    char *end;
    errno = 0;
    long x = strtol(s, &end, 10);
    if (end == s || (*end != 'x' && *end != 'X') || errno || blank(s)) return 0;
    const char *q = end + 1;
    long y = strtol(q, &end, 10);
    if (end == q || *end || errno || x < 1 || y < 1 || x > max || y > max || blank(q)) return 0;
    if (s[0] == '+' || s[0] == '-' || q[0] == '+' || q[0] == '-') return 0;
    *a = (int)x;
    *b = (int)y;
    return 1;
}

static int parse_int(const char *s, int *out, long lo, long hi)
{
    char *end;
    errno = 0;
    long v = strtol(s, &end, 10);
    if (end == s || *end || errno || v < lo || v > hi || blank(s)) return 0;
    *out = (int)v;
    return 1;
}

/* Parses "A,B": two ints in [lo, hi]. */
static int parse_int_pair(const char *s, int out[2], long lo, long hi)
{
    const char *comma = strchr(s, ',');
    char first[32];
    if (!comma || comma - s >= (ptrdiff_t)sizeof first) return 0;
    memcpy(first, s, (size_t)(comma - s));
    first[comma - s] = 0;
    return parse_int(first, &out[0], lo, hi) && parse_int(comma + 1, &out[1], lo, hi) && first[0] != '+' &&
           comma[1] != '+';
}

static dsp_vec3 vec3_of(const float f[3]) { dsp_vec3 v = {f[0], f[1], f[2]}; return v; }

/* Parses "A,B,C" or, with `range`, "A,B,C:D,E,F" into start and end. */
static int parse_range(const char *s, float *a, float *b, int n, int *is_range)
{
    const char *colon = strchr(s, ':');
    *is_range = colon != NULL;
    if (!colon) return parse_floats(s, a, n);
    char head[256];
    size_t len = (size_t)(colon - s);
    if (len >= sizeof head) return 0;
    memcpy(head, s, len);
    head[len] = 0;
    return parse_floats(head, a, n) && parse_floats(colon + 1, b, n);
}

/* Animate's --frames A-B (B may be omitted: to the end). */
static int parse_frame_range(const char *s, int *first, int *last)
{
    char *end;
    errno = 0;
    long a = strtol(s, &end, 10);
    if (end == s || errno || a < 0 || a > 10000000 || *end != '-' || s[0] == '-' || s[0] == '+' || blank(s)) return 0;
    const char *q = end + 1;
    if (!*q) { *first = (int)a; *last = -1; return 1; }
    long b = strtol(q, &end, 10);
    if (end == q || *end || errno || b < a || b > 10000000 || q[0] == '+' || q[0] == '-' || blank(q)) return 0;
    *first = (int)a;
    *last = (int)b;
    return 1;
}

/* ---- a parser for each flag (the table's `parse`) --------------------------
 * Each reads its flag's value (NULL for a switch) into o, or prints one
 * line and returns EXIT_USAGE. */
#define PARSER(fn)                                                                                  \
    static int fn(const char *flag __attribute__((unused)), const char *val __attribute__((unused)), \
                  cli_options *o, cli_mode mode __attribute__((unused)), const char *cmd __attribute__((unused)))

static int parse_scene_file(const char *path, cli_mode mode, const char *cmd, cli_options *o);

/* One finite number, or three A,B,C, into f; else the line. */
static int number(const char *cmd, const char *flag, const char *val, float *f)
{
    return parse_floats(val, f, 1) ? 0 : bad(cmd, flag, "expected a finite number", val);
}
static int numbers3(const char *cmd, const char *flag, const char *val, float *f)
{
    return parse_floats(val, f, 3) ? 0 : bad(cmd, flag, "expected three finite numbers A,B,C", val);
}

PARSER(p_scene) { return parse_scene_file(val, mode, cmd, o); }
PARSER(p_output) { o->output = val; return 0; }
PARSER(p_height) { o->height_path = val; return 0; }
PARSER(p_logo) { o->logo_path = val; return 0; }
PARSER(p_env) { o->env_path = val; return 0; }
PARSER(p_mesh) { o->mesh_path = val; return 0; }
PARSER(p_pulse_audio) { o->pulse_audio = val; return 0; }
PARSER(p_json) { return o->json = 1, 0; }
PARSER(p_delaunay) { return o->bake.delaunay = 1, 0; }
PARSER(p_fade) { return o->anim.fade = 1, 0; }
PARSER(p_verbose) { return o->verbose = 1, 0; }
PARSER(p_quiet) { return o->quiet = 1, 0; }
PARSER(p_pause) { return o->pause = 1, 0; }

PARSER(p_subdiv)
{
    return parse_int(val, &o->scene.subdiv, 0, DSP_MAX_SUBDIV) ? 0 : bad(cmd, flag, "expected a level 0 .. 8", val);
}

PARSER(p_max_triangles)
{
    int t;
    if (!parse_int(val, &t, 2, 2000000000)) return bad(cmd, flag, "expected a count >= 2", val);
    o->bake.max_triangles = (uint32_t)t;
    return 0;
}

PARSER(p_max_vertices)
{
    int t;
    if (!parse_int(val, &t, 4, 2000000000)) return bad(cmd, flag, "expected a count >= 4", val);
    o->bake.max_vertices = (uint32_t)t;
    return 0;
}

PARSER(p_tile)
{
    int ij[2];
    if (!parse_int_pair(val, ij, 0, DSP_MAX_BAKE_GRID_SIDE)) return bad(cmd, flag, "expected I,J, each >= 0", val);
    o->bake.tile_x = ij[0];
    o->bake.tile_y = ij[1];
    o->tile_given = 1;
    return 0;
}

PARSER(p_tiles)
{
    int ij[2];
    if (!parse_int_pair(val, ij, 1, DSP_MAX_BAKE_GRID_SIDE)) return bad(cmd, flag, "expected NI,NJ, each 1 .. 16384", val);
    o->bake.tiles_x = ij[0];
    o->bake.tiles_y = ij[1];
    return 0;
}

PARSER(p_xy)
{
    if (!strcmp(val, "spec")) o->bake.xy = DSP_BAKE_XY_DEFAULT;
    else if (!strcmp(val, "pixels")) o->bake.xy = DSP_BAKE_XY_PIXELS;
    else if (!strcmp(val, "crs")) o->bake.xy = DSP_BAKE_XY_CRS;
    else return bad(cmd, flag, "expected spec, pixels or crs", val);
    o->xy_given = 1;
    return 0;
}

PARSER(p_backend)
{
    if (!strcmp(val, "cpu")) o->backend = DSP_BACKEND_CPU;
    else if (!strcmp(val, "gl")) o->backend = DSP_BACKEND_GL;
    else return bad(cmd, flag, "expected cpu or gl", val);
    return 0;
}

PARSER(p_samples)
{
    int n;
    if (!parse_int(val, &n, 1, 16) || (n != 1 && n != 4 && n != 9 && n != 16))
        return bad(cmd, flag, "expected 1, 4, 9 or 16", val);
    o->scene.samples = n;
    return 0;
}

PARSER(p_depth)
{
    if (!parse_int(val, &o->write.depth, 8, 16) || (o->write.depth != 8 && o->write.depth != 16))
        return bad(cmd, flag, "expected 8 or 16 bits", val);
    return 0;
}

PARSER(p_quality)
{
    return parse_int(val, &o->write.quality, 1, 100) ? 0 : bad(cmd, flag, "expected 1 .. 100", val);
}

PARSER(p_screenshot_after)
{
    return parse_int(val, &o->screenshot_after, 1, 1000000) ? 0 : bad(cmd, flag, "expected frames >= 1", val);
}

PARSER(p_max_memory)
{
    int mb;
    if (!parse_int(val, &mb, 16, 1 << 30)) return bad(cmd, flag, "expected megabytes, 16 or more", val);
    dsp_set_allocation_limit((uint64_t)mb << 20);
    o->max_memory_mb = mb;
    return 0;
}

PARSER(p_height_range)
{
    if (!parse_floats(val, o->height_range, 2) || !(o->height_range[1] > o->height_range[0]))
        return bad(cmd, flag, "expected LO,HI with LO < HI", val);
    o->has_height_range = 1;
    return 0;
}

PARSER(p_background)
{
    dsp_scene *s = &o->scene;
    float f[3];
    o->background_path = NULL;
    if (!strcmp(val, "env")) s->background = DSP_BACKGROUND_ENV;
    else if (parse_floats(val, f, 3)) { s->background = DSP_BACKGROUND_COLOR; s->background_color = vec3_of(f); }
    else if (strchr(val, ',') && access(val, F_OK) != 0) return bad(cmd, flag, "expected R,G,B, env or an image file", val);
    else { s->background = DSP_BACKGROUND_IMAGE; o->background_path = val; }
    return 0;
}

PARSER(p_size)
{
    if (!parse_dims(val, &o->scene.width, &o->scene.height, DSP_MAX_OUTPUT_SIDE))
        return bad(cmd, flag, "expected WxH, each 1 .. 16384", val);
    o->size_given = 1;
    return 0;
}

PARSER(p_grid)
{
    int max = mode == CLI_BAKE ? DSP_MAX_BAKE_GRID_SIDE : DSP_MAX_GRID_SIDE;
    if (!parse_dims(val, &o->scene.grid_x, &o->scene.grid_y, max) || o->scene.grid_x < 2 || o->scene.grid_y < 2)
        return bad(cmd, flag, mode == CLI_BAKE ? "expected NXxNY, each 2 .. 16384" : "expected NXxNY, each 2 .. 4096", val);
    return 0;
}

PARSER(p_threads)
{
    if (!parse_int(val, &o->threads, 1, 256)) return bad(cmd, flag, "expected an integer 1 .. 256", val);
    o->threads_given = 1;
    return 0;
}

PARSER(p_bench_frames)
{
    return parse_int(val, &o->frames, 1, 100000) ? 0 : bad(cmd, flag, "expected an integer 1 .. 100000", val);
}

PARSER(p_frame_range)
{
    return parse_frame_range(val, &o->first, &o->last) ? 0 : bad(cmd, flag, "expected A-B, 0 <= A <= B", val);
}

PARSER(p_rotate)
{
    float f[3], g[3];
    int range;
    if (!parse_range(val, f, g, 3, &range) || (range && mode == CLI_BENCH))
        return bad(cmd, flag, mode == CLI_BENCH ? "expected P,Y,R" : "expected P,Y,R or P,Y,R:P,Y,R", val);
    o->scene.rotate_deg = vec3_of(f);
    o->anim.rotate_range = range;
    if (range) o->anim.rotate_end = vec3_of(g);
    return 0;
}

PARSER(p_env_yaw)
{
    float f[3], g[3];
    int range;
    if (!parse_range(val, f, g, 1, &range) || (range && mode == CLI_BENCH))
        return bad(cmd, flag, mode == CLI_BENCH ? "expected degrees" : "expected DEG or A:B", val);
    o->scene.env_yaw = f[0];
    o->anim.yaw_range = range;
    if (range) o->anim.yaw_end = g[0];
    return 0;
}

PARSER(p_strength)
{
    float f[3];
    if (number(cmd, flag, val, f)) return EXIT_USAGE;
    o->scene.zero_is_value |= DSP_ZERO_STRENGTH;
    o->scene.strength = f[0];
    return 0;
}


PARSER(p_fresnel)
{
    float f[3];
    if (numbers3(cmd, flag, val, f)) return EXIT_USAGE;
    if (!(f[2] > 0.0f)) return bad(cmd, flag, "power must be > 0", val);
    dsp_scene *s = &o->scene;
    s->fresnel_bias = f[0];
    s->zero_is_value |= DSP_ZERO_FRESNEL_SCALE;
    s->fresnel_scale = f[1];
    s->fresnel_power = f[2];
    return 0;
}


/* A finite number x into target (a float or a double) when cond holds;
 * `why` names the range when it does not. */
#define NUMBER(fn, cond, target, why)                                       \
    PARSER(fn)                                                              \
    {                                                                       \
        float f[3];                                                         \
        if (number(cmd, flag, val, f)) return EXIT_USAGE;                   \
        const float x = f[0];                                               \
        if (!(cond)) return bad(cmd, flag, (why), val);                     \
        (target) = x;                                                       \
        return 0;                                                           \
    }
/* A finite number into target, and a note that it was given. */
#define NUMBER_GIVEN(fn, target, given)                                     \
    PARSER(fn)                                                              \
    {                                                                       \
        float f[3];                                                         \
        if (number(cmd, flag, val, f)) return EXIT_USAGE;                   \
        (target) = f[0];                                                    \
        (given) = 1;                                                        \
        return 0;                                                           \
    }
NUMBER_GIVEN(p_time, o->scene.time, o->time_given)
NUMBER_GIVEN(p_midlevel, o->scene.midlevel, o->midlevel_given)
NUMBER(p_cutoff, 1, o->scene.alpha_cutoff, "")
NUMBER(p_fov, x >= DSP_MIN_FOV && x < 180.0f, o->scene.fov_deg, "must be in [0.001, 180) degrees")
NUMBER(p_near, x > 0.0f, o->scene.near_plane, "must be > 0")
NUMBER(p_far, x > 0.0f, o->scene.far_plane, "must be > 0 and above --near")
NUMBER(p_base, x > 0.0f && x <= 1e6f, o->bake.base, "must be in (0, 1e6]")
NUMBER(p_z_scale, x > 0.0f && x <= 1e6f, o->z_scale, "must be in (0, 1e6]")

/* E, a fraction of the height range, or Em: metres (a georeferenced DEM) */
PARSER(p_max_error)
{
    size_t len = strlen(val);
    char num[64];
    float f[3];
    if (len > 1 && len < sizeof num && val[len - 1] == 'm') {
        memcpy(num, val, len - 1);
        num[len - 1] = 0;
        if (!parse_floats(num, f, 1) || !(f[0] > 0)) return bad(cmd, flag, "expected metres > 0 (2m)", val);
        o->max_error_m = f[0];
        return 0;
    }
    if (!parse_floats(val, f, 1) || !(f[0] > 0.0f && f[0] < 1.0f))
        return bad(cmd, flag, "expected E in (0, 1), or metres (2m)", val);
    o->bake.max_error = f[0];
    o->max_error_m = 0;
    return 0;
}
NUMBER(p_pulse, x > 0.0f && x <= 1000.0f, o->anim.pulse_bpm, "must be in (0, 1000] beats per minute")
NUMBER(p_start, fabsf(x) <= 1e6f, o->anim.start, "must be within +-1e6 seconds")
NUMBER(p_duration, x > 0.0f && x <= 86400.0f, o->anim.duration, "must be in (0, 86400] seconds")
NUMBER(p_fps, x >= 1.0f && x <= 240.0f, o->anim.fps, "must be in [1, 240]")

/* Three finite numbers A,B,C (f) into the vector target when cond holds,
 * and the scene's zero_is_value bit `zero` (a 0 given is a value). */
#define VECTOR(fn, cond, target, zero, why)                                 \
    PARSER(fn)                                                              \
    {                                                                       \
        float f[3];                                                         \
        if (numbers3(cmd, flag, val, f)) return EXIT_USAGE;                 \
        if (!(cond)) return bad(cmd, flag, (why), val);                     \
        (target) = vec3_of(f);                                              \
        o->scene.zero_is_value |= (zero);                                   \
        return 0;                                                           \
    }
VECTOR(p_material, 1, o->scene.material, DSP_ZERO_MATERIAL, "")
VECTOR(p_eye, 1, o->scene.eye, DSP_ZERO_EYE, "")
VECTOR(p_target, 1, o->scene.target, 0, "")
VECTOR(p_up, f[0] != 0 || f[1] != 0 || f[2] != 0, o->scene.up, 0, "must not be zero")

/* ---- the one table of flags --------------------------------------------
 * Every flag a command takes, with its help: parsing looks flags up here,
 * help and man pages (scripts/man.sh) print it, and the bash completion
 * lists it (displace __flags CMD), so the three cannot drift apart. A flag
 * whose help differs by command has a row per variant; a row without a name
 * is a note under its section. Rows print in this order, a section's title
 * before its first row that the command takes. */
#define M_R (1u << CLI_RENDER)
#define M_A (1u << CLI_ANIMATE)
#define M_B (1u << CLI_BENCH)
#define M_K (1u << CLI_BAKE)
#define M_V (1u << CLI_VIEW)
#define M_ALL (M_R | M_A | M_B | M_V)
#define M_EVERY (M_ALL | M_K)

static const char S_GEN[] = "", S_IN[] = "Inputs (default: the built-in scene):", S_SURF[] = "Surface:",
                  S_CAM[] = "Camera:", S_OUT[] = "Output:", S_MESH[] = "Meshes (SPEC 9):",
                  S_ANIM[] = "Animation (frame k is at time t = start + k / fps):",
                  S_LEAN[] = "Lean meshes (the grid as a height field: greedy insertion, then decimation):",
                  S_SOLID[] = "Solids:", S_VIEW[] = "The window:", S_BENCH[] = "Measuring:";

static const cli_flag flags[] = {
    {"-o", "--output", M_R, 1, "FILE", "OUT.png (8-bit, or 16 with --depth), .jpg/.jpeg or .exr (linear\nfloat); - is PNG on stdout", S_GEN, p_output},
    {"-o", "--output", M_A, 1, "OUT", "frames/%04d.png: a PNG sequence numbered by absolute frame index;\nOUT.mp4, .webm, .gif: a video encoded by ffmpeg (with --pulse-audio,\nmp4 and webm carry that audio, in sync)", S_GEN, p_output},
    {"-o", "--output", M_K, 1, "FILE", "OUT.obj, .ply, .stl or .glb", S_GEN, p_output},
    {"-o", "--output", M_V, 1, "FILE", "where S saves (default displace-view-N.png)", S_GEN, p_output},
    {"--scene", NULL, M_EVERY, 1, "FILE.json", "options from a file: {\"strength\": 0.1, \"eye\": [1, 0.5, 1.2], ...},\nthe flags' names without --; flags after it override it", S_GEN, p_scene},
    {"--depth", NULL, M_R, 1, "8|16", "PNG bits a channel (default 8)", S_GEN, p_depth},
    {"--quality", NULL, M_R, 1, "Q", "JPEG quality 1 .. 100 (default 90)", S_GEN, p_quality},
    {"--frames", NULL, M_A, 1, "A-B", "only frames A to B (inclusive; B may be left out), identical to\nthe same frames of a whole run", S_GEN, p_frame_range},
    {"-v", "--verbose", M_A, 0, NULL, "a line per frame when stderr is not a terminal", S_GEN, p_verbose},
    {"-q", "--quiet", M_A | M_K, 0, NULL, "no progress bar", S_GEN, p_quiet},
    {"--height", NULL, M_EVERY, 1, "FILE", "height map: PNG (any type, 8/16 bit), JPEG, .hdr, TIFF, OpenEXR;\nluma is height; DEMs through GDAL: GeoTIFF of any sample type,\nSRTM .hgt, ESRI .asc, USGS .dem, .bil (bake: in their CRS)", S_IN, p_height},
    {"--logo", NULL, M_EVERY, 1, "FILE", "RGBA decal: RGB 0 = full colour, 1 = half; A masks the shape (its\naspect is the quad's)", S_IN, p_logo},
    {"--env", NULL, M_ALL, 1, "FILE", "environment: equirect 2:1, cube strip 1:6 or cross 4:3", S_IN, p_env},
    {"--background", NULL, M_ALL, 1, "R,G,B|env|FILE", "linear colour, the environment, or an image (default 0.06,0.06,0.08)", S_IN, p_background},
    {"--height-range", NULL, M_EVERY, 1, "LO,HI", "map height values LO..HI to 0..1 (float TIFF/EXR: default their\nmin..max)", S_IN, p_height_range},
    {"--grid", NULL, M_ALL, 1, "NXxNY", "vertex grid, 2x2 .. 4096x4096 (default: height map size)", S_SURF, p_grid},
    {"--grid", NULL, M_K, 1, "NXxNY", "vertex grid, 2x2 .. 16384x16384, streamed row by row (default:\nheight map size)", S_SURF, p_grid},
    {"--strength", NULL, M_EVERY, 1, "S", "displacement in world units (default 0.05)", S_SURF, p_strength},
    {"--midlevel", NULL, M_EVERY, 1, "M", "height of zero displacement (default 0)", S_SURF, p_midlevel},
    {"--material", NULL, M_ALL, 1, "R,G,B", "linear material colour (default 1,0.98,0.53)", S_SURF, p_material},
    {"--fresnel", NULL, M_ALL, 1, "B,S,P", "fresnel bias, scale, power > 0 (default 0,1,2)", S_SURF, p_fresnel},
    {"--cutoff", NULL, M_ALL, 1, "A", "discard fragments with logo alpha <= A, in [0,1] (default 0)", S_SURF, p_cutoff},
    {"--rotate", NULL, M_R | M_A, 1, "P,Y,R[:P,Y,R]", "model pitch, yaw, roll in degrees (default 0,0,0); START:END\nturns over the duration", S_SURF, p_rotate},
    {"--rotate", NULL, M_B | M_V, 1, "P,Y,R", "model pitch, yaw, roll in degrees (default 0,0,0)", S_SURF, p_rotate},
    {"--env-yaw", NULL, M_R | M_A, 1, "DEG[:DEG]", "turn the environment about +y (default 0); A:B over the duration", S_SURF, p_env_yaw},
    {"--env-yaw", NULL, M_B | M_V, 1, "DEG", "turn the environment about +y (default 0)", S_SURF, p_env_yaw},
    {"--mesh", NULL, M_EVERY, 1, "FILE", "an OBJ, PLY or glTF mesh with uv instead of the quad", S_MESH, p_mesh},
    {"--subdiv", NULL, M_EVERY, 1, "L", "subdivide it L times (x4 triangles each) before displacing\n(default 0)", S_MESH, p_subdiv},
    {NULL, NULL, M_K, 0, NULL, "With --mesh, --max-error and --max-triangles simplify through meshoptimizer.", S_MESH, NULL},
    {"--time", NULL, M_R | M_B | M_V, 1, "T", "seconds; the default eye follows (1.25 sin T, 1.25 cos T/2, 1.5)", S_CAM, p_time},
    {"--eye", NULL, M_ALL, 1, "X,Y,Z", "fixed eye position (default: the path of the time)", S_CAM, p_eye},
    {"--target", NULL, M_ALL, 1, "X,Y,Z", "look-at point (default 0,0,0)", S_CAM, p_target},
    {"--up", NULL, M_ALL, 1, "X,Y,Z", "up vector (default 0,1,0)", S_CAM, p_up},
    {"--fov", NULL, M_ALL, 1, "DEG", "vertical field of view, [0.001, 180) (default 60)", S_CAM, p_fov},
    {"--near", NULL, M_ALL, 1, "N", "near clip plane, > 0 (default 0.1)", S_CAM, p_near},
    {"--far", NULL, M_ALL, 1, "F", "far clip plane, above --near (default 16)", S_CAM, p_far},
    {"--size", NULL, M_ALL, 1, "WxH", "pixels, up to 16384 a side (default 1280x720)", S_OUT, p_size},
    {"--samples", NULL, M_ALL, 1, "N", "anti-aliasing: 1, 4, 9 or 16 samples a pixel on a k x k grid,\naveraged before rounding (SPEC 10; default 1)", S_OUT, p_samples},
    {"--threads", NULL, M_ALL, 1, "N", "worker threads (default: all online CPUs)", S_OUT, p_threads},
    {"--backend", NULL, M_ALL, 1, "cpu|gl", "the CPU renderer (default) or OpenGL 3.3 through EGL, headless", S_OUT, p_backend},
    {"--max-memory", NULL, M_EVERY, 1, "MB", "the most memory the run may take, all of it (default: no total;\nno one input or buffer over 4096)", S_OUT, p_max_memory},
    {"--start", NULL, M_R | M_A, 1, "T", "time of frame 0, seconds (default 0)", S_ANIM, p_start},
    {"--duration", NULL, M_R | M_A, 1, "S", "length in seconds (animate: required, or the audio's length)", S_ANIM, p_duration},
    {"--fps", NULL, M_R | M_A | M_V, 1, "N", "frames per second, 1 .. 240 (default 30)", S_ANIM, p_fps},
    {"--pulse", NULL, M_R | M_A | M_V, 1, "BPM", "the strength pulses on a beat: S (1 + e^(-5 phase))", S_ANIM, p_pulse},
    {"--pulse-audio", NULL, M_R | M_A | M_V, 1, "FILE.wav", "the strength follows the bass of the WAV: S (1 + h),\nh = 0.8 h + 0.2 bass each frame", S_ANIM, p_pulse_audio},
    {"--fade", NULL, M_R | M_A, 0, NULL, "fade in from white over the first second, out to black over the\nlast", S_ANIM, p_fade},
    {"--max-error", NULL, M_K, 1, "E|Em", "at most E vertical error at every grid vertex, 0 < E < 1, a\nfraction of the 0..1 height scale before strength (hmm's unit);\nEm (2m): metres, of a georeferenced DEM", S_LEAN, p_max_error},
    {"--max-triangles", NULL, M_K, 1, "N", "at most N triangles (N >= 2), the least error found for them", S_LEAN, p_max_triangles},
    {"--max-vertices", NULL, M_K, 1, "N", "at most N vertices (N >= 4)", S_LEAN, p_max_vertices},
    {"--tile", NULL, M_K, 1, "I,J", "bake tile I,J (from 0,0) of the --tiles split only: tiles share\ntheir border vertices and join without cracks (with --max-error\nthe borders are simplified on their own; no budgets)", S_LEAN, p_tile},
    {"--tiles", NULL, M_K, 1, "NI,NJ", "the split of --tile: NI x NJ tiles", S_LEAN, p_tiles},
    {"--delaunay", NULL, M_K, 0, NULL, "keep the lean mesh Delaunay (greedy insertion, no decimation):\nfewer slivers, more triangles", S_LEAN, p_delaunay},
    {"--xy", NULL, M_K, 1, "spec|pixels|crs", "positions' x, y: SPEC 3's quad (x in [-1, 1]), pixels (hmm's: x =\ncolumn, y = rows from the bottom), or crs: a georeferenced DEM's\nown coordinates (pixel centres, metres; z the height in metres\nx --z-scale; NAME.prj beside). Default: crs for a georeferenced\nDEM, else spec", S_LEAN, p_xy},
    {"--z-scale", NULL, M_K, 1, "K", "with --xy crs: z = height x K (default 1)", S_LEAN, p_z_scale},
    {"--base", NULL, M_K, 1, "H", "close the grid into a solid for printing: walls and a flat\nbottom H below the lowest point (watertight)", S_SOLID, p_base},
    {"--pause", NULL, M_V, 0, NULL, "start paused (at --time)", S_VIEW, p_pause},
    {"--screenshot-after", NULL, M_V, 1, "N", "show N frames, write the window's pixels (no display) to -o,\nexit", S_VIEW, p_screenshot_after},
    {"--frames", NULL, M_B, 1, "K", "frames per case (default 30)", S_BENCH, p_bench_frames},
    {"--json", NULL, M_B, 0, NULL, "print a JSON array instead of the table", S_BENCH, p_json},
};

const cli_flag *cli_find_flag(const char *name, cli_mode mode)
{
    const cli_flag *other = NULL;
    for (size_t k = 0; k < sizeof flags / sizeof *flags; k++) {
        const cli_flag *f = &flags[k];
        if (!f->name || (strcmp(f->name, name) && (!f->alias || strcmp(f->alias, name)))) continue;
        if (f->modes & (1u << mode)) return f;
        other = other ? other : f;
    }
    return other;
}

void cli_print_options(cli_mode mode)
{
    const char *section = NULL;
    for (size_t k = 0; k < sizeof flags / sizeof *flags; k++) {
        const cli_flag *f = &flags[k];
        if (!(f->modes & (1u << mode))) continue;
        if (f->section != section) {
            section = f->section;
            if (*section) printf("%s\n", section);
        }
        if (!f->name) {
            printf("  %s\n", f->help);
            continue;
        }
        char head[64];
        snprintf(head, sizeof head, "%s%s%s%s%s", f->name, f->alias ? ", " : "", f->alias ? f->alias : "",
                 f->metavar ? " " : "", f->metavar ? f->metavar : "");
        printf("  %-22s", head);
        if (strlen(head) > 21) printf("\n  %-22s", "");
        for (const char *p = f->help; *p; p++) {   /* continuation lines under the first */
            putchar(*p);
            if (*p == '\n') printf("  %-22s", "");
        }
        putchar('\n');
    }
    printf("  %-22s%s\n  %s\n", "-h, --help", "this help (also: displace help COMMAND)",
           "--flag=value is the same as --flag value.");
}

void cli_print_flags(cli_mode mode)
{
    for (size_t k = 0; k < sizeof flags / sizeof *flags; k++) {
        const cli_flag *f = &flags[k];
        if (!f->name || !(f->modes & (1u << mode)) || cli_find_flag(f->name, mode) != f) continue;   /* once */
        puts(f->name);
        if (f->alias) puts(f->alias);
    }
    puts("-h");
    puts("--help");
}

static int parse_args(int argc, char **argv, int first, cli_mode mode, const char *cmd, cli_options *o);

/* --scene FILE: its keys as flags, parsed where it stands (so that later
 * flags override it). The tokens live as long as the options. */
static int parse_scene_file(const char *path, cli_mode mode, const char *cmd, cli_options *o)
{
    char **tok = NULL;
    int n = 0;
    if (o->scene_depth++ > 0) {
        fprintf(stderr, "displace %s: %s: a scene file cannot name another\n", cmd, path);
        return EXIT_USAGE;
    }
    int rc = cli_scene_tokens(path, mode, cmd, &tok, &n);
    if (rc) return rc;
    char **grown = realloc(o->owned, sizeof *grown * (size_t)(o->nowned + n + 1));
    if (!grown) {
        for (int k = 0; k < n; k++) free(tok[k]);
        free(tok);
        fprintf(stderr, "displace %s: out of memory\n", cmd);
        return EXIT_FAIL;
    }
    o->owned = grown;
    memcpy(o->owned + o->nowned, tok, sizeof *tok * (size_t)n);
    o->nowned += n;
    const char *outer = parse_origin;
    parse_origin = path;
    rc = parse_args(n, tok, 0, mode, cmd, o);
    parse_origin = outer;
    free(tok);
    o->scene_depth--;
    return rc;
}

static void free_owned(cli_options *o)
{
    for (int k = 0; k < o->nowned; k++) free(o->owned[k]);
    free(o->owned);
    o->owned = NULL;
    o->nowned = 0;
}

static int check_options(cli_mode mode, const char *cmd, cli_options *o);

int cli_parse(int argc, char **argv, int first, cli_mode mode, const char *cmd, cli_options *o)
{
    memset(o, 0, sizeof *o);
    o->mode = mode;
    o->anim.fps = 30;
    o->last = -1;
    o->audio_fd = -1;
    parse_origin = NULL;
    int rc = parse_args(argc, argv, first, mode, cmd, o);
    if (rc == 0) rc = check_options(mode, cmd, o);
    if (rc) free_owned(o);
    return rc;
}

static int parse_args(int argc, char **argv, int first, cli_mode mode, const char *cmd, cli_options *o)
{
    for (int i = first; i < argc; i++) {
        const char *flag = argv[i], *inline_val = NULL;
        char name[64];
        if (!strcmp(flag, "-h") || !strcmp(flag, "--help")) return -1;
        /* --flag=value as well as --flag value */
        const char *eq = flag[0] == '-' && flag[1] == '-' ? strchr(flag, '=') : NULL;
        if (eq && (size_t)(eq - flag) < sizeof name) {
            memcpy(name, flag, (size_t)(eq - flag));
            name[eq - flag] = 0;
            flag = name;
            inline_val = eq + 1;
        }
        if (flag[0] != '-') {
            fprintf(stderr, "displace %s: unexpected argument \"%s\" (see displace %s --help)\n", cmd, flag, cmd);
            return EXIT_USAGE;
        }
        const cli_flag *fi = cli_find_flag(flag, mode);
        if (!fi || !(fi->modes & (1u << mode))) {
            if (fi && !strcmp(flag, "--time"))
                fprintf(stderr, "displace %s: --time: use --start for the time of frame 0\n", cmd);
            else
                fprintf(stderr, "displace %s: unknown option \"%s\" (see displace %s --help)\n", cmd, flag, cmd);
            return EXIT_USAGE;
        }
        if (!fi->takes_value && inline_val) {
            fprintf(stderr, "displace %s: %s takes no value (got \"%s\")\n", cmd, flag, argv[i]);
            return EXIT_USAGE;
        }
        if (!fi->takes_value) {
            fi->parse(flag, NULL, o, mode, cmd);
            continue;
        }
        if (!inline_val && i + 1 >= argc) {
            fprintf(stderr, "displace %s: %s: missing value\n", cmd, flag);
            return EXIT_USAGE;
        }
        const char *val = inline_val ? inline_val : argv[++i];
        int rc = fi->parse(flag, val, o, mode, cmd);
        if (rc) return rc;
    }
    return 0;
}

/* What holds between flags, once all are read. */
static int check_options(cli_mode mode, const char *cmd, cli_options *o)
{
    dsp_scene *s = &o->scene;
    cli_anim *a = &o->anim;
    if ((a->rotate_range || a->yaw_range || a->fade) && a->duration == 0 && !(mode == CLI_ANIMATE && o->pulse_audio)) {
        fprintf(stderr, "displace %s: %s needs --duration\n", cmd,
                a->fade ? "--fade" : a->rotate_range ? "--rotate START:END" : "--env-yaw A:B");
        return EXIT_USAGE;
    }
    if (a->pulse_bpm > 0 && o->pulse_audio) {
        fprintf(stderr, "displace %s: --pulse and --pulse-audio exclude each other\n", cmd);
        return EXIT_USAGE;
    }
    if (mode == CLI_RENDER && !o->time_given) s->time = (float)a->start;
    if (o->tile_given != (o->bake.tiles_x > 0)) {
        fprintf(stderr, "displace %s: --tile I,J and --tiles NI,NJ go together\n", cmd);
        return EXIT_USAGE;
    }
    if (o->mesh_path && (o->bake.tiles_x || o->bake.max_vertices)) {
        fprintf(stderr, "displace %s: %s is for grid bakes, not --mesh\n", cmd, o->bake.tiles_x ? "--tile" : "--max-vertices");
        return EXIT_USAGE;
    }
    if (o->mesh_path && o->bake.base > 0) {
        fprintf(stderr, "displace %s: --base closes a grid bake; a mesh is already a closed or open surface\n", cmd);
        return EXIT_USAGE;
    }
    return 0;
}

static int load(const char *path, dsp_image *img, const dsp_image **slot, const char *cmd)
{
    if (!path) return 0;
    char err[512];
    if (dsp_image_load(path, img, err, sizeof err) != DSP_OK) {
        fprintf(stderr, "displace %s: %s\n", cmd, err);
        return EXIT_FAIL;
    }
    *slot = img;
    return 0;
}

/* A simplified tile of a georeferenced DEM, at the map's size: only the
 * tile's window (and the one pixel around it its normals read) is read, so
 * no process holds more than a tile's share of the map. 1: read so; 0: not
 * such a bake, or nodata too wide at the window's edge: read it whole; -1:
 * failed, after a line. */
static int load_dem_window(cli_options *o, const char *cmd)
{
    const dsp_bake_desc *b = &o->bake;
    if (o->mode != CLI_BAKE || o->mesh_path || o->scene.grid_x || o->scene.grid_y || b->tiles_x < 1 ||
        b->tiles_y < 1 || !(b->max_error > 0 || o->max_error_m > 0) || b->max_triangles || b->max_vertices)
        return 0;
    char err[512];
    dsp_result r = dsp_dem_describe(o->height_path, &o->dem, &o->geo, err, sizeof err);
    if (r == DSP_ERR_UNSUPPORTED) return 0;   /* an image, or no georeference: read whole */
    const dsp_dem_info *m = &o->dem;
    int x, y, w, h;
    if (r == DSP_OK && dsp_bake_window(b, m->width, m->height, &x, &y, &w, &h) != DSP_OK) {
        dsp_georef_free(&o->geo);
        return 0;                              /* no tile of this map: the bake names what is wrong */
    }
    if (r == DSP_OK) {
        r = dsp_dem_load_window(o->height_path, x, y, w, h, &o->height, err, sizeof err);
        if (r == DSP_ERR_UNSUPPORTED) {        /* nodata too wide at the edge: the whole raster's fill */
            dsp_georef_free(&o->geo);
            return 0;
        }
        o->bake.window = true;
        o->bake.window_x = x;
        o->bake.window_y = y;
        o->scene.grid_x = m->width;
        o->scene.grid_y = m->height;
    }
    if (r != DSP_OK) {
        fprintf(stderr, "displace %s: %s\n", cmd, err);
        return -1;
    }
    o->scene.height_map = &o->height;
    return 1;
}

/* The height map: a DEM's heights and georeference for bake (dsp_dem_load),
 * or a tile's window of it; one float a pixel for the grid
 * (dsp_height_load), RGBA for a mesh. */
static int load_height(cli_options *o, const char *cmd)
{
    if (!o->height_path) return 0;
    int w = load_dem_window(o, cmd);
    if (w) return w < 0 ? EXIT_FAIL : 0;
    char err[512];
    /* a mesh samples the RGBA image (SPEC 9 as its reference reads it); the
     * grid, the luma alone: bake's with the georeference */
    dsp_result r = o->mesh_path ? dsp_image_load(o->height_path, &o->height, err, sizeof err)
                   : o->mode == CLI_BAKE ? dsp_dem_load(o->height_path, &o->height, &o->geo, err, sizeof err)
                                         : dsp_height_load(o->height_path, &o->height, err, sizeof err);
    if (r != DSP_OK) {
        fprintf(stderr, "displace %s: %s\n", cmd, err);
        return EXIT_FAIL;
    }
    o->scene.height_map = &o->height;
    return 0;
}

/* A georeferenced bake (--xy crs, the default for a georeferenced DEM): z
 * is the height in metres x --z-scale, as strength and midlevel of the
 * normalised map (lo .. hi to 0 .. 1); a bound in metres becomes a
 * fraction of hi - lo. Called before the map is normalised. */
static int crs_units(cli_options *o, const char *cmd)
{
    if (!o->xy_given && o->geo.valid && !o->mesh_path) o->bake.xy = DSP_BAKE_XY_CRS;
    int crs = o->bake.xy == DSP_BAKE_XY_CRS;
    if (crs && (!o->geo.valid || o->mesh_path)) {
        fprintf(stderr, "displace %s: --xy crs: %s\n", cmd, o->mesh_path ? "a grid bake's, not --mesh"
                        : "the height map has no georeference (a GeoTIFF, .hgt, .asc ... with one)");
        return EXIT_USAGE;
    }
    if (o->max_error_m > 0 && !crs) {
        fprintf(stderr, "displace %s: --max-error %gm: metres need a georeferenced DEM (--xy crs)\n", cmd,
                o->max_error_m);
        return EXIT_USAGE;
    }
    if (o->z_scale > 0 && !crs) {
        fprintf(stderr, "displace %s: --z-scale is for --xy crs (else --strength)\n", cmd);
        return EXIT_USAGE;
    }
    if (!crs) return 0;
    if ((o->scene.zero_is_value & DSP_ZERO_STRENGTH) || o->midlevel_given || o->has_height_range) {
        fprintf(stderr, "displace %s: with --xy crs z is the height in metres (times --z-scale): --strength, "
                        "--midlevel and --height-range do not apply\n", cmd);
        return EXIT_USAGE;
    }
    float lo = o->bake.window ? o->dem.lo : INFINITY, hi = o->bake.window ? o->dem.hi : -INFINITY;
    const dsp_image *hm = &o->height;
    const size_t ch = hm->channels == 1 ? 1 : 4;
    for (size_t k = 0; !o->bake.window && k < (size_t)hm->width * hm->height; k++) {
        float v = ch == 1 ? dsp_image_height(hm, k) : hm->rgba[ch * k];
        lo = v < lo ? v : lo;
        hi = v > hi ? v : hi;
    }
    double zs = o->z_scale > 0 ? o->z_scale : 1.0, range = hi > lo ? (double)hi - lo : 1.0;
    o->scene.strength = (float)(range * zs);
    o->scene.midlevel = (float)(-lo / range);
    o->scene.zero_is_value |= DSP_ZERO_STRENGTH;
    o->height_unit_m = range;
    if (o->max_error_m > 0) o->bake.max_error = (float)fmin(o->max_error_m / range, 0.9999999);
    o->bake.georef = &o->geo;
    return 0;
}

/* Whether the file at path is an input: every file read so far (named
 * inputs, scene files, the audio, each file a mesh named) is in the
 * library's input guard, by device and inode. One line names it. */
static int replaces_input(const cli_options *o, const char *path, const char *cmd)
{
    const char *input = dsp_guard_check(path);
    if (!input) return 0;
    const struct { const char *flag, *path; } named[] = {
        {"--height", o->height_path}, {"--logo", o->logo_path}, {"--env", o->env_path},
        {"--background", o->background_path}, {"--mesh", o->mesh_path}, {"--pulse-audio", o->pulse_audio}};
    for (size_t k = 0; k < sizeof named / sizeof *named; k++)
        if (named[k].path && !strcmp(named[k].path, input)) {
            fprintf(stderr, "displace %s: -o %s is the %s input: refusing to replace it\n", cmd, path, named[k].flag);
            return 1;
        }
    fprintf(stderr, "displace %s: -o %s is the input %s: refusing to replace it\n", cmd, path, input);
    return 1;
}

/* An output that is one of the inputs (the same file, by any name) would
 * replace it: refused before anything is written. A frame pattern is every
 * name its frames take (animate's range: cli_options first..last, the
 * animation's length when last is -1); any other name, '%' or not, is the
 * file itself. The library's writes check the guard again, as a last line. */
static int output_is_input(const cli_options *o, const char *cmd)
{
    if (!o->output || !strcmp(o->output, "-")) return 0;
    if (o->mode != CLI_ANIMATE || !strchr(o->output, '%')) return replaces_input(o, o->output, cmd);
    long last = o->last >= 0 ? o->last : dsp_animation_frames(&o->anim) - 1;
    const char *slash = strrchr(o->output, '/'), *base = slash ? slash + 1 : o->output;
    char path[4096];
    if (memchr(o->output, '%', (size_t)(base - o->output))) {   /* a pattern of folders: every frame */
        for (long k = o->first; k <= last; k++)
            if (snprintf(path, sizeof path, o->output, (int)k) < (int)sizeof path && replaces_input(o, path, cmd))
                return 1;
        return 0;
    }
    /* The frames' folder holds the files a frame could replace: each entry
     * that is frame k's name for some number k written in it (a digit run,
     * up to 9 digits, at any place) and k in the range. */
    int dir = (int)(base - o->output);
    snprintf(path, sizeof path, "%.*s", dir ? dir : 1, dir ? o->output : ".");
    DIR *d = opendir(path);
    if (!d) return 0;                        /* no folder yet: no file to replace */
    int hit = 0;
    for (struct dirent *e; !hit && (e = readdir(d));) {
        const char *nm = e->d_name;
        for (size_t i = 0; !hit && nm[i]; i++)
            for (size_t len = 1; !hit && len <= 9 && isdigit((unsigned char)nm[i + len - 1]); len++) {
                char digits[16];
                memcpy(digits, nm + i, len);
                digits[len] = 0;
                long k = strtol(digits, NULL, 10);
                char name[512];
                if (k < o->first || k > last || snprintf(name, sizeof name, base, (int)k) >= (int)sizeof name ||
                    strcmp(name, nm))
                    continue;
                snprintf(path, sizeof path, "%.*s%s", dir, o->output, nm);
                hit = replaces_input(o, path, cmd);
            }
    }
    closedir(d);
    return hit;
}

/* --max-memory as the process's total: the kernel refuses private memory
 * (heap, anonymous mappings) past it, so that every allocation - ours, a
 * decoder's scratch, assimp's - fails cleanly where the sum of them would
 * pass the budget, while the library still refuses a single one over it
 * with its own message. Only the soft limit: ffmpeg is started under the
 * hard one (cli_spawn_unlimited). The slack is what a run holds besides
 * its work: the program's data and malloc's arenas (MEMORY_SLACK_MB, the
 * least that a 64x48 render needs with margin) and 8 MB of address space
 * for each thread's stack. Peak RSS stays under the budget plus that. */
enum { MEMORY_SLACK_MB = 48, STACK_MB = 8 };

static void limit_total_memory(const cli_options *o)
{
#ifdef __SANITIZE_ADDRESS__
    (void)o;   /* the sanitizer's shadow memory is private data too: no total */
    return;
#endif
    long cpus = sysconf(_SC_NPROCESSORS_ONLN);
    long threads = (o->threads ? o->threads : cpus > 0 ? cpus : 1) + 2;   /* workers, main, the bake's half */
    struct rlimit lim;
    if (getrlimit(RLIMIT_DATA, &lim) != 0) return;
    rlim_t want = ((rlim_t)o->max_memory_mb + MEMORY_SLACK_MB + (rlim_t)(STACK_MB * threads)) << 20;
    if (lim.rlim_max != RLIM_INFINITY && want > lim.rlim_max) want = lim.rlim_max;
    lim.rlim_cur = want;
    (void)setrlimit(RLIMIT_DATA, &lim);
}

int cli_prepare(cli_options *o, const char *cmd)
{
    int rc;
    if (o->max_memory_mb) limit_total_memory(o);
    if (o->pulse_audio && (rc = cli_anim_load_audio(&o->anim, o->pulse_audio, cmd, &o->audio_fd))) return rc;
    if ((rc = load_height(o, cmd)) ||
        (rc = load(o->logo_path, &o->logo, &o->scene.logo, cmd)) ||
        (rc = load(o->env_path, &o->env, &o->scene.env, cmd)) ||
        (rc = load(o->background_path, &o->background, &o->scene.background_image, cmd)))
        return rc;
    char err[512];
    if (o->mesh_path) {
        if (dsp_mesh_load(o->mesh_path, &o->mesh, err, sizeof err) != DSP_OK) {
            fprintf(stderr, "displace %s: %s\n", cmd, err);
            return EXIT_FAIL;
        }
        if (!o->mesh.uv) {
            fprintf(stderr, "displace %s: %s: the mesh has no texture coordinates (uv) to displace by\n", cmd,
                    o->mesh_path);
            return EXIT_FAIL;
        }
        o->scene.mesh = &o->mesh;
    }
    if (output_is_input(o, cmd)) return EXIT_USAGE;
    if (o->mode == CLI_BAKE && (rc = crs_units(o, cmd))) return rc;
    if (o->bake.window) {   /* a window normalised by the whole map's range, as the whole map would be */
        float whole[2] = {o->dem.lo, o->dem.hi}, *rg = o->has_height_range ? o->height_range : whole;
        float k = rg[1] > rg[0] ? 1.0f / (rg[1] - rg[0]) : 0.0f;
        o->bake.map_range[0] = (o->dem.lo - rg[0]) * k;
        o->bake.map_range[1] = (o->dem.hi - rg[0]) * k;
        dsp_image_normalize(&o->height, rg);
    } else if (o->scene.height_map) {
        dsp_image_normalize(&o->height, o->has_height_range ? o->height_range : NULL);
    }
    if (o->scene.height_map && !o->mesh_path && !o->scene.grid_x && (o->height.width < 2 || o->height.height < 2)) {
        fprintf(stderr, "displace %s: %s: a %dx%d height map makes a grid under 2x2 (give --grid NXxNY)\n", cmd,
                o->height_path, o->height.width, o->height.height);
        return EXIT_USAGE;
    }
    if (o->mode == CLI_BAKE) return 0;   /* bake checks its own, larger, limits */
    if (dsp_scene_check(&o->scene, err, sizeof err) != DSP_OK) {
        fprintf(stderr, "displace %s: %s\n", cmd, err);
        return EXIT_USAGE;
    }
    return 0;
}

void cli_options_free(cli_options *o)
{
    free_owned(o);
    free((void *)o->anim.envelope);   /* the envelope cli_anim_load_audio() made */
    if (o->audio_fd >= 0) close(o->audio_fd);
    o->audio_fd = -1;
    dsp_mesh_free(&o->mesh);
    dsp_image_free(&o->height);
    dsp_image_free(&o->logo);
    dsp_image_free(&o->env);
    dsp_image_free(&o->background);
    dsp_georef_free(&o->geo);
}

void *cli_frame_alloc(size_t bytes)
{
    return bytes > SIZE_MAX - 63 ? NULL : aligned_alloc(64, (bytes + 63) & ~(size_t)63);
}

dsp_renderer *cli_renderer(const cli_options *o, int threads, const char *cmd)
{
    dsp_renderer *r = NULL;
    char err[256];
    dsp_result e = dsp_renderer_create(&(dsp_renderer_desc){.threads = threads, .backend = o->backend}, &r, err,
                                       sizeof err);
    if (e == DSP_OK) return r;
    if (o->backend == DSP_BACKEND_GL && !dsp_backend_built(DSP_BACKEND_GL))
        fprintf(stderr, "displace %s: --backend gl: this build has no OpenGL backend (libepoxy was not found "
                        "when it was built: install libepoxy-dev and rebuild); use --backend cpu\n", cmd);
    else if (o->backend == DSP_BACKEND_GL)
        fprintf(stderr, "displace %s: --backend gl: %s; install Mesa (libegl-mesa0 libgl1-mesa-dri) or use "
                        "--backend cpu\n", cmd, err);
    else
        fprintf(stderr, "displace %s: cannot create the renderer: %s\n", cmd, err);
    return NULL;
}
