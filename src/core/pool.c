/* pool.c - pthread worker pool behind dsp__pool_run(). */
#include <pthread.h>
#include <stdatomic.h>
#include <stdlib.h>

#include "core/pool.h"

struct dsp__pool {
    int threads;
    pthread_t *ids;
    pthread_mutex_t lock;
    pthread_cond_t wake, done;
    unsigned long batch;        /* incremented for every run */
    int quit, busy;             /* busy: workers still in the current batch */
    dsp__task_fn fn;
    void *ctx;
    int ntasks;
    atomic_int next;
};

static void drain(dsp__pool *p, int worker)
{
    for (;;) {
        int t = atomic_fetch_add(&p->next, 1);
        if (t >= p->ntasks) return;
        p->fn(p->ctx, t, worker);
    }
}

typedef struct worker_arg { dsp__pool *pool; int index; } worker_arg;

static void *worker_main(void *arg)
{
    worker_arg a = *(worker_arg *)arg;
    free(arg);
    dsp__pool *p = a.pool;
    unsigned long seen = 0;
    pthread_mutex_lock(&p->lock);
    for (;;) {
        while (!p->quit && p->batch == seen) pthread_cond_wait(&p->wake, &p->lock);
        if (p->quit) break;
        seen = p->batch;
        pthread_mutex_unlock(&p->lock);
        drain(p, a.index);
        pthread_mutex_lock(&p->lock);
        if (--p->busy == 0) pthread_cond_signal(&p->done);
    }
    pthread_mutex_unlock(&p->lock);
    return NULL;
}

dsp__pool *dsp__pool_create(int threads)
{
    dsp__pool *p = calloc(1, sizeof *p);
    if (!p) return NULL;
    p->threads = threads < 1 ? 1 : threads;
    pthread_mutex_init(&p->lock, NULL);
    pthread_cond_init(&p->wake, NULL);
    pthread_cond_init(&p->done, NULL);
    p->ids = calloc((size_t)p->threads, sizeof *p->ids);
    if (!p->ids) { dsp__pool_destroy(p); return NULL; }
    for (int i = 1; i < p->threads; i++) {
        worker_arg *a = malloc(sizeof *a);
        if (!a) { p->threads = i; dsp__pool_destroy(p); return NULL; }
        a->pool = p;
        a->index = i;
        if (pthread_create(&p->ids[i], NULL, worker_main, a) != 0) {
            free(a);
            p->threads = i;
            dsp__pool_destroy(p);
            return NULL;
        }
    }
    return p;
}

void dsp__pool_destroy(dsp__pool *p)
{
    if (!p) return;
    pthread_mutex_lock(&p->lock);
    p->quit = 1;
    pthread_cond_broadcast(&p->wake);
    pthread_mutex_unlock(&p->lock);
    for (int i = 1; p->ids && i < p->threads; i++) pthread_join(p->ids[i], NULL);
    pthread_mutex_destroy(&p->lock);
    pthread_cond_destroy(&p->wake);
    pthread_cond_destroy(&p->done);
    free(p->ids);
    free(p);
}

int dsp__pool_threads(const dsp__pool *p) { return p->threads; }

void dsp__pool_run(dsp__pool *p, dsp__task_fn fn, void *ctx, int ntasks)
{
    if (p->threads == 1 || ntasks <= 1) {
        for (int t = 0; t < ntasks; t++) fn(ctx, t, 0);
        return;
    }
    pthread_mutex_lock(&p->lock);
    p->fn = fn;
    p->ctx = ctx;
    p->ntasks = ntasks;
    atomic_store(&p->next, 0);
    p->busy = p->threads - 1;
    p->batch++;
    pthread_cond_broadcast(&p->wake);
    pthread_mutex_unlock(&p->lock);
    drain(p, 0);
    pthread_mutex_lock(&p->lock);
    while (p->busy > 0) pthread_cond_wait(&p->done, &p->lock);
    pthread_mutex_unlock(&p->lock);
}
