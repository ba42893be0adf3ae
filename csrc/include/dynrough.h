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
    DR_ERR_RANGE = -10,       /* finite inputs gave a non-finite result (overflow) */
    DR_ERR_INTERRUPTED = -11, /* stopped early by dr_interrupt_request (SIGINT) */
    /* warnings */
    DR_WARN_LIFTOFF = 1,      /* total tyre force became negative (wheel lift-off) */
    DR_WARN_CRITICAL = 2,     /* speed at or above the critical speed of the beam */
    DR_WARN_TRUNCATED = 3     /* modal series truncated before reaching its tolerance */
};

/* Given: a status code.  Returned: a static, human-readable sentence. */
const char *dr_strerror(int status);

/* Interrupts.  Long kernels poll one process-wide flag about every 10 ms of
 * work (and their worker threads too) and return DR_ERR_INTERRUPTED, outputs
 * unusable, when it is set.  dr_interrupt_request is async-signal-safe: a
 * SIGINT handler may call it.  The flag stays set until dr_interrupt_clear. */
void dr_interrupt_request(void);
void dr_interrupt_clear(void);
int dr_interrupt_pending(void);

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
 * (a fast FFTW length), in O(log^3 n) steps; 0 for n > 2^62. */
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

/* Causal FIR filtering by overlap-save, streamable (the state is the input history).
 * A plan holds nk kernels k_i[0..L-1] as spectra for FFTs of length B (B >= L; each block
 * yields B - L + 1 outputs); it is immutable once made, so threads may share it.
 *   y_i[j] = sum_{t=0}^{L-1} k_i[t] x[j - t],
 * with x[j] for j < 0 from the history hist[0..L-2] = x[-(L-1)..-1] (zeros for a start from
 * rest).  dr_fir_run consumes n inputs, writes n outputs per kernel and replaces hist by the
 * last L - 1 inputs, so consecutive calls on consecutive chunks give the outputs of one call
 * on the whole signal (to rounding: each block is its own FFT).
 * Given:    kernels[nk * L] (row i = kernel i), 1 <= nk <= 64, L >= 1, L <= B <= INT_MAX;
 *           lines = 1 if every kernel has zero sum and zero first moment (it annihilates a
 *           straight line, as the car's does): each block's input is then taken about the
 *           line through its first and last samples, which changes the outputs by rounding
 *           only and keeps the FFT's rounding relative to the signal about that line.
 * Returned: *out, destroy with dr_fir_plan_destroy.
 * Status:   DR_OK, DR_ERR_ARG, DR_ERR_SIZE, DR_ERR_NONFINITE, DR_ERR_NOMEM, DR_ERR_FFTW. */
typedef struct dr_fir_plan dr_fir_plan;
int dr_fir_plan_create(const double *kernels, size_t nk, size_t L, size_t B, int lines,
                       dr_fir_plan **out);
void dr_fir_plan_destroy(dr_fir_plan *p);
size_t dr_fir_plan_length(const dr_fir_plan *p); /* L */
size_t dr_fir_plan_block(const dr_fir_plan *p);  /* B */
size_t dr_fir_plan_count(const dr_fir_plan *p);  /* nk */

/* Run a plan on x[n] (any unit), blocks split over nthreads >= 1 (results do not depend on
 * the thread count: every block is computed alike).
 * Given:    plan, hist[L - 1] (updated), x[n].
 * Returned: y[nk * n] (row i = kernel i), unit of x times unit of the kernels.
 * Status:   DR_OK, DR_ERR_ARG, DR_ERR_NONFINITE, DR_ERR_NOMEM, DR_ERR_THREAD,
 *           DR_ERR_INTERRUPTED, DR_ERR_RANGE. */
int dr_fir_run(const dr_fir_plan *p, double *hist, const double *x, size_t n, double *y,
               int nthreads);

/* ------------------------------------------------------------------ */
/* Road: PSD estimation, band averaging, fit, synthesis               */
/* ------------------------------------------------------------------ */
enum { DR_DETREND_NONE = 0, DR_DETREND_CONSTANT = 1, DR_DETREND_LINEAR = 2 };

/* Remove the mean (CONSTANT) or the least-squares straight line (LINEAR, over
 * the sample index) from z.
 * Given:    z[n] (any unit), n >= 1 (>= 2 for LINEAR), kind DR_DETREND_*.
 * Returned: out[n], same unit; out may alias z.
 * Status:   DR_OK, DR_ERR_SIZE, DR_ERR_ARG (unknown kind), DR_ERR_RANGE (finite z so
 *           near the double range that the mean, slope or residual overflowed). */
int dr_detrend(const double *z, size_t n, int kind, double *out);

enum { DR_WINDOW_BOXCAR = 0, DR_WINDOW_HANN = 1, DR_WINDOW_HAMMING = 2 };

/* A periodic window (scipy.signal.get_window(name, m), i.e. sym=False):
 * Hann w_j = 0.5 - 0.5 cos(2 pi j/m), Hamming 0.54 - 0.46 cos(2 pi j/m), boxcar 1.
 * Given:    kind DR_WINDOW_*, length m >= 1.
 * Returned: w[m], dimensionless.
 * Status:   DR_OK, DR_ERR_SIZE (m = 0), DR_ERR_ARG (unknown kind). */
int dr_window(int kind, size_t m, double *w);

/* Sizing helper of dr_welch.
 * Given:    n samples, segment length nperseg (1 <= nperseg <= n, <= INT_MAX),
 *           noverlap < nperseg samples shared by consecutive segments.
 * Returned: *nbins = nperseg/2 + 1 one-sided bins, *nseg = (n - noverlap) /
 *           (nperseg - noverlap) segments (samples after the last segment unused).
 * Status:   DR_OK, DR_ERR_SIZE, DR_ERR_ARG (noverlap >= nperseg). */
int dr_welch_size(size_t n, size_t nperseg, size_t noverlap, size_t *nbins, size_t *nseg);

/* Welch's averaged periodogram (one segment of nperseg = n, noverlap = 0 is the
 * periodogram), exactly scipy.signal.welch(z, fs=1/dx, window, nperseg, noverlap,
 * detrend, scaling='density', return_onesided=True, average='mean'): each segment
 * is detrended (dr_detrend's least squares over the sample index, fused here with
 * the windowing), windowed, transformed (one cached r2c plan), and G_k = 2 dx |X_k|^2 / sum w_j^2 (not doubled at DC and,
 * for even nperseg, Nyquist), averaged over the segments.  Extra memory O(nperseg).
 * Given:    z[n] elevations [m]; dx sample interval [m] > 0; nperseg, noverlap as in
 *           dr_welch_size; window DR_WINDOW_*; detrend DR_DETREND_* (LINEAR needs
 *           nperseg >= 2).
 * Returned: freq[nbins] spatial frequencies k/(nperseg dx) [cycles/m];
 *           G[nbins] one-sided spatial PSD [m^3] (var z = integral G dn);
 *           *nseg number of segments averaged (may be NULL).
 * Status:   DR_OK, DR_ERR_SIZE, DR_ERR_ARG, DR_ERR_NONFINITE, DR_ERR_RANGE (finite
 *           elevations so large that a segment sum or the PSD overflows), DR_ERR_NOMEM,
 *           DR_ERR_FFTW, DR_ERR_INTERRUPTED.  Same code as the streaming state below. */
int dr_welch(const double *z, size_t n, double dx, size_t nperseg, size_t noverlap,
             int window, int detrend, double *freq, double *G, size_t *nseg);

/* Fractional-octave bands, base 2 (ISO 8608): for 1/b octave, band k has the centre
 * n_c = 2^(k/b) cycles/m and the edges 2^((k -+ 1/2)/b), so the octave centres are
 * ... 0.125, 0.25, 0.5, 1, 2 cycles/m, and the ISO classification range
 * 0.011..2.83 cycles/m is the octave bands 2^-6 .. 2^1 (edges 2^-6.5 .. 2^1.5).
 * Sizing helper: the bands from the lowest positive n to the highest.
 * Given:    n[m] frequencies [cycles/m] (entries <= 0 ignored); fraction b in 1..24.
 * Returned: *kfirst index of the first band, *nbands number of bands.
 * Status:   DR_OK, DR_ERR_ARG (b), DR_ERR_NONFINITE, DR_ERR_SIZE (no n > 0). */
int dr_band_range(const double *n, size_t m, int fraction, long *kfirst, size_t *nbands);

/* Band averages: the arithmetic mean of G over the bins with lower <= n < upper.
 * Given:    n[m] [cycles/m], G[m] [m^3] (any PSD unit), b, kfirst and nbands as from
 *           dr_band_range (bins outside the bands are ignored).
 * Returned: centre, lower, upper [nbands] [cycles/m]; mean[nbands] [unit of G],
 *           0 for an empty band; count[nbands] bins in each band (as doubles).
 * Status:   DR_OK, DR_ERR_ARG, DR_ERR_NONFINITE. */
int dr_band_average(const double *n, const double *G, size_t m, int fraction, long kfirst,
                    size_t nbands, double *centre, double *lower, double *upper,
                    double *mean, double *count);

enum { DR_FIT_TWO_SLOPE = 0, DR_FIT_ONE_SLOPE = 1, DR_FIT_FIXED = 2 };

/* Least squares in log-log of the two-slope law (paper eq. 1), continuous at n0:
 * ln G = a - w1 min(l, 0) - w2 max(l, 0), l = ln(n/n0).  TWO_SLOPE fits a, w1, w2
 * (closed-form 3x3 normal equations); ONE_SLOPE fits a and w = w1 = w2; FIXED fits
 * a only with w1 = w2 = w_fixed (ISO 8608: n0 = 0.1, w = 2).  Unweighted.
 * Given:    n[m] > 0 [cycles/m], G[m] > 0 [m^3]; m >= 2 (>= 3 for TWO_SLOPE);
 *           n0 > 0 [cycles/m]; mode DR_FIT_*; w_fixed (FIXED only, else ignored).
 * Returned: out[4] = {G(n0) [m^3], w1, w2, r^2 of ln G}; r^2 = 1 - SS_res/SS_tot
 *           (1 if SS_tot = SS_res = 0, 0 if only SS_tot = 0; may be < 0 for FIXED).
 * Status:   DR_OK, DR_ERR_SIZE, DR_ERR_ARG (n, G <= 0, bad n0 or mode),
 *           DR_ERR_NONFINITE, DR_ERR_SINGULAR (TWO_SLOPE without points on both
 *           sides of n0, or all l equal). */
int dr_fit_two_slope(const double *n, const double *G, size_t m, double n0, int mode,
                     double w_fixed, double *out);

/* The two-slope law G = G0 (n/n0)^-w1 for n <= n0, G0 (n/n0)^-w2 for n > n0.
 * Given:    n[m] [cycles/m]; G0 >= 0 [m^3]; n0 > 0 [cycles/m]; w1, w2 (finite).
 * Returned: G[m] [m^3]; 0 where n <= 0 (the law has no mean-elevation term).
 * Status:   DR_OK, DR_ERR_ARG, DR_ERR_NONFINITE, DR_ERR_RANGE (a G overflowed: n so
 *           near 0, or G0 so large, that the power law leaves the double range). */
int dr_two_slope(const double *n, size_t m, double G0, double n0, double w1, double w2,
                 double *G);

/* Log-log (power-law) interpolation of a tabulated PSD.
 * Given:    nt[mt] strictly increasing > 0 [cycles/m], Gt[mt] > 0 [m^3], mt >= 2;
 *           queries n[m] [cycles/m]; extrapolate: 0 -> G = 0 outside [nt_0, nt_last],
 *           1 -> the end segments' power laws continue.
 * Returned: G[m] [m^3]; 0 where n <= 0.
 * Status:   DR_OK, DR_ERR_SIZE, DR_ERR_ARG (table not increasing or not > 0),
 *           DR_ERR_NONFINITE, DR_ERR_RANGE (an extrapolated or interpolated G overflowed). */
int dr_loglog_interp(const double *nt, const double *Gt, size_t mt, const double *n, size_t m,
                     int extrapolate, double *G);

/* Random phases of dr_synthesize: phi[k-1] = phase of harmonic k, k = 1..m.
 * Generator: xoshiro256** seeded by splitmix64(seed) (four outputs); phase =
 * 2 pi (u >> 11) 2^-53, uniform on [0, 2 pi) [rad]; bit-identical on every platform.
 * Status:   DR_OK. */
int dr_random_phases(unsigned long long seed, size_t m, double *phi);

/* Sizing helper of dr_synthesize.  Given N >= 2 samples (<= INT_MAX).
 * Returned: *m = N/2 + 1 (harmonics k = 0..N/2).  Status: DR_OK, DR_ERR_SIZE. */
int dr_synth_size(size_t N, size_t *m);

/* Random-phase harmonic superposition (physics.md section 2): the inverse real FFT
 * of the random-phase spectrum, computed as one forward r2c of length N (Hartley trick):
 * z_j = sum_{k=1}^{N/2} A_k cos(2 pi k j/N + phi_k), A_k = sqrt(2 G_k dn), dn = 1/(N dx),
 * phi_k from dr_random_phases(seed) (drawn for every k, so a zeroed G_k leaves
 * the other phases unchanged; cos and sin of phi_k by table and polynomial, to rounding).  The profile is N dx periodic; its mean square is
 * sum_k G_k dn exactly (the even-N Nyquist term: A^2 cos^2 phi, expected A^2/2).
 * Given:    G[m] target one-sided PSD [m^3] at n_k = k/(N dx) (G[0] ignored; >= 0),
 *           m = N/2 + 1; N >= 2; dx > 0 [m]; seed any 64-bit value.
 * Returned: z[N] elevations [m].
 * Status:   DR_OK, DR_ERR_SIZE, DR_ERR_ARG (dx, G < 0), DR_ERR_NONFINITE,
 *           DR_ERR_RANGE (finite G whose profile overflows), DR_ERR_NOMEM, DR_ERR_FFTW,
 *           DR_ERR_INTERRUPTED (polled every 2^16 harmonics; the FFT itself is one call). */
int dr_synthesize(const double *G, size_t m, size_t N, double dx, unsigned long long seed,
                  double *z);

/* dr_synthesize for the two-slope law G = G0 (n/n0)^-w1 (n <= n0), G0 (n/n0)^-w2
 * (n > n0), kept for nlo <= n_k <= nhi and 0 elsewhere, evaluated inside the loop
 * (no G array): the same profile as dr_synthesize of dr_two_slope's G, to rounding.
 * Given:    G0 >= 0 [m^3]; n0 > 0 [cycles/m]; w1, w2 finite; 0 <= nlo < nhi
 *           [cycles/m] (nhi may be +inf); N >= 2; dx > 0 [m]; seed.
 * Returned: z[N] elevations [m].
 * Status:   DR_OK, DR_ERR_SIZE, DR_ERR_ARG, DR_ERR_RANGE (the profile overflows: G0 too
 *           large), DR_ERR_NOMEM, DR_ERR_FFTW, DR_ERR_INTERRUPTED. */
int dr_synthesize_two_slope(double G0, double n0, double w1, double w2, double nlo, double nhi,
                            size_t N, double dx, unsigned long long seed, double *z);

/* ---- Welch: streaming state, threads, many rows ------------------------------ */

/* The state of a Welch estimate fed in consecutive chunks (zlib's z_stream model:
 * init -> update any number of times -> finish).  Segments start every
 * nperseg - noverlap samples of the whole record and may span chunk seams; the held
 * samples (fewer than nperseg) wait in `carry`.  Every field is plain data and the two
 * buffers are the caller's, so a state can be copied, saved and resumed elsewhere.
 *   acc[k], k < nb = nperseg/2 + 1: the sum of |X_k|^2 over the complete blocks of 32
 *   segments so far (unscaled), acc[nb + k] that of the open block (segments are summed
 *   in blocks, by their index in the record, so that threads and chunking do not change
 *   the rounding).
 * Memory: nperseg + 2 (nperseg/2 + 1) doubles, whatever the record length. */
typedef struct {
    size_t nperseg, noverlap;  /* segment length, overlap [samples] */
    int window, detrend;       /* DR_WINDOW_*, DR_DETREND_* */
    double dx;                 /* sample interval [m] */
    size_t nseg;               /* segments accumulated */
    size_t nheld;              /* samples held in carry, < nperseg */
    unsigned long long nseen;  /* samples fed so far */
    int varied;                /* 1 once a sample differs from the first one */
    double first;              /* the record's first sample [m] */
    double *carry;             /* [nperseg], caller-owned */
    double *acc;               /* [2 (nperseg/2 + 1)], caller-owned */
} dr_welch_state;

/* Start a Welch estimate.
 * Given:    settings as dr_welch (nperseg <= INT_MAX, noverlap < nperseg, window, detrend,
 *           dx > 0 [m]); carry[nperseg] and acc[2 (nperseg/2+1)] caller-owned buffers.
 * Returned: *st ready for dr_welch_update; acc zeroed.
 * Status:   DR_OK, DR_ERR_SIZE, DR_ERR_ARG. */
int dr_welch_init(dr_welch_state *st, size_t nperseg, size_t noverlap, int window, int detrend,
                  double dx, double *carry, double *acc);

/* Feed the next n consecutive samples z[n] [m] (any n >= 0).  Complete segments are
 * detrended, windowed, transformed and added to acc; segments split over `nthreads`
 * threads (1..64; one FFTW plan, thread-private buffers), with results bit-identical
 * for every thread count and every chunking.  Polls the interrupt flag every segment.
 * Status:   DR_OK, DR_ERR_ARG (bad state), DR_ERR_NONFINITE (NaN/Inf in a segment),
 *           DR_ERR_RANGE (finite samples whose segment sums overflow), DR_ERR_NOMEM,
 *           DR_ERR_FFTW, DR_ERR_INTERRUPTED (the state is then unusable). */
int dr_welch_update(dr_welch_state *st, const double *z, size_t n, int nthreads);

/* The spectrum of everything fed so far (the state is not changed, so more chunks may
 * follow).  Samples after the last complete segment are unused (as scipy does).
 * Returned: freq[nbins] k/(nperseg dx) [cycles/m]; G[nbins] one-sided PSD [m^3];
 *           *nseg segments averaged (may be NULL).
 * Status:   DR_OK, DR_ERR_ARG, DR_ERR_SIZE (no complete segment yet), DR_ERR_NONFINITE
 *           (a held, unused sample is NaN/Inf), DR_ERR_RANGE (the PSD overflows). */
int dr_welch_finish(const dr_welch_state *st, double *freq, double *G, size_t *nseg);

/* dr_welch on `rows` records of n samples each, stored row after row (z[rows][n]):
 * one spectrum per row, G[rows][nbins].  rows == 1: the segments of the one record split
 * over nthreads threads; rows > 1: the rows split over the threads.  Bit-identical to
 * dr_welch on each row, for any nthreads.
 * Returned: freq[nbins]; G[rows * nbins]; *nseg segments per row (may be NULL);
 *           *first_constant the first row whose samples are all equal, or -1 (may be NULL).
 * Status:   as dr_welch, plus DR_ERR_INTERRUPTED. */
int dr_welch_many(const double *z, size_t rows, size_t n, double dx, size_t nperseg,
                  size_t noverlap, int window, int detrend, int nthreads, double *freq, double *G,
                  size_t *nseg, long *first_constant);

/* Statistics of a Welch estimate of a Gaussian process.
 * Given:    nperseg, noverlap, window, nseg >= 1 segments averaged.
 * Returned: *keff the equivalent number of independent segments (Welch 1967:
 *           var G_k / (E G_k)^2 = 1/keff); *bincorr = 1 + 2 sum_{l>0} of the squared
 *           correlation of bin powers l bins apart (Hann 1.94, boxcar 1), so a mean of M
 *           neighbouring bins has relative variance ~ bincorr / (M keff).  Either may be NULL.
 * Status:   DR_OK, DR_ERR_ARG, DR_ERR_NOMEM. */
int dr_welch_dof(size_t nperseg, size_t noverlap, int window, size_t nseg, double *keff,
                 double *bincorr);

/* SIMD level of the PSD kernels: limit >= 0 caps it (0 scalar, 1 AVX2+FMA; for tests:
 * process-wide, not to be changed while a kernel runs), limit < 0 only asks.
 * Returned: the level the kernels use now: the lower of this cap and the machine-wide
 * dr_simd_level() (so dr_simd_limit caps these kernels too). */
int dr_psd_simd(int limit);

/* ---- the two-slope fit to Welch bins --------------------------------------- */

/* Fit of the two-slope law (paper eq. 1, continuous at n0) to the bins of a Welch
 * estimate, free of the biases of a log-log fit to band averages:
 *   - the model is the *expected estimate* of the law, E G_k = law(n_k) c_k: for the Hann
 *     window c_k = 1 + w(w+1)/(6k^2) + w(w+1)(w+2)(w+3)/(72k^4) (the window's smoothing of
 *     a local power law n^-w, k = n/dn) plus, within 8 bins of n0, the kink's first-order
 *     term (w1 - w2)/k0 R(|k - k0|) law(n0)/law(n_k) (R the Hann kernel's ramp response);
 *     c_k = 1 for boxcar and Hamming;
 *   - the estimating equations are the gamma quasi-likelihood's (Whittle's), with the
 *     log link: sum_k wt_k x_k (G_k / E G_k - 1) = 0 -- unbiased for any distribution of
 *     the G_k about their mean, so no log-of-average bias for few segments;
 *   - wt_k = 1/(bins in k's 1/fraction-octave band): every band weighs the same, as in
 *     ISO 8608's band-average fits, but the law is compared bin by bin (a power law
 *     averaged over a band is not the law at the band centre).
 * Given:    n[m] > 0 strictly increasing [cycles/m], G[m] >= 0 [m^3] (the bins to fit);
 *           dn bin spacing [cycles/m]; window DR_WINDOW_*; fraction 1..24; n0 > 0
 *           [cycles/m]; mode DR_FIT_*; w_fixed (FIXED only).  m >= 3 (TWO), 2 (ONE), 1.
 * Returned: out[5] = {G(n0) [m^3], w1, w2, r^2, nbands}: r^2 of ln(band mean of G)
 *           against ln(band mean of E G) over the non-empty bands; nbands the bands
 *           holding bins; mu[m] (may be NULL) E G_k of the fitted law [m^3].
 * Status:   DR_OK, DR_ERR_ARG (n, G, dn, n0, mode; all G = 0), DR_ERR_SIZE,
 *           DR_ERR_NONFINITE, DR_ERR_SINGULAR (no bins on one side of n0),
 *           DR_ERR_NOCONVERGE, DR_ERR_RANGE, DR_ERR_NOMEM. */
int dr_psd_fit(const double *n, const double *G, size_t m, double dn, int window, int fraction,
               double n0, int mode, double w_fixed, double *out, double *mu);

/* The bins of a Welch estimate that carry the road's content, for a default fit band.
 * 1. Band means (1/fraction octave) of the given bins; a band is empty if its variance
 *    per octave (mean G x mean n) is below 1e-12 of the largest, and a cliff separates
 *    neighbouring bands whose log-log slope exceeds 10 in magnitude (an empty band
 *    seen through the window's leakage, a band edge of synthesis, a brick-wall filter);
 *    the longest run of non-empty bands without a cliff is kept.
 * 2. The two-slope law is fitted to the run (dr_psd_fit; one slope if n0 is outside
 *    it), and an end band is dropped while its mean departs from the band mean of the
 *    fitted E G by more than max(ln(1 + tol), 3 sigma_b) in ln, sigma_b^2 =
 *    bincorr / (M_b keff) the band mean's relative variance (an anti-alias roll-off, a
 *    noise floor, the low-frequency leakage of a vertical curve); the worse end first,
 *    keeping a band on each side of n0 and at least max(3, 2 fraction) bands.
 * Given:    n[m] > 0 strictly increasing, G[m] >= 0 (the candidate bins); dn; window;
 *           fraction; n0 [cycles/m]; keff, bincorr from dr_welch_dof; tol > 0.
 * Returned: *first, *last the indices (into n) of the first and last bin kept.
 * Status:   DR_OK, DR_ERR_ARG, DR_ERR_SIZE (no band with content), DR_ERR_NONFINITE,
 *           DR_ERR_NOMEM. */
int dr_psd_content(const double *n, const double *G, size_t m, double dn, int window,
                   int fraction, double n0, double keff, double bincorr, double tol,
                   size_t *first, size_t *last);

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
 * Status:   DR_OK, DR_ERR_ARG (also for a NULL output), DR_ERR_NONFINITE, DR_ERR_RANGE
 *           (finite input, a non-finite result: |omega| beyond ~1e75 rad/s).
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
 * Status:   DR_OK, DR_ERR_ARG, DR_ERR_NONFINITE, DR_ERR_RANGE (a non-finite result). */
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
 * Status:   DR_OK, DR_ERR_ARG (also for a NULL output), DR_ERR_NONFINITE, DR_ERR_RANGE
 *           (a non-finite result from finite input).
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
 * Status:   DR_OK, DR_ERR_ARG, DR_ERR_RANGE (parameters whose polynomial overflows). */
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
 * Status:   DR_OK, DR_ERR_ARG, DR_ERR_RANGE (dt so long that A dt or the exponential
 *           leaves the double range). */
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
 *           sample (zs = zt = z[0], at rest: DR_X0_REST; with x0: DR_X0_GIVEN);
 *           g gravity [m/s^2] >= 0 for the lift-off test.  Without zdot this is
 *           dr_qc_simulate_ex on one thread (z' at the first sample from the history of
 *           the initial state, see DR_X0_*).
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

/* Bit mask of all outputs of dr_qc_simulate (output q is bit 1 << q). */
#define DR_SIM_ALL ((1u << DR_SIM_NOUT) - 1u)

/* Initial state of a simulation:
 *   DR_X0_REST   static equilibrium on the first sample, at rest: zs = zt = z[0],
 *                zs' = zt' = 0; the road before the record is level at z[0];
 *   DR_X0_RAMP   steady state moving with the line through the first two samples:
 *                zs = zt = z[0], zs' = zt' = (z[1] - z[0]) / dt; the road before the
 *                record continues that line (F_dyn = 0 on a pure grade);
 *   DR_X0_GIVEN  the state x0 = [zs, zt, zs', zt'] given [m, m, m/s, m/s]; the road
 *                before the record continues its first slope. */
enum { DR_X0_REST = 0, DR_X0_RAMP = 1, DR_X0_GIVEN = 2 };

/* Samples a stream holds back at most. */
#define DR_QC_PEND 72

/* The state of a quarter-car simulation fed in chunks (dr_qc_stream_*).  A plain,
 * pointer-free struct: it may be copied byte for byte (saved, sent to another process)
 * and resumed; its fields are private.  Not to be updated by two threads at once. */
typedef struct {
    unsigned int magic, outputs;
    int x0mode, started, finished, reserved;
    double car[6], dt, g, x0[4];
    unsigned long long next, nin;
    double x[4], prev;
    size_t npend, n_lift;
    double pend[DR_QC_PEND];
} dr_qc_state;

/* Start a simulation (road linear between samples, exact discretisation as
 * dr_qc_simulate; results bit-identical however the road is cut into chunks and
 * however many threads run an update).
 * Given:    car; dt [s] > 0; g [m/s^2] >= 0 for the lift-off test; x0mode DR_X0_*
 *           (x0[4] for DR_X0_GIVEN, else ignored, may be NULL); outputs, the bit mask of
 *           the output blocks wanted (1 << DR_SIM_*; 0: only the lift-off count).
 * Returned: *st initialised.
 * Status:   DR_OK, DR_ERR_ARG, DR_ERR_NONFINITE (x0), DR_ERR_RANGE (the discretisation
 *           overflowed: parameters too extreme for double precision). */
int dr_qc_stream_init(dr_qc_state *st, const dr_quarter_car *car, double dt, double g,
                      int x0mode, const double x0[4], unsigned outputs);

/* Returned: the most samples dr_qc_stream_update can return for a chunk of n samples
 * (dr_qc_stream_finish returns at most dr_qc_stream_max_out(st, 0)). */
size_t dr_qc_stream_max_out(const dr_qc_state *st, size_t n);

/* Feed the next n >= 0 samples z[n] of the road [m] (finite); nthreads >= 1 (two are
 * used, from the two ends of the chunk, when nthreads >= 2 and the chunk is long: more
 * than 131072 samples).  The outputs of the samples whose
 * z' and state are now known are written, in the layout of dr_qc_simulate but as
 * separate arrays: out[q][0..*nout) for each wanted q (each array of at least
 * dr_qc_stream_max_out(st, n) elements; unwanted ones may be NULL), lift[0..*nout)
 * (or NULL); *nlift (may be NULL) counts the lift-off samples among them.  The
 * outputs of consecutive calls (and of the finish) are consecutive samples.
 * Status:   DR_OK, DR_WARN_LIFTOFF, DR_ERR_ARG (state not initialised, finished or
 *           corrupt; a wanted output NULL), DR_ERR_NONFINITE, DR_ERR_RANGE (finite input,
 *           an output overflowed), DR_ERR_INTERRUPTED, DR_ERR_NOMEM. */
int dr_qc_stream_update(dr_qc_state *st, const double *z, size_t n, int nthreads,
                        double *const out[DR_SIM_NOUT], unsigned char *lift, size_t *nout,
                        size_t *nlift);

/* End of the record: write the held-back samples (the last one with the slope before it
 * alone) as dr_qc_stream_update does.  The state is finished afterwards.
 * Status:   as dr_qc_stream_update; DR_ERR_SIZE if no sample was ever fed. */
int dr_qc_stream_finish(dr_qc_state *st, double *const out[DR_SIM_NOUT], unsigned char *lift,
                        size_t *nout, size_t *nlift);

/* The whole record in one call: dr_qc_stream_init, one update, finish.
 * Given:    car; z[n] (n >= 1; n >= 2 for a ramp start); dt, g, x0mode, x0 as
 *           dr_qc_stream_init; nthreads >= 1.
 * Returned: out[q][n] for each q with out[q] != NULL (that is the output mask), lift[n]
 *           (or NULL), *n_lift (or NULL).
 * Status:   as dr_qc_stream_update, DR_ERR_SIZE (n = 0). */
int dr_qc_simulate_ex(const dr_quarter_car *car, const double *z, size_t n, double dt,
                      double g, int x0mode, const double x0[4], int nthreads,
                      double *const out[DR_SIM_NOUT], unsigned char *lift, size_t *n_lift);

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
 * Without cum this is dr_iri_segments on one thread (a blocked scan: the same results
 * as one step at a time to rounding), the first nseg values; with cum, one step at a
 * time.  The exact discretisation is dr_qc_discretize of dr_iri_golden_car at
 * dt = dx / DR_IRI_SPEED.  Also DR_ERR_RANGE (finite elevations whose slopes overflow). */
int dr_iri(const double *y, size_t n, double dx, double base_length, double init_length,
           size_t seg_steps, size_t nseg, int restart, double *iri, double *cum);

/* IRI of consecutive segments of a whole profile (as dr_iri, the last segment the rest
 * of the steps, however short); two threads from the two ends when nthreads >= 2 and
 * the profile has more than 262144 steps (bit-identical results either way).
 * Given:    y[n] [m] (n >= 2, finite), dx [m] > 0, base_length [m] >= 0, init_length
 *           [m] > 0; seg_steps steps per segment (0: one segment); restart as dr_iri;
 *           nthreads >= 1.
 * Returned: iri[dr_iri_segments_max(n, dx, base_length, seg_steps)] [m/km], *nseg.
 * Status:   DR_OK, DR_ERR_ARG, DR_ERR_SIZE, DR_ERR_NONFINITE, DR_ERR_RANGE (finite
 *           elevations whose slopes overflow), DR_ERR_NOMEM, DR_ERR_INTERRUPTED. */
int dr_iri_segments(const double *y, size_t n, double dx, double base_length,
                    double init_length, size_t seg_steps, int restart, int nthreads,
                    double *iri, size_t *nseg);

/* Number of segments of dr_iri_segments: ceil(nsteps / seg_steps) (1 if seg_steps = 0;
 * 0 without a step). */
size_t dr_iri_segments_max(size_t n, double dx, double base_length, size_t seg_steps);

/* The IRI of each of m independent profiles y[i][n[i]] (same dx), one value each, on up
 * to nthreads threads (split among the profiles).
 * Returned: iri[m] [m/km].  Status: as dr_iri_segments (the first failure). */
int dr_iri_many(const double *const *y, const size_t *n, size_t m, double dx,
                double base_length, double init_length, int nthreads, double *iri);

/* IRI of a profile fed in chunks (a plain byte block the caller allocates and may copy,
 * save and resume from; checked on every use).  The results equal dr_iri_segments of the
 * whole profile bit for bit, however it is cut.  Not to be updated by two threads at
 * once. */
typedef struct dr_iri_state dr_iri_state;

/* Bytes of a state for these settings (0 if they are invalid or the look-ahead
 * init_length / dx is beyond 2^26 samples). */
size_t dr_iri_state_size(double dx, double base_length, double init_length);

/* Given:    st[bytes] (bytes >= dr_iri_state_size), the settings of dr_iri_segments.
 * Status:   DR_OK, DR_ERR_ARG, DR_ERR_SIZE. */
int dr_iri_init(dr_iri_state *st, size_t bytes, double dx, double base_length,
                double init_length, size_t seg_steps, int restart);

/* Status: DR_OK if st[bytes] is an initialised, consistent state of that size, else
 * DR_ERR_ARG (check a state from outside, e.g. unpickled, before passing it on). */
int dr_iri_state_check(const dr_iri_state *st, size_t bytes);

/* The most segments one update of n samples (n = 0: the finish) can complete. */
size_t dr_iri_max_out(const dr_iri_state *st, size_t n);

/* Feed the next n samples y[n] [m]; the segments completed by them are written to
 * iri[0..*nout) [m/km] (cap >= dr_iri_max_out(st, n)), in order.
 * Status:   DR_OK, DR_ERR_ARG (not initialised, finished or corrupt state),
 *           DR_ERR_NONFINITE, DR_ERR_RANGE, DR_ERR_NOMEM, DR_ERR_INTERRUPTED (the state
 *           is unusable after an error). */
int dr_iri_update(dr_iri_state *st, const double *y, size_t n, int nthreads, double *iri,
                  size_t cap, size_t *nout);

/* End of the profile: the remaining segments (the last one the rest of the steps).
 * Status:   as dr_iri_update; DR_ERR_SIZE if the profile has no step. */
int dr_iri_finish(dr_iri_state *st, double *iri, size_t cap, size_t *nout);

/* ------------------------------------------------------------------ */
/* Pavement: beam on a Kelvin foundation under a moving load          */
/* ------------------------------------------------------------------ */
/* Per unit-width strip (physics.md section 4): EI [N m^2], m [kg/m], K [N/m^2],
 * C [N s/m^2]; the load moves in +x at speed v [m/s]; deflection w is down
 * positive [m], the load F down positive [N]; harmonics e^{+i Omega t}. */

/* Given EI > 0, m > 0, K > 0.  Returned: v_cr = (4 K EI / m^2)^(1/4) [m/s]. */
double dr_beam_critical_speed(double EI, double m, double K);

/* Roots of the dispersion quartic of the infinite beam in the moving frame,
 * D(k) = EI k^4 + K - m (Omega - k v)^2 + i C (Omega - k v) = 0.
 * Given:    EI, m, K > 0, C >= 0, v >= 0 [m/s], Omega [rad/s] (any sign).
 * Returned: k[4] [rad/m]: k[0], k[1] with Im k > 0, k[2], k[3] with Im k < 0
 *           (selected by the sign of Im k, never by order).
 * Status:   DR_OK, DR_WARN_CRITICAL (v >= v_cr), DR_ERR_ARG, DR_ERR_REALROOT (C = 0
 *           and a root is real: radiation or a critical speed; use a small C > 0). */
int dr_beam_roots(double EI, double m, double K, double C, double v, double Omega,
                  DR_COMPLEX k[4]);

/* Moving receptance H(Omega; v) = (1/2 pi) int dk / D(k) = i sum_{Im k>0} 1/D'(k),
 * the deflection under a load F e^{i Omega t} moving at v, per unit load.
 * Given:    EI, m, K > 0, C >= 0, v >= 0 [m/s]; Omega[n] [rad/s].
 * Returned: H[n] [m/N], H(-Omega) = conj H(Omega).
 * Status:   DR_OK, DR_WARN_CRITICAL, DR_ERR_ARG, DR_ERR_NONFINITE, DR_ERR_REALROOT. */
int dr_beam_receptance(double EI, double m, double K, double C, double v, const double *Omega,
                       size_t n, DR_COMPLEX *H);

/* Stationary receptance (v = 0) in closed form, 1 / (2 sqrt2 EI^(1/4) a^(3/4)),
 * a = K - m Omega^2 + i C Omega (principal branch).
 * Given / Returned / Status as dr_beam_receptance (DR_ERR_REALROOT: C = 0 and
 * Omega^2 >= K/m). */
int dr_beam_receptance_stationary(double EI, double m, double K, double C, const double *Omega,
                                  size_t n, DR_COMPLEX *H);

/* H(k dOmega; v), k = 0..nb-1, on a uniform grid.  If step_max > dOmega, H is
 * evaluated exactly every r = floor(step_max/dOmega) points (and two beyond the
 * end) and interpolated in between by 4-point Lagrange (conj symmetry below 0).
 * Given:    the beam, v >= 0 [m/s], dOmega > 0 [rad/s], nb >= 1, step_max > 0 [rad/s].
 * Returned: H[nb] [m/N].
 * Status:   as dr_beam_receptance, DR_ERR_SIZE, DR_ERR_NOMEM. */
int dr_beam_receptance_uniform(double EI, double m, double K, double C, double v, double dOmega,
                               size_t nb, double step_max, DR_COMPLEX *H);

/* Steady deflection bowl of a constant load P moving at v, xi = x - v t:
 * u = i P sum_{Im k>0} e^{i k xi}/D'(k) for xi >= 0, -i P sum_{Im k<0} ... for xi < 0.
 * Given:    the beam, v >= 0 [m/s], P [N], xi[n] [m].
 * Returned: u[n] [m], down positive.
 * Status:   DR_OK, DR_WARN_CRITICAL, DR_ERR_ARG, DR_ERR_NONFINITE, DR_ERR_REALROOT. */
int dr_beam_bowl(double EI, double m, double K, double C, double v, double P, const double *xi,
                 size_t n, double *u);

/* Static shape of the infinite Winkler beam, w = (P beta/2K) e^{-beta|x|}(cos beta x + sin beta|x|).
 * Given: EI, K > 0, P [N], x[n] [m].  Returned: w[n] [m].
 * Status: DR_OK, DR_ERR_ARG, DR_ERR_NONFINITE. */
int dr_beam_static_shape(double EI, double K, double P, const double *x, size_t n, double *w);

/* Slowest decay rate of the beam's free waves over all wavenumbers,
 * sigma = zeta0 omega0 (zeta0 <= 1) or omega0 (zeta0 - sqrt(zeta0^2 - 1)) [1/s];
 * 0 when C = 0.  Given m, K > 0, C >= 0. */
double dr_beam_decay_rate(double m, double K, double C);

/* Modal parameters of the simply supported span of length L (K >= 0 allowed):
 * mode n = 1..N is sin(k_n x), k_n = n pi/L, with
 * q_n'' + 2 zeta_n omega_n q_n' + omega_n^2 q_n = gain F(t) sin(k_n x_F(t)) while the load is on.
 * Given:    EI, m > 0, K >= 0, C >= 0, L > 0 [m], N.
 * Returned: k[N] [rad/m], omega[N] = sqrt((EI k^4 + K)/m) [rad/s],
 *           zeta[N] = C/(2 m omega) [-], *gain = 2/(m L) [1/kg]; any pointer may be NULL.
 * Status:   DR_OK, DR_ERR_ARG, DR_ERR_RANGE (L so short, or EI so large, that a
 *           wavenumber, frequency or the gain leaves the double range). */
int dr_span_modes(double EI, double m, double K, double C, double L, size_t N, double *k,
                  double *omega, double *zeta, double *gain);

/* Number of modes for a relative tolerance tol of the under-load deflection: the
 * static tail bound 2 L^3 / (3 pi^4 EI N^3) (convergence like N^-3) <= tol * c_ref,
 * c_ref = min(beta/2K, L^3/48EI) [m/N].
 * Returned: *N (<= nmax).  Status: DR_OK, DR_WARN_TRUNCATED (capped at nmax), DR_ERR_ARG. */
int dr_span_modes_for_tol(double EI, double K, double L, double tol, size_t nmax, size_t *N);

/* Exact one-step coefficients of modes 1..N for a step d [s], load at speed v:
 * with the modal state x_n = [q_n, q_n'/omega_n] [m, m] and the load phasor
 * z = e^{i k_n x_F} at the step start, for F linear over the step from F0 to F1 [N]:
 *   x_n(d) = Phi_n x_n(0) + Im[z (G0_n F0 + G1_n F1)].
 * Returned: Phi[4N] (row-major 2x2 per mode), G0[2N], G1[2N] [m/N].
 * Status:   DR_OK, DR_ERR_ARG. */
int dr_span_step_coeffs(double EI, double m, double K, double C, double L, double v, size_t N,
                        double d, double *Phi, DR_COMPLEX *G0, DR_COMPLEX *G1);

/* Simply supported span, load F(t_j) (t_j = j dt, piecewise linear in between)
 * moving at v from x_F(0) = x0 (< L; the load acts while 0 <= x_F <= L, the beam
 * is at rest at t = 0 and vibrates freely after the load has left).
 * Given:    EI, m > 0, K >= 0, C >= 0, L >= v dt [m], v > 0 [m/s], x0 [m], F[nt] [N],
 *           nt >= 2, dt > 0 [s], N modes, nthreads >= 1 (modes are split among them),
 *           x[nx] [m] the field points (only with W).
 * Returned: w[nt] (or NULL) the deflection under the load w(x_F(t_j), t_j) [m], 0 while the
 *           load is off the span; W[nx*nt] (or NULL) the field w(x_i, t_j) [m], row i = x_i.
 * Status:   DR_OK, DR_WARN_CRITICAL (K > 0 and v >= v_cr), DR_ERR_ARG, DR_ERR_SIZE,
 *           DR_ERR_NONFINITE, DR_ERR_NOMEM, DR_ERR_THREAD. */
int dr_span_response(double EI, double m, double K, double C, double L, double v, double x0,
                     const double *F, size_t nt, double dt, size_t N, int nthreads,
                     const double *x, size_t nx, double *w, double *W);

/* The moving receptance as seen by sampled data: for a load F(t_j) at t_j = j dt, linear
 * between samples (first-order hold), the deflection under the load at the samples is the
 * causal convolution w_j = sum_{i >= 0} c_i F_{j-i} with c_i = int h(s) Lambda(s/dt - i) ds
 * (h the impulse response of H(Omega; v), zero for s < 0; Lambda the unit hat).  Its
 * discrete-time transfer function is the alias sum
 *   Hd(W) = sum_m H(W + m Ws; v) sinc^2((W + m Ws) dt / 2),  Ws = 2 pi / dt,
 * returned at W_k = 2 pi k / (P dt), k = 0..P/2.  The near aliases (those overlapping the
 * band where H has structure on the scale of the decay rate sigma) come from a table of exact
 * H (uniform sigma/32 steps, then geometric steps of 1/64 relative), 4-point Lagrange; the
 * next DR_FOH_FAR on each side are summed exactly on 66 nodes and interpolated (their sum is
 * smooth), the rest by the integral of H's Omega^-3/2 high-frequency law.  The inverse DFT
 * of Hd is c aliased with period P: choose P beyond the beam's memory.
 * Given:    the beam with C > 0, v >= 0 [m/s], dt > 0 [s], P >= 2.
 * Returned: Hd[P/2 + 1] [m/N] (Hd[0] and, for even P, Hd[P/2] real).
 * Status:   DR_OK, DR_WARN_CRITICAL, DR_ERR_ARG, DR_ERR_SIZE, DR_ERR_REALROOT (C = 0),
 *           DR_ERR_NOMEM, DR_ERR_RANGE. */
int dr_beam_receptance_foh(double EI, double m, double K, double C, double v, double dt,
                           size_t P, DR_COMPLEX *Hd);

/* The causal kernel of dr_beam_receptance_foh: c[j] = (1/P) sum_k Hd(W_k) e^{2 pi i jk/P},
 * the deflection under the load at sample j per newton of a unit load sample at 0 (load
 * linear between samples), aliased with period P.
 * Returned: c[P] [m/N]; *tail (may be NULL) the largest |c| in the last eighth of the period
 * relative to the largest: memory beyond P (or acausal error) if not small.
 * Status:   as dr_beam_receptance_foh, DR_ERR_FFTW. */
int dr_beam_foh_kernel(double EI, double m, double K, double C, double v, double dt, size_t P,
                       double *c, double *tail);

/* Work of dr_beam_receptance_foh: *nexact exact receptance evaluations (independent of P;
 * each costs ~0.3 us), for bounding the work before calling it.
 * Status: DR_OK, DR_ERR_ARG, DR_ERR_REALROOT (C = 0), DR_ERR_SIZE (absurdly many, or a
 *         step dt so coarse that more than 65536 aliases of the beam's features would be
 *         summed per bin). */
int dr_beam_foh_size(double EI, double m, double K, double C, double v, double dt,
                     size_t *nexact);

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
 * One-way (order DR_COUPLING_ONE_WAY, the paper): the same solver with the vehicle riding on
 * z0 (the modes are loaded by F but not felt), so that the two couplings differ by the
 * feedback alone, never by their discretisation.
 * Method:   one linear system, stepped with the contact force F linear over each step
 *           and treated implicitly: each beam mode is propagated exactly for its modal
 *           load (2/(mL)) F sin(k_n s) linear over the step (first-order hold; the
 *           per-mode matrix exponential of the augmented system, any damping including
 *           overdamped modes, no stability limit, the free vibration of stiff modes
 *           exact); the vehicle by the trapezoidal rule (A-stable, second order).  Every
 *           mode couples to the vehicle only through F, so each step is a block-diagonal
 *           update plus one scalar equation for F (Sherman-Morrison), O(modes) per step,
 *           no allocation in the loop; sin(k_n s), cos(k_n s) by rotation (no trig per
 *           mode).  Second order overall.  Sub-steps: nsub per road sample, the smallest
 *           with h <= 2 pi / (ppc omega_ref), omega_ref the largest of the lowest beam
 *           frequency omega_1, the tyre-on-wheel frequency sqrt((Ks + Kt)/Mt), the body
 *           frequency sqrt(Ks/Ms), the highest modal forcing frequency k_N v, and the rates
 *           C/m, (Cs + Ct)/Mt, Cs/Ms: what the force and the vehicle carry is resolved by
 *           ppc steps per period (phase error ~ (2 pi/ppc)^2/12).  The road is piecewise
 *           linear between samples (z0_x the slope of the current interval).
 * History:  before the first sample the road is the line of slope slope0 through it and the
 *           vehicle rides it in steady state (zs = zt = z0[0], zs' = zt' = v slope0, F = the
 *           static weight; slope0 = the first interval's slope: no start transient on a
 *           grade; slope0 = 0: at rest on level ground), the beam at rest.
 * Given:    car[6], beam[4] (see above; Ms, Mt, Kt, EI, m > 0; Ks, K, Cs, Ct, C >= 0),
 *           L [m] > 0, xs [m] >= 0 the span start measured from the first sample,
 *           speed v [m/s] > 0, g [m/s^2] >= 0, z0[n] road elevation [m] (up positive) at
 *           x_i = i dx, n >= 2, dx [m] > 0, modes >= 0 (0: rigid road), ppc >= 4 steps per
 *           shortest period, order, slope0 [-].
 * Returned: at t_i = i dx / v: zd[n] [m] the road under the tyre, w[n] [m] the deflection
 *           under the tyre (0 off the span), force[n] [N] the total contact force (the Ct
 *           term with the mean of the slopes either side of a sample; the history's slope
 *           before the first, the last interval's at the last sample), zs[n], zt[n] [m];
 *           *nsub the sub-steps per sample used (nsub may be NULL).  zd = z0 - w exactly.
 * Status:   DR_OK, DR_WARN_LIFTOFF (force < 0 somewhere: outputs valid, the linear contact
 *           model is not), DR_ERR_ARG, DR_ERR_SIZE, DR_ERR_NONFINITE, DR_ERR_NOMEM,
 *           DR_ERR_SINGULAR (the scalar contact equation degenerated), DR_ERR_RANGE,
 *           DR_ERR_INTERRUPTED. */
int dr_coupled_span(const double car[6], const double beam[4], double L, double xs,
                    double speed, double g, const double *z0, size_t n, double dx,
                    size_t modes, double ppc, int order, double slope0, double *zd, double *w,
                    double *force, double *zs, double *zt, size_t *nsub);

/* dr_coupled_span in consecutive chunks (the same code: dr_coupled_span is init + one update
 * + finish).  The state is dr_coupled_span_state_size(modes) doubles (plain numbers: it can
 * be copied, saved and resumed).  init sets it for a record whose history has slope slope0;
 * update consumes n samples of z0 and emits the outputs of the samples before the last one
 * it has seen (a sample's Ct term needs the next slope): *nout = n, or n - 1 on the first
 * call; finish emits the last sample (one-sided slope).  Every call takes the same
 * parameters.  Status: as dr_coupled_span; finish returns DR_WARN_LIFTOFF if any emitted
 * sample of the record lifted off. */
size_t dr_coupled_span_state_size(size_t modes);
/* Sub-steps per road sample dr_coupled_span takes for these parameters (for bounding its
 * work: about n nsub (modes + 16) multiply-adds).  Status: DR_OK, DR_ERR_ARG (bad
 * parameters, or more than 10^7 sub-steps per sample). */
int dr_coupled_span_substeps(const double car[6], const double beam[4], double L, double speed,
                             double dx, size_t modes, double ppc, size_t *nsub);
int dr_coupled_span_init(size_t modes, double slope0, double *state);
int dr_coupled_span_update(const double car[6], const double beam[4], double L, double xs,
                           double speed, double g, double dx, size_t modes, double ppc,
                           int order, double *state, const double *z0, size_t n, double *zd,
                           double *w, double *force, double *zs, double *zt, size_t *nout,
                           size_t *nsub);
int dr_coupled_span_finish(const double car[6], const double beam[4], double L, double xs,
                           double speed, double g, double dx, size_t modes, double ppc,
                           int order, double *state, double *zd, double *w, double *force,
                           double *zs, double *zt, size_t *nout);

/* The dynamic road on the infinite beam as two causal filters of the road (physics.md
 * sections 5 and 9): for the road residual r_j = z0_j - (the line the record starts on),
 * zero before the record, the car (exact first-order-hold discretisation, road linear
 * between samples, F_dyn at the samples with the central slope) and the beam (its sampled
 * moving receptance dr_beam_receptance_foh: the load linear between samples) give
 *   F_dyn = kF * r,  w_dyn = kw * r   (convolutions, delayed by 1 + lead samples),
 * one-way: KF = T_d, Kw = T_d H_d;  two-way: KF = T_d / (1 + T_d H_d), Kw = T_d H_d / (1 + T_d H_d)
 * (T_d the car's discrete transfer function from road to F_dyn, H_d the beam's).  The kernels
 * come from their spectra on a P-point grid: they are exact (to rounding and the alias
 * sum's ~1e-7) when P exceeds the memory of car, beam and their coupling, which `tail` checks.
 * Given:    car[6], beam[4] (K > 0, C > 0), speed v >= 0 [m/s], dt > 0 [s], order
 *           DR_COUPLING_ONE_WAY or DR_COUPLING_TWO_WAY, 64 <= P <= INT_MAX, tol in (0, 1): the
 *           acausal taps above tol (relative to the largest) are kept, the causal tail below
 *           it dropped.
 * Returned: kF[P] [N/m], kw[P] [m/m]: tap j applies to r[i - j + 1 + lead], taps from *len on
 *           zero; both kernels annihilate straight lines exactly (zero sum and first moment,
 *           restored on the tail after truncation), as the exact system does; *h0 = H(0; v)
 *           [m/N] (the static weight's deflection per newton); *lead (>= 0) the acausal taps
 *           kept (the loop's lookahead, two-way only); *len the taps that matter; *tail the
 *           largest |tap| in the last eighth of the period relative to the largest, before
 *           truncation (P too short if not small).  h0, lead, len, tail may be NULL.
 * Status:   DR_OK, DR_WARN_CRITICAL, DR_ERR_ARG, DR_ERR_SIZE, DR_ERR_REALROOT (C = 0),
 *           DR_ERR_SINGULAR, DR_ERR_NOMEM, DR_ERR_FFTW, DR_ERR_RANGE, DR_ERR_INTERRUPTED. */
int dr_road_kernels(const double car[6], const double beam[4], double speed, double dt,
                    int order, size_t P, double tol, double *kF, double *kw, double *h0,
                    size_t *lead, size_t *len, double *tail);

/* ------------------------------------------------------------------ */
/* io: numbers in profile files (tokenize.c)                          */
/* ------------------------------------------------------------------ */
/* The importers read text files through one tokenizer, and the writers format
 * numbers that it reads back bit-identical.  A value in a file is a decimal
 * token in a unit whose factor to metres is exact in decimal: mul x 10^exp10
 * (m 1e0, mm 1e-3, um 1e-6, cm 1e-2, km 1e3, in 254e-4, ft 3048e-4,
 * mi 1609344e-3).  The value returned is the double nearest to
 * token x mul x 10^exp10, correctly rounded once (no second rounding by a
 * unit conversion), independent of the C locale. */
#include <stdint.h>

#define DR_TOK_MAX_COLS 4096     /* fields a record may have */
#define DR_TOK_MAX_DIGITS 800    /* significant digits a number may have */
#define DR_TOK_FIELD_MAX 40      /* bytes dr_tok_format writes at most (with a NUL) */

/* Parse options (set once per file).
 *   delim      field separator: ',', ';', '\t', '|', ... ; 0: runs of blanks
 *   decimal    decimal mark, '.' or ',' (not equal to delim)
 *   comment    comment character (e.g. '#', the rest of the line is ignored), 0: none
 *   eol        line break: '\n' (a preceding '\r' is a blank) or '\r' (old Mac files);
 *              form feed, vertical tab and U+2028 are not line breaks
 *   free_format 0: each non-blank line is one record of exactly ncols fields
 *              (an empty field is a missing value);
 *              1: records of ncols values regardless of line breaks, separated by
 *              blanks and commas (ERD data); decimal must be '.'
 *   trailing_delim 1: one delimiter at the end of a line is ignored ("1,2,")
 *   ncols      values per record, 1..DR_TOK_MAX_COLS
 *   max_line   longest line accepted [bytes] (>= 1)
 *   mul, exp10 per column, the unit's exact factor (NULL: 1 and 0)
 * Blanks are space, tab (unless it is delim), CR, form feed and vertical tab.
 * A value may be quoted ("1.5").  Missing values (stored as NaN): an empty
 * field, nan, na, n/a, null, none, -, -- (any case). */
typedef struct {
    int delim, decimal, comment, eol, free_format, trailing_delim;
    size_t ncols, max_line;
    const int64_t *mul;
    const int *exp10;
} dr_tok_opts;

/* Running state of one file, carried from call to call (initialise all fields to 0
 * and line to the 1-based number of the first line given to dr_tok_parse). */
typedef struct {
    int64_t line;      /* number of the line at the parse position (1-based) */
    int64_t record;    /* records completed: the index of the next record */
    int64_t col;       /* values of the current record read (free format) */
    int64_t last_line; /* line of the first value of the previous record, 0: none */
    int64_t nmap;      /* line-map entries used in this call's map */
} dr_tok_state;

/* What stopped a parse early (err->kind). */
enum {
    DR_TOK_OK = 0,
    DR_TOK_NUMBER = 1,    /* a field is not a number or a missing-value marker */
    DR_TOK_FIELDS = 2,    /* a line has another number of fields than ncols */
    DR_TOK_LONG_LINE = 3, /* a line is longer than max_line */
    DR_TOK_BINARY = 4,    /* a NUL or other control byte in a data line */
    DR_TOK_RANGE = 5,     /* inf, or a number outside the range of double */
    DR_TOK_DIGITS = 6     /* more than DR_TOK_MAX_DIGITS significant digits */
};

typedef struct {
    int kind;              /* DR_TOK_* */
    int64_t line;          /* line of the offending field (1-based) */
    int64_t field;         /* 0-based field (CSV) or value index within the record */
    size_t offset, length; /* the offending token (or line) within buf [bytes] */
    int64_t count;         /* DR_TOK_FIELDS: fields found on the line */
} dr_tok_error;

/* Parse records from buf[0..len) into columns.
 * Given:    o, s (state), buf/len (bytes; only complete lines are consumed unless
 *           final != 0, which marks the end of the file), cols[c] (ncols pointers;
 *           record r goes to cols[c][r - row0]; a NULL column is checked but not
 *           stored), row0 (record index of cols[c][0]), max_record (stop when
 *           s->record reaches it), map_rec/map_line/map_cap (line map: an entry
 *           (record, line) is written for the first record of the call and for every
 *           record whose first value is not on the line after the previous record's,
 *           so that line(r) = map_line[k] + r - map_rec[k] for the last k with
 *           map_rec[k] <= r).
 * Returned: *consumed (bytes used: the next call starts at buf + *consumed), s
 *           updated, err->kind DR_TOK_OK or why it stopped.  It stops at the end of
 *           the complete lines, at max_record, when the map is full (map_cap
 *           entries), or at an error.
 * Status:   DR_OK (err tells a parse error), DR_ERR_ARG (options, NULL pointers,
 *           s->record > max_record), DR_ERR_INTERRUPTED. */
int dr_tok_parse(const dr_tok_opts *o, dr_tok_state *s, const char *buf, size_t len,
                 int final, double *const *cols, int64_t row0, int64_t max_record,
                 int64_t *map_rec, int64_t *map_line, int64_t map_cap, size_t *consumed,
                 dr_tok_error *err);

/* One number.
 * Given:    s/len (a token; surrounding blanks ignored), decimal ('.' or ','), the
 *           unit's mul (>= 1) and exp10.
 * Returned: *v = token x mul x 10^exp10 [m], correctly rounded; NaN for a missing
 *           value marker.
 * Status:   DR_OK, DR_ERR_ARG (not a number), DR_ERR_RANGE (inf or out of range),
 *           DR_ERR_SIZE (more than DR_TOK_MAX_DIGITS digits). */
int dr_tok_number(const char *s, size_t len, int decimal, int64_t mul, int exp10, double *v);

/* The shortest decimal that reads back as v.
 * Given:    v [m] (finite), the unit's mul (>= 1) and exp10, out/cap (cap >=
 *           DR_TOK_FIELD_MAX).
 * Returned: out (NUL-terminated, '.' decimal mark, no blanks), *len its length:
 *           dr_tok_number(out, *len, '.', mul, exp10) gives v bit for bit (-0 too).
 * Status:   DR_OK, DR_ERR_NONFINITE, DR_ERR_SIZE (cap), DR_ERR_ARG (mul < 1),
 *           DR_ERR_RANGE (no decimal in this unit reads back as v: not expected). */
int dr_tok_format(double v, int64_t mul, int exp10, char *out, size_t cap, size_t *len);

/* Rows of a table: fields cols[c][i], i in [0, n), joined by delim, lines ended by '\n'.
 * Given:    cols (ncols columns of n values), mul/exp10 per column (NULL: 1, 0), delim,
 *           out/cap.
 * Returned: out filled with *rows complete lines (as many as fit), *len bytes.
 * Status:   DR_OK, DR_ERR_ARG, or dr_tok_format's error for value (*rows, *bad_col). */
int dr_tok_format_rows(const double *const *cols, size_t ncols, size_t n, const int64_t *mul,
                       const int *exp10, int delim, char *out, size_t cap, size_t *len,
                       size_t *rows, size_t *bad_col);

/* The station column of a block against a uniform grid, in one pass (no temporaries).
 * Given:    x[0..n) stations [m]; prev the station before x[0] (NaN: none); x0 [m], dx [m]
 *           and i0 (grid index of x[0]) of the grid x0 + dx i (computed as x0 + dx * i,
 *           like Profile.x); grid 0: check only that the stations are numbers and
 *           increase.
 * Returned: g->first_nan (index of the first NaN, or n), g->first_step (index i of the
 *           first x[i] <= its predecessor, or n), and with grid: g->dmin, g->dmax (the
 *           spacing range, the seam with prev included) [m], g->step_dev/g->step_at (the
 *           largest |spacing - dx| [m] and the index of the later station), g->drift/
 *           g->drift_at (the largest |x[i] - (x0 + dx (i0 + i))| [m] and where).
 * Status:   DR_OK, DR_ERR_ARG (NULL pointers). */
typedef struct {
    size_t first_nan, first_step, step_at, drift_at;
    double dmin, dmax, step_dev, drift;
} dr_tok_grid;
int dr_tok_stations(const double *x, size_t n, double prev, double x0, double dx, int64_t i0,
                    int grid, dr_tok_grid *g);

/* ------------------------------------------------------------------ */
/* Machine: SIMD level, CPUs                                          */
/* ------------------------------------------------------------------ */
/* SIMD levels of the kernels that have several builds (runtime CPU dispatch). */
enum { DR_SIMD_BASELINE = 0, DR_SIMD_AVX2 = 1 };

/* Returned: the SIMD level the dispatching kernels use now: the highest the CPU
 * supports (DR_SIMD_AVX2 needs AVX2 and FMA; AVX-512 measured no faster on the 2-core
 * test machine for these kernels, so it has no build of its own), lowered by
 * dr_simd_limit. */
int dr_simd_level(void);

/* Cap the SIMD level of the dispatching kernels at `level` (< 0: no cap), process-wide,
 * e.g. to test the baseline build on an AVX2 machine.  Returned: the previous cap (-1:
 * none).  The builds agree to rounding (FMA contracts a*b + c), not bit for bit. */
int dr_simd_limit(int level);

/* Returned: 1 if every x[i] (n values) is finite, else 0. */
int dr_check_finite(const double *x, size_t n);

/* Returned: the number of CPUs this process may run on (affinity mask), >= 1. */
int dr_cpu_count(void);

/* ------------------------------------------------------------------ */
/* Inertial profiler: raw channels -> road profiles, profile agreement */
/* ------------------------------------------------------------------ */
/* Conventions (docs/inertial.md): time t [s] uniformly sampled every dt; distance d [m]
 * along the road, non-decreasing; laser heights h [m], sensor-to-road distance, down
 * positive; beam accelerations a [m/s^2], up positive; lateral positions y [m] across the
 * beam; road elevation up positive.  Filters are cascades of second-order sections
 * sos[ns][6] = {b0, b1, b2, a0 = 1, a1, a2}, transposed direct form II, states z[ns][2]. */
#define DR_BUTTER_MAX_ORDER 8
#define DR_INERTIAL_MAX_LASERS 32
#define DR_INERTIAL_MAX_ACCELS 8
#define DR_LEAKY_NCOEF 6

/* Number of second-order sections of a Butterworth filter of this order: (order + 1) / 2
 * (0 for order < 1). */
size_t dr_butter_nsections(int order);

/* Digital Butterworth filter by the bilinear transform with prewarping (the cut-off is
 * exact: |H| = 1/sqrt(2) there).
 * Given:    order 1..DR_BUTTER_MAX_ORDER; wn the cut-off in cycles per sample, 0 < wn < 0.5
 *           (cut-off frequency / sampling frequency, e.g. dx / wavelength); highpass 1 or
 *           0 (low-pass).
 * Returned: sos[dr_butter_nsections(order)][6], pole pairs nearest the unit circle last,
 *           an odd order's first-order section last; the same filter as
 *           scipy.signal.butter(order, 2 wn, btype, output='sos') to rounding.
 * Status:   DR_OK, DR_ERR_ARG. */
int dr_butter_sos(int order, double wn, int highpass, double *sos);

/* States z[2 ns] of the cascade at rest under a constant input `level` (scipy's
 * sosfilt_zi(sos) * level): filtering a constant from there gives the constant times the
 * DC gain, with no start-up transient. */
void dr_sos_steady_state(const double *sos, size_t ns, double level, double *z);

/* Run x[n] through the cascade from the states z (updated in place: chunks chain).
 * Given:    sos[ns][6] (1 <= ns <= DR_BUTTER_MAX_ORDER), z[2 ns], x[n].
 * Returned: y[n] (may be x).
 * Status:   DR_OK, DR_ERR_ARG, DR_ERR_INTERRUPTED. */
int dr_sos_filter(const double *sos, size_t ns, double *z, const double *x, size_t n, double *y);

/* Zero-phase filtering, forward then backward, of x[n] (n >= 2) extended by npad < n
 * samples of odd reflection at each end (2 x[0] - x[npad..1] before, likewise after),
 * each pass started at the steady state for its first sample: the same as
 * scipy.signal.sosfiltfilt(sos, x, padtype='odd', padlen=npad) to rounding.  The magnitude
 * response is |H|^2, the phase zero.
 * Returned: y[n] (may be x).
 * Status:   DR_OK, DR_ERR_ARG, DR_ERR_SIZE, DR_ERR_NOMEM, DR_ERR_RANGE, DR_ERR_INTERRUPTED. */
int dr_sos_filtfilt(const double *sos, size_t ns, const double *x, size_t n, size_t npad,
                    double *y);

/* The leaky double integrator P = U / (s + w)^2 (w = 0: the double integral), states
 * [v, p] with v' = -w v + u, p' = -w p + v, discretised exactly for an input u linear
 * between samples h apart:
 *   v1 = c0 v0 + c2 u0 + c3 u1,   p1 = c0 p0 + c1 v0 + c4 u0 + c5 u1
 * (the exponential moments by series when w h < 1: no cancellation at small w h).
 * Given:    w [rad/s] >= 0, h [s] > 0.
 * Returned: coef[DR_LEAKY_NCOEF] = {c0..c5}.
 * Status:   DR_OK, DR_ERR_ARG. */
int dr_leaky_integrator(double w, double h, double coef[DR_LEAKY_NCOEF]);

enum { DR_INERTIAL_DISTANCE = 0, DR_INERTIAL_SPEED = 1 };
/* Flag bits of an output sample (per track). */
enum { DR_INERTIAL_LOW_SPEED = 1, DR_INERTIAL_DROPOUT = 2 };

/* The state of the inertial-profile computation: configuration and running state, a plain
 * struct of fixed size without pointers (copy it with memcpy, store it as bytes, resume from
 * it: a record processed in chunks gives bit for bit the result of one call). */
typedef struct {
    int nh, na, input, hp_order, nsec, started;
    double dt, dx, d0, min_speed, h_min, h_max, wt;
    double accel_offset[DR_INERTIAL_MAX_ACCELS];
    double weight[DR_INERTIAL_MAX_LASERS * DR_INERTIAL_MAX_ACCELS];
    double coef[DR_LEAKY_NCOEF];
    double sos[6 * ((DR_BUTTER_MAX_ORDER + 1) / 2)];
    double d_prev, q_prev;
    double xa[DR_INERTIAL_MAX_ACCELS][2], a_prev[DR_INERTIAL_MAX_ACCELS];
    double xh[DR_INERTIAL_MAX_LASERS][2], h_prev[DR_INERTIAL_MAX_LASERS];
    double r_prev[DR_INERTIAL_MAX_LASERS];
    unsigned char ok_prev[DR_INERTIAL_MAX_LASERS], hp_live[DR_INERTIAL_MAX_LASERS];
    long long bin;
    double bin_area[DR_INERTIAL_MAX_LASERS], bin_cover[DR_INERTIAL_MAX_LASERS];
    double bin_time, bin_cover_all;
    double hp_z[DR_INERTIAL_MAX_LASERS * 2 * DR_BUTTER_MAX_ORDER];
} dr_inertial_state;

/* Set up the inertial profiler (ASTM E950-type: accelerometer-established inertial
 * reference minus laser height; docs/inertial.md).
 * Given:    nh lasers (1..DR_INERTIAL_MAX_LASERS) at lateral positions laser_y[nh] [m];
 *           na accelerometers (1..DR_INERTIAL_MAX_ACCELS) at accel_y[na] [m], their offsets
 *           accel_offset[na] [m/s^2] (gravity plus bias, subtracted before integration);
 *           dt [s] > 0 the sampling interval; dx [m] > 0 the output interval; input
 *           DR_INERTIAL_DISTANCE (q is the odometer distance [m], non-decreasing; the
 *           output grid starts at the first sample's distance) or DR_INERTIAL_SPEED (q is the
 *           speed [m/s] >= 0, integrated by the trapezoid rule from distance d0 [m]);
 *           time_cutoff [Hz] >= 0 of the leaky double integrator 1/(s + 2 pi f)^2 and of the
 *           matching s^2/(s + 2 pi f)^2 on the heights; min_speed [m/s] >= 0: an output
 *           sample whose interval took longer than dx / min_speed is flagged
 *           DR_INERTIAL_LOW_SPEED; valid heights h_min <= h <= h_max [m] (others, NaN
 *           included, are drop-outs; an output sample covered less than half by valid
 *           heights is flagged DR_INERTIAL_DROPOUT); hp_order 0 (no high-pass: the
 *           zero-phase one is applied afterwards by dr_inertial_zero_phase) or 1..8, the
 *           causal Butterworth high-pass in distance at the wavelength hp_cutoff [m]
 *           (> 2 dx), restarted at its steady state at each valid sample after a flagged one.
 *           With two or more accelerometers at distinct positions, the beam motion at laser
 *           k is the least-squares line through the accelerometers' displacements (roll);
 *           otherwise their mean.
 * Returned: *s.
 * Status:   DR_OK, DR_ERR_ARG, DR_ERR_SIZE. */
int dr_inertial_init(dr_inertial_state *s, size_t nh, size_t na, double dt, double dx,
                     int input, double d0, const double *laser_y, const double *accel_y,
                     const double *accel_offset, double time_cutoff, double min_speed,
                     double h_min, double h_max, int hp_order, double hp_cutoff);

/* Output samples that dr_inertial_update can emit for the next n samples q[n] (an upper
 * bound, exact to one sample).  Status: DR_OK, DR_ERR_ARG, DR_ERR_NONFINITE, DR_ERR_SIZE. */
int dr_inertial_capacity(const dr_inertial_state *s, const double *q, size_t n, size_t *cap);

/* Feed n consecutive time samples (continuing the previous call's samples by dt).
 * Given:    s from dr_inertial_init (or a previous update); q[n] distance [m] or speed
 *           [m/s] as configured; h[nh][n] heights [m] (row k: laser k; NaN or out of range
 *           = drop-out); a[na][n] accelerations [m/s^2], finite; cap the capacity of the
 *           outputs (dr_inertial_capacity).
 * Returned: *nout output samples, the profile at stations d0 + (b + 1/2) dx for
 *           consecutive interval numbers b (the first is the number of samples emitted by
 *           earlier calls): z[nh][cap] (row k: track k, first *nout used) the mean road
 *           elevation over the interval [m] (up positive, an arbitrary datum; high-passed
 *           when hp_order > 0); flags[nh][cap] DR_INERTIAL_* bits; speed[cap] (may be
 *           NULL) the mean speed over the interval [m/s].  An interval not yet complete is
 *           kept in the state.
 * Status:   DR_OK, DR_ERR_ARG (distance decreasing or speed < 0), DR_ERR_NONFINITE (a
 *           non-finite distance, speed or acceleration), DR_ERR_SIZE (cap too small),
 *           DR_ERR_RANGE, DR_ERR_INTERRUPTED. */
int dr_inertial_update(dr_inertial_state *s, const double *q, const double *h, const double *a,
                       size_t n, size_t cap, double *z, unsigned char *flags, double *speed,
                       size_t *nout);

/* The zero-phase high-pass of one track: every run of unflagged samples (a segment, >= 2
 * samples) through dr_sos_filtfilt with min(pad_length_samples, length - 1) samples of odd
 * reflection at each end; flagged samples are copied, a lone unflagged one becomes 0.
 * Given:    sos[ns][6], z[n], flags[n] (0 = valid), pad_length_samples >= 0.
 * Returned: y[n].
 * Status:   as dr_sos_filtfilt. */
int dr_inertial_zero_phase(const double *sos, size_t ns, const double *z,
                           const unsigned char *flags, size_t n, double pad_length_samples,
                           double *y);

/* The IRI filter: the golden car (dr_iri_golden_car) at 80 km/h on the profile slope after
 * the base_length moving average, initialised as dr_iri; output the signed rectified-slope
 * signal zs_x - zt_x [m/m] of each step (its mean absolute value x 1000 is the IRI).
 * Given:    y[n] [m], dx [m] > 0, base_length [m] >= 0, init_length [m] > 0.
 * Returned: out[dr_iri_nsteps(n, dx, base_length)].
 * Status:   DR_OK, DR_ERR_ARG, DR_ERR_SIZE, DR_ERR_NONFINITE, DR_ERR_INTERRUPTED. */
int dr_iri_filter(const double *y, size_t n, double dx, double base_length, double init_length,
                  double *out);

/* Cross-correlation rating of two filtered profiles on one grid (Karamihas 2002): at lag L
 * (samples), over the overlapping pairs (x[i], y[i + offset + L]),
 *     rho(L) = sum x y / max(sum x^2, sum y^2),
 * which is 1 only for identical signals and penalises a difference of amplitude (y = c x
 * gives min(c, 1/c)); the rating is the largest rho over -max_lag <= L <= max_lag.
 * Given:    x[nx], y[ny] finite; offset: the index of y at the station of x[0]; max_lag >= 0;
 *           min_overlap >= 1 pairs (lags with fewer are skipped).
 * Returned: rating[2 max_lag + 1] (rho per lag, NaN where skipped), *best the largest,
 *           *best_lag its lag.
 * Status:   DR_OK, DR_ERR_ARG, DR_ERR_SIZE (no lag with min_overlap pairs), DR_ERR_NONFINITE,
 *           DR_ERR_INTERRUPTED. */
int dr_profile_agreement(const double *x, size_t nx, const double *y, size_t ny, long offset,
                         long max_lag, size_t min_overlap, double *rating, double *best,
                         long *best_lag);

/* ------------------------------------------------------------------ */
/* Output: fixed-decimal text tables                                  */
/* ------------------------------------------------------------------ */
/* Longest field dr_format_fixed writes for one finite value ("%.17f" of -DBL_MAX is
 * 327 characters) and the most decimals it accepts. */
#define DR_FORMAT_FIELD_MAX 336
#define DR_FORMAT_DECIMALS_MAX 17

/* Exact size of the text dr_format_fixed makes of a whole table.
 * Given:    cols[ncol * n], the table column after column (column j at cols + j n), any
 *           unit; ncol >= 1; n >= 0 rows; decimals[ncol], each 0..DR_FORMAT_DECIMALS_MAX.
 * Returned: *bytes, the number of bytes of the n rows (separators and newlines included).
 * Status:   DR_OK, DR_ERR_SIZE (ncol 0), DR_ERR_ARG (decimals), DR_ERR_NONFINITE (a NaN
 *           or Inf value), DR_ERR_INTERRUPTED. */
int dr_format_fixed_size(const double *cols, size_t ncol, size_t n, const int *decimals,
                         size_t *bytes);

/* Rows of a table as delimited text with a fixed number of decimals per column, like
 * printf "%.*f": rounding half away from zero of |v| 10^d in double precision (differs
 * from a correctly rounded decimal only when |v| 10^d is within its relative rounding
 * error 1.1e-16 of a half-integer); a value that rounds to zero has no minus sign.
 * Given:    cols, ncol, n, decimals as dr_format_fixed_size; sep the field separator (not
 *           a digit, '-', '.', NUL or newline); buf[cap] the output.
 * Returned: buf[0 .. *written) holds *rows complete rows "v<sep>v...\n" (no NUL); fewer
 *           than n rows when buf is full: call again from row *rows.
 * Status:   DR_OK (also when buf filled up after at least one row), DR_ERR_SIZE (ncol 0,
 *           or not even the first row fits in cap), DR_ERR_ARG (decimals, sep),
 *           DR_ERR_NONFINITE (a NaN or Inf value: *rows and *written stop before its
 *           row), DR_ERR_INTERRUPTED. */
int dr_format_fixed(const double *cols, size_t ncol, size_t n, const int *decimals,
                    char sep, char *buf, size_t cap, size_t *written, size_t *rows);

#ifdef __cplusplus
}
#endif
#endif /* DYNROUGH_H */
