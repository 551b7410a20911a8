/* fuzz_decode.c - libFuzzer harness of one image decoder, chosen at build
 * time by FUZZ_FORMAT (png, jpeg, hdr, tiff, exr), and then the whole
 * loader (signature sniffing) on the same bytes. A decoded image is also
 * normalised and sampled, so what a decoder returns is used. PNG (FUZZ_PNG)
 * is also decoded straight to a height map, which must be the RGBA
 * image's luma exactly (dsp_image_to_height), and as dsp_dem_load decodes
 * it, whose 16-bit samples must give those heights to the bit. */
#include <stdint.h>
#include <stdlib.h>
#include <string.h>

#include "core/heights.h"
#include "load/decode.h"

#define CAT(a, b) a##b
#define DECODER(f) CAT(dsp__decode_, f)
#ifdef FUZZ_PNG
#define DECODE(d, n, img, e, en) dsp__decode_png(d, n, "fuzz", 0, img, e, en)
#else
#define DECODE(d, n, img, e, en) DECODER(FUZZ_FORMAT)(d, n, "fuzz", img, e, en)
#endif

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size);

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    dsp_image img;
    char err[256];
    if (DECODE(data, size, &img, err, sizeof err) == DSP_OK) {
#ifdef FUZZ_PNG
        dsp_image h;
        if (dsp__decode_png(data, size, "fuzz", 1, &h, err, sizeof err) != DSP_OK || h.channels != 1 ||
            dsp_image_to_height(&img) != DSP_OK ||
            memcmp(h.rgba, img.rgba, sizeof(float) * (size_t)img.width * img.height))
            abort();   /* the height map is not the image's luma */
        dsp_image h16;   /* dsp_dem_load's: a grey 16-bit PNG in its samples, the same heights */
        if (dsp__decode_png(data, size, "fuzz", DSP__HEIGHT16, &h16, err, sizeof err) != DSP_OK || h16.channels != 1)
            abort();
        for (size_t k = 0; k < (size_t)img.width * img.height; k++) {
            float v = dsp__height_value(&h16, k);
            if (memcmp(&v, h.rgba + k, sizeof v)) abort();   /* not the floats' bits */
        }
        dsp_image_free(&h16);
        dsp_image_free(&h);
#endif
        dsp_image_normalize(&img, NULL);
        volatile float sink = img.rgba[((size_t)img.width * img.height - 1) * (img.channels == 1 ? 1 : 4)];
        (void)sink;
        dsp_image_free(&img);
    }
    if (dsp_image_load_memory(data, size, "fuzz", &img, err, sizeof err) == DSP_OK) dsp_image_free(&img);
    return 0;
}
