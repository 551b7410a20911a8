/* image_write.c - dsp_write_image(): float RGBA to the format its name asks
 * for (png_write.c, jpeg_write.c, exr_write.c); "-" is PNG on standard
 * output. */
#include <string.h>
#include <strings.h>

#include "output/image_write.h"

dsp_result dsp_write_image(const char *path, const float *rgba, int w, int h, const dsp_write_desc *desc, char *err,
                           size_t n)
{
    dsp_write_desc d = desc ? *desc : (dsp_write_desc){0};
    if (!path || !rgba || w < 1 || h < 1) return dsp__fail(err, n, DSP_ERR_INVALID_ARG, "write image: invalid arguments");
    const char *dot = strrchr(path, '.');
    int png = !strcmp(path, "-") || (dot && !strcasecmp(dot, ".png"));
    int jpeg = dot && (!strcasecmp(dot, ".jpg") || !strcasecmp(dot, ".jpeg"));
    int exr = dot && !strcasecmp(dot, ".exr");
    if (!png && !jpeg && !exr)
        return dsp__fail(err, n, DSP_ERR_INVALID_ARG, "%s: not an image name (.png, .jpg, .jpeg, .exr, or - for PNG)",
                         path);
    if (d.depth != 0 && d.depth != 8 && d.depth != 16)
        return dsp__fail(err, n, DSP_ERR_INVALID_ARG, "depth: %d is not 8 or 16", d.depth);
    if (d.depth == 16 && !png) return dsp__fail(err, n, DSP_ERR_INVALID_ARG, "%s: a depth of 16 bits is for PNG", path);
    if (d.quality < 0 || d.quality > 100)
        return dsp__fail(err, n, DSP_ERR_INVALID_ARG, "quality: %d is outside 1 .. 100", d.quality);
    if (png) return dsp__write_png_float(path, rgba, w, h, d.depth ? d.depth : 8, err, n);
    if (jpeg) return dsp__write_jpeg(path, rgba, w, h, d.quality ? d.quality : 90, err, n);
    return dsp__write_exr(path, rgba, w, h, err, n);
}
