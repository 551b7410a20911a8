/* vertex_stage.c - the vertex stage of SPEC 5, once per grid vertex (never
 * per triangle): world position and normal, reflected view vector R, fresnel
 * F, clip-space position, outcode and the window position. Knows nothing of
 * triangles. Branch-free over structure-of-arrays, so it vectorizes across
 * vertices; built portable and for AVX2 + FMA like every kernel (kernels.h). */
#include <string.h>

#include "pipeline.h"

enum { CHUNK = 256 };

void DSP__KERNEL(dsp__vertex_stage)(dsp__verts *v, const dsp__grid *g, const dsp__frame *f, int begin, int end)
{
    /* Scalars only in the loop (no structs), so that it vectorizes. */
    float m[4][4], r[3][3];
    memcpy(m, f->view_proj.m, sizeof m);
    memcpy(r, f->model.m, sizeof r);
    const float ex = f->eye.x, ey = f->eye.y, ez = f->eye.z;
    const float gx = f->guard_x, gy = f->guard_y;
    const float hw = 0.5f * (float)f->width, hh = 0.5f * (float)f->height;
    const float *restrict px = g->pos[0], *restrict py = g->pos[1], *restrict pz = g->pos[2];
    const float *restrict nx = g->nrm[0], *restrict ny = g->nrm[1], *restrict nz = g->nrm[2];
    const float *restrict tu = g->uv[0], *restrict tv = g->uv[1];
    float *restrict qx = v->clip[0], *restrict qy = v->clip[1], *restrict qz = v->clip[2], *restrict qw = v->clip[3];
    uint16_t *restrict out = v->outcode;
    dsp__rvert *restrict rv = v->rv;
    for (int n0 = begin; n0 < end; n0 += CHUNK) {
        int n1 = n0 + CHUNK < end ? n0 + CHUNK : end;
        float xs[CHUNK];                       /* clamp(1 - c), for the fresnel pass */
        for (int n = n0; n < n1; n++) {
            /* Pw = M P, Nw = normalize(M N), V = normalize(eye - Pw) */
            float x = r[0][0] * px[n] + r[1][0] * py[n] + r[2][0] * pz[n];
            float y = r[0][1] * px[n] + r[1][1] * py[n] + r[2][1] * pz[n];
            float z = r[0][2] * px[n] + r[1][2] * py[n] + r[2][2] * pz[n];
            float a = r[0][0] * nx[n] + r[1][0] * ny[n] + r[2][0] * nz[n];
            float b = r[0][1] * nx[n] + r[1][1] * ny[n] + r[2][1] * nz[n];
            float c = r[0][2] * nx[n] + r[1][2] * ny[n] + r[2][2] * nz[n];
            float l2 = a * a + b * b + c * c;
            float k = l2 > 0.0f ? 1.0f / sqrtf(l2 > 0.0f ? l2 : 1.0f) : 0.0f;
            a *= k; b *= k; c *= k;
            float vx = ex - x, vy = ey - y, vz = ez - z;
            l2 = vx * vx + vy * vy + vz * vz;
            k = l2 > 0.0f ? 1.0f / sqrtf(l2 > 0.0f ? l2 : 1.0f) : 0.0f;
            vx *= k; vy *= k; vz *= k;
            /* c = N.V, R = 2 c N - V */
            float cv = a * vx + b * vy + c * vz;
            dsp__rvert *o = &rv[n];
            o->attr[DSP__A_RX] = 2.0f * cv * a - vx;
            o->attr[DSP__A_RY] = 2.0f * cv * b - vy;
            o->attr[DSP__A_RZ] = 2.0f * cv * c - vz;
            o->attr[DSP__A_U] = tu[n];
            o->attr[DSP__A_V] = tv[n];
            float t = 1.0f - cv;
            xs[n - n0] = t < 0.0f ? 0.0f : (t > 1.0f ? 1.0f : t);

            float cx = m[0][0] * x + m[1][0] * y + m[2][0] * z + m[3][0];
            float cy = m[0][1] * x + m[1][1] * y + m[2][1] * z + m[3][1];
            float cz = m[0][2] * x + m[1][2] * y + m[2][2] * z + m[3][2];
            float cw = m[0][3] * x + m[1][3] * y + m[2][3] * z + m[3][3];
            qx[n] = cx; qy[n] = cy; qz[n] = cz; qw[n] = cw;
            int oc = (cz < -cw) * DSP__OUT_NEAR | (cz > cw) * DSP__OUT_FAR |
                     (cx < -gx * cw) * DSP__OUT_GX0 | (cx > gx * cw) * DSP__OUT_GX1 |
                     (cy < -gy * cw) * DSP__OUT_GY0 | (cy > gy * cw) * DSP__OUT_GY1 |
                     (cx < -cw) * DSP__OUT_X0 | (cx > cw) * DSP__OUT_X1 |
                     (cy < -cw) * DSP__OUT_Y0 | (cy > cw) * DSP__OUT_Y1;
            out[n] = (uint16_t)oc;
            /* Window position; meaningless (but finite) for a vertex that
             * needs clipping, whose triangles are clipped in bin.c. */
            int clip = (oc & DSP__OUT_CLIP) != 0;
            float iw = 1.0f / (clip ? 1.0f : cw);
            float wx = clip ? 0.0f : (cx * iw + 1.0f) * hw, wy = clip ? 0.0f : (1.0f - cy * iw) * hh;
            o->iw = iw;
            o->wx = wx;
            o->wy = wy;
            o->sx = dsp__ifloor(wx * (float)DSP__SUBPIXEL + 0.5f);
            o->sy = dsp__ifloor(wy * (float)DSP__SUBPIXEL + 0.5f);
            o->z = (cz * iw + 1.0f) * 0.5f;
        }
        /* F = clamp(bias + scale (1 - c)^power); 0^power = 0 for power > 0. */
        const float bias = f->fresnel_bias, scale = f->fresnel_scale, power = f->fresnel_power;
        float fr[CHUNK];
        if (power == 2.0f) {
            for (int k = 0; k < n1 - n0; k++) fr[k] = xs[k] * xs[k];
        } else if (power == 1.0f) {
            for (int k = 0; k < n1 - n0; k++) fr[k] = xs[k];
        } else {
            for (int k = 0; k < n1 - n0; k++) fr[k] = xs[k] > 0.0f ? powf(xs[k], power) : 0.0f;
        }
        for (int k = 0; k < n1 - n0; k++) {
            float F = bias + scale * fr[k];
            rv[n0 + k].attr[DSP__A_F] = F < 0.0f ? 0.0f : (F > 1.0f ? 1.0f : F);
        }
    }
}
