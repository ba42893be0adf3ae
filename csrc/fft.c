/* fft.c -- FFTW plan cache, serialised planner (see internal.h). */
#include <limits.h>
#include <pthread.h>
#include <stdlib.h>

#include "dynrough.h"
#include "internal.h"

#define DR_PLAN_CACHE 64

typedef struct {
    dr_fft_kind kind;
    size_t n;
    fftw_plan plan;
    int refs;
} cache_entry;

static pthread_mutex_t planner_lock = PTHREAD_MUTEX_INITIALIZER;
static cache_entry cache[DR_PLAN_CACHE];
static int cache_used = 0;

static fftw_plan make_plan(dr_fft_kind kind, size_t n)
{
    /* FFTW_ESTIMATE does not touch the arrays; they only fix the alignment. */
    double *r = fftw_malloc(sizeof(double) * n);
    fftw_complex *c = fftw_malloc(sizeof(fftw_complex) * (n / 2 + 1));
    fftw_plan p = NULL;
    if (r && c) {
        if (kind == DR_FFT_R2C)
            p = fftw_plan_dft_r2c_1d((int)n, r, c, FFTW_ESTIMATE);
        else
            p = fftw_plan_dft_c2r_1d((int)n, c, r, FFTW_ESTIMATE);
    }
    fftw_free(r);
    fftw_free(c);
    return p;
}

fftw_plan dr_fft_acquire(dr_fft_kind kind, size_t n)
{
    if (n < 1 || n > (size_t)INT_MAX)
        return NULL;
    fftw_plan p = NULL;
    pthread_mutex_lock(&planner_lock);
    for (int i = 0; i < cache_used; i++) {
        if (cache[i].kind == kind && cache[i].n == n) {
            cache[i].refs++;
            p = cache[i].plan;
            goto done;
        }
    }
    p = make_plan(kind, n);
    if (!p)
        goto done;
    int slot = -1;
    if (cache_used < DR_PLAN_CACHE) {
        slot = cache_used++;
    } else {
        /* evict an idle entry, if any; otherwise the plan stays uncached */
        for (int i = 0; i < DR_PLAN_CACHE; i++)
            if (cache[i].refs == 0) {
                fftw_destroy_plan(cache[i].plan);
                slot = i;
                break;
            }
    }
    if (slot >= 0) {
        cache[slot].kind = kind;
        cache[slot].n = n;
        cache[slot].plan = p;
        cache[slot].refs = 1;
    }
done:
    pthread_mutex_unlock(&planner_lock);
    return p;
}

void dr_fft_release(fftw_plan plan)
{
    if (!plan)
        return;
    pthread_mutex_lock(&planner_lock);
    for (int i = 0; i < cache_used; i++) {
        if (cache[i].plan == plan) {
            cache[i].refs--;
            pthread_mutex_unlock(&planner_lock);
            return;
        }
    }
    fftw_destroy_plan(plan); /* an uncached plan */
    pthread_mutex_unlock(&planner_lock);
}

int dr_fft_cleanup(void)
{
    pthread_mutex_lock(&planner_lock);
    for (int i = 0; i < cache_used; i++)
        fftw_destroy_plan(cache[i].plan);
    cache_used = 0;
    fftw_cleanup();
    pthread_mutex_unlock(&planner_lock);
    return DR_OK;
}
