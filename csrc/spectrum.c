/* spectrum.c -- fractional-octave band averages, log-log least-squares fits of
 * the two-slope law (paper eq. 1), and evaluation of PSD models. */
#include <math.h>
#include <string.h>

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
    return dr_all_finite(G, m) ? DR_OK : DR_ERR_RANGE;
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
    return dr_all_finite(G, m) ? DR_OK : DR_ERR_RANGE;
}

/* ------------------------------------------------------------------ */
/* the fit of the two-slope law to Welch bins (quasi-likelihood)       */
/* ------------------------------------------------------------------ */
/* The smoothing of a Hann-windowed Welch estimate, in the continuous limit: the
 * estimate at bin k has the expectation  E G_k = integral K(d) G((k + d) dn) dd  with
 * the kernel K(d) = |W(d)|^2 / integral |W|^2 of the Hann window's transform,
 * K(d) = (2 / (3 pi^2)) sin^2(pi d) / (d^2 (d^2 - 1)^2)  [d in bins; K(0) = 2/3,
 * K(+-1) = 1/6; integral 1; second and fourth moments 1/3 and 1/3]. */
static double hann_K(double d)
{
    const double m = nearbyint(d), r = d - m;
    if (fabs(r) < 1e-7 && fabs(m) <= 1.0)
        return m == 0.0 ? 2.0 / 3.0 : 1.0 / 6.0;
    const double s = sin(DR_PI * r); /* sin(pi d) = +-sin(pi r): exact near the integers */
    const double q = d * (d - 1.0) * (d + 1.0);
    return (2.0 / (3.0 * DR_PI * DR_PI)) * (s * s) / (q * q);
}

/* R(d) = integral_d^inf K(x) (x - d) dx, d >= 0: the response of the smoothing to a
 * kink (a unit jump of slope at distance d bins).  Gauss-Legendre, 10 nodes a bin over
 * 48 bins (K is entire; the tail beyond is below 1e-8 of R(0)). */
static double hann_ramp(double d)
{
    static const double x[5] = {0.1488743389816312, 0.4333953941292472, 0.6794095682990244,
                                0.8650633666889845, 0.9739065285171717};
    static const double wq[5] = {0.2955242247147529, 0.2692667143231769, 0.2190863625159820,
                                 0.1494513491505806, 0.0666713443086881};
    double s = 0.0;
    for (int i = 0; i < 48; i++) {
        const double a = d + i, mid = a + 0.5;
        for (int q = 0; q < 5; q++) {
            const double u = 0.5 * x[q];
            s += 0.5 * wq[q] * (hann_K(mid - u) * (mid - u - d) + hann_K(mid + u) * (mid + u - d));
        }
    }
    return s;
}

/* Kink terms are kept within this many bins of n0 (R(8) < 1e-6 R(0)). */
#define KINK_BINS 8.0

typedef struct {
    size_t m;
    const double *G;
    double k0;
    int hann, mode;
    double wfix;
    double *l, *k, *wt, *ramp; /* ln(n/n0), n/dn, band weight, R(|k - k0|) or 0 */
} fitws;

/* E G_k / law(n_k) for a Hann-windowed Welch estimate of the two-slope law (1 for
 * other windows): the local power law's smoothing to fourth order in 1/k and, near
 * n0, the kink's first-order term (w1 - w2)/k0 R(|k - k0|) G(n0)/G(n_k). */
static inline double smoothing(const fitws *f, size_t i, double w1, double w2)
{
    if (!f->hann)
        return 1.0;
    const double k = f->k[i], w = f->l[i] <= 0.0 ? w1 : w2;
    const double ik2 = 1.0 / (k * k);
    double c = 1.0 + w * (w + 1.0) * ik2 / 6.0 +
               w * (w + 1.0) * (w + 2.0) * (w + 3.0) * ik2 * ik2 / 72.0;
    if (f->ramp[i] != 0.0)
        c += (w1 - w2) / f->k0 * f->ramp[i] * exp(-w * f->l[i]);
    return c;
}

/* design row of bin i for the mode: eta = x . beta (+ offset) */
static inline int design(const fitws *f, size_t i, double *x)
{
    const double l = f->l[i];
    x[0] = 1.0;
    if (f->mode == DR_FIT_TWO_SLOPE) {
        x[1] = -(l < 0.0 ? l : 0.0);
        x[2] = -(l > 0.0 ? l : 0.0);
        return 3;
    }
    if (f->mode == DR_FIT_ONE_SLOPE) {
        x[1] = -l;
        return 2;
    }
    return 1;
}

static void slopes(const fitws *f, const double *b, double *w1, double *w2)
{
    if (f->mode == DR_FIT_TWO_SLOPE) {
        *w1 = b[1];
        *w2 = b[2];
    } else if (f->mode == DR_FIT_ONE_SLOPE) {
        *w1 = *w2 = b[1];
    } else {
        *w1 = *w2 = f->wfix;
    }
}

/* Solve the p x p symmetric positive definite system M y = g (p <= 3) by Cholesky;
 * 0 if M is not positive definite to working precision. */
static int spd_solve(int p, const double *M, const double *g, double *y)
{
    double Lc[9] = {0}, t[3];
    for (int i = 0; i < p; i++)
        for (int j = 0; j <= i; j++) {
            double s = M[i * 3 + j];
            for (int q = 0; q < j; q++)
                s -= Lc[i * 3 + q] * Lc[j * 3 + q];
            if (i == j) {
                if (!(s > 1e-13 * fabs(M[i * 3 + i])) || !(s > 0.0))
                    return 0;
                Lc[i * 3 + i] = sqrt(s);
            } else {
                Lc[i * 3 + j] = s / Lc[j * 3 + j];
            }
        }
    for (int i = 0; i < p; i++) {
        double s = g[i];
        for (int q = 0; q < i; q++)
            s -= Lc[i * 3 + q] * t[q];
        t[i] = s / Lc[i * 3 + i];
    }
    for (int i = p - 1; i >= 0; i--) {
        double s = t[i];
        for (int q = i + 1; q < p; q++)
            s -= Lc[q * 3 + i] * y[q];
        y[i] = s / Lc[i * 3 + i];
    }
    return 1;
}

/* The fit itself on prepared workspace: beta = (ln G(n0), w1, w2) as the mode has them.
 * Start: weighted least squares of ln G (bins with G > 0); then Fisher scoring of the
 * gamma quasi-likelihood with the log link, sum_i wt_i x_i (G_i / mu_i - 1) = 0,
 * mu_i = exp(x_i beta) c_i(w1, w2): unbiased whatever the distribution of G_i as long
 * as E G_i = mu_i (no log-of-average bias), with the constant information matrix
 * sum wt x x^T. */
static int fit_core(const fitws *f, double *beta)
{
    double M[9] = {0}, g[3] = {0}, x[3];
    int p = 1;
    double b[3] = {0, f->wfix, f->wfix};
    size_t npos = 0;
    for (size_t i = 0; i < f->m; i++) {
        p = design(f, i, x);
        for (int r = 0; r < p; r++)
            for (int s = 0; s < p; s++)
                M[r * 3 + s] += f->wt[i] * x[r] * x[s];
    }
    /* start from the log least squares over the positive bins */
    {
        double M0[9] = {0};
        for (size_t i = 0; i < f->m; i++) {
            if (!(f->G[i] > 0.0))
                continue;
            npos++;
            p = design(f, i, x);
            const double y = log(f->G[i]) + (f->mode == DR_FIT_FIXED ? f->wfix * f->l[i] : 0.0);
            for (int r = 0; r < p; r++) {
                g[r] += f->wt[i] * x[r] * y;
                for (int s = 0; s < p; s++)
                    M0[r * 3 + s] += f->wt[i] * x[r] * x[s];
            }
        }
        if (npos == 0)
            return DR_ERR_ARG;
        if (!spd_solve(p, M0, g, b))
            return DR_ERR_SINGULAR;
        if (f->mode != DR_FIT_TWO_SLOPE) {
            if (f->mode == DR_FIT_FIXED)
                b[1] = b[2] = f->wfix;
            else
                b[2] = b[1];
        }
    }
    for (int it = 0; it < 200; it++) {
        double w1, w2, step[3] = {0, 0, 0};
        slopes(f, b, &w1, &w2);
        for (int r = 0; r < 3; r++)
            g[r] = 0.0;
        for (size_t i = 0; i < f->m; i++) {
            p = design(f, i, x);
            double eta = 0.0;
            for (int r = 0; r < p; r++)
                eta += x[r] * b[r];
            if (f->mode == DR_FIT_FIXED)
                eta -= f->wfix * f->l[i];
            const double mu = exp(eta) * smoothing(f, i, w1, w2);
            if (!(mu > 0.0) || !isfinite(mu))
                return DR_ERR_NOCONVERGE;
            const double res = f->wt[i] * (f->G[i] / mu - 1.0);
            for (int r = 0; r < p; r++)
                g[r] += x[r] * res;
        }
        if (!spd_solve(p, M, g, step))
            return DR_ERR_SINGULAR;
        double big = 0.0;
        for (int r = 0; r < p; r++)
            big = fabs(step[r]) > big ? fabs(step[r]) : big;
        const double damp = big > 1.0 ? 1.0 / big : 1.0; /* at most one unit of ln G or w */
        for (int r = 0; r < p; r++)
            b[r] += damp * step[r];
        if (big < 1e-13)
            break;
        if (it == 199)
            return DR_ERR_NOCONVERGE;
    }
    if (f->mode == DR_FIT_ONE_SLOPE)
        b[2] = b[1];
    if (f->mode == DR_FIT_FIXED)
        b[1] = b[2] = f->wfix;
    beta[0] = b[0];
    beta[1] = b[1];
    beta[2] = b[2];
    return DR_OK;
}

static void model_values(const fitws *f, const double *beta, double *mu)
{
    for (size_t i = 0; i < f->m; i++) {
        const double l = f->l[i];
        const double w = l <= 0.0 ? beta[1] : beta[2];
        mu[i] = exp(beta[0] - w * l) * smoothing(f, i, beta[1], beta[2]);
    }
}

static int fitws_alloc(fitws *f, size_t m)
{
    memset(f, 0, sizeof *f);
    f->l = dr_malloc(sizeof(double) * m);
    f->k = dr_malloc(sizeof(double) * m);
    f->wt = dr_malloc(sizeof(double) * m);
    f->ramp = dr_malloc(sizeof(double) * m);
    return (f->l && f->k && f->wt && f->ramp) ? DR_OK : DR_ERR_NOMEM;
}

static void fitws_free(fitws *f)
{
    dr_free(f->l);
    dr_free(f->k);
    dr_free(f->wt);
    dr_free(f->ramp);
}

/* Fill the workspace for bins [i0, i0 + m) of (n, G) with band ids bid (for the
 * weights: each band's bins share weight 1, i.e. each bin 1/count). */
static void fitws_fill(fitws *f, const double *n, const double *G, const long *bid, size_t i0,
                       size_t m, double dn, int hann, double n0, int mode, double wfix)
{
    f->m = m;
    f->G = G + i0;
    f->k0 = n0 / dn;
    f->hann = hann;
    f->mode = mode;
    f->wfix = wfix;
    size_t j = 0;
    while (j < m) {
        size_t e = j;
        while (e < m && bid[i0 + e] == bid[i0 + j])
            e++;
        for (size_t q = j; q < e; q++)
            f->wt[q] = 1.0 / (double)(e - j);
        j = e;
    }
    for (size_t i = 0; i < m; i++) {
        f->l[i] = log(n[i0 + i] / n0);
        f->k[i] = n[i0 + i] / dn;
        const double d = fabs(f->k[i] - f->k0);
        f->ramp[i] = (hann && mode == DR_FIT_TWO_SLOPE && d < KINK_BINS) ? hann_ramp(d) : 0.0;
    }
}

/* r^2 of ln(band mean of G) against ln(band mean of mu), and the number of bands */
static void band_r2(const double *G, const double *mu, const long *bid, size_t m, double *r2,
                    double *nbands)
{
    double sy = 0.0, sr = 0.0;
    size_t nb = 0, j = 0;
    /* pass 1: mean of ln Gbar over non-empty bands */
    while (j < m) {
        size_t e = j;
        double a = 0.0, b = 0.0;
        while (e < m && bid[e] == bid[j]) {
            a += G[e];
            b += mu[e];
            e++;
        }
        if (a > 0.0) {
            sy += log(a / (double)(e - j));
            nb++;
        }
        j = e;
    }
    const double ybar = nb ? sy / (double)nb : 0.0;
    double st = 0.0;
    for (j = 0; j < m;) {
        size_t e = j;
        double a = 0.0, b = 0.0;
        while (e < m && bid[e] == bid[j]) {
            a += G[e];
            b += mu[e];
            e++;
        }
        if (a > 0.0) {
            const double y = log(a / (double)(e - j)), f = log(b / (double)(e - j));
            sr += (y - f) * (y - f);
            st += (y - ybar) * (y - ybar);
        }
        j = e;
    }
    *r2 = st > 0.0 ? 1.0 - sr / st : (sr > 0.0 ? 0.0 : 1.0);
    /* count every band with bins, empty ones included */
    size_t all = 0;
    for (j = 0; j < m; j++)
        if (j == 0 || bid[j] != bid[j - 1])
            all++;
    *nbands = (double)all;
}

static int check_bins(const double *n, const double *G, size_t m, double dn, int fraction)
{
    if (fraction < 1 || fraction > 24 || !(dn > 0.0) || !isfinite(dn))
        return DR_ERR_ARG;
    if (!dr_all_finite(n, m) || !dr_all_finite(G, m))
        return DR_ERR_NONFINITE;
    for (size_t i = 0; i < m; i++)
        if (!(n[i] > 0.0) || G[i] < 0.0 || (i > 0 && !(n[i] > n[i - 1])))
            return DR_ERR_ARG;
    return DR_OK;
}

int dr_psd_fit(const double *n, const double *G, size_t m, double dn, int window, int fraction,
               double n0, int mode, double w_fixed, double *out, double *mu)
{
    if (!(n0 > 0.0) || !isfinite(n0) || !isfinite(w_fixed))
        return DR_ERR_ARG;
    if (mode != DR_FIT_TWO_SLOPE && mode != DR_FIT_ONE_SLOPE && mode != DR_FIT_FIXED)
        return DR_ERR_ARG;
    if (m < 1 || (mode == DR_FIT_ONE_SLOPE && m < 2) || (mode == DR_FIT_TWO_SLOPE && m < 3))
        return DR_ERR_SIZE;
    int status = check_bins(n, G, m, dn, fraction);
    if (status)
        return status;
    long *bid = dr_malloc(sizeof(long) * m);
    double *mw = dr_malloc(sizeof(double) * m);
    fitws f;
    status = fitws_alloc(&f, m);
    if (!bid || !mw)
        status = DR_ERR_NOMEM;
    if (status == DR_OK) {
        for (size_t i = 0; i < m; i++)
            bid[i] = band_index(n[i], fraction);
        fitws_fill(&f, n, G, bid, 0, m, dn, window == DR_WINDOW_HANN, n0, mode, w_fixed);
        double beta[3];
        status = fit_core(&f, beta);
        if (status == DR_OK) {
            model_values(&f, beta, mw);
            out[0] = exp(beta[0]);
            out[1] = beta[1];
            out[2] = beta[2];
            band_r2(G, mw, bid, m, &out[3], &out[4]);
            if (!isfinite(out[0]) || !isfinite(out[1]) || !isfinite(out[2]))
                status = DR_ERR_RANGE;
            if (mu)
                memcpy(mu, mw, sizeof(double) * m);
        }
    }
    fitws_free(&f);
    dr_free(bid);
    dr_free(mw);
    return status;
}

/* Content detection: see dynrough.h. */
#define CLIFF_SLOPE 10.0 /* |d ln G / d ln n| between neighbouring bands beyond any road's */
#define EMPTY_FLOOR 1e-12 /* band variance per octave below this share of the largest */

int dr_psd_content(const double *n, const double *G, size_t m, double dn, int window,
                   int fraction, double n0, double keff, double bincorr, double tol,
                   size_t *first, size_t *last)
{
    if (!(keff > 0.0) || !(bincorr >= 1.0) || !(tol > 0.0) || !isfinite(keff) ||
        !isfinite(bincorr) || !isfinite(tol) || !(n0 > 0.0) || !isfinite(n0))
        return DR_ERR_ARG;
    if (m < 1)
        return DR_ERR_SIZE;
    int status = check_bins(n, G, m, dn, fraction);
    if (status)
        return status;
    long *bid = dr_malloc(sizeof(long) * m);
    size_t *b0 = dr_malloc(sizeof(size_t) * (m + 1)); /* first bin of each band */
    double *gb = dr_malloc(sizeof(double) * m), *nbar = dr_malloc(sizeof(double) * m);
    double *mu = dr_malloc(sizeof(double) * m);
    fitws f;
    status = fitws_alloc(&f, m);
    if (!bid || !b0 || !gb || !nbar || !mu)
        status = DR_ERR_NOMEM;
    if (status)
        goto done;
    size_t nbands = 0;
    for (size_t i = 0; i < m; i++) {
        bid[i] = band_index(n[i], fraction);
        if (i == 0 || bid[i] != bid[i - 1])
            b0[nbands++] = i;
    }
    b0[nbands] = m;
    double peak = 0.0;
    for (size_t b = 0; b < nbands; b++) {
        double a = 0.0, s = 0.0;
        for (size_t i = b0[b]; i < b0[b + 1]; i++) {
            a += G[i];
            s += n[i];
        }
        const double cnt = (double)(b0[b + 1] - b0[b]);
        gb[b] = a / cnt;
        nbar[b] = s / cnt;
        if (gb[b] * nbar[b] > peak)
            peak = gb[b] * nbar[b];
    }
    /* runs of present bands without a cliff between neighbours; keep the longest */
    size_t best_lo = 0, best_hi = 0, best_len = 0, lo = 0;
    int in_run = 0;
    for (size_t b = 0; b <= nbands; b++) {
        int present = b < nbands && gb[b] > 0.0 && gb[b] * nbar[b] >= EMPTY_FLOOR * peak;
        int cliff = 0;
        if (present && in_run && b > 0) {
            const double s = -log(gb[b] / gb[b - 1]) / log(nbar[b] / nbar[b - 1]);
            cliff = fabs(s) > CLIFF_SLOPE;
        }
        if (in_run && (!present || cliff)) {
            if (b - lo > best_len) {
                best_len = b - lo;
                best_lo = lo;
                best_hi = b - 1;
            }
            in_run = 0;
        }
        if (present && !in_run) {
            in_run = 1;
            lo = b;
        }
    }
    if (best_len == 0) {
        status = DR_ERR_SIZE; /* no band with content */
        goto done;
    }
    /* trim end bands that depart from the law fitted to the run */
    const size_t min_bands = (size_t)(2 * fraction) > 3 ? (size_t)(2 * fraction) : 3;
    const int hann = window == DR_WINDOW_HANN;
    size_t bl = best_lo, bh = best_hi;
    for (;;) {
        if (bh - bl + 1 <= min_bands)
            break;
        const size_t i0 = b0[bl], cnt = b0[bh + 1] - i0;
        /* a kink at n0 if the run has bands on both sides of it, else one slope */
        double nd = n0;
        int mode = DR_FIT_TWO_SLOPE;
        if (!(n[i0] < nd && n[i0 + cnt - 1] > nd)) {
            nd = sqrt(n[i0] * n[i0 + cnt - 1]);
            mode = DR_FIT_ONE_SLOPE;
        }
        fitws_fill(&f, n, G, bid, i0, cnt, dn, hann, nd, mode, 0.0);
        double beta[3];
        if (fit_core(&f, beta) != DR_OK)
            break; /* keep the run as it is; the caller's fit reports the problem */
        model_values(&f, beta, mu);
        double dev[2];
        const size_t ends[2] = {bl, bh};
        for (int e = 0; e < 2; e++) {
            const size_t b = ends[e];
            double a = 0.0;
            for (size_t i = b0[b]; i < b0[b + 1]; i++)
                a += mu[i - i0];
            const double cntb = (double)(b0[b + 1] - b0[b]);
            const double rho = gb[b] / (a / cntb);
            const double sig = sqrt(bincorr / (cntb * keff)); /* relative sd of the band mean */
            const double thr = fmax(log1p(tol), 3.0 * sig);
            dev[e] = rho > 0.0 ? fabs(log(rho)) / thr : INFINITY;
        }
        if (dev[0] <= 1.0 && dev[1] <= 1.0)
            break;
        /* drop the worse end, keeping a band on each side of n0 for the kink */
        size_t below = 0, above = 0;
        for (size_t b = bl; b <= bh; b++) {
            below += nbar[b] < n0;
            above += nbar[b] > n0;
        }
        const int can_hi = dev[1] > 1.0 && (mode != DR_FIT_TWO_SLOPE || !(nbar[bh] > n0) || above > 1);
        const int can_lo = dev[0] > 1.0 && (mode != DR_FIT_TWO_SLOPE || !(nbar[bl] < n0) || below > 1);
        if (!can_hi && !can_lo)
            break;
        const int drop_hi = can_hi && (!can_lo || dev[1] >= dev[0]);
        if (drop_hi)
            bh--;
        else
            bl++;
    }
    *first = b0[bl];
    *last = b0[bh + 1] - 1;
done:
    fitws_free(&f);
    dr_free(bid);
    dr_free(b0);
    dr_free(gb);
    dr_free(nbar);
    dr_free(mu);
    return status;
}
