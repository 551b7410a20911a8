/* pool.h - a fixed pool of worker threads running "parallel for" batches.
 * The calling thread works too; tasks are handed out by an atomic counter,
 * so which thread runs a task varies, and results must not depend on it. */
#ifndef DSP_POOL_H
#define DSP_POOL_H

typedef struct dsp__pool dsp__pool;

/* fn(ctx, task, worker): worker in [0, threads) names per-thread scratch. */
typedef void (*dsp__task_fn)(void *ctx, int task, int worker);

dsp__pool *dsp__pool_create(int threads);
void dsp__pool_destroy(dsp__pool *p);
int dsp__pool_threads(const dsp__pool *p);
/* Runs fn for tasks 0..ntasks-1 and returns when all are done. */
void dsp__pool_run(dsp__pool *p, dsp__task_fn fn, void *ctx, int ntasks);
/* The same, where worker w first runs tasks first[w] .. first[w + 1] - 1
 * in order and then helps the others (first has threads + 1 entries, from
 * 0 to ntasks): work whose data an earlier batch left in w's cache stays on
 * w, unless w falls behind. */
void dsp__pool_run_owned(dsp__pool *p, dsp__task_fn fn, void *ctx, int ntasks, const int *first);

#endif
