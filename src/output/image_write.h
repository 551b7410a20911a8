/* image_write.h - the encoders behind dsp_write_image(), each from float
 * RGBA (A ignored), written atomically (atomic.h). */
#ifndef DSP_IMAGE_WRITE_H
#define DSP_IMAGE_WRITE_H

#include "core/error.h"

/* RGB PNG, 8 bits (SPEC 6 rounding) or 16. */
dsp_result dsp__write_png_float(const char *path, const float *rgba, int w, int h, int depth, char *err, size_t n);
/* Baseline JPEG of the SPEC 6 bytes, quality 1..100. */
dsp_result dsp__write_jpeg(const char *path, const float *rgba, int w, int h, int quality, char *err, size_t n);
/* OpenEXR, R G B as 32-bit float, ZIP: the values as given. */
dsp_result dsp__write_exr(const char *path, const float *rgba, int w, int h, char *err, size_t n);

#endif
