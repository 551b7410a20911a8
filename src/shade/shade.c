/* shade.c - the pixel stage of SPEC 6, once per pixel of a tile after all its
 * triangles are rasterized: interpolate R, F, u, v with the perspective
 * weights the rasterizer kept, environment times material, fresnel blend,
 * decal, alpha over the background, and the final 8-bit rounding. */
#include "pipeline.h"

static void background(const dsp__frame *f, int px, int py, float out[3])
{
    if (f->background == DSP_BACKGROUND_ENV) {
        float x = (2.0f * ((float)px + 0.5f) / (float)f->width - 1.0f) * f->tan_half_fov * f->aspect;
        float y = (1.0f - 2.0f * ((float)py + 0.5f) / (float)f->height) * f->tan_half_fov;
        vec3 d = v3_add(v3_add(v3_scale(f->cam_right, x), v3_scale(f->cam_up, y)), f->cam_fwd);
        dsp__env_lookup(&f->env, d, out);
    } else if (f->background == DSP_BACKGROUND_IMAGE) {
        const dsp_image *img = f->background_image;
        float rgba[4];
        dsp__sample_rgba(img, ((float)px + 0.5f) / (float)f->width * (float)img->width - 0.5f,
                         ((float)py + 0.5f) / (float)f->height * (float)img->height - 0.5f,
                         DSP__CLAMP, DSP__CLAMP, rgba);
        out[0] = rgba[0]; out[1] = rgba[1]; out[2] = rgba[2];
    } else {
        out[0] = f->background_color.x; out[1] = f->background_color.y; out[2] = f->background_color.z;
    }
}

static uint8_t to_byte(float c)
{
    c = c > 0.0f ? (c < 1.0f ? c : 1.0f) : 0.0f;   /* NaN goes to 0 */
    return (uint8_t)(int)(c * 255.0f + 0.5f);
}

/* The colour of the surface at one pixel: shade of SPEC 6 and the logo alpha. */
static void surface(const dsp__frame *f, const float a[DSP__NATTR], float out[3], float *alpha)
{
    float env[3], logo[4];
    dsp__env_lookup(&f->env, v3(a[DSP__A_RX], a[DSP__A_RY], a[DSP__A_RZ]), env);
    dsp__sample_rgba(f->logo, a[DSP__A_U] * f->logo->width - 0.5f,
                     a[DSP__A_V] * f->logo->height - 0.5f, DSP__CLAMP, DSP__CLAMP, logo);
    float fr = a[DSP__A_F];
    const float mat[3] = {f->material.x, f->material.y, f->material.z};
    for (int c = 0; c < 3; c++) {
        float c1 = fr * mat[c] + (1.0f - fr) * env[c] * mat[c];
        out[c] = c1 + logo[c] * (0.5f * c1 - c1);
    }
    *alpha = logo[3];
}

void dsp__shade_tile(const dsp__frame *f, const dsp__verts *v, const uint32_t *idx,
                     const dsp__binjob *jobs, int tile, const dsp__vis *vis, uint8_t *rgba)
{
    int tx0 = (tile % f->tiles_x) * DSP__TILE, ty0 = (tile / f->tiles_x) * DSP__TILE;
    int tx1 = tx0 + DSP__TILE < f->width ? tx0 + DSP__TILE : f->width;
    int ty1 = ty0 + DSP__TILE < f->height ? ty0 + DSP__TILE : f->height;
    for (int py = ty0; py < ty1; py++) {
        uint8_t *dst = rgba + ((size_t)py * f->width + tx0) * 4;
        for (int px = tx0; px < tx1; px++, dst += 4) {
            int p = (py - ty0) * DSP__TILE + (px - tx0);
            float bg[3], col[3];
            background(f, px, py, bg);
            if (vis->job[p] == DSP__VIS_EMPTY) {
                col[0] = bg[0]; col[1] = bg[1]; col[2] = bg[2];
            } else {
                float a[DSP__NATTR], tri[3], alpha, s[3];
                for (int k = 0; k < DSP__NATTR; k++) {
                    dsp__tri_attr(v, idx, &jobs[vis->job[p]], vis->item[p], k, tri);
                    a[k] = dsp__interp(tri, vis->b1[p], vis->b2[p]);
                }
                surface(f, a, s, &alpha);
                for (int c = 0; c < 3; c++) col[c] = alpha * s[c] + (1.0f - alpha) * bg[c];
            }
            dst[0] = to_byte(col[0]);
            dst[1] = to_byte(col[1]);
            dst[2] = to_byte(col[2]);
            dst[3] = 255;
        }
    }
}
