/* wav.h - writes the synthetic 16-bit mono WAV of the animate tests: bursts
 * of a 60 Hz tone (bass) for 0.5 s every 2 s, silence between, 4 s long.
 * Returns 0 on success. */
#ifndef DSP_TEST_WAV_H
#define DSP_TEST_WAV_H

#include <math.h>
#include <stdint.h>
#include <stdio.h>

static void wav_put(FILE *f, uint32_t v, int bytes)
{
    for (int i = 0; i < bytes; i++) fputc((int)(v >> (8 * i)) & 255, f);
}

static int write_test_wav(const char *path)
{
    FILE *f = fopen(path, "wb");
    if (!f) return -1;
    const uint32_t rate = 22050, n = rate * 4;
    fwrite("RIFF", 1, 4, f); wav_put(f, 36 + n * 2, 4); fwrite("WAVEfmt ", 1, 8, f);
    wav_put(f, 16, 4); wav_put(f, 1, 2); wav_put(f, 1, 2); wav_put(f, rate, 4); wav_put(f, rate * 2, 4);
    wav_put(f, 2, 2); wav_put(f, 16, 2);
    fwrite("data", 1, 4, f); wav_put(f, n * 2, 4);
    for (uint32_t i = 0; i < n; i++) {
        double t = (double)i / rate;
        int burst = fmod(t, 2.0) < 0.5;
        wav_put(f, (uint16_t)(int16_t)(burst ? 20000 * sin(2 * 3.14159265358979 * 60 * t) : 0), 2);
    }
    return fclose(f) != 0 ? -1 : 0;
}

#endif
