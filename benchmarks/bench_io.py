"""Reading and writing profile files: dynrough side by side with np.loadtxt, pandas.read_csv
(C engine) and pyarrow.csv (issue 10: read_profile at least as fast as np.loadtxt on a
4e6-row CSV), streamed reads against pandas' and pyarrow's streaming readers, and the
writer against np.savetxt.

The files: a survey-style CSV of 4e6 rows (station_m with 3 decimals, z_mm with 2), the
same profile with every number at full precision (17 significant digits: the slow path of
correct rounding), and a two-channel ERD. dynrough returns a checked Profile (units,
spacing, missing values); the peers return the parsed columns only.

`python benchmarks/bench_io.py --reproducers` instead runs the hostile inputs of issue 14
one subprocess each (under a 4 GiB address-space cap, so that a regression cannot take the
machine down) and prints the wall time, the child's peak RSS and the outcome.
"""
import os
import subprocess
import sys
import tempfile

import numpy as np

sys.path.insert(0, os.path.dirname(__file__))
from _harness import race, single_thread_env  # noqa: E402

single_thread_env()
import dynrough as dr  # noqa: E402

try:
    import pandas as pd
except ImportError:
    pd = None
try:
    import pyarrow.csv as pacsv
except ImportError:
    pacsv = None

N = 4_000_000


def make_files(d):
    rng = np.random.default_rng(10)
    x = 0.025 * np.arange(N)
    z = np.cumsum(rng.standard_normal(N)) * 0.05          # mm
    paths = {}
    paths["survey"] = os.path.join(d, "survey.csv")
    with open(paths["survey"], "w") as f:
        f.write("station_m,z_mm\n")
        np.savetxt(f, np.column_stack([x, z]), fmt=["%.3f", "%.2f"], delimiter=",")
    paths["full"] = os.path.join(d, "full.csv")
    dr.write_profile(dr.Profile(z * 1e-3 + 1e-7 * rng.standard_normal(N), 1 / 3), paths["full"])
    paths["erd"] = os.path.join(d, "two.erd")
    half = N // 2
    dr.write_profile([dr.Profile(np.round(z[:half], 2) * 1e-3, 0.025),
                      dr.Profile(np.round(z[half:2 * half], 2) * 1e-3, 0.025)], paths["erd"])
    return paths


def main():
    with tempfile.TemporaryDirectory() as d:
        paths = make_files(d)
        for kind in ("survey", "full"):
            path = paths[kind]
            skip = 2 if kind == "full" else 1      # the dx_m comment and the header
            race(f"read_profile, {N:.0e}-row CSV ({kind})", {
                "dynrough": lambda: dr.read_profile(path).z,
                "np.loadtxt": lambda: np.loadtxt(path, delimiter=",", skiprows=skip)[:, 1],
                "pandas.read_csv(c)": (lambda: pd.read_csv(path, engine="c", comment="#")
                                       .iloc[:, 1].to_numpy()) if pd else None,
                "pyarrow.csv": (lambda: pacsv.read_csv(path, read_options=pacsv.ReadOptions(
                    skip_rows=skip - 1)).column(1).to_numpy()) if pacsv else None,
            }, targets={"np.loadtxt": 1.0}, work=N, unit="samples", repeat=5)
        path = paths["survey"]
        race(f"streamed read, {N:.0e}-row CSV in chunks of 1e5", {
            "dynrough": lambda: sum(c.z.size for c in dr.read_profile(path, chunksize=100_000)),
            "pandas chunks": (lambda: sum(c.shape[0] for c in pd.read_csv(
                path, engine="c", chunksize=100_000))) if pd else None,
            "pyarrow open_csv": (lambda: sum(b.num_rows for b in pacsv.open_csv(path)))
            if pacsv else None,
        }, work=N, unit="samples", repeat=5)
        erd = paths["erd"]
        race(f"read_profiles, two-channel ERD ({N // 2:.0e} scans)", {
            "dynrough": lambda: dr.read_profiles(erd),
            "np.loadtxt": lambda: np.loadtxt(erd, skiprows=8),
        }, targets={"np.loadtxt": 1.0}, work=N, unit="samples", repeat=5)
        n = 1_000_000
        rng = np.random.default_rng(3)
        p = dr.Profile(np.round(rng.standard_normal(n), 2) * 1e-3, 0.025)
        q = dr.Profile(rng.standard_normal(n) * 1e-3, 1 / 3)
        out = os.path.join(d, "out.csv")
        for label, prof in (("2-decimal mm", p), ("full-precision", q)):
            race(f"write_profile, {n:.0e} samples CSV ({label})", {
                "dynrough": lambda: dr.write_profile(prof, out),
                "np.savetxt %.17g": lambda: np.savetxt(out, np.column_stack([prof.x, prof.z]),
                                                      fmt="%.17g", delimiter=","),
            }, work=n, unit="samples", repeat=3)


REPRO = {
    "/dev/zero": "dr.read_profile('/dev/zero')",
    "/dev/urandom": "dr.read_profile('/dev/urandom')",
    "a FIFO": "os.mkfifo(D + '/fifo'); dr.read_profile(D + '/fifo')",
    "a directory": "dr.read_profile(D)",
    "a 2 GB sparse file": "f = open(D + '/sparse.csv', 'wb'); f.truncate(2 * 10**9); f.close(); "
                          "dr.read_profile(D + '/sparse.csv')",
    "resample=1e-9 on 2.25 m": "open(D + '/s.csv', 'w').write(''.join(f'{0.25 * i},{i % 3}\\n' "
                               "for i in range(10))); dr.read_profile(D + '/s.csv', resample=1e-9, "
                               "units='mm')",
    "a 1e6-column CSV": "row = lambda v: ','.join([v] * 10**6) + '\\n'; open(D + '/w.csv', 'w')"
                        ".write(','.join(f'c{i}' for i in range(10**6)) + '\\n' + row('1') + "
                        "row('2')); dr.read_profile(D + '/w.csv')",
    "a 1e7-line CSV, whole": "p = dr.read_profile(T7)",
    "a 1e7-line CSV, chunks of 1e5": "n = sum(len(c) for c in dr.read_profile(T7, "
                                     "chunksize=10**5))",
}
MAKE7 = """
import sys, numpy as np
with open(sys.argv[1], 'w') as f:
    f.write('station_m,z_mm\\n')
    np.savetxt(f, np.column_stack([0.025 * np.arange(10**7), np.random.default_rng(1)
               .standard_normal(10**7)]), fmt=['%.3f', '%.3f'], delimiter=',')
"""
CHILD = """
import os, sys, time, resource
resource.setrlimit(resource.RLIMIT_AS, (4 << 30, 4 << 30))
import dynrough as dr
D = sys.argv[1]
T7 = sys.argv[2]
def kib(field):
    with open('/proc/self/status') as f:
        return next(int(l.split()[1]) for l in f if l.startswith(field + ':'))
with open('/proc/self/clear_refs', 'w') as f:   # the high-water mark from here (Linux)
    f.write('5')
r0 = kib('VmRSS')
t0 = time.time()
try:
    {code}
    out = 'ok'
except BaseException as e:
    out = f'{{type(e).__name__}}: {{str(e)[:110]}} ({{len(str(e))}} characters)'
dt = time.time() - t0
print(f'{{dt:6.2f}} s, +{{(kib("VmHWM") - r0) / 1024:5.0f}} MiB peak RSS: {{out}}')
"""


def reproducers():
    with tempfile.TemporaryDirectory() as big:
        t7 = os.path.join(big, "t.csv")
        subprocess.run([sys.executable, "-c", MAKE7, t7], check=True, cwd=big)
        for name, code in REPRO.items():
            if name.startswith("/dev/") and not os.path.exists(name):
                continue
            with tempfile.TemporaryDirectory() as d:
                try:   # cwd elsewhere: the installed package, not the source tree
                    res = subprocess.run([sys.executable, "-c", CHILD.format(code=code), d, t7],
                                         capture_output=True, text=True, timeout=300, cwd=d)
                    line = (res.stdout.strip().splitlines() or
                            [res.stderr.strip()[-200:]])[-1]
                except subprocess.TimeoutExpired:
                    line = "did not finish in 300 s"
            print(f"{name:32s} {line}", flush=True)


if __name__ == "__main__":
    if "--reproducers" in sys.argv:
        reproducers()
    else:
        main()
