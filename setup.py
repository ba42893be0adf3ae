"""Build of the dynrough C extension.

FFTW3 is located, in order, by pkg-config (``fftw3``), by the ``FFTW_DIR``
environment variable (a prefix holding ``include/fftw3.h`` and ``lib/``), then
in the usual prefixes.  A missing FFTW stops the build with instructions.
"""
import glob
import os
import shlex
import subprocess
import sys

import numpy
from setuptools import Extension, setup

HERE = os.path.dirname(os.path.abspath(__file__))

INSTALL_HINT = """
dynrough needs the FFTW3 library and its headers (fftw3.h, libfftw3), and none
were found.  Install them, then build again:

    Debian/Ubuntu:  sudo apt-get install libfftw3-dev pkg-config
    Fedora/RHEL:    sudo dnf install fftw-devel pkgconf
    macOS (brew):   brew install fftw pkg-config
    conda:          conda install -c conda-forge fftw

or point FFTW_DIR at a prefix holding include/fftw3.h and lib/libfftw3.*:

    FFTW_DIR=/opt/fftw pip install .
"""


def _pkg_config():
    try:
        cflags = subprocess.run(["pkg-config", "--cflags", "fftw3"], capture_output=True,
                                text=True, check=True).stdout
        libs = subprocess.run(["pkg-config", "--libs", "fftw3"], capture_output=True,
                              text=True, check=True).stdout
    except (OSError, subprocess.CalledProcessError):
        return None
    inc = [f[2:] for f in shlex.split(cflags) if f.startswith("-I")]
    libdirs = [f[2:] for f in shlex.split(libs) if f.startswith("-L")]
    return inc, libdirs


def _prefix(prefix):
    if not os.path.exists(os.path.join(prefix, "include", "fftw3.h")):
        return None
    for lib in ("lib", "lib64", "lib/x86_64-linux-gnu", "lib/aarch64-linux-gnu"):
        d = os.path.join(prefix, lib)
        if glob.glob(os.path.join(d, "libfftw3.*")):
            return [os.path.join(prefix, "include")], [d]
    return None


def find_fftw():
    found = _pkg_config()
    if found is not None:
        return found
    if os.environ.get("FFTW_DIR"):
        found = _prefix(os.environ["FFTW_DIR"])
        if found is None:
            sys.exit(f"FFTW_DIR={os.environ['FFTW_DIR']} holds no include/fftw3.h and "
                     f"lib/libfftw3.*\n{INSTALL_HINT}")
        return found
    for prefix in ("/usr", "/usr/local", "/opt/homebrew", "/opt/local",
                   os.environ.get("CONDA_PREFIX", "")):
        if prefix:
            found = _prefix(prefix)
            if found is not None:
                return found
    sys.exit(INSTALL_HINT)


fftw_inc, fftw_libdirs = find_fftw()
csources = sorted(os.path.relpath(p, HERE) for p in glob.glob(os.path.join(HERE, "csrc", "*.c")))

core = Extension(
    "dynrough._core",
    sources=["dynrough/_core.c"] + csources,
    include_dirs=["csrc/include", "csrc", numpy.get_include()] + fftw_inc,
    library_dirs=fftw_libdirs,
    runtime_library_dirs=[d for d in fftw_libdirs if d not in ("/usr/lib", "/usr/lib64")],
    libraries=["fftw3", "m", "pthread"],
    extra_compile_args=["-O3", "-Wall", "-Wextra", "-Wno-unused-parameter"],
)

setup(ext_modules=[core])
