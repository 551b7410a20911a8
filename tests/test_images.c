/* test_images.c - the loaders: PNG of every colour type and bit depth
 * (written here by libpng's encoder), Radiance RGBE flat and run-length,
 * JPEG; the real images of ../shared/data; corrupt, truncated and oversized
 * files refused with the right code; thread-count determinism of renders. */
#include <stdio.h>
#include <jpeglib.h>
#include <png.h>
#include <stdlib.h>
#include <string.h>
#include <zlib.h>

#include "check.h"
#include "scenes.h"

/* ---- PNG encoding into memory ---- */
typedef struct membuf { unsigned char *data; size_t size, cap; } membuf;

static void mem_write(png_structp png, png_bytep d, size_t n)
{
    membuf *m = png_get_io_ptr(png);
    if (m->size + n > m->cap) {
        m->cap = (m->size + n) * 2;
        m->data = realloc(m->data, m->cap);
    }
    memcpy(m->data + m->size, d, n);
    m->size += n;
}
static void mem_flush(png_structp png) { (void)png; }

/* Encodes w x h samples (depth 1..16, `type`) with an optional palette/tRNS. */
static membuf encode_png(int w, int h, int depth, int type, const unsigned char *rows, size_t row_bytes,
                         const png_color *pal, int npal, const png_byte *trns, int ntrns, png_color_16 *trns_col,
                         int interlace)
{
    membuf m = {0};
    png_structp png = png_create_write_struct(PNG_LIBPNG_VER_STRING, NULL, NULL, NULL);
    png_infop info = png_create_info_struct(png);
    png_set_write_fn(png, &m, mem_write, mem_flush);
    png_set_IHDR(png, info, w, h, depth, type, interlace ? PNG_INTERLACE_ADAM7 : PNG_INTERLACE_NONE,
                 PNG_COMPRESSION_TYPE_DEFAULT, PNG_FILTER_TYPE_DEFAULT);
    if (pal) png_set_PLTE(png, info, pal, npal);
    if (trns || trns_col) png_set_tRNS(png, info, trns, ntrns, trns_col);
    png_set_gAMA(png, info, 0.45455);   /* must be ignored */
    png_write_info(png, info);
    for (int y = 0; y < h; y++) png_write_row(png, (png_bytep)(rows + y * row_bytes));
    png_write_end(png, info);
    png_destroy_write_struct(&png, &info);
    return m;
}

static dsp_result decode(const membuf *m, dsp_image *img)
{
    return dsp_image_load_memory(m->data, m->size, "test", img, NULL, 0);
}

static void test_png_types(void)
{
    dsp_image img;
    /* 1-bit grey: 8 pixels 10110001 */
    unsigned char g1[1] = {0xb1};
    membuf m = encode_png(8, 1, 1, PNG_COLOR_TYPE_GRAY, g1, 1, NULL, 0, NULL, 0, NULL, 0);
    CHECK(decode(&m, &img) == DSP_OK, "1-bit grey");
    CHECK(img.rgba[0] == 1 && img.rgba[4] == 0 && img.rgba[8] == 1 && img.rgba[28] == 1 && img.rgba[3] == 1,
          "1-bit values %g %g %g", img.rgba[0], img.rgba[4], img.rgba[8]);
    dsp_image_free(&img); free(m.data);

    /* 16-bit grey + alpha, big-endian samples: v / 65535 exactly. */
    unsigned char ga16[8] = {0x12, 0x34, 0xff, 0xff, 0xab, 0xcd, 0x00, 0x01};
    m = encode_png(2, 1, 16, PNG_COLOR_TYPE_GRAY_ALPHA, ga16, 8, NULL, 0, NULL, 0, NULL, 0);
    CHECK(decode(&m, &img) == DSP_OK, "16-bit grey alpha");
    CHECK_NEAR(img.rgba[0], 0x1234 / 65535.0, 1e-7);
    CHECK_NEAR(img.rgba[2], 0x1234 / 65535.0, 1e-7);
    CHECK_NEAR(img.rgba[3], 1.0, 0);
    CHECK_NEAR(img.rgba[4], 0xabcd / 65535.0, 1e-7);
    CHECK_NEAR(img.rgba[7], 1 / 65535.0, 1e-9);
    dsp_image_free(&img); free(m.data);

    /* 16-bit RGB, 8-bit RGBA. */
    unsigned char rgb16[6] = {0xff, 0xff, 0x80, 0x00, 0x00, 0x00};
    m = encode_png(1, 1, 16, PNG_COLOR_TYPE_RGB, rgb16, 6, NULL, 0, NULL, 0, NULL, 0);
    CHECK(decode(&m, &img) == DSP_OK, "16-bit RGB");
    CHECK_NEAR(img.rgba[0], 1, 0); CHECK_NEAR(img.rgba[1], 32768 / 65535.0, 1e-7); CHECK_NEAR(img.rgba[2], 0, 0);
    dsp_image_free(&img); free(m.data);
    unsigned char rgba8[4] = {255, 128, 0, 51};
    m = encode_png(1, 1, 8, PNG_COLOR_TYPE_RGBA, rgba8, 4, NULL, 0, NULL, 0, NULL, 1);
    CHECK(decode(&m, &img) == DSP_OK, "RGBA interlaced");
    CHECK_NEAR(img.rgba[1], 128 / 255.0, 1e-7); CHECK_NEAR(img.rgba[3], 0.2, 1e-7);
    dsp_image_free(&img); free(m.data);

    /* Palette with tRNS: entry 1 half transparent; 4-bit indices. */
    png_color pal[2] = {{255, 0, 0}, {0, 0, 255}};
    png_byte trns[2] = {255, 102};
    unsigned char p4[1] = {0x01};
    m = encode_png(2, 1, 4, PNG_COLOR_TYPE_PALETTE, p4, 1, pal, 2, trns, 2, NULL, 0);
    CHECK(decode(&m, &img) == DSP_OK, "palette");
    CHECK(img.rgba[0] == 1 && img.rgba[3] == 1 && img.rgba[6] == 1, "palette entry 0 / 1 colours");
    CHECK_NEAR(img.rgba[7], 0.4, 1e-7);
    dsp_image_free(&img); free(m.data);

    /* Grey with a tRNS colour: that grey becomes alpha 0. */
    png_color_16 key = {0, 0, 0, 0, 7};
    unsigned char g8[2] = {7, 8};
    m = encode_png(2, 1, 8, PNG_COLOR_TYPE_GRAY, g8, 2, NULL, 0, NULL, 0, &key, 0);
    CHECK(decode(&m, &img) == DSP_OK, "grey tRNS");
    CHECK(img.rgba[3] == 0 && img.rgba[7] == 1, "tRNS alpha %g %g", img.rgba[3], img.rgba[7]);
    dsp_image_free(&img);

    /* Truncated and corrupted copies of that file. */
    CHECK(dsp_image_load_memory(m.data, m.size - 20, "t", &img, NULL, 0) == DSP_ERR_FORMAT, "truncated PNG");
    CHECK(img.rgba == NULL, "no image after a failure");
    m.data[m.size - 30] ^= 0x55;
    CHECK(dsp_image_load_memory(m.data, m.size, "t", &img, NULL, 0) == DSP_ERR_FORMAT, "corrupt PNG");
    free(m.data);
}

/* A PNG whose IHDR says w x h (valid CRC), with no image data after it. */
static membuf ihdr_only(unsigned w, unsigned h)
{
    membuf m = {malloc(64), 33, 64};
    static const unsigned char sig[8] = {0x89, 'P', 'N', 'G', '\r', '\n', 0x1a, '\n'};
    unsigned char *d = m.data;
    memcpy(d, sig, 8);
    unsigned char ihdr[17] = {0, 0, 0, 13, 'I', 'H', 'D', 'R', w >> 24, w >> 16, w >> 8, w, h >> 24, h >> 16, h >> 8, h, 8};
    memcpy(d + 8, ihdr, 17);
    d[25] = 0; d[26] = 0; d[27] = 0; d[28] = 0;   /* grey, deflate, filter 0, no interlace */
    uLong crc = crc32(0, d + 12, 17);
    d[29] = crc >> 24; d[30] = crc >> 16; d[31] = crc >> 8; d[32] = crc;
    return m;
}

static void test_limits_and_garbage(void)
{
    dsp_image img;
    char err[256];
    membuf m = ihdr_only(20000, 10);
    CHECK(dsp_image_load_memory(m.data, m.size, "big.png", &img, err, sizeof err) == DSP_ERR_TOO_LARGE,
          "20000-wide PNG: %s", err);
    free(m.data);
    m = ihdr_only(8000, 9000);   /* sides fine, pixel count above 64 M */
    CHECK(dsp_image_load_memory(m.data, m.size, "big.png", &img, err, sizeof err) == DSP_ERR_TOO_LARGE,
          "8000x9000 PNG: %s", err);
    free(m.data);
    m = ihdr_only(0, 10);
    CHECK(dsp_image_load_memory(m.data, m.size, "zero.png", &img, err, sizeof err) == DSP_ERR_FORMAT,
          "zero-width PNG: %s", err);
    free(m.data);
    const char junk[] = "this is not an image at all";
    CHECK(dsp_image_load_memory(junk, sizeof junk, "junk", &img, err, sizeof err) == DSP_ERR_FORMAT, "junk");
    CHECK(strstr(err, "junk") != NULL, "message names the file: %s", err);
    CHECK(dsp_image_load("/nonexistent/x.png", &img, err, sizeof err) == DSP_ERR_IO, "missing file");
    const char hdr_big[] = "#?RADIANCE\nFORMAT=32-bit_rle_rgbe\n\n-Y 30000 +X 30000\n";
    CHECK(dsp_image_load_memory(hdr_big, sizeof hdr_big - 1, "big.hdr", &img, err, sizeof err) == DSP_ERR_TOO_LARGE,
          "huge HDR: %s", err);
    const char hdr_xyz[] = "#?RADIANCE\nFORMAT=32-bit_rle_xyze\n\n-Y 1 +X 1\nabcd";
    CHECK(dsp_image_load_memory(hdr_xyz, sizeof hdr_xyz - 1, "x.hdr", &img, err, sizeof err) == DSP_ERR_UNSUPPORTED,
          "XYZE HDR: %s", err);
    const unsigned char jpeg_junk[] = {0xff, 0xd8, 0xff, 0xe0, 0, 16, 'J', 'F', 'I', 'F', 0, 1, 1, 0, 0, 1};
    CHECK(dsp_image_load_memory(jpeg_junk, sizeof jpeg_junk, "j.jpg", &img, err, sizeof err) == DSP_ERR_FORMAT,
          "truncated JPEG header: %s", err);
}

static void test_hdr(void)
{
    /* 8 pixels: run-length scanline (w >= 8), then a 1-pixel flat file. */
    unsigned char file[256];
    const char head[] = "#?RADIANCE\nFORMAT=32-bit_rle_rgbe\nEXPOSURE=1.0\n\n-Y 1 +X 8\n";
    size_t n = strlen(head);
    memcpy(file, head, n);
    unsigned char rle[] = {2, 2, 0, 8,
                           128 + 8, 128,                  /* R: run of 8 x 128 */
                           8, 1, 2, 3, 4, 5, 6, 7, 8,     /* G: literal */
                           128 + 8, 0,                    /* B: zeros */
                           4, 128, 129, 127, 0, 128 + 4, 128};  /* E */
    memcpy(file + n, rle, sizeof rle);
    dsp_image img;
    CHECK(dsp_image_load_memory(file, n + sizeof rle, "t.hdr", &img, NULL, 0) == DSP_OK, "RLE HDR");
    if (img.rgba) {
        CHECK_NEAR(img.rgba[0], 128.0 / 256, 0);           /* e = 128: m / 256 */
        CHECK_NEAR(img.rgba[4 * 1 + 0], 128.0 / 128, 0);   /* e = 129: m / 128 */
        CHECK_NEAR(img.rgba[4 * 1 + 1], 2.0 / 128, 0);
        CHECK_NEAR(img.rgba[4 * 3 + 0], 0, 0);             /* e = 0 gives 0 */
        CHECK_NEAR(img.rgba[4 * 2 + 0], 128.0 / 512, 0);
        CHECK_NEAR(img.rgba[4 * 5 + 1], 6.0 / 256, 0);
    }
    dsp_image_free(&img);
    CHECK(dsp_image_load_memory(file, n + sizeof rle - 3, "t.hdr", &img, NULL, 0) == DSP_ERR_FORMAT, "truncated RLE");
    const char flat[] = "#?RGBE\n\n-Y 1 +X 1\n\xc8\x64\x00\x8a";   /* e = 138: m * 4, above 1 */
    CHECK(dsp_image_load_memory(flat, sizeof flat - 1, "f.hdr", &img, NULL, 0) == DSP_OK, "flat HDR");
    if (img.rgba) { CHECK_NEAR(img.rgba[0], 800, 0); CHECK_NEAR(img.rgba[1], 400, 0); }
    dsp_image_free(&img);
}

static void minmax(const dsp_image *img, int c, float *lo, float *hi)
{
    *lo = 1e30f; *hi = -1e30f;
    for (size_t i = 0; i < (size_t)img->width * img->height; i++) {
        float v = img->rgba[i * 4 + c];
        if (v < *lo) *lo = v;
        if (v > *hi) *hi = v;
    }
}

static void test_shared_data(void)
{
    static const struct { const char *name; int w, h; } files[] = {
        {"height-earth-gebco-16bit.png", 1000, 1000}, {"height-rock05-polyhaven-8bit.png", 1024, 1024},
        {"disp-bricks102-ambientcg.jpg", 1024, 512}, {"env-daysky046a-ambientcg-1k.jpg", 1024, 512},
        {"env-spiaggia-di-mondello-1k-tonemapped.png", 1024, 512}, {"env-dresden-square-1k.hdr", 1024, 512},
        {"env-spiaggia-di-mondello-1k.hdr", 1024, 512}, {"decal-ferris.png", 460, 307}};
    dsp_renderer *r;
    dsp_renderer_create(&(dsp_renderer_desc){0}, &r, NULL, 0);
    uint8_t *rgba = malloc(96 * 64 * 4);
    for (size_t i = 0; i < sizeof files / sizeof *files; i++) {
        dsp_image img;
        if (!load_shared(files[i].name, &img)) continue;
        CHECK(img.width == files[i].w && img.height == files[i].h, "%s: %dx%d", files[i].name, img.width, img.height);
        float lo, hi;
        minmax(&img, 0, &lo, &hi);
        if (strstr(files[i].name, "gebco")) {       /* raw 22958 .. 39402 of 65535 */
            CHECK_NEAR(lo, 22958 / 65535.0, 1e-7);
            CHECK_NEAR(hi, 39402 / 65535.0, 1e-7);
        }
        if (strstr(files[i].name, ".hdr")) CHECK(hi > 1.0f, "%s: HDR max %g not above 1", files[i].name, hi);
        if (strstr(files[i].name, "ferris")) {
            minmax(&img, 3, &lo, &hi);
            CHECK(lo == 0 && hi == 1, "ferris alpha %g .. %g", lo, hi);
        }
        /* Renders as height, logo and environment. */
        dsp_scene s = {.width = 96, .height = 64, .grid_x = 64, .grid_y = 64};
        s.height_map = &img;
        CHECK(dsp_render(r, &s, rgba) == DSP_OK, "%s as height", files[i].name);
        s.height_map = NULL; s.logo = &img;
        CHECK(dsp_render(r, &s, rgba) == DSP_OK, "%s as logo", files[i].name);
        s.logo = NULL; s.env = &img; s.background = DSP_BACKGROUND_ENV;
        CHECK(dsp_render(r, &s, rgba) == DSP_OK, "%s as env", files[i].name);
        dsp_image_free(&img);
    }
    free(rgba);
    dsp_renderer_destroy(r);
}

static void test_determinism(void)
{
    dsp_scene s = {.width = 333, .height = 211, .time = 1.7f, .rotate_deg = {10, 20, 5},
                   .background = DSP_BACKGROUND_ENV, .strength = 0.2f};
    uint8_t *first = malloc(333 * 211 * 4), *other = malloc(333 * 211 * 4);
    const int counts[] = {1, 2, 3, 7};
    for (int k = 0; k < 4; k++) {
        dsp_renderer *r;
        CHECK(dsp_renderer_create(&(dsp_renderer_desc){.threads = counts[k]}, &r, NULL, 0) == DSP_OK, "create");
        CHECK(dsp_renderer_threads(r) == counts[k], "thread count");
        CHECK(dsp_render(r, &s, k ? other : first) == DSP_OK, "render");
        if (k) CHECK(memcmp(first, other, 333 * 211 * 4) == 0, "%d threads differ from 1", counts[k]);
        /* A second frame with other geometry, then back: same image again. */
        s.strength = 0.1f;
        CHECK(dsp_render(r, &s, other) == DSP_OK, "render");
        s.strength = 0.2f;
        CHECK(dsp_render(r, &s, other) == DSP_OK, "render");
        CHECK(memcmp(first, other, 333 * 211 * 4) == 0, "%d threads: re-render differs", counts[k]);
        dsp_renderer_destroy(r);
    }
    free(first);
    free(other);
}

/* A small JPEG from libjpeg itself (progressive or not) into *out. */
static size_t make_jpeg(int progressive, unsigned char **out)
{
    struct jpeg_compress_struct c;
    struct jpeg_error_mgr e;
    unsigned long size = 0;
    c.err = jpeg_std_error(&e);
    jpeg_create_compress(&c);
    *out = NULL;
    jpeg_mem_dest(&c, out, &size);
    c.image_width = 64;
    c.image_height = 48;
    c.input_components = 3;
    c.in_color_space = JCS_RGB;
    jpeg_set_defaults(&c);
    if (progressive) jpeg_simple_progression(&c);
    jpeg_start_compress(&c, TRUE);
    unsigned char row[64 * 3];
    while (c.next_scanline < c.image_height) {
        for (int x = 0; x < 64 * 3; x++) row[x] = (unsigned char)((x * 7 + (int)c.next_scanline * 13) & 255);
        JSAMPROW rp = row;
        jpeg_write_scanlines(&c, &rp, 1);
    }
    jpeg_finish_compress(&c);
    jpeg_destroy_compress(&c);
    return size;
}

/* Hostile JPEGs: thousands of scans (each a pass over the image: minutes
 * for a 1 MB file) and data cut short with an EOI marker appended (decoded
 * as grey before). Both are refused. */
static void test_jpeg_hostile(void)
{
    unsigned char *j;
    char err[256];
    dsp_image img;
    size_t n = make_jpeg(1, &j);
    CHECK(dsp_image_load_memory(j, n, "p.jpg", &img, err, sizeof err) == DSP_OK, "progressive JPEG: %s", err);
    dsp_image_free(&img);
    /* the last scan, from its SOS marker to the EOI, repeated 2000 times */
    size_t last = 0;
    for (size_t i = 2; i + 1 < n; i++)
        if (j[i] == 0xff && j[i + 1] == 0xda) last = i;
    size_t scan = n - 2 - last, big = last + 2000 * scan + 2;
    unsigned char *many = malloc(big);
    memcpy(many, j, last);
    for (int k = 0; k < 2000; k++) memcpy(many + last + (size_t)k * scan, j + last, scan);
    many[big - 2] = 0xff;
    many[big - 1] = 0xd9;
    dsp_result r = dsp_image_load_memory(many, big, "many.jpg", &img, err, sizeof err);
    CHECK(r == DSP_ERR_FORMAT && strstr(err, "scans"), "a JPEG of 2000+ scans: %d %s", r, err);
    if (r == DSP_OK) dsp_image_free(&img);
    free(many);
    free(j);
    n = make_jpeg(0, &j);
    size_t sos = 0;
    for (size_t i = 2; i + 1 < n; i++)
        if (j[i] == 0xff && j[i + 1] == 0xda) sos = i;
    size_t cut = sos + (n - sos) / 2;    /* half the entropy-coded data, then EOI */
    j[cut] = 0xff;
    j[cut + 1] = 0xd9;
    r = dsp_image_load_memory(j, cut + 2, "cut.jpg", &img, err, sizeof err);
    CHECK(r == DSP_ERR_FORMAT, "a JPEG cut short with EOI appended was accepted (%d)", r);
    if (r == DSP_OK) dsp_image_free(&img);
    free(j);
}

int main(void)
{
    test_png_types();
    test_limits_and_garbage();
    test_hdr();
    test_shared_data();
    test_determinism();
    test_jpeg_hostile();
    return check_report("test_images");
}
