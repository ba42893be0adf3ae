/* test_psd.c -- dr_window, dr_welch_size and dr_welch against closed forms and a
 * direct O(n^2) DFT of every segment. */
#include <complex.h>
#include <math.h>

#include "check.h"
#include "dynrough.h"

#define PI 3.14159265358979323846

/* Welch by definition: naive DFT per segment, explicit mean/line removal */
static void naive_welch(const double *z, int n, double dx, int L, int nov, int wkind, int det,
                        double *G)
{
    int step = L - nov, nseg = (n - nov) / step, nb = L / 2 + 1;
    double w[64], seg[64], s2 = 0.0;
    for (int j = 0; j < L; j++) {
        w[j] = wkind == DR_WINDOW_BOXCAR ? 1.0
             : wkind == DR_WINDOW_HANN   ? 0.5 - 0.5 * cos(2 * PI * j / L)
                                         : 0.54 - 0.46 * cos(2 * PI * j / L);
        s2 += w[j] * w[j];
    }
    for (int k = 0; k < nb; k++)
        G[k] = 0.0;
    for (int s = 0; s < nseg; s++) {
        double mean = 0.0, sxy = 0.0, sxx = 0.0, c = 0.5 * (L - 1);
        for (int j = 0; j < L; j++)
            mean += z[s * step + j] / L;
        for (int j = 0; j < L; j++) {
            sxy += (j - c) * (z[s * step + j] - mean);
            sxx += (j - c) * (j - c);
        }
        for (int j = 0; j < L; j++) {
            double v = z[s * step + j];
            if (det == DR_DETREND_CONSTANT)
                v -= mean;
            if (det == DR_DETREND_LINEAR)
                v -= mean + sxy / sxx * (j - c);
            seg[j] = v * w[j];
        }
        for (int k = 0; k < nb; k++) {
            double complex X = 0.0;
            for (int j = 0; j < L; j++)
                X += seg[j] * cexp(-2.0 * I * PI * (double)j * k / L);
            double p = creal(X) * creal(X) + cimag(X) * cimag(X);
            int edge = (k == 0) || (L % 2 == 0 && k == L / 2);
            G[k] += (edge ? 1.0 : 2.0) * p * dx / s2 / nseg;
        }
    }
}

int main(void)
{
    double w[8];
    CHECK_STATUS(dr_window(DR_WINDOW_HANN, 4, w), DR_OK);
    /* periodic Hann of 4: 0, 1/2, 1, 1/2 */
    CHECK_CLOSE(w[0], 0.0, 0, 1e-16);
    CHECK_CLOSE(w[1], 0.5, 1e-15, 1.0);
    CHECK_CLOSE(w[2], 1.0, 1e-15, 1.0);
    CHECK_CLOSE(w[3], 0.5, 1e-15, 1.0);
    CHECK_STATUS(dr_window(DR_WINDOW_HAMMING, 4, w), DR_OK);
    CHECK_CLOSE(w[0], 0.08, 1e-15, 1.0);
    CHECK_CLOSE(w[2], 1.0, 1e-15, 1.0);
    CHECK_STATUS(dr_window(DR_WINDOW_HANN, 1, w), DR_OK);
    CHECK(w[0] == 1.0);
    CHECK_STATUS(dr_window(7, 4, w), DR_ERR_ARG);
    CHECK_STATUS(dr_window(DR_WINDOW_HANN, 0, w), DR_ERR_SIZE);

    size_t nb = 0, ns = 0;
    CHECK_STATUS(dr_welch_size(100, 16, 8, &nb, &ns), DR_OK);
    CHECK(nb == 9 && ns == 11); /* (100 - 8) / 8 = 11 */
    CHECK_STATUS(dr_welch_size(100, 15, 0, &nb, &ns), DR_OK);
    CHECK(nb == 8 && ns == 6);
    CHECK_STATUS(dr_welch_size(10, 16, 8, &nb, &ns), DR_ERR_SIZE);
    CHECK_STATUS(dr_welch_size(100, 16, 16, &nb, &ns), DR_ERR_ARG);

    /* a deterministic, non-trivial signal */
    enum { N = 203 };
    double z[N], n[40], G[40], Gr[40];
    for (int i = 0; i < N; i++)
        z[i] = 0.3 + 0.01 * i + sin(0.37 * i) + 0.5 * cos(1.91 * i + 0.2) + 0.1 * sin(0.05 * i * i);
    const int Ls[] = {16, 15, 32, 33};
    const int novs[] = {8, 5, 0, 16};
    for (int a = 0; a < 4; a++)
        for (int wk = 0; wk < 3; wk++)
            for (int det = 0; det < 3; det++) {
                size_t nseg = 0;
                CHECK_STATUS(dr_welch(z, N, 0.05, Ls[a], novs[a], wk, det, n, G, &nseg), DR_OK);
                naive_welch(z, N, 0.05, Ls[a], novs[a], wk, det, Gr);
                CHECK(nseg == (size_t)((N - novs[a]) / (Ls[a] - novs[a])));
                double gmax = 0.0;
                for (int k = 0; k <= Ls[a] / 2; k++)
                    gmax = Gr[k] > gmax ? Gr[k] : gmax;
                /* two summation orders of O(30) terms: rounding ~1e-14 of the largest bin */
                for (int k = 0; k <= Ls[a] / 2; k++)
                    CHECK_CLOSE(G[k], Gr[k], 1e-11, 1e-12 * gmax);
                CHECK_CLOSE(n[1], 1.0 / (Ls[a] * 0.05), 1e-15, 1.0);
            }

    /* Parseval: boxcar periodogram, no detrend: sum G dn = mean(z^2) exactly */
    {
        static double Gp[N / 2 + 1], np_[N / 2 + 1];
        CHECK_STATUS(dr_welch(z, N, 0.05, N, 0, DR_WINDOW_BOXCAR, DR_DETREND_NONE, np_, Gp, NULL),
                     DR_OK);
        double s = 0.0, ms = 0.0;
        for (int k = 0; k <= N / 2; k++)
            s += Gp[k] / (N * 0.05);
        for (int i = 0; i < N; i++)
            ms += z[i] * z[i] / N;
        CHECK_CLOSE(s, ms, 1e-13, 0.0);
    }

    /* errors */
    double zb[4] = {1, 2, NAN, 4};
    CHECK_STATUS(dr_welch(zb, 4, 0.1, 4, 0, 1, 1, n, G, NULL), DR_ERR_NONFINITE);
    /* NaN in a segment, and in the unused tail after the last segment */
    {
        static double zz[N];
        for (int d = 0; d < 3; d++)
            for (int pos = 0; pos < 2; pos++) {
                for (int i = 0; i < N; i++)
                    zz[i] = z[i];
                zz[pos ? N - 1 : 50] = pos ? INFINITY : NAN; /* 16/8 segments end at 200 */
                CHECK_STATUS(dr_welch(zz, N, 0.1, 16, 8, 1, d, n, G, NULL), DR_ERR_NONFINITE);
            }
        for (int i = 0; i < N; i++)
            zz[i] = (i % 2 ? 1.0 : -1.0) * 1e308 + 1e307;
        CHECK_STATUS(dr_welch(zz, N, 0.1, 16, 8, 1, 1, n, G, NULL), DR_ERR_ARG); /* overflow */
    }
    CHECK_STATUS(dr_welch(z, N, 0.0, 16, 8, 1, 1, n, G, NULL), DR_ERR_ARG);
    CHECK_STATUS(dr_welch(z, N, -1.0, 16, 8, 1, 1, n, G, NULL), DR_ERR_ARG);
    CHECK_STATUS(dr_welch(z, N, 0.1, 16, 8, 5, 1, n, G, NULL), DR_ERR_ARG);
    CHECK_STATUS(dr_welch(z, N, 0.1, 16, 8, 1, 9, n, G, NULL), DR_ERR_ARG);
    CHECK_STATUS(dr_welch(z, N, 0.1, 16, 16, 1, 1, n, G, NULL), DR_ERR_ARG);
    CHECK_STATUS(dr_welch(z, 8, 0.1, 16, 8, 1, 1, n, G, NULL), DR_ERR_SIZE);
    CHECK_STATUS(dr_welch(z, N, 0.1, 1, 0, 1, DR_DETREND_LINEAR, n, G, NULL), DR_ERR_SIZE);
    dr_fft_cleanup();
    return check_report("test_psd");
}
