/* animate.c - `displace animate`: frames k = 0 .. round(duration fps) - 1 at
 * t = start + k / fps, each exactly `render --time t`, written as a PNG
 * sequence (a pattern with %d, numbered by absolute frame index) or piped as
 * raw RGBA to the ffmpeg program for .mp4 (H.264), .webm (VP9) and .gif.
 *
 * Interruption (SIGINT, SIGTERM) stops after the frame in progress: written
 * PNG frames stay, a video is finalised shorter. A video is encoded to a
 * temporary file renamed over the output only when ffmpeg succeeds; on any
 * failure it is removed. ffmpeg runs in its own process group, so a Ctrl-C
 * at the terminal reaches only us and cannot leave it half-written. */
#include <errno.h>
#include <fcntl.h>
#include <limits.h>
#include <signal.h>
#include <spawn.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <strings.h>
#include <sys/resource.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <time.h>
#include <unistd.h>

#include "anim.h"
#include "commands.h"

extern char **environ;

static volatile sig_atomic_t stop_signal;
static void on_signal(int sig) { stop_signal = sig; }

typedef enum out_kind { OUT_PNG, OUT_MP4, OUT_WEBM, OUT_GIF } out_kind;

/* A frame pattern has exactly one %d conversion: flags 0 and -, a width of
 * at most two digits (a frame number has at most 8), nothing else. */
static int valid_pattern(const char *p)
{
    int conversions = 0;
    for (const char *c = p; *c; c++) {
        if (*c != '%') continue;
        if (c[1] == '%') { c++; continue; }
        c++;
        while (*c == '0' || *c == '-') c++;
        const char *digits = c;
        while (*c >= '0' && *c <= '9') c++;
        if (*c != 'd' || c - digits > 2) return 0;
        conversions++;
    }
    return conversions == 1;
}

static int output_kind(const char *out, out_kind *kind)
{
    const char *dot = strrchr(out, '.');
    if (strchr(out, '%')) {
        *kind = OUT_PNG;
        return valid_pattern(out) && dot && !strcasecmp(dot, ".png");
    }
    if (!dot) return 0;
    if (!strcasecmp(dot, ".mp4")) *kind = OUT_MP4;
    else if (!strcasecmp(dot, ".webm")) *kind = OUT_WEBM;
    else if (!strcasecmp(dot, ".gif")) *kind = OUT_GIF;
    else return 0;
    return 1;
}

/* Creates the folders above a frame pattern's files, like mkdir -p. */
static int make_parents(const char *path)
{
    char buf[4096];
    if (strlen(path) >= sizeof buf) return -1;
    strcpy(buf, path);
    for (char *p = buf + 1; *p; p++) {
        if (*p != '/') continue;
        *p = 0;
        if (mkdir(buf, 0777) != 0 && errno != EEXIST) return -1;
        *p = '/';
    }
    return 0;
}

typedef struct encoder {
    pid_t pid;
    FILE *pipe;
    char tmp[4096];
    int log;                 /* ffmpeg's stderr: an unlinked file, summed up in one line on failure */
} encoder;

/* The cause in ffmpeg's last line of its log, as " (CAUSE)": the text after
 * its last ": " ("No space left on device"), or the line itself; "" when
 * it said nothing. */
static void ffmpeg_reason(const encoder *e, char *out, size_t n)
{
    char buf[4096];
    out[0] = 0;
    if (e->log < 0) return;
    off_t end = lseek(e->log, 0, SEEK_END), at = end > (off_t)sizeof buf - 1 ? end - (off_t)sizeof buf + 1 : 0;
    ssize_t got = end > 0 ? pread(e->log, buf, (size_t)(end - at), at) : 0;
    if (got <= 0) return;
    buf[got] = 0;
    char *line = NULL;
    for (char *p = strtok(buf, "\n"); p; p = strtok(NULL, "\n"))   /* the last line that is not a repeat */
        if (!strstr(p, "Last message repeated") && strspn(p, " \t") < strlen(p)) line = p;
    if (!line) return;
    char *cause = strrchr(line, ':');
    cause = cause && cause[1] ? cause + 1 : line;
    while (*cause == ' ') cause++;
    snprintf(out, n, " (%.200s)", cause);
}

/* The temporary file ffmpeg writes, beside the output: NAME.tmp.XXXXXX, or
 * a short name where NAME is too long to take a suffix. */
static int make_temp(const char *out, char tmp[4096])
{
    const char *slash = strrchr(out, '/'), *base = slash ? slash + 1 : out;
    int dir = (int)(base - out);
    int len = strlen(base) + 11 <= NAME_MAX ? snprintf(tmp, 4096, "%.*s%s.tmp.XXXXXX", dir, out, base)
                                            : snprintf(tmp, 4096, "%.*s.displace.tmp.XXXXXX", dir, out);
    if (len >= 4096) { errno = ENAMETOOLONG; return -1; }
    return mkstemp(tmp);
}

/* The name ffmpeg is given for a file of ours: "file:" and the absolute
 * path, so no name can be read as a protocol (tcp://, pipe:1, concat:),
 * an option (-y.gif) or an image sequence. */
static int file_url(const char *path, char *url, size_t n)
{
    char cwd[4096];
    if (path[0] == '/') return snprintf(url, n, "file:%s", path) < (int)n ? 0 : -1;
    if (!getcwd(cwd, sizeof cwd)) return -1;
    return snprintf(url, n, "file:%s/%s", cwd, path) < (int)n ? 0 : -1;
}

/* audio_fd: muxed into mp4 / webm from offset seconds on, cut to the
 * video: the descriptor the envelope was read from, as ffmpeg's fd 3 */
static int start_ffmpeg(encoder *e, out_kind kind, const char *out, int w, int h, double fps, int audio_fd,
                        double offset)
{
    char size[32], rate[32], seek[32], url[8192];
    snprintf(seek, sizeof seek, "%.6f", offset);
    snprintf(size, sizeof size, "%dx%d", w, h);
    snprintf(rate, sizeof rate, "%g", fps);
    /* made here, exclusively and at a name nobody can guess (a link planted
     * at a predictable one would have ffmpeg's -y overwrite its target);
     * ffmpeg then writes into this file of ours */
    int tfd = make_temp(out, e->tmp);
    if (tfd < 0) { e->tmp[0] = 0; return -1; }
    struct stat st;                      /* the mode of the output it replaces, or fopen's */
    mode_t mask = umask(0);
    umask(mask);
    fchmod(tfd, stat(out, &st) == 0 ? st.st_mode & 07777 : 0666 & ~mask);
    close(tfd);
    if (file_url(e->tmp, url, sizeof url) != 0) { unlink(e->tmp); errno = ENAMETOOLONG; return -1; }
    const char *argv[56];
    int n = 0;
    /* only our pipe and our files: ffmpeg opens no other protocol */
    const char *head[] = {"ffmpeg", "-hide_banner", "-nostdin", "-loglevel", "error", "-y",
                          "-protocol_whitelist", "pipe", "-f", "rawvideo", "-pix_fmt", "rgba", "-s", size,
                          "-framerate", rate, "-i", "pipe:0"};
    for (size_t i = 0; i < sizeof head / sizeof *head; i++) argv[n++] = head[i];
    if (audio_fd >= 0 && kind != OUT_GIF) {
        /* /dev/fd/3 opens the very file behind our descriptor (seekable, for -ss) */
        const char *a[] = {"-protocol_whitelist", "file", "-ss", seek, "-i", "file:/dev/fd/3", "-map", "0:v",
                           "-map", "1:a", "-shortest", "-c:a", kind == OUT_MP4 ? "aac" : "libopus", "-b:a", "160k"};
        for (size_t i = 0; i < sizeof a / sizeof *a; i++) argv[n++] = a[i];
    }
    if (kind == OUT_MP4) {
        const char *a[] = {"-c:v", "libx264", "-preset", "veryfast", "-crf", "18", "-pix_fmt",
                           "yuv420p", "-movflags", "+faststart", "-f", "mp4"};
        for (size_t i = 0; i < sizeof a / sizeof *a; i++) argv[n++] = a[i];
    } else if (kind == OUT_WEBM) {
        const char *a[] = {"-c:v", "libvpx-vp9", "-b:v", "0", "-crf", "32", "-deadline", "realtime",
                           "-cpu-used", "8", "-row-mt", "1", "-pix_fmt", "yuv420p", "-f", "webm"};
        for (size_t i = 0; i < sizeof a / sizeof *a; i++) argv[n++] = a[i];
    } else {
        const char *a[] = {"-vf", "split[a][b];[a]palettegen[p];[b][p]paletteuse", "-loop", "0", "-f", "gif"};
        for (size_t i = 0; i < sizeof a / sizeof *a; i++) argv[n++] = a[i];
    }
    argv[n++] = "-protocol_whitelist";
    argv[n++] = "file";
    argv[n++] = url;
    argv[n] = NULL;

    int fds[2];
    char logname[] = "/tmp/displace-ffmpeg-XXXXXX";
    e->log = mkstemp(logname);
    if (e->log >= 0) unlink(logname);
    if (pipe(fds) != 0) { unlink(e->tmp); return -1; }
    posix_spawn_file_actions_t fa;
    posix_spawnattr_t attr;
    posix_spawn_file_actions_init(&fa);
    posix_spawn_file_actions_adddup2(&fa, fds[0], 0);
    posix_spawn_file_actions_addclose(&fa, fds[1]);
    if (e->log >= 0) posix_spawn_file_actions_adddup2(&fa, e->log, 2);
    /* a copy above 3 (dup2 onto itself would keep close-on-exec) */
    int afd = audio_fd >= 0 && kind != OUT_GIF ? fcntl(audio_fd, F_DUPFD_CLOEXEC, 10) : -1;
    if (afd >= 0) posix_spawn_file_actions_adddup2(&fa, afd, 3);
    posix_spawnattr_init(&attr);
    posix_spawnattr_setpgroup(&attr, 0);          /* own process group: no terminal SIGINT */
    sigset_t none;
    sigemptyset(&none);
    posix_spawnattr_setsigmask(&attr, &none);
    posix_spawnattr_setflags(&attr, POSIX_SPAWN_SETPGROUP | POSIX_SPAWN_SETSIGMASK);
    /* ffmpeg is not held to --max-memory (our own total, a soft limit of
     * RLIMIT_DATA): it starts under the hard limit. */
    struct rlimit lim, open_lim;
    int limited = getrlimit(RLIMIT_DATA, &lim) == 0 && lim.rlim_cur != lim.rlim_max;
    if (limited) { open_lim = (struct rlimit){lim.rlim_max, lim.rlim_max}; setrlimit(RLIMIT_DATA, &open_lim); }
    int err = posix_spawnp(&e->pid, "ffmpeg", &fa, &attr, (char *const *)argv, environ);
    if (limited) setrlimit(RLIMIT_DATA, &lim);
    posix_spawn_file_actions_destroy(&fa);
    posix_spawnattr_destroy(&attr);
    if (afd >= 0) close(afd);
    close(fds[0]);
    if (err) {
        close(fds[1]);
        unlink(e->tmp);
        errno = err;
        return -1;
    }
    e->pipe = fdopen(fds[1], "wb");
    return e->pipe ? 0 : -1;
}

/* Closes the pipe and waits: 0 when ffmpeg finished well. */
static int finish_ffmpeg(encoder *e)
{
    int status = 0;
    if (e->pipe) fclose(e->pipe);
    e->pipe = NULL;
    while (waitpid(e->pid, &status, 0) < 0 && errno == EINTR) {}
    return WIFEXITED(status) && WEXITSTATUS(status) == 0 ? 0 : -1;
}

static void fmt_time(double s, char *buf, size_t n)
{
    long t = (long)(s + 0.5);
    snprintf(buf, n, "%ld:%02ld:%02ld", t / 3600, t / 60 % 60, t % 60);
}

static double now_s(void)
{
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return (double)ts.tv_sec + (double)ts.tv_nsec * 1e-9;
}

static void progress(long done, long total, double elapsed, long frame, int bar)
{
    double fps = elapsed > 0 ? (double)done / elapsed : 0;
    char el[32], eta[32];
    fmt_time(elapsed, el, sizeof el);
    fmt_time(fps > 0 ? (double)(total - done) / fps : 0, eta, sizeof eta);
    if (!bar) {
        fprintf(stderr, "frame %ld (%ld/%ld) %.1f frames/s, %s elapsed, ETA %s\n", frame, done, total, fps, el, eta);
        return;
    }
    enum { WIDTH = 30 };
    char b[WIDTH + 1];
    int fill = total ? (int)(WIDTH * done / total) : WIDTH;
    for (int i = 0; i < WIDTH; i++) b[i] = i < fill ? '#' : '.';
    b[WIDTH] = 0;
    fprintf(stderr, "\r[%s] frame %ld/%ld  %.1f frames/s  %s elapsed  ETA %s ", b, done, total, fps, el, eta);
}

/* What the options ask for, checked before anything is rendered: the
 * output kind, the duration (or the audio's length) and the frames. 0 or
 * an exit status after one line. */
static int check_animation(cli_options *o, out_kind *kind, long *first, long *last)
{
    if (!o->output) {
        fprintf(stderr, "displace animate: -o is required (frames/%%04d.png, .mp4, .webm or .gif)\n");
        return EXIT_USAGE;
    }
    if (!output_kind(o->output, kind)) {
        fprintf(stderr, "displace animate: -o %s: expected a frame pattern with one %%d (width at most 99) "
                        "ending in .png, or a .mp4, .webm or .gif file\n", o->output);
        return EXIT_USAGE;
    }
    if (o->anim.duration == 0 && o->pulse_audio) {   /* the audio's length, from --start on */
        double secs;
        int rc = cli_anim_audio_seconds(o->pulse_audio, "animate", &o->audio_fd, &secs);
        if (rc) return rc;
        o->anim.duration = secs - o->anim.start;
        if (!(o->anim.duration * o->anim.fps >= 1)) {
            fprintf(stderr, "displace animate: %s: %.3f s of audio leaves no frame after --start %g\n",
                    o->pulse_audio, secs, o->anim.start);
            return EXIT_USAGE;
        }
    }
    if (o->anim.duration == 0) {
        fprintf(stderr, "displace animate: --duration is required (or --pulse-audio, whose length it takes)\n");
        return EXIT_USAGE;
    }
    long total = dsp_animation_frames(&o->anim);
    *first = o->first;
    *last = o->last < 0 ? total - 1 : o->last;
    if (*first > *last || *last >= total) {
        fprintf(stderr, "displace animate: --frames %ld-%ld: the animation has frames 0-%ld\n", *first, *last,
                total - 1);
        return EXIT_USAGE;
    }
    int w, h;
    dsp_scene_size(&o->scene, &w, &h);
    if ((*kind == OUT_MP4 || *kind == OUT_WEBM) && (w % 2 || h % 2)) {
        fprintf(stderr, "displace animate: --size %dx%d: H.264 and VP9 (yuv420p) need even sides\n", w, h);
        return EXIT_USAGE;
    }
    return 0;
}

/* SIGINT, SIGTERM and SIGHUP (unless ignored) stop after the current frame;
 * a closed pipe is an error of the write, not a signal. */
static void catch_stop_signals(void)
{
    struct sigaction sa;
    memset(&sa, 0, sizeof sa);
    sa.sa_handler = on_signal;
    sigaction(SIGINT, &sa, NULL);
    sigaction(SIGTERM, &sa, NULL);
    struct sigaction old;
    if (sigaction(SIGHUP, NULL, &old) == 0 && old.sa_handler != SIG_IGN) sigaction(SIGHUP, &sa, NULL);
    signal(SIGPIPE, SIG_IGN);
}

/* Frames first..last to PNG files or into ffmpeg; *done counts those
 * written. 0 or an exit status. */
static int render_frames(const cli_options *o, dsp_renderer *r, out_kind kind, encoder *enc, long first, long last,
                         uint8_t *rgba, int w, int h, long *done)
{
    int bar = !o->quiet && isatty(2), lines = !bar && o->verbose, rc = 0;
    double t0 = now_s();
    char err[512];
    for (long k = first; !rc && k <= last && !stop_signal; k++) {
        dsp_scene scene;
        float t = dsp_animation_time(&o->anim, k);
        dsp_animation_scene(&o->anim, &o->scene, t, &scene);
        if (dsp_render(r, &scene, rgba) != DSP_OK) {
            fprintf(stderr, "%sdisplace animate: frame %ld: %s\n", bar ? "\n" : "", k, dsp_renderer_error(r));
            rc = EXIT_FAIL;
            break;
        }
        dsp_animation_fade(&o->anim, t, rgba, (size_t)w * h);
        if (kind == OUT_PNG) {
            char path[4096];
            if (snprintf(path, sizeof path, o->output, (int)k) >= (int)sizeof path) {
                fprintf(stderr, "%sdisplace animate: frame %ld: %s\n", bar ? "\n" : "", k, strerror(ENAMETOOLONG));
                rc = EXIT_FAIL;
            } else if (dsp_write_png(path, rgba, w, h, err, sizeof err) != DSP_OK) {
                fprintf(stderr, "%sdisplace animate: %s\n", bar ? "\n" : "", err);
                rc = EXIT_FAIL;
            }
        } else if (fwrite(rgba, 4, (size_t)w * h, enc->pipe) != (size_t)w * h) {
            fprintf(stderr, "%sdisplace animate: ffmpeg stopped taking frames\n", bar ? "\n" : "");
            rc = EXIT_FAIL;
        }
        if (!rc) (*done)++;
        if (bar || lines) progress(*done, last - first + 1, now_s() - t0, k, bar);
    }
    if (bar) fputc('\n', stderr);
    return rc;
}

/* Waits for ffmpeg and puts its file in place, or removes it; rc: the
 * frames' status so far. Returns the final one. */
static int finish_video(encoder *enc, const char *output, long done, int rc)
{
    int ok = finish_ffmpeg(enc) == 0 && done > 0 && !rc;
    if (ok && rename(enc->tmp, output) != 0) {
        fprintf(stderr, "displace animate: %s: %s\n", output, strerror(errno));
        ok = 0;
        rc = EXIT_FAIL;
    }
    if (!ok) {
        unlink(enc->tmp);
        if (!rc) {
            char why[256];
            ffmpeg_reason(enc, why, sizeof why);
            fprintf(stderr, "displace animate: %s: ffmpeg failed%s, nothing written\n", output, why);
            rc = EXIT_FAIL;
        }
    }
    return rc;
}

int cmd_animate(int argc, char **argv)
{
    cli_options o;
    int rc = cli_parse(argc, argv, 2, CLI_ANIMATE, "animate", &o);
    if (rc == -1) {
        printf("Usage: displace animate [options] --duration S|--pulse-audio WAV [--fps N] -o OUT\n\n"
               "Renders the effect in motion: frame k is exactly `displace render --time t`\n"
               "with t = start + k / fps and the same options. Videos are H.264 (mp4), VP9 (webm)\n"
               "or GIF, encoded by the ffmpeg program; with --pulse-audio, --duration defaults to\n"
               "the audio's length. Ctrl-C stops after the current frame: PNG frames stay, a video\n"
               "is finalised shorter.\n\n");
        cli_print_options(CLI_ANIMATE);
        return 0;
    }
    if (rc) return rc;
    out_kind kind;
    long first, last;
    if ((rc = check_animation(&o, &kind, &first, &last))) return rc;
    if ((rc = cli_prepare(&o, "animate"))) {
        cli_options_free(&o);
        return rc;
    }
    int w, h;
    dsp_scene_size(&o.scene, &w, &h);
    uint8_t *rgba = cli_frame_alloc((size_t)w * h * 4);
    dsp_renderer *r = cli_renderer(&o, o.threads, "animate");
    if (!rgba || !r) {
        if (!rgba) fprintf(stderr, "displace animate: out of memory\n");
        dsp_renderer_destroy(r);
        free(rgba);
        cli_options_free(&o);
        return EXIT_FAIL;
    }
    encoder enc = {.log = -1};
    if (kind == OUT_PNG && make_parents(o.output) != 0) {
        fprintf(stderr, "displace animate: %s: cannot create its folder: %s\n", o.output, strerror(errno));
        rc = EXIT_FAIL;
    } else if (kind != OUT_PNG && start_ffmpeg(&enc, kind, o.output, w, h, o.anim.fps, o.audio_fd,
                                               o.anim.start + (double)first / o.anim.fps) != 0) {
        fprintf(stderr, "displace animate: cannot run ffmpeg (%s): install it (apt-get install ffmpeg), "
                        "or write PNG frames with -o frames/%%04d.png\n", strerror(errno));
        rc = EXIT_FAIL;
    }
    catch_stop_signals();
    long done = 0;
    if (!rc) rc = render_frames(&o, r, kind, &enc, first, last, rgba, w, h, &done);
    if (kind != OUT_PNG && enc.pid) rc = finish_video(&enc, o.output, done, rc);
    if (enc.log >= 0) close(enc.log);
    if (stop_signal && !rc) {
        fprintf(stderr, "displace animate: interrupted after %ld of %ld frames%s\n", done, last - first + 1,
                kind == OUT_PNG ? "" : done ? " (video finalised)" : " (no video written)");
        rc = 128 + stop_signal;
    }
    dsp_renderer_destroy(r);
    free(rgba);
    cli_options_free(&o);
    return rc;
}
