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
