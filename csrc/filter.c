/* filter.c -- linear filtering of a sampled signal by tabulated transfer
 * functions, through FFTW (one forward transform, one inverse per filter). */
#include <limits.h>
#include <string.h>

#include "dynrough.h"
#include "internal.h"

size_t dr_fft_good_size(size_t n)
{
    if (n < 1)
        return 1;
    for (size_t m = n;; m++) {
        size_t r = m;
        while (r % 2 == 0) r /= 2;
        while (r % 3 == 0) r /= 3;
        while (r % 5 == 0) r /= 5;
        while (r % 7 == 0) r /= 7;
        if (r == 1)
            return m;
    }
}

int dr_fft_filter_many(const double *x, size_t n, size_t m, size_t nh,
                       const double complex *H, int mode, double *y)
{
    if (n < 1 || m < n || m > (size_t)INT_MAX || nh < 1)
        return DR_ERR_SIZE;
    if (mode != DR_PAD_ZERO && mode != DR_PAD_MEAN)
        return DR_ERR_ARG;
    const size_t nb = m / 2 + 1;
    int status = DR_OK;
    double *buf = dr_malloc(m * sizeof(double));
    double complex *X = dr_malloc(nb * sizeof(double complex));
    double complex *Y = dr_malloc(nb * sizeof(double complex));
    fftw_plan fwd = dr_fft_acquire(DR_FFT_R2C, m);
    fftw_plan inv = dr_fft_acquire(DR_FFT_C2R, m);
    if (!buf || !X || !Y) {
        status = DR_ERR_NOMEM;
        goto done;
    }
    if (!fwd || !inv) {
        status = DR_ERR_FFTW;
        goto done;
    }
    double mean = 0.0;
    if (mode == DR_PAD_MEAN) {
        for (size_t i = 0; i < n; i++)
            mean += x[i];
        mean /= (double)n;
    }
    for (size_t i = 0; i < n; i++)
        buf[i] = x[i] - mean;
    memset(buf + n, 0, (m - n) * sizeof(double));
    fftw_execute_dft_r2c(fwd, buf, X);
    const double scale = 1.0 / (double)m;
    for (size_t h = 0; h < nh; h++) {
        const double complex *Hh = H + h * nb;
        for (size_t k = 0; k < nb; k++)
            Y[k] = Hh[k] * X[k] * scale;
        if (m % 2 == 0) /* the Nyquist bin of a real signal is real */
            Y[nb - 1] = creal(Y[nb - 1]);
        fftw_execute_dft_c2r(inv, Y, buf); /* c2r may overwrite Y: rebuilt each pass */
        const double dc = creal(Hh[0]) * mean;
        double *yh = y + h * n;
        for (size_t i = 0; i < n; i++)
            yh[i] = buf[i] + dc;
    }
done:
    dr_fft_release(fwd);
    dr_fft_release(inv);
    dr_free(buf);
    dr_free(X);
    dr_free(Y);
    return status;
}

int dr_fft_filter(const double *x, size_t n, size_t m, const double complex *H, int mode, double *y)
{
    return dr_fft_filter_many(x, n, m, 1, H, mode, y);
}
