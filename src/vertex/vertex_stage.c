/* vertex_stage.c - the vertex stage of SPEC 5, once per grid vertex (never
 * per triangle): world position and normal, reflected view vector R, fresnel
 * F, clip-space position, outcode and tile code, the window position. Knows nothing of
 * triangles. Branch-free over structure-of-arrays, so it vectorizes across
 * vertices; built portable and for AVX2 + FMA like every kernel (pipeline.h). */
#include <stddef.h>
#include <string.h>

#include "core/simd.h"
#include "pipeline.h"

enum { CHUNK = 256 };

/* The fields of dsp__rvert in memory order, 4-byte each, no padding. */
_Static_assert(sizeof(dsp__rvert) == 32 && offsetof(dsp__rvert, attr) == 16, "dsp__rvert is 8 packed 4-byte fields");

_Static_assert((uint64_t)(DSP_MAX_OUTPUT_SIDE / DSP__TILE + 1) * (DSP_MAX_OUTPUT_SIDE / DSP__TILE + 1) <
                   (1ull << (32 - DSP__CODE_TILE_SHIFT)),
               "tile codes fit above the outcode bits");

static inline v4f load4(const void *p)
{
    v4f x;
    memcpy(&x, p, sizeof x);
    return x;
}

/* Records o[0..3] from entries k..k+3 of the 8 field arrays. */
static inline void store_records4(dsp__rvert *o, const float *const fields[8], int k)
{
    for (int q = 0; q < 2; q++) {
        v4f a = load4(fields[4 * q] + k), b = load4(fields[4 * q + 1] + k);
        v4f c = load4(fields[4 * q + 2] + k), d = load4(fields[4 * q + 3] + k);
        v4f t0 = __builtin_shufflevector(a, b, 0, 4, 1, 5), t1 = __builtin_shufflevector(a, b, 2, 6, 3, 7);
        v4f t2 = __builtin_shufflevector(c, d, 0, 4, 1, 5), t3 = __builtin_shufflevector(c, d, 2, 6, 3, 7);
        v4f r[4] = {__builtin_shufflevector(t0, t2, 0, 1, 4, 5), __builtin_shufflevector(t0, t2, 2, 3, 6, 7),
                    __builtin_shufflevector(t1, t3, 0, 1, 4, 5), __builtin_shufflevector(t1, t3, 2, 3, 6, 7)};
        for (int i = 0; i < 4; i++) memcpy((char *)&o[i] + 16 * q, &r[i], 16);
    }
}

void DSP__KERNEL(dsp__vertex_stage)(dsp__verts *v, const dsp__surface *g, const dsp__frame *f, int begin, int end)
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
    uint32_t *restrict out = v->code;
    const int tiles_x = f->tiles_x, tiles_y = f->tiles_y;
    dsp__rvert *restrict rv = v->rv;
    for (int n0 = begin; n0 < end; n0 += CHUNK) {
        const int cnt = n0 + CHUNK < end ? CHUNK : end - n0;
        /* Vertex math into chunk-sized local arrays, one vectorized loop
         * (GCC checks aliasing only for restrict parameters, not these
         * restrict locals, and gives up on a loop storing to them; and it
         * turns some selects here into branches); the outputs are filled
         * afterwards. */
        float Rx[CHUNK], Ry[CHUNK], Rz[CHUNK], xs[CHUNK], W[4][CHUNK], iws[CHUNK], C[4][CHUNK];
        int32_t sx[CHUNK], sy[CHUNK];
        for (int k = 0; k < cnt; k++) {
            const int n = n0 + k;
            /* Pw = M P, Nw = normalize(M N), V = normalize(eye - Pw) */
            float x = r[0][0] * px[n] + r[1][0] * py[n] + r[2][0] * pz[n];
            float y = r[0][1] * px[n] + r[1][1] * py[n] + r[2][1] * pz[n];
            float z = r[0][2] * px[n] + r[1][2] * py[n] + r[2][2] * pz[n];
            float a = r[0][0] * nx[n] + r[1][0] * ny[n] + r[2][0] * nz[n];
            float b = r[0][1] * nx[n] + r[1][1] * ny[n] + r[2][1] * nz[n];
            float c = r[0][2] * nx[n] + r[1][2] * ny[n] + r[2][2] * nz[n];
            float l2 = a * a + b * b + c * c;
            float kk = 1.0f / sqrtf(l2 > 0.0f ? l2 : 1.0f);
            kk = l2 > 0.0f ? kk : 0.0f;
            a *= kk; b *= kk; c *= kk;
            float vx = ex - x, vy = ey - y, vz = ez - z;
            l2 = vx * vx + vy * vy + vz * vz;
            kk = 1.0f / sqrtf(l2 > 0.0f ? l2 : 1.0f);
            kk = l2 > 0.0f ? kk : 0.0f;
            vx *= kk; vy *= kk; vz *= kk;
            /* c = N.V, R = 2 c N - V */
            float cv = a * vx + b * vy + c * vz;
            Rx[k] = 2.0f * cv * a - vx;
            Ry[k] = 2.0f * cv * b - vy;
            Rz[k] = 2.0f * cv * c - vz;
            float t = 1.0f - cv;
            t = t > 0.0f ? t : 0.0f;
            xs[k] = t < 1.0f ? t : 1.0f;

            float cx = m[0][0] * x + m[1][0] * y + m[2][0] * z + m[3][0];
            float cy = m[0][1] * x + m[1][1] * y + m[2][1] * z + m[3][1];
            float cz = m[0][2] * x + m[1][2] * y + m[2][2] * z + m[3][2];
            float cw = m[0][3] * x + m[1][3] * y + m[2][3] * z + m[3][3];
            C[0][k] = cx; C[1][k] = cy; C[2][k] = cz; C[3][k] = cw;
            /* Window position; meaningless (but finite) for a vertex that
             * needs clipping, whose triangles are clipped in bin.c. */
            int clip = (cz < -cw) | (cz > cw) | (cx < -gx * cw) | (cx > gx * cw) | (cy < -gy * cw) | (cy > gy * cw);
            float iw = 1.0f / cw;
            iw = clip ? 1.0f : iw;
            float wx = (cx * iw + 1.0f) * hw, wy = (1.0f - cy * iw) * hh;
            const float keep = (float)!clip;    /* a product, not a select: see above */
            wx *= keep;
            wy *= keep;
            iws[k] = iw;
            W[0][k] = wx;
            W[1][k] = wy;
            W[2][k] = (cz * iw + 1.0f) * 0.5f;
            sx[k] = dsp__snap(wx);   /* for the tile code */
            sy[k] = dsp__snap(wy);
        }
        /* F = clamp(bias + scale (1 - c)^power); 0^power = 0 for power > 0. */
        const float bias = f->fresnel_bias, scale = f->fresnel_scale, power = f->fresnel_power;
        float *fr = W[3];
        if (power == 2.0f) {
            for (int k = 0; k < cnt; k++) fr[k] = xs[k] * xs[k];
        } else if (power == 1.0f) {
            for (int k = 0; k < cnt; k++) fr[k] = xs[k];
        } else {
            for (int k = 0; k < cnt; k++) fr[k] = xs[k] > 0.0f ? powf(xs[k], power) : 0.0f;
        }
        for (int k = 0; k < cnt; k++) {
            float F = bias + scale * fr[k];
            F = F > 0.0f ? F : 0.0f;
            fr[k] = F < 1.0f ? F : 1.0f;
        }
        uint32_t clips = 0;
        for (int k = 0; k < cnt; k++) {
            float cx = C[0][k], cy = C[1][k], cz = C[2][k], cw = C[3][k];
            uint32_t o = (uint32_t)((cz < -cw) * DSP__OUT_NEAR | (cz > cw) * DSP__OUT_FAR |
                                    (cx < -gx * cw) * DSP__OUT_GX0 | (cx > gx * cw) * DSP__OUT_GX1 |
                                    (cy < -gy * cw) * DSP__OUT_GY0 | (cy > gy * cw) * DSP__OUT_GY1 |
                                    (cx < -cw) * DSP__OUT_X0 | (cx > cw) * DSP__OUT_X1 |
                                    (cy < -cw) * DSP__OUT_Y0 | (cy > cw) * DSP__OUT_Y1);
            const int tx = sx[k] >> (DSP__SUBPIXEL_BITS + DSP__TILE_SHIFT);   /* floor */
            const int ty = sy[k] >> (DSP__SUBPIXEL_BITS + DSP__TILE_SHIFT);
            const int in = !(o & DSP__OUT_CLIP) & (tx >= 0) & (ty >= 0) & (tx < tiles_x) & (ty < tiles_y);
            out[n0 + k] = o | (uint32_t)(in * (ty * tiles_x + tx + 1)) << DSP__CODE_TILE_SHIFT;
            clips |= o & DSP__OUT_CLIP;
        }
        if (clips)   /* rare: positions for bin.c's clipper */
            for (int k = 0; k < cnt; k++)
                if (out[n0 + k] & DSP__OUT_CLIP)
                    for (int c = 0; c < 4; c++) v->clip[n0 + k][c] = C[c][k];
        /* Vertex records as 4 x 4 transposes: 16-byte stores, where field
         * by field they were 8 scalar stores a vertex. */
        const float *const fields[8] = {W[0], W[1], W[2], iws, Rx, Ry, Rz, fr};
        int k = 0;
        for (; k + 4 <= cnt; k += 4) store_records4(&rv[n0 + k], fields, k);
        for (; k < cnt; k++) {
            float rec[8];
            for (int q = 0; q < 8; q++) rec[q] = fields[q][k];
            memcpy(&rv[n0 + k], rec, sizeof rec);
        }
    }
}
