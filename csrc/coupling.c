/* coupling.c -- dynamic road roughness: the vehicle riding on the deflecting road.
 *
 * Infinite beam: the closed-form transfer rows Zd/Z0, F_dyn/Z0, W/Z0 from the tyre-force
 * FRF and the moving receptance (applied to a road by dr_fft_filter_many).
 * Simply supported span: quarter car and beam modes integrated together as one linear
 * time-varying system (exact modal steps, trapezoidal vehicle, contact force eliminated
 * per step).
 * Conventions: physics.md sections 1, 3, 4, 5 (z up positive, w down positive,
 * F compressive positive, e^{+i w t}). */
#include <math.h>
#include <string.h>

#include "dynrough.h"
#include "internal.h"

int dr_coupling_transfer(const double complex *T, const double complex *H, size_t nb,
                         int order, double complex *rows)
{
    if (nb < 1)
        return DR_ERR_SIZE;
    if (order != DR_COUPLING_TWO_WAY && order != DR_COUPLING_ONE_WAY)
        return DR_ERR_ARG;
    for (size_t k = 0; k < nb; k++) {
        if (!isfinite(creal(T[k])) || !isfinite(cimag(T[k])) || !isfinite(creal(H[k])) ||
            !isfinite(cimag(H[k])))
            return DR_ERR_NONFINITE;
    }
    double complex *zd = rows, *fd = rows + nb, *wr = rows + 2 * nb;
    for (size_t k = 0; k < nb; k++) {
        const double complex th = T[k] * H[k];
        if (order == DR_COUPLING_ONE_WAY) {
            zd[k] = 1.0 - th;
            fd[k] = T[k];
            wr[k] = th;
            continue;
        }
        const double complex den = 1.0 + th;
        if (cabs(den) == 0.0)
            return DR_ERR_SINGULAR;
        const double complex r = 1.0 / den;
        zd[k] = r;
        fd[k] = T[k] * r;
        /* W/Z0 = T H/(1 + T H) = 1 - 1/(1 + T H); written as th * r so that small T H keeps
         * its relative accuracy (1 - r would cancel) */
        wr[k] = th * r;
    }
    return DR_OK;
}

static int beam_ok(const double beam[4])
{
    return isfinite(beam[0]) && isfinite(beam[1]) && isfinite(beam[2]) && isfinite(beam[3]) &&
           beam[0] > 0.0 && beam[1] > 0.0 && beam[2] >= 0.0 && beam[3] >= 0.0;
}

static int car_ok(const double car[6])
{
    for (int i = 0; i < 6; i++)
        if (!isfinite(car[i]))
            return 0;
    return car[0] > 0.0 && car[1] > 0.0 && car[2] >= 0.0 && car[3] >= 0.0 && car[4] > 0.0 &&
           car[5] >= 0.0;
}

int dr_coupled_span_modes(const double beam[4], double L, double tol, size_t max_modes,
                          size_t *modes)
{
    if (!modes || !beam_ok(beam) || !(L > 0.0) || !isfinite(L) || !(tol > 0.0) || !(tol < 1.0) ||
        max_modes < 1)
        return DR_ERR_ARG;
    const double EI = beam[0], K = beam[2];
    /* tail bound: sum_{n>N} 1/(EI k_n^4) <= (L/pi)^4/(EI) * 1/(3 N^3)  (integral bound of
     * sum n^-4), times the 1/L of the span mean */
    const double tail0 = pow(L / DR_PI, 4) / (EI * L * 3.0);
    double sum = 0.0;
    for (size_t N = 1; N <= max_modes; N++) {
        const double k = (double)N * DR_PI / L;
        sum += 1.0 / (L * (EI * k * k * k * k + K));
        const double tail = tail0 / ((double)N * (double)N * (double)N);
        if (tail <= tol * sum) {
            *modes = N;
            return DR_OK;
        }
    }
    *modes = max_modes;
    return DR_WARN_TRUNCATED;
}

/* Solve the 4x4 system A X = B (B 4 x nc, row-major, overwritten by X) by Gaussian
 * elimination with partial pivoting; A is overwritten.  Returns 0, or -1 if singular. */
static int solve4(double A[4][4], double *B, int nc)
{
    for (int c = 0; c < 4; c++) {
        int p = c;
        for (int r = c + 1; r < 4; r++)
            if (fabs(A[r][c]) > fabs(A[p][c]))
                p = r;
        if (A[p][c] == 0.0)
            return -1;
        if (p != c) {
            for (int j = 0; j < 4; j++) {
                double t = A[c][j];
                A[c][j] = A[p][j];
                A[p][j] = t;
            }
            for (int j = 0; j < nc; j++) {
                double t = B[c * nc + j];
                B[c * nc + j] = B[p * nc + j];
                B[p * nc + j] = t;
            }
        }
        for (int r = c + 1; r < 4; r++) {
            const double f = A[r][c] / A[c][c];
            for (int j = c; j < 4; j++)
                A[r][j] -= f * A[c][j];
            for (int j = 0; j < nc; j++)
                B[r * nc + j] -= f * B[c * nc + j];
        }
    }
    for (int c = 3; c >= 0; c--) {
        for (int j = 0; j < nc; j++) {
            double s = B[c * nc + j];
            for (int k = c + 1; k < 4; k++)
                s -= A[c][k] * B[k * nc + j];
            B[c * nc + j] = s / A[c][c];
        }
    }
    return 0;
}

/* Exact step of one mode q'' + c q' + w2 q = f(t), f linear over the step h:
 * [q1, p1] = Phi [q0, p0] + (g0q, g0p) f0 + (g1q, g1p) f1.
 * Moderate w h (or heavy damping): exp of the augmented 4x4
 *   h [[0, 1, 0, 0], [-w2, -c, 1, 0], [0, 0, 0, 1], [0, 0, 0, 0]] = [[Phi, Ga, Gb], [0, 1, h], [0, 0, 1]],
 *   Ga = int e^{A(h-s)} b ds, Gb = int e^{A(h-s)} b s ds, g0 = Ga - Gb/h, g1 = Gb/h.
 * Stiff underdamped modes (w h > 2): Phi in closed form, Ga = A^{-1} (Phi - I) b and
 * Gb = A^{-1} (Ga - h b) (no cancellation there, and no long chain of squarings, whose
 * rounding grows like w h eps). */
static void mode_step(double w2, double c, double h, double *f11, double *f12, double *f21,
                      double *f22, double *g0q, double *g0p, double *g1q, double *g1p)
{
    double gaq, gap, gbq, gbp;
    if (w2 * h * h > 4.0 && 4.0 * w2 > 1.21 * c * c) {
        const double wd = sqrt(w2 - 0.25 * c * c), e = exp(-0.5 * c * h);
        const double C = cos(wd * h), S = sin(wd * h) / wd;
        *f11 = e * (C + 0.5 * c * S);
        *f12 = e * S;
        *f21 = -w2 * e * S;
        *f22 = e * (C - 0.5 * c * S);
        gaq = (1.0 - *f22 - c * *f12) / w2;
        gap = *f12;
        gbq = (h - gap - c * gaq) / w2;
        gbp = gaq;
    } else {
        const double M[16] = {0, h, 0, 0, -w2 * h, -c * h, h, 0, 0, 0, 0, h, 0, 0, 0, 0};
        double Ex[16];
        dr_expm(M, 4, Ex); /* the vehicle's Pade-13 exponential; n = 4 cannot fail */
        *f11 = Ex[0];
        *f12 = Ex[1];
        *f21 = Ex[4];
        *f22 = Ex[5];
        gaq = Ex[2];
        gap = Ex[6];
        gbq = Ex[3];
        gbp = Ex[7];
    }
    *g0q = gaq - gbq / h;
    *g0p = gap - gbp / h;
    *g1q = gbq / h;
    *g1p = gbp / h;
}

int dr_coupled_span(const double car[6], const double beam[4], double L, double xs,
                    double speed, double g, const double *z0, size_t n, double dx,
                    size_t modes, double ppc, double *zd, double *w, double *force,
                    double *zs, double *zt, size_t *nsub_out)
{
    if (!car || !beam || !car_ok(car) || !beam_ok(beam) || !(L > 0.0) || !isfinite(L) ||
        !(xs >= 0.0) || !isfinite(xs) || !(speed > 0.0) || !isfinite(speed) || !(g >= 0.0) ||
        !isfinite(g) || !(dx > 0.0) || !isfinite(dx) || !(ppc >= 4.0) || !isfinite(ppc))
        return DR_ERR_ARG;
    if (n < 2 || modes > 10000000)
        return DR_ERR_SIZE;
    if (!z0 || !zd || !w || !force || !zs || !zt)
        return DR_ERR_ARG;
    if (!dr_all_finite(z0, n))
        return DR_ERR_NONFINITE;

    const double Ms = car[0], Mt = car[1], Ks = car[2], Cs = car[3], Kt = car[4], Ct = car[5];
    const double EI = beam[0], mb = beam[1], K = beam[2], C = beam[3];
    const double v = speed, W = (Ms + Mt) * g, c = C / mb;
    const size_t N = modes;

    /* sub-step size from the fastest resolved frequency or rate */
    double wref = sqrt((Ks + Kt) / Mt);
    wref = fmax(wref, sqrt(Ks / Ms));
    wref = fmax(wref, (Cs + Ct) / Mt);
    wref = fmax(wref, Cs / Ms);
    if (N > 0) {
        const double k1 = DR_PI / L, kN = (double)N * DR_PI / L;
        wref = fmax(wref, sqrt((EI * k1 * k1 * k1 * k1 + K) / mb));
        wref = fmax(wref, kN * v);
        wref = fmax(wref, c);
    }
    const double dts = dx / v;
    const double nsd = ceil(dts * wref * ppc / (2.0 * DR_PI) - 1e-9);
    if (!(nsd <= 1e7))
        return DR_ERR_ARG; /* more than 10^7 sub-steps per sample: parameters out of range */
    const size_t nsub = nsd < 1.0 ? 1 : (size_t)nsd;
    const double h = dts / (double)nsub; /* [s] */
    if (nsub_out)
        *nsub_out = nsub;

    /* vehicle block (suspension only; tyre force enters as an input on the wheel):
     * y' = A y + e4 (F - W)/Mt,  y = [zs, zt, vs, vt] */
    double A[4][4] = {{0, 0, 1, 0},
                      {0, 0, 0, 1},
                      {-Ks / Ms, Ks / Ms, -Cs / Ms, Cs / Ms},
                      {Ks / Mt, -Ks / Mt, Cs / Mt, -Cs / Mt}};
    double E[4][4], B[4 * 5];
    for (int i = 0; i < 4; i++) {
        for (int j = 0; j < 4; j++) {
            E[i][j] = (i == j) - 0.5 * h * A[i][j];
            B[i * 5 + j] = (i == j) + 0.5 * h * A[i][j];
        }
        B[i * 5 + 4] = (i == 3) ? 0.5 * h / Mt : 0.0;
    }
    if (solve4(E, B, 5))
        return DR_ERR_SINGULAR;
    double M1[4][4], me[4];
    for (int i = 0; i < 4; i++) {
        for (int j = 0; j < 4; j++)
            M1[i][j] = B[i * 5 + j];
        me[i] = B[i * 5 + 4];
    }

    /* scratch: per mode q, p, the last modal load factor u = (2/(mL)) phi, k_n, and the
     * exact step of the mode for a modal load f linear over the step (first-order hold,
     * mode_step: any damping including overdamped modes, no stability limit, the free
     * vibration of every mode exact) */
    double *buf = NULL;
    if (N > 0) {
        buf = dr_malloc(12 * N * sizeof(double));
        if (!buf)
            return DR_ERR_NOMEM;
    }
    double *q = buf, *p = buf + N, *u = buf + 2 * N, *kn = buf + 3 * N;
    double *f11 = buf + 4 * N, *f12 = buf + 5 * N, *f21 = buf + 6 * N, *f22 = buf + 7 * N;
    double *g0q = buf + 8 * N, *g0p = buf + 9 * N, *g1q = buf + 10 * N, *g1p = buf + 11 * N;
    for (size_t j = 0; j < N; j++) {
        const double k = (double)(j + 1) * DR_PI / L;
        const double w2 = (EI * k * k * k * k + K) / mb;
        mode_step(w2, c, h, &f11[j], &f12[j], &f21[j], &f22[j], &g0q[j], &g0p[j], &g1q[j],
                  &g1p[j]);
        kn[j] = k;
        q[j] = p[j] = u[j] = 0.0;
    }
    const double uscale = 2.0 / (mb * L);

    double y[4] = {z0[0], z0[0], 0.0, 0.0};
    int status = DR_OK, beam_live = 0;
    /* force at the start of the current sub-step, with the slope of the current interval:
     * at rest on the first sample, w = 0, so F = W + Ct v z0_x */
    double F0 = W, slope_prev = 0.0;

    zs[0] = y[0];
    zt[0] = y[1];
    w[0] = 0.0;
    zd[0] = z0[0];
    force[0] = W + Ct * v * (z0[1] - z0[0]) / dx;

    for (size_t i = 0; i + 1 < n; i++) {
        const double slope = (z0[i + 1] - z0[i]) / dx;
        /* the state is continuous across a sample; only the Ct z0_x part of F jumps */
        F0 += Ct * v * (slope - slope_prev);
        slope_prev = slope;
        for (size_t sub = 1; sub <= nsub; sub++) {
            const double frac = (double)sub / (double)nsub;
            const double x1 = ((double)i + frac) * dx; /* position at the end of the step */
            const double z1 = z0[i] + frac * (z0[i + 1] - z0[i]);
            const double s1pos = x1 - xs;
            const int on1 = (N > 0) && s1pos >= 0.0 && s1pos <= L;
            const int modes_active = N > 0 && (on1 || beam_live) && (x1 - h * v - xs) <= L;
            /* vehicle predictor with F1 = W (the F1 - W part added after the solve) */
            double ys[4];
            for (int r = 0; r < 4; r++)
                ys[r] = M1[r][0] * y[0] + M1[r][1] * y[1] + M1[r][2] * y[2] + M1[r][3] * y[3] +
                        me[r] * (F0 - W);
            /* contact equation F1 - W = num + den_part * (F1 - W) */
            double num = Kt * (z1 - ys[1]) + Ct * (v * slope - ys[3]);
            double dsum = Kt * me[1] + Ct * me[3];
            double c1 = 1.0, sn1 = 0.0;
            if (modes_active) {
                const double th = DR_PI * s1pos / L;
                c1 = cos(th);
                sn1 = sin(th);
                double sn = sn1, cn = c1;
                for (size_t j = 0; j < N; j++) {
                    const double u1 = on1 ? uscale * sn : 0.0;
                    /* predictor with F1 = W */
                    const double f0 = u[j] * F0, f1 = u1 * W;
                    const double qs = f11[j] * q[j] + f12[j] * p[j] + g0q[j] * f0 + g1q[j] * f1;
                    const double ps = f21[j] * q[j] + f22[j] * p[j] + g0p[j] * f0 + g1p[j] * f1;
                    const double dq = g1q[j] * u1, dp = g1p[j] * u1;
                    p[j] = ps;
                    q[j] = qs;
                    u[j] = u1;
                    if (on1) {
                        const double a_q = Kt * sn + Ct * v * kn[j] * cn, a_p = Ct * sn;
                        num -= a_q * qs + a_p * ps;
                        dsum += a_q * dq + a_p * dp;
                    }
                    const double t = sn * c1 + cn * sn1;
                    cn = cn * c1 - sn * sn1;
                    sn = t;
                }
                beam_live = 1;
            }
            const double dden = 1.0 + dsum;
            if (!(fabs(dden) > 1e-12)) {
                status = DR_ERR_SINGULAR;
                goto done;
            }
            const double Fd = num / dden; /* F1 - W */
            for (int r = 0; r < 4; r++)
                y[r] = ys[r] + me[r] * Fd;
            if (modes_active && on1) {
                for (size_t j = 0; j < N; j++) {
                    p[j] += g1p[j] * u[j] * Fd;
                    q[j] += g1q[j] * u[j] * Fd;
                }
            }
            F0 = W + Fd;
            if (sub == nsub) {
                /* outputs at sample i + 1 */
                double wsum = 0.0, rate = 0.0;
                if (modes_active && on1) {
                    double sn = sn1, cn = c1;
                    for (size_t j = 0; j < N; j++) {
                        wsum += q[j] * sn;
                        rate += p[j] * sn + v * kn[j] * q[j] * cn;
                        const double t = sn * c1 + cn * sn1;
                        cn = cn * c1 - sn * sn1;
                        sn = t;
                    }
                }
                const double slope_out =
                    (i + 2 < n) ? 0.5 * (slope + (z0[i + 2] - z0[i + 1]) / dx) : slope;
                const size_t o = i + 1;
                w[o] = wsum;
                zd[o] = z0[o] - wsum;
                zs[o] = y[0];
                zt[o] = y[1];
                force[o] = W + Kt * (zd[o] - y[1]) + Ct * (v * slope_out - rate - y[3]);
            }
        }
        if (beam_live && (double)(i + 1) * dx - xs > L)
            beam_live = 0; /* the load has left the span: free vibration no longer felt */
    }
    for (size_t i = 0; i < n; i++)
        if (force[i] < 0.0) {
            status = DR_WARN_LIFTOFF;
            break;
        }
done:
    dr_free(buf);
    return status;
}
