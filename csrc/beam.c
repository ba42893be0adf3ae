/* beam.c -- infinite Euler-Bernoulli beam on a Kelvin foundation under a moving
 * load (physics.md section 4): roots of the dispersion quartic, the moving
 * receptance by residues, the stationary receptance, the steady deflection
 * bowl of a constant moving load, the static shape, and the sampled receptance and
 * causal kernel of a load linear between samples (the deflection under a load history).
 *
 * Non-dimensional form used throughout: k = beta kappa, beta = (K/4EI)^(1/4),
 * D(k) = (K/4) f(kappa) with f = kappa^4 + p kappa^2 + q kappa + r,
 *   p = -4 alpha^2 (alpha = v/v_cr),
 *   q = 4 beta (2 m Omega v - i C v) / K,
 *   r = 4 (K - m Omega^2 + i C Omega) / K,
 * so that dD/dk = (K / (4 beta)) f'(kappa) and H = i (4 beta/K) sum_{Im kappa>0} 1/f'(kappa). */
#include <math.h>
#include <limits.h>
#include <string.h>

#include "dynrough.h"
#include "internal.h"

/* |Im kappa| below this (relative to max(1, |kappa|)) counts as a real root
 * when C = 0: the coefficients are then real and complex roots come in exact
 * conjugate pairs, so a computed |Im| this small is a real (or double) root. */
#define DR_REALROOT_TOL 1e-7

/* a / b without the C99 Annex G special-value handling (__divdc3): the operands here
 * are finite and far from overflow, and this is several times faster. */
static inline double complex cdiv(double complex a, double complex b)
{
    const double br = creal(b), bi = cimag(b), d = 1.0 / (br * br + bi * bi);
    return ((creal(a) * br + cimag(a) * bi) + I * (cimag(a) * br - creal(a) * bi)) * d;
}

/* ---- quadratic and cubic helpers (complex, cancellation-free) ---- */

/* Roots of z^2 + b z + c = 0. */
static void quad_roots(double complex b, double complex c, double complex *z1, double complex *z2)
{
    double complex d = csqrt(b * b - 4.0 * c);
    if (creal(conj(b) * d) < 0.0)
        d = -d;
    double complex t = -0.5 * (b + d); /* |t| is the larger root: no cancellation */
    *z1 = t;
    *z2 = (t != 0.0) ? cdiv(c, t) : 0.0;
}

/* The root of largest modulus of y^3 + a y^2 + b y + c = 0 (Cardano), Newton polished. */
static double complex cubic_big_root(double complex a, double complex b, double complex c)
{
    const double complex P = b - a * a / 3.0;
    const double complex Q = 2.0 * a * a * a / 27.0 - a * b / 3.0 + c;
    double complex s = csqrt(Q * Q / 4.0 + P * P * P / 27.0);
    double complex u3 = -Q / 2.0 + s, u3b = -Q / 2.0 - s;
    if (cabs(u3b) > cabs(u3))
        u3 = u3b;
    double complex best = -a / 3.0;
    if (u3 != 0.0) {
        double complex u = cpow(u3, 1.0 / 3.0);
        const double complex w = -0.5 + 0.86602540378443864676 * I;
        double bm = -1.0;
        for (int j = 0; j < 3; j++) {
            double complex y = u - cdiv(P, 3.0 * u) - a / 3.0;
            if (cabs(y) > bm) {
                bm = cabs(y);
                best = y;
            }
            u *= w;
        }
    }
    for (int it = 0; it < 3; it++) {
        double complex f = ((best + a) * best + b) * best + c;
        double complex fp = (3.0 * best + 2.0 * a) * best + b;
        if (fp == 0.0)
            break;
        best -= cdiv(f, fp);
    }
    return best;
}

/* Roots of kappa^4 + p kappa^2 + q kappa + r = 0: Ferrari's resolvent, then
 * Newton polish of every root on the full quartic. */
static void depressed_quartic(double complex p, double complex q, double complex r,
                              double complex z[4])
{
    double complex y = cubic_big_root(p, p * p / 4.0 - r, -q * q / 8.0);
    double complex s = csqrt(2.0 * y);
    if (cabs(s) < 1e-150 || cabs(q) == 0.0) { /* biquadratic */
        double complex a1, a2;
        quad_roots(p, r, &a1, &a2);
        z[0] = csqrt(a1);
        z[1] = -z[0];
        z[2] = csqrt(a2);
        z[3] = -z[2];
    } else {
        const double complex h = p / 2.0 + y, g = cdiv(q, 2.0 * s);
        quad_roots(-s, h + g, &z[0], &z[1]);
        quad_roots(s, h - g, &z[2], &z[3]);
    }
    for (int j = 0; j < 4; j++) {
        for (int it = 0; it < 4; it++) {
            double complex x = z[j], x2 = x * x;
            double complex f = (x2 + p) * x2 + q * x + r;
            double complex fp = (4.0 * x2 + 2.0 * p) * x + q;
            if (fp == 0.0)
                break;
            double complex dx = cdiv(f, fp);
            z[j] = x - dx;
            const double d2 = creal(dx) * creal(dx) + cimag(dx) * cimag(dx);
            const double z2 = creal(z[j]) * creal(z[j]) + cimag(z[j]) * cimag(z[j]);
            if (d2 <= 1e-32 * z2)
                break;
        }
    }
}

static int bad_params(double EI, double m, double K, double C)
{
    return !(EI > 0.0) || !(m > 0.0) || !(K > 0.0) || !(C >= 0.0) || !isfinite(EI) ||
           !isfinite(m) || !isfinite(K) || !isfinite(C);
}

double dr_beam_critical_speed(double EI, double m, double K)
{
    return pow(4.0 * K * EI / (m * m), 0.25);
}

/* Roots of kappa^4 + p kappa^2 + q kappa + r, sorted: the two with Im > 0 first.
 * undamped: the coefficients are real, refuse (near-)real roots. */
static int sorted_roots(double complex p, double complex q, double complex r, int undamped,
                        double complex z[4])
{
    double complex raw[4];
    depressed_quartic(p, q, r, raw);
    int nu = 0, nl = 0;
    double complex up[4], lo[4];
    for (int j = 0; j < 4; j++) {
        double scale = cabs(raw[j]) > 1.0 ? cabs(raw[j]) : 1.0;
        if (undamped && fabs(cimag(raw[j])) <= DR_REALROOT_TOL * scale)
            return DR_ERR_REALROOT;
        if (cimag(raw[j]) > 0.0)
            up[nu++] = raw[j];
        else
            lo[nl++] = raw[j];
    }
    /* With C > 0 no root is real and exactly two lie in each half plane
     * (the count cannot change as no root crosses the real axis). */
    if (nu != 2 || nl != 2)
        return DR_ERR_REALROOT;
    z[0] = up[0];
    z[1] = up[1];
    z[2] = lo[0];
    z[3] = lo[1];
    return DR_OK;
}

/* Coefficients of the non-dimensional quartic (see the top of this file). */
typedef struct {
    double beta, vcr, al;
} beam_scale;

static beam_scale scales(double EI, double m, double K, double v)
{
    beam_scale s;
    s.beta = pow(K / (4.0 * EI), 0.25);
    s.vcr = dr_beam_critical_speed(EI, m, K);
    s.al = v / s.vcr;
    return s;
}

static int kappa_roots(double EI, double m, double K, double C, double v, double Om,
                       double complex z[4])
{
    const beam_scale s = scales(EI, m, K, v);
    const double complex p = -4.0 * s.al * s.al;
    const double complex q = 4.0 * s.beta * (2.0 * m * Om * v - I * C * v) / K;
    const double complex r = 4.0 * (K - m * Om * Om + I * C * Om) / K;
    return sorted_roots(p, q, r, C == 0.0, z);
}

int dr_beam_roots(double EI, double m, double K, double C, double v, double Omega,
                  double complex k[4])
{
    if (bad_params(EI, m, K, C) || !isfinite(v) || v < 0.0 || !isfinite(Omega))
        return DR_ERR_ARG;
    double complex z[4];
    int st = kappa_roots(EI, m, K, C, v, Omega, z);
    if (st < 0)
        return st;
    const double beta = pow(K / (4.0 * EI), 0.25);
    for (int j = 0; j < 4; j++)
        k[j] = beta * z[j];
    return v >= dr_beam_critical_speed(EI, m, K) ? DR_WARN_CRITICAL : DR_OK;
}

static double complex fprime(const double complex *pq, double complex x)
{
    return (4.0 * x * x + 2.0 * pq[0]) * x + pq[1];
}

int dr_beam_receptance(double EI, double m, double K, double C, double v, const double *Omega,
                       size_t n, double complex *H)
{
    if (bad_params(EI, m, K, C) || !isfinite(v) || v < 0.0)
        return DR_ERR_ARG;
    if (!dr_all_finite(Omega, n))
        return DR_ERR_NONFINITE;
    const beam_scale s = scales(EI, m, K, v);
    const double complex p = -4.0 * s.al * s.al;
    const double qa = 8.0 * s.beta * m * v / K, qb = -4.0 * s.beta * C * v / K;
    const double ra = 4.0 * m / K, rb = 4.0 * C / K;
    const double complex gain = I * (4.0 * s.beta / K);
    for (size_t i = 0; i < n; i++) {
        const double Om = Omega[i];
        const double complex q = qa * Om + I * qb;
        const double complex r = (4.0 - ra * Om * Om) + I * (rb * Om);
        double complex z[4];
        int st = sorted_roots(p, q, r, C == 0.0, z);
        if (st < 0)
            return st;
        const double complex pq[2] = {p, q};
        H[i] = gain * (cdiv(1.0, fprime(pq, z[0])) + cdiv(1.0, fprime(pq, z[1])));
    }
    return v >= s.vcr ? DR_WARN_CRITICAL : DR_OK;
}

int dr_beam_receptance_stationary(double EI, double m, double K, double C, const double *Omega,
                                  size_t n, double complex *H)
{
    if (bad_params(EI, m, K, C))
        return DR_ERR_ARG;
    if (!dr_all_finite(Omega, n))
        return DR_ERR_NONFINITE;
    for (size_t i = 0; i < n; i++) {
        const double Om = Omega[i];
        const double complex a = K - m * Om * Om + I * C * Om;
        /* (1/2pi) int dk / (EI k^4 + a) = 1 / (2 sqrt2 EI^(1/4) a^(3/4)), analytic
         * in a off the negative real axis (principal branch). */
        if (cimag(a) == 0.0 && creal(a) <= 0.0)
            return DR_ERR_REALROOT;
        H[i] = 1.0 / (2.0 * sqrt(2.0) * pow(EI, 0.25) * cpow(a, 0.75));
    }
    return DR_OK;
}

int dr_beam_bowl(double EI, double m, double K, double C, double v, double P, const double *xi,
                 size_t n, double *u)
{
    if (bad_params(EI, m, K, C) || !isfinite(v) || v < 0.0 || !isfinite(P))
        return DR_ERR_ARG;
    if (!dr_all_finite(xi, n))
        return DR_ERR_NONFINITE;
    double complex z[4];
    int st = kappa_roots(EI, m, K, C, v, 0.0, z);
    if (st < 0)
        return st;
    const double beta = pow(K / (4.0 * EI), 0.25);
    const double al = v / dr_beam_critical_speed(EI, m, K);
    const double complex pq[2] = {-4.0 * al * al, -4.0 * beta * I * C * v / K};
    double complex res[4];
    for (int j = 0; j < 4; j++)
        res[j] = (4.0 * beta / K) / fprime(pq, z[j]);
    for (size_t i = 0; i < n; i++) {
        const double s = beta * xi[i];
        double complex acc;
        if (s >= 0.0)
            acc = I * (res[0] * cexp(I * z[0] * s) + res[1] * cexp(I * z[1] * s));
        else
            acc = -I * (res[2] * cexp(I * z[2] * s) + res[3] * cexp(I * z[3] * s));
        u[i] = P * creal(acc);
    }
    return v >= dr_beam_critical_speed(EI, m, K) ? DR_WARN_CRITICAL : DR_OK;
}

int dr_beam_static_shape(double EI, double K, double P, const double *x, size_t n, double *w)
{
    if (!(EI > 0.0) || !(K > 0.0) || !isfinite(EI) || !isfinite(K) || !isfinite(P))
        return DR_ERR_ARG;
    if (!dr_all_finite(x, n))
        return DR_ERR_NONFINITE;
    const double beta = pow(K / (4.0 * EI), 0.25);
    const double w0 = P * beta / (2.0 * K);
    for (size_t i = 0; i < n; i++) {
        const double bx = beta * fabs(x[i]);
        w[i] = w0 * exp(-bx) * (cos(bx) + sin(bx));
    }
    return DR_OK;
}

double dr_beam_decay_rate(double m, double K, double C)
{
    const double w0 = sqrt(K / m), z0 = C / (2.0 * sqrt(K * m));
    /* slowest fixed-frame decay over all wavenumbers: omega_k >= w0 */
    if (z0 <= 1.0)
        return z0 * w0;
    return w0 / (z0 + sqrt(z0 * z0 - 1.0)); /* = w0 (z0 - sqrt(z0^2-1)), cancellation-free */
}

int dr_beam_receptance_uniform(double EI, double m, double K, double C, double v, double dOmega,
                               size_t nb, double step_max, double complex *H)
{
    if (bad_params(EI, m, K, C) || !isfinite(v) || v < 0.0 || !(dOmega > 0.0) ||
        !isfinite(dOmega) || !(step_max > 0.0))
        return DR_ERR_ARG;
    if (nb < 1)
        return DR_ERR_SIZE;
    size_t r = (size_t)floor(step_max / dOmega);
    if (r < 1)
        r = 1;
    if (r == 1 || nb < 8 * r) { /* the grid is already coarse: exact everywhere */
        double *Om = dr_malloc(nb * sizeof(double));
        if (!Om)
            return DR_ERR_NOMEM;
        for (size_t k = 0; k < nb; k++)
            Om[k] = (double)k * dOmega;
        int st = dr_beam_receptance(EI, m, K, C, v, Om, nb, H);
        dr_free(Om);
        return st;
    }
    /* coarse nodes at every r-th fine frequency (exact there), two beyond the end */
    const size_t nc = (nb - 1) / r + 3;
    double *Om = dr_malloc(nc * sizeof(double));
    double complex *T = dr_malloc(nc * sizeof(double complex));
    int st = DR_OK;
    if (!Om || !T) {
        st = DR_ERR_NOMEM;
        goto done;
    }
    for (size_t c = 0; c < nc; c++)
        Om[c] = (double)(c * r) * dOmega;
    st = dr_beam_receptance(EI, m, K, C, v, Om, nc, T);
    if (st < 0)
        goto done;
    /* 4-point Lagrange on the uniform coarse grid; node -1 is conj(T[1]) by
     * Hermitian symmetry H(-Omega) = conj H(Omega). */
    for (size_t k = 0; k < nb; k++) {
        const size_t c = k / r;
        const double t = (double)(k - c * r) / (double)r;
        if (t == 0.0) {
            H[k] = T[c];
            continue;
        }
        const double complex fm = c == 0 ? conj(T[1]) : T[c - 1];
        const double complex f0 = T[c], f1 = T[c + 1], f2 = T[c + 2];
        const double wm = -t * (t - 1.0) * (t - 2.0) / 6.0;
        const double w0 = (t + 1.0) * (t - 1.0) * (t - 2.0) / 2.0;
        const double w1 = -(t + 1.0) * t * (t - 2.0) / 2.0;
        const double w2 = (t + 1.0) * t * (t - 1.0) / 6.0;
        H[k] = wm * fm + w0 * f0 + w1 * f1 + w2 * f2;
    }
done:
    dr_free(Om);
    dr_free(T);
    return st;
}

/* ---- the sampled (first-order-hold) moving receptance ---- */

/* Far aliases summed exactly beyond the near ones (their sum is smooth in Omega and is
 * interpolated); the rest is the integral of the high-frequency power law. */
#define DR_FOH_FAR 16
/* most aliases of the receptance summed exactly per bin (mn): realistic sampling needs a
 * few, even dx = 10 m at 20 m/s ~1e3; 2^16 keeps the sum below ~0.1 s at the smallest P */
#define DR_FOH_MAX_ALIAS 65536.0

/* 4-point Lagrange interpolation of a complex table T at nodes X (increasing) around
 * interval i (X[i] <= x <= X[i+1]); i - 1 and i + 2 must be valid indices. */
static inline double complex lagrange4(const double *X, const double complex *T, size_t i,
                                       double x)
{
    const double x0 = X[i - 1], x1 = X[i], x2 = X[i + 1], x3 = X[i + 2];
    const double a = x - x0, b = x - x1, c = x - x2, d = x - x3;
    const double w0 = b * c * d / ((x0 - x1) * (x0 - x2) * (x0 - x3));
    const double w1 = a * c * d / ((x1 - x0) * (x1 - x2) * (x1 - x3));
    const double w2 = a * b * d / ((x2 - x0) * (x2 - x1) * (x2 - x3));
    const double w3 = a * b * c / ((x3 - x0) * (x3 - x1) * (x3 - x2));
    return w0 * T[i - 1] + w1 * T[i] + w2 * T[i + 1] + w3 * T[i + 2];
}

/* The frequency range [rad/s] below which the moving receptance has structure on the scale
 * of the decay rate sigma (the cut-off omega0 Doppler-shifted by the waves near beta), and
 * above which it is a smooth power law with slowly varying phase (~Omega^-3/2). */
static double feature_limit(double EI, double m, double K, double C, double v)
{
    const beam_scale s = scales(EI, m, K, v);
    const double w0 = sqrt(K / m), sig = dr_beam_decay_rate(m, K, C);
    return 1.5 * (2.0 * w0 * (1.0 + s.al) + 4.0 * s.beta * v) + 32.0 * sig;
}

int dr_beam_foh_size(double EI, double m, double K, double C, double v, double dt,
                     size_t *nexact)
{
    if (bad_params(EI, m, K, C) || !isfinite(v) || v < 0.0 || !(dt > 0.0) || !isfinite(dt))
        return DR_ERR_ARG;
    if (!(C > 0.0))
        return DR_ERR_REALROOT;
    const double sig = dr_beam_decay_rate(m, K, C), Ws = 2.0 * DR_PI / dt;
    const double Wu = feature_limit(EI, m, K, C, v);
    const double mn = fmax(1.0, ceil(Wu / Ws + 0.5));
    /* the aliases summed at each of the P/2 + 1 bins: a step so coarse that the beam's
     * features repeat more than DR_FOH_MAX_ALIAS times inside it asks for (2 mn + 1) P/2
     * interpolations (not counted in nexact) and an int beyond range */
    if (!(mn <= DR_FOH_MAX_ALIAS))
        return DR_ERR_SIZE;
    const double top = (mn + 0.5) * Ws;
    double n = Wu / (sig / 32.0) + 4.0;
    if (top > Wu)
        n += log(top / Wu) / log1p(1.0 / 64.0) + 4.0;
    n += 66.0 * 2.0 * DR_FOH_FAR;
    if (!(n < 1e15))
        return DR_ERR_SIZE;
    *nexact = (size_t)n;
    return DR_OK;
}

int dr_beam_receptance_foh(double EI, double m, double K, double C, double v, double dt,
                           size_t P, double complex *Hd)
{
    if (bad_params(EI, m, K, C) || !isfinite(v) || v < 0.0 || !(dt > 0.0) || !isfinite(dt))
        return DR_ERR_ARG;
    if (!(C > 0.0))
        return DR_ERR_REALROOT;
    if (P < 2)
        return DR_ERR_SIZE;
    size_t nex;
    int st = dr_beam_foh_size(EI, m, K, C, v, dt, &nex);
    if (st < 0)
        return st;
    const double sig = dr_beam_decay_rate(m, K, C), Ws = 2.0 * DR_PI / dt;
    const double Wu = feature_limit(EI, m, K, C, v), h0 = sig / 32.0;
    const int mn = (int)fmax(1.0, ceil(Wu / Ws + 0.5));
    const double top = ((double)mn + 0.5) * Ws;
    const size_t nb = P / 2 + 1;

    /* table of exact H: uniform h0 on [0, Wu] (one node below 0 by symmetry is added at
     * lookup), then geometric (ratio 1 + 1/64) up to beyond `top` */
    const size_t nu = (size_t)ceil(Wu / h0) + 1;
    size_t ng = 0;
    if (top + 4.0 * Wu / 64.0 > (double)(nu - 1) * h0)
        ng = (size_t)ceil(log((top + 4.0 * top / 64.0) / ((double)(nu - 1) * h0)) /
                          log1p(1.0 / 64.0)) + 3;
    const size_t nt = nu + ng + 1; /* + the node at -h0 */
    double *X = dr_malloc(nt * sizeof(double));
    double complex *T = dr_malloc(nt * sizeof(double complex));
    /* far aliases: Q(W) = sum_{|m| > mn} H(W + m Ws) (2 / ((W + m Ws) dt))^2, smooth in W,
     * on the uniform nodes W = k dq, k = -1..NQ (dq = Ws/2 / (NQ - 1)); Q(-W) = conj Q(W) */
    enum { NQ = 65 };
    const size_t nqx = (size_t)(NQ + 1) * 2 * DR_FOH_FAR;
    double *Xq = dr_malloc(nqx * sizeof(double));
    double complex *Hq = dr_malloc(nqx * sizeof(double complex));
    double complex Q[NQ + 2];
    if (!X || !T || !Xq || !Hq) {
        st = DR_ERR_NOMEM;
        goto done;
    }
    for (size_t i = 0; i < nu; i++)
        X[i + 1] = (double)i * h0;
    for (size_t i = 0; i < ng; i++)
        X[nu + 1 + i] = X[nu] * pow(1.0 + 1.0 / 64.0, (double)(i + 1));
    st = dr_beam_receptance(EI, m, K, C, v, X + 1, nt - 1, T + 1);
    if (st < 0)
        goto done;
    X[0] = -h0;
    T[0] = conj(T[2]);
    const double dq = 0.5 * Ws / (double)(NQ - 1);
    {
        size_t c = 0;
        for (int k = 0; k <= NQ; k++)
            for (int j = 1; j <= DR_FOH_FAR; j++) {
                const double a = (double)(mn + j) * Ws;
                Xq[c++] = a + (double)k * dq; /* W + m Ws, m > 0 */
                Xq[c++] = a - (double)k * dq; /* |W - m Ws|, m < 0: H there is conj H(|.|) */
            }
        int sq = dr_beam_receptance(EI, m, K, C, v, Xq, c, Hq);
        if (sq < 0) {
            st = sq;
            goto done;
        }
        c = 0;
        const double mf = (double)(mn + DR_FOH_FAR);
        const double sc = 4.0 / (dt * dt);
        for (int k = 0; k <= NQ; k++) {
            const double W = (double)k * dq;
            double complex s = 0.0, hp = 0.0, hm = 0.0;
            for (int j = 1; j <= DR_FOH_FAR; j++) {
                const double wp = Xq[c], wm = Xq[c + 1];
                hp = Hq[c];
                hm = conj(Hq[c + 1]);
                s += hp * (sc / (wp * wp)) + hm * (sc / (wm * wm));
                c += 2;
            }
            /* tail |m| > mn + FAR: H ~ H(last) (W'/last)^-3/2 (the stationary high-frequency
             * law), and sum_{m > M} (W + m Ws)^-7/2 ~ (W + (M + 1/2) Ws)^-5/2 / (5/2 Ws) */
            const double lp = W + mf * Ws, lm = -W + mf * Ws;
            s += hp * pow(lp, 1.5) * sc * pow(lp + 0.5 * Ws, -2.5) / (2.5 * Ws);
            s += hm * pow(lm, 1.5) * sc * pow(lm + 0.5 * Ws, -2.5) / (2.5 * Ws);
            Q[k + 1] = s;
        }
        Q[0] = conj(Q[2]);
    }
    {
        const double dW = Ws / (double)P;
        const double lr = log1p(1.0 / 64.0);
        for (int mm = -mn; mm <= mn; mm++) {
            if (DR_INTERRUPTED()) {
                st = DR_ERR_INTERRUPTED;
                goto done;
            }
            for (size_t k = 0; k < nb; k++) {
                const double Wq = (double)k * dW + (double)mm * Ws;
                const double aw = fabs(Wq);
                size_t i; /* X[i] <= aw < X[i+1] */
                if (aw < X[nu]) {
                    i = (size_t)(aw / h0) + 1;
                    if (i > nu - 1)
                        i = nu - 1;
                } else {
                    i = nu + (size_t)(log(aw / X[nu]) / lr);
                    if (i > nt - 2)
                        i = nt - 2;
                    while (i > nu && X[i] > aw)
                        i--;
                    while (i + 2 < nt && X[i + 1] <= aw)
                        i++;
                }
                if (i < 1)
                    i = 1;
                if (i + 2 >= nt)
                    i = nt - 3;
                double complex h = lagrange4(X, T, i, aw);
                if (Wq < 0.0)
                    h = conj(h);
                const double th = 0.5 * Wq * dt;
                const double sinc = th == 0.0 ? 1.0 : sin(th) / th;
                if (mm == -mn)
                    Hd[k] = h * (sinc * sinc);
                else
                    Hd[k] += h * (sinc * sinc);
            }
        }
        for (size_t k = 0; k < nb; k++) {
            const double W = (double)k * dW;
            const double s2 = sin(0.5 * W * dt);
            const double u = W / dq;
            size_t j = (size_t)u; /* nodes j-1 .. j+2 are Q[j] .. Q[j+3] */
            if (j > NQ - 2)
                j = NQ - 2;
            const double t = u - (double)j;
            const double c0 = -t * (t - 1.0) * (t - 2.0) / 6.0;
            const double c1 = (t + 1.0) * (t - 1.0) * (t - 2.0) / 2.0;
            const double c2 = -(t + 1.0) * t * (t - 2.0) / 2.0;
            const double c3 = (t + 1.0) * t * (t - 1.0) / 6.0;
            Hd[k] += (s2 * s2) * (c0 * Q[j] + c1 * Q[j + 1] + c2 * Q[j + 2] + c3 * Q[j + 3]);
        }
        Hd[0] = creal(Hd[0]);
        if (P % 2 == 0)
            Hd[nb - 1] = creal(Hd[nb - 1]); /* real at Nyquist by symmetry */
    }
    if (!dr_all_finite((const double *)Hd, 2 * nb))
        st = DR_ERR_RANGE;
done:
    dr_free(X);
    dr_free(T);
    dr_free(Xq);
    dr_free(Hq);
    return st;
}

int dr_beam_foh_kernel(double EI, double m, double K, double C, double v, double dt, size_t P,
                       double *c, double *tail)
{
    if (P < 2 || P > (size_t)INT_MAX || !c)
        return DR_ERR_SIZE;
    const size_t nb = P / 2 + 1;
    double complex *Hd = dr_malloc(nb * sizeof(double complex));
    if (!Hd)
        return DR_ERR_NOMEM;
    int st = dr_beam_receptance_foh(EI, m, K, C, v, dt, P, Hd);
    if (st >= 0) {
        fftw_plan inv = dr_fft_acquire(DR_FFT_C2R, P);
        if (!inv) {
            st = DR_ERR_FFTW;
        } else {
            const double s = 1.0 / (double)P;
            for (size_t k = 0; k < nb; k++)
                Hd[k] *= s;
            fftw_execute_dft_c2r(inv, Hd, c);
            dr_fft_release(inv);
            if (tail) {
                double mx = 0.0, tl = 0.0;
                for (size_t j = 0; j < P; j++) {
                    mx = fmax(mx, fabs(c[j]));
                    if (j >= P - P / 8)
                        tl = fmax(tl, fabs(c[j]));
                }
                *tail = mx > 0.0 ? tl / mx : 0.0;
            }
        }
    }
    dr_free(Hd);
    return st;
}
