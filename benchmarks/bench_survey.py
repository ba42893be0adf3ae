"""The survey batch (dynrough.survey) on a synthetic network, side by side.

1. Scaling: the network tasks (IRI and MRI per 100 m) over a network of 504 files
   (5 roads x 2 directions x 2 lanes x 25 sections of 1 km at 0.25 m, two wheel paths,
   ERD and CSV, and 4 broken files) on a Dask LocalCluster of 2 worker processes against
   1 worker (asked: >= 1.7x on this 2-core machine), and against what a user would
   otherwise write: a plain loop over the files (read_profiles, iri, mri, results kept
   in memory, no Parquet, no hashing) and the same loop in a
   concurrent.futures.ProcessPoolExecutor of 2 processes. The clusters are started
   once; each round writes a fresh dataset (nothing is skipped).
2. Rates: samples/s per worker (both wheel paths counted) of each task on one LocalCluster
   worker, at 0.25 m and at 25 mm, and the hours that 1e5 lane-km (two wheel paths:
   8e8 samples at 0.25 m, 8e9 at 25 mm) would take on N workers, projected from these
   measured one-worker rates and the measured 2-worker scaling (a projection, stated
   as such: it assumes the cluster's file system keeps up).
3. Dask's threaded scheduler, 2 threads against 1: the tokenizer and the kernels release
   the GIL, but a file's set-up, its rows and Arrow tables are Python, so threads help
   less than processes.

4. ``--task-size`` (only when asked): the default input bytes of a Dask task
   (dr.survey.TASK_SIZE) chosen by measurement: the IRI+MRI batch on the same 504-file
   network with task_size 2, 4, 8, 16 MiB on the threaded scheduler, 1 and 2 threads,
   medians of interleaved rounds (``--repeat N``, default 5), tasks and peak memory beside;
   then the same sizes on a LocalCluster of 2 worker processes (the granularity a
   cluster sees).

Run: .venv/bin/python benchmarks/bench_survey.py  (about 5 minutes on the 2-core machine);
``--scaling`` runs part 1 only, with ``--repeat N`` rounds (default 3); ``--task-size``
runs part 4 only (about 5 minutes).
"""
import concurrent.futures
import json
import logging
import os
import pathlib
import shutil
import statistics
import sys
import tempfile
import time

sys.path.insert(0, str(pathlib.Path(__file__).resolve().parent))
from _harness import RESULTS, race  # noqa: E402

# lift-off warnings of the rough class-D road at 25 mm would fill the log (the rows count
# them: n_lift_off); the LocalCluster's worker processes inherit this
os.environ.setdefault("PYTHONWARNINGS", "ignore::UserWarning")

import distributed  # noqa: E402

import dynrough as dr  # noqa: E402

LANE_KM = 1e5
TOP = None     # made by the script only: LocalCluster workers import this module too


def load():
    return "load average %.2f %.2f %.2f" % os.getloadavg()


def network(name, **kw):
    t0 = time.perf_counter()
    cat = dr.survey.synthetic_network(os.path.join(TOP, name), **kw)
    n = len(dr.survey._units(dr.survey.catalogue(cat)))
    print(f"network {name}: {n} files written in {time.perf_counter() - t0:.1f} s", flush=True)
    return cat


def batch(cat, client, tasks, **kw):
    """One fresh batch; returns its BatchResult."""
    out = tempfile.mkdtemp(dir=TOP)
    try:
        return dr.survey.run(cat, out, tasks=tasks, scheduler=client, progress=False, **kw)
    finally:
        shutil.rmtree(out, ignore_errors=True)


def loop_one(path):
    """What a user writes without the survey layer: read, IRI and MRI per 100 m."""
    try:
        ps = dr.read_profiles(path)
    except ValueError:
        return path, None
    tables = [dr.iri(p, segment=100.0, partial=True) for p in ps]
    if len(ps) == 2:
        tables.append(dr.mri(ps[0], ps[1], segment=100.0, partial=True))
    return path, tables


def task_sizes(repeat):
    """Part 4: wall time of one batch against task_size, threaded scheduler."""
    cat = network("net-0.25m", roads=5, lanes=2, sections=25, length=1000.0, dx=0.25, seed=1)
    units = dr.survey._units(dr.survey.catalogue(cat))
    size = sum(os.path.getsize(u.path) for u in units)
    mib = (4, 2, 8, 16)                  # the current default first: ratios are to it
    for threads in (1, 2):
        runs = {}
        for m in mib:
            n = len(dr.survey._groups(units, m * 2 ** 20))
            label = f"task_size {m} MiB ({n} tasks)"
            runs[label] = (lambda m=m: dr.survey.run(
                cat, tempfile.mkdtemp(dir=TOP), tasks="iri,mri", threads=threads,
                task_size=m * 2 ** 20, progress=False))
        med = race(f"survey iri+mri, {len(units)} files ({size / 2 ** 20:.0f} MiB), threaded "
                   f"scheduler, {threads} thread(s)", runs, repeat=repeat, unit="samples")
        print("  medians: " + ", ".join(f"{k}: {v:.2f} s" for k, v in med.items()) +
              f"; {load()}", flush=True)
        for d in os.listdir(TOP):
            if d != "net-0.25m":
                shutil.rmtree(os.path.join(TOP, d), ignore_errors=True)
    # the granularity a cluster sees: fewer, larger tasks balance worse over 2 processes
    quiet = dict(threads_per_worker=1, processes=True, dashboard_address=":0",
                 silence_logs=logging.ERROR)
    with distributed.LocalCluster(n_workers=2, **quiet) as c2, distributed.Client(c2) as w2:
        runs = {f"task_size {m} MiB ({len(dr.survey._groups(units, m * 2 ** 20))} tasks)":
                (lambda m=m: batch(cat, w2, "iri,mri", task_size=m * 2 ** 20))
                for m in mib}
        med = race(f"survey iri+mri, {len(units)} files, LocalCluster of 2 workers", runs,
                   repeat=repeat, unit="samples", memory=False)
        print("  medians: " + ", ".join(f"{k}: {v:.2f} s" for k, v in med.items()) +
              f"; {load()}", flush=True)
    shutil.rmtree(TOP, ignore_errors=True)


def main():
    if "--task-size" in sys.argv:
        repeat = int(sys.argv[sys.argv.index("--repeat") + 1]) if "--repeat" in sys.argv \
            else 5
        print(f"dynrough {dr.__version__}; {os.cpu_count()} cores; {load()}", flush=True)
        return task_sizes(repeat)
    only_scaling = "--scaling" in sys.argv
    repeat = int(sys.argv[sys.argv.index("--repeat") + 1]) if "--repeat" in sys.argv else 3
    print(f"dynrough {dr.__version__}, FFTW {dr.fftw_version()}; {os.cpu_count()} cores; "
          f"{load()}", flush=True)
    cat = network("net-0.25m", roads=5, lanes=2, sections=25, length=1000.0, dx=0.25, seed=1)
    paths = sorted({e.path for e in dr.survey.catalogue(cat)})
    quiet = dict(threads_per_worker=1, processes=True, dashboard_address=":0",
                 silence_logs=logging.ERROR)
    # the pool forks before any cluster thread runs
    with concurrent.futures.ProcessPoolExecutor(2) as pool, \
            distributed.LocalCluster(n_workers=1, **quiet) as c1, distributed.Client(c1) as w1, \
            distributed.LocalCluster(n_workers=2, **quiet) as c2, distributed.Client(c2) as w2:
        pool.submit(os.getpid).result()
        probe = batch(cat, w2, "iri,mri")
        samples = probe.samples
        print(f"one batch: {probe}", flush=True)
        med = race(f"survey iri+mri per 100 m, {probe.units} files, {samples:.3g} samples",
                   {"dask LocalCluster 2 workers": lambda: batch(cat, w2, "iri,mri"),
                    "dask LocalCluster 1 worker": lambda: batch(cat, w1, "iri,mri"),
                    "plain loop, 1 process": lambda: [loop_one(p) for p in paths],
                    "ProcessPoolExecutor, 2 processes":
                        lambda: list(pool.map(loop_one, paths, chunksize=8))},
                   targets={"dask LocalCluster 1 worker": 1.7}, repeat=repeat, work=samples,
                   unit="samples", memory=False)
        print(load(), flush=True)
        speedup = med["dask LocalCluster 1 worker"] / med["dask LocalCluster 2 workers"]
        pool = med["plain loop, 1 process"] / med["ProcessPoolExecutor, 2 processes"]
        print(f"2 workers / 1 worker: {speedup:.2f}x; the same machine's ceiling at this "
              f"load, a bare ProcessPoolExecutor over the plain loop: {pool:.2f}x", flush=True)
        if only_scaling:
            shutil.rmtree(TOP, ignore_errors=True)
            return

        # per-task rates on one worker
        cat25 = network("net-25mm", roads=5, lanes=1, sections=5, length=1000.0, dx=0.025,
                        seed=2, broken=())
        sub = dr.survey.catalogue(cat)[:200]          # 100 files of the 0.25 m network
        tasks = ["iri", "iri,mri", "grade", "fit", "dynamic", "iri,mri,grade,fit,dynamic"]
        rates, cpu_rates = {}, {}
        for dx, source in ((0.25, sub), (0.025, cat25)):
            for t in tasks:
                runs = [batch(source, w1, t) for _ in range(3)]
                secs = statistics.median(r.seconds for r in runs)
                cpu = statistics.median(r.cpu_seconds for r in runs)
                rates[dx, t] = runs[0].samples / secs
                cpu_rates[dx, t] = runs[0].samples / cpu
                hours1 = 2 * LANE_KM * 1e3 / dx / cpu_rates[dx, t] / 3600
                print(f"rate dx={dx:g} m tasks={t}: {rates[dx, t]:.3g} samples/s per worker "
                      f"(wall), {cpu_rates[dx, t]:.3g} per CPU-second (median of 3, "
                      f"{runs[0].samples:.3g} samples); 1e5 lane-km on 1 dedicated core "
                      f"{hours1:.3g} h", flush=True)
        print(load(), flush=True)

    # Dask's threaded scheduler: 2 threads against 1
    med_t = race(f"survey iri+mri, threaded scheduler, {len(paths)} files",
                 {"2 threads": lambda: dr.survey.run(cat, tempfile.mkdtemp(dir=TOP),
                                                     tasks="iri,mri", threads=2,
                                                     progress=False),
                  "1 thread": lambda: dr.survey.run(cat, tempfile.mkdtemp(dir=TOP),
                                                    tasks="iri,mri", threads=1,
                                                    progress=False)},
                 repeat=3, work=samples, unit="samples", memory=False)
    print(load(), flush=True)

    print(f"\nprojected hours for {LANE_KM:.0e} lane-km (two wheel paths) on N workers: the "
          f"measured one-worker rate per CPU-second x N (a projection: each worker a "
          f"dedicated core, the tasks independent, the file system keeping up; the 2-worker "
          f"wall-time ratio measured above was {speedup:.2f}x at {load()}):")
    ns = (1, 2, 8, 32, 128)
    print(f"{'tasks':28s} {'dx':>6s} " + " ".join(f"{f'N={n}':>9s}" for n in ns))
    proj = {}
    for (dx, t), rate in cpu_rates.items():
        total = 2 * LANE_KM * 1e3 / dx
        hrs = [total / (rate * n) / 3600 for n in ns]
        proj[f"{t}@{dx:g}"] = dict(zip(map(str, ns), hrs))
        print(f"{t:28s} {dx:6g} " + " ".join(f"{h:9.3g}" for h in hrs))
    worker_hour = {f"{t}@{dx:g}": rate * 3600 * dx / 1e3 / 2
                   for (dx, t), rate in cpu_rates.items()}
    print("\none worker-hour (a dedicated core) processes [lane-km, two wheel paths]: " +
          ", ".join(f"{k} {v:.3g}" for k, v in worker_hour.items()))
    rec = dict(name="survey rates", speedup_2_workers=speedup,
               threads_2_over_1=med_t["1 thread"] / med_t["2 threads"],
               rates_samples_per_s={f"{t}@{dx:g}": r for (dx, t), r in rates.items()},
               rates_samples_per_cpu_s={f"{t}@{dx:g}": r for (dx, t), r in cpu_rates.items()},
               projected_hours=proj, lane_km_per_worker_hour=worker_hour, load=os.getloadavg(),
               python=sys.version.split()[0])
    RESULTS.mkdir(exist_ok=True)
    with open(RESULTS / "bench_survey.jsonl", "a") as f:
        f.write(json.dumps(rec) + "\n")
    shutil.rmtree(TOP, ignore_errors=True)


if __name__ == "__main__":
    TOP = tempfile.mkdtemp(prefix="dynrough-bench-survey-")
    main()
