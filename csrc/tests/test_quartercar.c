/* test_quartercar.c -- quarter-car FRFs, expm, discretisation and stepping. */
#include <complex.h>
#include <math.h>
#include <stdlib.h>

#include "check.h"
#include "dynrough.h"
#define DR_PI 3.14159265358979323846

static const dr_quarter_car CAR = {400.0, 40.0, 2.0e4, 1.5e3, 2.0e5, 100.0};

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
    return check_report("test_quartercar");
}
