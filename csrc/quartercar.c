/* quartercar.c -- the quarter car: FRFs, tyre-force FRF, response PSDs,
 * state space, exact (first-order-hold) discretisation, time stepping.
 * Conventions: physics.md sections 1 and 3; e^{+i w t} harmonics. */
#include <float.h>
#include <math.h>
#include <pthread.h>
#include <string.h>

#include "dynrough.h"
#include "internal.h"

/* ---------------------------------------------------------------- */
/* parameters                                                       */
/* ---------------------------------------------------------------- */

int dr_qc_check(const dr_quarter_car *car)
{
    if (!car)
        return DR_ERR_ARG;
    const double p[6] = {car->ms, car->mt, car->ks, car->cs, car->kt, car->ct};
    for (int i = 0; i < 6; i++)
        if (!isfinite(p[i]))
            return DR_ERR_ARG;
    if (!(car->ms > 0.0 && car->mt > 0.0 && car->ks > 0.0 && car->kt > 0.0 &&
          car->cs >= 0.0 && car->ct >= 0.0))
        return DR_ERR_ARG;
    return DR_OK;
}

/* ---------------------------------------------------------------- */
/* two-thread range split for the frequency-domain kernels            */
/* ---------------------------------------------------------------- */

typedef void (*range_fn)(void *ctx, size_t lo, size_t hi);
typedef struct { range_fn fn; void *ctx; size_t lo, hi; } range_job;

static void *range_thread(void *arg)
{
    range_job *j = (range_job *)arg;
    j->fn(j->ctx, j->lo, j->hi);
    return NULL;
}

#define DR_PAR_MIN 32768 /* below this one thread is faster than starting another */

/* Run fn over [0, n) on the calling thread and, for large n, one more thread.
 * If the second thread cannot start, the calling thread does all the work. */
static void parallel_range(range_fn fn, void *ctx, size_t n)
{
    if (n < DR_PAR_MIN) {
        fn(ctx, 0, n);
        return;
    }
    range_job job = {fn, ctx, n / 2, n};
    pthread_t th;
    if (pthread_create(&th, NULL, range_thread, &job) != 0) {
        fn(ctx, 0, n);
        return;
    }
    fn(ctx, 0, n / 2);
    pthread_join(th, NULL);
}

/* ---------------------------------------------------------------- */
/* frequency response                                               */
/* ---------------------------------------------------------------- */

/* Coefficients of Delta(w) = D1 D3 - D2^2 expanded:
 *   Re = ms mt w^4 - (cs ct + (ms + mt) ks + ms kt) w^2 + ks kt
 *      = ms mt (w^2 - r1)(w^2 - r2)            (product form, no cancellation
 *                                               away from the roots)
 *   Im = w [(ks ct + cs kt) - ((ms + mt) cs + ms ct) w^2]. */
typedef struct {
    double ms, mt, ks, cs, kt, ct, mm, r1, r2, real_roots, bq, im1, im3;
} qc_coef;

static void qc_coefficients(const dr_quarter_car *c, qc_coef *q)
{
    q->ms = c->ms; q->mt = c->mt; q->ks = c->ks; q->cs = c->cs; q->kt = c->kt; q->ct = c->ct;
    q->mm = c->ms * c->mt;
    q->bq = c->cs * c->ct + (c->ms + c->mt) * c->ks + c->ms * c->kt;
    const double cq = c->ks * c->kt;
    const double disc = q->bq * q->bq - 4.0 * q->mm * cq;
    if (disc >= 0.0) {
        /* stable quadratic roots in X = w^2: q0 = (b + sqrt(disc)) / 2 */
        const double q0 = 0.5 * (q->bq + sqrt(disc));
        q->r1 = q0 / q->mm;
        q->r2 = cq / q0;
        q->real_roots = 1.0;
    } else {
        q->r1 = q->r2 = 0.0;
        q->real_roots = 0.0;
    }
    q->im1 = c->ks * c->ct + c->cs * c->kt;
    q->im3 = (c->ms + c->mt) * c->cs + c->ms * c->ct;
}

typedef struct {
    qc_coef q;
    const double *omega;
    double *hs, *ht, *t;
    int definition;
} frf_ctx;

/* (a + i b)(c + i d), real arithmetic (no __muldc3 call in the hot loop). */
#define CMUL(a, b, c, d, re, im) do { const double a_ = (a), b_ = (b), c_ = (c), d_ = (d); \
    (re) = a_ * c_ - b_ * d_; (im) = a_ * d_ + b_ * c_; } while (0)

/* D4 / Delta as (re, im): one division, conj(Delta) / |Delta|^2 (|Delta|^2 overflows
 * only for w > 1e37 rad/s). */
#define D4_OVER_DELTA(q, w, re, im, RR) do { \
    const double w2_ = (w) * (w); \
    const double dre_ = (RR) ? (q)->mm * (w2_ - (q)->r1) * (w2_ - (q)->r2) \
                             : ((q)->mm * w2_ - (q)->bq) * w2_ + (q)->ks * (q)->kt; \
    const double dim_ = (w) * ((q)->im1 - (q)->im3 * w2_); \
    const double s_ = 1.0 / (dre_ * dre_ + dim_ * dim_); \
    CMUL((q)->kt, (w) * (q)->ct, dre_ * s_, -dim_ * s_, re, im); } while (0)

/* The hot loops are written once as always-inline bodies with compile-time flags
 * (RR: the real part of Delta in product form; PAPER: the load definition) and
 * instantiated per flag value, so each copy is branch-free and vectorisable. */
#define DR_INLINE static inline __attribute__((always_inline))

DR_INLINE void frf_body(const frf_ctx *c, size_t lo, size_t hi, const int RR)
{
    const qc_coef *q = &c->q;
    double *restrict hs = c->hs, *restrict ht = c->ht;
    const double *restrict om = c->omega;
    for (size_t i = lo; i < hi; i++) {
        const double w = om[i], csw = w * q->cs;
        double d4r, d4i, r1, i1, r2, i2;
        D4_OVER_DELTA(q, w, d4r, d4i, RR);
        CMUL(q->ks, csw, d4r, d4i, r1, i1);
        CMUL(q->ks - q->ms * w * w, csw, d4r, d4i, r2, i2);
        hs[2 * i] = r1;
        hs[2 * i + 1] = i1;
        ht[2 * i] = r2;
        ht[2 * i + 1] = i2;
    }
}

static void frf_range(void *vctx, size_t lo, size_t hi)
{
    const frf_ctx *c = (const frf_ctx *)vctx;
    if (c->q.real_roots != 0.0)
        frf_body(c, lo, hi, 1);
    else
        frf_body(c, lo, hi, 0);
}

DR_INLINE void tforce_body(const frf_ctx *c, size_t lo, size_t hi, const int RR, const int PAPER)
{
    const qc_coef *q = &c->q;
    const double msmt = q->ms + q->mt;
    double *restrict t = c->t;
    const double *restrict om = c->omega;
    for (size_t i = lo; i < hi; i++) {
        const double w = om[i], w2 = w * w, csw = w * q->cs;
        double d4r, d4i, tr, ti;
        D4_OVER_DELTA(q, w, d4r, d4i, RR);
        if (PAPER) { /* T = D4 Ht = D4 D1 D4 / Delta */
            double hr, hi_;
            CMUL(q->ks - q->ms * w2, csw, d4r, d4i, hr, hi_);
            CMUL(q->kt, w * q->ct, hr, hi_, tr, ti);
        } else {     /* T = -w^2 D4 ((ms + mt)(ks + i w cs) - ms mt w^2) / Delta */
            CMUL(msmt * q->ks - q->mm * w2, msmt * csw, d4r, d4i, tr, ti);
            tr *= -w2;
            ti *= -w2;
        }
        t[2 * i] = tr;
        t[2 * i + 1] = ti;
    }
}

static void tforce_range(void *vctx, size_t lo, size_t hi)
{
    const frf_ctx *c = (const frf_ctx *)vctx;
    const int rr = c->q.real_roots != 0.0, paper = c->definition == DR_TYRE_FORCE_PAPER;
    if (rr && paper) tforce_body(c, lo, hi, 1, 1);
    else if (rr) tforce_body(c, lo, hi, 1, 0);
    else if (paper) tforce_body(c, lo, hi, 0, 1);
    else tforce_body(c, lo, hi, 0, 0);
}

int dr_qc_frf(const dr_quarter_car *car, const double *omega, size_t n, double *hs, double *ht)
{
    int st = dr_qc_check(car);
    if (st)
        return st;
    if (!dr_all_finite(omega, n))
        return DR_ERR_NONFINITE;
    if (!hs || !ht)
        return DR_ERR_ARG;
    frf_ctx c = {.omega = omega, .hs = hs, .ht = ht, .t = NULL, .definition = 0};
    qc_coefficients(car, &c.q);
    parallel_range(frf_range, &c, n);
    return DR_OK;
}

int dr_qc_tyre_force_frf(const dr_quarter_car *car, const double *omega, size_t n,
                         int definition, double *t)
{
    int st = dr_qc_check(car);
    if (st)
        return st;
    if (definition != DR_TYRE_FORCE_CORRECTED && definition != DR_TYRE_FORCE_PAPER)
        return DR_ERR_ARG;
    if (!dr_all_finite(omega, n))
        return DR_ERR_NONFINITE;
    frf_ctx c = {.omega = omega, .hs = NULL, .ht = NULL, .t = t, .definition = definition};
    qc_coefficients(car, &c.q);
    parallel_range(tforce_range, &c, n);
    return DR_OK;
}

/* ---------------------------------------------------------------- */
/* response PSDs                                                    */
/* ---------------------------------------------------------------- */

typedef struct {
    qc_coef q;
    const double *f, *g;
    double *const *out;
    int definition;
} psd_ctx;

DR_INLINE void psd_body(const psd_ctx *c, size_t lo, size_t hi, const int RR, const int PAPER)
{
    const qc_coef qq = c->q; /* local copy: no aliasing with the outputs */
    const qc_coef *q = &qq;
    double *restrict o0 = c->out[DR_QC_BODY_DISP], *restrict o1 = c->out[DR_QC_BODY_VEL],
           *restrict o2 = c->out[DR_QC_BODY_ACC], *restrict o3 = c->out[DR_QC_WHEEL_DISP],
           *restrict o4 = c->out[DR_QC_WHEEL_VEL], *restrict o5 = c->out[DR_QC_WHEEL_ACC],
           *restrict o6 = c->out[DR_QC_SUSPENSION], *restrict o7 = c->out[DR_QC_TYRE_DEFL],
           *restrict o8 = c->out[DR_QC_LOAD];
    const double *restrict fa = c->f, *restrict ga = c->g;
    for (size_t i = lo; i < hi; i++) {
        const double w = 2.0 * DR_PI * fa[i], w2 = w * w, w4 = w2 * w2, g = ga[i];
        const double dre = RR ? q->mm * (w2 - q->r1) * (w2 - q->r2)
                              : (q->mm * w2 - q->bq) * w2 + q->ks * q->kt;
        const double dim = w * (q->im1 - q->im3 * w2);
        const double gd = g / (dre * dre + dim * dim);                   /* G / |Delta|^2 */
        const double ctw = w * q->ct, csw = w * q->cs;
        const double d42 = q->kt * q->kt + ctw * ctw;
        const double hs2 = (q->ks * q->ks + csw * csw) * d42;            /* |Hs|^2 |Delta|^2 */
        const double d1r = q->ks - q->ms * w2;
        const double ht2 = (d1r * d1r + csw * csw) * d42;                /* |Ht|^2 |Delta|^2 */
        /* Ht - 1 = w^2 ((ms + mt)(ks + i w cs) - ms mt w^2) / Delta */
        const double pr = (q->ms + q->mt) * q->ks - q->mm * w2, pi_ = (q->ms + q->mt) * csw;
        const double td2 = w4 * (pr * pr + pi_ * pi_);
        /* Hs - Ht = ms w^2 D4 / Delta */
        const double st2 = q->ms * q->ms * w4 * d42;
        const double t2 = PAPER ? d42 * ht2 : d42 * td2;
        const double bs = hs2 * gd, bt = ht2 * gd;
        o0[i] = bs;
        o1[i] = w2 * bs;
        o2[i] = w4 * bs;
        o3[i] = bt;
        o4[i] = w2 * bt;
        o5[i] = w4 * bt;
        o6[i] = st2 * gd;
        o7[i] = td2 * gd;
        o8[i] = t2 * gd;
    }
}

static void psd_range(void *vctx, size_t lo, size_t hi)
{
    const psd_ctx *c = (const psd_ctx *)vctx;
    const int rr = c->q.real_roots != 0.0, paper = c->definition == DR_TYRE_FORCE_PAPER;
    if (rr && paper) psd_body(c, lo, hi, 1, 1);
    else if (rr) psd_body(c, lo, hi, 1, 0);
    else if (paper) psd_body(c, lo, hi, 0, 1);
    else psd_body(c, lo, hi, 0, 0);
}

int dr_qc_response_psd(const dr_quarter_car *car, const double *f, const double *g,
                       size_t n, int definition, double *const out[DR_QC_NRESP])
{
    int st = dr_qc_check(car);
    if (st)
        return st;
    if (definition != DR_TYRE_FORCE_CORRECTED && definition != DR_TYRE_FORCE_PAPER)
        return DR_ERR_ARG;
    /* one pass: 0 <= f, g <= DBL_MAX fails for NaN, Inf and negatives alike */
    int ok = 1;
    for (size_t i = 0; i < n; i++)
        ok &= (f[i] >= 0.0) & (f[i] <= DBL_MAX) & (g[i] >= 0.0) & (g[i] <= DBL_MAX);
    if (!ok)
        return dr_all_finite(f, n) && dr_all_finite(g, n) ? DR_ERR_ARG : DR_ERR_NONFINITE;
    for (int q = 0; q < DR_QC_NRESP; q++)
        if (!out[q])
            return DR_ERR_ARG;
    psd_ctx c = {.f = f, .g = g, .out = out, .definition = definition};
    qc_coefficients(car, &c.q);
    parallel_range(psd_range, &c, n);
    return DR_OK;
}

int dr_trapezoid(const double *f, size_t n, const double *y, size_t m, double *var)
{
    if (n == 0)
        return DR_ERR_SIZE;
    for (size_t q = 0; q < m; q++) {
        const double *yq = y + q * n;
        double s = 0.0;
        for (size_t i = 1; i < n; i++)
            s += 0.5 * (f[i] - f[i - 1]) * (yq[i] + yq[i - 1]);
        var[q] = s;
    }
    return DR_OK;
}

/* ---------------------------------------------------------------- */
/* matrix exponential: scaling and squaring, Pade 13 (Higham 2005)   */
/* ---------------------------------------------------------------- */

static void matmul(const double *a, const double *b, double *c, size_t n)
{
    for (size_t i = 0; i < n; i++)
        for (size_t j = 0; j < n; j++) {
            double s = 0.0;
            for (size_t k = 0; k < n; k++)
                s += a[i * n + k] * b[k * n + j];
            c[i * n + j] = s;
        }
}

/* Solve A X = B in place (B becomes X), n x n, partial pivoting; A destroyed. */
static int solve_inplace(double *a, double *b, size_t n)
{
    for (size_t k = 0; k < n; k++) {
        size_t p = k;
        for (size_t i = k + 1; i < n; i++)
            if (fabs(a[i * n + k]) > fabs(a[p * n + k]))
                p = i;
        if (a[p * n + k] == 0.0)
            return DR_ERR_SINGULAR;
        if (p != k)
            for (size_t j = 0; j < n; j++) {
                double t = a[k * n + j]; a[k * n + j] = a[p * n + j]; a[p * n + j] = t;
                t = b[k * n + j]; b[k * n + j] = b[p * n + j]; b[p * n + j] = t;
            }
        for (size_t i = k + 1; i < n; i++) {
            const double l = a[i * n + k] / a[k * n + k];
            if (l == 0.0)
                continue;
            for (size_t j = k; j < n; j++)
                a[i * n + j] -= l * a[k * n + j];
            for (size_t j = 0; j < n; j++)
                b[i * n + j] -= l * b[k * n + j];
        }
    }
    for (size_t kk = n; kk-- > 0;)
        for (size_t j = 0; j < n; j++) {
            double s = b[kk * n + j];
            for (size_t i = kk + 1; i < n; i++)
                s -= a[kk * n + i] * b[i * n + j];
            b[kk * n + j] = s / a[kk * n + kk];
        }
    return DR_OK;
}

int dr_expm(const double *m, size_t n, double *e)
{
    enum { NM = DR_EXPM_NMAX * DR_EXPM_NMAX };
    static const double b[14] = {64764752532480000.0, 32382376266240000.0, 7771770303897600.0,
                                 1187353796428800.0, 129060195264000.0, 10559470521600.0,
                                 670442572800.0, 33522128640.0, 1323241920.0, 40840800.0,
                                 960960.0, 16380.0, 182.0, 1.0};
    const double theta13 = 5.371920351148152;
    if (n < 1 || n > DR_EXPM_NMAX)
        return DR_ERR_SIZE;
    if (!dr_all_finite(m, n * n))
        return DR_ERR_NONFINITE;
    double a[NM], a2[NM], a4[NM], a6[NM], u[NM], v[NM], t[NM], p[NM], qm[NM];
    const size_t nn = n * n;
    /* 1-norm */
    double norm = 0.0;
    for (size_t j = 0; j < n; j++) {
        double s = 0.0;
        for (size_t i = 0; i < n; i++)
            s += fabs(m[i * n + j]);
        if (s > norm)
            norm = s;
    }
    int sq = 0;
    if (norm > theta13)
        sq = (int)ceil(log2(norm / theta13));
    const double scale = ldexp(1.0, -sq);
    for (size_t i = 0; i < nn; i++)
        a[i] = m[i] * scale;
    matmul(a, a, a2, n);
    matmul(a2, a2, a4, n);
    matmul(a4, a2, a6, n);
    /* U = A [A6 (b13 A6 + b11 A4 + b9 A2) + b7 A6 + b5 A4 + b3 A2 + b1 I] */
    for (size_t i = 0; i < nn; i++)
        t[i] = b[13] * a6[i] + b[11] * a4[i] + b[9] * a2[i];
    matmul(a6, t, p, n);
    for (size_t i = 0; i < nn; i++)
        p[i] += b[7] * a6[i] + b[5] * a4[i] + b[3] * a2[i];
    for (size_t i = 0; i < n; i++)
        p[i * n + i] += b[1];
    matmul(a, p, u, n);
    /* V = A6 (b12 A6 + b10 A4 + b8 A2) + b6 A6 + b4 A4 + b2 A2 + b0 I */
    for (size_t i = 0; i < nn; i++)
        t[i] = b[12] * a6[i] + b[10] * a4[i] + b[8] * a2[i];
    matmul(a6, t, v, n);
    for (size_t i = 0; i < nn; i++)
        v[i] += b[6] * a6[i] + b[4] * a4[i] + b[2] * a2[i];
    for (size_t i = 0; i < n; i++)
        v[i * n + i] += b[0];
    for (size_t i = 0; i < nn; i++) {
        qm[i] = v[i] - u[i];
        p[i] = v[i] + u[i];
    }
    int st = solve_inplace(qm, p, n);
    if (st)
        return st;
    for (int s = 0; s < sq; s++) {
        matmul(p, p, t, n);
        memcpy(p, t, nn * sizeof(double));
    }
    memcpy(e, p, nn * sizeof(double));
    return DR_OK;
}

/* ---------------------------------------------------------------- */
/* state space and exact discretisation                             */
/* ---------------------------------------------------------------- */

int dr_qc_state_space(const dr_quarter_car *car, double a[16], double b[8])
{
    int st = dr_qc_check(car);
    if (st)
        return st;
    const double ms = car->ms, mt = car->mt, ks = car->ks, cs = car->cs, kt = car->kt, ct = car->ct;
    const double av[16] = {
        0.0, 0.0, 1.0, 0.0,
        0.0, 0.0, 0.0, 1.0,
        -ks / ms, ks / ms, -cs / ms, cs / ms,
        ks / mt, -(ks + kt) / mt, cs / mt, -(cs + ct) / mt};
    const double bv[8] = {0.0, 0.0, 0.0, 0.0, 0.0, 0.0, kt / mt, ct / mt};
    memcpy(a, av, sizeof av);
    memcpy(b, bv, sizeof bv);
    return DR_OK;
}

int dr_qc_discretize(const dr_quarter_car *car, double dt, double phi[16],
                     double gam0[8], double gam1[8], double g1[8], double g2[8])
{
    double a[16], b[8], m[64] = {0}, e[64];
    int st = dr_qc_state_space(car, a, b);
    if (st)
        return st;
    if (!(dt > 0.0) || !isfinite(dt))
        return DR_ERR_ARG;
    /* augmented [[A dt, B dt, 0], [0, 0, I], [0, 0, 0]], 8 x 8 */
    for (int i = 0; i < 4; i++) {
        for (int j = 0; j < 4; j++)
            m[i * 8 + j] = a[i * 4 + j] * dt;
        for (int j = 0; j < 2; j++)
            m[i * 8 + 4 + j] = b[i * 2 + j] * dt;
    }
    m[4 * 8 + 6] = 1.0;
    m[5 * 8 + 7] = 1.0;
    st = dr_expm(m, 8, e);
    if (st)
        return st;
    for (int i = 0; i < 4; i++) {
        for (int j = 0; j < 4; j++)
            if (phi)
                phi[i * 4 + j] = e[i * 8 + j];
        for (int j = 0; j < 2; j++) {
            const double G1 = e[i * 8 + 4 + j], G2 = e[i * 8 + 6 + j];
            if (g1) g1[i * 2 + j] = G1;
            if (g2) g2[i * 2 + j] = G2;
            if (gam0) gam0[i * 2 + j] = G1 - G2;
            if (gam1) gam1[i * 2 + j] = G2;
        }
    }
    return DR_OK;
}

/* ---------------------------------------------------------------- */
/* time stepping                                                    */
/* ---------------------------------------------------------------- */

int dr_qc_simulate(const dr_quarter_car *car, const double *z, const double *zdot,
                   size_t n, double dt, const double *x0, double g, double *out,
                   unsigned char *lift, size_t *n_lift)
{
    double phi[16], g1[8], g2[8];
    if (n_lift)
        *n_lift = 0;
    int st = dr_qc_check(car);
    if (st)
        return st;
    if (n < 1)
        return DR_ERR_SIZE;
    if (!(dt > 0.0) || !isfinite(dt) || !(g >= 0.0) || !isfinite(g))
        return DR_ERR_ARG;
    if (!dr_all_finite(z, n) || (zdot && !dr_all_finite(zdot, n)) || (x0 && !dr_all_finite(x0, 4)))
        return DR_ERR_NONFINITE;
    st = dr_qc_discretize(car, dt, phi, NULL, NULL, g1, g2);
    if (st)
        return st;
    const double ms = car->ms, mt = car->mt, ks = car->ks, cs = car->cs, kt = car->kt, ct = car->ct;
    /* per step: x += phi x + pz z[k] + pd (z[k+1] - z[k]) */
    double pz[4], pd[4];
    for (int i = 0; i < 4; i++) {
        pz[i] = g1[i * 2];
        pd[i] = g2[i * 2] + g1[i * 2 + 1] / dt;
    }
    double *ozs = out + DR_SIM_ZS * n, *ozt = out + DR_SIM_ZT * n, *ovs = out + DR_SIM_VS * n,
           *ovt = out + DR_SIM_VT * n, *oas = out + DR_SIM_AS * n, *oat = out + DR_SIM_AT * n,
           *of = out + DR_SIM_FDYN * n;
    double x1, x2, x3, x4;
    if (x0) {
        x1 = x0[0]; x2 = x0[1]; x3 = x0[2]; x4 = x0[3];
    } else {
        x1 = x2 = z[0]; x3 = x4 = 0.0;
    }
    const double wstat = (ms + mt) * g;
    const double inv_dt = 1.0 / dt;
    size_t nl = 0;
    for (size_t k = 0;; k++) {
        /* outputs at sample k from the state and the equations of motion */
        double zd;
        if (zdot)
            zd = zdot[k];
        else if (n == 1)
            zd = 0.0;
        else if (k == 0)
            zd = (z[1] - z[0]) * inv_dt;
        else if (k == n - 1)
            zd = (z[k] - z[k - 1]) * inv_dt;
        else
            zd = 0.5 * (z[k + 1] - z[k - 1]) * inv_dt;
        const double fs = ks * (x1 - x2) + cs * (x3 - x4); /* suspension force on the body, down */
        const double fd = kt * (z[k] - x2) + ct * (zd - x4);
        ozs[k] = x1; ozt[k] = x2; ovs[k] = x3; ovt[k] = x4;
        oas[k] = -fs / ms;
        oat[k] = (fd + fs) / mt;
        of[k] = fd;
        const int off = wstat + fd < 0.0;
        nl += (size_t)off;
        if (lift)
            lift[k] = (unsigned char)off;
        if (k + 1 == n)
            break;
        const double zk = z[k], dz = z[k + 1] - z[k];
        const double y1 = phi[0] * x1 + phi[1] * x2 + phi[2] * x3 + phi[3] * x4 + pz[0] * zk + pd[0] * dz;
        const double y2 = phi[4] * x1 + phi[5] * x2 + phi[6] * x3 + phi[7] * x4 + pz[1] * zk + pd[1] * dz;
        const double y3 = phi[8] * x1 + phi[9] * x2 + phi[10] * x3 + phi[11] * x4 + pz[2] * zk + pd[2] * dz;
        const double y4 = phi[12] * x1 + phi[13] * x2 + phi[14] * x3 + phi[15] * x4 + pz[3] * zk + pd[3] * dz;
        x1 = y1; x2 = y2; x3 = y3; x4 = y4;
    }
    if (n_lift)
        *n_lift = nl;
    return nl ? DR_WARN_LIFTOFF : DR_OK;
}

/* ---------------------------------------------------------------- */
/* natural frequencies                                              */
/* ---------------------------------------------------------------- */

/* Roots of the monic quartic s^4 + c[0] s^3 + c[1] s^2 + c[2] s + c[3]
 * (Durand-Kerner, then Newton polishing). */
static void quartic_roots(const double c[4], double complex r[4])
{
    const double scale = pow(fabs(c[3]) > 0.0 ? fabs(c[3]) : 1.0, 0.25);
    for (int i = 0; i < 4; i++)
        r[i] = scale * cpow(CMPLX(0.4, 0.9), i);
    for (int it = 0; it < 500; it++) {
        double change = 0.0;
        for (int i = 0; i < 4; i++) {
            double complex p = (((r[i] + c[0]) * r[i] + c[1]) * r[i] + c[2]) * r[i] + c[3];
            double complex d = 1.0;
            for (int j = 0; j < 4; j++)
                if (j != i)
                    d *= r[i] - r[j];
            if (d == 0.0)
                d = 1e-300;
            const double complex step = p / d;
            r[i] -= step;
            const double rel = cabs(step) / (cabs(r[i]) + 1e-300);
            if (rel > change)
                change = rel;
        }
        if (change < 1e-15)
            break;
    }
    for (int i = 0; i < 4; i++)
        for (int it = 0; it < 3; it++) {
            double complex p = (((r[i] + c[0]) * r[i] + c[1]) * r[i] + c[2]) * r[i] + c[3];
            double complex dp = ((4.0 * r[i] + 3.0 * c[0]) * r[i] + 2.0 * c[1]) * r[i] + c[2];
            if (dp != 0.0)
                r[i] -= p / dp;
        }
}

int dr_qc_modes(const dr_quarter_car *car, double f_undamped[2], double f_damped[2],
                double zeta[2])
{
    int st = dr_qc_check(car);
    if (st)
        return st;
    const double ms = car->ms, mt = car->mt, ks = car->ks, cs = car->cs, kt = car->kt, ct = car->ct;
    /* undamped: ms mt X^2 - (ms (ks + kt) + mt ks) X + ks kt = 0, X = w^2 (stable roots) */
    const double a = ms * mt, b = ms * (ks + kt) + mt * ks, c0 = ks * kt;
    const double q = 0.5 * (b + sqrt(b * b - 4.0 * a * c0)); /* b^2 - 4ac > 0 always */
    const double x_hi = q / a, x_lo = c0 / q;
    f_undamped[0] = sqrt(x_lo) / (2.0 * DR_PI);
    f_undamped[1] = sqrt(x_hi) / (2.0 * DR_PI);
    /* damped: det(s^2 M + s C + K) = 0 */
    const double cf[4] = {(ms * (cs + ct) + mt * cs) / a, (ms * (ks + kt) + mt * ks + cs * ct) / a,
                          (cs * kt + ks * ct) / a, ks * kt / a};
    double complex r[4];
    quartic_roots(cf, r);
    /* sort by modulus: the two smallest form the body mode, the two largest the wheel hop */
    for (int i = 0; i < 4; i++)
        for (int j = i + 1; j < 4; j++)
            if (cabs(r[j]) < cabs(r[i])) {
                double complex t = r[i]; r[i] = r[j]; r[j] = t;
            }
    for (int m = 0; m < 2; m++) {
        const double complex l1 = r[2 * m], l2 = r[2 * m + 1];
        /* a conjugate pair or two real roots: w_n^2 = l1 l2, 2 zeta w_n = -(l1 + l2) */
        const double wn = sqrt(fabs(creal(l1 * l2)));
        zeta[m] = -creal(l1 + l2) / (2.0 * wn);
        f_damped[m] = 0.5 * fabs(cimag(l1) - cimag(l2)) / (2.0 * DR_PI);
    }
    return DR_OK;
}
