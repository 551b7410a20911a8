/* animation.c - dsp_animation: what changes with time in an animation of
 * the effect (the beat or envelope pulse of the strength, START:END ranges
 * of the rotation and the environment yaw, the fade), each a function of
 * the frame's time alone, so any frame can be rendered on its own; and the
 * bass envelope of a sound (its samples: reading files is the caller's). */
#include <math.h>
#include <stdlib.h>

#include "core/error.h"

static double fps(const dsp_animation *a) { return a->fps > 0 ? a->fps : 30.0; }

float dsp_animation_time(const dsp_animation *a, long k) { return (float)(a->start + (double)k / fps(a)); }

long dsp_animation_frames(const dsp_animation *a)
{
    long n = lround(a->duration * fps(a));
    return n < 1 ? 1 : n;
}

static float clamp01(float x) { return x < 0.0f ? 0.0f : (x > 1.0f ? 1.0f : x); }
static float lerp(float a, float b, float u) { return a + (b - a) * u; }

void dsp_animation_scene(const dsp_animation *a, const dsp_scene *base, float t, dsp_scene *out)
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
        long k = lround((double)rel * fps(a));
        pulse = k >= 0 && k < a->envelope_frames ? a->envelope[k] : 0.0f;
    }
    if (pulse >= 0.0f) {
        out->zero_is_value |= DSP_ZERO_STRENGTH;
        out->strength = s * (1.0f + pulse);
    }
}

/* The fade at time t: x -> (x in + (1 - in)) out, from white over the
 * first second, to black over the last; 0 when there is none. */
static int fade_at(const dsp_animation *a, float t, float *in, float *out)
{
    if (!a->fade) return 0;
    float rel = (float)(t - a->start);
    *in = clamp01(rel);
    *out = clamp01((float)a->duration - rel);
    return *in < 1.0f || *out < 1.0f;
}

void dsp_animation_fade(const dsp_animation *a, float t, uint8_t *rgba, size_t pixels)
{
    float in, out;
    if (!fade_at(a, t, &in, &out)) return;
    for (size_t i = 0; i < pixels; i++)
        for (int c = 0; c < 3; c++) {
            float v = (float)rgba[i * 4 + c] * in + 255.0f * (1.0f - in);
            rgba[i * 4 + c] = (uint8_t)(int)(v * out + 0.5f);
        }
}

void dsp_animation_fade_float(const dsp_animation *a, float t, float *rgba, size_t pixels)
{
    float in, out;
    if (!fade_at(a, t, &in, &out)) return;
    for (size_t i = 0; i < pixels; i++)
        for (int c = 0; c < 3; c++) rgba[i * 4 + c] = (rgba[i * 4 + c] * in + (1.0f - in)) * out;
}

dsp_result dsp_bass_envelope(const float *mono, long samples, double rate, double fps, float **out, int *nframes,
                             char *err, size_t err_size)
{
    *out = NULL;
    *nframes = 0;
    if (!mono || samples < 1 || !(rate >= 1 && rate <= 1e7) || !(fps >= 1 && fps <= 240))
        return dsp__fail(err, err_size, DSP_ERR_INVALID_ARG, "bass envelope: %ld samples at %g Hz for %g frames/s: "
                         "needs samples, a rate of 1 .. 1e7 Hz and 1 .. 240 frames/s", samples, rate, fps);
    long frames = (long)ceil((double)samples / rate * fps);
    if (frames < 1) frames = 1;
    if (frames > 10000000)
        return dsp__fail(err, err_size, DSP_ERR_TOO_LARGE, "bass envelope: %ld frames, above 10,000,000", frames);
    float *env = calloc((size_t)frames, sizeof *env);
    if (!env) return dsp__fail(err, err_size, DSP_ERR_NOMEM, "bass envelope: out of memory");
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
    *nframes = (int)frames;
    return DSP_OK;
}

