/* shade.c - the pixel stage of SPEC 6, once per pixel of a tile after all its
 * triangles are rasterized: environment times material, fresnel blend,
 * decal, alpha over the background, and the final 8-bit rounding. The
 * rasterizer left the interpolated R, F, u, v of the nearest surviving
 * fragment in the tile's visibility buffer. */
#include "pipeline.h"

static dsp__v4 background(const dsp__frame *f, int px, int py)
{
    if (f->background == DSP_BACKGROUND_ENV) {
        float x = (2.0f * ((float)px + 0.5f) / (float)f->width - 1.0f) * f->tan_half_fov * f->aspect;
        float y = (1.0f - 2.0f * ((float)py + 0.5f) / (float)f->height) * f->tan_half_fov;
        vec3 d = v3_add(v3_add(v3_scale(f->cam_right, x), v3_scale(f->cam_up, y)), f->cam_fwd);
        return dsp__env_sample(&f->env, d);
    }
    if (f->background == DSP_BACKGROUND_IMAGE) {
        const dsp_image *img = f->background_image;
        return dsp__sample(img, ((float)px + 0.5f) / (float)f->width * (float)img->width - 0.5f,
                           ((float)py + 0.5f) / (float)f->height * (float)img->height - 0.5f,
                           DSP__CLAMP, DSP__CLAMP);
    }
    dsp__v4 c = {f->background_color.x, f->background_color.y, f->background_color.z, 0};
    return c;
}

static uint8_t to_byte(float c)
{
    c = c > 0.0f ? (c < 1.0f ? c : 1.0f) : 0.0f;   /* NaN goes to 0 */
    return (uint8_t)(int)(c * 255.0f + 0.5f);
}

void dsp__shade_tile(const dsp__frame *f, int tile, const dsp__vis *vis, uint8_t *rgba)
{
    int tx0 = (tile % f->tiles_x) * DSP__TILE, ty0 = (tile / f->tiles_x) * DSP__TILE;
    int tx1 = tx0 + DSP__TILE < f->width ? tx0 + DSP__TILE : f->width;
    int ty1 = ty0 + DSP__TILE < f->height ? ty0 + DSP__TILE : f->height;
    const dsp__v4 mat = {f->material.x, f->material.y, f->material.z, 0};
    const dsp_image *logo = f->logo;
    for (int py = ty0; py < ty1; py++) {
        uint8_t *dst = rgba + ((size_t)py * f->width + tx0) * 4;
        const int row = (py - ty0) * DSP__TILE - tx0;
        for (int px = tx0; px < tx1; px++, dst += 4) {
            int p = row + px;
            dsp__v4 col = background(f, px, py);
            if (vis->z[p] < 1.0f) {
                const float fr = vis->attr[DSP__A_F][p], u = vis->attr[DSP__A_U][p], v = vis->attr[DSP__A_V][p];
                vec3 r = v3(vis->attr[DSP__A_RX][p], vis->attr[DSP__A_RY][p], vis->attr[DSP__A_RZ][p]);
                dsp__v4 e = dsp__env_sample(&f->env, r) * mat;
                dsp__v4 l = dsp__sample(logo, u * (float)logo->width - 0.5f, v * (float)logo->height - 0.5f,
                                        DSP__CLAMP, DSP__CLAMP);
                dsp__v4 c1 = fr * mat + (1.0f - fr) * e;          /* fresnel blend */
                dsp__v4 shade = c1 + l * (0.5f * c1 - c1);        /* decal: C2 = C1 / 2 */
                col = l[3] * shade + (1.0f - l[3]) * col;         /* alpha over the background */
            }
            dst[0] = to_byte(col[0]);
            dst[1] = to_byte(col[1]);
            dst[2] = to_byte(col[2]);
            dst[3] = 255;
        }
    }
}
