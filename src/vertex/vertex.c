/* vertex.c - the vertex stage's output buffers; the stage itself is the
 * kernel in vertex_stage.c. */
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
