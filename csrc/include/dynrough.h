/*
 * dynrough.h -- the public C API of the dynrough numerical core.
 *
 * The core is a plain C99 library (no Python, no NumPy).  Conventions:
 *   - every function is prefixed dr_;
 *   - every kernel returns an int status: 0 ok, < 0 error (nothing useful in
 *     the outputs), > 0 warning (outputs valid, something worth reporting);
 *     dr_strerror() turns a status into a sentence;
 *   - arrays are contiguous doubles passed as (pointer, length); outputs are
 *     caller-allocated, and a sizing helper says how large they must be;
 *   - hot loops do not allocate; scratch is allocated once per call;
 *   - SI units everywhere, stated on every argument.
 *
 * Conventions of the physics (signs, PSD normalisation) are those of
 * docs/physics.md: one-sided PSDs, e^{+i w t} harmonics, road elevation up
 * positive, pavement deflection down positive.
 *
 * Each topic has its own section below, in pipeline order:
 * road -> vehicle -> pavement -> dynamic roughness.
 */
#ifndef DYNROUGH_H
#define DYNROUGH_H

#include <stddef.h>

#ifdef __cplusplus
extern "C" {
#endif

#define DR_VERSION "0.1.0"

/* ------------------------------------------------------------------ */
/* Status codes                                                       */
/* ------------------------------------------------------------------ */
enum {
    DR_OK = 0,
    /* errors */
    DR_ERR_NOMEM = -1,        /* out of memory */
    DR_ERR_ARG = -2,          /* an argument is out of its accepted range */
    DR_ERR_SIZE = -3,         /* an array is too short or too long */
    DR_ERR_FFTW = -4,         /* FFTW could not create a plan */
    DR_ERR_NONFINITE = -5,    /* NaN or Inf in an input array */
    DR_ERR_SINGULAR = -6,     /* a linear system is singular */
    DR_ERR_REALROOT = -7,     /* undamped beam: dispersion relation has a real root */
    DR_ERR_NOCONVERGE = -8,   /* an iteration or series did not converge */
    DR_ERR_THREAD = -9,       /* a worker thread could not be started */
    /* warnings */
    DR_WARN_LIFTOFF = 1,      /* total tyre force became negative (wheel lift-off) */
    DR_WARN_CRITICAL = 2,     /* speed at or above the critical speed of the beam */
    DR_WARN_TRUNCATED = 3     /* modal series truncated before reaching its tolerance */
};

/* Given: a status code.  Returned: a static, human-readable sentence. */
const char *dr_strerror(int status);

/* Returned: the version of the C core, e.g. "0.1.0". */
const char *dr_version(void);

/* Returned: the version string of the FFTW library linked in. */
const char *dr_fftw_version(void);

/* Release every cached FFTW plan (serialised with the planner).  Only safe
 * when no other thread is inside a dynrough kernel.  Status 0. */
int dr_fft_cleanup(void);

/* ------------------------------------------------------------------ */
/* Filtering by tabulated transfer functions (shared by the kernels)  */
/* ------------------------------------------------------------------ */
#ifndef __cplusplus
#include <complex.h>
#define DR_COMPLEX double complex
#else
#define DR_COMPLEX _Complex double
#endif

enum { DR_PAD_ZERO = 0, DR_PAD_MEAN = 1 };

/* Given n >= 1, return the smallest m >= n whose only prime factors are 2, 3, 5, 7
 * (a fast FFTW length). */
size_t dr_fft_good_size(size_t n);

/* Filter a real signal by nh transfer functions at once (one forward FFT).
 * Given:    x[n], n >= 1, sampled at a step dt (any unit);
 *           m, n <= m <= INT_MAX, the padded transform length: x is followed by
 *           m - n zeros, so the first n outputs are the linear (not circular)
 *           convolution as long as the filters' memory is shorter than m - n samples;
 *           H[nh][m/2+1], complex transfer functions at the angular frequencies
 *           Omega_k = 2 pi k / (m dt), k = 0..m/2, for harmonics e^{+i Omega t}
 *           (output amplitude = H(Omega_k) x input amplitude);
 *           mode DR_PAD_ZERO (x as given) or DR_PAD_MEAN (the mean of x is
 *           passed through Re H[0] exactly and only x - mean is padded with
 *           zeros: no switch-on transient from a constant part such as a static load).
 * Returned: y[nh][n], the filtered signals, unit of x times unit of H.
 * Status:   DR_OK, DR_ERR_SIZE, DR_ERR_ARG (mode), DR_ERR_NOMEM, DR_ERR_FFTW. */
int dr_fft_filter_many(const double *x, size_t n, size_t m, size_t nh,
                       const DR_COMPLEX *H, int mode, double *y);

/* dr_fft_filter_many with nh = 1. */
int dr_fft_filter(const double *x, size_t n, size_t m, const DR_COMPLEX *H, int mode, double *y);

/* ------------------------------------------------------------------ */
/* Road: PSD estimation, band averaging, fit, synthesis               */
/* ------------------------------------------------------------------ */
enum { DR_DETREND_NONE = 0, DR_DETREND_CONSTANT = 1, DR_DETREND_LINEAR = 2 };

/* Remove the mean (CONSTANT) or the least-squares straight line (LINEAR, over
 * the sample index) from z.
 * Given:    z[n] (any unit), n >= 1 (>= 2 for LINEAR), kind DR_DETREND_*.
 * Returned: out[n], same unit; out may alias z.
 * Status:   DR_OK, DR_ERR_SIZE, DR_ERR_ARG (unknown kind). */
int dr_detrend(const double *z, size_t n, int kind, double *out);

/* @@road-api@@ */


/* ------------------------------------------------------------------ */
/* Vehicle: quarter car FRFs, response spectra, time stepping, IRI    */
/* ------------------------------------------------------------------ */
/* @@vehicle-api@@ */


/* ------------------------------------------------------------------ */
/* Pavement: beam on a Kelvin foundation under a moving load          */
/* ------------------------------------------------------------------ */
/* @@pavement-api@@ */


/* ------------------------------------------------------------------ */
/* Dynamic roughness: vehicle-pavement coupling                       */
/* ------------------------------------------------------------------ */
/* @@coupling-api@@ */


#ifdef __cplusplus
}
#endif
#endif /* DYNROUGH_H */
