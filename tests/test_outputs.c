/* test_outputs.c - the image outputs checked by another decoder: the floats
 * of dsp_render_float round to dsp_render's bytes exactly; what
 * dsp_write_image writes (8- and 16-bit PNG, JPEG, OpenEXR) is read back by
 * ffmpeg and compared with what was asked for: bit for bit where the
 * format is lossless, by PSNR for JPEG. ffmpeg must be on PATH. */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <unistd.h>

#include "check.h"

#include "displace.h"

enum { W = 96, H = 64 };
static char dir[] = "/tmp/dsp_outputs_XXXXXX";

static const char *path(const char *name)
{
    static char buf[4][600];
    static int k;
    k = (k + 1) % 4;
    snprintf(buf[k], sizeof buf[k], "%s/%s", dir, name);
    return buf[k];
}

/* The file decoded by ffmpeg to raw pix_fmt; bytes read, or -1. */
static long decode(const char *file, const char *pix_fmt, void *out, size_t cap)
{
    char cmd[1024];
    snprintf(cmd, sizeof cmd, "ffmpeg -v error -i '%s' -f rawvideo -pix_fmt %s - 2>/dev/null", file, pix_fmt);
    FILE *p = popen(cmd, "r");
    if (!p) return -1;
    size_t n = fread(out, 1, cap, p);
    return pclose(p) == 0 ? (long)n : -1;
}

static float clamp01(float x) { return x > 0.0f ? (x < 1.0f ? x : 1.0f) : 0.0f; }

int main(void)
{
    CHECK(system("ffmpeg -version > /dev/null 2>&1") == 0, "ffmpeg is needed (Debian package ffmpeg)");
    if (!mkdtemp(dir)) return 1;
    dsp_renderer *r = NULL;
    if (dsp_renderer_create(&(dsp_renderer_desc){.threads = 2}, &r, NULL, 0) != DSP_OK) return 1;
    float *f = malloc(sizeof(float) * W * H * 4), *g = malloc(sizeof(float) * W * H * 3);
    uint8_t *b = malloc(W * H * 4), *d = malloc(W * H * 6);
    char err[512] = "";
    float top = 0;
    for (int samples = 1; samples <= 9; samples += samples == 1 ? 3 : 5) {   /* 1, 4, 9 */
        dsp_scene s = {.width = W, .height = H, .samples = samples, .background = DSP_BACKGROUND_ENV, .time = 1.1f};
        CHECK(dsp_render(r, &s, b) == DSP_OK && dsp_render_float(r, &s, f) == DSP_OK, "render, %d samples", samples);
        long off = 0;
        for (int i = 0; i < W * H * 4; i++) {
            float x = i % 4 == 3 ? 1.0f : clamp01(f[i]);
            off += (int)(x * 255.0f + 0.5f) != b[i];
            top = f[i] > top ? f[i] : top;
        }
        CHECK(off == 0, "%d samples: %ld bytes are not the floats rounded", samples, off);
    }
    CHECK(top > 1.5f, "the floats keep highlights over 1 (max %g)", top);
    /* SPEC 10 by its definition: the image k times larger each way (its
     * floats, the same camera), averaged here over each k x k block before
     * clamping and rounding, is the --samples image, byte for byte. */
    for (int k = 2; k <= 4; k++) {
        dsp_scene big = {.width = W * k, .height = H * k, .background = DSP_BACKGROUND_ENV, .time = 1.1f};
        dsp_scene ss = {.width = W, .height = H, .samples = k * k, .background = DSP_BACKGROUND_ENV, .time = 1.1f};
        float *fb = malloc(sizeof(float) * 4 * (size_t)(W * k) * (size_t)(H * k));
        uint8_t *mine = malloc(W * H * 4);
        CHECK(dsp_render_float(r, &big, fb) == DSP_OK && dsp_render(r, &ss, mine) == DSP_OK, "%d x %d samples", k, k);
        long differ = 0;
        for (int y = 0; y < H; y++)
            for (int x = 0; x < W; x++)
                for (int c = 0; c < 3; c++) {
                    float sum = 0;
                    for (int j = 0; j < k; j++)
                        for (int i = 0; i < k; i++) sum += fb[(((size_t)(y * k + j) * (size_t)(W * k)) + (size_t)(x * k + i)) * 4 + c];
                    float m = clamp01(sum * (1.0f / (float)(k * k)));
                    differ += (int)(m * 255.0f + 0.5f) != mine[(y * W + x) * 4 + c];
                }
        CHECK(differ == 0, "%d x %d samples: %ld bytes are not the mean of the larger image", k, k, differ);
        free(fb);
        free(mine);
    }
    /* dsp_renderer_error: the line of the last failure, "" after a success */
    dsp_scene bad = {.width = W, .height = H, .samples = 3};
    uint8_t *scratch = malloc(W * H * 4);
    CHECK(dsp_render(r, &bad, scratch) == DSP_ERR_INVALID_ARG &&
              !strcmp(dsp_renderer_error(r), "samples: 3 is not 1, 4, 9 or 16"), "error: \"%s\"", dsp_renderer_error(r));
    bad.samples = 1;
    CHECK(dsp_render(r, &bad, scratch) == DSP_OK && !dsp_renderer_error(r)[0], "error after a success: \"%s\"",
          dsp_renderer_error(r));
    free(scratch);

    /* OpenEXR: R G B float32, as given. */
    CHECK(dsp_write_image(path("a.exr"), f, W, H, NULL, err, sizeof err) == DSP_OK, "exr: %s", err);
    long n = decode(path("a.exr"), "gbrpf32le", g, sizeof(float) * W * H * 3);
    CHECK(n == (long)sizeof(float) * W * H * 3, "ffmpeg read %ld bytes of the EXR", n);
    long off = 0;
    static const int plane[3] = {2, 0, 1};   /* gbrp: G, B, R planes; R is the third */
    for (int p = 0; p < W * H && n > 0; p++)
        for (int c = 0; c < 3; c++) off += g[(size_t)plane[c] * W * H + p] != f[p * 4 + c];
    CHECK(off == 0, "exr: %ld values differ from the floats", off);
    dsp_image back = {0};
    CHECK(dsp_image_load(path("a.exr"), &back, err, sizeof err) == DSP_OK && back.width == W && back.height == H &&
              !memcmp(back.rgba, f, sizeof(float) * 4), "exr read back: %s", err);
    dsp_image_free(&back);

    /* 16-bit PNG: clamped, (int)(65535 x + 0.5). */
    CHECK(dsp_write_image(path("a.png"), f, W, H, &(dsp_write_desc){.depth = 16}, err, sizeof err) == DSP_OK,
          "png16: %s", err);
    n = decode(path("a.png"), "rgb48le", d, W * H * 6);
    off = 0;
    for (int p = 0; p < W * H && n == W * H * 6; p++)
        for (int c = 0; c < 3; c++) {
            unsigned v = d[(p * 3 + c) * 2] | (unsigned)d[(p * 3 + c) * 2 + 1] << 8;
            off += v != (unsigned)(int)(clamp01(f[p * 4 + c]) * 65535.0f + 0.5f);
        }
    CHECK(n == W * H * 6 && off == 0, "png16: %ld bytes read, %ld values differ", n, off);

    /* 8-bit PNG: the renderer's bytes (of the last scene). */
    CHECK(dsp_write_image(path("b.png"), f, W, H, NULL, err, sizeof err) == DSP_OK, "png8: %s", err);
    n = decode(path("b.png"), "rgb24", d, W * H * 3);
    off = 0;
    for (int p = 0; p < W * H && n == W * H * 3; p++)
        for (int c = 0; c < 3; c++) off += d[p * 3 + c] != b[p * 4 + c];
    CHECK(n == W * H * 3 && off == 0, "png8: %ld bytes read, %ld differ", n, off);

    /* JPEG: near the bytes at quality 95, smaller at 20. */
    struct stat hi, lo;
    CHECK(dsp_write_image(path("hi.jpg"), f, W, H, &(dsp_write_desc){.quality = 95}, err, sizeof err) == DSP_OK &&
              dsp_write_image(path("lo.jpeg"), f, W, H, &(dsp_write_desc){.quality = 20}, err, sizeof err) == DSP_OK,
          "jpeg: %s", err);
    n = decode(path("hi.jpg"), "rgb24", d, W * H * 3);
    double se = 0;
    for (int p = 0; p < W * H && n == W * H * 3; p++)
        for (int c = 0; c < 3; c++) se += (double)(d[p * 3 + c] - b[p * 4 + c]) * (d[p * 3 + c] - b[p * 4 + c]);
    double psnr = se > 0 ? 10 * log10(255.0 * 255.0 * W * H * 3 / se) : 99;
    CHECK(n == W * H * 3 && psnr > 30, "jpeg 95: %ld bytes read, PSNR %.1f dB", n, psnr);
    CHECK(stat(path("hi.jpg"), &hi) == 0 && stat(path("lo.jpeg"), &lo) == 0 && lo.st_size < hi.st_size,
          "quality 20 is not smaller than 95");

    /* Refusals: nothing written. */
    CHECK(dsp_write_image(path("a.bmp"), f, W, H, NULL, err, sizeof err) == DSP_ERR_INVALID_ARG &&
              strstr(err, "not an image name") && access(path("a.bmp"), F_OK) != 0, "bmp: %s", err);
    CHECK(dsp_write_image(path("c.exr"), f, W, H, &(dsp_write_desc){.depth = 16}, err, sizeof err) ==
              DSP_ERR_INVALID_ARG && access(path("c.exr"), F_OK) != 0, "exr at depth 16: %s", err);
    CHECK(dsp_write_image(path("c.jpg"), f, W, H, &(dsp_write_desc){.quality = 101}, err, sizeof err) ==
              DSP_ERR_INVALID_ARG, "quality 101: %s", err);

    static const char *names[] = {"a.exr", "a.png", "b.png", "hi.jpg", "lo.jpeg"};
    for (size_t k = 0; k < sizeof names / sizeof *names; k++) unlink(path(names[k]));
    rmdir(dir);
    free(f); free(g); free(b); free(d);
    dsp_renderer_destroy(r);
    return check_report("test_outputs");
}
