/* spectrum.c -- fractional-octave band averages, log-log least-squares fits of
 * the two-slope law (paper eq. 1), and evaluation of PSD models. */
#include <math.h>

#include "dynrough.h"
#include "internal.h"

/* band index of a frequency: k = floor(b log2 n + 1/2), i.e. lower <= n < upper */
static long band_index(double n, int fraction)
{
    return (long)floor((double)fraction * log2(n) + 0.5);
}

int dr_band_range(const double *n, size_t m, int fraction, long *kfirst, size_t *nbands)
{
    if (fraction < 1 || fraction > 24)
        return DR_ERR_ARG;
    if (!dr_all_finite(n, m))
        return DR_ERR_NONFINITE;
    double lo = INFINITY, hi = 0.0;
    for (size_t i = 0; i < m; i++) {
        if (n[i] > 0.0 && n[i] < lo)
            lo = n[i];
        if (n[i] > hi)
            hi = n[i];
    }
    if (!(hi > 0.0))
        return DR_ERR_SIZE;
    *kfirst = band_index(lo, fraction);
    *nbands = (size_t)(band_index(hi, fraction) - *kfirst + 1);
    return DR_OK;
}

int dr_band_average(const double *n, const double *G, size_t m, int fraction, long kfirst,
                    size_t nbands, double *centre, double *lower, double *upper,
                    double *mean, double *count)
{
    if (fraction < 1 || fraction > 24 || nbands < 1)
        return DR_ERR_ARG;
    if (!dr_all_finite(n, m) || !dr_all_finite(G, m))
        return DR_ERR_NONFINITE;
    const double b = (double)fraction;
    for (size_t j = 0; j < nbands; j++) {
        const double k = (double)(kfirst + (long)j);
        centre[j] = exp2(k / b);
        lower[j] = exp2((k - 0.5) / b);
        upper[j] = exp2((k + 0.5) / b);
        mean[j] = 0.0;
        count[j] = 0.0;
    }
    for (size_t i = 0; i < m; i++) {
        if (!(n[i] > 0.0))
            continue;
        const long j = band_index(n[i], fraction) - kfirst;
        if (j < 0 || (size_t)j >= nbands)
            continue;
        mean[j] += G[i];
        count[j] += 1.0;
    }
    for (size_t j = 0; j < nbands; j++)
        if (count[j] > 0.0)
            mean[j] /= count[j];
    return DR_OK;
}

int dr_fit_two_slope(const double *n, const double *G, size_t m, double n0, int mode,
                     double w_fixed, double *out)
{
    if (!(n0 > 0.0) || !isfinite(n0) || !isfinite(w_fixed))
        return DR_ERR_ARG;
    if (mode != DR_FIT_TWO_SLOPE && mode != DR_FIT_ONE_SLOPE && mode != DR_FIT_FIXED)
        return DR_ERR_ARG;
    if (m < 2 || (mode == DR_FIT_TWO_SLOPE && m < 3))
        return DR_ERR_SIZE;
    if (!dr_all_finite(n, m) || !dr_all_finite(G, m))
        return DR_ERR_NONFINITE;
    for (size_t i = 0; i < m; i++)
        if (!(n[i] > 0.0) || !(G[i] > 0.0))
            return DR_ERR_ARG;

    /* sums over l = ln(n/n0), y = ln G, u = min(l, 0), v = max(l, 0) */
    double sy = 0, sl = 0, sll = 0, sly = 0, su = 0, suu = 0, suy = 0, sv = 0, svv = 0, svy = 0;
    for (size_t i = 0; i < m; i++) {
        const double l = log(n[i] / n0), y = log(G[i]);
        const double u = l < 0.0 ? l : 0.0, v = l > 0.0 ? l : 0.0;
        sy += y;
        sl += l;
        sll += l * l;
        sly += l * y;
        su += u;
        suu += u * u;
        suy += u * y;
        sv += v;
        svv += v * v;
        svy += v * y;
    }
    const double dm = (double)m;
    double a, w1, w2;
    if (mode == DR_FIT_FIXED) {
        /* y = a - w l: a = mean(y + w l) */
        w1 = w2 = w_fixed;
        a = (sy + w_fixed * sl) / dm;
    } else if (mode == DR_FIT_ONE_SLOPE) {
        const double d = sll - sl * sl / dm; /* m var(l) */
        if (!(d > 1e-12 * (sll > 1.0 ? sll : 1.0)))
            return DR_ERR_SINGULAR;
        const double slope = (sly - sl * sy / dm) / d;
        w1 = w2 = -slope;
        a = (sy - slope * sl) / dm;
    } else {
        /* y = a + c1 u + c2 v with u v = 0: the normal equations
         * [m su sv; su suu 0; sv 0 svv] [a c1 c2] = [sy suy svy] give c1, c2 from the
         * last two rows and a from the Schur complement of the first. */
        if (!(suu > 0.0) || !(svv > 0.0))
            return DR_ERR_SINGULAR;
        const double schur = dm - su * su / suu - sv * sv / svv;
        if (!(schur > 1e-12 * dm))
            return DR_ERR_SINGULAR;
        a = (sy - su * suy / suu - sv * svy / svv) / schur;
        w1 = -(suy - su * a) / suu;
        w2 = -(svy - sv * a) / svv;
    }
    /* r^2 from the residuals (second pass, no cancellation in SS_res) */
    const double ybar = sy / dm;
    double ssr = 0.0, sst = 0.0;
    for (size_t i = 0; i < m; i++) {
        const double l = log(n[i] / n0), y = log(G[i]);
        const double f = a - (l < 0.0 ? w1 * l : w2 * l);
        ssr += (y - f) * (y - f);
        sst += (y - ybar) * (y - ybar);
    }
    out[0] = exp(a);
    out[1] = w1;
    out[2] = w2;
    out[3] = sst > 0.0 ? 1.0 - ssr / sst : (ssr > 0.0 ? 0.0 : 1.0);
    return DR_OK;
}

/* r^-w; an integer w in [-8, 8] (the ISO w = 2 above all) by multiplication, which is
 * several times faster than pow and within a few ulp of it */
static inline double power_law(double r, double w, int iw, int is_int)
{
    if (!is_int)
        return pow(r, -w);
    double p = 1.0;
    for (int i = 0; i < (iw < 0 ? -iw : iw); i++)
        p *= r;
    return iw >= 0 ? 1.0 / p : p;
}

int dr_two_slope(const double *n, size_t m, double G0, double n0, double w1, double w2,
                 double *G)
{
    if (!(G0 >= 0.0) || !isfinite(G0) || !(n0 > 0.0) || !isfinite(n0) || !isfinite(w1) ||
        !isfinite(w2))
        return DR_ERR_ARG;
    if (!dr_all_finite(n, m))
        return DR_ERR_NONFINITE;
    const int i1 = (w1 == nearbyint(w1) && fabs(w1) <= 8.0), i2 = (w2 == nearbyint(w2) && fabs(w2) <= 8.0);
    const int k1 = i1 ? (int)w1 : 0, k2 = i2 ? (int)w2 : 0;
    const double inv = 1.0 / n0;
    for (size_t i = 0; i < m; i++) {
        const double r = n[i] * inv;
        if (!(r > 0.0))
            G[i] = 0.0;
        else if (r <= 1.0)
            G[i] = G0 * power_law(r, w1, k1, i1);
        else
            G[i] = G0 * power_law(r, w2, k2, i2);
    }
    return DR_OK;
}

int dr_loglog_interp(const double *nt, const double *Gt, size_t mt, const double *n, size_t m,
                     int extrapolate, double *G)
{
    if (mt < 2)
        return DR_ERR_SIZE;
    if (!dr_all_finite(nt, mt) || !dr_all_finite(Gt, mt) || !dr_all_finite(n, m))
        return DR_ERR_NONFINITE;
    for (size_t i = 0; i < mt; i++)
        if (!(nt[i] > 0.0) || !(Gt[i] > 0.0) || (i > 0 && !(nt[i] > nt[i - 1])))
            return DR_ERR_ARG;
    /* the queries need not be sorted, but usually are: start each search at the
     * last interval found (amortised O(m + mt) for sorted queries) */
    size_t j = 0;
    for (size_t i = 0; i < m; i++) {
        const double x = n[i];
        if (!(x > 0.0) || ((x < nt[0] || x > nt[mt - 1]) && !extrapolate)) {
            G[i] = 0.0;
            continue;
        }
        if (x < nt[j])
            j = 0;
        while (j + 2 < mt && x >= nt[j + 1])
            j++;
        /* interval [j, j+1] (the end intervals extend outwards when extrapolating) */
        const double s = log(Gt[j + 1] / Gt[j]) / log(nt[j + 1] / nt[j]);
        G[i] = Gt[j] * pow(x / nt[j], s);
    }
    return DR_OK;
}
