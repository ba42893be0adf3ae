/* test_spectrum.c -- band averages, log-log fits and model evaluation against
 * closed forms. */
#include <math.h>

#include "check.h"
#include "dynrough.h"

int main(void)
{
    /* bands: bins 0, 0.01, ..., 4.0; G = 1 everywhere */
    enum { M = 401 };
    double n[M], G[M];
    for (int i = 0; i < M; i++) {
        n[i] = 0.01 * i;
        G[i] = 1.0 + 0.0 * i;
    }
    long kf = 0;
    size_t nb = 0;
    CHECK_STATUS(dr_band_range(n, M, 1, &kf, &nb), DR_OK);
    /* octave bands: 0.01 is in band round(log2 0.01) = -7, 4.0 in band 2 */
    CHECK(kf == -7 && nb == 10);
    double c[64], lo[64], hi[64], mean[64], cnt[64];
    CHECK_STATUS(dr_band_average(n, G, M, 1, kf, nb, c, lo, hi, mean, cnt), DR_OK);
    double tot = 0.0;
    for (size_t j = 0; j < nb; j++) {
        tot += cnt[j];
        if (cnt[j] > 0)
            CHECK_CLOSE(mean[j], 1.0, 1e-15, 1.0);
        CHECK_CLOSE(c[j] * c[j], lo[j] * hi[j], 1e-14, 0.0);
    }
    CHECK(tot == M - 1); /* every bin but DC */
    CHECK_CLOSE(c[7], 1.0, 1e-15, 1.0);      /* band k = 0 is centred on 1 cycle/m */
    CHECK_CLOSE(hi[8], sqrt(8.0), 1e-15, 1.0); /* the 2 cycles/m band ends at 2.83 */
    /* band 1 cycle/m holds 0.71 <= n < 1.41: bins 71..141 */
    CHECK(cnt[7] == 71.0);
    /* third-octave: a linear G averages to its value at the bins' mean */
    for (int i = 0; i < M; i++)
        G[i] = 3.0 * n[i];
    CHECK_STATUS(dr_band_range(n, M, 3, &kf, &nb), DR_OK);
    CHECK_STATUS(dr_band_average(n, G, M, 3, kf, nb, c, lo, hi, mean, cnt), DR_OK);
    {
        size_t j = (size_t)(0 - kf); /* centre 1 cycle/m: 2^-1/6 <= n < 2^1/6 */
        double s = 0, k = 0;
        for (int i = 0; i < M; i++)
            if (n[i] >= lo[j] && n[i] < hi[j]) {
                s += 3.0 * n[i];
                k += 1;
            }
        CHECK(cnt[j] == k);
        CHECK_CLOSE(mean[j], s / k, 1e-14, 0.0);
    }
    CHECK_STATUS(dr_band_range(n, M, 0, &kf, &nb), DR_ERR_ARG);
    CHECK_STATUS(dr_band_range(n, 1, 3, &kf, &nb), DR_ERR_SIZE); /* only n = 0 */

    /* fits: exact two-slope data are recovered to rounding */
    enum { F = 12 };
    double fn[F], fG[F], out[4];
    for (int i = 0; i < F; i++) {
        fn[i] = 0.05 * pow(2.0, i * 0.5);
        fG[i] = 3e-6 * pow(fn[i] / 1.0, fn[i] <= 1.0 ? -2.6 : -1.4);
    }
    CHECK_STATUS(dr_fit_two_slope(fn, fG, F, 1.0, DR_FIT_TWO_SLOPE, 0.0, out), DR_OK);
    CHECK_CLOSE(out[0], 3e-6, 1e-12, 0.0);
    CHECK_CLOSE(out[1], 2.6, 1e-12, 0.0);
    CHECK_CLOSE(out[2], 1.4, 1e-12, 0.0);
    CHECK_CLOSE(out[3], 1.0, 1e-12, 0.0);
    /* the same data with the slopes fixed: level = exp(mean(ln G + w l)) */
    CHECK_STATUS(dr_fit_two_slope(fn, fG, F, 1.0, DR_FIT_FIXED, 2.0, out), DR_OK);
    {
        double s = 0;
        for (int i = 0; i < F; i++)
            s += log(fG[i]) + 2.0 * log(fn[i]);
        CHECK_CLOSE(out[0], exp(s / F), 1e-12, 0.0);
        CHECK(out[1] == 2.0 && out[2] == 2.0 && out[3] < 1.0);
    }
    /* one free slope: exact for a single power law */
    for (int i = 0; i < F; i++)
        fG[i] = 2e-4 * pow(fn[i] / 0.1, -2.2);
    CHECK_STATUS(dr_fit_two_slope(fn, fG, F, 0.1, DR_FIT_ONE_SLOPE, 0.0, out), DR_OK);
    CHECK_CLOSE(out[0], 2e-4, 1e-12, 0.0);
    CHECK_CLOSE(out[1], 2.2, 1e-12, 0.0);
    CHECK_CLOSE(out[2], 2.2, 1e-12, 0.0);
    /* all points above n0: w1 undetermined */
    CHECK_STATUS(dr_fit_two_slope(fn, fG, F, 0.01, DR_FIT_TWO_SLOPE, 0.0, out), DR_ERR_SINGULAR);
    CHECK_STATUS(dr_fit_two_slope(fn, fG, 2, 1.0, DR_FIT_TWO_SLOPE, 0.0, out), DR_ERR_SIZE);
    fG[3] = 0.0;
    CHECK_STATUS(dr_fit_two_slope(fn, fG, F, 1.0, DR_FIT_FIXED, 2.0, out), DR_ERR_ARG);
    CHECK_STATUS(dr_fit_two_slope(fn, fG, F, 0.0, DR_FIT_FIXED, 2.0, out), DR_ERR_ARG);

    /* model evaluation */
    double q[5] = {0.0, 0.05, 0.1, 0.4, 1.0}, g[5];
    CHECK_STATUS(dr_two_slope(q, 5, 256e-6, 0.1, 2.0, 1.5, g), DR_OK);
    CHECK(g[0] == 0.0);
    CHECK_CLOSE(g[1], 1024e-6, 1e-14, 0.0);
    CHECK_CLOSE(g[2], 256e-6, 1e-14, 0.0);
    CHECK_CLOSE(g[3], 256e-6 / 8.0, 1e-14, 0.0);
    CHECK_STATUS(dr_two_slope(q, 5, -1.0, 0.1, 2.0, 1.5, g), DR_ERR_ARG);

    /* log-log interpolation is exact for a power law; zero outside unless told */
    double nt[3] = {0.1, 1.0, 10.0}, Gt[3];
    for (int i = 0; i < 3; i++)
        Gt[i] = 5e-6 * pow(nt[i], -2.0);
    double qi[6] = {0.05, 0.1, 0.3, 1.0, 7.0, 20.0}, gi[6];
    CHECK_STATUS(dr_loglog_interp(nt, Gt, 3, qi, 6, 0, gi), DR_OK);
    CHECK(gi[0] == 0.0 && gi[5] == 0.0);
    for (int i = 1; i < 5; i++)
        CHECK_CLOSE(gi[i], 5e-6 * pow(qi[i], -2.0), 1e-13, 0.0);
    CHECK_STATUS(dr_loglog_interp(nt, Gt, 3, qi, 6, 1, gi), DR_OK);
    CHECK_CLOSE(gi[0], 5e-6 * pow(0.05, -2.0), 1e-13, 0.0);
    CHECK_CLOSE(gi[5], 5e-6 * pow(20.0, -2.0), 1e-13, 0.0);
    Gt[1] = -1.0;
    CHECK_STATUS(dr_loglog_interp(nt, Gt, 3, qi, 6, 0, gi), DR_ERR_ARG);
    CHECK_STATUS(dr_loglog_interp(nt, Gt, 1, qi, 6, 0, gi), DR_ERR_SIZE);
    return check_report("test_spectrum");
}
