/* texture.c - bilinear sampling and environment lookups (SPEC 6, 7).
 * Does not know about the pipeline: every function takes an image and a
 * coordinate and returns colour. */
#include "shade/texture.h"

static int wrap_index(int i, int n, dsp__wrap w)
{
    if (w == DSP__REPEAT) {
        i %= n;
        return i < 0 ? i + n : i;
    }
    return i < 0 ? 0 : (i >= n ? n - 1 : i);
}

/* Splits a texel coordinate into its lower texel and weight; coordinates far
 * outside the image are pulled in first so that the int conversion is safe. */
static int split(float x, int n, dsp__wrap w, float *frac)
{
    if (!(x == x)) x = 0.0f;                     /* NaN */
    if (w == DSP__CLAMP) {
        if (x < -1.0f) x = -1.0f;
        if (x > (float)n) x = (float)n;
    } else if (x < -1e6f || x > 1e6f) {
        x = fmodf(x, (float)n);
    }
    float f = floorf(x);
    *frac = x - f;
    return (int)f;
}

/* Bilinear over channels [c0, c0+nc) of the w x h rectangle at (ox, oy). */
static void bilinear_rect(const dsp_image *img, int ox, int oy, int w, int h, float x, float y,
                          dsp__wrap wx, dsp__wrap wy, int c0, int nc, float *out)
{
    float fx, fy;
    int x0 = split(x, w, wx, &fx), y0 = split(y, h, wy, &fy);
    int xa = (wrap_index(x0, w, wx) + ox) * 4 + c0, xb = (wrap_index(x0 + 1, w, wx) + ox) * 4 + c0;
    const float *r0 = img->rgba + (size_t)(wrap_index(y0, h, wy) + oy) * img->width * 4;
    const float *r1 = img->rgba + (size_t)(wrap_index(y0 + 1, h, wy) + oy) * img->width * 4;
    for (int c = 0; c < nc; c++) {
        float top = r0[xa + c] + (r0[xb + c] - r0[xa + c]) * fx;
        float bot = r1[xa + c] + (r1[xb + c] - r1[xa + c]) * fx;
        out[c] = top + (bot - top) * fy;
    }
}

void dsp__sample_rgba(const dsp_image *img, float x, float y, dsp__wrap wx, dsp__wrap wy,
                      float out[4])
{
    bilinear_rect(img, 0, 0, img->width, img->height, x, y, wx, wy, 0, 4, out);
}

float dsp__sample_channel_clamp(const dsp_image *img, int channel, float x, float y)
{
    float v;
    bilinear_rect(img, 0, 0, img->width, img->height, x, y, DSP__CLAMP, DSP__CLAMP, channel, 1, &v);
    return v;
}

dsp__env_layout dsp__env_layout_of(int w, int h)
{
    if ((long)w * 6 == h) return DSP__ENV_STRIP;
    if ((long)w * 3 == (long)h * 4) return DSP__ENV_CROSS;
    return DSP__ENV_EQUIRECT;
}

void dsp__env_init(dsp__env *env, const dsp_image *img, float yaw_deg)
{
    env->img = img;
    env->layout = dsp__env_layout_of(img->width, img->height);
    env->turn = dsp__env_rotation(yaw_deg);
    if (env->layout == DSP__ENV_STRIP) {
        env->face = img->width;
        for (int f = 0; f < 6; f++) { env->origin[f][0] = 0; env->origin[f][1] = f * env->face; }
    } else if (env->layout == DSP__ENV_CROSS) {
        /* Row 1 holds -X +Z +X -Z; +Y above and -Y below column 1. */
        static const int cell[6][2] = {{2, 1}, {0, 1}, {1, 0}, {1, 2}, {1, 1}, {3, 1}};
        env->face = img->width / 4;
        for (int f = 0; f < 6; f++) {
            env->origin[f][0] = cell[f][0] * env->face;
            env->origin[f][1] = cell[f][1] * env->face;
        }
    } else {
        env->face = 0;
    }
}

void dsp__env_lookup(const dsp__env *env, vec3 d, float out[3])
{
    d = mat3_mul(&env->turn, d);
    if (env->layout == DSP__ENV_EQUIRECT) {
        vec3 n = v3_normalize(d);
        float y = n.y < -1.0f ? -1.0f : (n.y > 1.0f ? 1.0f : n.y);
        /* SPEC: atan2(0, 0) = 0 (IEEE would give pi for atan2(0, -0)). */
        float s = 0.5f + (n.x == 0.0f && n.z == 0.0f ? 0.0f : atan2f(n.x, -n.z)) * (0.5f / DSP_PI);
        float t = acosf(y) * (1.0f / DSP_PI);
        bilinear_rect(env->img, 0, 0, env->img->width, env->img->height,
                      s * env->img->width - 0.5f, t * env->img->height - 0.5f,
                      DSP__REPEAT, DSP__CLAMP, 0, 3, out);
        return;
    }
    /* OpenGL 4.6 table 8.19 on the left-handed direction c = (x, y, -z);
     * ties pick z, then y, then x. */
    float cx = d.x, cy = d.y, cz = -d.z;
    float ax = fabsf(cx), ay = fabsf(cy), az = fabsf(cz);
    int face;
    float sc, tc, ma;
    if (az >= ay && az >= ax) {
        face = cz >= 0 ? 4 : 5; ma = az; sc = cz >= 0 ? cx : -cx; tc = -cy;
    } else if (ay >= ax) {
        face = cy >= 0 ? 2 : 3; ma = ay; sc = cx; tc = cy >= 0 ? cz : -cz;
    } else {
        face = cx >= 0 ? 0 : 1; ma = ax; sc = cx >= 0 ? -cz : cz; tc = -cy;
    }
    if (!(ma > 0.0f)) { face = 4; ma = 1.0f; sc = 0.0f; tc = 0.0f; }
    /* Bilinear inside the face, clamped to its edge (non-seamless). */
    float s = (sc / ma + 1.0f) * 0.5f, t = (tc / ma + 1.0f) * 0.5f;
    bilinear_rect(env->img, env->origin[face][0], env->origin[face][1], env->face, env->face,
                  s * env->face - 0.5f, t * env->face - 0.5f, DSP__CLAMP, DSP__CLAMP, 0, 3, out);
}
