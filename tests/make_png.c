/* make_png.c - make_png W H OUT.png: a W x H 8-bit grey PNG of one value,
 * written a row at a time (a 16384 x 4096 map is a 70 KB file), for the
 * shell tests of memory budgets. */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <zlib.h>

static void be32(unsigned char *p, unsigned long v) { p[0] = v >> 24; p[1] = v >> 16; p[2] = v >> 8; p[3] = v; }

static void chunk(FILE *f, const char *type, const unsigned char *data, unsigned long n)
{
    unsigned char b[4];
    be32(b, n);
    fwrite(b, 1, 4, f);
    fwrite(type, 1, 4, f);
    fwrite(data, 1, n, f);
    unsigned long crc = crc32(crc32(0, (const unsigned char *)type, 4), data, (uInt)n);
    be32(b, crc);
    fwrite(b, 1, 4, f);
}

int main(int argc, char **argv)
{
    long w = argc == 4 ? atol(argv[1]) : 0, h = argc == 4 ? atol(argv[2]) : 0;
    FILE *f = w > 0 && h > 0 ? fopen(argv[3], "wb") : NULL;
    if (!f) { fprintf(stderr, "usage: make_png W H OUT.png\n"); return 2; }
    fwrite("\211PNG\r\n\032\n", 1, 8, f);
    unsigned char ihdr[13] = {0};
    be32(ihdr, (unsigned long)w);
    be32(ihdr + 4, (unsigned long)h);
    ihdr[8] = 8;                                  /* bit depth; colour type 0: grey */
    chunk(f, "IHDR", ihdr, 13);
    unsigned char *row = malloc((size_t)w + 1), *out = malloc(1 << 16);
    z_stream z;
    memset(&z, 0, sizeof z);
    if (!row || !out || deflateInit(&z, 9) != Z_OK) return 1;
    memset(row, 128, (size_t)w + 1);
    row[0] = 0;                                   /* filter: none */
    for (long y = 0; y <= h; y++) {
        z.next_in = row;
        z.avail_in = y < h ? (uInt)w + 1 : 0;
        int flush = y < h ? Z_NO_FLUSH : Z_FINISH, rc;
        do {
            z.next_out = out;
            z.avail_out = 1 << 16;
            rc = deflate(&z, flush);
            if ((1 << 16) - z.avail_out) chunk(f, "IDAT", out, (1 << 16) - z.avail_out);
        } while (z.avail_out == 0 || (flush == Z_FINISH && rc != Z_STREAM_END));
    }
    deflateEnd(&z);
    chunk(f, "IEND", out, 0);
    free(row);
    free(out);
    return fclose(f) == 0 ? 0 : 1;
}
