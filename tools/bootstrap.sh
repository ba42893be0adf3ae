#!/bin/sh
# Set up everything dynrough needs on a bare Debian/Ubuntu machine:
#   - the C toolchain pieces and FFTW3 (libfftw3-dev, pkg-config) with apt-get,
#   - a virtual environment in .venv (reusing any system NumPy/SciPy),
#   - the Python packages the tests, notebooks and plots use, with pip.
# Idempotent: it only installs what is missing.
set -eu
cd "$(dirname "$0")/.."
PYTHON=${PYTHON:-python3}

need_apt=""
pkg-config --exists fftw3 2>/dev/null || need_apt="libfftw3-dev pkg-config"
command -v cc >/dev/null 2>&1 || need_apt="$need_apt gcc"
if [ -n "$need_apt" ]; then
    if [ "$(id -u)" -eq 0 ]; then SUDO=""; else SUDO="sudo"; fi
    echo "bootstrap: installing $need_apt with apt-get"
    $SUDO apt-get update -qq
    DEBIAN_FRONTEND=noninteractive $SUDO apt-get install -y -qq $need_apt >/dev/null
fi

if [ ! -x .venv/bin/python ]; then
    echo "bootstrap: creating .venv"
    "$PYTHON" -m venv --system-site-packages .venv
fi
# requirements-dev.txt pins nothing tighter than the code needs; pip skips what is satisfied
.venv/bin/python -m pip install -q --disable-pip-version-check -r requirements-dev.txt
