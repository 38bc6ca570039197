/*
 * pool.c - a small fixed thread pool for the sweeps.  The calling thread is
 * worker 0; items are handed out from an atomic counter.  Threads are made
 * once per pool (one per training run), never inside a sweep.
 */
#include "rv_internal.h"

#include <pthread.h>
#include <stdatomic.h>

struct rv_pool {
    int n; /* workers including the caller */
    pthread_t *tid;
    pthread_mutex_t mu;
    pthread_cond_t go, done;
    unsigned long gen; /* job generation; workers run each once */
    int busy;          /* helper workers still in the current job */
    int quit;
    /* the current job */
    rv_pool_fn fn;
    rv_pool_each_fn each;
    void *ctx;
    long nitems;
    atomic_long next;
};

typedef struct {
    rv_pool *p;
    int worker;
} rv_worker_arg;

static void run_items(rv_pool *p, int worker)
{
    if (p->each) {
        p->each(p->ctx, worker);
        return;
    }
    for (;;) {
        long i = atomic_fetch_add_explicit(&p->next, 1, memory_order_relaxed);
        if (i >= p->nitems) break;
        p->fn(p->ctx, worker, i);
    }
}

static void *worker_main(void *arg)
{
    rv_worker_arg *a = arg;
    rv_pool *p = a->p;
    int w = a->worker;
    free(a);
    unsigned long seen = 0;
    pthread_mutex_lock(&p->mu);
    for (;;) {
        while (!p->quit && p->gen == seen) pthread_cond_wait(&p->go, &p->mu);
        if (p->quit) break;
        seen = p->gen;
        pthread_mutex_unlock(&p->mu);
        run_items(p, w);
        pthread_mutex_lock(&p->mu);
        if (--p->busy == 0) pthread_cond_signal(&p->done);
    }
    pthread_mutex_unlock(&p->mu);
    return NULL;
}

rv_pool *rv_pool_new(int nthreads, rv_error *err)
{
    if (nthreads < 1) nthreads = 1;
    rv_pool *p = calloc(1, sizeof *p);
    if (!p) {
        rv_seterr(err, RV_ENOMEM, "out of memory for the thread pool");
        return NULL;
    }
    p->n = 1;
    atomic_init(&p->next, 0);
    pthread_mutex_init(&p->mu, NULL);
    pthread_cond_init(&p->go, NULL);
    pthread_cond_init(&p->done, NULL);
    if (nthreads > 1) {
        p->tid = calloc((size_t)nthreads - 1, sizeof *p->tid);
        if (!p->tid) {
            rv_pool_free(p);
            rv_seterr(err, RV_ENOMEM, "out of memory for %d threads", nthreads);
            return NULL;
        }
        for (int w = 1; w < nthreads; w++) {
            rv_worker_arg *a = malloc(sizeof *a);
            if (!a) break;
            a->p = p, a->worker = w;
            if (pthread_create(&p->tid[w - 1], NULL, worker_main, a) != 0) {
                free(a);
                break; /* fewer threads than asked: still correct */
            }
            p->n++;
        }
    }
    return p;
}

void rv_pool_free(rv_pool *p)
{
    if (!p) return;
    pthread_mutex_lock(&p->mu);
    p->quit = 1;
    pthread_cond_broadcast(&p->go);
    pthread_mutex_unlock(&p->mu);
    for (int w = 1; w < p->n; w++) pthread_join(p->tid[w - 1], NULL);
    pthread_cond_destroy(&p->go);
    pthread_cond_destroy(&p->done);
    pthread_mutex_destroy(&p->mu);
    free(p->tid);
    free(p);
}

int rv_pool_threads(const rv_pool *p)
{
    return p->n;
}

static void start_job(rv_pool *p)
{
    atomic_store_explicit(&p->next, 0, memory_order_relaxed);
    pthread_mutex_lock(&p->mu);
    p->busy = p->n - 1;
    p->gen++;
    pthread_cond_broadcast(&p->go);
    pthread_mutex_unlock(&p->mu);
    run_items(p, 0);
    pthread_mutex_lock(&p->mu);
    while (p->busy > 0) pthread_cond_wait(&p->done, &p->mu);
    pthread_mutex_unlock(&p->mu);
}

void rv_pool_run(rv_pool *p, rv_pool_fn fn, void *ctx, long nitems)
{
    p->fn = fn, p->each = NULL, p->ctx = ctx, p->nitems = nitems;
    if (p->n == 1 || nitems <= 1) {
        for (long i = 0; i < nitems; i++) fn(ctx, 0, i);
        return;
    }
    start_job(p);
}

void rv_pool_each(rv_pool *p, rv_pool_each_fn fn, void *ctx)
{
    p->fn = NULL, p->each = fn, p->ctx = ctx, p->nitems = 0;
    if (p->n == 1) {
        fn(ctx, 0);
        return;
    }
    start_job(p);
}
