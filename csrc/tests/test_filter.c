/* test_filter.c -- FFT filtering against a direct convolution. */
#include <stdlib.h>

#include "check.h"
#include "dynrough.h"
#include "../internal.h"

/* first-order low-pass y' = a (x - y): H = a / (a + i w); impulse response a e^{-a t} */
static void test_against_direct_convolution(int mode)
{
    enum { N = 300 };
    const double dt = 0.01, a = 20.0;
    const size_t m = dr_fft_good_size(N + 200); /* memory ~ 5/a = 0.25 s = 25 samples << 200 */
    const size_t nb = m / 2 + 1;
    double x[N], y[N];
    double complex *H = malloc(nb * sizeof *H);
    /* the discrete system whose FFT response we apply: exact DFT of the sampled impulse
     * response h_j = a dt e^{-a j dt}, so the FFT result must equal sum_j h_j x_{i-j} */
    for (size_t k = 0; k < nb; k++) {
        double complex z = cexp(-I * 2.0 * DR_PI * (double)k / (double)m);
        double complex r = cexp(-a * dt) * z;
        /* sum over j < m of r^j, the truncation r^m is ~ e^{-a m dt} = e^{-100}: negligible */
        H[k] = a * dt / (1.0 - r);
    }
    for (int i = 0; i < N; i++)
        x[i] = 1.0 + sin(0.07 * i) + 0.3 * cos(0.9 * i);
    CHECK_STATUS(dr_fft_filter(x, N, m, H, mode, y), DR_OK);
    for (int i = 0; i < N; i++) {
        double ref = 0.0;
        if (mode == DR_PAD_ZERO) {
            for (int j = 0; j <= i; j++)
                ref += a * dt * exp(-a * dt * j) * x[i - j];
        } else {
            /* the mean passes at the DC gain; the rest is zero padded */
            double mean = 0.0;
            for (int j = 0; j < N; j++)
                mean += x[j] / N;
            for (int j = 0; j <= i; j++)
                ref += a * dt * exp(-a * dt * j) * (x[i - j] - mean);
            ref += creal(H[0]) * mean;
        }
        CHECK_CLOSE(y[i], ref, 1e-12, 1.0); /* FFT rounding of O(1) values */
    }
    free(H);
}

static void test_many_and_errors(void)
{
    enum { N = 64 };
    const size_t m = 128, nb = m / 2 + 1;
    double x[N], y[2 * N];
    double complex H[2 * (128 / 2 + 1)];
    for (int i = 0; i < N; i++)
        x[i] = (double)(i % 5);
    for (size_t k = 0; k < nb; k++) {
        H[k] = 1.0;      /* identity */
        H[nb + k] = 2.5; /* gain */
    }
    CHECK_STATUS(dr_fft_filter_many(x, N, m, 2, H, DR_PAD_ZERO, y), DR_OK);
    for (int i = 0; i < N; i++) {
        CHECK_CLOSE(y[i], x[i], 1e-13, 1.0);
        CHECK_CLOSE(y[N + i], 2.5 * x[i], 1e-13, 1.0);
    }
    CHECK_STATUS(dr_fft_filter(x, N, N - 1, H, DR_PAD_ZERO, y), DR_ERR_SIZE);
    CHECK_STATUS(dr_fft_filter(x, 0, m, H, DR_PAD_ZERO, y), DR_ERR_SIZE);
    CHECK_STATUS(dr_fft_filter(x, N, m, H, 5, y), DR_ERR_ARG);
    CHECK(dr_fft_good_size(1) == 1);
    CHECK(dr_fft_good_size(11) == 12);
    CHECK(dr_fft_good_size(1021) == 1024);
    CHECK(dr_fft_good_size(1000001) == 1000188); /* checked against a brute-force search */
}

int main(void)
{
    test_against_direct_convolution(DR_PAD_ZERO);
    test_against_direct_convolution(DR_PAD_MEAN);
    test_many_and_errors();
    dr_fft_cleanup();
    return check_report("test_filter");
}
