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

/* The golden-car recurrence x[i+1] = phi x[i] + p s[i] on the slope states
 * [zs_x, zt_x, zs_x', zt_x'], with rs[i] = |e x[i+1]|, e = [1, -1, 0, 0].
 * The 4x4 recurrence is latency-bound one step at a time; blocks of four steps
 * take x[i+4] = phi^4 x[i] + sum_j phi^(3-j) p s[i+j] directly (one dependency
 * link per four steps) and the four outputs from x[i] off the chain:
 * e x[i+j] = (e phi^j) x[i] + sum_{m<j} (e phi^(j-1-m) p) s[i+m]. */
typedef struct {
    double phi[16], p[4];          /* one step */
    double p4[16], q[4][4];        /* four steps: phi^4 and phi^(3-j) p */
    double e[4][4], h[4];          /* e phi^(j+1), e phi^j p */
} iri_model;

static void mat4_mul(const double *a, const double *b, double *c)
{
    for (int i = 0; i < 4; i++)
        for (int j = 0; j < 4; j++) {
            double s = 0.0;
            for (int k = 0; k < 4; k++)
                s += a[i * 4 + k] * b[k * 4 + j];
            c[i * 4 + j] = s;
        }
}

static void mat4_vec(const double *a, const double *x, double *y)
{
    for (int i = 0; i < 4; i++)
        y[i] = a[i * 4] * x[0] + a[i * 4 + 1] * x[1] + a[i * 4 + 2] * x[2] + a[i * 4 + 3] * x[3];
}

static void iri_model_init(iri_model *m, const double phi[16], const double p[4])
{
    double pw[4][16]; /* phi^1 .. phi^4 */
    for (int i = 0; i < 16; i++)
        m->phi[i] = pw[0][i] = phi[i];
    for (int i = 0; i < 4; i++)
        m->p[i] = p[i];
    for (int j = 1; j < 4; j++)
        mat4_mul(pw[j - 1], phi, pw[j]);
    for (int i = 0; i < 16; i++)
        m->p4[i] = pw[3][i];
    double v[4][4]; /* phi^j p, j = 0..3 */
    for (int i = 0; i < 4; i++)
        v[0][i] = p[i];
    for (int j = 1; j < 4; j++)
        mat4_vec(phi, v[j - 1], v[j]);
    for (int j = 0; j < 4; j++) {
        for (int i = 0; i < 4; i++) {
            m->q[j][i] = v[3 - j][i];
            m->e[j][i] = pw[j][i] - pw[j][4 + i];
        }
        m->h[j] = v[j][0] - v[j][1];
    }
}

/* Advance x over the steps whose slopes are (y[i+k] - y[i]) * inv_base,
 * i = 0 .. len-1 (y already offset to the first step); return sum rs. */
static double iri_advance(const iri_model *m, double x[4], const double *y, size_t k,
                          double inv_base, size_t len)
{
    double x1 = x[0], x2 = x[1], x3 = x[2], x4 = x[3];
    double acc0 = 0.0, acc1 = 0.0;
    const double *P = m->p4, *e0 = m->e[0], *e1 = m->e[1], *e2 = m->e[2], *e3 = m->e[3];
    const double h0 = m->h[0], h1 = m->h[1], h2 = m->h[2], h3 = m->h[3];
    const double *q0 = m->q[0], *q1 = m->q[1], *q2 = m->q[2], *q3 = m->q[3];
    size_t i = 0;
    for (; i + 4 <= len; i += 4) {
        const double s0 = (y[i + k] - y[i]) * inv_base, s1 = (y[i + 1 + k] - y[i + 1]) * inv_base;
        const double s2 = (y[i + 2 + k] - y[i + 2]) * inv_base, s3 = (y[i + 3 + k] - y[i + 3]) * inv_base;
        const double r1 = (e0[0] * x1 + e0[1] * x2) + (e0[2] * x3 + e0[3] * x4) + h0 * s0;
        const double r2 = (e1[0] * x1 + e1[1] * x2) + (e1[2] * x3 + e1[3] * x4) + (h1 * s0 + h0 * s1);
        const double r3 = (e2[0] * x1 + e2[1] * x2) + (e2[2] * x3 + e2[3] * x4) +
                          (h2 * s0 + h1 * s1 + h0 * s2);
        const double r4 = (e3[0] * x1 + e3[1] * x2) + (e3[2] * x3 + e3[3] * x4) +
                          (h3 * s0 + h2 * s1 + h1 * s2 + h0 * s3);
        acc0 += fabs(r1) + fabs(r2);
        acc1 += fabs(r3) + fabs(r4);
        const double u1 = (q0[0] * s0 + q1[0] * s1) + (q2[0] * s2 + q3[0] * s3);
        const double u2 = (q0[1] * s0 + q1[1] * s1) + (q2[1] * s2 + q3[1] * s3);
        const double u3 = (q0[2] * s0 + q1[2] * s1) + (q2[2] * s2 + q3[2] * s3);
        const double u4 = (q0[3] * s0 + q1[3] * s1) + (q2[3] * s2 + q3[3] * s3);
        const double y1 = (P[0] * x1 + P[1] * x2) + (P[2] * x3 + P[3] * x4) + u1;
        const double y2 = (P[4] * x1 + P[5] * x2) + (P[6] * x3 + P[7] * x4) + u2;
        const double y3 = (P[8] * x1 + P[9] * x2) + (P[10] * x3 + P[11] * x4) + u3;
        const double y4 = (P[12] * x1 + P[13] * x2) + (P[14] * x3 + P[15] * x4) + u4;
        x1 = y1; x2 = y2; x3 = y3; x4 = y4;
    }
    const double *f = m->phi, *p = m->p;
    for (; i < len; i++) {
        const double s = (y[i + k] - y[i]) * inv_base;
        const double y1 = (f[0] * x1 + f[1] * x2) + (f[2] * x3 + f[3] * x4) + p[0] * s;
        const double y2 = (f[4] * x1 + f[5] * x2) + (f[6] * x3 + f[7] * x4) + p[1] * s;
        const double y3 = (f[8] * x1 + f[9] * x2) + (f[10] * x3 + f[11] * x4) + p[2] * s;
        const double y4 = (f[12] * x1 + f[13] * x2) + (f[14] * x3 + f[15] * x4) + p[3] * s;
        x1 = y1; x2 = y2; x3 = y3; x4 = y4;
        acc0 += fabs(x1 - x2);
    }
    x[0] = x1; x[1] = x2; x[2] = x3; x[3] = x4;
    return acc0 + acc1;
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
    if (cum && !dr_all_finite(y, n))
        return DR_ERR_NONFINITE;

    dr_quarter_car car;
    dr_iri_golden_car(&car);
    double phi[16], g1[8];
    int st = dr_qc_discretize(&car, dx / DR_IRI_SPEED, phi, NULL, NULL, g1, NULL);
    if (st)
        return st;
    const double p0 = g1[0], p1 = g1[2], p2 = g1[4], p3 = g1[6];
    const double inv_base = 1.0 / ((double)k * dx);
    double x[4] = {0.0, 0.0, 0.0, 0.0}; /* [zs_x, zt_x, zs_x', zt_x'] */
    x[0] = x[1] = initial_slope(y, n, 0, dx, init_length);

    if (!cum) {
        /* segments only: blocked recurrence */
        const double pv[4] = {p0, p1, p2, p3};
        iri_model m;
        iri_model_init(&m, phi, pv);
        for (size_t sg = 0; sg < nseg; sg++) {
            const size_t i0 = sg * seg_steps;
            const size_t len = i0 + seg_steps <= ns ? seg_steps : ns - i0;
            if (restart && sg > 0) {
                x[0] = x[1] = initial_slope(y, n, i0, dx, init_length);
                x[2] = x[3] = 0.0;
            }
            const double sum = iri_advance(&m, x, y + i0, k, inv_base, len);
            /* every slope of the segment enters its sum (through h0 = e p != 0 and the
             * state), so a NaN or Inf among the samples it uses makes the sum non-finite:
             * this is the finiteness check of those samples, fused into the loop */
            if (!isfinite(sum))
                return DR_ERR_NONFINITE;
            if (iri)
                iri[sg] = 1000.0 * sum / (double)len;
        }
        /* samples used by no segment are checked explicitly */
        const size_t used = (nseg - 1) * seg_steps + ((nseg - 1) * seg_steps + seg_steps <= ns
                                                       ? seg_steps : ns - (nseg - 1) * seg_steps) + k;
        if (used < n && !dr_all_finite(y + used, n - used))
            return DR_ERR_NONFINITE;
        return DR_OK;
    }

    /* with the cumulative output: one step at a time */
    double x1 = x[0], x2 = x[1], x3 = x[2], x4 = x[3];
    double total = 0.0, seg_sum = 0.0;
    size_t seg = 0, in_seg = 0;
    for (size_t i = 0; i < ns; i++) {
        const double s = (y[i + k] - y[i]) * inv_base;
        const double a1 = (phi[0] * x1 + phi[1] * x2) + (phi[2] * x3 + phi[3] * x4) + p0 * s;
        const double a2 = (phi[4] * x1 + phi[5] * x2) + (phi[6] * x3 + phi[7] * x4) + p1 * s;
        const double a3 = (phi[8] * x1 + phi[9] * x2) + (phi[10] * x3 + phi[11] * x4) + p2 * s;
        const double a4 = (phi[12] * x1 + phi[13] * x2) + (phi[14] * x3 + phi[15] * x4) + p3 * s;
        x1 = a1; x2 = a2; x3 = a3; x4 = a4;
        const double rs = fabs(x1 - x2);
        total += rs;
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
        }
    }
    return DR_OK;
}
