/* compare_png.c - compare_png A.png B.png: SPEC section 8 between two
 * images of the same size; prints PSNR and the share within 2/255, exits 0
 * when PSNR >= 40 dB and at least 99.5% of pixels are within 2/255. */
#include <stdio.h>
#include <stdlib.h>

#include "displace.h"
#include "reference.h"

int main(int argc, char **argv)
{
    dsp_image a, b;
    char err[512];
    if (argc != 3) return 2;
    if (dsp_image_load(argv[1], &a, err, sizeof err) || dsp_image_load(argv[2], &b, err, sizeof err)) {
        fprintf(stderr, "compare_png: %s\n", err);
        return 2;
    }
    if (a.width != b.width || a.height != b.height) {
        fprintf(stderr, "compare_png: sizes differ\n");
        return 1;
    }
    size_t n = (size_t)a.width * a.height;
    uint8_t *x = malloc(n * 4), *y = malloc(n * 4);
    for (size_t i = 0; i < n * 4; i++) {
        x[i] = (uint8_t)(a.rgba[i] * 255.0f + 0.5f);
        y[i] = (uint8_t)(b.rgba[i] * 255.0f + 0.5f);
    }
    double psnr, within;
    ref_compare(x, y, a.width, a.height, &psnr, &within);
    printf("PSNR %.2f dB, %.4f%% within 2/255\n", psnr, within * 100);
    return psnr >= 40.0 && within >= 0.995 ? 0 : 1;
}
