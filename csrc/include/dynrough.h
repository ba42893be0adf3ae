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
/* Quarter-car and beam parameter packs used by the coupling kernels:
 *   car[6]  = {Ms [kg], Mt [kg], Ks [N/m], Cs [N s/m], Kt [N/m], Ct [N s/m]}
 *             (sprung mass, unsprung mass, suspension, tyre; physics.md section 3);
 *   beam[4] = {EI [N m^2], m [kg/m], K [N/m^2], C [N s/m^2]}
 *             (Euler-Bernoulli beam on a Kelvin foundation; physics.md section 4). */
enum { DR_COUPLING_TWO_WAY = 0, DR_COUPLING_ONE_WAY = 1 };

/* Transfer functions of the dynamic road on an infinite beam, from the tyre-force
 * FRF T and the moving receptance H tabulated on the same frequencies.
 * Given:    T[nb], F_dyn/Z of the vehicle on a rigid road [N/m] (physics.md section 3);
 *           H[nb], moving receptance w/F under the load [m/N] (physics.md section 4);
 *           order DR_COUPLING_TWO_WAY (the vehicle rides on z_d: closed form) or
 *           DR_COUPLING_ONE_WAY (the vehicle rides on z0: the paper, the first-order
 *           expansion of the two-way form in T H).
 * Returned: rows[3][nb] (complex), per unit road amplitude Z0 [-, N/m, -]:
 *           two-way  rows[0] = Zd/Z0 = 1/(1 + T H), rows[1] = F_dyn/Z0 = T/(1 + T H),
 *                    rows[2] = W/Z0 = T H/(1 + T H)  (W = H F_dyn, deflection down positive);
 *           one-way  rows[0] = 1 - T H, rows[1] = T, rows[2] = T H.
 *           Always rows[0] + rows[2] = 1 (z_d = z0 - w).
 * Status:   DR_OK, DR_ERR_SIZE (nb = 0), DR_ERR_ARG (order), DR_ERR_NONFINITE (NaN in T or H),
 *           DR_ERR_SINGULAR (1 + T H = 0 at some frequency: the coupled system resonates
 *           without damping). */
int dr_coupling_transfer(const DR_COMPLEX *T, const DR_COMPLEX *H, size_t nb, int order,
                         DR_COMPLEX *rows);

/* Number of beam modes for the coupled span solver.
 * Given:    beam[4] (EI > 0, m > 0, K >= 0, C >= 0), span length L [m] > 0, tolerance
 *           tol in (0, 1): the estimated relative truncation of the under-load static
 *           deflection, tail/sum of (1/L) sum_n 1/(EI k_n^4 + K) (the mean over the span of
 *           (2/L) sin^2(k_n x)/(EI k_n^4 + K)), tail bounded by L^3/(3 pi^4 EI N^3);
 *           the deflection converges like N^-3.
 * Returned: *modes, at most max_modes.
 * Status:   DR_OK, DR_ERR_ARG, DR_WARN_TRUNCATED (max_modes reached before tol). */
int dr_coupled_span_modes(const double beam[4], double L, double tol, size_t max_modes,
                          size_t *modes);

/* Vehicle and simply supported span integrated together as one linear system (two-way).
 * The quarter car (state zs, zt, zs', zt', measured from static equilibrium on the
 * undeformed road) rides on z_d(t) = z0(vt) - w(vt, t); the span [xs, xs + L] carries
 * w = sum_n q_n(t) sin(k_n (x - xs)), k_n = n pi/L, with
 *     q_n'' + (C/m) q_n' + omega_n^2 q_n = (2/(m L)) F(t) sin(k_n (vt - xs))  (load on span),
 *     omega_n^2 = (EI k_n^4 + K)/m,
 * and the contact force on the road, compressive positive,
 *     F = (Ms + Mt) g + Kt (z_d - zt) + Ct (z_d' - zt'),
 *     z_d' = v z0_x - sum_n [q_n' sin(k_n (vt - xs)) + v k_n q_n cos(k_n (vt - xs))]
 * (the convective term v w_x included).  Static weight: with gravity, Ms zs'' = -Ms g
 * + (suspension force), Mt zt'' = -Mt g - (suspension) + (tyre force); the absolute tyre
 * force is Kt (z_d - zt - zt_free) + ... and at static equilibrium on the undeformed road it
 * equals (Ms + Mt) g, so measuring zs, zt from that equilibrium cancels g in the vehicle
 * equations and leaves F - (Ms + Mt) g = Kt (z_d - zt) + Ct (z_d' - zt') as the vehicle's
 * input, while the beam is loaded by the total F: the weight is a constant force on the
 * beam, and its deflection (a function of position on a span) is felt by the vehicle
 * through z_d.  Off the span the road is rigid (z_d = z0, w = 0) and the modes vibrate
 * freely (not needed after the exit).
 * Method:   trapezoidal rule (Newmark average acceleration, A-stable, second order) on
 *           the whole state [vehicle, q_n, q_n'], with the one contact force F treated
 *           implicitly: every mode couples to the vehicle only through F, so each step is a
 *           block-diagonal solve plus one scalar equation for F (Sherman-Morrison), O(modes)
 *           per step, no allocation in the loop.  sin(k_n s), cos(k_n s) by rotation (no trig
 *           per mode).  Sub-steps: nsub per road sample, the smallest with
 *           h <= 2 pi / (ppc omega_ref), omega_ref the largest of the lowest beam frequency
 *           omega_1, the tyre-on-wheel frequency sqrt((Ks + Kt)/Mt), the body frequency
 *           sqrt(Ks/Ms), the highest modal forcing frequency k_N v, and the decay rates C/m,
 *           (Cs + Ct)/Mt, Cs/Ms: every frequency the solution carries is resolved by ppc steps
 *           per period (phase error ~ (2 pi/ppc)^2/12); higher modes respond quasi-statically
 *           and the scheme stays stable for them.  The road is piecewise linear between
 *           samples (z0_x the slope of the current interval).
 * Given:    car[6], beam[4] (see above; Ms, Mt, Kt, EI, m > 0; Ks, K, Cs, Ct, C >= 0),
 *           L [m] > 0, xs [m] >= 0 the span start measured from the first sample,
 *           speed v [m/s] > 0, g [m/s^2] >= 0, z0[n] road elevation [m] (up positive) at
 *           x_i = i dx, n >= 2, dx [m] > 0, modes >= 0 (0: rigid road), ppc >= 4 steps per
 *           shortest period; initial state: static equilibrium on the first sample
 *           (zs = zt = z0[0], at rest), beam at rest.
 * Returned: at t_i = i dx / v: zd[n] [m] the road under the tyre, w[n] [m] the deflection
 *           under the tyre (0 off the span), force[n] [N] the total contact force (with the
 *           central slope at interior samples for the Ct term), zs[n], zt[n] [m]; *nsub the
 *           sub-steps per sample used (nsub may be NULL).  zd = z0 - w exactly.
 * Status:   DR_OK, DR_WARN_LIFTOFF (force < 0 somewhere: outputs valid, the linear contact
 *           model is not), DR_ERR_ARG, DR_ERR_SIZE, DR_ERR_NONFINITE, DR_ERR_NOMEM,
 *           DR_ERR_SINGULAR (the scalar contact equation degenerated). */
int dr_coupled_span(const double car[6], const double beam[4], double L, double xs,
                    double speed, double g, const double *z0, size_t n, double dx,
                    size_t modes, double ppc, double *zd, double *w, double *force,
                    double *zs, double *zt, size_t *nsub);

/* @@coupling-api@@ */


#ifdef __cplusplus
}
#endif
#endif /* DYNROUGH_H */
