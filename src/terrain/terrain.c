/* terrain.c - dsp__terrain_build(): the front of the height-field
 * triangulator (terrain.h): checks the arguments, triangulates grids of
 * SPLIT_POINTS or more as two halves at once, and runs the build of tin.c
 * this CPU takes. */
#include <math.h>
#include <pthread.h>
#include <stdlib.h>
#include <string.h>

#include "pipeline.h"
#include "core/limits.h"
#include "terrain/terrain.h"

/* ---- two halves at once ---- */

/* Grids of at least this many points with a bound and no budget are
 * triangulated as two halves with locked borders, one on a second thread:
 * the same mesh for any thread count, 0.1% more triangles than in one
 * piece (measured on the GEBCO map at E 0.001 to 0.03), half the wall time. */
#define SPLIT_POINTS (1u << 18)

typedef struct half_job {
    dsp__terrain_desc d;
    dsp__terrain out;
    dsp_result r;
    char err[128];
} half_job;

static void *half_run(void *p)
{
    half_job *j = p;
    j->r = dsp__terrain_build(&j->d, &j->out, j->err, sizeof j->err);
    return NULL;
}

/* Joins the halves: b's vertices on the shared line are a's. */
static int join(const dsp__terrain *a, const dsp__terrain *b, int along_x, uint32_t cut, uint32_t nline,
                dsp__terrain *out)
{
    uint32_t *line = dsp__malloc_big(sizeof(uint32_t) * nline), *remap = dsp__malloc_big(sizeof(uint32_t) * (b->nverts ? b->nverts : 1));
    out->xy = dsp__malloc_big(sizeof(uint32_t) * 2 * ((uint64_t)a->nverts + b->nverts));
    out->idx = dsp__malloc_big(sizeof(uint32_t) * 3 * ((uint64_t)a->ntris + b->ntris));
    if (!line || !remap || !out->xy || !out->idx) { free(line); free(remap); return 0; }
    memcpy(out->xy, a->xy, sizeof(uint32_t) * 2 * a->nverts);
    memcpy(out->idx, a->idx, sizeof(uint32_t) * 3 * a->ntris);
    int c = along_x ? 0 : 1;                     /* the coordinate b is offset in */
    for (uint32_t k = 0; k < a->nverts; k++)
        if (a->xy[2 * k + c] == cut) line[a->xy[2 * k + 1 - c]] = k;
    uint32_t nv = a->nverts;
    for (uint32_t k = 0; k < b->nverts; k++) {
        if (b->xy[2 * k + c] == 0) { remap[k] = line[b->xy[2 * k + 1 - c]]; continue; }
        out->xy[2 * nv + c] = b->xy[2 * k + c] + cut;
        out->xy[2 * nv + 1 - c] = b->xy[2 * k + 1 - c];
        remap[k] = nv++;
    }
    for (uint64_t k = 0; k < 3 * (uint64_t)b->ntris; k++) out->idx[3 * (uint64_t)a->ntris + k] = remap[b->idx[k]];
    out->nverts = nv;
    out->ntris = a->ntris + b->ntris;
    out->max_error = fmax(a->max_error, b->max_error);
    free(line);
    free(remap);
    return 1;
}

static dsp_result build_halves(const dsp__terrain_desc *d, dsp__terrain *out, char *err, size_t n)
{
    int along_x = d->nx >= d->ny, len = along_x ? d->nx : d->ny, cut = (len - 1) / 2;
    half_job j[2] = {{.d = *d}, {.d = *d}};
    for (int k = 0; k < 2; k++) {
        j[k].d.lock_border = 1;
        int from = k ? cut : 0, size = k ? len - cut : cut + 1;
        j[k].d.h = along_x ? dsp__heights_shift(d->h, from, 0) : dsp__heights_shift(d->h, 0, from);
        if (along_x) j[k].d.nx = size;
        else j[k].d.ny = size;
    }
    j[1].d.progress = NULL;
    pthread_t th;
    int threaded = pthread_create(&th, NULL, half_run, &j[1]) == 0;
    half_run(&j[0]);
    if (threaded) pthread_join(th, NULL);
    else half_run(&j[1]);
    dsp_result r = j[0].r != DSP_OK ? j[0].r : j[1].r;
    if (r != DSP_OK) dsp__fail(err, n, r, "%s", j[0].r != DSP_OK ? j[0].err : j[1].err);
    else if (!join(&j[0].out, &j[1].out, along_x, (uint32_t)cut, (uint32_t)(along_x ? d->ny : d->nx), out))
        r = dsp__fail(err, n, DSP_ERR_NOMEM, "terrain: out of memory (or over --max-memory)");
    dsp__terrain_free(&j[0].out);
    dsp__terrain_free(&j[1].out);
    if (r != DSP_OK) dsp__terrain_free(out);
    return r;
}

dsp_result dsp__terrain_build(const dsp__terrain_desc *d, dsp__terrain *out, char *err, size_t n)
{
    memset(out, 0, sizeof *out);
    if (d->nx < 2 || d->ny < 2 || d->nx > DSP__TERRAIN_MAX_SIDE || d->ny > DSP__TERRAIN_MAX_SIDE)
        return dsp__fail(err, n, DSP_ERR_INVALID_ARG, "terrain: %dx%d points is outside 2x2 .. %dx%d", d->nx, d->ny,
                         DSP__TERRAIN_MAX_SIDE, DSP__TERRAIN_MAX_SIDE);
    if (!(d->max_error > 0) && !d->max_triangles && !d->max_vertices)
        return dsp__fail(err, n, DSP_ERR_INVALID_ARG, "terrain: needs an error bound or a budget");
    if (d->lock_border && !(d->max_error > 0))
        return dsp__fail(err, n, DSP_ERR_INVALID_ARG, "terrain: locked borders need an error bound");
    int budget = d->max_triangles || d->max_vertices;
    /* (not for --delaunay: two halves joined along a locked seam are not one
     * Delaunay triangulation) */
    if (!d->lock_border && !budget && !d->delaunay && (uint64_t)d->nx * (uint64_t)d->ny >= SPLIT_POINTS)
        return build_halves(d, out, err, n);
    if (dsp__kernels_select()->terrain_tin(d, out) != DSP_OK)
        return dsp__fail(err, n, DSP_ERR_NOMEM, "terrain: out of memory (or over --max-memory)");
    return DSP_OK;
}

void dsp__terrain_free(dsp__terrain *t)
{
    free(t->xy);
    free(t->idx);
    memset(t, 0, sizeof *t);
}
