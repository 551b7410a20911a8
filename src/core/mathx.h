/* mathx.h - small vector and matrix helpers shared by the pipeline stages.
 *
 * Column-vector convention: a mat4 m maps p to m * p; m.m[col][row] storage
 * like OpenGL. Everything here is float: SPEC 6 asks for at least 16-bit float
 * precision until the final rounding, and float is what a GL 3.3 driver uses.
 */
#ifndef DSP_MATHX_H
#define DSP_MATHX_H

#include <math.h>
#include <stdint.h>

#include "displace.h"

#define DSP_PI 3.14159265358979323846f

typedef dsp_vec3 vec3;
typedef struct mat3 { float m[3][3]; } mat3;  /* m[col][row] */
typedef struct mat4 { float m[4][4]; } mat4;  /* m[col][row] */

/* floor for |x| < 2^31, vectorizable without SSE4.1. */
static inline int32_t dsp__ifloor(float x)
{
    int32_t i = (int32_t)x;
    return i - ((float)i > x);
}

static inline vec3 v3(float x, float y, float z) { vec3 r = {x, y, z}; return r; }
static inline vec3 v3_add(vec3 a, vec3 b) { return v3(a.x + b.x, a.y + b.y, a.z + b.z); }
static inline vec3 v3_sub(vec3 a, vec3 b) { return v3(a.x - b.x, a.y - b.y, a.z - b.z); }
static inline vec3 v3_scale(vec3 a, float s) { return v3(a.x * s, a.y * s, a.z * s); }
static inline float v3_dot(vec3 a, vec3 b) { return a.x * b.x + a.y * b.y + a.z * b.z; }
static inline vec3 v3_cross(vec3 a, vec3 b)
{
    return v3(a.y * b.z - a.z * b.y, a.z * b.x - a.x * b.z, a.x * b.y - a.y * b.x);
}
static inline float v3_len(vec3 a) { return sqrtf(v3_dot(a, a)); }
static inline vec3 v3_normalize(vec3 a)
{
    float l = v3_len(a);
    return l > 0.0f ? v3_scale(a, 1.0f / l) : a;
}

static inline vec3 mat3_mul(const mat3 *m, vec3 v)
{
    return v3(m->m[0][0] * v.x + m->m[1][0] * v.y + m->m[2][0] * v.z,
              m->m[0][1] * v.x + m->m[1][1] * v.y + m->m[2][1] * v.z,
              m->m[0][2] * v.x + m->m[1][2] * v.y + m->m[2][2] * v.z);
}

/* SPEC 2: M = Rz(roll) * Ry(yaw) * Rx(pitch), degrees, right-hand rule. */
mat3 dsp__model_rotation(float pitch_deg, float yaw_deg, float roll_deg);
/* SPEC 7: Ry(-yaw), the environment turn applied to a lookup direction. */
mat3 dsp__env_rotation(float yaw_deg);
mat3 dsp__mat3_mul(const mat3 *a, const mat3 *b);

/* gluLookAt / gluPerspective, as OpenGL defines them. */
mat4 dsp__look_at(vec3 eye, vec3 target, vec3 up);
mat4 dsp__perspective(float fovy_deg, float aspect, float near_plane, float far_plane);
mat4 dsp__mat4_mul(const mat4 *a, const mat4 *b);

/* SPEC 1: the height of an RGBA texel is its luma, in float, the one
 * formula every reader of a height map uses (the grid, dsp_image_to_height,
 * the PNG decoder's height rows), so each gives the same floats. */
/* SPEC 1's luma; a grey pixel's is its grey exactly (the weights' float
 * sum is not 1 to the last bit), as a 16-bit grey map held in its samples
 * gives it (core/heights.h). */
static inline float dsp__luma(const float *rgba)
{
    float r = rgba[0], g = rgba[1], b = rgba[2];
    return r == g && g == b ? r : 0.2126f * r + 0.7152f * g + 0.0722f * b;
}

#endif
