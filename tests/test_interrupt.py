"""Ctrl-C: a SIGINT stops every long C call within 0.2 s and raises KeyboardInterrupt.

Each case runs in a subprocess that prints "go" just before a call that would take
many seconds; the test sends SIGINT 0.3 s later. The child stamps the moment the
KeyboardInterrupt reaches Python; the allowance is 0.2 s (the kernels poll about every
10 ms of work; the rest is scheduling on a loaded 2-core machine).
Every module adds its long calls to CASES.
"""
import os
import signal
import subprocess
import sys
import textwrap
import time

import pytest

# name -> (setup, call): the call must take well over a second uninterrupted
CASES = {
    "coupled span solver": (
        "import numpy as np, dynrough as dr\n"
        "p = dr.synthesize(dr.ISO8608('C'), length=20000.0, dx=0.01, seed=1)\n",
        "dr.dynamic_roughness(p, dr.QuarterCar.truck(), dr.Pavement.concrete(), speed=20.0,"
        " span=19000.0, span_start=10.0, modes=3000, coupling='two-way')",
    ),
    "two-way infinite beam kernels and filtering": (
        "import numpy as np, dynrough as dr\n"
        "p = dr.Profile(np.zeros(2_000_000), 0.0008)\n",   # long kernels: the time is in C
        "dr.dynamic_roughness(p, dr.QuarterCar.truck(), dr.Pavement.asphalt(), speed=20.0,"
        " coupling='two-way')",
    ),
    "span solver": (
        "import numpy as np, dynrough as dr\n"
        "pav = dr.Pavement.concrete()\n"
        "F = np.full(400_000, 5e4)\n",
        "pav.deflection_under_load(F, 1e-4, 10.0, span=40.0, modes=20000, threads=2)",
    ),
    # ~8 s: 10^6 Welch segments of 4096 (an overlap step of 4 samples), one and two threads
    "psd": (
        "import numpy as np, dynrough as dr\n"
        "z = np.cumsum(np.random.default_rng(1).standard_normal(2 ** 22)) * 1e-3\n",
        "dr.psd(z, dx=0.05, nperseg=4096, overlap=0.999, threads=1)",
    ),
    "psd, 2 threads": (
        "import numpy as np, dynrough as dr\n"
        "z = np.cumsum(np.random.default_rng(1).standard_normal(2 ** 22)) * 1e-3\n",
        "dr.psd(z, dx=0.05, nperseg=4096, overlap=0.999, threads=2)",
    ),
    "psd, many rows": (
        "import numpy as np, dynrough as dr\n"
        "z = np.random.default_rng(1).standard_normal((2000, 4096))\n",
        "dr.psd(z, dx=0.05, nperseg=1024, overlap=0.995, threads=2)",
    ),
    "psd, streamed chunk": (
        "import numpy as np, dynrough as dr\n"
        "z = np.cumsum(np.random.default_rng(1).standard_normal(2 ** 22)) * 1e-3\n"
        "st = dr.WelchState(dx=0.05, nperseg=4096, overlap=0.999)\n",
        "st.update(z)",
    ),
    # one FFT of 2^25 points (planning included, ~2 s): run on a helper the call abandons
    "psd, periodogram": (
        "import numpy as np, dynrough as dr\n"
        "z = np.random.default_rng(1).standard_normal(2 ** 25)\n",
        "dr.psd(z, dx=0.05, method='periodogram')",
    ),
    # ~2.5 s for 2^25 samples, ~1.5 s of it one FFT (abandoned as above)
    "synthesize": (
        "import dynrough as dr\n",
        "dr.synthesize(dr.TwoSlope(1e-6, 2.3, 1.7), length=(2 ** 25 - 1) * 0.05, dx=0.05, seed=1)",
    ),
    # the vehicle's scans poll every 65536 samples (~0.2 ms); the records are untouched
    # zeros (the kernel's zero page: gigabytes of address space, no memory)
    "simulate": (
        "import numpy as np, dynrough as dr\n"
        "p = dr.Profile(np.zeros(500_000_000), dx=0.05)\n"
        "car = dr.QuarterCar.truck()\n",
        "car.simulate(p, 20.0, outputs=(), threads=1)",
    ),
    "iri": (
        "import numpy as np, dynrough as dr\n"
        "p = dr.Profile(np.zeros(800_000_000), dx=0.25)\n",
        "dr.iri(p, segment=100.0, threads=2)",
    ),
    "iri batch": (
        "import numpy as np, dynrough as dr\n"
        "p = dr.Profile(np.zeros(100_000), dx=0.25)\n",
        "dr.iri_batch([p] * 30_000, threads=1)",
    ),
    "profile agreement shift search": (
        "import numpy as np, dynrough as dr\n"
        "p = dr.Profile(np.random.default_rng(0).standard_normal(1_000_000) * 1e-3, 0.05)\n",
        "dr.profile_agreement(p, p, max_shift=100.0)",
    ),
    # the CLI formats in chunks; one call on a whole table must stop too (6e7 values, ~4 s)
    "fixed-decimal text": (
        "import numpy as np\n"
        "from dynrough import _core\n"
        "T = np.random.default_rng(0).normal(size=(4, 15_000_000))\n",
        "_core._format_fixed(T, [12, 12, 12, 12], ',')",
    ),
}

CHILD = """
import sys, time
{setup}
print("go", flush=True)
t0 = time.time()
try:
    {call}
except KeyboardInterrupt:
    print("interrupted", repr(time.time()), flush=True)
    sys.exit(0)
print("finished", repr(time.time() - t0), flush=True)
sys.exit(3)
"""


def run_and_interrupt(setup, call, delay=0.3):
    code = CHILD.format(setup=setup, call=textwrap.indent(call, "    ").strip())
    p = subprocess.Popen([sys.executable, "-c", code], stdout=subprocess.PIPE,
                         stderr=subprocess.PIPE, text=True)
    try:
        line = p.stdout.readline()
        assert line.strip() == "go", p.stderr.read()
        time.sleep(delay)
        sent = time.time()
        p.send_signal(signal.SIGINT)
        out, err = p.communicate(timeout=60)
    finally:
        if p.poll() is None:
            p.kill()
    return p.returncode, out, err, sent


# seconds after "go" to send the signal, where the default 0.3 s would land in NumPy work
# that precedes the C call (a NumPy operation is not interruptible either)
DELAYS = {}


@pytest.mark.parametrize("name", sorted(CASES))
def test_sigint_stops_long_call(name):
    # The kernels poll every ~10 ms of work, so on an idle machine they stop within a few tens
    # of milliseconds; on a loaded one the child may not be scheduled for a while after the
    # signal.  Up to three runs, the best within 0.2 s: a kernel that does not poll misses by
    # its whole remaining run (seconds) every time.
    setup, call = CASES[name]
    late = []
    for _ in range(3):
        rc, out, err, sent = run_and_interrupt(setup, call, delay=DELAYS.get(name, 0.3))
        assert rc == 0, f"exit {rc}: {out} {err[-2000:]}"
        word, stamp = out.split()[:2]
        assert word == "interrupted"
        late.append(float(stamp) - sent)
        if late[-1] <= 0.2:
            return
    pytest.fail(f"{name}: stopped {', '.join(f'{t:.3f}' for t in late)} s after SIGINT")


def test_handler_restored_after_long_call():
    # after an interruptible call, Python's own SIGINT handler is back in place
    code = ("import signal, numpy as np, dynrough as dr\n"
            "h = signal.getsignal(signal.SIGINT)\n"
            "dr.Pavement.concrete().deflection_under_load(np.full(20000, 5e4), 1e-4, 10.0,"
            " span=40.0, modes=200)\n"
            "import os\n"
            "try:\n"
            "    os.kill(os.getpid(), signal.SIGINT); import time; time.sleep(1)\n"
            "except KeyboardInterrupt:\n"
            "    print('ok', signal.getsignal(signal.SIGINT) is h)\n")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                         timeout=60).stdout
    assert out.strip() == "ok True"
