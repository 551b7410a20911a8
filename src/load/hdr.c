/* hdr.c - Radiance RGBE (.hdr) decoding: header, "-Y H +X W" resolution,
 * flat and adaptive run-length scanlines. Value = m * 2^(e - 136), e = 0 gives
 * 0 (SPEC 6); values above 1 are kept. XYZE and other orientations are
 * refused as unsupported. */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "load/decode.h"

/* Reads one header line (without '\n') into line; returns 0 at the end. */
static int next_line(const unsigned char *d, size_t size, size_t *pos, char *line, size_t cap)
{
    size_t n = 0;
    if (*pos >= size) return 0;
    while (*pos < size && d[*pos] != '\n') {
        if (n + 1 < cap) line[n++] = (char)d[*pos];
        (*pos)++;
    }
    if (*pos < size) (*pos)++;
    line[n] = 0;
    return 1;
}

/* One scanline of w RGBE pixels into rgbe (4 * w bytes); returns 0 when the
 * data is truncated or corrupt. */
static int read_scanline(const unsigned char *d, size_t size, size_t *pos, int w, unsigned char *rgbe)
{
    size_t p = *pos;
    if (p + 4 > size) return 0;
    int rle = w >= 8 && w < 32768 && d[p] == 2 && d[p + 1] == 2 && !(d[p + 2] & 0x80);
    if (!rle) {                                  /* flat pixels */
        if ((size_t)w * 4 > size - p) return 0;
        memcpy(rgbe, d + p, (size_t)w * 4);
        *pos = p + (size_t)w * 4;
        return 1;
    }
    if ((d[p + 2] << 8 | d[p + 3]) != w) return 0;
    p += 4;
    for (int c = 0; c < 4; c++) {                /* each channel run-length coded */
        int x = 0;
        while (x < w) {
            if (p >= size) return 0;
            int count = d[p++];
            if (count > 128) {                   /* a run of one value */
                count -= 128;
                if (count > w - x || p >= size) return 0;
                for (int k = 0; k < count; k++) rgbe[(x + k) * 4 + c] = d[p];
                p++;
            } else {                             /* literal values */
                if (count == 0 || count > w - x || (size_t)count > size - p) return 0;
                for (int k = 0; k < count; k++) rgbe[(x + k) * 4 + c] = d[p + k];
                p += (size_t)count;
            }
            x += count;
        }
    }
    *pos = p;
    return 1;
}

dsp_result dsp__decode_hdr(const unsigned char *d, size_t size, const char *name,
                           dsp_image *out, char *err, size_t err_size)
{
    memset(out, 0, sizeof *out);   /* the error paths free it */
    char line[256];
    size_t pos = 0;
    if (!next_line(d, size, &pos, line, sizeof line) ||
        (memcmp(line, "#?RADIANCE", 11) != 0 && memcmp(line, "#?RGBE", 7) != 0))
        return dsp__fail(err, err_size, DSP_ERR_FORMAT, "%s: not a Radiance HDR file", name);
    for (;;) {
        if (!next_line(d, size, &pos, line, sizeof line))
            return dsp__fail(err, err_size, DSP_ERR_FORMAT, "%s: corrupt HDR: header never ends", name);
        if (line[0] == 0) break;
        if (strncmp(line, "FORMAT=", 7) == 0) {
            if (strcmp(line + 7, "32-bit_rle_rgbe") != 0)
                return dsp__fail(err, err_size, DSP_ERR_UNSUPPORTED, "%s: HDR format %s is not supported",
                                 name, line + 7);
        }
    }
    long w = 0, h = 0;
    char extra;
    if (!next_line(d, size, &pos, line, sizeof line) ||
        sscanf(line, "-Y %ld +X %ld %c", &h, &w, &extra) != 2) {
        if (sscanf(line, "%*[-+]%*[XY] %ld %*[-+]%*[XY] %ld", &h, &w) == 2)
            return dsp__fail(err, err_size, DSP_ERR_UNSUPPORTED,
                             "%s: HDR orientation \"%s\" is not supported (only -Y H +X W)", name, line);
        return dsp__fail(err, err_size, DSP_ERR_FORMAT, "%s: corrupt HDR: bad resolution line", name);
    }
    dsp_result r = dsp__image_alloc(out, w, h, 4, name, err, err_size);
    if (r != DSP_OK) return r;
    unsigned char *rgbe = malloc((size_t)w * 4);
    if (!rgbe) {
        dsp_image_free(out);
        return dsp__fail(err, err_size, DSP_ERR_NOMEM, "%s: out of memory", name);
    }
    for (long y = 0; y < h; y++) {
        if (!read_scanline(d, size, &pos, (int)w, rgbe)) {
            free(rgbe);
            dsp_image_free(out);
            return dsp__fail(err, err_size, DSP_ERR_FORMAT, "%s: corrupt HDR: scanline %ld is %s",
                             name, y, pos >= size ? "missing (truncated file)" : "damaged");
        }
        float *dst = out->rgba + (size_t)y * w * 4;
        for (long x = 0; x < w; x++, dst += 4) {
            const unsigned char *p = rgbe + x * 4;
            float s = p[3] ? ldexpf(1.0f, p[3] - 136) : 0.0f;
            dst[0] = p[0] * s; dst[1] = p[1] * s; dst[2] = p[2] * s; dst[3] = 1.0f;
        }
    }
    free(rgbe);
    return DSP_OK;
}
