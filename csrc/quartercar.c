/* quartercar.c -- the quarter car: FRFs, tyre-force FRF, response PSDs,
 * state space, exact (first-order-hold) discretisation, time stepping.
 * Conventions: physics.md sections 1 and 3; e^{+i w t} harmonics. */
#include <float.h>
#include <stddef.h>
#include <math.h>
#include <pthread.h>
#include <string.h>

#include "dynrough.h"
#include "internal.h"

/* the vector helpers are always inlined: their ABI does not matter */
#pragma GCC diagnostic ignored "-Wpsabi"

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
    /* finite input, non-finite output: |omega| or the parameters beyond double range */
    if (!dr_all_finite(hs, 2 * n) || !dr_all_finite(ht, 2 * n))
        return DR_ERR_RANGE;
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
    if (!dr_all_finite(t, 2 * n))
        return DR_ERR_RANGE;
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
    for (int q = 0; q < DR_QC_NRESP; q++)
        if (!dr_all_finite(out[q], n))
            return DR_ERR_RANGE;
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
    /* a step so long that A dt overflows (finite inputs): a range error, not "NaN input" */
    if (!dr_all_finite(m, 64))
        return DR_ERR_RANGE;
    st = dr_expm(m, 8, e);
    if (st)
        return st;
    if (!dr_all_finite(e, 64))
        return DR_ERR_RANGE;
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
/* The recurrence x[k+1] = phi x[k] + a z[k] + b z[k+1] (first-order hold on a road
 * linear between samples: a = g1[:,0] - pd, b = pd, pd = g2[:,0] + g1[:,1]/dt) is run on
 * the state relative to the road, u[k] = x[k] - e z[k], e = [1, 1, 0, 0]: since a road
 * at a constant height is a fixed point (phi e + a + b = e),
 *     u[k+1] = phi u[k] + c d[k],   c = b - e,   d[k] = z[k+1] - z[k],
 * which holds the rigid-body invariance exactly and keeps the state small whatever the
 * elevation of the road.  One step at a time it is latency-bound; it is run as a
 * two-level blocked scan:
 *   spine  U[j+64] = phi^64 U[j] + sum_{l<64} phi^(63-l) c d[j+l]   (one link per span)
 *   chain  Y[q+1]  = phi^8 Y[q] + sum_{l<8} phi^(7-l) c d[j+8q+l]   (inside a span)
 *   states u[j+8q+m] = phi^m Y[q] + sum_{l<m} phi^(m-1-l) c d[j+8q+l], m = 0..7,
 * the last line vectorised over m.  Spans start at multiples of 64 from the record's
 * first sample, so the arithmetic depends only on absolute positions: any cut into
 * chunks, and two threads (the second reaches its part through the spine alone, the
 * same code; see qs_job), give bit-identical results.
 * z' at a sample (for F_dyn and zt'') is the mean of the two adjacent slopes; before the
 * first sample the road is the history of the initial state (level for DR_X0_REST, the
 * first slope continued for DR_X0_RAMP and DR_X0_GIVEN); the last sample of the record
 * has only the slope before it.  A stream holds back the samples whose outputs need
 * the next sample (the central slope) or a complete span. */
#define QS_G 8
#define QS_S 64
#define QS_B 8192
#define QS_MAGIC 0x51435332u /* "QCS2" */

/* GCC/clang vector extensions: one source, compiled for the baseline ISA (SSE2 pairs)
 * and for AVX2+FMA; lanes m = 0..3 are samples of a half group, lanes c the components
 * of the state. */
typedef double v4d __attribute__((vector_size(32)));
typedef long long v4l __attribute__((vector_size(32)));

typedef struct {
    _Alignas(64) v4d E[4][4][2];  /* E[c][i][h], lane m - 4h: (phi^m)[c][i] */
    v4d T[4][QS_G - 1][2];        /* T[c][l][h], lane m - 4h: (phi^(m-1-l) c)_c, 0 for l >= m */
    v4d p8c[4], r8[QS_G];         /* chain: columns of phi^8, phi^(7-l) c (lane c) */
    v4d p64c[4], r64[QS_S];
    double phi[16], c[4];
    double ms, mt, ks, cs, kt, ct, dt, hdt, idt, ims, imt;
} qc_model;

static void mat4_mul(const double *x, const double *y, double *r)
{
    for (int i = 0; i < 4; i++)
        for (int j = 0; j < 4; j++) {
            double s = 0.0;
            for (int k = 0; k < 4; k++)
                s += x[i * 4 + k] * y[k * 4 + j];
            r[i * 4 + j] = s;
        }
}

static void mat4_vec(const double *m, const double *v, double *r)
{
    for (int i = 0; i < 4; i++)
        r[i] = m[i * 4] * v[0] + m[i * 4 + 1] * v[1] + m[i * 4 + 2] * v[2] + m[i * 4 + 3] * v[3];
}

static int qc_model_build(const dr_quarter_car *car, double dt, qc_model *M)
{
    double g1[8], g2[8];
    int st = dr_qc_discretize(car, dt, M->phi, NULL, NULL, g1, g2);
    if (st)
        return st;
    /* c = b - e, b = g2[:,0] + g1[:,1] / dt */
    for (int i = 0; i < 4; i++)
        M->c[i] = g2[i * 2] + g1[i * 2 + 1] / dt - (i < 2 ? 1.0 : 0.0);
    static const double eye[16] = {1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1};
    double pw[QS_S + 1][16], vc[QS_S + 1][4];
    memcpy(pw[0], eye, sizeof eye);
    for (int p = 1; p <= QS_S; p++)
        mat4_mul(pw[p - 1], M->phi, pw[p]);
    for (int p = 0; p <= QS_S; p++)
        mat4_vec(pw[p], M->c, vc[p]);
    double chk = 0.0;
    for (int c = 0; c < 4; c++) {
        for (int i = 0; i < 4; i++) {
            M->p8c[i][c] = pw[QS_G][c * 4 + i];
            M->p64c[i][c] = pw[QS_S][c * 4 + i];
        }
        for (int l = 0; l < QS_G; l++)
            M->r8[l][c] = vc[QS_G - 1 - l][c];
        for (int l = 0; l < QS_S; l++) {
            M->r64[l][c] = vc[QS_S - 1 - l][c];
            chk += 0.0 * M->r64[l][c];
        }
        for (int m = 0; m < QS_G; m++) {
            for (int i = 0; i < 4; i++)
                M->E[c][i][m / 4][m % 4] = pw[m][c * 4 + i];
            for (int l = 0; l < QS_G - 1; l++)
                M->T[c][l][m / 4][m % 4] = l < m ? vc[m - 1 - l][c] : 0.0;
        }
    }
    for (int i = 0; i < 16; i++)
        chk += 0.0 * pw[QS_S][i];
    M->ms = car->ms; M->mt = car->mt; M->ks = car->ks; M->cs = car->cs; M->kt = car->kt;
    M->ct = car->ct;
    M->dt = dt;
    M->idt = 1.0 / dt;
    M->hdt = 0.5 / dt;
    M->ims = 1.0 / car->ms;
    M->imt = 1.0 / car->mt;
    return chk == 0.0 ? DR_OK : DR_ERR_RANGE;
}

/* The model of the last (car, dt) this thread used: building it (an 8x8 exponential
 * and the tables) costs more than a short simulation. */
static __thread qc_model qc_cache;
static __thread double qc_cache_key[7];
static __thread int qc_cache_valid;

static const qc_model *qc_model_get(const dr_quarter_car *car, double dt, int *status)
{
    const double key[7] = {car->ms, car->mt, car->ks, car->cs, car->kt, car->ct, dt};
    if (qc_cache_valid && memcmp(key, qc_cache_key, sizeof key) == 0) {
        *status = DR_OK;
        return &qc_cache;
    }
    qc_cache_valid = 0;
    *status = qc_model_build(car, dt, &qc_cache);
    if (*status)
        return NULL;
    memcpy(qc_cache_key, key, sizeof key);
    qc_cache_valid = 1;
    return &qc_cache;
}

/* Output sinks of one pass: o[q][k] is where the k-th sample of the pass goes (NULL: not
 * wanted). */
typedef struct {
    double *o[DR_SIM_NOUT];
    unsigned char *lift;
    size_t nlift;
    double chk;   /* 0, or NaN once an output overflowed */
    double wstat; /* (ms + mt) g */
} qs_sink;

/* Output pointers of a pass, as locals (no reloads after each store). */
typedef struct {
    double *zs, *zt, *vs, *vt, *as, *at, *fd;
    unsigned char *lift;
} qs_ptrs;

#define QS_INLINE static inline __attribute__((always_inline))

QS_INLINE v4d ld4(const double *p)
{
    v4d v;
    memcpy(&v, p, sizeof v);
    return v;
}

QS_INLINE void st4(double *p, v4d v) { memcpy(p, &v, sizeof v); }

QS_INLINE v4d bc4(double x) { return (v4d){x, x, x, x}; }

QS_INLINE v4d lane4(v4d v, int c) { return bc4(v[c]); }

/* U <- P U + sum_{l<L} r[l] d[l]: the spine (P = phi^64) or the chain (phi^8), the
 * state in lanes c. */
QS_INLINE v4d qs_link(const v4d *Pc, const v4d *r, int L, v4d U, const double *d)
{
    /* the input sum in 8 partial sums (L a multiple of 8): the spine alone, a worker's
     * pre-pass, is then not held up by one long chain of additions */
    v4d u[8];
    for (int i = 0; i < 8; i++)
        u[i] = r[i] * bc4(d[i]);
    for (int l = 8; l < L; l += 8)
        for (int i = 0; i < 8; i++)
            u[i] += r[l + i] * bc4(d[l + i]);
    const v4d us = ((u[0] + u[1]) + (u[2] + u[3])) + ((u[4] + u[5]) + (u[6] + u[7]));
    return (Pc[0] * lane4(U, 0) + Pc[1] * lane4(U, 1)) +
           (Pc[2] * lane4(U, 2) + Pc[3] * lane4(U, 3)) + us;
}

/* The spine is out of line, one function per build, called by the output pass and by
 * the workers' pre-pass alike, so that both produce the same bits. */
__attribute__((noinline)) static void qs_spine_base(const qc_model *M, v4d *U, const double *d)
{
    *U = qs_link(M->p64c, M->r64, QS_S, *U, d);
}

#if (defined(__GNUC__) || defined(__clang__)) && defined(__x86_64__)
#define QS_HAVE_AVX2 1
__attribute__((noinline, target("avx2,fma"))) static void qs_spine_avx2(const qc_model *M,
                                                                      v4d *U,
                                                                      const double *d)
{
    *U = qs_link(M->p64c, M->r64, QS_S, *U, d);
}
#endif

/* Outputs of the 8 samples j..j+7 from the relative state Y at j: za[-1..8] the samples,
 * d[0..6] their increments (broadcast), k the sink index of sample j. */
QS_INLINE void qs_group(const qc_model *M, v4d Y, const double *za, const double *d,
                        const qs_ptrs *P, size_t k, v4d *chk, size_t *nlift, double wstat)
{
    const v4d y0 = lane4(Y, 0), y1 = lane4(Y, 1), y2 = lane4(Y, 2), y3 = lane4(Y, 3);
    v4d db[QS_G - 1];
    for (int l = 0; l < QS_G - 1; l++)
        db[l] = bc4(d[l]);
    for (int h = 0; h < 2; h++) {
        v4d s[4];
        for (int c = 0; c < 4; c++) {
            v4d u = M->E[c][0][h] * y0 + M->E[c][1][h] * y1;
            v4d w = M->E[c][2][h] * y2 + M->E[c][3][h] * y3;
            u += M->T[c][0][h] * db[0];
            w += M->T[c][1][h] * db[1];
            u += M->T[c][2][h] * db[2];
            if (h) {
                w += M->T[c][3][h] * db[3] + M->T[c][4][h] * db[4];
                u += M->T[c][5][h] * db[5] + M->T[c][6][h] * db[6];
            }
            s[c] = u + w;
        }
        const double *zh = za + 4 * h;
        const size_t kh = k + 4 * (size_t)h;
        const v4d zc = ld4(zh), zd = (ld4(zh + 1) - ld4(zh - 1)) * M->hdt;
        const v4d fs = M->ks * (s[0] - s[1]) + M->cs * (s[2] - s[3]);
        const v4d fd = M->ct * (zd - s[3]) - M->kt * s[1];
        const v4d as = -fs * M->ims, at = (fd + fs) * M->imt;
        *chk += 0.0 * (as + at);
        if (P->zs)
            st4(P->zs + kh, s[0] + zc);
        if (P->zt)
            st4(P->zt + kh, s[1] + zc);
        if (P->vs)
            st4(P->vs + kh, s[2]);
        if (P->vt)
            st4(P->vt + kh, s[3]);
        if (P->as)
            st4(P->as + kh, as);
        if (P->at)
            st4(P->at + kh, at);
        if (P->fd)
            st4(P->fd + kh, fd);
        const v4l off = (fd + wstat) < 0.0; /* -1 where the wheel lifts off */
        const long long nl = -(off[0] + off[1] + off[2] + off[3]);
        if (nl) {
            *nlift += (size_t)nl;
            if (P->lift)
                for (int m = 0; m < 4; m++)
                    P->lift[kh + m] = (unsigned char)(off[m] != 0);
        } else if (P->lift) {
            memset(P->lift + kh, 0, 4);
        }
    }
}

QS_INLINE qs_ptrs qs_ptrs_of(const qs_sink *S, size_t k0)
{
    qs_ptrs P;
    double *const *o = S->o;
    P.zs = o[DR_SIM_ZS] ? o[DR_SIM_ZS] + k0 : NULL;
    P.zt = o[DR_SIM_ZT] ? o[DR_SIM_ZT] + k0 : NULL;
    P.vs = o[DR_SIM_VS] ? o[DR_SIM_VS] + k0 : NULL;
    P.vt = o[DR_SIM_VT] ? o[DR_SIM_VT] + k0 : NULL;
    P.as = o[DR_SIM_AS] ? o[DR_SIM_AS] + k0 : NULL;
    P.at = o[DR_SIM_AT] ? o[DR_SIM_AT] + k0 : NULL;
    P.fd = o[DR_SIM_FDYN] ? o[DR_SIM_FDYN] + k0 : NULL;
    P.lift = S->lift ? S->lift + k0 : NULL;
    return P;
}

/* nspan full spans from the relative state U at the sample zp[0]; zp[0..64 nspan]
 * readable, *prev the sample before zp[0].  Outputs from sink index k0; S = NULL: the
 * spine only (the workers' pre-pass). */
QS_INLINE int qs_spans_body(const qc_model *M, double *U, double *prev, const double *zp,
                            size_t nspan, qs_sink *S, size_t k0, const int AVX2)
{
    _Alignas(32) double d[QS_S];
    double head[QS_G + 2];
    v4d chk = {0, 0, 0, 0};
    size_t nlift = 0;
    int status = DR_OK;
    const qs_ptrs P = S ? qs_ptrs_of(S, k0) : (qs_ptrs){0};
    const double wstat = S ? S->wstat : 0.0;
    v4d Uv = {U[0], U[1], U[2], U[3]};
    for (size_t sp = 0; sp < nspan; sp++) {
        const double *zs = zp + sp * QS_S;
        for (int l = 0; l < QS_S; l += 4)
            st4(d + l, ld4(zs + l + 1) - ld4(zs + l));
        if (S) {
            v4d Y = Uv;
            for (int q = 0; q < QS_S / QS_G; q++) {
                const double *za = zs + q * QS_G;
                if (sp == 0 && q == 0) { /* the sample before zp[0] is *prev */
                    head[0] = *prev;
                    memcpy(head + 1, zs, (QS_G + 1) * sizeof(double));
                    za = head + 1;
                }
                qs_group(M, Y, za, d + q * QS_G, &P, sp * QS_S + (size_t)q * QS_G, &chk, &nlift,
                         wstat);
                if (q + 1 < QS_S / QS_G)
                    Y = qs_link(M->p8c, M->r8, QS_G, Y, d + q * QS_G);
            }
        }
#ifdef QS_HAVE_AVX2
        if (AVX2)
            qs_spine_avx2(M, &Uv, d);
        else
#endif
            qs_spine_base(M, &Uv, d);
        if ((sp & 1023) == 1023 && DR_INTERRUPTED()) {
            status = DR_ERR_INTERRUPTED;
            break;
        }
    }
    if (S) {
        S->chk += (chk[0] + chk[1]) + (chk[2] + chk[3]);
        S->nlift += nlift;
    }
    U[0] = Uv[0];
    U[1] = Uv[1];
    U[2] = Uv[2];
    U[3] = Uv[3];
    if (nspan && status == DR_OK)
        *prev = zp[nspan * QS_S - 1];
    return status;
}

static int qs_spans_base(const qc_model *M, double *U, double *prev, const double *zp,
                         size_t nspan, qs_sink *S, size_t k0)
{
    return qs_spans_body(M, U, prev, zp, nspan, S, k0, 0);
}

#ifdef QS_HAVE_AVX2
__attribute__((target("avx2,fma"))) static int qs_spans_avx2(const qc_model *M, double *U,
                                                             double *prev, const double *zp,
                                                             size_t nspan, qs_sink *S,
                                                             size_t k0)
{
    return qs_spans_body(M, U, prev, zp, nspan, S, k0, 1);
}
#endif

static int qs_spans(const qc_model *M, double *U, double *prev, const double *zp, size_t nspan,
                    qs_sink *S, size_t k0)
{
#ifdef QS_HAVE_AVX2
    if (dr_simd_level() >= DR_SIMD_AVX2)
        return qs_spans_avx2(M, U, prev, zp, nspan, S, k0);
#endif
    return qs_spans_base(M, U, prev, zp, nspan, S, k0);
}

/* ---------------------------------------------------------------- */
/* streams                                                          */
/* ---------------------------------------------------------------- */

static int qs_state_ok(const dr_qc_state *st)
{
    if (!st || st->magic != QS_MAGIC || st->npend > DR_QC_PEND ||
        (st->x0mode != DR_X0_REST && st->x0mode != DR_X0_RAMP && st->x0mode != DR_X0_GIVEN) ||
        (st->outputs & ~(unsigned)DR_SIM_ALL) || !(st->dt > 0.0) || !isfinite(st->dt) ||
        !(st->g >= 0.0) || !isfinite(st->g) || st->nin < st->next ||
        st->nin - st->next != st->npend || (st->started && st->next % QS_S != 0 && !st->finished))
        return 0;
    const dr_quarter_car car = {st->car[0], st->car[1], st->car[2], st->car[3], st->car[4],
                                st->car[5]};
    return dr_qc_check(&car) == DR_OK;
}

static dr_quarter_car qs_car(const dr_qc_state *st)
{
    const dr_quarter_car car = {st->car[0], st->car[1], st->car[2], st->car[3], st->car[4],
                                st->car[5]};
    return car;
}

int dr_qc_stream_init(dr_qc_state *st, const dr_quarter_car *car, double dt, double g,
                      int x0mode, const double x0[4], unsigned outputs)
{
    if (!st)
        return DR_ERR_ARG;
    memset(st, 0, sizeof *st);
    int s = dr_qc_check(car);
    if (s)
        return s;
    if (!(dt > 0.0) || !isfinite(dt) || !(g >= 0.0) || !isfinite(g) ||
        (outputs & ~(unsigned)DR_SIM_ALL))
        return DR_ERR_ARG;
    if (x0mode != DR_X0_REST && x0mode != DR_X0_RAMP && x0mode != DR_X0_GIVEN)
        return DR_ERR_ARG;
    if (x0mode == DR_X0_GIVEN) {
        if (!x0)
            return DR_ERR_ARG;
        if (!dr_all_finite(x0, 4))
            return DR_ERR_NONFINITE;
        memcpy(st->x0, x0, sizeof st->x0);
    }
    const qc_model *M = qc_model_get(car, dt, &s);
    if (!M)
        return s;
    st->car[0] = car->ms; st->car[1] = car->mt; st->car[2] = car->ks; st->car[3] = car->cs;
    st->car[4] = car->kt; st->car[5] = car->ct;
    st->dt = dt;
    st->g = g;
    st->x0mode = x0mode;
    st->outputs = outputs;
    st->magic = QS_MAGIC;
    return DR_OK;
}

size_t dr_qc_stream_max_out(const dr_qc_state *st, size_t n)
{
    return (st ? st->npend : 0) + n;
}

/* Start the run on the first samples z0 (and z1 if n >= 2). */
static void qs_start(dr_qc_state *st, double z0, double z1, int two)
{
    const double rate = two ? (z1 - z0) / st->dt : 0.0;
    switch (st->x0mode) {
    case DR_X0_REST:
        st->x[0] = st->x[1] = st->x[2] = st->x[3] = 0.0;
        st->prev = z0;
        break;
    case DR_X0_RAMP:
        st->x[0] = st->x[1] = 0.0;
        st->x[2] = st->x[3] = rate;
        st->prev = two ? z0 - (z1 - z0) : z0;
        break;
    default:
        st->x[0] = st->x0[0] - z0;
        st->x[1] = st->x0[1] - z0;
        st->x[2] = st->x0[2];
        st->x[3] = st->x0[3];
        st->prev = two ? z0 - (z1 - z0) : z0;
        break;
    }
    st->started = 1;
}

/* Two threads from the two ends.  The spans are cut into up to QS_TASKS tasks.  The
 * calling thread runs tasks from the front, each from where the last one ended.  The
 * helper first runs the spine alone over the tasks (a tenth of the cost of the full
 * pass), keeping the state at each task's start, then runs tasks from the back.  Each
 * task is claimed by whoever gets to it first (an atomic exchange), so when the helper
 * is slow to start or to run (a busy machine) the front simply goes on: never slower
 * than one thread, by more than a task.  The states at the task starts are the same
 * bits both ways (the same spine code over the same spans). */
#define QS_TASKS 16

typedef struct {
    const qc_model *M;
    const double *z;             /* samples of the threaded part */
    size_t ts[QS_TASKS + 1];     /* task t runs spans [ts[t], ts[t+1]) */
    int nt;
    double U[QS_TASKS + 1][4], prev[QS_TASKS + 1]; /* state at each task's start */
    double Uend[4], prevend;     /* ... and at the end */
    double *o[DR_SIM_NOUT];
    unsigned char *lift;
    size_t k0;                   /* sink index of z[0] */
    double wstat;
    size_t nlift[QS_TASKS];
    double chk[QS_TASKS];
    int status[QS_TASKS];
    int claimed[QS_TASKS];
} qs_par;

static int qs_claim(qs_par *P, int t)
{
    return __atomic_exchange_n(&P->claimed[t], 1, __ATOMIC_ACQ_REL) == 0;
}

/* Task t's spans with their outputs from the state (U, prev) at its start. */
static void qs_task(qs_par *P, int t, double *U, double *prev)
{
    const size_t a = P->ts[t], b = P->ts[t + 1];
    qs_sink S = {.lift = P->lift ? P->lift + P->k0 + a * QS_S : NULL, .wstat = P->wstat};
    for (int q = 0; q < DR_SIM_NOUT; q++)
        S.o[q] = P->o[q] ? P->o[q] + P->k0 + a * QS_S : NULL;
    P->status[t] = qs_spans(P->M, U, prev, P->z + a * QS_S, b - a, &S, 0);
    P->nlift[t] = S.nlift;
    P->chk[t] = S.chk;
    if (t == P->nt - 1) {
        memcpy(P->Uend, U, sizeof P->Uend);
        P->prevend = *prev;
    }
}

static void qs_job(void *vctx, int j)
{
    qs_par *P = (qs_par *)vctx;
    double U[4], prev;
    memcpy(U, P->U[0], sizeof U);
    prev = P->prev[0];
    if (j == 0) { /* the front */
        for (int t = 0; t < P->nt && qs_claim(P, t); t++) {
            qs_task(P, t, U, &prev);
            if (P->status[t])
                break;
        }
        return;
    }
    /* the back: the spine alone to every task's start, then tasks from the last.  A
     * helper that starts when the front is already a quarter through stays out of the
     * way: on a machine with no idle core it would only compete for the front's */
    if (__atomic_load_n(&P->claimed[P->nt / 4], __ATOMIC_ACQUIRE))
        return;
    for (int t = 0; t + 1 < P->nt; t++) {
        if (__atomic_load_n(&P->claimed[P->nt - 2], __ATOMIC_ACQUIRE))
            return; /* the front is (nearly) at the end */
        if (qs_spans(P->M, U, &prev, P->z + P->ts[t] * QS_S, P->ts[t + 1] - P->ts[t], NULL, 0))
            return;
        memcpy(P->U[t + 1], U, sizeof U);
        P->prev[t + 1] = prev;
    }
    for (int t = P->nt - 1; t > 0 && qs_claim(P, t); t--) {
        memcpy(U, P->U[t], sizeof U);
        prev = P->prev[t];
        qs_task(P, t, U, &prev);
        if (P->status[t])
            break;
    }
}

/* Below this many samples a second thread costs more than it saves (measured: thread
 * start and join ~50 us, the output pass ~4 ns/sample). */
#define QS_PAR_MIN 131072

/* Run nspan spans on z (z[0] at the absolute index st->next), on two threads when long. */
static int qs_run(dr_qc_state *st, const qc_model *M, const double *z, size_t nspan,
                  int nthreads, double *const out[DR_SIM_NOUT], unsigned char *lift, size_t k0,
                  size_t *nlift, double *chk)
{
    qs_sink S = {.lift = lift ? lift + k0 : NULL, .wstat = (st->car[0] + st->car[1]) * st->g};
    for (int q = 0; q < DR_SIM_NOUT; q++)
        S.o[q] = out[q] ? out[q] + k0 : NULL;
    if (nthreads <= 1 || nspan * QS_S < QS_PAR_MIN) {
        int s = qs_spans(M, st->x, &st->prev, z, nspan, &S, 0);
        *nlift += S.nlift;
        *chk += S.chk;
        st->next += nspan * QS_S;
        return s;
    }
    qs_par *P = dr_malloc(sizeof *P);
    if (!P)
        return DR_ERR_NOMEM;
    memset(P, 0, sizeof *P);
    P->M = M;
    P->z = z;
    memcpy(P->U[0], st->x, sizeof st->x);
    P->prev[0] = st->prev;
    for (int q = 0; q < DR_SIM_NOUT; q++)
        P->o[q] = out[q];
    P->lift = lift;
    P->k0 = k0;
    P->wstat = S.wstat;
    P->nt = nspan >= QS_TASKS ? QS_TASKS : (int)nspan;
    for (int t = 0; t <= P->nt; t++)
        P->ts[t] = nspan * (size_t)t / (size_t)P->nt;
    int status = dr_run_jobs(qs_job, P, 2);
    for (int t = 0; t < P->nt && status == DR_OK; t++)
        if (!P->claimed[t])
            status = DR_ERR_THREAD; /* cannot happen: the front takes what is left */
        else if (P->status[t])
            status = P->status[t];
    if (status == DR_OK) {
        for (int t = 0; t < P->nt; t++) {
            *nlift += P->nlift[t];
            *chk += P->chk[t];
        }
        memcpy(st->x, P->Uend, sizeof st->x);
        st->prev = P->prevend;
        st->next += nspan * QS_S;
    }
    dr_free(P);
    return status;
}

/* The record's last samples: groups of 8, single steps, and the last sample with the
 * slope before it alone.  pend[0..p) from st->next; outputs from sink index k0. */
static void qs_tail(dr_qc_state *st, const qc_model *M, const double *pend, size_t p,
                    double *const out[DR_SIM_NOUT], unsigned char *lift, size_t k0,
                    size_t *nlift, double *chk)
{
    qs_sink S = {.lift = lift, .wstat = (st->car[0] + st->car[1]) * st->g};
    for (int q = 0; q < DR_SIM_NOUT; q++)
        S.o[q] = out[q];
    size_t i = 0;
    v4d U = {st->x[0], st->x[1], st->x[2], st->x[3]};
    while (p - i >= QS_G + 1) {
        double za[QS_G + 2], d[QS_G];
        za[0] = st->prev;
        memcpy(za + 1, pend + i, (QS_G + 1) * sizeof(double));
        for (int l = 0; l < QS_G; l++)
            d[l] = za[l + 2] - za[l + 1];
        v4d c4 = {0, 0, 0, 0};
        const qs_ptrs P = qs_ptrs_of(&S, k0 + i);
        qs_group(M, U, za + 1, d, &P, 0, &c4, &S.nlift, S.wstat);
        S.chk += (c4[0] + c4[1]) + (c4[2] + c4[3]);
        U = qs_link(M->p8c, M->r8, QS_G, U, d);
        st->prev = pend[i + QS_G - 1];
        st->next += QS_G;
        i += QS_G;
    }
    for (; i < p; i++) {
        const double zk = pend[i], zm = st->prev;
        const int last = i + 1 == p;
        const double zn = last ? zk : pend[i + 1];
        const double zd = last ? (zk - zm) * M->idt : (zn - zm) * M->hdt;
        const double fs = M->ks * (U[0] - U[1]) + M->cs * (U[2] - U[3]);
        const double fd = M->ct * (zd - U[3]) - M->kt * U[1];
        const double vals[DR_SIM_NOUT] = {U[0] + zk, U[1] + zk, U[2], U[3], -fs * M->ims,
                                          (fd + fs) * M->imt, fd};
        for (int q = 0; q < DR_SIM_NOUT; q++)
            if (S.o[q])
                S.o[q][k0 + i] = vals[q];
        S.chk += 0.0 * (vals[4] + vals[5]);
        const int off = S.wstat + fd < 0.0;
        S.nlift += (size_t)off;
        if (S.lift)
            S.lift[k0 + i] = (unsigned char)off;
        if (last)
            break;
        const double dz = zn - zk;
        v4d y;
        for (int c = 0; c < 4; c++)
            y[c] = (M->phi[c * 4] * U[0] + M->phi[c * 4 + 1] * U[1]) +
                   (M->phi[c * 4 + 2] * U[2] + M->phi[c * 4 + 3] * U[3]) + M->c[c] * dz;
        U = y;
        st->prev = zk;
        st->next++;
    }
    memcpy(st->x, &U, sizeof st->x);
    st->next += p ? 1 : 0; /* the last sample */
    *nlift += S.nlift;
    *chk += S.chk;
}

static int qs_check_out(const dr_qc_state *st, double *const out[DR_SIM_NOUT])
{
    for (int q = 0; q < DR_SIM_NOUT; q++)
        if ((st->outputs >> q & 1u) && !out[q])
            return 0;
    return 1;
}

int dr_qc_stream_update(dr_qc_state *st, const double *z, size_t n, int nthreads,
                        double *const out[DR_SIM_NOUT], unsigned char *lift, size_t *nout,
                        size_t *nlift)
{
    *nout = 0;
    if (nlift)
        *nlift = 0;
    if (!qs_state_ok(st) || st->finished || !out || !qs_check_out(st, out) || (n && !z))
        return DR_ERR_ARG;
    double *o[DR_SIM_NOUT];
    for (int q = 0; q < DR_SIM_NOUT; q++)
        o[q] = (st->outputs >> q & 1u) ? out[q] : NULL;
    const dr_quarter_car car = qs_car(st);
    int s;
    const qc_model *M = qc_model_get(&car, st->dt, &s);
    if (!M)
        return s;
    size_t used = 0; /* samples of z consumed into the virtual sequence so far */
    if (!st->started) {
        /* pend holds the first sample (if any); start once two are known */
        while (st->npend < 2 && used < n)
            st->pend[st->npend++] = z[used++];
        st->nin += used;
        if (st->npend < 2)
            return DR_OK;
        qs_start(st, st->pend[0], st->pend[1], 1);
    }
    size_t nl = 0, k = 0;
    double chk = 0.0;
    /* the seam: spans starting among the held-back samples, on a contiguous copy */
    const size_t rest = n - used;
    if (st->npend + rest >= QS_S + 1) {
        double scratch[DR_QC_PEND + 2 * QS_S + 2];
        const size_t take = rest < 2 * QS_S + 1 ? rest : 2 * QS_S + 1;
        memcpy(scratch, st->pend, st->npend * sizeof(double));
        memcpy(scratch + st->npend, z + used, take * sizeof(double));
        const size_t have = st->npend + take;
        size_t sp = 0;
        while (sp * QS_S < st->npend && (sp + 1) * QS_S + 1 <= have)
            sp++;
        if (sp) {
            qs_sink S = {.lift = lift, .wstat = (car.ms + car.mt) * st->g};
            for (int q = 0; q < DR_SIM_NOUT; q++)
                S.o[q] = o[q];
            s = qs_spans(M, st->x, &st->prev, scratch, sp, &S, 0);
            nl += S.nlift;
            chk += S.chk;
            st->next += sp * QS_S;
            k = sp * QS_S;
            if (s)
                return s;
        }
        /* shift what was not consumed */
        const size_t consumed = sp * QS_S;
        if (consumed >= st->npend) {
            const size_t from_z = consumed - st->npend;
            used += from_z;
            st->nin += from_z;
            st->npend = 0;
        } else {
            memmove(st->pend, st->pend + consumed, (st->npend - consumed) * sizeof(double));
            st->npend -= consumed;
        }
    }
    /* the bulk, directly on z */
    if (st->npend == 0 && n - used >= QS_S + 1) {
        const size_t nspan = (n - used - 1) / QS_S;
        s = qs_run(st, M, z + used, nspan, nthreads, o, lift, k, &nl, &chk);
        if (s)
            return s;
        used += nspan * QS_S;
        st->nin += nspan * QS_S;
        k += nspan * QS_S;
    }
    /* hold back the rest */
    const size_t left = n - used;
    if (st->npend + left > DR_QC_PEND)
        return DR_ERR_SIZE; /* cannot happen: fewer than 65 remain */
    memcpy(st->pend + st->npend, z + used, left * sizeof(double));
    st->npend += left;
    st->nin += left;
    st->n_lift += nl;
    *nout = k;
    if (nlift)
        *nlift = nl;
    /* a NaN or Inf among the samples reaches the outputs (every sample enters F_dyn of
     * its own and its neighbours' samples) and the state: one check, fused with the
     * pass, instead of a scan of the input first */
    if (chk != 0.0 || !dr_all_finite(st->x, 4) || !dr_all_finite(st->pend, st->npend)) {
        st->magic = 0; /* the state is unusable after an error */
        return dr_all_finite(z, n) ? DR_ERR_RANGE : DR_ERR_NONFINITE;
    }
    return nl ? DR_WARN_LIFTOFF : DR_OK;
}

int dr_qc_stream_finish(dr_qc_state *st, double *const out[DR_SIM_NOUT], unsigned char *lift,
                        size_t *nout, size_t *nlift)
{
    *nout = 0;
    if (nlift)
        *nlift = 0;
    if (!qs_state_ok(st) || st->finished || !out || !qs_check_out(st, out))
        return DR_ERR_ARG;
    if (!st->started) {
        if (st->npend == 0)
            return DR_ERR_SIZE;
        qs_start(st, st->pend[0], 0.0, 0);
    }
    const dr_quarter_car car = qs_car(st);
    int s;
    const qc_model *M = qc_model_get(&car, st->dt, &s);
    if (!M)
        return s;
    double *o[DR_SIM_NOUT];
    for (int q = 0; q < DR_SIM_NOUT; q++)
        o[q] = (st->outputs >> q & 1u) ? out[q] : NULL;
    size_t nl = 0;
    double chk = 0.0;
    const size_t p = st->npend;
    qs_tail(st, M, st->pend, p, o, lift, 0, &nl, &chk);
    st->npend = 0;
    st->finished = 1;
    st->n_lift += nl;
    *nout = p;
    if (nlift)
        *nlift = nl;
    if (chk != 0.0) {
        st->magic = 0;
        return dr_all_finite(st->pend, p) ? DR_ERR_RANGE : DR_ERR_NONFINITE;
    }
    return nl ? DR_WARN_LIFTOFF : DR_OK;
}

int dr_qc_simulate_ex(const dr_quarter_car *car, const double *z, size_t n, double dt,
                      double g, int x0mode, const double x0[4], int nthreads,
                      double *const out[DR_SIM_NOUT], unsigned char *lift, size_t *n_lift)
{
    dr_qc_state st;
    unsigned mask = 0;
    if (n_lift)
        *n_lift = 0;
    if (!out)
        return DR_ERR_ARG;
    for (int q = 0; q < DR_SIM_NOUT; q++)
        mask |= out[q] ? 1u << q : 0u;
    int s = dr_qc_stream_init(&st, car, dt, g, x0mode, x0, mask);
    if (s)
        return s;
    if (n < 1)
        return DR_ERR_SIZE;
    size_t k = 0, nl1 = 0, k2 = 0, nl2 = 0;
    s = dr_qc_stream_update(&st, z, n, nthreads, out, lift, &k, &nl1);
    if (s < 0)
        return s;
    double *o2[DR_SIM_NOUT];
    for (int q = 0; q < DR_SIM_NOUT; q++)
        o2[q] = out[q] ? out[q] + k : NULL;
    const int s2 = dr_qc_stream_finish(&st, o2, lift ? lift + k : NULL, &k2, &nl2);
    if (s2 < 0)
        return s2;
    if (n_lift)
        *n_lift = nl1 + nl2;
    return (nl1 + nl2) ? DR_WARN_LIFTOFF : DR_OK;
}

/* The plain one-step loop, for explicitly given rates zdot. */
static int qc_simulate_zdot(const dr_quarter_car *car, const double *z, const double *zdot,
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

int dr_qc_simulate(const dr_quarter_car *car, const double *z, const double *zdot,
                   size_t n, double dt, const double *x0, double g, double *out,
                   unsigned char *lift, size_t *n_lift)
{
    if (n_lift)
        *n_lift = 0;
    if (!out || !z)
        return DR_ERR_ARG;
    if (zdot)
        return qc_simulate_zdot(car, z, zdot, n, dt, x0, g, out, lift, n_lift);
    double *o[DR_SIM_NOUT];
    for (int q = 0; q < DR_SIM_NOUT; q++)
        o[q] = out + (size_t)q * n;
    return dr_qc_simulate_ex(car, z, n, dt, g, x0 ? DR_X0_GIVEN : DR_X0_REST, x0, 1, o, lift,
                             n_lift);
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
    if (!dr_all_finite(f_undamped, 2) || !dr_all_finite(f_damped, 2) || !dr_all_finite(zeta, 2))
        return DR_ERR_RANGE;
    return DR_OK;
}
