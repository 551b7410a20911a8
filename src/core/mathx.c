/* mathx.c - rotations, look-at and perspective matrices (SPEC 2 and 4). */
#include "mathx.h"

static float rad(float deg) { return deg * (DSP_PI / 180.0f); }

static mat3 rot_axis(int axis, float deg)
{
    float c = cosf(rad(deg)), s = sinf(rad(deg));
    mat3 r = {{{1, 0, 0}, {0, 1, 0}, {0, 0, 1}}};
    int a = (axis + 1) % 3, b = (axis + 2) % 3;   /* the plane turned: a -> b */
    r.m[a][a] = c;  r.m[a][b] = s;                 /* column a = image of e_a */
    r.m[b][a] = -s; r.m[b][b] = c;
    return r;
}

mat3 dsp__mat3_mul(const mat3 *a, const mat3 *b)
{
    mat3 r;
    for (int c = 0; c < 3; c++)
        for (int row = 0; row < 3; row++)
            r.m[c][row] = a->m[0][row] * b->m[c][0] + a->m[1][row] * b->m[c][1] +
                          a->m[2][row] * b->m[c][2];
    return r;
}

mat3 dsp__model_rotation(float pitch_deg, float yaw_deg, float roll_deg)
{
    mat3 rx = rot_axis(0, pitch_deg), ry = rot_axis(1, yaw_deg), rz = rot_axis(2, roll_deg);
    mat3 zy = dsp__mat3_mul(&rz, &ry);
    return dsp__mat3_mul(&zy, &rx);
}

mat3 dsp__env_rotation(float yaw_deg) { return rot_axis(1, -yaw_deg); }

mat4 dsp__mat4_mul(const mat4 *a, const mat4 *b)
{
    mat4 r;
    for (int c = 0; c < 4; c++)
        for (int row = 0; row < 4; row++) {
            float s = 0.0f;
            for (int k = 0; k < 4; k++) s += a->m[k][row] * b->m[c][k];
            r.m[c][row] = s;
        }
    return r;
}

mat4 dsp__look_at(vec3 eye, vec3 target, vec3 up)
{
    vec3 f = v3_normalize(v3_sub(target, eye));
    vec3 s = v3_normalize(v3_cross(f, up));
    vec3 u = v3_cross(s, f);
    mat4 m = {{{s.x, u.x, -f.x, 0}, {s.y, u.y, -f.y, 0}, {s.z, u.z, -f.z, 0},
               {-v3_dot(s, eye), -v3_dot(u, eye), v3_dot(f, eye), 1}}};
    return m;
}

mat4 dsp__perspective(float fovy_deg, float aspect, float n, float f)
{
    float t = 1.0f / tanf(rad(fovy_deg) * 0.5f);
    mat4 m = {{{t / aspect, 0, 0, 0}, {0, t, 0, 0}, {0, 0, (f + n) / (n - f), -1},
               {0, 0, 2.0f * f * n / (n - f), 0}}};
    return m;
}
