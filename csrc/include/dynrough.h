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
/* Physical parameters of a quarter car (one wheel station), SI.
 * ms sprung mass [kg] > 0, mt unsprung (wheel) mass [kg] > 0,
 * ks suspension stiffness [N/m] > 0, cs suspension damping [N s/m] >= 0,
 * kt tyre stiffness [N/m] > 0, ct tyre damping [N s/m] >= 0.
 * Equations of motion (physics.md section 3), z the road under the tyre:
 *   ms zs'' = -ks (zs - zt) - cs (zs' - zt')
 *   mt zt'' =  kt (z - zt) + ct (z' - zt') - ks (zt - zs) - cs (zt' - zs')   */
typedef struct {
    double ms, mt, ks, cs, kt, ct;
} dr_quarter_car;

/* Check a parameter set.  Status: DR_OK, DR_ERR_ARG (a mass or stiffness not
 * > 0, a damping < 0, or a non-finite value). */
int dr_qc_check(const dr_quarter_car *car);

/* Receptances of the sprung and unsprung mass to a road input z = Z e^{i w t}
 * (paper eq. 4-5): Hs = D2 D4 / Delta, Ht = D1 D4 / Delta, dimensionless.
 * Delta = D1 D3 - D2^2 is evaluated from its expanded real and imaginary
 * parts (the characteristic polynomial, real part in product form), so no
 * D1 D3 - D2^2 cancellation occurs.
 * Given:    car, omega[n] angular frequencies [rad/s] (any sign, finite).
 * Returned: hs[2n], ht[2n] complex values interleaved (re, im), i.e. the
 *           layout of a C99 double complex / numpy complex128 array.
 * Status:   DR_OK, DR_ERR_ARG (also for a NULL output), DR_ERR_NONFINITE.
 * Runs on two threads when n is large. */
int dr_qc_frf(const dr_quarter_car *car, const double *omega, size_t n,
              double *hs, double *ht);

enum { DR_TYRE_FORCE_CORRECTED = 0, DR_TYRE_FORCE_PAPER = 1 };

/* Dynamic tyre force per unit road amplitude, T = F_dyn / Z [N/m], complex.
 * DR_TYRE_FORCE_CORRECTED: T = (kt + i w ct)(1 - Ht) = -w^2 (ms Hs + mt Ht),
 *   evaluated as -w^2 D4 ((ms + mt)(ks + i w cs) - ms mt w^2) / Delta
 *   (no 1 - Ht cancellation; |T| ~ w^2 (ms + mt) as w -> 0).
 * DR_TYRE_FORCE_PAPER: the paper's eq. 8, F = kt zt + ct zt', T = D4 Ht, whose
 *   |T|^2 = (kt^2 + ct^2 w^2)|Ht|^2 is eq. 9 as printed (tends to kt, wrong).
 * Given:    car, omega[n] [rad/s], definition DR_TYRE_FORCE_*.
 * Returned: t[2n] interleaved complex [N/m].
 * Status:   DR_OK, DR_ERR_ARG, DR_ERR_NONFINITE. */
int dr_qc_tyre_force_frf(const dr_quarter_car *car, const double *omega, size_t n,
                         int definition, double *t);

/* Response quantities of dr_qc_response_psd, in the order of the output blocks. */
enum {
    DR_QC_BODY_DISP = 0,   /* zs, |Hs|^2 G                     [m^2/Hz]       */
    DR_QC_BODY_VEL,        /* zs', w^2 |Hs|^2 G                [(m/s)^2/Hz]   */
    DR_QC_BODY_ACC,        /* zs'', w^4 |Hs|^2 G               [(m/s^2)^2/Hz] */
    DR_QC_WHEEL_DISP,      /* zt, |Ht|^2 G                     [m^2/Hz]       */
    DR_QC_WHEEL_VEL,       /* zt'                              [(m/s)^2/Hz]   */
    DR_QC_WHEEL_ACC,       /* zt''                             [(m/s^2)^2/Hz] */
    DR_QC_SUSPENSION,      /* zs - zt, |Hs - Ht|^2 G           [m^2/Hz]       */
    DR_QC_TYRE_DEFL,       /* zt - z, |Ht - 1|^2 G             [m^2/Hz]       */
    DR_QC_LOAD,            /* F_dyn, |T|^2 G                   [N^2/Hz]       */
    DR_QC_NRESP
};

/* One-sided response PSDs of the quarter car to a road of one-sided temporal
 * PSD G(f) (physics.md section 1: var = int_0^inf G df; paper eq. 6-7, 9).
 * Given:    car, f[n] temporal frequencies [Hz] (>= 0, finite), g[n] road PSD
 *           [m^2/Hz] (>= 0, finite), definition DR_TYRE_FORCE_* for the load.
 * Returned: out[q][n] for each quantity q of the enum above (DR_QC_NRESP
 *           separate caller-allocated arrays), per Hz, one-sided.  Divide by
 *           2 pi for the angular form S(w) = G(f) / (2 pi).
 * Status:   DR_OK, DR_ERR_ARG (also for a NULL output), DR_ERR_NONFINITE.
 * Runs on two threads when n is large. */
int dr_qc_response_psd(const dr_quarter_car *car, const double *f, const double *g,
                       size_t n, int definition, double *const out[DR_QC_NRESP]);

/* Trapezoidal integral of m curves sampled on one grid: var[q] = int y_q df.
 * Given:    f[n] increasing abscissae (n >= 1; n = 1 gives 0), y[m * n] (block q
 *           at y + q n).
 * Returned: var[m].
 * Status:   DR_OK, DR_ERR_SIZE (n = 0). */
int dr_trapezoid(const double *f, size_t n, const double *y, size_t m, double *var);

/* Matrix exponential E = e^M of a real square matrix (row-major, n x n,
 * 1 <= n <= DR_EXPM_NMAX), by scaling and squaring with the degree-13 Pade
 * approximant (Higham 2005).  Status: DR_OK, DR_ERR_SIZE, DR_ERR_NONFINITE,
 * DR_ERR_SINGULAR (Pade denominator singular, not expected). */
#define DR_EXPM_NMAX 16
int dr_expm(const double *m, size_t n, double *e);

/* Natural frequencies of the quarter car.
 * Returned: f_undamped[2] the undamped body and wheel-hop frequencies [Hz]
 *           (cs = ct = 0); f_damped[2] the damped frequencies |Im s| / 2 pi [Hz]
 *           of the roots s of det(s^2 M + s C + K) = 0 (0 for an overdamped
 *           mode), body mode first; zeta[2] their damping ratios
 *           -Re(s1 + s2) / (2 sqrt(s1 s2)) (> 1 when overdamped).
 * Status:   DR_OK, DR_ERR_ARG. */
int dr_qc_modes(const dr_quarter_car *car, double f_undamped[2], double f_damped[2],
                double zeta[2]);

/* Continuous state space of the quarter car, x' = A x + B u, with the state
 * x = [zs, zt, zs', zt'] measured from static equilibrium [m, m, m/s, m/s] and
 * the input u = [z, z'] (road under the tyre [m] and its rate [m/s]).
 * Returned: a[16] row-major 4x4 [1/s^2, 1/s, 1], b[8] row-major 4x2.
 * Status:   DR_OK, DR_ERR_ARG. */
int dr_qc_state_space(const dr_quarter_car *car, double a[16], double b[8]);

/* Exact discretisation of dr_qc_state_space for a time step dt [s] > 0 with
 * first-order hold (each input component linear between samples):
 *   x[k+1] = phi x[k] + gam0 u[k] + gam1 u[k+1],
 * phi = e^{A dt}, gam0 = G1 - G2, gam1 = G2, where G1 = int_0^dt e^{A s} ds B
 * and G2 = (1/dt) int_0^dt e^{A (dt - s)} s ds B, all from one exponential of
 * the 8x8 augmented matrix [[A dt, B dt, 0], [0, 0, I], [0, 0, 0]].
 * For a road z linear between samples (so z' is the constant slope
 * (z[k+1] - z[k]) / dt on the step) the exact update is
 *   x[k+1] = phi x[k] + g1[:,0] z[k] + (g2[:,0] + g1[:,1] / dt)(z[k+1] - z[k]);
 * g1 and g2 are therefore returned too (any of the outputs may be NULL).
 * Returned: phi[16] (row-major 4x4), gam0[8], gam1[8], g1[8], g2[8] (4x2).
 * Status:   DR_OK, DR_ERR_ARG. */
int dr_qc_discretize(const dr_quarter_car *car, double dt, double phi[16],
                     double gam0[8], double gam1[8], double g1[8], double g2[8]);

/* Number of output columns of dr_qc_simulate, in this order. */
enum {
    DR_SIM_ZS = 0, DR_SIM_ZT, DR_SIM_VS, DR_SIM_VT, DR_SIM_AS, DR_SIM_AT,
    DR_SIM_FDYN, DR_SIM_NOUT
};

/* Time-domain response of the quarter car to a road z sampled every dt,
 * linear between samples (exact discretisation of dr_qc_discretize:
 * unconditionally stable, exact for the piecewise-linear input).
 * Given:    car; z[n] road under the tyre [m] (n >= 1, finite); zdot[n] its rate
 *           [m/s] at the samples, or NULL: then zdot is the mean of the slopes
 *           of the two adjacent steps (one-sided at the ends), used only for the
 *           accelerations and F_dyn at the samples (the state update uses the
 *           exact slope of each step); dt [s] > 0; x0[4] initial state
 *           [zs, zt, zs', zt'] or NULL for static equilibrium on the first
 *           sample (zs = zt = z[0], at rest); g gravity [m/s^2] >= 0 for the
 *           lift-off test.
 * Returned: out[DR_SIM_NOUT * n], block q (out + q n): zs, zt [m], zs', zt'
 *           [m/s], zs'', zt'' [m/s^2] from the equations of motion, and
 *           F_dyn = kt (z - zt) + ct (z' - zt') [N] (= ms zs'' + mt zt'' to
 *           rounding); lift[n] (may be NULL): 1 where the total tyre force
 *           (ms + mt) g + F_dyn < 0, else 0; *n_lift (may be NULL) the count.
 * Status:   DR_OK, DR_WARN_LIFTOFF (outputs valid; the linear model does not
 *           hold where lift is set), DR_ERR_ARG, DR_ERR_SIZE, DR_ERR_NONFINITE. */
int dr_qc_simulate(const dr_quarter_car *car, const double *z, const double *zdot,
                   size_t n, double dt, const double *x0, double g, double *out,
                   unsigned char *lift, size_t *n_lift);

/* The ASTM E1926 reference ("golden") quarter car per unit sprung mass:
 * ms = 1, mt = 0.15, ks = 63.3, cs = 6.0, kt = 653, ct = 0 (SI per kg). */
void dr_iri_golden_car(dr_quarter_car *car);

/* Reference speed of the IRI simulation: 80 km/h in m/s. */
#define DR_IRI_SPEED (80.0 / 3.6)

/* Number of slope steps the IRI simulation takes on n samples:
 * n - k with k = max(1, round(base_length / dx)) (0 if n <= k). */
size_t dr_iri_nsteps(size_t n, double dx, double base_length);

/* International Roughness Index (ASTM E1926, Sayers 1986; physics.md section 3).
 * The golden car runs at 80 km/h over the profile slope after a moving average
 * of base length base_length: slope s[i] = (y[i+k] - y[i]) / (k dx),
 * k = max(1, round(base_length / dx)) (k = 1, no filter, when dx >= base_length
 * / 1.5; base_length = 0 switches the filter off), one step of dx / v per
 * sample.  The state starts at z1 = z3 = (y(L0) - y(0)) / L0, rates 0, with
 * L0 = min(init_length, (n - 1) dx) and y(L0) linearly interpolated.  Per step
 * rs[i] = |z1 - z3| after the update; IRI = 1000 mean(rs) [m/km].
 * Given:    y[n] elevations [m] (n >= 2, finite), dx [m] > 0, base_length [m]
 *           >= 0, init_length [m] > 0 (ASTM: 11), seg_steps, nseg: the steps
 *           are cut into nseg consecutive segments of seg_steps steps each
 *           (the last one may be shorter; seg_steps = 0: one segment of all
 *           steps, nseg must then be 1); steps beyond nseg * seg_steps
 *           belong to no segment.  restart = 0: the run is continuous across
 *           segments (initialised once, at the first sample); restart = 1:
 *           each segment is an independent run initialised from its own first
 *           sample (the slope over init_length from there, reaching beyond the
 *           segment if needed).  cum is only meaningful with restart = 0.
 * Returned: iri[nseg] the IRI of each segment [m/km] (may be NULL),
 *           cum[nsteps] (may be NULL) the cumulative IRI of steps 0..i [m/km].
 * Status:   DR_OK, DR_ERR_ARG, DR_ERR_SIZE (fewer than 1 step, nseg = 0, or a
 *           segment starting beyond the last step), DR_ERR_NONFINITE.
 * Without cum the recurrence advances four steps per dependency link (same
 * results to rounding); the exact discretisation is dr_qc_discretize of
 * dr_iri_golden_car at dt = dx / DR_IRI_SPEED. */
int dr_iri(const double *y, size_t n, double dx, double base_length, double init_length,
           size_t seg_steps, size_t nseg, int restart, double *iri, double *cum);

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
