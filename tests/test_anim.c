/* test_anim.c - the library's animation (dsp_animation) and the CLI's audio
 * loading (cli/anim.c): the bass envelope of a synthetic WAV rises during
 * bursts and decays in silence; the beat pulse; ranges interpolated over the
 * duration; the fade from white and to black. */
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include "anim.h"
#include "check.h"
#include "wav.h"

static void test_envelope(void)
{
    char path[] = "/tmp/dsp-test-XXXXXX";
    int fd = mkstemp(path);
    close(fd);
    CHECK(write_test_wav(path) == 0, "write wav");
    cli_anim a = {.fps = 30};
    int afd = -1;
    CHECK(cli_anim_load_audio(&a, path, "test", &afd) == 0, "load wav");
    if (afd >= 0) close(afd);
    unlink(path);
    CHECK(a.envelope_frames == 120, "%d frames for 4 s at 30 fps", a.envelope_frames);
    if (a.envelope_frames != 120) return;
    const float *h = a.envelope;
    /* burst 1: frames 0-14, silence 15-59, burst 2: 60-74, silence 75-119 */
    int rising = 1, decaying = 1;
    for (int k = 2; k < 15; k++) rising &= h[k] > h[k - 1];
    for (int k = 17; k < 60; k++) decaying &= h[k] < h[k - 1];
    CHECK(rising, "envelope does not rise during the first burst");
    CHECK(decaying, "envelope does not decay in the silence");
    CHECK(h[14] > 0.5f && h[59] < 0.01f, "peak %g, after silence %g", h[14], h[59]);
    CHECK(h[72] > h[59] * 10 && h[72] > 0.5f, "second burst: %g", h[72]);
    /* The smoothing: h = 0.8 h + 0.2 x, so in silence h shrinks by 0.8 a frame. */
    CHECK_NEAR(h[40] / h[39], 0.8, 1e-4);
    /* It drives the strength: S (1 + h). */
    dsp_scene base = {.strength = 0.1f}, out;
    dsp_animation_scene(&a, &base, dsp_animation_time(&a, 14), &out);
    CHECK_NEAR(out.strength, 0.1 * (1 + h[14]), 1e-6);
    free((void *)a.envelope);
}

static void test_pulse_ranges_fade(void)
{
    cli_anim a = {.fps = 25, .duration = 4, .pulse_bpm = 120, .rotate_range = 1, .rotate_end = {0, 90, 0},
                  .yaw_range = 1, .yaw_end = 180, .start = 1};
    dsp_scene base = {.rotate_deg = {0, 10, 0}}, out;
    CHECK(dsp_animation_frames(&a) == 100, "frames %ld", dsp_animation_frames(&a));
    dsp_animation_scene(&a, &base, 3.0f, &out);            /* half way: u = 0.5 */
    CHECK_NEAR(out.rotate_deg.y, 50, 1e-5);
    CHECK_NEAR(out.env_yaw, 90, 1e-5);
    CHECK_NEAR(out.strength, 0.05 * 2, 1e-6);         /* on a beat: pulse 1 */
    dsp_animation_scene(&a, &base, 3.25f, &out);           /* half a beat later */
    CHECK_NEAR(out.strength, 0.05 * (1 + exp(-2.5)), 1e-6);
    dsp_animation_scene(&a, &base, 10.0f, &out);           /* past the end: clamped */
    CHECK_NEAR(out.rotate_deg.y, 90, 1e-5);
    a.fade = 1;
    uint8_t px[8] = {100, 100, 100, 255, 0, 0, 0, 255};
    dsp_animation_fade(&a, 1.0f, px, 2);                   /* t = start: all white */
    CHECK(px[0] == 255 && px[4] == 255, "fade in start %d %d", px[0], px[4]);
    uint8_t q[4] = {100, 50, 0, 255};
    dsp_animation_fade(&a, 1.5f, q, 1);                    /* half way from white */
    CHECK(q[0] == 178 && q[1] == 153 && q[2] == 128, "fade in %d %d %d", q[0], q[1], q[2]);
    uint8_t r[4] = {100, 50, 0, 255};
    dsp_animation_fade(&a, 4.5f, r, 1);                    /* half a second from the end */
    CHECK(r[0] == 50 && r[1] == 25 && r[2] == 0 && r[3] == 255, "fade out %d %d %d", r[0], r[1], r[2]);
    uint8_t m[4] = {100, 50, 0, 255};
    dsp_animation_fade(&a, 3.0f, m, 1);                    /* middle: untouched */
    CHECK(m[0] == 100 && m[1] == 50, "middle %d %d", m[0], m[1]);
}

int main(void)
{
    test_envelope();
    test_pulse_ranges_fade();
    return check_report("test_anim");
}
