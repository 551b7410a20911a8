/* sample.c - the out-of-line parts of sample.h: environment layouts, the
 * cube-map face selection (SPEC 7), the float wrappers for the tests. */
#include "sample/sample.h"

void dsp__sample_rgba(const dsp_image *img, float x, float y, dsp__wrap wx, dsp__wrap wy, float out[4])
{
    dsp__v4 v = dsp__sample(img, x, y, wx, wy);
    memcpy(out, &v, sizeof v);
}

float dsp__sample_channel_clamp(const dsp_image *img, int channel, float x, float y)
{
    return dsp__sample(img, x, y, DSP__CLAMP, DSP__CLAMP)[channel];
}

void dsp__env_lookup(const dsp__env *env, vec3 d, float out[3])
{
    dsp__v4 v = dsp__env_sample(env, d);
    out[0] = v[0]; out[1] = v[1]; out[2] = v[2];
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
    env->turned = 0;
    for (int i = 0; i < 3; i++)
        for (int j = 0; j < 3; j++) env->turned |= env->turn.m[i][j] != (i == j ? 1.0f : 0.0f);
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

/* OpenGL 4.6 table 8.19 on the left-handed direction c = (x, y, -z); ties
 * pick z, then y, then x; bilinear inside the face, clamped to its edge
 * (non-seamless). d is already turned by the yaw. */
dsp__v4 dsp__env_cube(const dsp__env *env, vec3 d)
{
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
    float s = (sc / ma + 1.0f) * 0.5f, t = (tc / ma + 1.0f) * 0.5f;
    int n = env->face;
    float x = s * (float)n - 0.5f, y = t * (float)n - 0.5f;
    dsp__v4 out;
    dsp__taps(env->img, env->origin[face][0], env->origin[face][1], n, n, &x, &y, 1, DSP__CLAMP, DSP__CLAMP, &out);
    return out;
}
