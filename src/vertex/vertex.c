/* vertex.c - the vertex stage of SPEC 5, once per grid vertex (never per
 * triangle): world position and normal, reflected view vector R, fresnel F,
 * clip-space position, outcode and, for vertices inside the clip volume, the
 * snapped window position. Knows nothing of triangles. */
#include <stdlib.h>
#include <string.h>

#include "pipeline.h"

int dsp__verts_reserve(dsp__verts *v, int n)
{
    if (v->cap >= n) return 1;
    dsp__verts_free(v);
    int ok = 1;
    for (int k = 0; k < 4; k++) ok &= (v->clip[k] = malloc((size_t)n * sizeof(float))) != NULL;
    ok &= (v->sx = malloc((size_t)n * sizeof(int32_t))) != NULL;
    ok &= (v->sy = malloc((size_t)n * sizeof(int32_t))) != NULL;
    ok &= (v->wx = malloc((size_t)n * sizeof(float))) != NULL;
    ok &= (v->wy = malloc((size_t)n * sizeof(float))) != NULL;
    ok &= (v->sz = malloc((size_t)n * sizeof(float))) != NULL;
    ok &= (v->iw = malloc((size_t)n * sizeof(float))) != NULL;
    ok &= (v->outcode = malloc((size_t)n * sizeof(uint16_t))) != NULL;
    for (int k = 0; k < DSP__A_U; k++) ok &= (v->attr[k] = malloc((size_t)n * sizeof(float))) != NULL;
    if (!ok) { dsp__verts_free(v); return 0; }
    v->cap = n;
    return 1;
}

void dsp__verts_free(dsp__verts *v)
{
    for (int k = 0; k < 4; k++) free(v->clip[k]);
    free(v->sx); free(v->sy); free(v->wx); free(v->wy); free(v->sz); free(v->iw); free(v->outcode);
    for (int k = 0; k < DSP__A_U; k++) free(v->attr[k]);   /* u, v belong to the grid */
    memset(v, 0, sizeof *v);
}

static float fresnel(const dsp__frame *f, float c)
{
    float x = 1.0f - c;
    x = x < 0.0f ? 0.0f : (x > 1.0f ? 1.0f : x);
    float p = x > 0.0f ? powf(x, f->fresnel_power) : 0.0f;   /* 0^power = 0 */
    float r = f->fresnel_bias + f->fresnel_scale * p;
    return r < 0.0f ? 0.0f : (r > 1.0f ? 1.0f : r);
}

void dsp__vertex_stage(dsp__verts *v, const dsp__grid *g, const dsp__frame *f, int begin, int end)
{
    const mat4 *m = &f->view_proj;
    for (int n = begin; n < end; n++) {
        vec3 p = mat3_mul(&f->model, v3(g->pos[0][n], g->pos[1][n], g->pos[2][n]));
        vec3 nw = v3_normalize(mat3_mul(&f->model, v3(g->nrm[0][n], g->nrm[1][n], g->nrm[2][n])));
        vec3 view = v3_normalize(v3_sub(f->eye, p));
        float c = v3_dot(nw, view);
        vec3 r = v3_sub(v3_scale(nw, 2.0f * c), view);
        v->attr[DSP__A_RX][n] = r.x;
        v->attr[DSP__A_RY][n] = r.y;
        v->attr[DSP__A_RZ][n] = r.z;
        v->attr[DSP__A_F][n] = fresnel(f, c);

        float cx = m->m[0][0] * p.x + m->m[1][0] * p.y + m->m[2][0] * p.z + m->m[3][0];
        float cy = m->m[0][1] * p.x + m->m[1][1] * p.y + m->m[2][1] * p.z + m->m[3][1];
        float cz = m->m[0][2] * p.x + m->m[1][2] * p.y + m->m[2][2] * p.z + m->m[3][2];
        float cw = m->m[0][3] * p.x + m->m[1][3] * p.y + m->m[2][3] * p.z + m->m[3][3];
        v->clip[0][n] = cx; v->clip[1][n] = cy; v->clip[2][n] = cz; v->clip[3][n] = cw;
        unsigned oc = 0;
        if (cz < -cw) oc |= DSP__OUT_NEAR;
        if (cz > cw) oc |= DSP__OUT_FAR;
        if (cx < -f->guard_x * cw) oc |= DSP__OUT_GX0;
        if (cx > f->guard_x * cw) oc |= DSP__OUT_GX1;
        if (cy < -f->guard_y * cw) oc |= DSP__OUT_GY0;
        if (cy > f->guard_y * cw) oc |= DSP__OUT_GY1;
        if (cx < -cw) oc |= DSP__OUT_X0;
        if (cx > cw) oc |= DSP__OUT_X1;
        if (cy < -cw) oc |= DSP__OUT_Y0;
        if (cy > cw) oc |= DSP__OUT_Y1;
        v->outcode[n] = (uint16_t)oc;
        if (!(oc & DSP__OUT_CLIP))
            dsp__to_window(f, cx, cy, cz, cw, &v->sx[n], &v->sy[n], &v->wx[n], &v->wy[n], &v->sz[n], &v->iw[n]);
    }
}
