"""Streaming dynamic roughness (issue 11): chunks equal the whole record, memory bounded by
the chunk, per-sample cost flat from 1e5 to 1e9 samples.

1. A 2e7-sample held-out profile (ISO 8608 C, 0.05 m, truck on asphalt at 20 m/s), one-way and
   two-way, whole against chunks of 1e6 read from a file (np.load with mmap_mode, so the
   streamed process never holds the record): the largest difference relative to the whole
   record's range, and each run's peak resident memory in its own process (VmHWM).
2. ns per sample of the streamed one-way and two-way pipelines for 1e5 .. 1e9 samples; the
   1e9 record (8 GB) is written to a temporary file and streamed from it (skip it with
   DR_BENCH_MAX=1e8).

Run: python benchmarks/bench_stream.py   (a few minutes; the 1e9 case dominates)
"""
import json
import os
import pathlib
import subprocess
import sys
import tempfile
import time

sys.path.insert(0, str(pathlib.Path(__file__).resolve().parent))
from _harness import RESULTS  # noqa: E402

import numpy as np  # noqa: E402

import dynrough as dr  # noqa: E402

CHILD = r"""
import sys, time, json, numpy as np, dynrough as dr
path, mode, coupling, chunk = sys.argv[1], sys.argv[2], sys.argv[3], int(sys.argv[4])
car, pav = dr.QuarterCar.truck(), dr.Pavement.asphalt()
dx = 0.05
def hwm():
    for line in open("/proc/self/status"):
        if line.startswith("VmHWM:"):
            return int(line.split()[1]) / 1024.0
base = hwm()
t0 = time.perf_counter()
if mode == "whole":
    z = np.load(path)
    res = dr.dynamic_roughness(dr.Profile(z, dx), car, pav, speed=20.0, coupling=coupling)
    out = (res.force, res.zr)
else:
    # read() into fresh chunks, not a memory map: mapped file pages count in VmHWM and
    # would grow with the file though the process holds only a chunk
    f = open(path, "rb")
    version = np.lib.format.read_magic(f)
    (np.lib.format.read_array_header_1_0 if version == (1, 0)
     else np.lib.format.read_array_header_2_0)(f)
    def chunks_of(f):
        i = 0
        while True:
            a = np.fromfile(f, dtype=np.float64, count=chunk)
            if a.size == 0:
                return
            yield dr.Profile(a, dx, x0=i * dx)
            i += a.size
    chunks = chunks_of(f)
    keep = sys.argv[5] == "keep"
    parts = []
    n = 0
    for r in dr.dynamic_roughness(chunks, car, pav, speed=20.0, coupling=coupling):
        n += r.force.size
        if keep:
            parts.append((r.force.copy(), r.zr.copy()))
    out = (np.concatenate([p[0] for p in parts]), np.concatenate([p[1] for p in parts])) \
        if keep else None
el = time.perf_counter() - t0
if out is not None:
    np.save(path + f".{mode}.{coupling}.force.npy", out[0])
    np.save(path + f".{mode}.{coupling}.zr.npy", out[1])
print(json.dumps(dict(seconds=el, peak_mib=hwm(), base_mib=base)))
"""


def run(path, mode, coupling, chunk=1_000_000, keep=True):
    out = subprocess.run([sys.executable, "-c", CHILD, str(path), mode, coupling, str(chunk),
                          "keep" if keep else "drop"], capture_output=True, text=True,
                         check=True, cwd=os.path.dirname(path))   # the installed package,
    #                                                                not the source tree
    return json.loads(out.stdout.strip().splitlines()[-1])


def record(rec):
    RESULTS.mkdir(exist_ok=True)
    with open(RESULTS / "bench_stream.jsonl", "a") as f:
        f.write(json.dumps(rec) + "\n")


def synth_file(path, n, seed):
    """n samples of ISO C road at 0.05 m, written in pieces of <= 2e7 (each a synthesis of
    its own: the pieces join with a step, which a timing does not mind)."""
    out = np.lib.format.open_memmap(path, mode="w+", dtype=np.float64, shape=(n,))
    piece = 20_000_000
    for i in range(0, n, piece):
        m = min(piece, n - i)
        p = dr.synthesize(dr.ISO8608("C"), length=(m - 1) * 0.05, dx=0.05, seed=seed + i)
        out[i:i + m] = p.z + (out[i - 1] - p.z[0] if i else 0.0)
    out.flush()
    del out


def main():
    tmp = pathlib.Path(tempfile.mkdtemp(prefix="dr-bench-stream-"))
    try:
        # 1. equality and memory on 2e7 samples
        n = 20_000_000
        path = tmp / "road2e7.npy"
        synth_file(path, n, seed=11)
        for coupling in ("one-way", "two-way"):
            w = run(path, "whole", coupling)
            run(path, "stream", coupling)                 # results kept, for the comparison
            s = run(path, "stream", coupling, keep=False)  # memory: a chunk at a time
            fw = np.load(str(path) + f".whole.{coupling}.force.npy")
            fs = np.load(str(path) + f".stream.{coupling}.force.npy")
            zw = np.load(str(path) + f".whole.{coupling}.zr.npy")
            zs = np.load(str(path) + f".stream.{coupling}.zr.npy")
            df = np.max(np.abs(fw - fs)) / np.ptp(fw)
            dz = np.max(np.abs(zw - zs)) / np.ptp(zw)
            ratio = (s["peak_mib"] - s["base_mib"]) / (w["peak_mib"] - w["base_mib"])
            print(f"{coupling}, 2e7 samples in chunks of 1e6: max difference to the whole "
                  f"record {df:.1e} (force), {dz:.1e} (zr) of the range; peak memory streamed "
                  f"{s['peak_mib']:.0f} MiB vs whole {w['peak_mib']:.0f} MiB (extra "
                  f"{ratio:.2f} of the whole run's; asked <= 1/4); time {s['seconds']:.2f} s vs "
                  f"{w['seconds']:.2f} s", flush=True)
            record(dict(name=f"stream 2e7 {coupling}", rel_diff_force=df, rel_diff_zr=dz,
                        peak_mib_stream=s["peak_mib"], peak_mib_whole=w["peak_mib"],
                        extra_ratio=ratio))
        # 2. per-sample cost, streamed, 1e5 .. 1e9
        top = float(os.environ.get("DR_BENCH_MAX", "1e9"))
        sizes = [int(v) for v in (1e5, 1e6, 1e7, 1e8, 1e9) if v <= top]
        cost = {c: {} for c in ("one-way", "two-way")}
        for m in sizes:
            p = tmp / f"road{m}.npy"
            if m <= n:
                z = np.load(path, mmap_mode="r")[:m]
                np.save(p, np.array(z))
            else:
                synth_file(p, m, seed=5)
            for coupling in ("one-way", "two-way"):
                r = run(p, "stream", coupling, keep=False)
                cost[coupling][m] = r["seconds"] / m * 1e9
                print(f"  {coupling}, {m:.0e} samples streamed from a file: "
                      f"{cost[coupling][m]:.1f} ns/sample, peak {r['peak_mib']:.0f} MiB",
                      flush=True)
            p.unlink()
        for coupling, c in cost.items():
            v = [c[m] for m in sizes if m >= 1e6]   # 1e5: start-up (kernels, plans) not amortised
            flat = max(v) / min(v)
            print(f"{coupling}: per-sample cost {min(v):.1f}-{max(v):.1f} ns from 1e6 to "
                  f"{sizes[-1]:.0e} samples, max/min {flat:.2f} (asked <= 1.5); at 1e5 "
                  f"{c[sizes[0]]:.1f} ns (kernels and plans built once)", flush=True)
            record(dict(name=f"stream cost {coupling}", ns_per_sample=c, flatness=flat))
    finally:
        for f in tmp.glob("*"):
            f.unlink()
        tmp.rmdir()


if __name__ == "__main__":
    t0 = time.perf_counter()
    main()
    print(f"total {time.perf_counter() - t0:.0f} s")
