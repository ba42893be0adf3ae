/* test_quartercar.c -- quarter-car FRFs, expm, discretisation and stepping. */
#include <complex.h>
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "check.h"
#include "dynrough.h"
#define DR_PI 3.14159265358979323846

static const dr_quarter_car CAR = {400.0, 40.0, 2.0e4, 1.5e3, 2.0e5, 100.0};

/* ---- streams, threads and builds of the blocked scan ---- */

static unsigned lcg(unsigned *s)
{
    *s = *s * 1103515245u + 12345u;
    return *s >> 8;
}

/* a rough, graded road far above sea level: the relative state must not care */
static void make_road(double *z, size_t n, unsigned seed)
{
    double acc = 0.0;
    for (size_t i = 0; i < n; i++) {
        acc += ((double)lcg(&seed) / 16777216.0 - 0.5) * 1e-3;
        z[i] = 250.0 + 0.02 * 0.05 * (double)i + acc;
    }
}

static int same(const double *a, const double *b, size_t n)
{
    return memcmp(a, b, n * sizeof *a) == 0;
}

/* whole record in one call vs fed in random chunks (0 and 1 sample ones too), 2 threads */
static void check_stream(const dr_quarter_car *car, const double *z, size_t n, int mode,
                         const double *x0, unsigned mask, unsigned seed)
{
    double *a = malloc(DR_SIM_NOUT * n * sizeof *a), *b = malloc(DR_SIM_NOUT * n * sizeof *b);
    unsigned char *la = malloc(n), *lb = malloc(n);
    double *oa[DR_SIM_NOUT], *ob[DR_SIM_NOUT];
    for (int q = 0; q < DR_SIM_NOUT; q++) {
        oa[q] = (mask >> q & 1u) ? a + q * n : NULL;
        ob[q] = (mask >> q & 1u) ? b + q * n : NULL;
    }
    size_t nla = 0, nlb = 0, pos = 0, out = 0, k, nl;
    CHECK(dr_qc_simulate_ex(car, z, n, 0.0025, 9.81, mode, x0, 1, oa, la, &nla) >= 0);
    dr_qc_state st;
    CHECK_STATUS(dr_qc_stream_init(&st, car, 0.0025, 9.81, mode, x0, mask), DR_OK);
    int ok = 1;
    while (pos < n) {
        size_t c = lcg(&seed) % 200;
        if (lcg(&seed) % 5 == 0)
            c = lcg(&seed) % 200000;
        if (c > n - pos)
            c = n - pos;
        double *oo[DR_SIM_NOUT];
        for (int q = 0; q < DR_SIM_NOUT; q++)
            oo[q] = ob[q] ? ob[q] + out : NULL;
        ok &= dr_qc_stream_max_out(&st, c) >= st.npend + c - 0;
        const int s = dr_qc_stream_update(&st, z + pos, c, 2, oo, lb + out, &k, &nl);
        ok &= s >= 0;
        pos += c;
        out += k;
        nlb += nl;
    }
    double *oo[DR_SIM_NOUT];
    for (int q = 0; q < DR_SIM_NOUT; q++)
        oo[q] = ob[q] ? ob[q] + out : NULL;
    CHECK(dr_qc_stream_finish(&st, oo, lb + out, &k, &nl) >= 0);
    out += k;
    nlb += nl;
    CHECK(ok);
    CHECK(out == n);
    CHECK(nla == nlb);
    for (int q = 0; q < DR_SIM_NOUT; q++)
        if (mask >> q & 1u)
            CHECK(same(a + q * n, b + q * n, n));
    CHECK(memcmp(la, lb, n) == 0);
    /* an update after the finish is refused */
    CHECK_STATUS(dr_qc_stream_update(&st, z, 1, 1, ob, NULL, &k, NULL), DR_ERR_ARG);
    free(a);
    free(b);
    free(la);
    free(lb);
}

static void test_streams(void)
{
    const dr_quarter_car truck = {4500.0, 500.0, 4.0e5, 1.0e4, 1.75e6, 2.0e3};
    enum { M = 300001 };
    double *z = malloc(M * sizeof *z);
    make_road(z, M, 7);
    const double x0[4] = {250.01, 249.99, 0.1, -0.2};
    check_stream(&truck, z, M, DR_X0_RAMP, NULL, DR_SIM_ALL, 1);
    check_stream(&truck, z, M, DR_X0_REST, NULL, DR_SIM_ALL, 2);
    check_stream(&truck, z, M, DR_X0_GIVEN, x0, (1u << DR_SIM_ZS) | (1u << DR_SIM_FDYN), 3);
    check_stream(&CAR, z, 1000, DR_X0_RAMP, NULL, DR_SIM_ALL, 4);
    check_stream(&CAR, z, 65, DR_X0_RAMP, NULL, DR_SIM_ALL, 5);
    check_stream(&CAR, z, 2, DR_X0_RAMP, NULL, DR_SIM_ALL, 6);
    check_stream(&CAR, z, 1, DR_X0_REST, NULL, DR_SIM_ALL, 7);

    /* threads: bit-identical; both builds against the one-step loop with the documented
     * rates (history slope = first slope for a ramp start, one-sided at the end) */
    double *a = malloc(DR_SIM_NOUT * M * sizeof *a), *b = malloc(DR_SIM_NOUT * M * sizeof *b);
    double *ref = malloc(DR_SIM_NOUT * M * sizeof *ref), *zd = malloc(M * sizeof *zd);
    double *oa[DR_SIM_NOUT], *ob[DR_SIM_NOUT];
    for (int q = 0; q < DR_SIM_NOUT; q++) {
        oa[q] = a + q * (size_t)M;
        ob[q] = b + q * (size_t)M;
    }
    size_t nl;
    CHECK(dr_qc_simulate_ex(&truck, z, M, 0.0025, 9.81, DR_X0_RAMP, NULL, 1, oa, NULL, &nl) >= 0);
    CHECK(dr_qc_simulate_ex(&truck, z, M, 0.0025, 9.81, DR_X0_RAMP, NULL, 2, ob, NULL, &nl) >= 0);
    CHECK(same(a, b, DR_SIM_NOUT * (size_t)M));
    /* against the one-step loop: on a level road near 0 (the loop works in absolute
     * coordinates; on the 300 m climb above its own rounding would dominate) */
    for (size_t i = 0; i < M; i++)
        z[i] -= 250.0 + 0.02 * 0.05 * (double)i;
    CHECK(dr_qc_simulate_ex(&truck, z, M, 0.0025, 9.81, DR_X0_RAMP, NULL, 1, oa, NULL, &nl) >= 0);
    const double r0 = (z[1] - z[0]) / 0.0025;
    for (size_t i = 0; i < M; i++)
        zd[i] = i == 0 ? r0 : i == M - 1 ? (z[i] - z[i - 1]) / 0.0025
                                          : 0.5 * (z[i + 1] - z[i - 1]) / 0.0025;
    const double xr[4] = {z[0], z[0], r0, r0};
    CHECK(dr_qc_simulate(&truck, z, zd, M, 0.0025, xr, 9.81, ref, NULL, &nl) >= 0);
    const int prev = dr_simd_limit(DR_SIMD_BASELINE);
    CHECK(dr_simd_level() == DR_SIMD_BASELINE);
    CHECK(dr_qc_simulate_ex(&truck, z, M, 0.0025, 9.81, DR_X0_RAMP, NULL, 2, ob, NULL, &nl) >= 0);
    CHECK(dr_simd_limit(prev) == DR_SIMD_BASELINE);
    /* two exact discretisations of the same recurrence over 3e5 steps: rounding, 1e-11 of
     * each output's range (the displacements: of their range relative to the road) */
    for (int q = 0; q < DR_SIM_NOUT; q++) {
        double lo = 1e300, hi = -1e300, ea = 0.0, eb = 0.0;
        for (size_t i = 0; i < M; i++) {
            const double r = ref[q * (size_t)M + i] - (q < 2 ? z[i] : 0.0);
            lo = r < lo ? r : lo;
            hi = r > hi ? r : hi;
            ea = fmax(ea, fabs(a[q * (size_t)M + i] - ref[q * (size_t)M + i]));
            eb = fmax(eb, fabs(b[q * (size_t)M + i] - ref[q * (size_t)M + i]));
        }
        CHECK(ea <= 1e-11 * (hi - lo));
        CHECK(eb <= 1e-11 * (hi - lo));
    }
    /* a pure grade from the ramp start: F_dyn = 0 (the state moves with the line) */
    for (size_t i = 0; i < 5000; i++)
        z[i] = 100.0 + 0.03 * 0.05 * (double)i;
    CHECK(dr_qc_simulate_ex(&truck, z, 5000, 0.0025, 9.81, DR_X0_RAMP, NULL, 1, oa, NULL, &nl) == DR_OK);
    double fmax_ = 0.0;
    for (size_t i = 0; i < 5000; i++)
        fmax_ = fmax(fmax_, fabs(oa[DR_SIM_FDYN][i]));
    CHECK(fmax_ < 1e-6);

    /* errors: NaN mid-stream, overflow of finite input, corrupt state, no data */
    make_road(z, 1000, 9);
    dr_qc_state st;
    size_t k;
    CHECK_STATUS(dr_qc_stream_init(&st, &CAR, 1e-3, 9.81, DR_X0_RAMP, NULL, DR_SIM_ALL), DR_OK);
    CHECK(dr_qc_stream_update(&st, z, 500, 1, oa, NULL, &k, NULL) >= 0);
    z[700] = NAN;
    CHECK_STATUS(dr_qc_stream_update(&st, z + 500, 500, 1, oa, NULL, &k, NULL), DR_ERR_NONFINITE);
    CHECK_STATUS(dr_qc_stream_update(&st, z + 500, 10, 1, oa, NULL, &k, NULL), DR_ERR_ARG);
    for (size_t i = 0; i < 1000; i++)
        z[i] = (i / 50) % 2 ? 1e308 : -1e308;
    CHECK_STATUS(dr_qc_simulate_ex(&CAR, z, 1000, 1e-3, 9.81, DR_X0_REST, NULL, 1, oa, NULL, &nl),
                 DR_ERR_RANGE);
    CHECK_STATUS(dr_qc_stream_init(&st, &CAR, 1e-3, 9.81, DR_X0_RAMP, NULL, DR_SIM_ALL), DR_OK);
    CHECK_STATUS(dr_qc_stream_finish(&st, oa, NULL, &k, NULL), DR_ERR_SIZE);
    CHECK_STATUS(dr_qc_stream_init(&st, &CAR, 1e-3, 9.81, DR_X0_RAMP, NULL, DR_SIM_ALL), DR_OK);
    st.npend = 1000; /* corrupt */
    CHECK_STATUS(dr_qc_stream_update(&st, z, 10, 1, oa, NULL, &k, NULL), DR_ERR_ARG);
    CHECK_STATUS(dr_qc_stream_init(&st, &CAR, 1e-3, 9.81, 7, NULL, DR_SIM_ALL), DR_ERR_ARG);
    CHECK_STATUS(dr_qc_stream_init(&st, &CAR, 1e-3, 9.81, DR_X0_GIVEN, NULL, DR_SIM_ALL), DR_ERR_ARG);
    CHECK_STATUS(dr_qc_stream_init(&st, &CAR, 1e-3, 9.81, DR_X0_RAMP, NULL, 1u << 9), DR_ERR_ARG);
    CHECK_STATUS(dr_qc_stream_init(&st, &CAR, 1e-3, 9.81, DR_X0_RAMP, NULL, 1u), DR_OK);
    double *only[DR_SIM_NOUT] = {NULL}; /* the wanted block missing */
    CHECK_STATUS(dr_qc_stream_update(&st, z, 10, 1, only, NULL, &k, NULL), DR_ERR_ARG);
    /* machine helpers */
    CHECK(dr_cpu_count() >= 1);
    const double fin[3] = {1.0, -2.0, 3.0}, inf3[3] = {1.0, INFINITY, 3.0};
    CHECK(dr_check_finite(fin, 3) == 1 && dr_check_finite(inf3, 3) == 0 && dr_check_finite(fin, 0));
    free(z);
    free(a);
    free(b);
    free(ref);
    free(zd);
}

int main(void)
{
    /* FRF limits: Hs, Ht -> 1 and T -> 0 as w -> 0 */
    double w[5] = {0.0, 1e-6, 10.0, 70.0, 400.0};
    double complex hs[5], ht[5], t[5], tp[5];
    CHECK_STATUS(dr_qc_frf(&CAR, w, 5, (double *)hs, (double *)ht), DR_OK);
    CHECK_STATUS(dr_qc_tyre_force_frf(&CAR, w, 5, DR_TYRE_FORCE_CORRECTED, (double *)t), DR_OK);
    CHECK_STATUS(dr_qc_tyre_force_frf(&CAR, w, 5, DR_TYRE_FORCE_PAPER, (double *)tp), DR_OK);
    CHECK_CLOSE(creal(hs[0]), 1.0, 1e-15, 1.0);
    CHECK_CLOSE(cimag(hs[0]), 0.0, 0.0, 1.0);
    CHECK_CLOSE(creal(ht[1]), 1.0, 1e-12, 1.0);
    CHECK(cabs(t[0]) == 0.0);
    /* |T| ~ (ms + mt) w^2 at low w (the static weight does not enter F_dyn) */
    CHECK_CLOSE(cabs(t[1]), (CAR.ms + CAR.mt) * 1e-12, 1e-6, 0.0);
    /* the paper's eq. 8 tends to kt */
    CHECK_CLOSE(creal(tp[1]), CAR.kt, 1e-9, 0.0);
    for (int i = 0; i < 5; i++) {
        /* the two corrected forms agree: D4 (1 - Ht) = -w^2 (ms Hs + mt Ht) */
        double complex t1 = CMPLX(CAR.kt, w[i] * CAR.ct) * (1.0 - ht[i]);
        double complex t2 = -w[i] * w[i] * (CAR.ms * hs[i] + CAR.mt * ht[i]);
        CHECK_CLOSE(cabs(t[i] - t2), 0.0, 1e-12, cabs(t2) + 1e-300);
        /* the direct form D4 (1 - Ht) cancels at low w: absolute error ~ |D4| eps */
        CHECK(cabs(t1 - t[i]) <= 1e-12 * cabs(t[i]) + 8 * 2.2e-16 * cabs(CMPLX(CAR.kt, w[i] * CAR.ct)));
    }
    /* the 2x2 system of eq. 4 is satisfied by (Hs, Ht) */
    for (int i = 0; i < 5; i++) {
        double complex d1 = -CAR.ms * w[i] * w[i] + CAR.ks + I * w[i] * CAR.cs;
        double complex d2 = CAR.ks + I * w[i] * CAR.cs;
        double complex d3 = -CAR.mt * w[i] * w[i] + CAR.kt + CAR.ks + I * w[i] * (CAR.cs + CAR.ct);
        double complex d4 = CAR.kt + I * w[i] * CAR.ct;
        double complex r1 = d1 * hs[i] - d2 * ht[i];
        double complex r2 = -d2 * hs[i] + d3 * ht[i] - d4;
        double sc = cabs(d1) * cabs(hs[i]) + cabs(d2) * cabs(ht[i]) + cabs(d3) * cabs(ht[i]) + cabs(d4);
        CHECK(cabs(r1) <= 1e-13 * sc);
        CHECK(cabs(r2) <= 1e-13 * sc);
    }

    /* response PSD: a flat G, blocks consistent with the FRFs */
    double f[3] = {0.5, 1.5, 12.0}, g[3] = {1e-4, 1e-4, 1e-4}, out[DR_QC_NRESP * 3], var[DR_QC_NRESP];
    double *outp[DR_QC_NRESP];
    for (int q = 0; q < DR_QC_NRESP; q++)
        outp[q] = out + 3 * q;
    CHECK_STATUS(dr_qc_response_psd(&CAR, f, g, 3, DR_TYRE_FORCE_CORRECTED, outp), DR_OK);
    double wf[3] = {2 * DR_PI * f[0], 2 * DR_PI * f[1], 2 * DR_PI * f[2]};
    CHECK_STATUS(dr_qc_frf(&CAR, wf, 3, (double *)hs, (double *)ht), DR_OK);
    for (int i = 0; i < 3; i++) {
        double w2 = wf[i] * wf[i];
        CHECK_CLOSE(out[DR_QC_BODY_ACC * 3 + i], w2 * w2 * cabs(hs[i]) * cabs(hs[i]) * 1e-4, 1e-12, 0.0);
        CHECK_CLOSE(out[DR_QC_SUSPENSION * 3 + i], pow(cabs(hs[i] - ht[i]), 2) * 1e-4, 1e-10, 0.0);
        CHECK_CLOSE(out[DR_QC_TYRE_DEFL * 3 + i], pow(cabs(ht[i] - 1.0), 2) * 1e-4, 1e-10, 0.0);
    }
    CHECK_STATUS(dr_trapezoid(f, 3, out, DR_QC_NRESP, var), DR_OK);
    CHECK_CLOSE(var[0], 0.5 * (1.0 * (out[0] + out[1]) + 10.5 * (out[1] + out[2])), 1e-14, 0.0);
    g[1] = -1.0;
    CHECK_STATUS(dr_qc_response_psd(&CAR, f, g, 3, 0, outp), DR_ERR_ARG);
    g[1] = 1e-4;
    outp[4] = NULL;
    CHECK_STATUS(dr_qc_response_psd(&CAR, f, g, 3, 0, outp), DR_ERR_ARG);

    /* expm: a rotation and a diagonal */
    double m2[4] = {0.0, 2.0, -2.0, 0.0}, e2[4];
    CHECK_STATUS(dr_expm(m2, 2, e2), DR_OK);
    CHECK_CLOSE(e2[0], cos(2.0), 1e-14, 1.0);
    CHECK_CLOSE(e2[1], sin(2.0), 1e-14, 1.0);
    CHECK_CLOSE(e2[2], -sin(2.0), 1e-14, 1.0);
    double m3[9] = {-30.0, 0, 0, 0, 1e-3, 0, 0, 0, 7.0}, e3[9];
    CHECK_STATUS(dr_expm(m3, 3, e3), DR_OK);
    CHECK_CLOSE(e3[0], exp(-30.0), 1e-12, 0.0);
    CHECK_CLOSE(e3[4], exp(1e-3), 4e-15, 0.0); /* a few ulps after 3 squarings */
    CHECK_CLOSE(e3[8], exp(7.0), 1e-13, 0.0);
    CHECK_STATUS(dr_expm(m3, 0, e3), DR_ERR_SIZE);

    /* discretisation: phi(2 dt) = phi(dt)^2 */
    double phi1[16], phi2[16], g0[8], g1[8];
    CHECK_STATUS(dr_qc_discretize(&CAR, 1e-3, phi1, g0, g1, NULL, NULL), DR_OK);
    CHECK_STATUS(dr_qc_discretize(&CAR, 2e-3, phi2, NULL, NULL, NULL, NULL), DR_OK);
    for (int i = 0; i < 4; i++)
        for (int j = 0; j < 4; j++) {
            double s = 0.0;
            for (int k = 0; k < 4; k++)
                s += phi1[i * 4 + k] * phi1[k * 4 + j];
            CHECK_CLOSE(s, phi2[i * 4 + j], 1e-12, 1.0);
        }
    /* a constant input held: x = phi x + (gam0 + gam1) u keeps the static solution zs = zt = z */
    for (int i = 0; i < 4; i++) {
        double st[4] = {1.0, 1.0, 0.0, 0.0}, s = 0.0;
        for (int k = 0; k < 4; k++)
            s += phi1[i * 4 + k] * st[k];
        s += g0[i * 2] + g1[i * 2];
        CHECK_CLOSE(s, st[i], 1e-12, 1.0);
    }
    CHECK_STATUS(dr_qc_discretize(&CAR, 0.0, phi1, NULL, NULL, NULL, NULL), DR_ERR_ARG);
    /* finite dt so long that A dt overflows: a range error (was reported as NaN input) */
    CHECK_STATUS(dr_qc_discretize(&CAR, 1e308, phi1, NULL, NULL, NULL, NULL), DR_ERR_RANGE);

    /* simulate: identity F_dyn = ms zs'' + mt zt'', and lift-off on a violent input */
    enum { N = 4000 };
    double *z = malloc(N * sizeof *z), *o = malloc(DR_SIM_NOUT * N * sizeof *o);
    unsigned char *lift = malloc(N);
    for (int k = 0; k < N; k++)
        z[k] = 0.01 * sin(0.05 * k) + 0.002 * cos(0.31 * k);
    size_t nl = 99;
    CHECK_STATUS(dr_qc_simulate(&CAR, z, NULL, N, 1e-3, NULL, 9.81, o, lift, &nl), DR_OK);
    CHECK(nl == 0);
    for (int k = 0; k < N; k++) {
        double fd = o[DR_SIM_FDYN * N + k];
        double sum = CAR.ms * o[DR_SIM_AS * N + k] + CAR.mt * o[DR_SIM_AT * N + k];
        CHECK(fabs(fd - sum) <= 1e-9 * (fabs(fd) + CAR.kt * 1e-3));
    }
    CHECK(o[DR_SIM_ZS * N] == z[0] && o[DR_SIM_VT * N] == 0.0);
    for (int k = 0; k < N; k++)
        z[k] = (k / 200) % 2 ? 0.15 : 0.0; /* 15 cm steps */
    CHECK_STATUS(dr_qc_simulate(&CAR, z, NULL, N, 1e-3, NULL, 9.81, o, lift, &nl), DR_WARN_LIFTOFF);
    CHECK(nl > 0);
    CHECK_STATUS(dr_qc_simulate(&CAR, z, NULL, 0, 1e-3, NULL, 9.81, o, lift, &nl), DR_ERR_SIZE);
    CHECK_STATUS(dr_qc_simulate(&CAR, z, NULL, N, -1.0, NULL, 9.81, o, lift, &nl), DR_ERR_ARG);
    z[5] = NAN;
    CHECK_STATUS(dr_qc_simulate(&CAR, z, NULL, N, 1e-3, NULL, 9.81, o, lift, &nl), DR_ERR_NONFINITE);
    dr_quarter_car bad = CAR;
    bad.ms = -1.0;
    CHECK_STATUS(dr_qc_frf(&bad, w, 5, (double *)hs, (double *)ht), DR_ERR_ARG);
    CHECK_STATUS(dr_qc_frf(&CAR, w, 5, (double *)hs, NULL), DR_ERR_ARG);
    bad = CAR;
    bad.cs = -1.0;
    CHECK_STATUS(dr_qc_check(&bad), DR_ERR_ARG);
    /* golden-car modes (physics.md s. 3: undamped 1.2083 and 11.0047 Hz, 5 significant digits) */
    dr_quarter_car gc;
    dr_iri_golden_car(&gc);
    double fu[2], fdm[2], ze[2];
    CHECK_STATUS(dr_qc_modes(&gc, fu, fdm, ze), DR_OK);
    CHECK_CLOSE(fu[0], 1.2083, 5e-5, 0.0);
    CHECK_CLOSE(fu[1], 11.0047, 5e-6, 0.0);
    CHECK(fdm[0] < fu[0] * 1.01 && ze[0] > 0.0 && ze[0] < 1.0 && ze[1] > 0.0);
    /* undamped car: damped frequencies equal the undamped ones, zeta = 0 */
    dr_quarter_car und = CAR;
    und.cs = und.ct = 0.0;
    CHECK_STATUS(dr_qc_modes(&und, fu, fdm, ze), DR_OK);
    CHECK_CLOSE(fdm[0], fu[0], 1e-10, 0.0);
    CHECK_CLOSE(fdm[1], fu[1], 1e-10, 0.0);
    CHECK(fabs(ze[0]) < 1e-10 && fabs(ze[1]) < 1e-10);
    free(z);
    free(o);
    free(lift);
    test_streams();
    return check_report("test_quartercar");
}
