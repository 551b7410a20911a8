/* anim.c - see anim.h. */
#include <errno.h>
#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>
#include <math.h>
#include <sndfile.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "anim.h"
#include "core/dynlib.h"

#define SNDFILE_FUNCS(X) X(sf_open_fd) X(sf_strerror) X(sf_close) X(sf_readf_float)
DSP__DYNLIB(sndfile, DSP_SONAME_SNDFILE, SNDFILE_FUNCS)

float cli_anim_time(const cli_anim *a, long k) { return (float)(a->start + (double)k / a->fps); }

long cli_anim_frames(const cli_anim *a)
{
    long n = lround(a->duration * a->fps);
    return n < 1 ? 1 : n;
}

static float clamp01(float x) { return x < 0.0f ? 0.0f : (x > 1.0f ? 1.0f : x); }
static float lerp(float a, float b, float u) { return a + (b - a) * u; }

void cli_anim_scene(const cli_anim *a, const dsp_scene *base, float t, dsp_scene *out)
{
    *out = *base;
    out->time = t;
    float rel = (float)(t - a->start);
    float u = a->duration > 0 ? clamp01(rel / (float)a->duration) : 0.0f;
    if (a->rotate_range) {
        out->rotate_deg.x = lerp(base->rotate_deg.x, a->rotate_end.x, u);
        out->rotate_deg.y = lerp(base->rotate_deg.y, a->rotate_end.y, u);
        out->rotate_deg.z = lerp(base->rotate_deg.z, a->rotate_end.z, u);
    }
    if (a->yaw_range) out->env_yaw = lerp(base->env_yaw, a->yaw_end, u);
    dsp_scene defaults;
    dsp_scene_resolve(base, &defaults);
    float s = defaults.strength, pulse = -1.0f;
    if (a->pulse_bpm > 0) {
        /* A kick on every beat of absolute time, decaying over the beat. */
        double beats = (double)t * a->pulse_bpm / 60.0;
        pulse = expf(-5.0f * (float)(beats - floor(beats)));
    } else if (a->envelope) {
        long k = lround((double)rel * a->fps);
        pulse = k >= 0 && k < a->envelope_frames ? a->envelope[k] : 0.0f;
    }
    if (pulse >= 0.0f) {
        out->has_strength = true;
        out->strength = s * (1.0f + pulse);
    }
}

/* The fade at time t: x -> (x in + (1 - in)) out, from white over the
 * first second, to black over the last; 0 when there is none. */
static int fade_at(const cli_anim *a, float t, float *in, float *out)
{
    if (!a->fade) return 0;
    float rel = (float)(t - a->start);
    *in = clamp01(rel);
    *out = clamp01((float)a->duration - rel);
    return *in < 1.0f || *out < 1.0f;
}

void cli_anim_fade(const cli_anim *a, float t, uint8_t *rgba, size_t pixels)
{
    float in, out;
    if (!fade_at(a, t, &in, &out)) return;
    for (size_t i = 0; i < pixels; i++)
        for (int c = 0; c < 3; c++) {
            float v = (float)rgba[i * 4 + c] * in + 255.0f * (1.0f - in);
            rgba[i * 4 + c] = (uint8_t)(int)(v * out + 0.5f);
        }
}

void cli_anim_fade_float(const cli_anim *a, float t, float *rgba, size_t pixels)
{
    float in, out;
    if (!fade_at(a, t, &in, &out)) return;
    for (size_t i = 0; i < pixels; i++)
        for (int c = 0; c < 3; c++) rgba[i * 4 + c] = (rgba[i * 4 + c] * in + (1.0f - in)) * out;
}

int cli_bass_envelope(const float *mono, long samples, double rate, double fps, float **out)
{
    long frames = (long)ceil((double)samples / rate * fps);
    if (frames < 1) frames = 1;
    if (frames > 10000000) { errno = EFBIG; return 0; }
    float *env = calloc((size_t)frames, sizeof *env);
    if (!env) return 0;
    /* Two one-pole low-passes at 150 Hz: the kick and the bass line. */
    double k = 1.0 - exp(-2.0 * 3.14159265358979 * 150.0 / rate), y1 = 0, y2 = 0, peak = 0;
    long s = 0;
    for (long f = 0; f < frames; f++) {
        long end = (long)llround((double)(f + 1) / fps * rate);
        if (end > samples) end = samples;
        double sum = 0;
        long n = 0;
        for (; s < end; s++, n++) {
            y1 += k * (mono[s] - y1);
            y2 += k * (y1 - y2);
            sum += y2 * y2;
        }
        env[f] = n ? (float)sqrt(sum / (double)n) : 0.0f;
        if (env[f] > peak) peak = env[f];
    }
    float h = 0.0f;
    for (long f = 0; f < frames; f++) {
        float x = peak > 0 ? (float)(env[f] / peak) : 0.0f;
        h = 0.8f * h + 0.2f * x;
        env[f] = h;
    }
    *out = env;
    return (int)frames;
}

/* Opens the audio: a regular file only (opened non-blocking and checked on
 * the descriptor: a FIFO is refused at once, not waited on). */
static SNDFILE *open_audio(const char *path, const char *cmd, SF_INFO *info)
{
    memset(info, 0, sizeof *info);
    int fd = open(path, O_RDONLY | O_NONBLOCK | O_CLOEXEC);
    struct stat st;
    if (fd < 0 || fstat(fd, &st) != 0 || !S_ISREG(st.st_mode)) {
        const char *what = fd < 0                    ? strerror(errno)
                           : S_ISFIFO(st.st_mode) ? "cannot read a FIFO: only regular files are read"
                           : S_ISDIR(st.st_mode)  ? "cannot read a directory: only regular files are read"
                                                  : "not a regular file";
        fprintf(stderr, "displace %s: %s: %s\n", cmd, path, what);
        if (fd >= 0) close(fd);
        return NULL;
    }
    fcntl(fd, F_SETFL, fcntl(fd, F_GETFL) & ~O_NONBLOCK);
    char err[256];
    if (!dsp__dynlib_open(&sndfile_lib, path, "reading audio", err, sizeof err)) {
        fprintf(stderr, "displace %s: %s\n", cmd, err);
        close(fd);
        return NULL;
    }
    SNDFILE *f = sndfile.sf_open_fd(fd, SFM_READ, info, 1);
    if (!f) fprintf(stderr, "displace %s: %s: cannot read as audio: %s\n", cmd, path, sndfile.sf_strerror(NULL));
    return f;
}

int cli_anim_audio_seconds(const char *path, const char *cmd, double *seconds)
{
    SF_INFO info;
    SNDFILE *f = open_audio(path, cmd, &info);
    if (!f) return EXIT_FAIL;
    sndfile.sf_close(f);
    if (info.samplerate < 1 || info.frames < 1) {
        fprintf(stderr, "displace %s: %s: empty audio\n", cmd, path);
        return EXIT_FAIL;
    }
    *seconds = (double)info.frames / (double)info.samplerate;
    return 0;
}

int cli_anim_load_audio(cli_anim *a, const char *cmd)
{
    SF_INFO info;
    SNDFILE *f = open_audio(a->pulse_audio, cmd, &info);
    if (!f) return EXIT_FAIL;
    if (info.channels < 1 || info.samplerate < 1 || info.frames < 1 ||
        info.frames > (sf_count_t)48000 * 3600 * 4 || info.channels > 64) {
        fprintf(stderr, "displace %s: %s: empty or implausible audio (%lld frames, %d channels)\n", cmd,
                a->pulse_audio, (long long)info.frames, info.channels);
        sndfile.sf_close(f);
        return EXIT_FAIL;
    }
    float *buf = malloc(sizeof(float) * (size_t)info.channels * 4096);
    float *mono = malloc(sizeof(float) * (size_t)info.frames);
    long n = 0;
    if (buf && mono) {
        sf_count_t got;
        while (n < info.frames && (got = sndfile.sf_readf_float(f, buf, 4096)) > 0) {
            for (sf_count_t i = 0; i < got && n < info.frames; i++, n++) {
                float m = 0;
                for (int c = 0; c < info.channels; c++) m += buf[i * info.channels + c];
                mono[n] = m / (float)info.channels;
            }
        }
    }
    sndfile.sf_close(f);
    free(buf);
    int frames = mono && n > 0 ? cli_bass_envelope(mono, n, info.samplerate, a->fps, &a->envelope) : 0;
    free(mono);
    if (!frames) {
        fprintf(stderr, "displace %s: %s: cannot decode the audio\n", cmd, a->pulse_audio);
        return EXIT_FAIL;
    }
    a->envelope_frames = frames;
    return 0;
}
