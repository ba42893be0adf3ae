/* span.c -- simply supported Euler-Bernoulli span on a Kelvin foundation under
 * a moving load of any sampled history (physics.md section 4): modal
 * superposition w = sum q_n(t) sin(k_n x), each mode stepped exactly.
 *
 * Mode n, k_n = n pi / L, omega_n^2 = (EI k_n^4 + K)/m, a = C/(2m), g = 2/(mL):
 *   q'' + 2 a q' + omega_n^2 q = g F(t) sin(k_n (x0 + v t))   while the load is on the span.
 * State x = [q, q'/omega_n] (scaled so the system matrix A = [[0, w], [-w, -2a]]
 * is nearly normal), x' = A x + b f(t), b = [0, g/w].  Over a step of length d
 * with F linear between its end values F0, F1, and the phasor z = e^{i theta}
 * of the load position at the step start, kap = k_n v:
 *   x(d) = e^{A d} x(0) + Im[ z (G0 F0 + G1 F1) ],
 *   G1 = d e^{i kap d} phi2(B) b,  G0 = d e^{i kap d} (phi1(B) - phi2(B)) b,  B = (A - i kap) d,
 * exact for piecewise-linear F, for every damping (under-, critically and
 * over-damped alike: no eigen decomposition).  The phi functions come from one
 * exponential of the augmented 4x4 matrix [[B, b, 0], [0, 0, 1], [0, 0, 0]]
 * (Al-Mohy & Higham 2011), by Taylor series with scaling and squaring. */
#include <limits.h>
#include <math.h>
#include <pthread.h>
#include <string.h>

#include "dynrough.h"
#include "internal.h"

typedef double complex cplx;

/* ---- 4x4 complex matrix exponential ---- */
static void mul4(const cplx *A, const cplx *B, cplx *C)
{
    for (int i = 0; i < 4; i++)
        for (int j = 0; j < 4; j++) {
            cplx s = 0.0;
            for (int k = 0; k < 4; k++)
                s += A[4 * i + k] * B[4 * k + j];
            C[4 * i + j] = s;
        }
}

static void expm4(const cplx *M, cplx *E)
{
    double nrm = 0.0;
    for (int j = 0; j < 4; j++) {
        double s = 0.0;
        for (int i = 0; i < 4; i++)
            s += cabs(M[4 * i + j]);
        if (s > nrm)
            nrm = s;
    }
    int sq = 0;
    while (nrm > 0.125 && sq < 1000) {
        nrm *= 0.5;
        sq++;
    }
    const double sc = ldexp(1.0, -sq);
    cplx X[16], P[16], T[16];
    for (int i = 0; i < 16; i++) {
        X[i] = M[i] * sc;
        P[i] = (i % 5 == 0) ? 1.0 : 0.0;
    }
    /* Horner: P = I + X/k P, k = 16..1; truncation (1/8)^17/17! ~ 1e-30 */
    for (int k = 16; k >= 1; k--) {
        mul4(X, P, T);
        for (int i = 0; i < 16; i++)
            P[i] = T[i] / (double)k + ((i % 5 == 0) ? 1.0 : 0.0);
    }
    for (int s = 0; s < sq; s++) {
        mul4(P, P, T);
        memcpy(P, T, sizeof T);
    }
    memcpy(E, P, sizeof P);
}

typedef struct {
    double phi[4];               /* e^{A d}, row major */
    double g0r[2], g0i[2], g1r[2], g1i[2];
} coef_t;

/* Step coefficients of one mode (w rad/s, a = C/2m 1/s, kap = k_n v rad/s,
 * g = 2/(mL) 1/kg) for a duration d s. */
static void mode_coef(double w, double a, double kap, double g, double d, coef_t *c)
{
    cplx M[16] = {0}, E[16];
    M[0] = -I * kap * d;
    M[1] = w * d;
    M[4] = -w * d;
    M[5] = (-2.0 * a - I * kap) * d;
    M[6] = g / w; /* b = [0, g/w]: column 2 of the top block */
    M[11] = 1.0;
    expm4(M, E);
    const cplx ph = cexp(I * kap * d);
    c->phi[0] = creal(ph * E[0]);
    c->phi[1] = creal(ph * E[1]);
    c->phi[2] = creal(ph * E[4]);
    c->phi[3] = creal(ph * E[5]);
    for (int r = 0; r < 2; r++) {
        const cplx p1 = E[4 * r + 2], p2 = E[4 * r + 3];
        const cplx G1 = d * ph * p2, G0 = d * ph * (p1 - p2);
        c->g0r[r] = creal(G0);
        c->g0i[r] = cimag(G0);
        c->g1r[r] = creal(G1);
        c->g1i[r] = cimag(G1);
    }
}

static int bad_span(double EI, double m, double K, double C, double L)
{
    return !(EI > 0.0) || !(m > 0.0) || !(K >= 0.0) || !(C >= 0.0) || !(L > 0.0) ||
           !isfinite(EI) || !isfinite(m) || !isfinite(K) || !isfinite(C) || !isfinite(L);
}

int dr_span_modes(double EI, double m, double K, double C, double L, size_t N, double *k,
                  double *omega, double *zeta, double *gain)
{
    if (bad_span(EI, m, K, C, L))
        return DR_ERR_ARG;
    for (size_t n = 0; n < N; n++) {
        const double kn = (double)(n + 1) * DR_PI / L;
        const double wn = sqrt((EI * kn * kn * kn * kn + K) / m);
        if (!isfinite(kn) || !isfinite(wn) || !(wn > 0.0))   /* L near 0, EI k^4 overflowed */
            return DR_ERR_RANGE;
        if (k)
            k[n] = kn;
        if (omega)
            omega[n] = wn;
        if (zeta)
            zeta[n] = C / (2.0 * m * wn);
    }
    if (!isfinite(2.0 / (m * L)))
        return DR_ERR_RANGE;
    if (gain)
        *gain = 2.0 / (m * L);
    return DR_OK;
}

int dr_span_modes_for_tol(double EI, double K, double L, double tol, size_t nmax, size_t *N)
{
    if (!(EI > 0.0) || !(K >= 0.0) || !(L > 0.0) || !(tol > 0.0) || !isfinite(tol) || nmax < 1)
        return DR_ERR_ARG;
    double cref = L * L * L / (48.0 * EI);
    if (K > 0.0) {
        const double cinf = pow(K / (4.0 * EI), 0.25) / (2.0 * K);
        if (cinf < cref)
            cref = cinf;
    }
    /* tail of the static modal series under the load: sum_{n>N} 2/(mL) / omega_n^2
     * <= 2 L^3 / (pi^4 EI) sum_{n>N} n^-4 <= 2 L^3 / (3 pi^4 EI N^3) */
    const double x = cbrt(2.0 * L * L * L / (3.0 * pow(DR_PI, 4) * EI * tol * cref));
    double n = ceil(x);
    if (n < 1.0)
        n = 1.0;
    if (n > (double)nmax) {
        *N = nmax;
        return DR_WARN_TRUNCATED;
    }
    *N = (size_t)n;
    return DR_OK;
}

int dr_span_step_coeffs(double EI, double m, double K, double C, double L, double v, size_t N,
                        double d, double *Phi, double complex *G0, double complex *G1)
{
    if (bad_span(EI, m, K, C, L) || !isfinite(v) || !(d > 0.0) || !isfinite(d))
        return DR_ERR_ARG;
    const double a = C / (2.0 * m), g = 2.0 / (m * L);
    for (size_t n = 0; n < N; n++) {
        const double kn = (double)(n + 1) * DR_PI / L;
        const double wn = sqrt((EI * kn * kn * kn * kn + K) / m);
        coef_t c;
        mode_coef(wn, a, kn * v, g, d, &c);
        memcpy(Phi + 4 * n, c.phi, sizeof c.phi);
        for (int r = 0; r < 2; r++) {
            G0[2 * n + r] = c.g0r[r] + I * c.g0i[r];
            G1[2 * n + r] = c.g1r[r] + I * c.g1i[r];
        }
    }
    return DR_OK;
}

/* ---- the solver ---- */
#define BLK 8 /* modes stepped together (a power of two >= 4) */
#define RESYNC 256

typedef struct {
    /* problem */
    double m, L, v, x0, dt, a, g, EI, K;
    const double *F;
    size_t nt, N;
    const double *x;
    size_t nx;
    /* time layout (see dr_span_response) */
    size_t ja, jb;   /* full steps j in [ja, jb) */
    int entry;       /* entry partial step at ja - 1 */
    int exitp;       /* exit partial step at jb */
    size_t jfree;    /* first free step (load gone) */
    double t_on, t_off;
    /* threads */
    size_t tid, nth;
    double *w;  /* nt, partial sum of this thread (or NULL) */
    double *W;  /* nx*nt partial (or NULL) */
    double *qb; /* BLK*nt scratch (field only) */
    int avx2;   /* the CPU runs the AVX2+FMA loop */
    int status;
} job_t;

static double Finterp(const double *F, size_t nt, double dt, double t)
{
    double u = t / dt;
    size_t j = (size_t)floor(u);
    if (j >= nt - 1)
        return F[nt - 1];
    double s = u - (double)j;
    return F[j] + s * (F[j + 1] - F[j]);
}

/* Partial step over [ta, tb] inside [tj, tj + dt], forcing on [ta, tb] only. */
static void partial_step(const job_t *J, double wn, double kn, double tj, double ta, double tb,
                         double *x)
{
    coef_t c;
    double y0, y1;
    if (ta > tj) {
        mode_coef(wn, J->a, kn * J->v, J->g, ta - tj, &c);
        y0 = c.phi[0] * x[0] + c.phi[1] * x[1];
        y1 = c.phi[2] * x[0] + c.phi[3] * x[1];
        x[0] = y0;
        x[1] = y1;
    }
    if (tb > ta) {
        mode_coef(wn, J->a, kn * J->v, J->g, tb - ta, &c);
        const double th = kn * (J->x0 + J->v * ta);
        const double zr = cos(th), zi = sin(th);
        const double Fa = Finterp(J->F, J->nt, J->dt, ta), Fb = Finterp(J->F, J->nt, J->dt, tb);
        y0 = c.phi[0] * x[0] + c.phi[1] * x[1] + Fa * (zr * c.g0i[0] + zi * c.g0r[0]) +
             Fb * (zr * c.g1i[0] + zi * c.g1r[0]);
        y1 = c.phi[2] * x[0] + c.phi[3] * x[1] + Fa * (zr * c.g0i[1] + zi * c.g0r[1]) +
             Fb * (zr * c.g1i[1] + zi * c.g1r[1]);
        x[0] = y0;
        x[1] = y1;
    }
    const double te = tj + J->dt;
    if (te > tb) {
        mode_coef(wn, J->a, kn * J->v, J->g, te - tb, &c);
        y0 = c.phi[0] * x[0] + c.phi[1] * x[1];
        y1 = c.phi[2] * x[0] + c.phi[3] * x[1];
        x[0] = y0;
        x[1] = y1;
    }
}

/* The hot loop: BLK modes, full steps [ja, jb), all coefficients in SoA form.
 * On x86-64 with GCC or clang an AVX2+FMA build of it is compiled beside the baseline
 * one and chosen at run time from the CPU's features (the results agree to rounding:
 * FMA contracts a*b+c). */
#if (defined(__GNUC__) || defined(__clang__)) && defined(__x86_64__)
#define DR_HAVE_AVX2_PATH 1
#endif
static inline __attribute__((always_inline)) void run_full_body(const job_t *J, const double *kn, double (*S)[BLK],
                               double *x0out, double *x1out, double *restrict acc_w,
                               double *restrict qb)
{
    /* 32-byte aligned local arrays: whole-vector loads and stores */
    _Alignas(32) double p00[BLK], p01[BLK], p10[BLK], p11[BLK];
    _Alignas(32) double a0r[BLK], a0i[BLK], a1r[BLK], a1i[BLK];
    _Alignas(32) double b0r[BLK], b0i[BLK], b1r[BLK], b1i[BLK];
    _Alignas(32) double er[BLK], ei[BLK], zr[BLK], zi[BLK];
    _Alignas(32) double x0[BLK], x1[BLK]; /* local copies: no aliasing with the outputs */
    for (int b = 0; b < BLK; b++) {
        x0[b] = x0out[b];
        x1[b] = x1out[b];
        p00[b] = S[0][b]; p01[b] = S[1][b]; p10[b] = S[2][b]; p11[b] = S[3][b];
        a0r[b] = S[4][b]; a0i[b] = S[5][b]; a1r[b] = S[6][b]; a1i[b] = S[7][b];
        b0r[b] = S[8][b]; b0i[b] = S[9][b]; b1r[b] = S[10][b]; b1i[b] = S[11][b];
        er[b] = cos(kn[b] * J->v * J->dt);
        ei[b] = sin(kn[b] * J->v * J->dt);
    }
    const double *restrict F = J->F;
    const size_t nt = J->nt;
    for (size_t j0 = J->ja; j0 < J->jb; j0 += RESYNC) {
        const size_t j1 = j0 + RESYNC < J->jb ? j0 + RESYNC : J->jb;
        if (((j0 - J->ja) / RESYNC) % 256 == 255 && DR_INTERRUPTED())
            break; /* 8 modes x 65536 steps, ~1 ms: the worker reports it */
        for (int b = 0; b < BLK; b++) { /* exact phasor at the chunk start */
            const double th = kn[b] * (J->x0 + J->v * (double)j0 * J->dt);
            zr[b] = cos(th);
            zi[b] = sin(th);
        }
        for (size_t j = j0; j < j1; j++) {
            const double F0 = F[j], F1 = F[j + 1];
            _Alignas(32) double prod[BLK];
            for (int b = 0; b < BLK; b++) {
                const double u0 = F0 * (zr[b] * a0i[b] + zi[b] * a0r[b]) +
                                  F1 * (zr[b] * b0i[b] + zi[b] * b0r[b]);
                const double u1 = F0 * (zr[b] * a1i[b] + zi[b] * a1r[b]) +
                                  F1 * (zr[b] * b1i[b] + zi[b] * b1r[b]);
                /* u + p x1 + p x0: two fused multiply-adds, one on the x0 chain */
                const double y0 = u0 + p01[b] * x1[b] + p00[b] * x0[b];
                const double y1 = u1 + p10[b] * x0[b] + p11[b] * x1[b];
                x0[b] = y0;
                x1[b] = y1;
                const double nr = zr[b] * er[b] - zi[b] * ei[b];
                const double ni = zr[b] * ei[b] + zi[b] * er[b];
                zr[b] = nr;
                zi[b] = ni;
                prod[b] = y0 * ni;
            }
            /* pairwise (vector) sum over the block */
            if (acc_w) {
                for (int h = BLK / 2; h >= 4; h /= 2)
                    for (int b = 0; b < h; b++)
                        prod[b] += prod[b + h];
                acc_w[j + 1] += (prod[0] + prod[1]) + (prod[2] + prod[3]);
            }
            if (qb)
                for (int b = 0; b < BLK; b++)
                    qb[(size_t)b * nt + j + 1] = x0[b];
        }
    }
    for (int b = 0; b < BLK; b++) {
        x0out[b] = x0[b];
        x1out[b] = x1[b];
    }
}

static void run_full_base(const job_t *J, const double *kn, double (*S)[BLK], double *x0,
                          double *x1, double *acc_w, double *qb)
{
    run_full_body(J, kn, S, x0, x1, acc_w, qb);
}

#ifdef DR_HAVE_AVX2_PATH
__attribute__((target("avx2,fma"))) static void run_full_avx2(const job_t *J, const double *kn,
                                                              double (*S)[BLK], double *x0,
                                                              double *x1, double *acc_w,
                                                              double *qb)
{
    run_full_body(J, kn, S, x0, x1, acc_w, qb);
}
#endif

static void run_full(const job_t *J, const double *kn, double (*S)[BLK], double *x0, double *x1,
                     double *acc_w, double *qb)
{
#ifdef DR_HAVE_AVX2_PATH
    if (J->avx2) {
        run_full_avx2(J, kn, S, x0, x1, acc_w, qb);
        return;
    }
#endif
    run_full_base(J, kn, S, x0, x1, acc_w, qb);
}

static void *worker(void *arg)
{
    job_t *J = arg;
    const size_t nblk = (J->N + BLK - 1) / BLK;
    const double h = J->dt;
    for (size_t blk = J->tid; blk < nblk; blk += J->nth) {
        if (DR_INTERRUPTED()) {
            J->status = DR_ERR_INTERRUPTED;
            break;
        }
        double kn[BLK], wn[BLK], x0[BLK] = {0}, x1[BLK] = {0};
        double S[12][BLK];
        int nb = 0;
        for (int b = 0; b < BLK; b++) {
            const size_t n = blk * BLK + (size_t)b;
            coef_t c;
            if (n < J->N) {
                kn[b] = (double)(n + 1) * DR_PI / J->L;
                wn[b] = sqrt((J->EI * kn[b] * kn[b] * kn[b] * kn[b] + J->K) / J->m);
                mode_coef(wn[b], J->a, kn[b] * J->v, J->g, h, &c);
                nb = b + 1;
            } else { /* padding mode: contributes exactly zero */
                kn[b] = 0.0;
                wn[b] = 1.0;
                memset(&c, 0, sizeof c);
            }
            for (int r = 0; r < 4; r++)
                S[r][b] = c.phi[r];
            S[4][b] = c.g0r[0]; S[5][b] = c.g0i[0]; S[6][b] = c.g0r[1]; S[7][b] = c.g0i[1];
            S[8][b] = c.g1r[0]; S[9][b] = c.g1i[0]; S[10][b] = c.g1r[1]; S[11][b] = c.g1i[1];
        }
        if (J->qb)
            memset(J->qb, 0, (size_t)BLK * J->nt * sizeof(double));
        /* entry partial step */
        if (J->entry) {
            const size_t je = J->ja - 1;
            const double tj = (double)je * h;
            for (int b = 0; b < nb; b++) {
                double x[2] = {0.0, 0.0};
                partial_step(J, wn[b], kn[b], tj, J->t_on, tj + h, x);
                x0[b] = x[0];
                x1[b] = x[1];
                if (J->w)
                    J->w[J->ja] += x[0] * sin(kn[b] * (J->x0 + J->v * (double)J->ja * h));
                if (J->qb)
                    J->qb[(size_t)b * J->nt + J->ja] = x[0];
            }
        }
        if (J->jb > J->ja)
            run_full(J, kn, S, x0, x1, J->w, J->qb);
        if (J->qb) { /* exit partial step and free vibration, for the field only */
            size_t j = J->jb;
            if (J->exitp) {
                const double tj = (double)j * h;
                for (int b = 0; b < nb; b++) {
                    double x[2] = {x0[b], x1[b]};
                    partial_step(J, wn[b], kn[b], tj, tj, J->t_off, x);
                    x0[b] = x[0];
                    x1[b] = x[1];
                    J->qb[(size_t)b * J->nt + j + 1] = x[0];
                }
                j++;
            }
            for (; j + 1 < J->nt; j++)
                for (int b = 0; b < nb; b++) {
                    const double y0 = S[0][b] * x0[b] + S[1][b] * x1[b];
                    const double y1 = S[2][b] * x0[b] + S[3][b] * x1[b];
                    x0[b] = y0;
                    x1[b] = y1;
                    J->qb[(size_t)b * J->nt + j + 1] = y0;
                }
            for (size_t i = 0; i < J->nx; i++) {
                double *Wi = J->W + i * J->nt;
                for (int b = 0; b < nb; b++) {
                    const double s = sin(kn[b] * J->x[i]);
                    const double *q = J->qb + (size_t)b * J->nt;
                    for (size_t t = 0; t < J->nt; t++)
                        Wi[t] += s * q[t];
                }
            }
        }
    }
    return NULL;
}

/* snap u to the nearest integer if it is within rounding of it */
static double snap(double u)
{
    const double r = nearbyint(u);
    return fabs(u - r) <= 1e-9 * (fabs(u) > 1.0 ? fabs(u) : 1.0) ? r : u;
}

int dr_span_response(double EI, double m, double K, double C, double L, double v, double x0,
                     const double *F, size_t nt, double dt, size_t N, int nthreads,
                     const double *x, size_t nx, double *w, double *W)
{
    if (bad_span(EI, m, K, C, L) || !(v > 0.0) || !isfinite(v) || !isfinite(x0) || x0 >= L ||
        !(dt > 0.0) || !isfinite(dt) || N < 1 || (W && !x))
        return DR_ERR_ARG;
    if (v * dt > L)
        return DR_ERR_ARG; /* the span is shorter than one sample of travel */
    if (nt < 2 || (W && nx < 1))
        return DR_ERR_SIZE;
    if (!dr_all_finite(F, nt) || (x && !dr_all_finite(x, nx)))
        return DR_ERR_NONFINITE;
    if (!w && !W)
        return DR_OK;
    if (nthreads < 1)
        nthreads = 1;
    if (nthreads > 64)
        nthreads = 64;
    const size_t nblk = (N + BLK - 1) / BLK;
    if ((size_t)nthreads > nblk)
        nthreads = (int)nblk;

    job_t base;
    memset(&base, 0, sizeof base);
    base.m = m; base.L = L; base.v = v; base.x0 = x0; base.dt = dt;
    base.a = C / (2.0 * m); base.g = 2.0 / (m * L); base.EI = EI; base.K = K;
    base.F = F; base.nt = nt; base.N = N; base.x = x; base.nx = W ? nx : 0;
    base.t_on = x0 < 0.0 ? -x0 / v : 0.0;
    base.t_off = (L - x0) / v;
    const double u_on = snap(base.t_on / dt), u_off = snap(base.t_off / dt);
    const double last = (double)(nt - 1);
    size_t ja = (size_t)fmin(ceil(u_on), last);
    size_t jb = (size_t)fmin(floor(u_off), last);
    if (jb < ja)
        jb = ja;
    base.entry = (u_on != floor(u_on)) && ceil(u_on) <= last;
    if (u_on > last) { /* the load never reaches the span within the record */
        ja = jb = nt - 1;
        base.entry = 0;
    }
    base.ja = ja;
    base.jb = jb;
    base.exitp = (u_off != floor(u_off)) && floor(u_off) + 1.0 <= last;
    base.jfree = jb;
#ifdef DR_HAVE_AVX2_PATH
    __builtin_cpu_init();
    base.avx2 = __builtin_cpu_supports("avx2") && __builtin_cpu_supports("fma");
#endif

    int status = DR_OK;
    job_t jobs[64];
    pthread_t th[64];
    int started[64] = {0};
    for (int t = 0; t < nthreads; t++) {
        jobs[t] = base;
        jobs[t].tid = (size_t)t;
        jobs[t].nth = (size_t)nthreads;
        if (w)
            jobs[t].w = t == 0 ? w : dr_malloc(nt * sizeof(double));
        if (W) {
            jobs[t].W = t == 0 ? W : dr_malloc(nx * nt * sizeof(double));
            jobs[t].qb = dr_malloc((size_t)BLK * nt * sizeof(double));
        }
        if ((w && !jobs[t].w) || (W && (!jobs[t].W || !jobs[t].qb))) {
            status = DR_ERR_NOMEM;
            nthreads = t + 1;
            goto done;
        }
        if (jobs[t].w)
            memset(jobs[t].w, 0, nt * sizeof(double));
        if (jobs[t].W)
            memset(jobs[t].W, 0, nx * nt * sizeof(double));
    }
    for (int t = 1; t < nthreads; t++) {
        if (pthread_create(&th[t], NULL, worker, &jobs[t]) != 0) {
            status = DR_ERR_THREAD;
            break;
        }
        started[t] = 1;
    }
    if (status == DR_OK)
        worker(&jobs[0]);
    for (int t = 1; t < nthreads; t++)
        if (started[t])
            pthread_join(th[t], NULL);
    if (status == DR_OK && DR_INTERRUPTED())
        status = DR_ERR_INTERRUPTED;
    if (status == DR_OK)
        for (int t = 1; t < nthreads; t++) {
            if (w)
                for (size_t j = 0; j < nt; j++)
                    w[j] += jobs[t].w[j];
            if (W)
                for (size_t j = 0; j < nx * nt; j++)
                    W[j] += jobs[t].W[j];
        }
done:
    for (int t = 0; t < nthreads; t++) {
        if (t > 0) {
            dr_free(jobs[t].w);
            dr_free(jobs[t].W);
        }
        dr_free(jobs[t].qb);
    }
    if (status == DR_OK && K > 0.0 && v >= pow(4.0 * K * EI / (m * m), 0.25))
        status = DR_WARN_CRITICAL;
    return status;
}
