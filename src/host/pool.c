/*
 * A remap over several threads: a pool of persistent workers, each remapping one slice
 * of the output rows with catacal_remap_rows(), the calling thread doing the first slice.
 * Nothing is created per frame: a frame costs one broadcast to wake the workers and one
 * wait for the last to finish (measured in tests/bench/bench_remap.cpp).
 *
 * Protocol, under one mutex: the caller publishes the job and bumps `generation`; each
 * worker runs the slice of the generation it has not run yet, then decrements `pending`
 * and signals `done` when it reaches 0; the caller waits for pending == 0 before it
 * returns, so the job (pointers into the caller's frame) never outlives the call.
 * Closing sets `quit` and joins every worker. A pool is driven by one thread at a time
 * (catacal_remap_pool_run() is not reentrant on the same pool); different pools are
 * independent.
 */
#include <pthread.h>
#include <stdlib.h>

#include "catacal/lut.h"

struct worker {
	struct catacal_remap_pool *pool;
	pthread_t tid;
	int index; /* slice index, 1 .. threads - 1 */
	int rc;
};

struct catacal_remap_pool {
	pthread_mutex_t lock;
	pthread_cond_t wake, done;
	unsigned long generation; /* jobs published so far */
	int pending;              /* workers still running the current job */
	int quit;
	int threads;
	int started; /* workers created (for the unwinding of a failed open) */
	struct worker *workers;
	struct catacal_remap_options def; /* defaults, resolved once */
	/* the current job */
	const struct catacal_lut *lut;
	const struct catacal_image *src;
	struct catacal_image *dst;
	struct catacal_remap_options o;
};

/* rows of slice i of n over h rows */
static void slice(int h, int i, int n, int *a, int *b)
{
	*a = (int)((long)h * i / n);
	*b = (int)((long)h * (i + 1) / n);
}

static int run_slice(struct catacal_remap_pool *p, int i)
{
	int a, b;

	slice(p->lut->height, i, p->threads, &a, &b);
	return catacal_remap_rows(p->lut, p->src, p->dst, a, b, &p->o);
}

static void *worker_main(void *arg)
{
	struct worker *w = arg;
	struct catacal_remap_pool *p = w->pool;
	unsigned long seen = 0;

	pthread_mutex_lock(&p->lock);
	for (;;) {
		while (!p->quit && p->generation == seen)
			pthread_cond_wait(&p->wake, &p->lock);
		if (p->quit)
			break;
		seen = p->generation;
		pthread_mutex_unlock(&p->lock);
		w->rc = run_slice(p, w->index); /* the job does not change until pending == 0 */
		pthread_mutex_lock(&p->lock);
		if (--p->pending == 0)
			pthread_cond_signal(&p->done);
	}
	pthread_mutex_unlock(&p->lock);
	return NULL;
}

int catacal_remap_pool_open(struct catacal_remap_pool **pool, int threads)
{
	struct catacal_remap_pool *p;
	int i;

	if (!pool)
		return CATACAL_E_INVAL;
	*pool = NULL;
	if (threads < 1 || threads > CATACAL_REMAP_POOL_MAX_THREADS)
		return CATACAL_E_INVAL;
	p = calloc(1, sizeof *p);
	if (!p)
		return CATACAL_E_NOMEM;
	p->threads = threads;
	catacal_remap_options_default(&p->def);
	if (threads > 1) {
		p->workers = calloc((size_t)threads - 1, sizeof *p->workers);
		if (!p->workers)
			goto fail_mem;
	}
	if (pthread_mutex_init(&p->lock, NULL) != 0)
		goto fail_mem;
	if (pthread_cond_init(&p->wake, NULL) != 0)
		goto fail_lock;
	if (pthread_cond_init(&p->done, NULL) != 0)
		goto fail_wake;
	for (i = 0; i < threads - 1; i++) {
		p->workers[i].pool = p;
		p->workers[i].index = i + 1;
		if (pthread_create(&p->workers[i].tid, NULL, worker_main, &p->workers[i]) != 0) {
			catacal_remap_pool_close(p);
			return CATACAL_E_NOMEM;
		}
		p->started++;
	}
	*pool = p;
	return CATACAL_OK;

fail_wake:
	pthread_cond_destroy(&p->wake);
fail_lock:
	pthread_mutex_destroy(&p->lock);
fail_mem:
	free(p->workers);
	free(p);
	return CATACAL_E_NOMEM;
}

void catacal_remap_pool_close(struct catacal_remap_pool *p)
{
	int i;

	if (!p)
		return;
	pthread_mutex_lock(&p->lock);
	p->quit = 1;
	pthread_cond_broadcast(&p->wake);
	pthread_mutex_unlock(&p->lock);
	for (i = 0; i < p->started; i++)
		pthread_join(p->workers[i].tid, NULL);
	pthread_cond_destroy(&p->done);
	pthread_cond_destroy(&p->wake);
	pthread_mutex_destroy(&p->lock);
	free(p->workers);
	free(p);
}

int catacal_remap_pool_threads(const struct catacal_remap_pool *p)
{
	return p ? p->threads : 0;
}

int catacal_remap_pool_run(struct catacal_remap_pool *p, const struct catacal_lut *lut,
                           const struct catacal_image *src, struct catacal_image *dst,
                           const struct catacal_remap_options *o)
{
	int rc, i;

	if (!p || !lut || !src || !dst)
		return CATACAL_E_INVAL;
	/* refused inputs are refused before any worker is woken, with the same code */
	rc = catacal_remap_rows(lut, src, dst, 0, 0, o ? o : &p->def);
	if (rc)
		return rc;
	p->lut = lut;
	p->src = src;
	p->dst = dst;
	p->o = o ? *o : p->def;
	if (p->o.simd == CATACAL_SIMD_AUTO) /* resolved at open: no CPU query per slice */
		p->o.simd = p->def.simd;
	if (p->threads == 1)
		return run_slice(p, 0);
	pthread_mutex_lock(&p->lock);
	p->pending = p->threads - 1;
	p->generation++;
	pthread_cond_broadcast(&p->wake);
	pthread_mutex_unlock(&p->lock);
	rc = run_slice(p, 0);
	pthread_mutex_lock(&p->lock);
	while (p->pending > 0)
		pthread_cond_wait(&p->done, &p->lock);
	pthread_mutex_unlock(&p->lock);
	for (i = 0; i < p->threads - 1 && !rc; i++)
		rc = p->workers[i].rc;
	return rc;
}
