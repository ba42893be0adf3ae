# dynrough -- every target sets up what it needs on a bare machine first.
#   make demo    analysis of the bundled measured profile; tables, time series, figures in demo-output/
#   make test    C tests under ASan/UBSan, then pytest against the installed package
#   make bench   the benchmarks (dynrough side by side with NumPy/SciPy, numba, pyFFTW)
#   make fuzz    the long importer fuzz and write->read property runs (minutes)
PY      := $(CURDIR)/.venv/bin/python
CC      ?= cc
CFLAGS_T := -O1 -g -Wall -Wextra -Werror -Wno-unused-parameter -fno-omit-frame-pointer \
            -fsanitize=address,undefined,float-cast-overflow -fno-sanitize-recover=all
CINC    := -Icsrc/include -Icsrc $(shell pkg-config --cflags fftw3 2>/dev/null)
CLIBS   := $(shell pkg-config --libs fftw3 2>/dev/null || echo -lfftw3) -lm -lpthread
CSRC    := $(wildcard csrc/*.c)
CTESTS  := $(patsubst csrc/tests/%.c,build/ctest/%,$(wildcard csrc/tests/test_*.c))
COBJS   := $(patsubst csrc/%.c,build/ctest/obj/%.o,$(CSRC))

.PHONY: all deps install ctest pytest test demo bench fuzz clean
.SECONDARY: $(COBJS)

all: install

deps:
	@sh tools/bootstrap.sh

install: deps
	@rm -rf build/lib* build/temp* build/bdist*   # stale modules of another branch would be installed
	@$(PY) -m pip install -q --disable-pip-version-check --no-build-isolation --no-deps --force-reinstall .
	@cd / && $(PY) -c "import dynrough, sys; print('dynrough', dynrough.__version__, 'installed, FFTW', dynrough.fftw_version())"

# the C library is compiled once under the sanitizers; each test program links it
build/ctest/obj/%.o: csrc/%.c csrc/include/dynrough.h csrc/internal.h
	@mkdir -p build/ctest/obj
	@$(CC) $(CFLAGS_T) $(CINC) -c $< -o $@

build/ctest/%: csrc/tests/%.c $(COBJS) csrc/tests/check.h
	@$(CC) $(CFLAGS_T) $(CINC) $< $(COBJS) -o $@ $(CLIBS)

ctest: deps $(CTESTS)
	@set -e; for t in $(CTESTS); do ASAN_OPTIONS=detect_leaks=1 UBSAN_OPTIONS=print_stacktrace=1 $$t; done

pytest: install
	@cd tests && $(PY) -m pytest -q -p no:cacheprovider .

test: ctest pytest

demo: install
	@cd / && $(PY) -m dynrough demo --out $(CURDIR)/demo-output

bench: install
	@$(PY) -m pip install -q --disable-pip-version-check -r requirements-bench.txt
	@set -e; for b in benchmarks/bench_*.py; do echo "== $$b"; $(PY) $$b; done

# make test runs a bounded sample of these (seconds); this is the long run (Hypothesis:
# 60 000 mutated files, 10 000 written profile sets per property; about 6 minutes)
fuzz: install
	@cd tests && DYNROUGH_FUZZ=1 $(PY) -m pytest -q -p no:cacheprovider test_io_fuzz.py test_roundtrip.py

clean:
	rm -rf build .venv *.egg-info dynrough/*.so demo-output
