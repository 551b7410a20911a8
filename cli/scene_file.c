/* scene_file.c - scene files (--scene FILE.json): a JSON object whose keys
 * are the flags' names without "--" and whose values are what the flag
 * takes (a number, a string, an array of numbers for A,B,C, true for a flag
 * without value), read through cJSON into the tokens of the command line,
 * so one parser checks both; and the viewer's save of its state as such a
 * file. A key that another command takes is skipped (one file serves
 * render, animate, view, bake and bench); an unknown one is an error. */
#define _DEFAULT_SOURCE
#include <cjson/cJSON.h>
#include <errno.h>
#include <fcntl.h>
#include <limits.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <unistd.h>

#include "anim.h"
#include "options.h"

enum { MAX_SCENE_BYTES = 1 << 20 };

/* The keys that name files, resolved against the scene file's folder. */
static int names_file(const char *key, const char *value)
{
    static const char *const keys[] = {"height", "logo", "env", "mesh", "pulse-audio"};
    for (size_t k = 0; k < sizeof keys / sizeof *keys; k++)
        if (!strcmp(key, keys[k])) return 1;
    return !strcmp(key, "background") && strcmp(value, "env") && !strchr(value, ',');
}

/* The whole file, a regular one (opened non-blocking: a FIFO is refused,
 * not waited on), NUL-terminated; NULL after an error line. */
static char *read_text(const char *path, const char *cmd)
{
    int fd = open(path, O_RDONLY | O_NONBLOCK | O_CLOEXEC);
    struct stat st;
    const char *why = NULL;
    if (fd < 0) why = strerror(errno);
    else if (fstat(fd, &st) != 0 || !S_ISREG(st.st_mode)) why = "not a regular file";
    else if (st.st_size > MAX_SCENE_BYTES) why = "over 1 MB: not a scene file";
    char *text = why ? NULL : malloc((size_t)st.st_size + 1);
    if (!why && !text) why = "out of memory";
    if (text && read(fd, text, (size_t)st.st_size) != (ssize_t)st.st_size) why = "cannot read it";
    if (fd >= 0) close(fd);
    if (why) {
        fprintf(stderr, "displace %s: %s: %s\n", cmd, path, why);
        free(text);
        return NULL;
    }
    text[st.st_size] = 0;
    dsp_guard_add(path);   /* an input: no output may replace it */
    return text;
}

static char *joined_path(const char *file, const char *value)
{
    const char *slash = strrchr(file, '/');
    size_t dir = value[0] == '/' || !slash ? 0 : (size_t)(slash - file) + 1;
    char *out = malloc(dir + strlen(value) + 1);
    if (out) {
        memcpy(out, file, dir);
        strcpy(out + dir, value);
    }
    return out;
}

/* One key's value as the text its flag takes; NULL (and *why) if unfit. */
static char *value_text(const cJSON *v, const char **why)
{
    char buf[256];
    if (cJSON_IsNumber(v)) {
        snprintf(buf, sizeof buf, "%.9g", v->valuedouble);
    } else if (cJSON_IsString(v)) {
        return strdup(v->valuestring);
    } else if (cJSON_IsArray(v)) {
        size_t n = 0;
        const cJSON *e;
        buf[0] = 0;
        cJSON_ArrayForEach(e, v) {
            if (!cJSON_IsNumber(e) || n > 200) { *why = "expected an array of numbers"; return NULL; }
            n += (size_t)snprintf(buf + n, sizeof buf - n, "%s%.9g", n ? "," : "", e->valuedouble);
        }
    } else {
        *why = "expected a number, a string or an array of numbers";
        return NULL;
    }
    return strdup(buf);
}

int cli_scene_tokens(const char *path, cli_mode mode, const char *cmd, char ***tokens, int *count)
{
    *tokens = NULL;
    *count = 0;
    char *text = read_text(path, cmd);
    if (!text) return EXIT_FAIL;
    cJSON *root = cJSON_Parse(text);
    if (!root) {
        const char *at = cJSON_GetErrorPtr();
        fprintf(stderr, "displace %s: %s: not valid JSON (at byte %ld)\n", cmd, path, at ? (long)(at - text) : 0L);
        free(text);
        return EXIT_USAGE;
    }
    free(text);
    if (!cJSON_IsObject(root)) {
        fprintf(stderr, "displace %s: %s: not a JSON object (a scene file is {\"strength\": 0.1, ...})\n", cmd, path);
        cJSON_Delete(root);
        return EXIT_USAGE;
    }
    int n = cJSON_GetArraySize(root), k = 0, rc = 0;
    char **tok = calloc((size_t)(2 * n + 1), sizeof *tok);
    const cJSON *item;
    cJSON_ArrayForEach(item, root) {
        if (!tok) { rc = EXIT_FAIL; break; }
        const char *key = item->string, *why = NULL;
        char flag[96];
        snprintf(flag, sizeof flag, "--%s", key);
        const cli_flag *f = strlen(key) < 64 ? cli_find_flag(flag, mode) : NULL;
        if (!f || !strcmp(key, "scene") || !strcmp(key, "output")) {
            fprintf(stderr, "displace %s: %s: unknown key \"%s\"%s\n", cmd, path, key,
                    f ? " (not a scene option)" : " (keys are the flags' names without --)");
            rc = EXIT_USAGE;
            break;
        }
        if (!(f->modes & (1u << mode))) continue;   /* another command's */
        if (!f->takes_value) {
            if (!cJSON_IsBool(item)) why = "expected true or false";
            else if (cJSON_IsTrue(item)) tok[k++] = strdup(flag);
        } else {
            char *v = value_text(item, &why);
            if (v && names_file(key, v)) {
                char *p = joined_path(path, v);
                free(v);
                v = p;
            }
            if (v) {
                tok[k++] = strdup(flag);
                tok[k++] = v;
            }
        }
        if (why) {
            fprintf(stderr, "displace %s: %s: %s: %s\n", cmd, path, key, why);
            rc = EXIT_USAGE;
            break;
        }
    }
    cJSON_Delete(root);
    for (int i = 0; !rc && i < k; i++)
        if (!tok[i]) rc = EXIT_FAIL;
    if (rc) {
        if (rc == EXIT_FAIL) fprintf(stderr, "displace %s: %s: out of memory\n", cmd, path);
        for (int i = 0; tok && i < k; i++) free(tok[i]);
        free(tok);
        return rc;
    }
    *tokens = tok;
    *count = k;
    return 0;
}

/* ---- saving ---- */

typedef struct saver {
    cJSON *json;
    FILE *cmdline;   /* or NULL */
} saver;

static int is_zero3(const float *v) { return v[0] == 0 && v[1] == 0 && v[2] == 0; }

static void put_num(saver *s, const char *key, double v)
{
    cJSON_AddNumberToObject(s->json, key, (double)(float)v);
    if (s->cmdline) fprintf(s->cmdline, " --%s %.9g", key, v);
}

static void put_nums(saver *s, const char *key, const float *v, int n)
{
    cJSON *a = cJSON_AddArrayToObject(s->json, key);
    for (int i = 0; i < n; i++) cJSON_AddItemToArray(a, cJSON_CreateNumber((double)v[i]));
    if (s->cmdline) {
        fprintf(s->cmdline, " --%s ", key);
        for (int i = 0; i < n; i++) fprintf(s->cmdline, "%s%.9g", i ? "," : "", v[i]);
    }
}

static void put_str(saver *s, const char *key, const char *v)
{
    cJSON_AddStringToObject(s->json, key, v);
    if (s->cmdline) {
        fprintf(s->cmdline, " --%s '", key);
        for (const char *p = v; *p; p++) fputs(*p == '\'' ? "'\\''" : (char[2]){*p, 0}, s->cmdline);
        fputc('\'', s->cmdline);
    }
}

static void put_true(saver *s, const char *key)
{
    cJSON_AddTrueToObject(s->json, key);
    if (s->cmdline) fprintf(s->cmdline, " --%s", key);
}

static void put_path(saver *s, const char *key, const char *path)
{
    char abs[PATH_MAX];
    if (path) put_str(s, key, realpath(path, abs) ? abs : path);
}

int cli_scene_save(const char *path, const cli_options *o, const dsp_scene *b, double t, FILE *cmdline)
{
    char *line = NULL;
    size_t line_len = 0;
    saver s = {cJSON_CreateObject(), cmdline ? open_memstream(&line, &line_len) : NULL};
    if (!s.json || (cmdline && !s.cmdline)) {
        cJSON_Delete(s.json);
        fprintf(stderr, "displace view: %s: out of memory\n", path);
        return 1;
    }
    if (s.cmdline) fputs("displace render", s.cmdline);
    put_path(&s, "height", o->height_path);
    put_path(&s, "logo", o->logo_path);
    put_path(&s, "env", o->env_path);
    put_path(&s, "mesh", o->mesh_path);
    if (o->mesh_path && b->subdiv) put_num(&s, "subdiv", b->subdiv);
    if (o->has_height_range) put_nums(&s, "height-range", o->height_range, 2);
    if (b->background == DSP_BACKGROUND_ENV) put_str(&s, "background", "env");
    else if (b->background == DSP_BACKGROUND_IMAGE) put_path(&s, "background", o->background_path);
    else if (b->background == DSP_BACKGROUND_COLOR) put_nums(&s, "background", &b->background_color.x, 3);
    char dims[64];
    int w, h;
    dsp_scene_size(b, &w, &h);
    snprintf(dims, sizeof dims, "%dx%d", w, h);
    put_str(&s, "size", dims);
    if (b->grid_x) {
        snprintf(dims, sizeof dims, "%dx%d", b->grid_x, b->grid_y);
        put_str(&s, "grid", dims);
    }
    if (b->samples > 1) put_num(&s, "samples", b->samples);
    const unsigned zero = b->zero_is_value;
    if (b->strength != 0 || (zero & DSP_ZERO_STRENGTH)) put_num(&s, "strength", b->strength);
    if (b->midlevel != 0) put_num(&s, "midlevel", b->midlevel);
    if (!is_zero3(&b->material.x) || (zero & DSP_ZERO_MATERIAL)) put_nums(&s, "material", &b->material.x, 3);
    dsp_scene d;
    dsp_scene_resolve(b, &d);
    const float fresnel[3] = {d.fresnel_bias, d.fresnel_scale, d.fresnel_power};
    put_nums(&s, "fresnel", fresnel, 3);
    if (b->alpha_cutoff != 0) put_num(&s, "cutoff", b->alpha_cutoff);
    if (!is_zero3(&b->eye.x) || (zero & DSP_ZERO_EYE)) put_nums(&s, "eye", &b->eye.x, 3);
    if (!is_zero3(&b->target.x)) put_nums(&s, "target", &b->target.x, 3);
    if (!is_zero3(&b->up.x)) put_nums(&s, "up", &b->up.x, 3);
    if (b->fov_deg != 0) put_num(&s, "fov", b->fov_deg);
    if (b->near_plane != 0) put_num(&s, "near", b->near_plane);
    if (b->far_plane != 0) put_num(&s, "far", b->far_plane);
    const cli_anim *a = &o->anim;
    char range[160];
    if (a->rotate_range) {
        snprintf(range, sizeof range, "%.9g,%.9g,%.9g:%.9g,%.9g,%.9g", b->rotate_deg.x, b->rotate_deg.y,
                 b->rotate_deg.z, a->rotate_end.x, a->rotate_end.y, a->rotate_end.z);
        put_str(&s, "rotate", range);
    } else if (b->rotate_deg.x != 0 || b->rotate_deg.y != 0 || b->rotate_deg.z != 0) {
        put_nums(&s, "rotate", &b->rotate_deg.x, 3);
    }
    if (a->yaw_range) {
        snprintf(range, sizeof range, "%.9g:%.9g", b->env_yaw, a->yaw_end);
        put_str(&s, "env-yaw", range);
    } else if (b->env_yaw != 0) {
        put_num(&s, "env-yaw", b->env_yaw);
    }
    if (a->start != 0) put_num(&s, "start", a->start);
    if (a->duration > 0) put_num(&s, "duration", a->duration);
    if (a->fps != 30) put_num(&s, "fps", a->fps);
    if (a->pulse_bpm > 0) put_num(&s, "pulse", a->pulse_bpm);
    put_path(&s, "pulse-audio", o->pulse_audio);
    if (a->fade) put_true(&s, "fade");
    put_num(&s, "time", t);
    if (o->backend == DSP_BACKEND_GL) put_str(&s, "backend", "gl");

    char *text = cJSON_Print(s.json);
    cJSON_Delete(s.json);
    size_t len = strlen(path);
    char *tmp = text ? malloc(len + 16) : NULL;
    int fd = -1, ok = 0;
    if (tmp) {
        snprintf(tmp, len + 16, "%s.tmp.XXXXXX", path);
        fd = mkstemp(tmp);
    }
    if (fd >= 0) {
        size_t n = strlen(text);
        ok = write(fd, text, n) == (ssize_t)n && write(fd, "\n", 1) == 1 && fchmod(fd, 0644) == 0;
        ok = close(fd) == 0 && ok && rename(tmp, path) == 0;
        if (!ok) unlink(tmp);
    }
    if (!ok) fprintf(stderr, "displace view: %s: cannot write: %s\n", path, strerror(errno));
    if (s.cmdline) {
        fputs(" -o frame.png\n", s.cmdline);
        fclose(s.cmdline);
        if (ok) fputs(line, cmdline);
        free(line);
    }
    free(tmp);
    cJSON_free(text);
    return ok ? 0 : 1;
}
