/* test_span.c -- simply supported span: exact modal stepping, static limit,
 * Fryba's exit value, step composition, threads. */
#include <complex.h>
#include <math.h>
#include <stdlib.h>

#include "check.h"
#include "dynrough.h"

static const double EI = 3.90625e7, M = 600.0, PI = 3.14159265358979323846;

/* One step of length d equals 8 steps of d/8 for a load constant in time
 * (F linear with equal ends is F linear on every sub-step too): exactness of
 * the recurrence, also for overdamped and near-critically damped modes. */
static void test_composition(void)
{
    const double L = 20.0, v = 25.0, d = 4e-3;
    const double Ks[3] = {5e7, 5e7, 0.0};
    for (int c = 0; c < 3; c++) {
        /* C: lightly damped; overdamped mode 1 (zeta 3); mode 1 exactly critical (K=0) */
        double w1 = sqrt((EI * pow(PI / L, 4) + Ks[c]) / M);
        double C = c == 0 ? 2 * 0.05 * sqrt(Ks[c] * M) : c == 1 ? 2 * 3.0 * M * w1 : 2 * M * w1;
        const size_t N = 6;
        double Phi[24], Phis[24];
        double complex G0[12], G1[12], G0s[12], G1s[12];
        CHECK_STATUS(dr_span_step_coeffs(EI, M, Ks[c], C, L, v, N, d, Phi, G0, G1), DR_OK);
        CHECK_STATUS(dr_span_step_coeffs(EI, M, Ks[c], C, L, v, N, d / 8, Phis, G0s, G1s), DR_OK);
        for (size_t n = 0; n < N; n++) {
            const double kap = (double)(n + 1) * PI / L * v;
            double x[2] = {1e-4, -2e-4}, y[2] = {1e-4, -2e-4};
            const double F = 1e4;
            double complex z = cexp(I * 0.3);
            /* one big step */
            double complex f0 = z * (G0[2 * n] + G1[2 * n]) * F, f1 = z * (G0[2 * n + 1] + G1[2 * n + 1]) * F;
            double a0 = Phi[4 * n] * x[0] + Phi[4 * n + 1] * x[1] + cimag(f0);
            double a1 = Phi[4 * n + 2] * x[0] + Phi[4 * n + 3] * x[1] + cimag(f1);
            /* eight small ones */
            for (int s = 0; s < 8; s++) {
                double complex g0 = z * (G0s[2 * n] + G1s[2 * n]) * F, g1 = z * (G0s[2 * n + 1] + G1s[2 * n + 1]) * F;
                double b0 = Phis[4 * n] * y[0] + Phis[4 * n + 1] * y[1] + cimag(g0);
                double b1 = Phis[4 * n + 2] * y[0] + Phis[4 * n + 3] * y[1] + cimag(g1);
                y[0] = b0;
                y[1] = b1;
                z *= cexp(I * kap * d / 8);
            }
            /* exact both ways: agreement to rounding of O(10) operations */
            CHECK_CLOSE(a0, y[0], 1e-11, 1e-4);
            CHECK_CLOSE(a1, y[1], 1e-11, 1e-4);
        }
    }
}

/* K = 0, a very slow crossing: midspan deflection with the load at midspan is
 * the static P L^3/(48 EI).  Undamped, the onset of the modal force (a ramp of
 * slope ~ kappa_1 = pi v/L) leaves a free vibration of relative amplitude
 * kappa_1/omega_1 = 1.2e-7 at v = 1e-5 m/s; the modal tail at N = 200 is 2e-8. */
static void test_static_limit(void)
{
    const double L = 10.0, P = 1e4, v = 1e-5;
    const size_t nt = 1001;
    const double dt = L / v / (double)(nt - 1);
    double *F = malloc(nt * sizeof *F), *w = malloc(nt * sizeof *w);
    for (size_t i = 0; i < nt; i++) F[i] = P;
    CHECK_STATUS(dr_span_response(EI, M, 0.0, 0.0, L, v, 0.0, F, nt, dt, 200, 2, NULL, 0, w, NULL), DR_OK);
    CHECK_CLOSE(w[500], P * L * L * L / (48 * EI), 1e-6, 0.0);
    CHECK(w[0] == 0.0);
    free(F);
    free(w);
}

/* Fryba, alpha = 1 (v = pi sqrt(EI/m)/L), K = C = 0: the midspan deflection at
 * the exit time is exactly (pi/2) v0, v0 = 2 P L^3 / (pi^4 EI) (only the first
 * mode is resonant; higher modes add O(n^-4) each: 400 modes leave < 1e-9 v0). */
static void test_fryba_exit(void)
{
    const double L = 20.0, P = 1e4, v = PI * sqrt(EI / M) / L;
    const size_t nt = 2001;
    const double dt = L / v / (double)(nt - 1);
    double *F = malloc(nt * sizeof *F), *W = malloc(nt * sizeof *W), x = L / 2;
    for (size_t i = 0; i < nt; i++) F[i] = P;
    CHECK_STATUS(dr_span_response(EI, M, 0.0, 0.0, L, v, 0.0, F, nt, dt, 400, 2, &x, 1, NULL, W), DR_OK);
    const double v0 = 2 * P * L * L * L / (pow(PI, 4) * EI);
    CHECK_CLOSE(W[nt - 1], PI / 2 * v0, 1e-6, 0.0);
    free(F);
    free(W);
}

/* 1 and 2 threads, under-load and field, entry and exit off the time grid. */
static void test_threads_and_partial(void)
{
    const double L = 30.0, v = 20.0, K = 5e7, C = 2 * 0.1 * sqrt(K * M);
    const size_t nt = 3000, N = 37;
    const double dt = 1.1e-3;
    double *F = malloc(nt * sizeof *F), *w1 = malloc(nt * sizeof *w1), *w2 = malloc(nt * sizeof *w2);
    double xs[3] = {5.0, 15.0, 29.0}, *W1 = malloc(3 * nt * sizeof *W1), *W2 = malloc(3 * nt * sizeof *W2);
    for (size_t i = 0; i < nt; i++) F[i] = 5e4 + 3e3 * sin(0.02 * (double)i);
    const double x0 = -3.3e-3;
    CHECK_STATUS(dr_span_response(EI, M, K, C, L, v, x0, F, nt, dt, N, 1, xs, 3, w1, W1), DR_OK);
    CHECK_STATUS(dr_span_response(EI, M, K, C, L, v, x0, F, nt, dt, N, 2, xs, 3, w2, W2), DR_OK);
    double e = 0.0, ew = 0.0, s = 0.0;
    for (size_t i = 0; i < nt; i++) {
        e = fmax(e, fabs(w1[i] - w2[i]));
        s = fmax(s, fabs(w1[i]));
    }
    for (size_t i = 0; i < 3 * nt; i++)
        ew = fmax(ew, fabs(W1[i] - W2[i]));
    CHECK(e <= 1e-13 * s);   /* same sums in another order: rounding */
    CHECK(ew <= 1e-13 * s);
    CHECK(s > 1e-4);
    CHECK(w1[0] == 0.0);     /* load not yet on the span */
    /* the load leaves at t = (L - x0)/v = 1.500165 s = 1363.8 dt; w = 0 after */
    CHECK(w1[1363] != 0.0 && w1[1364] == 0.0 && w1[nt - 1] == 0.0);
    free(F); free(w1); free(w2); free(W1); free(W2);
}

static void test_errors(void)
{
    double F[4] = {1, 1, 1, 1}, w[4];
    CHECK_STATUS(dr_span_response(EI, M, 0.0, 0.0, 1.0, 10.0, 0.0, F, 4, 0.2, 5, 1, NULL, 0, w, NULL), DR_ERR_ARG);
    CHECK_STATUS(dr_span_response(EI, M, -1.0, 0.0, 10.0, 10.0, 0.0, F, 4, 0.01, 5, 1, NULL, 0, w, NULL), DR_ERR_ARG);
    F[2] = NAN;
    CHECK_STATUS(dr_span_response(EI, M, 0.0, 0.0, 10.0, 10.0, 0.0, F, 4, 0.01, 5, 1, NULL, 0, w, NULL), DR_ERR_NONFINITE);
    size_t N;
    CHECK_STATUS(dr_span_modes_for_tol(EI, 5e7, 100.0, 1e-3, 100000, &N), DR_OK);
    CHECK(N > 100 && N < 1000);
    CHECK_STATUS(dr_span_modes_for_tol(EI, 5e7, 100.0, 1e-12, 1000, &N), DR_WARN_TRUNCATED);
    CHECK(N == 1000);
    double k[3], om[3], ze[3], g;
    CHECK_STATUS(dr_span_modes(EI, M, 5e7, 100.0, 10.0, 3, k, om, ze, &g), DR_OK);
    CHECK_CLOSE(om[1], sqrt((EI * pow(2 * PI / 10, 4) + 5e7) / M), 1e-15, 0.0);
    CHECK_CLOSE(g, 2.0 / (M * 10.0), 1e-15, 0.0);
    /* a span so short that k_n = n pi / L (and EI k^4) overflow: a status, not inf */
    CHECK_STATUS(dr_span_modes(EI, M, 5e7, 100.0, 5e-324, 3, k, om, ze, &g), DR_ERR_RANGE);
}

int main(void)
{
    test_composition();
    test_static_limit();
    test_fryba_exit();
    test_threads_and_partial();
    test_errors();
    return check_report("test_span");
}
