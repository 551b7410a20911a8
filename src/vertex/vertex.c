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
    ok &= (v->code = malloc((size_t)n * sizeof *v->code)) != NULL;
    /* on cache lines; aligned_alloc wants a multiple of the alignment */
    ok &= (v->rv = aligned_alloc(64, ((size_t)n * sizeof(dsp__rvert) + 63) & ~(size_t)63)) != NULL;
    ok &= (v->clip = malloc((size_t)n * sizeof *v->clip)) != NULL;
    if (!ok) { dsp__verts_free(v); return 0; }
    v->cap = n;
    return 1;
}

void dsp__verts_free(dsp__verts *v)
{
    free(v->code);
    free(v->rv);
    free(v->clip);
    memset(v, 0, sizeof *v);
}
