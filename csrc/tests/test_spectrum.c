/* test_spectrum.c -- band averages, log-log fits and model evaluation against
 * closed forms. */
#include <complex.h>
#include <math.h>

#include "check.h"
#include "dynrough.h"

#define PI 3.14159265358979323846


/* The Hann window's kernel written independently: W(d) = integral_0^1 w(t) e^{-2 pi i d t} dt
 * in closed form (the sum of three shifted sincs), K = |W|^2 / integral w^2. */
static double kernel_ref(double d)
{
    double complex W = 0.0;
    const double sh[3] = {0.0, -1.0, 1.0}, co[3] = {0.5, -0.25, -0.25};
    for (int i = 0; i < 3; i++) {
        const double u = d + sh[i];
        W += co[i] * (fabs(u) < 1e-12 ? 1.0 : (1.0 - cexp(-2.0 * I * PI * u)) / (2.0 * I * PI * u));
    }
    return creal(W * conj(W)) / 0.375;
}

static double law2(double n, double G0, double n0, double w1, double w2)
{
    return G0 * pow(n / n0, n <= n0 ? -w1 : -w2);
}

static unsigned long long rng_state = 88172645463325252ULL;
static double uniform01(void)
{
    rng_state ^= rng_state << 13;
    rng_state ^= rng_state >> 7;
    rng_state ^= rng_state << 17;
    return ((double)(rng_state >> 11) + 0.5) * 0x1.0p-53;
}

static void test_psd_fit(void)
{
    enum { M = 400 };
    static double n[M], G[M], mu[M];
    const double dn = 0.02, G0 = 2.2e-6, n0 = 1.0, w1 = 2.3, w2 = 1.6;
    double out[5];
    /* 1. boxcar: no smoothing model, so the exact law is recovered to rounding */
    for (int i = 0; i < M; i++) {
        n[i] = (i + 1) * dn;
        G[i] = law2(n[i], G0, n0, w1, w2);
    }
    CHECK_STATUS(dr_psd_fit(n, G, M, dn, DR_WINDOW_BOXCAR, 3, n0, DR_FIT_TWO_SLOPE, 0.0, out, mu), DR_OK);
    CHECK_CLOSE(out[0], G0, 1e-12, 0.0);
    CHECK_CLOSE(out[1], w1, 1e-12, 0.0);
    CHECK_CLOSE(out[2], w2, 1e-12, 0.0);
    CHECK_CLOSE(out[3], 1.0, 1e-12, 0.0);
    CHECK_CLOSE(mu[17], G[17], 1e-12, 0.0);
    CHECK_STATUS(dr_psd_fit(n, G, M, dn, DR_WINDOW_BOXCAR, 3, 0.1, DR_FIT_FIXED, 2.0, out, NULL), DR_OK);
    CHECK(out[1] == 2.0 && out[2] == 2.0 && out[3] < 1.0);
    /* 2. Hann: the expected Welch estimate of the law, integral K(d) law((k + d) dn) dd,
     * by quadrature with the independent kernel (bins k >= 16, where the sub-bin region
     * n < dn, which the detrend removes in a real estimate, weighs < 1e-5); the fit
     * models this smoothing, so it recovers the law: to 2e-4, the size of the neglected
     * terms (the series' k^-6, the kink's second order (dw/k0)^2 = 2e-4). */
    {
        const int K0 = 16;
        for (int i = 0; i < M - K0; i++) {
            const double k = (double)(i + K0);
            double s = 0.0;
            for (int j = -(K0 - 1) * 32; j <= 64 * 32; j++) { /* trapezoid, 1/32 bin */
                const double d = j / 32.0;
                const double wgt = (j == -(K0 - 1) * 32 || j == 64 * 32) ? 0.5 : 1.0;
                s += wgt * kernel_ref(d) * law2((k + d) * dn, G0, n0, w1, w2) / 32.0;
            }
            n[i] = k * dn;
            G[i] = s;
        }
        CHECK_STATUS(dr_psd_fit(n, G, M - K0, dn, DR_WINDOW_HANN, 3, n0, DR_FIT_TWO_SLOPE, 0.0, out,
                                NULL), DR_OK);
        CHECK_CLOSE(out[0], G0, 2e-4, 0.0);
        CHECK_CLOSE(out[1], w1, 2e-4, 0.0);
        CHECK_CLOSE(out[2], w2, 2e-4, 0.0);
        /* without the smoothing model (boxcar) the same numbers give the smoothing's bias */
        CHECK_STATUS(dr_psd_fit(n, G, M - K0, dn, DR_WINDOW_BOXCAR, 3, n0, DR_FIT_TWO_SLOPE, 0.0, out,
                                NULL), DR_OK);
        CHECK(fabs(out[1] / w1 - 1.0) > 1e-3); /* 1.5e-3 measured: 7x the modelled residual */
    }
    /* 3. chi-squared scatter with 2 degrees of freedom (one segment): G_k = law x E,
     * E ~ Exp(1).  The quasi-likelihood fit is unbiased; a least-squares fit of ln G is
     * off by E ln E = -gamma = -0.5772 in ln G(n0).  19 third-octave bands of >= 60 bins
     * (k = 256..20000): sd of ln G(n0) ~ 0.03, so 0.15 is 5 sd. */
    {
        enum { MB = 19745 };
        static double nb[MB], Gb[MB];
        for (int i = 0; i < MB; i++) {
            nb[i] = (i + 256) * 0.001;
            Gb[i] = law2(nb[i], G0, 5.0, 2.5, 1.8) * -log(uniform01());
        }
        CHECK_STATUS(dr_psd_fit(nb, Gb, MB, 0.001, DR_WINDOW_BOXCAR, 3, 5.0, DR_FIT_TWO_SLOPE, 0.0, out,
                                NULL), DR_OK);
        CHECK(fabs(log(out[0] / G0)) < 0.15);
        CHECK(fabs(out[1] - 2.5) < 0.1 && fabs(out[2] - 1.8) < 0.1);
        double ls[4];
        CHECK_STATUS(dr_fit_two_slope(nb, Gb, MB, 5.0, DR_FIT_TWO_SLOPE, 0.0, ls), DR_OK);
        CHECK(fabs(log(ls[0] / G0) + 0.5772) < 0.15);
    }
    /* errors */
    CHECK_STATUS(dr_psd_fit(n, G, 2, dn, 1, 3, n0, DR_FIT_TWO_SLOPE, 0.0, out, NULL), DR_ERR_SIZE);
    CHECK_STATUS(dr_psd_fit(n, G, 10, dn, 1, 3, 100.0, DR_FIT_TWO_SLOPE, 0.0, out, NULL),
                 DR_ERR_SINGULAR); /* no bin above n0 */
    CHECK_STATUS(dr_psd_fit(n, G, 10, 0.0, 1, 3, n0, DR_FIT_TWO_SLOPE, 0.0, out, NULL), DR_ERR_ARG);
    CHECK_STATUS(dr_psd_fit(n, G, 10, dn, 1, 0, n0, DR_FIT_TWO_SLOPE, 0.0, out, NULL), DR_ERR_ARG);
    CHECK_STATUS(dr_psd_fit(n, G, 10, dn, 1, 3, n0, 7, 0.0, out, NULL), DR_ERR_ARG);
    double save = G[3];
    G[3] = NAN;
    CHECK_STATUS(dr_psd_fit(n, G, 10, dn, 1, 3, n0, DR_FIT_ONE_SLOPE, 0.0, out, NULL), DR_ERR_NONFINITE);
    G[3] = -1.0;
    CHECK_STATUS(dr_psd_fit(n, G, 10, dn, 1, 3, n0, DR_FIT_ONE_SLOPE, 0.0, out, NULL), DR_ERR_ARG);
    G[3] = save;
    double t = n[4];
    n[4] = n[3];
    CHECK_STATUS(dr_psd_fit(n, G, 10, dn, 1, 3, n0, DR_FIT_ONE_SLOPE, 0.0, out, NULL), DR_ERR_ARG);
    n[4] = t;
    static double z0[10] = {0};
    CHECK_STATUS(dr_psd_fit(n, z0, 10, dn, 1, 3, n0, DR_FIT_ONE_SLOPE, 0.0, out, NULL), DR_ERR_ARG);
}

/* the law (1e-6, 2.4, 1.7 at n0 = 1) refitted (boxcar: no smoothing model) on the bins
 * kept is recovered within tol, and fitting every bin instead is off by more than 3 tol
 * (or fails) -- the detection is what makes the default fit right */
static void check_refit(const double *n, const double *G, size_t first, size_t last, double dn,
                        double tol)
{
    double out[5];
    CHECK_STATUS(dr_psd_fit(n + first, G + first, last - first + 1, dn, DR_WINDOW_BOXCAR, 3, 1.0,
                            DR_FIT_TWO_SLOPE, 0.0, out, NULL), DR_OK);
    CHECK_CLOSE(out[0], 1e-6, tol, 0.0);
    CHECK_CLOSE(out[1], 2.4, tol, 0.0);
    CHECK_CLOSE(out[2], 1.7, tol, 0.0);
    int st = dr_psd_fit(n, G, 2000, dn, DR_WINDOW_BOXCAR, 3, 1.0, DR_FIT_TWO_SLOPE, 0.0, out, NULL);
    CHECK(st != DR_OK || fabs(out[0] / 1e-6 - 1.0) > 3 * tol || fabs(out[1] / 2.4 - 1.0) > 3 * tol ||
          fabs(out[2] / 1.7 - 1.0) > 3 * tol);
}

static void test_psd_content(void)
{
    enum { M = 2000 };
    static double n[M], G[M];
    const double dn = 0.01;
    size_t first = 0, last = 0;
    /* an empty band above bin 1500 (a synthesis band edge): the last kept bin is below
     * it, and at most the partly filled band and one more are lost */
    for (int i = 0; i < M; i++) {
        n[i] = (i + 6) * dn;
        G[i] = i + 6 <= 1500 ? law2(n[i], 1e-6, 1.0, 2.4, 1.7) : 1e-40;
    }
    CHECK_STATUS(dr_psd_content(n, G, M, dn, DR_WINDOW_HANN, 3, 1.0, 100.0, 1.94, 0.15, &first, &last),
                 DR_OK);
    CHECK(first == 0);
    CHECK(n[last] <= 15.0 + 1e-9 && n[last] > 15.0 / pow(2.0, 2.0 / 3.0));
    check_refit(n, G, first, last, dn, 1e-9);
    /* a steep anti-alias roll-off 1 / (1 + (n/nc)^16), nc = 12 cycles/m: the band kept ends
     * where the attenuation is still small (<= 25 %) and not before 0.7 nc */
    for (int i = 0; i < M; i++)
        G[i] = law2(n[i], 1e-6, 1.0, 2.4, 1.7) / (1.0 + pow(n[i] / 12.0, 16.0));
    CHECK_STATUS(dr_psd_content(n, G, M, dn, DR_WINDOW_HANN, 3, 1.0, 100.0, 1.94, 0.15, &first, &last),
                 DR_OK);
    CHECK(n[last] >= 0.7 * 12.0 && n[last] < 12.0);
    check_refit(n, G, first, last, dn, 0.03);
    /* low-frequency leakage n^-8 (a vertical curve seen through the window) dominating
     * below ~0.1 cycles/m: the first band kept starts above where it adds 15 % */
    for (int i = 0; i < M; i++)
        G[i] = law2(n[i], 1e-6, 1.0, 2.4, 1.7) * (1.0 + pow(n[i] / 0.1, -6.0));
    CHECK_STATUS(dr_psd_content(n, G, M, dn, DR_WINDOW_HANN, 3, 1.0, 100.0, 1.94, 0.15, &first, &last),
                 DR_OK);
    CHECK(n[first] > 0.1 && n[first] < 0.25 && last == M - 1);
    check_refit(n, G, first, last, dn, 0.03);
    /* nothing to trim: everything kept */
    for (int i = 0; i < M; i++)
        G[i] = law2(n[i], 1e-6, 1.0, 2.4, 1.7);
    CHECK_STATUS(dr_psd_content(n, G, M, dn, DR_WINDOW_BOXCAR, 3, 1.0, 100.0, 1.0, 0.15, &first, &last),
                 DR_OK);
    CHECK(first == 0 && last == M - 1);
    /* no content at all; bad arguments */
    for (int i = 0; i < M; i++)
        G[i] = 0.0;
    CHECK_STATUS(dr_psd_content(n, G, M, dn, 1, 3, 1.0, 100.0, 1.94, 0.15, &first, &last), DR_ERR_SIZE);
    CHECK_STATUS(dr_psd_content(n, G, M, dn, 1, 3, 1.0, 0.0, 1.94, 0.15, &first, &last), DR_ERR_ARG);
    CHECK_STATUS(dr_psd_content(n, G, M, dn, 1, 3, 1.0, 10.0, 0.5, 0.15, &first, &last), DR_ERR_ARG);
    CHECK_STATUS(dr_psd_content(n, G, 0, dn, 1, 3, 1.0, 10.0, 1.94, 0.15, &first, &last), DR_ERR_SIZE);
}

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
    /* finite n so near 0 that n^-w overflows: a status, not an infinite G */
    q[1] = 5e-324;
    CHECK_STATUS(dr_two_slope(q, 5, 256e-6, 0.1, 2.0, 1.5, g), DR_ERR_RANGE);
    q[1] = 0.05;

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
    qi[0] = 1e-300;   /* extrapolated n^-2 beyond the double range */
    CHECK_STATUS(dr_loglog_interp(nt, Gt, 3, qi, 6, 1, gi), DR_ERR_RANGE);
    Gt[1] = -1.0;
    CHECK_STATUS(dr_loglog_interp(nt, Gt, 3, qi, 6, 0, gi), DR_ERR_ARG);
    CHECK_STATUS(dr_loglog_interp(nt, Gt, 1, qi, 6, 0, gi), DR_ERR_SIZE);
    test_psd_fit();
    test_psd_content();
    return check_report("test_spectrum");
}
