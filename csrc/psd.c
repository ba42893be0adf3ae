/* psd.c -- one-sided PSD estimation: Welch's averaged periodogram and the plain
 * periodogram (one segment), with scipy.signal.welch's density scaling. */
#include <limits.h>
#include <math.h>

#include "dynrough.h"
#include "internal.h"

int dr_window(int kind, size_t m, double *w)
{
    if (m < 1)
        return DR_ERR_SIZE;
    if (kind != DR_WINDOW_BOXCAR && kind != DR_WINDOW_HANN && kind != DR_WINDOW_HAMMING)
        return DR_ERR_ARG;
    if (kind == DR_WINDOW_BOXCAR || m == 1) {
        /* scipy returns [1.] for a length-1 Hann or Hamming window too */
        for (size_t j = 0; j < m; j++)
            w[j] = 1.0;
        return DR_OK;
    }
    const double a = kind == DR_WINDOW_HANN ? 0.5 : 0.54;
    const double step = 2.0 * DR_PI / (double)m; /* periodic: the period is m, not m - 1 */
    for (size_t j = 0; j < m; j++)
        w[j] = a - (1.0 - a) * cos(step * (double)j);
    return DR_OK;
}

int dr_welch_size(size_t n, size_t nperseg, size_t noverlap, size_t *nbins, size_t *nseg)
{
    if (nperseg < 1 || n < nperseg)
        return DR_ERR_SIZE;
    if (noverlap >= nperseg)
        return DR_ERR_ARG;
    if (nperseg > (size_t)INT_MAX)
        return DR_ERR_SIZE;
    *nbins = nperseg / 2 + 1;
    *nseg = (n - noverlap) / (nperseg - noverlap);
    return DR_OK;
}

/* Copy, detrend and window one segment in two passes over it: sums first (four
 * independent accumulators, so the additions are not one latency-bound chain), then
 * buf_j = (x_j - mean - slope (j - c)) w_j, c = (L - 1)/2 -- the centred-abscissa least
 * squares of dr_detrend.  Returns 0, or DR_ERR_NONFINITE / DR_ERR_ARG if the sum of
 * the segment is not finite (NaN/Inf in it, or values so large that it overflows). */
static int segment(const double *x, size_t L, int detrend, const double *w, double *buf)
{
    double s0 = 0, s1 = 0, s2 = 0, s3 = 0, t0 = 0, t1 = 0, t2 = 0, t3 = 0;
    const double c = 0.5 * (double)(L - 1);
    size_t j = 0;
    if (detrend == DR_DETREND_LINEAR) {
        for (; j + 4 <= L; j += 4) {
            s0 += x[j];
            s1 += x[j + 1];
            s2 += x[j + 2];
            s3 += x[j + 3];
            t0 += ((double)j - c) * x[j];
            t1 += ((double)j + 1.0 - c) * x[j + 1];
            t2 += ((double)j + 2.0 - c) * x[j + 2];
            t3 += ((double)j + 3.0 - c) * x[j + 3];
        }
        for (; j < L; j++) {
            s0 += x[j];
            t0 += ((double)j - c) * x[j];
        }
    } else {
        for (; j + 4 <= L; j += 4) {
            s0 += x[j];
            s1 += x[j + 1];
            s2 += x[j + 2];
            s3 += x[j + 3];
        }
        for (; j < L; j++)
            s0 += x[j];
    }
    const double sum = (s0 + s1) + (s2 + s3), tsum = (t0 + t1) + (t2 + t3);
    if (!isfinite(sum) || !isfinite(tsum))
        return dr_all_finite(x, L) ? DR_ERR_ARG : DR_ERR_NONFINITE;
    const double dL = (double)L;
    const double mean = detrend == DR_DETREND_NONE ? 0.0 : sum / dL;
    /* sum (j - c) (x - mean) = sum (j - c) x, as sum (j - c) = 0 */
    const double slope = detrend == DR_DETREND_LINEAR ? tsum / (dL * (dL * dL - 1.0) / 12.0) : 0.0;
    if (detrend == DR_DETREND_LINEAR)
        for (j = 0; j < L; j++)
            buf[j] = (x[j] - mean - slope * ((double)j - c)) * w[j];
    else
        for (j = 0; j < L; j++)
            buf[j] = (x[j] - mean) * w[j];
    return DR_OK;
}

int dr_welch(const double *z, size_t n, double dx, size_t nperseg, size_t noverlap,
             int window, int detrend, double *freq, double *G, size_t *nseg_out)
{
    size_t nbins, nseg;
    int status = dr_welch_size(n, nperseg, noverlap, &nbins, &nseg);
    if (status)
        return status;
    if (!(dx > 0.0) || !isfinite(dx))
        return DR_ERR_ARG;
    if (detrend != DR_DETREND_NONE && detrend != DR_DETREND_CONSTANT &&
        detrend != DR_DETREND_LINEAR)
        return DR_ERR_ARG;
    if (detrend == DR_DETREND_LINEAR && nperseg < 2)
        return DR_ERR_SIZE;

    double *win = dr_malloc(sizeof(double) * nperseg);
    double *buf = dr_malloc(sizeof(double) * nperseg);
    fftw_complex *spec = dr_malloc(sizeof(fftw_complex) * nbins);
    fftw_plan plan = NULL;
    if (!win || !buf || !spec) {
        status = DR_ERR_NOMEM;
        goto done;
    }
    if ((status = dr_window(window, nperseg, win)))
        goto done;
    if (!(plan = dr_fft_acquire(DR_FFT_R2C, nperseg))) {
        status = DR_ERR_FFTW;
        goto done;
    }
    double s2 = 0.0;
    for (size_t j = 0; j < nperseg; j++)
        s2 += win[j] * win[j];
    for (size_t k = 0; k < nbins; k++)
        G[k] = 0.0;

    const size_t step = nperseg - noverlap;
    /* the samples after the last segment are unused, but must be finite too; those
     * inside segments are checked through the segment sums */
    const size_t used = (nseg - 1) * step + nperseg;
    if (!dr_all_finite(z + used, n - used)) {
        status = DR_ERR_NONFINITE;
        goto done;
    }
    for (size_t s = 0; s < nseg; s++) {
        if ((status = segment(z + s * step, nperseg, detrend, win, buf)))
            goto done;
        fftw_execute_dft_r2c(plan, buf, spec);
        for (size_t k = 0; k < nbins; k++) {
            const double re = creal(spec[k]), im = cimag(spec[k]);
            G[k] += re * re + im * im;
        }
    }
    /* density: |X|^2 / (fs sum w^2), fs = 1/dx; one-sided: double every bin but
     * DC and (for even nperseg) Nyquist; mean over the segments */
    const double scale = dx / (s2 * (double)nseg);
    const size_t last = (nperseg % 2 == 0) ? nbins - 1 : nbins;
    for (size_t k = 0; k < nbins; k++)
        G[k] *= (k == 0 || k == last) ? scale : 2.0 * scale;
    const double dn = 1.0 / ((double)nperseg * dx);
    for (size_t k = 0; k < nbins; k++)
        freq[k] = (double)k * dn;
    if (nseg_out)
        *nseg_out = nseg;
    status = DR_OK;
done:
    dr_fft_release(plan);
    dr_free(win);
    dr_free(buf);
    dr_free(spec);
    return status;
}
