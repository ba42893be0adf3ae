"""Benchmark of the road spectrum kernels (issue 2), one thread:

1. dr.psd vs scipy.signal.welch: 2^23 samples, nperseg 4096, 50 % overlap, Hann,
   constant detrend (asked: >= 6x).
2. dr.psd vs a bare FFTW floor: a small standalone C program (written and built by this
   script with the system compiler against the same libfftw3; it reads the samples from a
   file, times itself with clock_gettime and writes its PSD sums for a check) that does
   only what any Welch must do per segment -- copy times window, one r2c through one
   FFTW_ESTIMATE plan, accumulate |X|^2 -- and nothing else (no detrend, no
   validation, no scaling) (asked: dr.psd within 1.5x of it, i.e. ratio >= 0.67).
3. dr.synthesize of 2^23 points (ISO class C, dx 0.05 m) vs the NumPy irfft way:
   rfftfreq, the model, sqrt(2 G dn), uniform phases from numpy's Generator,
   exp(i phi), irfft (asked: >= 2x).

Timings are the best of 15 (psd) or 7 (synthesis) runs after a warm-up, to see past
the load of a shared machine; the ratios still move with it, so run this on a quiet one.
"""
import os
import pathlib
import subprocess
import sys
import sysconfig
import tempfile

sys.path.insert(0, str(pathlib.Path(__file__).resolve().parent))
from _harness import best_time, compare, report, single_thread_env  # noqa: E402

single_thread_env()

import numpy as np  # noqa: E402
import scipy.signal as ss  # noqa: E402

import dynrough as dr  # noqa: E402

FLOOR_C = r"""
#include <complex.h>
#include <fftw3.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <time.h>
/* usage: floor N L NOVERLAP REPEAT in.bin out.bin -> prints the best time [s] */
static void floor_welch(fftw_plan plan, const double *z, long n, long L, long nov, double *G,
                        double *win, double *buf, fftw_complex *X)
{
    long nb = L / 2 + 1, step = L - nov, nseg = (n - nov) / step;
    for (long k = 0; k < nb; k++)
        G[k] = 0.0;
    for (long s = 0; s < nseg; s++) {
        const double *seg = z + s * step;
        for (long j = 0; j < L; j++)
            buf[j] = seg[j] * win[j];
        fftw_execute_dft_r2c(plan, buf, X);
        for (long k = 0; k < nb; k++)
            G[k] += creal(X[k]) * creal(X[k]) + cimag(X[k]) * cimag(X[k]);
    }
}
int main(int argc, char **argv)
{
    if (argc != 7) return 2;
    long n = atol(argv[1]), L = atol(argv[2]), nov = atol(argv[3]), rep = atol(argv[4]);
    long nb = L / 2 + 1;
    double *z = malloc(sizeof(double) * n), *G = malloc(sizeof(double) * nb);
    FILE *f = fopen(argv[5], "rb");
    if (!f || fread(z, sizeof(double), n, f) != (size_t)n) return 3;
    fclose(f);
    double *win = fftw_malloc(sizeof(double) * L), *buf = fftw_malloc(sizeof(double) * L);
    fftw_complex *X = fftw_malloc(sizeof(fftw_complex) * nb);
    fftw_plan plan = fftw_plan_dft_r2c_1d((int)L, buf, X, FFTW_ESTIMATE); /* planned once */
    for (long j = 0; j < L; j++)
        win[j] = 0.5 - 0.5 * cos(2.0 * 3.14159265358979323846 * j / L);
    floor_welch(plan, z, n, L, nov, G, win, buf, X); /* warm-up */
    double best = 1e300;
    for (long r = 0; r < rep; r++) {
        struct timespec a, b;
        clock_gettime(CLOCK_MONOTONIC, &a);
        floor_welch(plan, z, n, L, nov, G, win, buf, X);
        clock_gettime(CLOCK_MONOTONIC, &b);
        double t = (b.tv_sec - a.tv_sec) + 1e-9 * (b.tv_nsec - a.tv_nsec);
        if (t < best) best = t;
    }
    f = fopen(argv[6], "wb");
    if (!f || fwrite(G, sizeof(double), nb, f) != (size_t)nb) return 4;
    fclose(f);
    printf("%.9f\n", best);
    return 0;
}
"""


def build_floor(tmp):
    src = pathlib.Path(tmp) / "floor.c"
    exe = pathlib.Path(tmp) / "floor"
    src.write_text(FLOOR_C)
    cc = (os.environ.get("CC") or sysconfig.get_config_var("CC") or "cc").split()[0]
    try:
        flags = subprocess.run(["pkg-config", "--cflags", "--libs", "fftw3"], capture_output=True,
                               text=True, check=True).stdout.split()
    except (OSError, subprocess.CalledProcessError):
        flags = ["-lfftw3"]
    subprocess.run([cc, "-O3", str(src), "-o", str(exe)] + flags + ["-lm"], check=True)
    return exe


def main():
    N, L, dx = 2 ** 23, 4096, 0.05
    rng = np.random.default_rng(1)
    z = np.cumsum(rng.standard_normal(N)) * 1e-3
    print(f"dynrough {dr.__version__}, {dr.fftw_version()}, numpy {np.__version__}, "
          f"scipy {__import__('scipy').__version__}; N = 2^23, nperseg {L}, 50 % overlap, Hann")

    ours = lambda: dr.psd(z, dx=dx, nperseg=L, overlap=0.5, window="hann")  # noqa: E731
    theirs = lambda: ss.welch(z, fs=1 / dx, window="hann", nperseg=L, noverlap=L // 2)  # noqa: E731
    # same numbers first (1e-10 is the test's tolerance)
    np.testing.assert_allclose(ours().G, theirs()[1], rtol=1e-10)
    compare("psd 2^23 vs scipy.signal.welch", ours, theirs, label_theirs="scipy.signal.welch",
            target=6, work=N, unit="samples", repeat=15)

    with tempfile.TemporaryDirectory() as tmp:
        exe = build_floor(tmp)
        zin, gout = pathlib.Path(tmp) / "z.bin", pathlib.Path(tmp) / "G.bin"
        z.tofile(zin)
        out = subprocess.run([str(exe), str(N), str(L), str(L // 2), "15", str(zin), str(gout)],
                             capture_output=True, text=True, check=True).stdout
        t_floor = float(out)
        G = np.fromfile(gout)
        spec = ours()
        # the floor's sum of |X|^2 scaled like a Welch density (no detrend: bins > 0 only)
        s2 = np.sum(dr._core._window(1, L) ** 2)
        Gf = G * dx / (s2 * spec.nsegments)
        Gf[1:-1] *= 2
        np.testing.assert_allclose(dr.psd(z, dx=dx, nperseg=L, detrend="none").G, Gf, rtol=1e-10)
        report("psd 2^23 vs bare FFTW floor", best_time(ours, 15), t_floor,
               label_theirs="bare FFTW floor (C program)", target=1 / 1.5, work=N,
               unit="samples")

    model = dr.ISO8608("C")

    def numpy_way():
        g = np.random.default_rng(1)
        n = np.fft.rfftfreq(N, dx)
        G = np.zeros_like(n)
        G[1:] = model.Gd_n0 * (n[1:] / 0.1) ** -2.0
        A = np.sqrt(2.0 * G / (N * dx))
        X = A * np.exp(1j * g.uniform(0.0, 2 * np.pi, n.size)) * (N / 2)
        return np.fft.irfft(X, n=N)

    synth = lambda: dr.synthesize(model, length=(N - 1) * dx, dx=dx, seed=1)  # noqa: E731
    a, b = synth().z, numpy_way()
    assert a.size == b.size and abs(np.std(a) / np.std(b) - 1) < 0.05  # same PSD, other phases
    compare("synthesize 2^23 vs numpy irfft way", synth, numpy_way, label_theirs="numpy irfft",
            target=2, work=N, unit="samples", repeat=7)


if __name__ == "__main__":
    main()
