/*
 * internal.h -- helpers shared by the C kernels; not part of the public API.
 *
 * FFTW: the planner is not thread-safe while execution is.  Every planner call
 * (plan, destroy, cleanup) goes through dr_fft_acquire / dr_fft_release, which
 * serialise on one mutex.  Plans are cached by (kind, n) and reference counted,
 * so repeated calls of the same size do not plan again, and one plan serves
 * many arrays through the new-array execute functions
 * (fftw_execute_dft_r2c(plan, in, out)).  Plans are made with FFTW_ESTIMATE
 * (deterministic) on fftw_malloc'ed scratch arrays: execute them only on
 * arrays from dr_malloc (same SIMD alignment), out of place.  A c2r plan may
 * overwrite its complex input (FFTW's default for c2r).
 */
#ifndef DR_INTERNAL_H
#define DR_INTERNAL_H

#include <signal.h>
#include <stddef.h>
#include <stdint.h>
/* <complex.h> first: fftw_complex is then C99 double complex in every kernel. */
#include <complex.h>
#include <fftw3.h>

typedef enum { DR_FFT_R2C = 0, DR_FFT_C2R = 1 } dr_fft_kind;

/* Given the kind and the real length n (1 <= n <= INT_MAX), return a plan for
 * an out-of-place transform: r2c takes n doubles to n/2+1 complex, c2r the
 * reverse (unnormalised).  NULL if FFTW cannot plan.  Pair with dr_fft_release. */
fftw_plan dr_fft_acquire(dr_fft_kind kind, size_t n);
void dr_fft_release(fftw_plan plan);

/* SIMD-aligned allocation (fftw_malloc); dr_free(NULL) is a no-op. */
void *dr_malloc(size_t bytes);
void dr_free(void *p);

/* The interrupt flag of dr_interrupt_request.  Kernels poll DR_INTERRUPTED()
 * at block boundaries (about every 10 ms of work: e.g. every 2^16 samples of a
 * recurrence, every FFT segment) and return DR_ERR_INTERRUPTED. */
extern volatile sig_atomic_t dr_interrupt_flag;

/* 10^0 .. 10^22 (exact in double) and 10^0 .. 10^19 (tokenize.c) */
extern const double dr_pow10[23];
extern const uint64_t dr_upow10[20];
#define DR_INTERRUPTED() (dr_interrupt_flag != 0)

/* 1 if every x[i] is finite, else 0. */
int dr_all_finite(const double *x, size_t n);

/* Fork-join: run fn(ctx, j) for j = 0..njobs-1 (njobs <= 64), job 0 on the calling
 * thread, the others on new threads (a job whose thread cannot start runs on the
 * calling thread after job 0).  Returns DR_OK when every job has run. */
typedef void (*dr_job_fn)(void *ctx, int j);
int dr_run_jobs(dr_job_fn fn, void *ctx, int njobs);

#ifndef DR_PI
#define DR_PI 3.14159265358979323846
#endif

#endif
