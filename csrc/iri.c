/* iri.c -- International Roughness Index (ASTM E1926, Sayers 1986).
 * The golden car of dr_iri_golden_car, discretised exactly by
 * dr_qc_discretize (the slope input is constant over each step, so the
 * zero-order hold on the slope is exact for a profile linear between samples).
 * The simulation runs on slopes: the states are d/dx of [zs, zt, zs', zt'],
 * driven by the profile slope, and IRI = mean |zs_x - zt_x| (physics.md s. 3). */
#include <math.h>

#include "dynrough.h"
#include "internal.h"

void dr_iri_golden_car(dr_quarter_car *car)
{
    car->ms = 1.0;
    car->mt = 0.15;
    car->ks = 63.3;
    car->cs = 6.0;
    car->kt = 653.0;
    car->ct = 0.0;
}

/* Slope (y(x_s + L0) - y(x_s)) / L0 from sample s, L0 = min(init_length, rest of
 * the profile), the end elevation interpolated linearly.  n - s >= 2. */
static double initial_slope(const double *y, size_t n, size_t s, double dx, double init_length)
{
    const double *ys = y + s;
    const size_t m = n - s;
    double l0 = init_length;
    const double span = (double)(m - 1) * dx;
    if (l0 > span)
        l0 = span;
    const double u = l0 / dx;
    size_t i0 = (size_t)floor(u);
    if (i0 >= m - 1)
        i0 = m - 2;
    const double fr = u - (double)i0;
    const double yl = ys[i0] + fr * (ys[i0 + 1] - ys[i0]);
    return (yl - ys[0]) / l0;
}

static size_t base_samples(double dx, double base_length)
{
    if (!(base_length > 0.0))
        return 1;
    const double r = floor(base_length / dx + 0.5);
    return r < 1.0 ? 1 : (size_t)r;
}

size_t dr_iri_nsteps(size_t n, double dx, double base_length)
{
    if (!(dx > 0.0))
        return 0;
    const size_t k = base_samples(dx, base_length);
    return n > k ? n - k : 0;
}

int dr_iri(const double *y, size_t n, double dx, double base_length, double init_length,
           size_t seg_steps, size_t nseg, int restart, double *iri, double *cum)
{
    if (!(dx > 0.0) || !isfinite(dx) || !(base_length >= 0.0) || !isfinite(base_length) ||
        !(init_length > 0.0) || !isfinite(init_length))
        return DR_ERR_ARG;
    if (n < 2)
        return DR_ERR_SIZE;
    const size_t k = base_samples(dx, base_length);
    const size_t ns = dr_iri_nsteps(n, dx, base_length);
    if (ns < 1)
        return DR_ERR_SIZE;
    if (seg_steps == 0) {
        if (nseg != 1)
            return DR_ERR_SIZE;
        seg_steps = ns;
    }
    if (nseg < 1 || (nseg - 1) > (ns - 1) / seg_steps)
        return DR_ERR_SIZE;
    if (!dr_all_finite(y, n))
        return DR_ERR_NONFINITE;

    dr_quarter_car car;
    dr_iri_golden_car(&car);
    double phi[16], g1[8];
    int st = dr_qc_discretize(&car, dx / DR_IRI_SPEED, phi, NULL, NULL, g1, NULL);
    if (st)
        return st;
    const double p0 = g1[0], p1 = g1[2], p2 = g1[4], p3 = g1[6];

    double x1, x2, x3 = 0.0, x4 = 0.0; /* [zs_x, zt_x, zs_x', zt_x'] */
    x1 = x2 = initial_slope(y, n, 0, dx, init_length);
    const double inv_base = 1.0 / ((double)k * dx);
    double total = 0.0, seg_sum = 0.0;
    size_t seg = 0, in_seg = 0;
    for (size_t i = 0; i < ns; i++) {
        const double s = (y[i + k] - y[i]) * inv_base;
        const double a1 = phi[0] * x1 + phi[1] * x2 + phi[2] * x3 + phi[3] * x4 + p0 * s;
        const double a2 = phi[4] * x1 + phi[5] * x2 + phi[6] * x3 + phi[7] * x4 + p1 * s;
        const double a3 = phi[8] * x1 + phi[9] * x2 + phi[10] * x3 + phi[11] * x4 + p2 * s;
        const double a4 = phi[12] * x1 + phi[13] * x2 + phi[14] * x3 + phi[15] * x4 + p3 * s;
        x1 = a1; x2 = a2; x3 = a3; x4 = a4;
        const double rs = fabs(x1 - x2);
        total += rs;
        if (cum)
            cum[i] = 1000.0 * total / (double)(i + 1);
        if (seg < nseg) {
            seg_sum += rs;
            in_seg++;
            if (in_seg == seg_steps || i + 1 == ns) {
                if (iri)
                    iri[seg] = 1000.0 * seg_sum / (double)in_seg;
                seg++;
                seg_sum = 0.0;
                in_seg = 0;
                if (restart && i + 1 < ns) {
                    /* a new, independent run from the next segment's first sample */
                    x1 = x2 = initial_slope(y, n, i + 1, dx, init_length);
                    x3 = x4 = 0.0;
                }
            }
        } else if (!cum) {
            break;
        }
    }
    return DR_OK;
}
