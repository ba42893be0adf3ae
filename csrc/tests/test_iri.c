/* test_iri.c -- the IRI kernel against the published ASTM / TP46 numbers. */
#include <math.h>
#include <stdlib.h>

#include "check.h"
#include "dynrough.h"

int main(void)
{
    /* published state-transition matrix for dx = 0.25 m (Sayers 1986, physics.md s. 3),
     * state [z1, z2, z3, z4] = [zs, zs', zt, zt']; dynrough orders [zs, zt, zs', zt'] */
    static const double st_pub[4][4] = {
        {0.9966071, 0.01091514, -0.002083274, 0.0003190145},
        {-0.5563044, 0.9438768, -0.8324718, 0.05064701},
        {0.02153176, 0.002126763, 0.7508714, 0.008221888},
        {3.335013, 0.3376467, -39.12762, 0.4347564}};
    static const double pr_pub[4] = {0.005476107, 1.388776, 0.2275968, 35.79262};
    static const int perm[4] = {0, 2, 1, 3};
    dr_quarter_car car;
    dr_iri_golden_car(&car);
    double phi[16], g1[8];
    CHECK_STATUS(dr_qc_discretize(&car, 0.25 / DR_IRI_SPEED, phi, NULL, NULL, g1, NULL), DR_OK);
    /* the published values carry 7 significant digits: rounding error <= 5e-7 relative.
     * Exception PR[0] (published 0.005476107, exact 0.0054762056): it was computed in
     * single precision as A^-1 (ST - I) b, where ST[0][0] - 1 = -0.0034 loses 2.5 of the
     * 7 digits, so it is good to about 3e-5 relative only (1.8e-5 off here). */
    for (int a = 0; a < 4; a++) {
        for (int b = 0; b < 4; b++)
            CHECK_CLOSE(phi[perm[a] * 4 + perm[b]], st_pub[a][b], 5e-7, 0.0);
        CHECK_CLOSE(g1[perm[a] * 2], pr_pub[a], a == 0 ? 3e-5 : 5e-7, 0.0);
    }

    /* TP46 triangular bump (dx = 0.25 m, 30 m): a few rows of the published table,
     * the data README asks 5e-6 relative (5 significant digits; the table's 6th digit
     * differs by up to 1.4e-6 relative, from the single-precision original) */
    enum { N = 121 };
    double y[N], cum[N];
    for (int i = 0; i < N; i++) {
        double x = 0.25 * i, v = 0.0;
        if (x >= 1.0 && x <= 3.0) v = 10.0 * (x - 1.0);
        else if (x > 3.0 && x <= 5.0) v = 10.0 * (5.0 - x);
        y[i] = v * 1e-3;
    }
    size_t ns = dr_iri_nsteps(N, 0.25, 0.25);
    CHECK(ns == N - 1);
    CHECK_STATUS(dr_iri(y, N, 0.25, 0.25, 11.0, 0, 1, 0, NULL, cum), DR_OK);
    CHECK_CLOSE(cum[0], 0.0, 0.0, 1.0);
    CHECK_CLOSE(cum[4], 0.44424, 5e-6, 0.0);   /* L = 1.25 m = 5 steps */
    CHECK_CLOSE(cum[10], 4.85232, 5e-6, 0.0);  /* L = 2.75 m */
    CHECK_CLOSE(cum[19], 7.82931, 5e-6, 0.0);  /* L = 5 m */
    CHECK_CLOSE(cum[119], 2.04955, 5e-6, 0.0); /* L = 30 m */
    /* segments: whole run as one segment equals the last cumulative value; two halves average to it */
    double whole, halves[2];
    CHECK_STATUS(dr_iri(y, N, 0.25, 0.25, 11.0, 0, 1, 0, &whole, NULL), DR_OK);
    /* the segment path runs the blocked recurrence, the cumulative one single steps:
     * same arithmetic up to rounding over 120 steps */
    CHECK_CLOSE(whole, cum[N - 2], 1e-13, 0.0);
    double both_seg;
    CHECK_STATUS(dr_iri(y, N, 0.25, 0.25, 11.0, 0, 1, 0, &both_seg, cum), DR_OK);
    CHECK_CLOSE(both_seg, whole, 1e-13, 0.0);
    CHECK_STATUS(dr_iri(y, N, 0.25, 0.25, 11.0, 60, 2, 0, halves, NULL), DR_OK);
    CHECK_CLOSE(0.5 * (halves[0] + halves[1]), whole, 1e-14, 1.0);
    /* restart: the second segment is an independent run on the samples from 15 m on */
    double rest[2], sub;
    CHECK_STATUS(dr_iri(y, N, 0.25, 0.25, 11.0, 60, 2, 1, rest, NULL), DR_OK);
    CHECK(rest[0] == halves[0]);
    double rest_c[2];
    CHECK_STATUS(dr_iri(y, N, 0.25, 0.25, 11.0, 60, 2, 1, rest_c, cum), DR_OK);
    CHECK_CLOSE(rest_c[1], rest[1], 1e-13, 0.0);
    CHECK_STATUS(dr_iri(y + 60, N - 60, 0.25, 0.25, 11.0, 0, 1, 0, &sub, NULL), DR_OK);
    CHECK_CLOSE(rest[1], sub, 1e-14, 1e-3);

    /* a straight inclined road has zero IRI when initialised on its slope */
    for (int i = 0; i < N; i++)
        y[i] = 0.01 * 0.25 * i;
    CHECK_STATUS(dr_iri(y, N, 0.25, 0.25, 11.0, 0, 1, 0, &whole, NULL), DR_OK);
    CHECK(fabs(whole) < 1e-12);

    /* the moving average: at dx = 0.05 m a 5-sample base; a 0.25 m-periodic ripple is removed */
    enum { M = 2001 };
    double *yy = malloc(M * sizeof *yy);
    for (int i = 0; i < M; i++)
        yy[i] = 1e-3 * sin(2.0 * 3.14159265358979323846 * i / 5.0);
    CHECK(dr_iri_nsteps(M, 0.05, 0.25) == M - 5);
    CHECK_STATUS(dr_iri(yy, M, 0.05, 0.25, 11.0, 0, 1, 0, &whole, NULL), DR_OK);
    CHECK(fabs(whole) < 1e-9);
    CHECK_STATUS(dr_iri(yy, M, 0.05, 0.0, 11.0, 0, 1, 0, &whole, NULL), DR_OK);
    CHECK(whole > 1e-3); /* without the filter the ripple counts */
    free(yy);

    /* bad input */
    CHECK_STATUS(dr_iri(y, 1, 0.25, 0.25, 11.0, 0, 1, 0, &whole, NULL), DR_ERR_SIZE);
    CHECK_STATUS(dr_iri(y, N, 0.0, 0.25, 11.0, 0, 1, 0, &whole, NULL), DR_ERR_ARG);
    CHECK_STATUS(dr_iri(y, N, 0.25, -1.0, 11.0, 0, 1, 0, &whole, NULL), DR_ERR_ARG);
    CHECK_STATUS(dr_iri(y, N, 0.25, 0.25, 0.0, 0, 1, 0, &whole, NULL), DR_ERR_ARG);
    CHECK_STATUS(dr_iri(y, N, 0.25, 0.25, 11.0, 0, 2, 0, halves, NULL), DR_ERR_SIZE);
    CHECK_STATUS(dr_iri(y, N, 0.25, 0.25, 11.0, 60, 3, 0, halves, NULL), DR_ERR_SIZE);
    /* a NaN or Inf anywhere is refused, on the blocked, single-step and segment paths */
    for (int pos = 0; pos < N; pos += 7) {
        const double keep = y[pos];
        y[pos] = (pos % 2) ? NAN : INFINITY;
        CHECK_STATUS(dr_iri(y, N, 0.25, 0.25, 11.0, 0, 1, 0, &whole, NULL), DR_ERR_NONFINITE);
        CHECK_STATUS(dr_iri(y, N, 0.25, 0.25, 11.0, 0, 1, 0, &whole, cum), DR_ERR_NONFINITE);
        CHECK_STATUS(dr_iri(y, N, 0.25, 0.25, 11.0, 50, 2, 1, halves, NULL), DR_ERR_NONFINITE);
        y[pos] = keep;
    }
    y[N - 1] = NAN; /* the last sample: used only by the last step */
    CHECK_STATUS(dr_iri(y, N, 0.25, 0.25, 11.0, 0, 1, 0, &whole, NULL), DR_ERR_NONFINITE);
    CHECK_STATUS(dr_iri(y, N, 0.25, 0.25, 11.0, 13, 1, 0, &whole, NULL), DR_ERR_NONFINITE);
    return check_report("test_iri");
}
