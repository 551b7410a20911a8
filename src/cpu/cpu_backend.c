/* cpu_backend.c - the CPU backend behind dsp_renderer (render.c): the
 * thread pool, the stage buffers and their caches (the displaced grid, the
 * vertices, the bins, the visibility buffers, the mask classes) and the
 * tile order; dsp__cpu_render() runs the stages in order, each split over
 * the pool: displace (only when the geometry changed) -> vertex -> bin ->
 * raster + shade per tile -> SPEC 10's resolve (when the tiles could not).
 * It holds no rendering math of its own: the stages do. */
#include <stdlib.h>
#include <string.h>
#include <time.h>

#include "core/pool.h"
#include "cpu/cpu_backend.h"

struct dsp__cpu {
    dsp__pool *pool;
    dsp__surface surface;
    dsp__verts verts;
    dsp__binjob *jobs;
    int njobs;
    dsp__vis *vis;                 /* one per thread */
    int *split;                    /* threads + 1 task bounds for dsp__pool_run_owned */
    int *tile_order, *tile_first;  /* tiles by owning worker (see dsp__cpu_render), and where each worker's start */
    int tile_cap;
    dsp__mask mask;                /* of the last logo */
    uint8_t *tri_class;            /* per triangle, */
    uint32_t class_cap;
    dsp__mask_key classes_for;     /* made for these */
    const dsp__kernels *kernels;
};

dsp_result dsp__cpu_create(int threads, dsp__cpu **out)
{
    *out = NULL;
    dsp__cpu *r = calloc(1, sizeof *r);
    if (!r) return DSP_ERR_NOMEM;
    r->njobs = threads;
    r->kernels = dsp__kernels_select();
    r->pool = dsp__pool_create(threads);
    r->jobs = calloc((size_t)r->njobs, sizeof *r->jobs);
    r->vis = calloc((size_t)threads, sizeof *r->vis);   /* the padding stays defined */
    r->split = malloc((size_t)(threads + 1) * sizeof *r->split);
    r->tile_first = malloc((size_t)(threads + 1) * sizeof *r->tile_first);
    if (!r->pool || !r->jobs || !r->vis || !r->split || !r->tile_first) {
        dsp__cpu_destroy(r);
        return DSP_ERR_NOMEM;
    }
    *out = r;
    return DSP_OK;
}

void dsp__cpu_destroy(dsp__cpu *r)
{
    if (!r) return;
    if (r->pool) dsp__pool_destroy(r->pool);
    dsp__surface_free(&r->surface);
    dsp__verts_free(&r->verts);
    dsp__mask_free(&r->mask);
    free(r->tri_class);
    for (int j = 0; r->jobs && j < r->njobs; j++) dsp__binjob_free(&r->jobs[j]);
    free(r->jobs);
    free(r->vis);
    free(r->split);
    free(r->tile_first);
    free(r->tile_order);
    free(r);
}

int dsp__cpu_threads(const dsp__cpu *r) { return dsp__pool_threads(r->pool); }

static double now_ms(void)
{
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return (double)ts.tv_sec * 1e3 + (double)ts.tv_nsec * 1e-6;
}

/* ---- per-stage tasks ----------------------------------------------------- */

typedef struct frame_ctx {
    dsp__cpu *r;
    const dsp__frame *f;
    const dsp_image *height;       /* the height map to sample, or NULL: samples kept */
    uint8_t *rgba;
    float *out_f;                  /* or floats */
    int rows_per_task, verts_per_task;
    int out_w;                     /* SPEC 10 resolve: the output width */
} frame_ctx;

static void task_displace(void *p, int task, int worker)
{
    frame_ctx *c = p;
    (void)worker;
    int r0 = task * c->rows_per_task, r1 = r0 + c->rows_per_task;
    dsp__grid_displace_rows(&c->r->surface, c->height, r0, r1 < c->r->surface.ny ? r1 : c->r->surface.ny);
}

static void task_normals(void *p, int task, int worker)
{
    frame_ctx *c = p;
    (void)worker;
    int r0 = task * c->rows_per_task, r1 = r0 + c->rows_per_task;
    dsp__grid_normal_rows(&c->r->surface, r0, r1 < c->r->surface.ny ? r1 : c->r->surface.ny);
}

static void task_classify(void *p, int task, int worker)
{
    frame_ctx *c = p;
    (void)worker;
    const dsp__surface *g = &c->r->surface;
    uint32_t t0 = (uint32_t)task * 4096, t1 = t0 + 4096 < g->ntris ? t0 + 4096 : g->ntris;
    for (uint32_t t = t0; t < t1; t++)
        c->r->tri_class[t] = (uint8_t)dsp__mask_classify_tri(&c->r->mask, c->f->cutoff, g, t);
}

static void task_vertex(void *p, int task, int worker)
{
    frame_ctx *c = p;
    (void)worker;
    int n0 = task * c->verts_per_task, n1 = n0 + c->verts_per_task;
    c->r->kernels->vertex_stage(&c->r->verts, &c->r->surface, c->f, n0, n1 < c->r->surface.nverts ? n1 : c->r->surface.nverts);
}

static void task_bin(void *p, int task, int worker)
{
    frame_ctx *c = p;
    (void)worker;
    dsp__bin_triangles(&c->r->jobs[task], &c->r->verts, c->r->surface.idx, c->f);
}

static void task_resolve(void *p, int task, int worker)
{
    frame_ctx *c = p;
    (void)worker;
    const int k = c->f->k, out_h = c->f->height / k, y0 = task * c->rows_per_task;
    const int y1 = y0 + c->rows_per_task < out_h ? y0 + c->rows_per_task : out_h;
    const size_t stride = (size_t)c->f->width * 4;
    const size_t o = (size_t)y0 * (size_t)c->out_w * 4;
    dsp__resolve(c->f->samples + (size_t)y0 * k * stride, stride, k, c->out_w, y1 - y0, c->rgba ? c->rgba + o : NULL,
                 c->out_f ? c->out_f + o : NULL, (size_t)c->out_w * 4);
}

static void task_tile(void *p, int task, int worker)
{
    frame_ctx *c = p;
    dsp__cpu *r = c->r;
    int tile = r->tile_order[task];
    r->kernels->raster_tile(c->f, &r->verts, r->surface.idx, r->jobs, r->njobs, tile, &r->vis[worker]);
    dsp__shade_tile(c->f, tile, &r->vis[worker], c->rgba);
}

/* Tasks 0..ntasks-1 in even contiguous runs, one a worker, in r->split:
 * the per-row and per-vertex stages then give worker w the same part of
 * the grid each time, and that part stays in w's cache. */
static const int *split_tasks(dsp__cpu *r, int ntasks)
{
    for (int w = 0; w <= r->njobs; w++) r->split[w] = (int)((int64_t)ntasks * w / r->njobs);
    return r->split;
}

/* Tiles in the order the workers start on them. Worker w transformed the
 * vertices of job w and binned its triangles, which are then in w's cache:
 * it owns the tiles where job w binned the most triangles (most of a
 * tile's triangles come from one job: they are neighbours on the grid),
 * and starts on those. Crossing cores costs: with tiles handed out in
 * plain order the second core read half its vertices from the first's
 * cache, and the vertex stage on two threads ran no faster than on one.
 * Which worker draws a tile does not change its pixels. */
static int tile_owner(const dsp__cpu *r, int tile)
{
    int owner = 0;
    for (int j = 1; j < r->njobs; j++)
        if (r->jobs[j].bins[tile].count > r->jobs[owner].bins[tile].count) owner = j;
    return owner;
}

static int order_tiles(dsp__cpu *r, int ntiles)
{
    if (r->tile_cap < ntiles) {
        int *o = realloc(r->tile_order, (size_t)ntiles * sizeof *o);
        if (!o) return 0;
        r->tile_order = o;
        r->tile_cap = ntiles;
    }
    /* A counting sort by owner, stable: each worker's tiles in tile order. */
    int *first = r->tile_first, *next = r->split, nw = r->njobs;   /* split: free scratch here */
    memset(first, 0, (size_t)(nw + 1) * sizeof *first);
    for (int t = 0; t < ntiles; t++) first[tile_owner(r, t) + 1]++;
    for (int w = 0; w < nw; w++) first[w + 1] += first[w];
    memcpy(next, first, (size_t)nw * sizeof *next);
    for (int t = 0; t < ntiles; t++) r->tile_order[next[tile_owner(r, t)]++] = t;
    return 1;
}

dsp_result dsp__cpu_render(dsp__cpu *r, const dsp__resolved *rs, dsp__frame *f, uint8_t *rgba,
                           float *out_f, int out_w, int out_h, dsp_stage_times *times)
{
    f->mask = &r->mask;
    f->kernels = r->kernels;
    /* The CPU rasterizer's logo summary (raster/mask.c), per logo. */
    if (!dsp__mask_update(&r->mask, rs->logo, rs->logo_key)) return DSP_ERR_NOMEM;
    int threads = dsp__pool_threads(r->pool);
    frame_ctx c = {r, f, NULL, rgba, out_f, 0, 0, out_w};

    double t0 = now_ms();
    dsp__surface *g = &r->surface;
    int displace;
    dsp_result e = dsp__surface_update(g, rs, &c.height, &displace);
    if (e != DSP_OK) return e;
    if (!dsp__verts_reserve(&r->verts, g->nverts)) return DSP_ERR_NOMEM;
    if (displace) {
        c.rows_per_task = (g->ny + threads * 4 - 1) / (threads * 4);
        int ntasks = (g->ny + c.rows_per_task - 1) / c.rows_per_task;
        const int *rows = split_tasks(r, ntasks);
        dsp__pool_run_owned(r->pool, task_displace, &c, ntasks, rows);
        dsp__pool_run_owned(r->pool, task_normals, &c, ntasks, rows);
    }
    dsp__mask_key key = dsp__mask_key_of(g, rs->logo_key, f->cutoff);
    if (!dsp__mask_key_same(r->classes_for, key)) {
        if (r->class_cap < g->ntris) {
            free(r->tri_class);
            r->class_cap = 0;
            r->classes_for.logo_key = 0;
            if (!(r->tri_class = malloc(g->ntris))) return DSP_ERR_NOMEM;
            r->class_cap = g->ntris;
        }
        dsp__pool_run(r->pool, task_classify, &c, (int)((g->ntris + 4095) / 4096));
        r->classes_for = key;
    }
    f->tri_class = r->tri_class;
    double t1 = now_ms();
    /* One contiguous range per thread, as the binning jobs have: the
     * vertices a job's triangles read are then mostly its own thread's. */
    c.verts_per_task = (g->nverts + threads - 1) / threads;
    r->verts.uv = g->uv;
    int nvtasks = (g->nverts + c.verts_per_task - 1) / c.verts_per_task;
    dsp__pool_run_owned(r->pool, task_vertex, &c, nvtasks, split_tasks(r, nvtasks));
    double t2 = now_ms();

    int ntiles = f->tiles_x * f->tiles_y;
    for (int j = 0; j < r->njobs; j++) {
        dsp__binjob *job = &r->jobs[j];
        if (!dsp__binjob_reserve(job, ntiles)) return DSP_ERR_NOMEM;
        job->tri_begin = (uint32_t)((uint64_t)g->ntris * j / r->njobs);
        job->tri_end = (uint32_t)((uint64_t)g->ntris * (j + 1) / r->njobs);
    }
    dsp__pool_run_owned(r->pool, task_bin, &c, r->njobs, split_tasks(r, r->njobs));
    for (int j = 0; j < r->njobs; j++)
        if (r->jobs[j].nomem) return DSP_ERR_NOMEM;
    if (!order_tiles(r, ntiles)) return DSP_ERR_NOMEM;
    double t3 = now_ms();
    dsp__pool_run_owned(r->pool, task_tile, &c, ntiles, r->tile_first);
    if (f->k > 1 && f->samples) {
        c.rows_per_task = (out_h + threads * 4 - 1) / (threads * 4);
        dsp__pool_run(r->pool, task_resolve, &c, (out_h + c.rows_per_task - 1) / c.rows_per_task);
    }
    double t4 = now_ms();
    times->displace_ms = t1 - t0;
    times->vertex_ms = t2 - t1;
    times->bin_ms = t3 - t2;
    times->raster_ms = t4 - t3;
    return DSP_OK;
}
