/* fuzz_decode.c - libFuzzer harness of one image decoder, chosen at build
 * time by FUZZ_FORMAT (png, jpeg, hdr, tiff, exr), and then the whole
 * loader (signature sniffing) on the same bytes. A decoded image is also
 * normalised and sampled, so what a decoder returns is used. */
#include <stdint.h>
#include <stdlib.h>

#include "load/decode.h"

#define CAT(a, b) a##b
#define DECODER(f) CAT(dsp__decode_, f)

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size);

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    dsp_image img;
    char err[256];
    if (DECODER(FUZZ_FORMAT)(data, size, "fuzz", &img, err, sizeof err) == DSP_OK) {
        dsp_image_normalize(&img, NULL);
        volatile float sink = img.rgba[((size_t)img.width * img.height - 1) * 4];
        (void)sink;
        dsp_image_free(&img);
    }
    if (dsp_image_load_memory(data, size, "fuzz", &img, err, sizeof err) == DSP_OK) dsp_image_free(&img);
    return 0;
}
