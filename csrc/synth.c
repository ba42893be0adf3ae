/* synth.c -- random-phase harmonic superposition (physics.md section 2) by one
 * inverse real FFT, with a documented, portable phase generator.
 *
 * Phases: xoshiro256** (Blackman & Vigna 2018), its 256-bit state seeded by four
 * successive outputs of splitmix64(seed).  The k-th output (k = 1, 2, ...) gives
 * phi_k = 2 pi (u >> 11) 2^-53, a uniform double on [0, 2 pi).  Integer arithmetic
 * only, so the phases are bit-identical on every platform; the phase of harmonic k
 * does not depend on N's other harmonics, on the target G, or on an n range. */
#include <limits.h>
#include <math.h>
#include <stdint.h>
#include <string.h>

#include "dynrough.h"
#include "internal.h"

static uint64_t splitmix64(uint64_t *x)
{
    uint64_t z = (*x += 0x9e3779b97f4a7c15ULL);
    z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ULL;
    z = (z ^ (z >> 27)) * 0x94d049bb133111ebULL;
    return z ^ (z >> 31);
}

static inline uint64_t rotl(uint64_t x, int k) { return (x << k) | (x >> (64 - k)); }

typedef struct { uint64_t s[4]; } xoshiro;

static void xoshiro_seed(xoshiro *g, uint64_t seed)
{
    uint64_t x = seed;
    for (int i = 0; i < 4; i++)
        g->s[i] = splitmix64(&x);
}

static inline uint64_t xoshiro_next(xoshiro *g)
{
    uint64_t *s = g->s;
    const uint64_t result = rotl(s[1] * 5, 7) * 9;
    const uint64_t t = s[1] << 17;
    s[2] ^= s[0];
    s[3] ^= s[1];
    s[1] ^= s[2];
    s[0] ^= s[3];
    s[2] ^= t;
    s[3] = rotl(s[3], 45);
    return result;
}

static inline double next_phase(xoshiro *g)
{
    return (2.0 * DR_PI) * ((double)(xoshiro_next(g) >> 11) * 0x1.0p-53);
}

int dr_random_phases(unsigned long long seed, size_t m, double *phi)
{
    xoshiro g;
    xoshiro_seed(&g, (uint64_t)seed);
    for (size_t k = 0; k < m; k++)
        phi[k] = next_phase(&g);
    return DR_OK;
}

int dr_synth_size(size_t N, size_t *m)
{
    if (N < 2 || N > (size_t)INT_MAX)
        return DR_ERR_SIZE;
    *m = N / 2 + 1;
    return DR_OK;
}

int dr_synthesize(const double *G, size_t m, size_t N, double dx, unsigned long long seed, double *z)
{
    size_t mm;
    int status = dr_synth_size(N, &mm);
    if (status)
        return status;
    if (m != mm)
        return DR_ERR_SIZE;
    if (!(dx > 0.0) || !isfinite(dx))
        return DR_ERR_ARG;
    if (!dr_all_finite(G, m))
        return DR_ERR_NONFINITE;
    for (size_t k = 0; k < m; k++)
        if (G[k] < 0.0)
            return DR_ERR_ARG;

    fftw_complex *X = dr_malloc(sizeof(fftw_complex) * m);
    double *out = dr_malloc(sizeof(double) * N);
    fftw_plan plan = NULL;
    if (!X || !out) {
        status = DR_ERR_NOMEM;
        goto done;
    }
    if (!(plan = dr_fft_acquire(DR_FFT_C2R, N))) {
        status = DR_ERR_FFTW;
        goto done;
    }
    /* z_j = sum_k A_k cos(2 pi k j / N + phi_k) = X_0 + 2 Re sum_{0<k<N/2} X_k e^{2 pi i jk/N}
     * (+ X_{N/2} (-1)^j for even N), which is FFTW's unnormalised c2r, with
     * X_k = (A_k / 2) e^{i phi_k}, A_k = sqrt(2 G_k dn), dn = 1/(N dx); the Nyquist
     * term of even N is real: X_{N/2} = A cos(phi). */
    const double dn = 1.0 / ((double)N * dx);
    xoshiro g;
    xoshiro_seed(&g, (uint64_t)seed);
    X[0] = 0.0;
    for (size_t k = 1; k < m; k++) {
        const double phi = next_phase(&g); /* drawn for every k, so phases ignore G */
        const double half = 0.5 * sqrt(2.0 * G[k] * dn);
        X[k] = CMPLX(half * cos(phi), half * sin(phi));
    }
    if (N % 2 == 0)
        X[m - 1] = 2.0 * creal(X[m - 1]);
    fftw_execute_dft_c2r(plan, X, out);
    memcpy(z, out, sizeof(double) * N);
    status = DR_OK;
done:
    dr_fft_release(plan);
    dr_free(X);
    dr_free(out);
    return status;
}
