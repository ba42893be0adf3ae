/* test_beam_foh.c -- the sampled (first-order-hold) moving receptance against a brute-force
 * alias sum of exact receptances, and the causality of its kernel. */
#include <complex.h>
#include <math.h>
#include <stdlib.h>

#include "check.h"
#include "dynrough.h"
#include "../internal.h"

typedef struct {
    double EI, m, K, zeta, alpha, dt;
} beam_case;

/* reference: sum over |m| <= M of exact H(W + m Ws) sinc^2((W + m Ws) dt/2); the omitted
 * tail is below ~ (|H(Ws)|/|H(0)|) (2/pi^2) M^-5/2 / 2.5 ~ 1e-10 relative for M = 2000 */
static double complex brute(const beam_case *b, double C, double v, double W)
{
    const int M = 2000;
    const double Ws = 2.0 * DR_PI / b->dt;
    double *om = malloc((2 * M + 1) * sizeof(double));
    double complex *H = malloc((2 * M + 1) * sizeof(double complex));
    for (int j = -M; j <= M; j++)
        om[j + M] = W + j * Ws;
    dr_beam_receptance(b->EI, b->m, b->K, C, v, om, 2 * M + 1, H);
    double complex s = 0.0;
    for (int j = 2 * M; j >= 0; j--) { /* smallest terms first */
        const double th = 0.5 * om[j] * b->dt, sn = th == 0.0 ? 1.0 : sin(th) / th;
        s += H[j] * sn * sn;
    }
    free(om);
    free(H);
    return s;
}

static void check_case(const beam_case *b, size_t P)
{
    const double C = 2.0 * b->zeta * sqrt(b->K * b->m);
    const double v = b->alpha * dr_beam_critical_speed(b->EI, b->m, b->K);
    const size_t nb = P / 2 + 1;
    double complex *Hd = malloc(nb * sizeof(double complex));
    int st = dr_beam_receptance_foh(b->EI, b->m, b->K, C, v, b->dt, P, Hd);
    CHECK(st == DR_OK || st == DR_WARN_CRITICAL);
    double hmax = 0.0;
    for (size_t k = 0; k < nb; k++)
        hmax = fmax(hmax, cabs(Hd[k]));
    /* DC: every alias but m = 0 has sinc = 0, so Hd(0) = H(0) exactly */
    double z = 0.0;
    double complex H0;
    dr_beam_receptance(b->EI, b->m, b->K, C, v, &z, 1, &H0);
    CHECK_CLOSE(creal(Hd[0]), creal(H0), 1e-9, 0.0);
    /* 40 bins spread over the band, Nyquist included: the table interpolation (4-point
     * Lagrange, h^4 error at sigma/32 and 1/64 relative steps) and the far-alias
     * interpolation and tail keep the error near 1e-7 of max |Hd|; allow 1e-6 */
    double worst = 0.0;
    for (int t = 0; t <= 40; t++) {
        const size_t k = (size_t)((double)t / 40.0 * (double)(nb - 1));
        const double W = 2.0 * DR_PI * (double)k / ((double)P * b->dt);
        worst = fmax(worst, cabs(Hd[k] - brute(b, C, v, W)) / hmax);
    }
    if (getenv("FOH_VERBOSE") || !(worst <= 1e-6))
        fprintf(stderr, "case EI %g zeta %g alpha %g dt %g P %zu: worst %.3g\n", b->EI, b->zeta,
                b->alpha, b->dt, P, worst);
    CHECK(worst <= 1e-6);
    free(Hd);
}

/* The inverse DFT of Hd is the kernel c_i = int h(s) Lambda(s/dt - i) ds, causal: its taps at
 * negative i (the end of the period) vanish, up to the alias-sum error (~1e-7). */
static void check_causal(const beam_case *b)
{
    const double C = 2.0 * b->zeta * sqrt(b->K * b->m);
    const double v = b->alpha * dr_beam_critical_speed(b->EI, b->m, b->K);
    const double sig = dr_beam_decay_rate(b->m, b->K, C);
    size_t P = dr_fft_good_size((size_t)(2.0 * 25.0 / (sig * b->dt)));
    if (P % 2)
        P++;
    const size_t nb = P / 2 + 1;
    double complex *Hd = dr_malloc(nb * sizeof(double complex));
    double *c = dr_malloc(P * sizeof(double));
    CHECK(dr_beam_receptance_foh(b->EI, b->m, b->K, C, v, b->dt, P, Hd) >= 0);
    fftw_plan inv = dr_fft_acquire(DR_FFT_C2R, P);
    fftw_execute_dft_c2r(inv, Hd, c);
    dr_fft_release(inv);
    double cmax = 0.0, acaus = 0.0, sum = 0.0;
    for (size_t i = 0; i < P / 2; i++) {
        cmax = fmax(cmax, fabs(c[i]));
        sum += c[i];
    }
    for (size_t i = P - P / 4; i < P; i++)
        acaus = fmax(acaus, fabs(c[i]));
    if (getenv("FOH_VERBOSE") || !(acaus <= 1e-6 * cmax))
        fprintf(stderr, "acausal %.3g of max (zeta %g alpha %g dt %g)\n", acaus / cmax, b->zeta,
                b->alpha, b->dt);
    CHECK(acaus <= 1e-6 * cmax);
    dr_free(Hd);
    dr_free(c);
}

int main(void)
{
    const beam_case cases[] = {
        {2.43e6, 432.0, 4.0e7, 0.2, 0.093, 2.5e-3},     /* asphalt preset, 20 m/s, dx 0.05 */
        {3.90625e7, 600.0, 5.0e7, 0.1, 0.078, 1e-3},    /* concrete, 30 m/s */
        {3.90625e7, 600.0, 5.0e7, 0.1, 0.078, 0.0125},  /* coarse: Ws below 3 omega0 */
        {1.0e8, 800.0, 1.0e8, 0.05, 0.9, 5e-4},         /* held out: light damping, near critical */
        {2.43e6, 432.0, 4.0e7, 1.5, 0.3, 2e-3},         /* overdamped foundation */
        {5.0e6, 300.0, 2.0e7, 0.3, 1.4, 1e-3},          /* above the critical speed */
        {2.43e6, 432.0, 4.0e7, 0.2, 0.0, 2.5e-3},       /* standing load */
    };
    for (size_t i = 0; i < sizeof cases / sizeof cases[0]; i++) {
        check_case(&cases[i], 1024);
        check_case(&cases[i], 1001);
        check_causal(&cases[i]);
    }
    /* errors */
    double complex h[3];
    CHECK_STATUS(dr_beam_receptance_foh(1e6, 400, 4e7, 0.0, 10.0, 1e-3, 4, h), DR_ERR_REALROOT);
    CHECK_STATUS(dr_beam_receptance_foh(1e6, 400, 4e7, 1e4, 10.0, 0.0, 4, h), DR_ERR_ARG);
    CHECK_STATUS(dr_beam_receptance_foh(1e6, 400, 4e7, 1e4, 10.0, 1e-3, 1, h), DR_ERR_SIZE);
    /* a step of 5e4 s (dx = 1000 km at 20 m/s): the beam's features alias ~1e7 times
     * per bin -- refused before the sum (it ran for minutes), also a 1e300 s step */
    size_t nex = 0;
    CHECK_STATUS(dr_beam_foh_size(2.43e6, 432, 4e7, 5.26e4, 20.0, 5e4, &nex), DR_ERR_SIZE);
    CHECK_STATUS(dr_beam_foh_size(2.43e6, 432, 4e7, 5.26e4, 20.0, 1e300, &nex), DR_ERR_SIZE);
    CHECK_STATUS(dr_beam_receptance_foh(2.43e6, 432, 4e7, 5.26e4, 20.0, 5e4, 4, h), DR_ERR_SIZE);
    CHECK_STATUS(dr_beam_foh_size(2.43e6, 432, 4e7, 5.26e4, 20.0, 2.5e-3, &nex), DR_OK);
    return check_report("test_beam_foh");
}
