/* pool.c - pthread worker pool behind dsp__pool_run().
 *
 * A frame is a handful of short batches (displace, normals, vertex, bin,
 * tiles), each a fraction of a millisecond to a few. Waking a thread from a
 * condition variable takes tens of microseconds to 0.1 ms on a virtual
 * machine, often longer than a batch: the caller then ran the whole batch
 * alone before the worker arrived (the vertex stage did not scale at all).
 * So a worker that finishes a batch spins on the batch counter for up to
 * DSP__POOL_SPIN_NS before it sleeps, and the caller spins the same way for
 * the workers to finish; an idle pool sleeps, and costs nothing. A pool
 * with more threads than CPUs does not spin: the spinner would hold a CPU
 * that a working thread needs; nor do more threads spin at once, over all
 * the pools of the process, than there are CPUs (several renderers).
 *
 * When another process takes a core, a worker is descheduled in the middle
 * of a task and the caller waits a time slice (milliseconds) for it: two
 * threads then ran slower than one. So the caller measures, per batch, how
 * long it waited for the workers after running out of tasks. A wait longer
 * than its own work and than a wake-up (CONTENDED_NS) is a strike, a batch
 * without one takes a strike back; at STRIKES the machine is contended, and
 * the next SOLO_BATCHES batches run on the caller alone (a few frames),
 * before the workers are tried again. The results do not depend on it. */
#include <pthread.h>
#include <stdatomic.h>
#include <stdlib.h>
#include <time.h>
#include <unistd.h>
#if defined(__SSE2__)
#include <immintrin.h>
#endif

#include "core/pool.h"

struct dsp__pool {
    int threads;
    pthread_t *ids;
    pthread_mutex_t lock;
    pthread_cond_t wake, done;
    atomic_ulong batch;         /* incremented (under lock) for every run */
    atomic_int busy;            /* workers still in the current batch */
    int quit;
    int spin;                   /* threads <= CPUs */
    int solo;                   /* batches left to run on the caller alone (contended) */
    int strikes;                /* recent batches that waited for a worker */
    dsp__task_fn fn;
    void *ctx;
    struct segment { _Alignas(64) atomic_int next; int end; } *seg;   /* one per worker */
};

#define DSP__POOL_SPIN_NS 300000L
/* A frame is some 6 batches: 8 frames alone, then the workers again. */
#define SOLO_BATCHES 48
/* A wait for the workers under this is never contention (a late wake-up:
 * tens of microseconds to 0.1 ms here; a descheduled worker: milliseconds). */
#define CONTENDED_NS 400000LL
#define STRIKES 3

/* Threads spinning now, in every pool of the process, and the most there may be. */
static atomic_int spinners;
static int max_spinners(void)
{
    static atomic_int cpus;
    if (!atomic_load(&cpus)) {
        long n = sysconf(_SC_NPROCESSORS_ONLN);
        atomic_store(&cpus, n < 1 ? 1 : (int)n);
    }
    return atomic_load(&cpus);
}

static long long now_ns(void)
{
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return (long long)ts.tv_sec * 1000000000LL + ts.tv_nsec;
}

static inline void cpu_relax(void)
{
#if defined(__SSE2__)
    _mm_pause();
#endif
}

/* Spins until done(p, arg) or the spin time is over; returns done(). */
static int spin_until(const dsp__pool *p, int (*done)(const dsp__pool *, unsigned long), unsigned long arg)
{
    if (!p->spin) return done(p, arg);
    if (atomic_fetch_add(&spinners, 1) >= max_spinners()) {   /* enough CPUs spin already */
        atomic_fetch_sub(&spinners, 1);
        return done(p, arg);
    }
    long long t0 = now_ns();
    int ok;
    for (int i = 1;; i++) {
        if ((ok = done(p, arg))) break;
        cpu_relax();
        if (i % 256 == 0 && now_ns() - t0 > DSP__POOL_SPIN_NS) { ok = done(p, arg); break; }
    }
    atomic_fetch_sub(&spinners, 1);
    return ok;
}

static int new_batch(const dsp__pool *p, unsigned long seen) { return atomic_load(&p->batch) != seen; }
static int workers_done(const dsp__pool *p, unsigned long unused) { (void)unused; return atomic_load(&p->busy) == 0; }

/* Worker w's own segment of tasks first, then the others'. */
static void drain(dsp__pool *p, int worker)
{
    for (int k = 0; k < p->threads; k++) {
        struct segment *s = &p->seg[(worker + k) % p->threads];
        for (int t; (t = atomic_fetch_add(&s->next, 1)) < s->end;) p->fn(p->ctx, t, worker);
    }
}

typedef struct worker_arg { dsp__pool *pool; int index; } worker_arg;

static void *worker_main(void *arg)
{
    worker_arg a = *(worker_arg *)arg;
    free(arg);
    dsp__pool *p = a.pool;
    unsigned long seen = 0;
    for (;;) {
        if (!spin_until(p, new_batch, seen)) {
            pthread_mutex_lock(&p->lock);
            while (!p->quit && atomic_load(&p->batch) == seen) pthread_cond_wait(&p->wake, &p->lock);
            pthread_mutex_unlock(&p->lock);
        }
        pthread_mutex_lock(&p->lock);   /* fn, ctx and the segments are written under the lock */
        int quit = p->quit;
        seen = atomic_load(&p->batch);
        pthread_mutex_unlock(&p->lock);
        if (quit) break;
        drain(p, a.index);
        if (atomic_fetch_sub(&p->busy, 1) == 1) {   /* the last: wake a caller that sleeps */
            pthread_mutex_lock(&p->lock);
            pthread_cond_signal(&p->done);
            pthread_mutex_unlock(&p->lock);
        }
    }
    return NULL;
}

dsp__pool *dsp__pool_create(int threads)
{
    dsp__pool *p = calloc(1, sizeof *p);
    if (!p) return NULL;
    p->threads = threads < 1 ? 1 : threads;
    long cpus = sysconf(_SC_NPROCESSORS_ONLN);
    p->spin = cpus >= p->threads;
    pthread_mutex_init(&p->lock, NULL);
    pthread_cond_init(&p->wake, NULL);
    pthread_cond_init(&p->done, NULL);
    p->ids = calloc((size_t)p->threads, sizeof *p->ids);
    p->seg = aligned_alloc(64, (size_t)p->threads * sizeof *p->seg);
    if (!p->ids || !p->seg) { dsp__pool_destroy(p); return NULL; }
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
    atomic_fetch_add(&p->batch, 1);   /* spinning workers see it too */
    pthread_cond_broadcast(&p->wake);
    pthread_mutex_unlock(&p->lock);
    for (int i = 1; p->ids && i < p->threads; i++) pthread_join(p->ids[i], NULL);
    pthread_mutex_destroy(&p->lock);
    pthread_cond_destroy(&p->wake);
    pthread_cond_destroy(&p->done);
    free(p->ids);
    free(p->seg);
    free(p);
}

int dsp__pool_threads(const dsp__pool *p) { return p->threads; }

void dsp__pool_run_owned(dsp__pool *p, dsp__task_fn fn, void *ctx, int ntasks, const int *first)
{
    if (p->threads == 1 || ntasks <= 1 || p->solo > 0) {
        if (p->solo > 0) p->solo--;
        for (int t = 0; t < ntasks; t++) fn(ctx, t, 0);
        return;
    }
    long long t0 = now_ns();
    pthread_mutex_lock(&p->lock);
    p->fn = fn;
    p->ctx = ctx;
    for (int w = 0; w < p->threads; w++) {
        atomic_store(&p->seg[w].next, first ? first[w] : (w ? ntasks : 0));
        p->seg[w].end = first ? first[w + 1] : (w ? 0 : ntasks);
    }
    atomic_store(&p->busy, p->threads - 1);
    atomic_fetch_add(&p->batch, 1);
    pthread_cond_broadcast(&p->wake);
    pthread_mutex_unlock(&p->lock);
    drain(p, 0);
    long long t1 = now_ns();
    if (!spin_until(p, workers_done, 0)) {
        pthread_mutex_lock(&p->lock);
        while (atomic_load(&p->busy) > 0) pthread_cond_wait(&p->done, &p->lock);
        pthread_mutex_unlock(&p->lock);
    }
    long long waited = now_ns() - t1;
    if (waited > CONTENDED_NS && waited > t1 - t0) p->strikes++;
    else if (p->strikes > 0) p->strikes--;
    if (p->strikes >= STRIKES) {
        p->strikes = 0;
        p->solo = SOLO_BATCHES;
    }
}

void dsp__pool_run(dsp__pool *p, dsp__task_fn fn, void *ctx, int ntasks)
{
    dsp__pool_run_owned(p, fn, ctx, ntasks, NULL);
}
