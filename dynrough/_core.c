/*
 * _core.c -- the thin CPython/NumPy wrapper around the dynrough C core.
 *
 * This is the only file that includes Python.h or NumPy headers.  Entry points
 * are private and positional (_welch(x, dx, nperseg, noverlap, window_id, ...)):
 * keywords, defaults, validation and friendly messages live in the Python
 * layer, which must call these only with checked arguments.  Each wrapper
 *   1. converts inputs with PyArray_FROM_OTF(obj, NPY_DOUBLE, NPY_ARRAY_IN_ARRAY),
 *   2. allocates outputs with PyArray_SimpleNew,
 *   3. releases the GIL around the pure C call only,
 *   4. maps the status with check_status() once the GIL is back,
 *   5. cleans up on one `fail:` path, never overwriting a pending exception.
 */
#define PY_SSIZE_T_CLEAN
#include <Python.h>
#define NPY_NO_DEPRECATED_API NPY_1_20_API_VERSION
#include <numpy/arrayobject.h>

#include <math.h>
#include <pthread.h>
#include <signal.h>
#include <stdint.h>
#include <string.h>

#include "dynrough.h"

static PyObject *DynroughError;   /* subclass of ValueError */
static PyObject *DynroughWarning; /* subclass of UserWarning */

/* ---------------------------------------------------------------- */
/* helpers                                                          */
/* ---------------------------------------------------------------- */

/* Raise DynroughError(message) with the C status as its `status` attribute. */
static void raise_status(int status)
{
    PyObject *exc = PyObject_CallFunction(DynroughError, "s", dr_strerror(status));
    if (!exc)
        return;
    PyObject *code = PyLong_FromLong(status);
    if (code && PyObject_SetAttrString(exc, "status", code) == 0)
        PyErr_SetObject(DynroughError, exc);
    Py_XDECREF(code);
    Py_DECREF(exc);
}

/* Map a C status: DR_ERR_INTERRUPTED runs the Python signal handlers (which
 * raise KeyboardInterrupt by default) and raises KeyboardInterrupt if they did
 * not; other errors raise DynroughError (a ValueError with .status); > 0 issues
 * a DynroughWarning (returns -1 only if the warning was turned into an error). */
static int check_status(int status)
{
    if (status == DR_ERR_INTERRUPTED) {
        if (PyErr_Occurred() || PyErr_CheckSignals() < 0)
            return -1; /* the Python handler's exception */
        PyErr_SetNone(PyExc_KeyboardInterrupt);
        return -1;
    }
    if (status < 0) {
        raise_status(status);
        return -1;
    }
    if (status > 0)
        return PyErr_WarnEx(DynroughWarning, dr_strerror(status), 2);
    return 0;
}

/* check_status for errors only: a positive status (a warning condition) is left to the
 * Python caller, which knows it from the arguments and warns once, in words, without
 * touching the global warning filters. */
static int check_error(int status) { return status < 0 ? check_status(status) : 0; }

/* ---------------------------------------------------------------- */
/* Ctrl-C during long C calls                                        */
/* ---------------------------------------------------------------- */
/* While a long kernel runs with the GIL released, Python's SIGINT handler only
 * records the signal.  interruptible_begin() chains a C handler in front of it
 * that also sets the core's interrupt flag (dr_interrupt_request), which the
 * kernels poll about every 10 ms; interruptible_end() restores the previous
 * handler when the last concurrent long call leaves.  check_status() then turns
 * DR_ERR_INTERRUPTED into the Python handler's exception (KeyboardInterrupt).
 * Nothing is installed when SIGINT is ignored or at its default action. */
static pthread_mutex_t sigint_lock = PTHREAD_MUTEX_INITIALIZER;
static int sigint_depth = 0;
static int sigint_installed = 0;
static struct sigaction sigint_prev;

static void on_sigint(int sig, siginfo_t *info, void *ctx)
{
    dr_interrupt_request();
    if (sigint_prev.sa_flags & SA_SIGINFO) {
        if (sigint_prev.sa_sigaction)
            sigint_prev.sa_sigaction(sig, info, ctx);
    } else if (sigint_prev.sa_handler != SIG_DFL && sigint_prev.sa_handler != SIG_IGN) {
        sigint_prev.sa_handler(sig);
    }
}

/* Call with the GIL held, before releasing it for a long kernel. */
static void interruptible_begin(void)
{
    pthread_mutex_lock(&sigint_lock);
    if (sigint_depth++ == 0) {
        struct sigaction prev, sa;
        dr_interrupt_clear();
        if (sigaction(SIGINT, NULL, &prev) == 0 &&
            ((prev.sa_flags & SA_SIGINFO) ||
             (prev.sa_handler != SIG_DFL && prev.sa_handler != SIG_IGN))) {
            memset(&sa, 0, sizeof sa);
            sa.sa_sigaction = on_sigint;
            sa.sa_flags = SA_SIGINFO | (prev.sa_flags & SA_ONSTACK);
            sigemptyset(&sa.sa_mask);
            sigint_prev = prev;
            sigint_installed = sigaction(SIGINT, &sa, NULL) == 0;
        }
    }
    pthread_mutex_unlock(&sigint_lock);
}

static void interruptible_end(void)
{
    pthread_mutex_lock(&sigint_lock);
    if (--sigint_depth == 0 && sigint_installed) {
        sigaction(SIGINT, &sigint_prev, NULL);
        sigint_installed = 0;
    }
    pthread_mutex_unlock(&sigint_lock);
}

/* Work (in samples, steps or bins) from which a call is made interruptible:
 * below it the call is over in well under 10 ms and two sigaction calls would
 * cost more than they save. */
#define INTERRUPTIBLE_WORK 65536.0

/* Run `stmt` (a pure C call that assigns `status`) with the GIL released; interruptible by
 * Ctrl-C when `work` >= INTERRUPTIBLE_WORK.  Use instead of Py_BEGIN/END_ALLOW_THREADS.  A
 * SIGINT that arrived just before (Python's handler has recorded it, the kernel would not
 * see it) is acted on first: the call is skipped with status DR_ERR_INTERRUPTED. */
#define RUN_C(work, stmt)                                      \
    do {                                                       \
        int big_ = (double)(work) >= INTERRUPTIBLE_WORK;       \
        if (big_)                                              \
            interruptible_begin();                             \
        if (big_ && PyErr_CheckSignals() < 0) {                \
            status = DR_ERR_INTERRUPTED;                       \
        } else {                                               \
            Py_BEGIN_ALLOW_THREADS stmt;                       \
            Py_END_ALLOW_THREADS                               \
        }                                                      \
        if (big_)                                              \
            interruptible_end();                               \
    } while (0)

/* A C-contiguous, aligned float64 view or copy of obj; NULL with an exception set. */
static PyArrayObject *in_array(PyObject *obj)
{
    return (PyArrayObject *)PyArray_FROM_OTF(obj, NPY_DOUBLE, NPY_ARRAY_IN_ARRAY);
}

/* A C-contiguous complex128 view or copy of obj. */
static PyArrayObject *in_carray(PyObject *obj)
{
    return (PyArrayObject *)PyArray_FROM_OTF(obj, NPY_CDOUBLE, NPY_ARRAY_IN_ARRAY);
}

/* A new 1-D float64 / complex128 array of length n. */
static PyArrayObject *new_array(npy_intp n)
{
    return (PyArrayObject *)PyArray_SimpleNew(1, &n, NPY_DOUBLE);
}

static PyArrayObject *new_carray(npy_intp n)
{
    return (PyArrayObject *)PyArray_SimpleNew(1, &n, NPY_CDOUBLE);
}

#define DATA(a) ((double *)PyArray_DATA(a))
#define SIZE(a) ((size_t)PyArray_SIZE(a))

/* Silence unused warnings while a section has no users yet. */
static void touch_helpers(void)
{
    (void)in_array;
    (void)in_carray;
    (void)new_array;
    (void)new_carray;
}

/* ---------------------------------------------------------------- */
/* general                                                          */
/* ---------------------------------------------------------------- */

static PyObject *py_strerror(PyObject *self, PyObject *args)
{
    int status;
    if (!PyArg_ParseTuple(args, "i", &status))
        return NULL;
    return PyUnicode_FromString(dr_strerror(status));
}

static PyObject *py_fftw_version(PyObject *self, PyObject *noargs)
{
    return PyUnicode_FromString(dr_fftw_version());
}

static PyObject *py_fft_cleanup(PyObject *self, PyObject *noargs)
{
    if (check_status(dr_fft_cleanup()))
        return NULL;
    Py_RETURN_NONE;
}

static PyObject *py_fft_good_size(PyObject *self, PyObject *args)
{
    Py_ssize_t n;
    if (!PyArg_ParseTuple(args, "n", &n))
        return NULL;
    size_t m = dr_fft_good_size(n < 1 ? 1 : (size_t)n);
    if (m == 0) {
        PyErr_SetString(PyExc_ValueError, "_fft_good_size: n must be at most 2^62");
        return NULL;
    }
    return PyLong_FromSize_t(m);
}

/* _fft_filter(x, m, H, mode) -> y;  H complex, shape (nh, m//2+1); y shape (nh, n) */
static PyObject *py_fft_filter(PyObject *self, PyObject *args)
{
    PyObject *xo, *ho;
    Py_ssize_t m;
    int mode, status;
    PyArrayObject *x = NULL, *h = NULL, *y = NULL;
    if (!PyArg_ParseTuple(args, "OnOi", &xo, &m, &ho, &mode))
        return NULL;
    if (!(x = in_array(xo)) || !(h = in_carray(ho)))
        goto fail;
    if (PyArray_NDIM(h) != 2 || m < 1 || PyArray_DIM(h, 1) != m / 2 + 1) {
        PyErr_SetString(PyExc_ValueError, "_fft_filter: H must have shape (nh, m//2+1)");
        goto fail;
    }
    npy_intp dims[2] = {PyArray_DIM(h, 0), PyArray_SIZE(x)};
    if (!(y = (PyArrayObject *)PyArray_SimpleNew(2, dims, NPY_DOUBLE)))
        goto fail;
    Py_BEGIN_ALLOW_THREADS
    status = dr_fft_filter_many(DATA(x), SIZE(x), (size_t)m, (size_t)dims[0],
                                (const double complex *)PyArray_DATA(h), mode, DATA(y));
    Py_END_ALLOW_THREADS
    if (check_status(status))
        goto fail;
    Py_DECREF(x);
    Py_DECREF(h);
    return (PyObject *)y;
fail:
    Py_XDECREF(x);
    Py_XDECREF(h);
    Py_XDECREF(y);
    return NULL;
}

/* ---------------------------------------------------------------- */
/* road                                                             */
/* ---------------------------------------------------------------- */
/* _detrend(z, kind) -> new array */
static PyObject *py_detrend(PyObject *self, PyObject *args)
{
    PyObject *zo;
    int kind, status;
    PyArrayObject *z = NULL, *out = NULL;
    if (!PyArg_ParseTuple(args, "Oi", &zo, &kind))
        return NULL;
    if (!(z = in_array(zo)) || !(out = new_array(PyArray_SIZE(z))))
        goto fail;
    Py_BEGIN_ALLOW_THREADS
    status = dr_detrend(DATA(z), SIZE(z), kind, DATA(out));
    Py_END_ALLOW_THREADS
    if (check_status(status))
        goto fail;
    Py_DECREF(z);
    return (PyObject *)out;
fail:
    Py_XDECREF(z);
    Py_XDECREF(out);
    return NULL;
}

/* Work of a Welch call in samples for RUN_C: every segment's samples, transformed. */
static double welch_work(size_t rows, size_t n, size_t nperseg, size_t noverlap)
{
    const size_t step = nperseg - noverlap;
    const double nseg = n >= nperseg ? (double)((n - nperseg) / step + 1) : 0.0;
    return (double)rows * nseg * (double)nperseg;
}

/* _welch(z, dx, nperseg, noverlap, window, detrend[, nthreads[, want_freq]])
 *   -> (n or None, G, nseg, first_constant)
 * z 1-D (one record) or 2-D C-contiguous (one record per row; G then 2-D); n and G are
 * returned read-only (want_freq false: n is not made, the caller has it) */
static PyObject *py_welch(PyObject *self, PyObject *const *args, Py_ssize_t nargs)
{
    /* METH_FASTCALL: a short call (400 samples) takes ~1 us, so the argument parsing shows */
    double dx;
    Py_ssize_t nperseg, noverlap;
    int window, detrend, nthreads = 1, status;
    size_t nbins = 0, nseg = 0;
    long fc = -1;
    PyArrayObject *z = NULL, *freq = NULL, *G = NULL;
    int want_freq = 1;
    if (nargs < 6 || nargs > 8) {
        PyErr_SetString(PyExc_TypeError,
                        "_welch(z, dx, nperseg, noverlap, window, detrend[, nthreads[, want_freq]])");
        return NULL;
    }
    dx = PyFloat_AsDouble(args[1]);
    nperseg = PyLong_AsSsize_t(args[2]);
    noverlap = PyLong_AsSsize_t(args[3]);
    window = (int)PyLong_AsLong(args[4]);
    detrend = (int)PyLong_AsLong(args[5]);
    if (nargs >= 7)
        nthreads = (int)PyLong_AsLong(args[6]);
    if (nargs == 8)
        want_freq = PyObject_IsTrue(args[7]);
    if (PyErr_Occurred())
        return NULL;
    if (nperseg < 1 || noverlap < 0) {
        PyErr_SetString(DynroughError, "nperseg must be >= 1 and noverlap >= 0");
        return NULL;
    }
    if (!(z = in_array(args[0])))
        goto fail;
    const int nd = PyArray_NDIM(z);
    if (nd != 1 && nd != 2) {
        PyErr_SetString(DynroughError, "_welch: z must be 1-D or 2-D");
        goto fail;
    }
    const size_t rows = nd == 2 ? (size_t)PyArray_DIM(z, 0) : 1;
    const size_t n = nd == 2 ? (size_t)PyArray_DIM(z, 1) : SIZE(z);
    if (check_status(dr_welch_size(n, (size_t)nperseg, (size_t)noverlap, &nbins, &nseg)))
        goto fail;
    if (rows < 1) {
        PyErr_SetString(DynroughError, "_welch: no rows");
        goto fail;
    }
    npy_intp dims[2] = {(npy_intp)rows, (npy_intp)nbins};
    if ((want_freq && !(freq = new_array((npy_intp)nbins))) ||
        !(G = (PyArrayObject *)(nd == 2 ? PyArray_SimpleNew(2, dims, NPY_DOUBLE)
                                        : PyArray_SimpleNew(1, dims + 1, NPY_DOUBLE))))
        goto fail;
    RUN_C(welch_work(rows, n, (size_t)nperseg, (size_t)noverlap),
          status = dr_welch_many(DATA(z), rows, n, dx, (size_t)nperseg, (size_t)noverlap, window,
                                 detrend, nthreads, freq ? DATA(freq) : NULL, DATA(G), &nseg,
                                 &fc));
    if (check_status(status))
        goto fail;
    Py_DECREF(z);
    if (freq)
        PyArray_CLEARFLAGS(freq, NPY_ARRAY_WRITEABLE); /* results are read-only */
    PyArray_CLEARFLAGS(G, NPY_ARRAY_WRITEABLE);
    PyObject *ns = PyLong_FromSize_t(nseg), *c = PyLong_FromLong(fc), *out = NULL;
    if (ns && c)
        out = PyTuple_Pack(4, freq ? (PyObject *)freq : Py_None, (PyObject *)G, ns, c);
    Py_XDECREF(ns);
    Py_XDECREF(c);
    Py_XDECREF(freq);
    Py_DECREF(G);
    return out;
fail:
    Py_XDECREF(z);
    Py_XDECREF(freq);
    Py_XDECREF(G);
    return NULL;
}

/* A Welch state lives in Python as three writable float64 arrays: carry[nperseg],
 * acc[2 (nperseg//2 + 1)] (complete blocks, open block) and meta[5] = (nseg, nheld, nseen, varied, first), plus the
 * settings; so it pickles as ordinary data.  Rebuild the C struct from them. */
static int welch_state_of(PyObject *co, PyObject *ao, PyObject *mo, Py_ssize_t nperseg,
                          Py_ssize_t noverlap, int window, int detrend, double dx,
                          dr_welch_state *st, PyArrayObject **arrs)
{
    PyObject *objs[3] = {co, ao, mo};
    const npy_intp want[3] = {nperseg, 2 * (nperseg / 2 + 1), 5};
    for (int i = 0; i < 3; i++) {
        if (!PyArray_Check(objs[i]) || PyArray_TYPE((PyArrayObject *)objs[i]) != NPY_DOUBLE ||
            PyArray_NDIM((PyArrayObject *)objs[i]) != 1 ||
            !PyArray_ISCARRAY((PyArrayObject *)objs[i]) ||
            PyArray_DIM((PyArrayObject *)objs[i], 0) != want[i]) {
            PyErr_SetString(DynroughError, "_welch state: carry, acc, meta must be writable "
                                           "float64 arrays of nperseg, 2*(nperseg//2+1) and 5");
            return -1;
        }
        arrs[i] = (PyArrayObject *)objs[i];
    }
    const double *meta = DATA(arrs[2]);
    for (int i = 0; i < 4; i++)
        if (!(meta[i] >= 0.0 && meta[i] < 9007199254740992.0 && meta[i] == floor(meta[i]))) {
            PyErr_SetString(DynroughError, "_welch state: corrupted counters");
            return -1;
        }
    if (nperseg < 1 || noverlap < 0) {
        PyErr_SetString(DynroughError, "nperseg must be >= 1 and noverlap >= 0");
        return -1;
    }
    memset(st, 0, sizeof *st);
    st->nperseg = (size_t)nperseg;
    st->noverlap = (size_t)noverlap;
    st->window = window;
    st->detrend = detrend;
    st->dx = dx;
    st->nseg = (size_t)meta[0];
    st->nheld = (size_t)meta[1];
    st->nseen = (unsigned long long)meta[2];
    st->varied = meta[3] != 0.0;
    st->first = meta[4];
    st->carry = DATA(arrs[0]);
    st->acc = DATA(arrs[1]);
    return 0;
}

/* _welch_update(carry, acc, meta, nperseg, noverlap, window, detrend, dx, z, nthreads) -> None */
static PyObject *py_welch_update(PyObject *self, PyObject *args)
{
    PyObject *co, *ao, *mo, *zo;
    Py_ssize_t nperseg, noverlap;
    int window, detrend, nthreads, status;
    double dx;
    PyArrayObject *arrs[3], *z = NULL;
    dr_welch_state st;
    if (!PyArg_ParseTuple(args, "OOOnniidOi", &co, &ao, &mo, &nperseg, &noverlap, &window,
                          &detrend, &dx, &zo, &nthreads))
        return NULL;
    if (welch_state_of(co, ao, mo, nperseg, noverlap, window, detrend, dx, &st, arrs))
        return NULL;
    if (!(z = in_array(zo)))
        return NULL;
    RUN_C(welch_work(1, SIZE(z) + st.nheld, st.nperseg, st.noverlap),
          status = dr_welch_update(&st, DATA(z), SIZE(z), nthreads));
    Py_DECREF(z);
    if (check_status(status))
        return NULL;
    double *meta = DATA(arrs[2]);
    meta[0] = (double)st.nseg;
    meta[1] = (double)st.nheld;
    meta[2] = (double)st.nseen;
    meta[3] = st.varied ? 1.0 : 0.0;
    meta[4] = st.first;
    Py_RETURN_NONE;
}

/* _welch_finish(carry, acc, meta, nperseg, noverlap, window, detrend, dx) -> (n, G, nseg) */
static PyObject *py_welch_finish(PyObject *self, PyObject *args)
{
    PyObject *co, *ao, *mo;
    Py_ssize_t nperseg, noverlap;
    int window, detrend, status;
    double dx;
    size_t nseg = 0;
    PyArrayObject *arrs[3], *freq = NULL, *G = NULL;
    dr_welch_state st;
    if (!PyArg_ParseTuple(args, "OOOnniid", &co, &ao, &mo, &nperseg, &noverlap, &window, &detrend,
                          &dx))
        return NULL;
    if (welch_state_of(co, ao, mo, nperseg, noverlap, window, detrend, dx, &st, arrs))
        return NULL;
    if (!(freq = new_array(nperseg / 2 + 1)) || !(G = new_array(nperseg / 2 + 1)))
        goto fail;
    Py_BEGIN_ALLOW_THREADS
    status = dr_welch_finish(&st, DATA(freq), DATA(G), &nseg);
    Py_END_ALLOW_THREADS
    if (check_status(status))
        goto fail;
    return Py_BuildValue("NNn", freq, G, (Py_ssize_t)nseg);
fail:
    Py_XDECREF(freq);
    Py_XDECREF(G);
    return NULL;
}

/* _welch_dof(nperseg, noverlap, window, nseg) -> (keff, bincorr) */
static PyObject *py_welch_dof(PyObject *self, PyObject *args)
{
    Py_ssize_t nperseg, noverlap, nseg;
    int window;
    double keff = 0.0, bc = 0.0;
    if (!PyArg_ParseTuple(args, "nnin", &nperseg, &noverlap, &window, &nseg))
        return NULL;
    if (nperseg < 1 || noverlap < 0 || nseg < 1) {
        PyErr_SetString(DynroughError, "nperseg, nseg must be >= 1 and noverlap >= 0");
        return NULL;
    }
    if (check_status(dr_welch_dof((size_t)nperseg, (size_t)noverlap, window, (size_t)nseg, &keff,
                                  &bc)))
        return NULL;
    return Py_BuildValue("dd", keff, bc);
}

/* _psd_simd(limit) -> level in use (limit < 0: only ask) */
static PyObject *py_psd_simd(PyObject *self, PyObject *args)
{
    int limit;
    if (!PyArg_ParseTuple(args, "i", &limit))
        return NULL;
    return PyLong_FromLong(dr_psd_simd(limit));
}

/* _psd_fit(n, G, dn, window, fraction, n0, mode, w_fixed) -> (G0, w1, w2, r2, nbands, mu) */
static PyObject *py_psd_fit(PyObject *self, PyObject *args)
{
    PyObject *no, *Go;
    double dn, n0, wf, out[5] = {0, 0, 0, 0, 0};
    int window, fraction, mode, status;
    PyArrayObject *n = NULL, *G = NULL, *mu = NULL;
    if (!PyArg_ParseTuple(args, "OOdiidid", &no, &Go, &dn, &window, &fraction, &n0, &mode, &wf))
        return NULL;
    if (!(n = in_array(no)) || !(G = in_array(Go)))
        goto fail;
    if (SIZE(n) != SIZE(G)) {
        PyErr_SetString(DynroughError, "n and G must have the same length");
        goto fail;
    }
    if (!(mu = new_array(PyArray_SIZE(n))))
        goto fail;
    Py_BEGIN_ALLOW_THREADS
    status = dr_psd_fit(DATA(n), DATA(G), SIZE(n), dn, window, fraction, n0, mode, wf, out, DATA(mu));
    Py_END_ALLOW_THREADS
    if (check_status(status))
        goto fail;
    Py_DECREF(n);
    Py_DECREF(G);
    return Py_BuildValue("ddddnN", out[0], out[1], out[2], out[3], (Py_ssize_t)out[4], mu);
fail:
    Py_XDECREF(n);
    Py_XDECREF(G);
    Py_XDECREF(mu);
    return NULL;
}

/* _psd_content(n, G, dn, window, fraction, n0, keff, bincorr, tol) -> (first, last) */
static PyObject *py_psd_content(PyObject *self, PyObject *args)
{
    PyObject *no, *Go;
    double dn, n0, keff, bc, tol;
    int window, fraction, status;
    size_t first = 0, last = 0;
    PyArrayObject *n = NULL, *G = NULL;
    if (!PyArg_ParseTuple(args, "OOdiidddd", &no, &Go, &dn, &window, &fraction, &n0, &keff, &bc,
                          &tol))
        return NULL;
    if (!(n = in_array(no)) || !(G = in_array(Go)))
        goto fail;
    if (SIZE(n) != SIZE(G)) {
        PyErr_SetString(DynroughError, "n and G must have the same length");
        goto fail;
    }
    Py_BEGIN_ALLOW_THREADS
    status = dr_psd_content(DATA(n), DATA(G), SIZE(n), dn, window, fraction, n0, keff, bc, tol,
                            &first, &last);
    Py_END_ALLOW_THREADS
    if (check_status(status))
        goto fail;
    Py_DECREF(n);
    Py_DECREF(G);
    return Py_BuildValue("nn", (Py_ssize_t)first, (Py_ssize_t)last);
fail:
    Py_XDECREF(n);
    Py_XDECREF(G);
    return NULL;
}

/* _window(kind, m) -> w */
static PyObject *py_window(PyObject *self, PyObject *args)
{
    int kind, status;
    Py_ssize_t m;
    PyArrayObject *w = NULL;
    if (!PyArg_ParseTuple(args, "in", &kind, &m))
        return NULL;
    if (m < 0) {
        PyErr_SetString(DynroughError, "m must be >= 0");
        return NULL;
    }
    if (!(w = new_array((npy_intp)m)))
        goto fail;
    Py_BEGIN_ALLOW_THREADS
    status = dr_window(kind, (size_t)m, DATA(w));
    Py_END_ALLOW_THREADS
    if (check_status(status))
        goto fail;
    return (PyObject *)w;
fail:
    Py_XDECREF(w);
    return NULL;
}

/* _band_average(n, G, fraction) -> (centre, lower, upper, mean, count), every band
 * from the lowest positive n to the highest, empty ones included (count 0) */
static PyObject *py_band_average(PyObject *self, PyObject *args)
{
    PyObject *no, *Go;
    int fraction, status;
    long kfirst = 0;
    size_t nb = 0;
    PyArrayObject *n = NULL, *G = NULL, *c = NULL, *lo = NULL, *hi = NULL, *mean = NULL,
                  *count = NULL;
    if (!PyArg_ParseTuple(args, "OOi", &no, &Go, &fraction))
        return NULL;
    if (!(n = in_array(no)) || !(G = in_array(Go)))
        goto fail;
    if (SIZE(n) != SIZE(G)) {
        PyErr_SetString(DynroughError, "n and G must have the same length");
        goto fail;
    }
    if (check_status(dr_band_range(DATA(n), SIZE(n), fraction, &kfirst, &nb)))
        goto fail;
    if (!(c = new_array((npy_intp)nb)) || !(lo = new_array((npy_intp)nb)) ||
        !(hi = new_array((npy_intp)nb)) || !(mean = new_array((npy_intp)nb)) ||
        !(count = new_array((npy_intp)nb)))
        goto fail;
    Py_BEGIN_ALLOW_THREADS
    status = dr_band_average(DATA(n), DATA(G), SIZE(n), fraction, kfirst, nb, DATA(c), DATA(lo),
                             DATA(hi), DATA(mean), DATA(count));
    Py_END_ALLOW_THREADS
    if (check_status(status))
        goto fail;
    Py_DECREF(n);
    Py_DECREF(G);
    return Py_BuildValue("NNNNN", c, lo, hi, mean, count);
fail:
    Py_XDECREF(n);
    Py_XDECREF(G);
    Py_XDECREF(c);
    Py_XDECREF(lo);
    Py_XDECREF(hi);
    Py_XDECREF(mean);
    Py_XDECREF(count);
    return NULL;
}

/* _fit_two_slope(n, G, n0, mode, w_fixed) -> (G0, w1, w2, r2) */
static PyObject *py_fit_two_slope(PyObject *self, PyObject *args)
{
    PyObject *no, *Go;
    double n0, wf, out[4] = {0, 0, 0, 0};
    int mode, status;
    PyArrayObject *n = NULL, *G = NULL;
    if (!PyArg_ParseTuple(args, "OOdid", &no, &Go, &n0, &mode, &wf))
        return NULL;
    if (!(n = in_array(no)) || !(G = in_array(Go)))
        goto fail;
    if (SIZE(n) != SIZE(G)) {
        PyErr_SetString(DynroughError, "n and G must have the same length");
        goto fail;
    }
    Py_BEGIN_ALLOW_THREADS
    status = dr_fit_two_slope(DATA(n), DATA(G), SIZE(n), n0, mode, wf, out);
    Py_END_ALLOW_THREADS
    if (check_status(status))
        goto fail;
    Py_DECREF(n);
    Py_DECREF(G);
    return Py_BuildValue("dddd", out[0], out[1], out[2], out[3]);
fail:
    Py_XDECREF(n);
    Py_XDECREF(G);
    return NULL;
}

/* _two_slope(n, G0, n0, w1, w2) -> G */
static PyObject *py_two_slope(PyObject *self, PyObject *args)
{
    PyObject *no;
    double G0, n0, w1, w2;
    int status;
    PyArrayObject *n = NULL, *G = NULL;
    if (!PyArg_ParseTuple(args, "Odddd", &no, &G0, &n0, &w1, &w2))
        return NULL;
    if (!(n = in_array(no)) || !(G = new_array(PyArray_SIZE(n))))
        goto fail;
    Py_BEGIN_ALLOW_THREADS
    status = dr_two_slope(DATA(n), SIZE(n), G0, n0, w1, w2, DATA(G));
    Py_END_ALLOW_THREADS
    if (check_status(status))
        goto fail;
    Py_DECREF(n);
    return (PyObject *)G;
fail:
    Py_XDECREF(n);
    Py_XDECREF(G);
    return NULL;
}

/* _loglog_interp(nt, Gt, n, extrapolate) -> G */
static PyObject *py_loglog_interp(PyObject *self, PyObject *args)
{
    PyObject *nto, *Gto, *no;
    int extrapolate, status;
    PyArrayObject *nt = NULL, *Gt = NULL, *n = NULL, *G = NULL;
    if (!PyArg_ParseTuple(args, "OOOp", &nto, &Gto, &no, &extrapolate))
        return NULL;
    if (!(nt = in_array(nto)) || !(Gt = in_array(Gto)) || !(n = in_array(no)) ||
        !(G = new_array(PyArray_SIZE(n))))
        goto fail;
    if (SIZE(nt) != SIZE(Gt)) {
        PyErr_SetString(DynroughError, "nt and Gt must have the same length");
        goto fail;
    }
    Py_BEGIN_ALLOW_THREADS
    status = dr_loglog_interp(DATA(nt), DATA(Gt), SIZE(nt), DATA(n), SIZE(n), extrapolate, DATA(G));
    Py_END_ALLOW_THREADS
    if (check_status(status))
        goto fail;
    Py_DECREF(nt);
    Py_DECREF(Gt);
    Py_DECREF(n);
    return (PyObject *)G;
fail:
    Py_XDECREF(nt);
    Py_XDECREF(Gt);
    Py_XDECREF(n);
    Py_XDECREF(G);
    return NULL;
}

/* _random_phases(seed, m) -> phi */
static PyObject *py_random_phases(PyObject *self, PyObject *args)
{
    unsigned long long seed;
    Py_ssize_t m;
    int status;
    PyArrayObject *phi = NULL;
    if (!PyArg_ParseTuple(args, "Kn", &seed, &m))
        return NULL;
    if (m < 0) {
        PyErr_SetString(DynroughError, "m must be >= 0");
        return NULL;
    }
    if (!(phi = new_array((npy_intp)m)))
        goto fail;
    Py_BEGIN_ALLOW_THREADS
    status = dr_random_phases(seed, (size_t)m, DATA(phi));
    Py_END_ALLOW_THREADS
    if (check_status(status))
        goto fail;
    return (PyObject *)phi;
fail:
    Py_XDECREF(phi);
    return NULL;
}

/* _synthesize(G, N, dx, seed) -> z, G of length N//2 + 1 */
static PyObject *py_synthesize(PyObject *self, PyObject *args)
{
    PyObject *Go;
    Py_ssize_t N;
    double dx;
    unsigned long long seed;
    int status;
    PyArrayObject *G = NULL, *z = NULL;
    if (!PyArg_ParseTuple(args, "OndK", &Go, &N, &dx, &seed))
        return NULL;
    if (N < 2) {
        PyErr_SetString(DynroughError, "N must be >= 2");
        return NULL;
    }
    if (!(G = in_array(Go)) || !(z = new_array((npy_intp)N)))
        goto fail;
    RUN_C((double)N, status = dr_synthesize(DATA(G), SIZE(G), (size_t)N, dx, seed, DATA(z)));
    if (check_status(status))
        goto fail;
    Py_DECREF(G);
    return (PyObject *)z;
fail:
    Py_XDECREF(G);
    Py_XDECREF(z);
    return NULL;
}

/* _synthesize_two_slope(G0, n0, w1, w2, nlo, nhi, N, dx, seed) -> z */
static PyObject *py_synthesize_two_slope(PyObject *self, PyObject *args)
{
    double G0, n0, w1, w2, nlo, nhi, dx;
    Py_ssize_t N;
    unsigned long long seed;
    int status;
    PyArrayObject *z = NULL;
    if (!PyArg_ParseTuple(args, "ddddddndK", &G0, &n0, &w1, &w2, &nlo, &nhi, &N, &dx, &seed))
        return NULL;
    if (N < 2) {
        PyErr_SetString(DynroughError, "N must be >= 2");
        return NULL;
    }
    if (!(z = new_array((npy_intp)N)))
        goto fail;
    RUN_C((double)N,
          status = dr_synthesize_two_slope(G0, n0, w1, w2, nlo, nhi, (size_t)N, dx, seed, DATA(z)));
    if (check_status(status))
        goto fail;
    return (PyObject *)z;
fail:
    Py_XDECREF(z);
    return NULL;
}

/* ---------------------------------------------------------------- */
/* vehicle                                                          */
/* ---------------------------------------------------------------- */
/* Vehicle wrappers.  A car is passed as six floats (ms, mt, ks, cs, kt, ct), SI. */
#define VH_CAR_FMT "dddddd"
#define VH_CAR_ARGS(c) &(c).ms, &(c).mt, &(c).ks, &(c).cs, &(c).kt, &(c).ct

/* A new C-contiguous float64 array of shape (r, c). */
static PyArrayObject *vh_new_array2(npy_intp r, npy_intp c)
{
    npy_intp dims[2] = {r, c};
    return (PyArrayObject *)PyArray_SimpleNew(2, dims, NPY_DOUBLE);
}

/* _qc_frf(ms, mt, ks, cs, kt, ct, omega) -> (Hs, Ht) complex arrays */
static PyObject *py_qc_frf(PyObject *self, PyObject *args)
{
    dr_quarter_car car;
    PyObject *wo;
    PyArrayObject *w = NULL, *hs = NULL, *ht = NULL;
    int status;
    if (!PyArg_ParseTuple(args, VH_CAR_FMT "O", VH_CAR_ARGS(car), &wo))
        return NULL;
    if (!(w = in_array(wo)) || !(hs = new_carray(PyArray_SIZE(w))) || !(ht = new_carray(PyArray_SIZE(w))))
        goto fail;
    Py_BEGIN_ALLOW_THREADS
    status = dr_qc_frf(&car, DATA(w), SIZE(w), DATA(hs), DATA(ht));
    Py_END_ALLOW_THREADS
    if (check_status(status))
        goto fail;
    Py_DECREF(w);
    return Py_BuildValue("NN", hs, ht);
fail:
    Py_XDECREF(w);
    Py_XDECREF(hs);
    Py_XDECREF(ht);
    return NULL;
}

/* _qc_tyre_force_frf(ms, mt, ks, cs, kt, ct, omega, definition) -> complex array [N/m] */
static PyObject *py_qc_tyre_force_frf(PyObject *self, PyObject *args)
{
    dr_quarter_car car;
    PyObject *wo;
    int definition, status;
    PyArrayObject *w = NULL, *t = NULL;
    if (!PyArg_ParseTuple(args, VH_CAR_FMT "Oi", VH_CAR_ARGS(car), &wo, &definition))
        return NULL;
    if (!(w = in_array(wo)) || !(t = new_carray(PyArray_SIZE(w))))
        goto fail;
    Py_BEGIN_ALLOW_THREADS
    status = dr_qc_tyre_force_frf(&car, DATA(w), SIZE(w), definition, DATA(t));
    Py_END_ALLOW_THREADS
    if (check_status(status))
        goto fail;
    Py_DECREF(w);
    return (PyObject *)t;
fail:
    Py_XDECREF(w);
    Py_XDECREF(t);
    return NULL;
}

/* _qc_response_psd(ms, mt, ks, cs, kt, ct, f, G, definition) -> tuple of DR_QC_NRESP arrays (n,) */
static PyObject *py_qc_response_psd(PyObject *self, PyObject *args)
{
    dr_quarter_car car;
    PyObject *fo, *go;
    int definition, status;
    PyArrayObject *f = NULL, *g = NULL, *out[DR_QC_NRESP] = {NULL};
    double *outp[DR_QC_NRESP];
    if (!PyArg_ParseTuple(args, VH_CAR_FMT "OOi", VH_CAR_ARGS(car), &fo, &go, &definition))
        return NULL;
    if (!(f = in_array(fo)) || !(g = in_array(go)))
        goto fail;
    if (PyArray_SIZE(f) != PyArray_SIZE(g)) {
        PyErr_SetString(PyExc_ValueError, "f and G must have the same length");
        goto fail;
    }
    /* separate arrays (not one (9, n) block): each is a field of the result */
    for (int q = 0; q < DR_QC_NRESP; q++) {
        if (!(out[q] = new_array(PyArray_SIZE(f))))
            goto fail;
        outp[q] = DATA(out[q]);
    }
    Py_BEGIN_ALLOW_THREADS
    status = dr_qc_response_psd(&car, DATA(f), DATA(g), SIZE(f), definition, outp);
    Py_END_ALLOW_THREADS
    if (check_status(status))
        goto fail;
    PyObject *tup = PyTuple_New(DR_QC_NRESP);
    if (!tup)
        goto fail;
    for (int q = 0; q < DR_QC_NRESP; q++)
        PyTuple_SET_ITEM(tup, q, (PyObject *)out[q]); /* steals the reference */
    Py_DECREF(f);
    Py_DECREF(g);
    return tup;
fail:
    Py_XDECREF(f);
    Py_XDECREF(g);
    for (int q = 0; q < DR_QC_NRESP; q++)
        Py_XDECREF(out[q]);
    return NULL;
}

/* _trapezoid(f, y) -> array (m,): integrals of the m rows of y (m, n) over f (n,) */
static PyObject *py_trapezoid(PyObject *self, PyObject *args)
{
    PyObject *fo, *yo;
    int status;
    PyArrayObject *f = NULL, *y = NULL, *out = NULL;
    if (!PyArg_ParseTuple(args, "OO", &fo, &yo))
        return NULL;
    if (!(f = in_array(fo)) || !(y = in_array(yo)))
        goto fail;
    npy_intp n = PyArray_SIZE(f);
    npy_intp m = n ? PyArray_SIZE(y) / n : 0;
    if (n == 0 || m * n != PyArray_SIZE(y)) {
        PyErr_SetString(PyExc_ValueError, "y must have shape (m, len(f)) with len(f) >= 1");
        goto fail;
    }
    if (!(out = new_array(m)))
        goto fail;
    Py_BEGIN_ALLOW_THREADS
    status = dr_trapezoid(DATA(f), (size_t)n, DATA(y), (size_t)m, DATA(out));
    Py_END_ALLOW_THREADS
    if (check_status(status))
        goto fail;
    Py_DECREF(f);
    Py_DECREF(y);
    return (PyObject *)out;
fail:
    Py_XDECREF(f);
    Py_XDECREF(y);
    Py_XDECREF(out);
    return NULL;
}

/* _expm(M) -> e^M for a square float64 matrix (n <= DR_EXPM_NMAX) */
static PyObject *py_expm(PyObject *self, PyObject *args)
{
    PyObject *mo;
    int status;
    PyArrayObject *m = NULL, *e = NULL;
    if (!PyArg_ParseTuple(args, "O", &mo))
        return NULL;
    if (!(m = in_array(mo)))
        goto fail;
    if (PyArray_NDIM(m) != 2 || PyArray_DIM(m, 0) != PyArray_DIM(m, 1)) {
        PyErr_SetString(PyExc_ValueError, "M must be a square matrix");
        goto fail;
    }
    if (!(e = vh_new_array2(PyArray_DIM(m, 0), PyArray_DIM(m, 0))))
        goto fail;
    Py_BEGIN_ALLOW_THREADS
    status = dr_expm(DATA(m), (size_t)PyArray_DIM(m, 0), DATA(e));
    Py_END_ALLOW_THREADS
    if (check_status(status))
        goto fail;
    Py_DECREF(m);
    return (PyObject *)e;
fail:
    Py_XDECREF(m);
    Py_XDECREF(e);
    return NULL;
}

/* _qc_modes(ms, mt, ks, cs, kt, ct) -> (f_undamped, f_damped, zeta) tuples of 2 floats */
static PyObject *py_qc_modes(PyObject *self, PyObject *args)
{
    dr_quarter_car car;
    double fu[2], fd[2], ze[2];
    if (!PyArg_ParseTuple(args, VH_CAR_FMT, VH_CAR_ARGS(car)))
        return NULL;
    if (check_status(dr_qc_modes(&car, fu, fd, ze)))
        return NULL;
    return Py_BuildValue("(dd)(dd)(dd)", fu[0], fu[1], fd[0], fd[1], ze[0], ze[1]);
}

/* _qc_state_space(ms, mt, ks, cs, kt, ct) -> (A (4, 4), B (4, 2)) */
static PyObject *py_qc_state_space(PyObject *self, PyObject *args)
{
    dr_quarter_car car;
    int status;
    PyArrayObject *a = NULL, *b = NULL;
    if (!PyArg_ParseTuple(args, VH_CAR_FMT, VH_CAR_ARGS(car)))
        return NULL;
    if (!(a = vh_new_array2(4, 4)) || !(b = vh_new_array2(4, 2)))
        goto fail;
    status = dr_qc_state_space(&car, DATA(a), DATA(b));
    if (check_status(status))
        goto fail;
    return Py_BuildValue("NN", a, b);
fail:
    Py_XDECREF(a);
    Py_XDECREF(b);
    return NULL;
}

/* _qc_discretize(ms, mt, ks, cs, kt, ct, dt) -> (phi, gam0, gam1, g1, g2) */
static PyObject *py_qc_discretize(PyObject *self, PyObject *args)
{
    dr_quarter_car car;
    double dt;
    int status;
    PyArrayObject *phi = NULL, *m0 = NULL, *m1 = NULL, *g1 = NULL, *g2 = NULL;
    if (!PyArg_ParseTuple(args, VH_CAR_FMT "d", VH_CAR_ARGS(car), &dt))
        return NULL;
    if (!(phi = vh_new_array2(4, 4)) || !(m0 = vh_new_array2(4, 2)) || !(m1 = vh_new_array2(4, 2)) ||
        !(g1 = vh_new_array2(4, 2)) || !(g2 = vh_new_array2(4, 2)))
        goto fail;
    status = dr_qc_discretize(&car, dt, DATA(phi), DATA(m0), DATA(m1), DATA(g1), DATA(g2));
    if (check_status(status))
        goto fail;
    return Py_BuildValue("NNNNN", phi, m0, m1, g1, g2);
fail:
    Py_XDECREF(phi);
    Py_XDECREF(m0);
    Py_XDECREF(m1);
    Py_XDECREF(g1);
    Py_XDECREF(g2);
    return NULL;
}

/* _qc_simulate(ms, mt, ks, cs, kt, ct, z, zdot|None, dt, x0|None, g)
 *   -> (out (DR_SIM_NOUT, n), lift bool (n,), n_lift); warns on lift-off */
static PyObject *py_qc_simulate(PyObject *self, PyObject *args)
{
    dr_quarter_car car;
    PyObject *zo, *zdo, *x0o;
    double dt, g;
    int status;
    size_t n_lift = 0;
    PyArrayObject *z = NULL, *zd = NULL, *x0 = NULL, *out = NULL, *lift = NULL;
    if (!PyArg_ParseTuple(args, VH_CAR_FMT "OOdOd", VH_CAR_ARGS(car), &zo, &zdo, &dt, &x0o, &g))
        return NULL;
    if (!(z = in_array(zo)))
        goto fail;
    npy_intp n = PyArray_SIZE(z);
    if (zdo != Py_None) {
        if (!(zd = in_array(zdo)))
            goto fail;
        if (PyArray_SIZE(zd) != n) {
            PyErr_SetString(PyExc_ValueError, "zdot must have the length of z");
            goto fail;
        }
    }
    if (x0o != Py_None) {
        if (!(x0 = in_array(x0o)))
            goto fail;
        if (PyArray_SIZE(x0) != 4) {
            PyErr_SetString(PyExc_ValueError, "x0 must have 4 elements");
            goto fail;
        }
    }
    if (!(out = vh_new_array2(DR_SIM_NOUT, n)) ||
        !(lift = (PyArrayObject *)PyArray_SimpleNew(1, &n, NPY_BOOL)))
        goto fail;
    {
        const double *zdp = zd ? DATA(zd) : NULL, *x0p = x0 ? DATA(x0) : NULL;
        unsigned char *lp = (unsigned char *)PyArray_DATA(lift);
        Py_BEGIN_ALLOW_THREADS
        status = dr_qc_simulate(&car, DATA(z), zdp, SIZE(z), dt, x0p, g, DATA(out), lp, &n_lift);
        Py_END_ALLOW_THREADS
    }
    if (check_status(status))
        goto fail;
    Py_DECREF(z);
    Py_XDECREF(zd);
    Py_XDECREF(x0);
    return Py_BuildValue("NNn", out, lift, (Py_ssize_t)n_lift);
fail:
    Py_XDECREF(z);
    Py_XDECREF(zd);
    Py_XDECREF(x0);
    Py_XDECREF(out);
    Py_XDECREF(lift);
    return NULL;
}

/* _iri_nsteps(n, dx, base_length) -> int */
static PyObject *py_iri_nsteps(PyObject *self, PyObject *args)
{
    Py_ssize_t n;
    double dx, base;
    if (!PyArg_ParseTuple(args, "ndd", &n, &dx, &base))
        return NULL;
    return PyLong_FromSize_t(dr_iri_nsteps(n < 0 ? 0 : (size_t)n, dx, base));
}

/* _iri(y, dx, base_length, init_length, seg_steps, nseg, restart, want_cum) -> (iri (nseg,), cum | None) */
static PyObject *py_iri(PyObject *self, PyObject *args)
{
    PyObject *yo;
    double dx, base, init;
    Py_ssize_t seg_steps, nseg;
    int restart, want_cum, status;
    PyArrayObject *y = NULL, *iri = NULL, *cum = NULL;
    if (!PyArg_ParseTuple(args, "Odddnnpp", &yo, &dx, &base, &init, &seg_steps, &nseg, &restart,
                          &want_cum))
        return NULL;
    if (seg_steps < 0 || nseg < 1) {
        PyErr_SetString(PyExc_ValueError, "seg_steps must be >= 0 and nseg >= 1");
        return NULL;
    }
    if (!(y = in_array(yo)) || !(iri = new_array(nseg)))
        goto fail;
    if (want_cum && !(cum = new_array((npy_intp)dr_iri_nsteps(SIZE(y), dx, base))))
        goto fail;
    {
        double *cp = cum ? DATA(cum) : NULL;
        Py_BEGIN_ALLOW_THREADS
        status = dr_iri(DATA(y), SIZE(y), dx, base, init, (size_t)seg_steps, (size_t)nseg, restart,
                        DATA(iri), cp);
        Py_END_ALLOW_THREADS
    }
    if (check_status(status))
        goto fail;
    Py_DECREF(y);
    if (!cum) {
        Py_INCREF(Py_None);
        return Py_BuildValue("NN", iri, Py_None);
    }
    return Py_BuildValue("NN", iri, cum);
fail:
    Py_XDECREF(y);
    Py_XDECREF(iri);
    Py_XDECREF(cum);
    return NULL;
}

/* Short calls keep the GIL: releasing and taking it back costs more than a 100 m
 * segment's kernel (measured ~0.2 us against ~1 us). */
#define VH_GIL_MIN 4096.0
#define VH_RUN(work, stmt)              \
    do {                                \
        if ((double)(work) < VH_GIL_MIN) { \
            stmt;                       \
        } else {                        \
            RUN_C(work, stmt);          \
        }                               \
    } while (0)

/* The state of a stream lives in a bytearray the Python layer owns (picklable).  Borrow
 * its bytes for one call: exactly `size` bytes (0: any size >= min), 16-byte aligned (a
 * misaligned buffer is worked on in an aligned copy). */
typedef struct {
    Py_buffer view;
    void *mem;   /* where the C core works */
    int copied;
} vh_state_buf;

static void *vh_state_begin(PyObject *obj, size_t size, size_t min, vh_state_buf *b)
{
    b->copied = 0;
    b->mem = NULL;
    if (!PyByteArray_Check(obj)) {
        PyErr_SetString(PyExc_TypeError, "state must be the bytearray of a dynrough stream");
        return NULL;
    }
    if (PyObject_GetBuffer(obj, &b->view, PyBUF_WRITABLE) < 0)
        return NULL;
    const size_t len = (size_t)b->view.len;
    if ((size && len != size) || len < min) {
        PyBuffer_Release(&b->view);
        PyErr_SetString(PyExc_ValueError, "state is not the state of a dynrough stream "
                                          "(wrong size)");
        return NULL;
    }
    if ((uintptr_t)b->view.buf % 16 == 0) {
        b->mem = b->view.buf;
        return b->mem;
    }
    b->mem = dr_malloc(len);
    if (!b->mem) {
        PyBuffer_Release(&b->view);
        PyErr_NoMemory();
        return NULL;
    }
    memcpy(b->mem, b->view.buf, len);
    b->copied = 1;
    return b->mem;
}

static void vh_state_end(vh_state_buf *b)
{
    if (b->copied) {
        memcpy(b->view.buf, b->mem, (size_t)b->view.len);
        dr_free(b->mem);
    }
    PyBuffer_Release(&b->view);
}

/* Allocate the wanted output arrays (n each) and a lift array; NULL on failure. */
static int vh_sim_outputs(unsigned mask, int want_lift, npy_intp n, PyArrayObject *arr[DR_SIM_NOUT],
                          PyArrayObject **lift, double *ptr[DR_SIM_NOUT], unsigned char **lp)
{
    for (int q = 0; q < DR_SIM_NOUT; q++) {
        arr[q] = NULL;
        ptr[q] = NULL;
    }
    *lift = NULL;
    *lp = NULL;
    for (int q = 0; q < DR_SIM_NOUT; q++)
        if (mask >> q & 1u) {
            if (!(arr[q] = new_array(n)))
                return -1;
            ptr[q] = DATA(arr[q]);
        }
    if (want_lift) {
        if (!(*lift = (PyArrayObject *)PyArray_SimpleNew(1, &n, NPY_BOOL)))
            return -1;
        *lp = (unsigned char *)PyArray_DATA(*lift);
    }
    return 0;
}

/* The caller's output arrays (a tuple of DR_SIM_NOUT arrays or None; checked in Python,
 * again here: float64, C-contiguous, writeable, n elements) and a fresh lift array. */
static int vh_sim_given(PyObject *given, unsigned mask, int want_lift, npy_intp n,
                        PyArrayObject *arr[DR_SIM_NOUT], PyArrayObject **lift,
                        double *ptr[DR_SIM_NOUT], unsigned char **lp)
{
    if (vh_sim_outputs(0, want_lift, n, arr, lift, ptr, lp) < 0)
        return -1;
    if (!PyTuple_Check(given) || PyTuple_GET_SIZE(given) != DR_SIM_NOUT) {
        PyErr_SetString(PyExc_ValueError, "out must be a tuple of 7 arrays or None");
        return -1;
    }
    for (int q = 0; q < DR_SIM_NOUT; q++) {
        if (!(mask >> q & 1u))
            continue;
        PyObject *o = PyTuple_GET_ITEM(given, q);
        PyArrayObject *a = (PyArrayObject *)o;
        if (!PyArray_Check(o) || PyArray_TYPE(a) != NPY_DOUBLE || !PyArray_IS_C_CONTIGUOUS(a)
            || !PyArray_ISWRITEABLE(a) || PyArray_SIZE(a) != n) {
            PyErr_SetString(PyExc_ValueError, "out: each output must be a writeable "
                                              "C-contiguous float64 array of the record's size");
            return -1;
        }
        Py_INCREF(o);
        arr[q] = a;
        ptr[q] = DATA(a);
    }
    return 0;
}

static void vh_sim_free(PyArrayObject *arr[DR_SIM_NOUT], PyArrayObject *lift)
{
    for (int q = 0; q < DR_SIM_NOUT; q++)
        Py_XDECREF(arr[q]);
    Py_XDECREF(lift);
}

/* (tuple of DR_SIM_NOUT arrays or None, lift or None, n_lift, nout); steals the arrays */
static PyObject *vh_sim_result(PyArrayObject *arr[DR_SIM_NOUT], PyArrayObject *lift, size_t nl,
                               size_t nout)
{
    PyObject *tup = PyTuple_New(DR_SIM_NOUT);
    if (!tup) {
        vh_sim_free(arr, lift);
        return NULL;
    }
    for (int q = 0; q < DR_SIM_NOUT; q++) {
        PyObject *o = arr[q] ? (PyObject *)arr[q] : Py_None;
        if (!arr[q])
            Py_INCREF(Py_None);
        PyTuple_SET_ITEM(tup, q, o);
    }
    PyObject *lo = lift ? (PyObject *)lift : Py_None;
    if (!lift)
        Py_INCREF(Py_None);
    return Py_BuildValue("NNnn", tup, lo, (Py_ssize_t)nl, (Py_ssize_t)nout);
}

/* _qc_run(ms, mt, ks, cs, kt, ct, z, dt, g, x0mode, x0|None, outmask, want_lift, nthreads
 *         [, out: tuple of 7 arrays or None])
 *   -> (tuple of 7 arrays or None, lift or None, n_lift, n); warns on lift-off */
static PyObject *py_qc_run(PyObject *self, PyObject *args)
{
    dr_quarter_car car;
    PyObject *zo, *x0o, *given = Py_None;
    double dt, g;
    int x0mode, want_lift, nthreads, status;
    unsigned int mask;
    size_t nl = 0;
    PyArrayObject *z = NULL, *x0 = NULL, *arr[DR_SIM_NOUT] = {NULL}, *lift = NULL;
    double *ptr[DR_SIM_NOUT];
    unsigned char *lp;
    if (!PyArg_ParseTuple(args, VH_CAR_FMT "OddiOIpi|O", VH_CAR_ARGS(car), &zo, &dt, &g,
                          &x0mode, &x0o, &mask, &want_lift, &nthreads, &given))
        return NULL;
    if (!(z = in_array(zo)))
        goto fail;
    if (x0o != Py_None) {
        if (!(x0 = in_array(x0o)))
            goto fail;
        if (PyArray_SIZE(x0) != 4) {
            PyErr_SetString(PyExc_ValueError, "x0 must have 4 elements");
            goto fail;
        }
    }
    if ((given == Py_None
         ? vh_sim_outputs(mask & DR_SIM_ALL, want_lift, PyArray_SIZE(z), arr, &lift, ptr, &lp)
         : vh_sim_given(given, mask & DR_SIM_ALL, want_lift, PyArray_SIZE(z), arr, &lift, ptr,
                        &lp)) < 0)
        goto fail;
    {
        const double *x0p = x0 ? DATA(x0) : NULL;
        const size_t n = SIZE(z);
        const double *zp = DATA(z);
        VH_RUN(n, status = dr_qc_simulate_ex(&car, zp, n, dt, g, x0mode, x0p, nthreads, ptr, lp,
                                            &nl));
    }
    if (check_status(status))
        goto fail;
    Py_DECREF(z);
    Py_XDECREF(x0);
    return vh_sim_result(arr, lift, nl, SIZE(z));
fail:
    Py_XDECREF(z);
    Py_XDECREF(x0);
    vh_sim_free(arr, lift);
    return NULL;
}

/* _qc_stream_init(ms, mt, ks, cs, kt, ct, dt, g, x0mode, x0|None, outmask) -> bytearray */
static PyObject *py_qc_stream_init(PyObject *self, PyObject *args)
{
    dr_quarter_car car;
    PyObject *x0o;
    double dt, g;
    int x0mode;
    unsigned int mask;
    PyArrayObject *x0 = NULL;
    if (!PyArg_ParseTuple(args, VH_CAR_FMT "ddiOI", VH_CAR_ARGS(car), &dt, &g, &x0mode, &x0o,
                          &mask))
        return NULL;
    if (x0o != Py_None) {
        if (!(x0 = in_array(x0o)))
            return NULL;
        if (PyArray_SIZE(x0) != 4) {
            Py_DECREF(x0);
            PyErr_SetString(PyExc_ValueError, "x0 must have 4 elements");
            return NULL;
        }
    }
    dr_qc_state st;
    const int status = dr_qc_stream_init(&st, &car, dt, g, x0mode, x0 ? DATA(x0) : NULL, mask);
    Py_XDECREF(x0);
    if (check_status(status))
        return NULL;
    return PyByteArray_FromStringAndSize((const char *)&st, sizeof st);
}

/* _qc_stream_update(state, z, want_lift, nthreads) -> as _qc_run, arrays of the most
 * samples the call can return, the first `n` valid */
static PyObject *py_qc_stream_update(PyObject *self, PyObject *args)
{
    PyObject *so, *zo;
    int want_lift, nthreads, status;
    PyArrayObject *z = NULL, *arr[DR_SIM_NOUT] = {NULL}, *lift = NULL;
    double *ptr[DR_SIM_NOUT];
    unsigned char *lp;
    size_t nl = 0, nout = 0;
    vh_state_buf sb;
    if (!PyArg_ParseTuple(args, "OOpi", &so, &zo, &want_lift, &nthreads))
        return NULL;
    if (!(z = in_array(zo)))
        return NULL;
    dr_qc_state *st = vh_state_begin(so, sizeof(dr_qc_state), 0, &sb);
    if (!st)
        goto fail;
    if (vh_sim_outputs(st->outputs & DR_SIM_ALL, want_lift,
                       (npy_intp)dr_qc_stream_max_out(st, SIZE(z)), arr, &lift, ptr, &lp) < 0) {
        vh_state_end(&sb);
        goto fail;
    }
    {
        const size_t n = SIZE(z);
        const double *zp = DATA(z);
        VH_RUN(n, status = dr_qc_stream_update(st, zp, n, nthreads, ptr, lp, &nout, &nl));
    }
    vh_state_end(&sb);
    if (check_status(status))
        goto fail;
    Py_DECREF(z);
    return vh_sim_result(arr, lift, nl, nout);
fail:
    Py_XDECREF(z);
    vh_sim_free(arr, lift);
    return NULL;
}

/* _qc_stream_finish(state, want_lift) -> as _qc_stream_update */
static PyObject *py_qc_stream_finish(PyObject *self, PyObject *args)
{
    PyObject *so;
    int want_lift, status;
    PyArrayObject *arr[DR_SIM_NOUT] = {NULL}, *lift = NULL;
    double *ptr[DR_SIM_NOUT];
    unsigned char *lp;
    size_t nl = 0, nout = 0;
    vh_state_buf sb;
    if (!PyArg_ParseTuple(args, "Op", &so, &want_lift))
        return NULL;
    dr_qc_state *st = vh_state_begin(so, sizeof(dr_qc_state), 0, &sb);
    if (!st)
        return NULL;
    if (vh_sim_outputs(st->outputs & DR_SIM_ALL, want_lift,
                       (npy_intp)dr_qc_stream_max_out(st, 0), arr, &lift, ptr, &lp) < 0) {
        vh_state_end(&sb);
        vh_sim_free(arr, lift);
        return NULL;
    }
    status = dr_qc_stream_finish(st, ptr, lp, &nout, &nl);
    vh_state_end(&sb);
    if (check_status(status)) {
        vh_sim_free(arr, lift);
        return NULL;
    }
    return vh_sim_result(arr, lift, nl, nout);
}

/* _iri_segments(y, dx, base_length, init_length, seg_steps, restart, nthreads) -> array */
static PyObject *py_iri_segments(PyObject *self, PyObject *args)
{
    PyObject *yo;
    double dx, base, init;
    Py_ssize_t seg;
    int restart, nthreads, status;
    PyArrayObject *y = NULL, *out = NULL;
    if (!PyArg_ParseTuple(args, "Odddnpi", &yo, &dx, &base, &init, &seg, &restart, &nthreads))
        return NULL;
    if (seg < 0) {
        PyErr_SetString(PyExc_ValueError, "seg_steps must be >= 0");
        return NULL;
    }
    if (!(y = in_array(yo)))
        return NULL;
    const size_t cap = dr_iri_segments_max(SIZE(y), dx, base, (size_t)seg);
    if (!(out = new_array((npy_intp)(cap ? cap : 1))))
        goto fail;
    {
        size_t nseg = 0;
        const size_t n = SIZE(y);
        const double *yp = DATA(y);
        double *op = DATA(out);
        VH_RUN(n, status = dr_iri_segments(yp, n, dx, base, init, (size_t)seg, restart, nthreads,
                                          op, &nseg));
        if (status == DR_OK && nseg != cap)
            status = DR_ERR_SIZE;
    }
    if (check_status(status))
        goto fail;
    Py_DECREF(y);
    return (PyObject *)out;
fail:
    Py_XDECREF(y);
    Py_XDECREF(out);
    return NULL;
}

/* _iri_value(y, dx, base_length, init_length, nthreads) -> float: the whole profile's IRI
 * (the short-call path of dr.iri: no array for one value) */
static PyObject *py_iri_value(PyObject *self, PyObject *args)
{
    PyObject *yo;
    double dx, base, init, v = 0.0;
    int nthreads, status;
    if (!PyArg_ParseTuple(args, "Odddi", &yo, &dx, &base, &init, &nthreads))
        return NULL;
    PyArrayObject *y = in_array(yo);
    if (!y)
        return NULL;
    {
        size_t nseg = 0;
        const size_t n = SIZE(y);
        const double *yp = DATA(y);
        VH_RUN(n, status = dr_iri_segments(yp, n, dx, base, init, 0, 0, nthreads, &v, &nseg));
    }
    Py_DECREF(y);
    if (check_status(status))
        return NULL;
    return PyFloat_FromDouble(v);
}

/* _iri_many(profiles, dx, base_length, init_length, nthreads) -> array (m,): profiles a
 * 2-D float64 array (rows) or a sequence of 1-D float64 arrays */
static PyObject *py_iri_many(PyObject *self, PyObject *args)
{
    PyObject *po, *seq = NULL;
    double dx, base, init;
    int nthreads, status = DR_OK;
    PyArrayObject *two = NULL, *out = NULL;
    const double **ptr = NULL;
    size_t *len = NULL;
    if (!PyArg_ParseTuple(args, "Odddi", &po, &dx, &base, &init, &nthreads))
        return NULL;
    Py_ssize_t m;
    double work = 0.0;
    if (PyArray_Check(po)) {
        if (!(two = in_array(po)))
            return NULL;
        if (PyArray_NDIM(two) != 2) {
            PyErr_SetString(PyExc_ValueError, "profiles must be a 2-D array (one profile a row)");
            goto fail;
        }
        m = PyArray_DIM(two, 0);
    } else {
        if (!(seq = PySequence_Fast(po, "profiles must be a sequence of arrays")))
            return NULL;
        m = PySequence_Fast_GET_SIZE(seq);
        for (Py_ssize_t i = 0; i < m; i++) {
            PyObject *a = PySequence_Fast_GET_ITEM(seq, i);
            if (!PyArray_Check(a) || PyArray_TYPE((PyArrayObject *)a) != NPY_DOUBLE ||
                PyArray_NDIM((PyArrayObject *)a) != 1 ||
                !PyArray_IS_C_CONTIGUOUS((PyArrayObject *)a)) {
                PyErr_SetString(PyExc_ValueError, "profiles must be 1-D C-contiguous float64 arrays");
                goto fail;
            }
        }
    }
    if (!(out = new_array(m)) || !(ptr = PyMem_Malloc((size_t)(m ? m : 1) * sizeof *ptr)) ||
        !(len = PyMem_Malloc((size_t)(m ? m : 1) * sizeof *len))) {
        if (!PyErr_Occurred())
            PyErr_NoMemory();
        goto fail;
    }
    for (Py_ssize_t i = 0; i < m; i++) {
        if (two) {
            len[i] = (size_t)PyArray_DIM(two, 1);
            ptr[i] = DATA(two) + (size_t)i * len[i];
        } else {
            PyArrayObject *a = (PyArrayObject *)PySequence_Fast_GET_ITEM(seq, i);
            len[i] = SIZE(a);
            ptr[i] = DATA(a);
        }
        work += (double)len[i];
    }
    {
        double *op = DATA(out);
        VH_RUN(work, status = dr_iri_many(ptr, len, (size_t)m, dx, base, init, nthreads, op));
    }
    if (check_status(status))
        goto fail;
    Py_XDECREF(two);
    Py_XDECREF(seq);
    PyMem_Free(ptr);
    PyMem_Free(len);
    return (PyObject *)out;
fail:
    Py_XDECREF(two);
    Py_XDECREF(seq);
    Py_XDECREF(out);
    PyMem_Free(ptr);
    PyMem_Free(len);
    return NULL;
}

/* _iri_stream_init(dx, base_length, init_length, seg_steps, restart) -> bytearray */
static PyObject *py_iri_stream_init(PyObject *self, PyObject *args)
{
    double dx, base, init;
    Py_ssize_t seg;
    int restart;
    if (!PyArg_ParseTuple(args, "dddnp", &dx, &base, &init, &seg, &restart))
        return NULL;
    if (seg < 0) {
        PyErr_SetString(PyExc_ValueError, "seg_steps must be >= 0");
        return NULL;
    }
    const size_t bytes = dr_iri_state_size(dx, base, init);
    if (!bytes) {
        check_status(DR_ERR_SIZE);
        return NULL;
    }
    PyObject *ba = PyByteArray_FromStringAndSize(NULL, (Py_ssize_t)bytes);
    if (!ba)
        return NULL;
    vh_state_buf sb;
    dr_iri_state *st = vh_state_begin(ba, bytes, 0, &sb);
    if (!st) {
        Py_DECREF(ba);
        return NULL;
    }
    const int status = dr_iri_init(st, bytes, dx, base, init, (size_t)seg, restart);
    vh_state_end(&sb);
    if (check_status(status)) {
        Py_DECREF(ba);
        return NULL;
    }
    return ba;
}

/* _iri_stream_update(state, y, nthreads) -> array of the segments completed */
static PyObject *py_iri_stream_update(PyObject *self, PyObject *args)
{
    PyObject *so, *yo;
    int nthreads, status;
    PyArrayObject *y = NULL, *out = NULL;
    vh_state_buf sb;
    if (!PyArg_ParseTuple(args, "OOi", &so, &yo, &nthreads))
        return NULL;
    if (!(y = in_array(yo)))
        return NULL;
    dr_iri_state *st = vh_state_begin(so, 0, dr_iri_state_size(1.0, 0.0, 1.0), &sb);
    if (!st)
        goto fail;
    const size_t cap = dr_iri_state_check(st, (size_t)sb.view.len) == DR_OK
                           ? dr_iri_max_out(st, SIZE(y)) : 0;
    if (!cap) {
        vh_state_end(&sb);
        check_status(DR_ERR_ARG);
        goto fail;
    }
    if (!(out = new_array((npy_intp)cap))) {
        vh_state_end(&sb);
        goto fail;
    }
    size_t nout = 0;
    {
        const size_t n = SIZE(y);
        const double *yp = DATA(y);
        double *op = DATA(out);
        if (dr_iri_state_check(st, (size_t)sb.view.len) != DR_OK)
            status = DR_ERR_ARG;
        else
            VH_RUN(n, status = dr_iri_update(st, yp, n, nthreads, op, cap, &nout));
    }
    vh_state_end(&sb);
    if (check_status(status))
        goto fail;
    Py_DECREF(y);
    PyObject *res = PySequence_GetSlice((PyObject *)out, 0, (Py_ssize_t)nout);
    Py_DECREF(out);
    return res;
fail:
    Py_XDECREF(y);
    Py_XDECREF(out);
    return NULL;
}

/* _iri_stream_finish(state) -> array of the last segments */
static PyObject *py_iri_stream_finish(PyObject *self, PyObject *args)
{
    PyObject *so;
    PyArrayObject *out = NULL;
    vh_state_buf sb;
    if (!PyArg_ParseTuple(args, "O", &so))
        return NULL;
    dr_iri_state *st = vh_state_begin(so, 0, dr_iri_state_size(1.0, 0.0, 1.0), &sb);
    if (!st)
        return NULL;
    const size_t cap = dr_iri_state_check(st, (size_t)sb.view.len) == DR_OK
                           ? dr_iri_max_out(st, 0) : 0;
    if (!cap) {
        vh_state_end(&sb);
        check_status(DR_ERR_ARG);
        return NULL;
    }
    if (!(out = new_array((npy_intp)cap))) {
        vh_state_end(&sb);
        return NULL;
    }
    size_t nout = 0;
    const int status = dr_iri_finish(st, DATA(out), cap, &nout);
    vh_state_end(&sb);
    if (check_status(status)) {
        Py_DECREF(out);
        return NULL;
    }
    PyObject *res = PySequence_GetSlice((PyObject *)out, 0, (Py_ssize_t)nout);
    Py_DECREF(out);
    return res;
}

/* _all_finite(a) -> bool: every element of a float64 array finite (no temporary) */
static PyObject *py_all_finite(PyObject *self, PyObject *args)
{
    PyObject *ao;
    if (!PyArg_ParseTuple(args, "O", &ao))
        return NULL;
    PyArrayObject *a = in_array(ao);
    if (!a)
        return NULL;
    int ok;
    const size_t n = SIZE(a);
    const double *p = DATA(a);
    if (n < 65536) {
        ok = dr_check_finite(p, n);
    } else {
        Py_BEGIN_ALLOW_THREADS
        ok = dr_check_finite(p, n);
        Py_END_ALLOW_THREADS
    }
    Py_DECREF(a);
    return PyBool_FromLong(ok);
}

/* _profile_z(z) -> a read-only view of z if it is a finite, C-contiguous, aligned,
 * native float64 1-D array of >= 2 elements, else None (the caller's slow path) */
static PyObject *py_profile_z(PyObject *self, PyObject *obj)
{
    if (!PyArray_CheckExact(obj))
        Py_RETURN_NONE;
    PyArrayObject *a = (PyArrayObject *)obj;
    if (PyArray_TYPE(a) != NPY_DOUBLE || PyArray_NDIM(a) != 1 || PyArray_DIM(a, 0) < 2 ||
        !PyArray_IS_C_CONTIGUOUS(a) || !PyArray_ISALIGNED(a) || !PyArray_ISNOTSWAPPED(a))
        Py_RETURN_NONE;
    const size_t n = SIZE(a);
    const double *p = DATA(a);
    int ok;
    if (n < 65536) {
        ok = dr_check_finite(p, n);
    } else {
        Py_BEGIN_ALLOW_THREADS
        ok = dr_check_finite(p, n);
        Py_END_ALLOW_THREADS
    }
    if (!ok)
        Py_RETURN_NONE;
    PyArrayObject *v = (PyArrayObject *)PyArray_View(a, NULL, NULL);
    if (!v)
        return NULL;
    PyArray_CLEARFLAGS(v, NPY_ARRAY_WRITEABLE);
    return (PyObject *)v;
}

/* _cpu_count() -> int; _simd_level() -> int; _simd_limit(level) -> previous cap */
static PyObject *py_cpu_count(PyObject *self, PyObject *noargs)
{
    return PyLong_FromLong(dr_cpu_count());
}

static PyObject *py_simd_level(PyObject *self, PyObject *noargs)
{
    return PyLong_FromLong(dr_simd_level());
}

static PyObject *py_simd_limit(PyObject *self, PyObject *args)
{
    int level;
    if (!PyArg_ParseTuple(args, "i", &level))
        return NULL;
    return PyLong_FromLong(dr_simd_limit(level));
}

/* ---------------------------------------------------------------- */
/* pavement                                                         */
/* ---------------------------------------------------------------- */
/* _beam_roots(EI, m, K, C, v, Omega) -> complex ndarray (4,), Im > 0 first */
static PyObject *py_beam_roots(PyObject *self, PyObject *args)
{
    double EI, m, K, C, v, Om;
    int status;
    PyArrayObject *k = NULL;
    if (!PyArg_ParseTuple(args, "dddddd", &EI, &m, &K, &C, &v, &Om))
        return NULL;
    if (!(k = new_carray(4)))
        return NULL;
    Py_BEGIN_ALLOW_THREADS
    status = dr_beam_roots(EI, m, K, C, v, Om, (double complex *)PyArray_DATA(k));
    Py_END_ALLOW_THREADS
    if (check_error(status)) {
        Py_DECREF(k);
        return NULL;
    }
    return (PyObject *)k;
}

/* _beam_receptance(EI, m, K, C, v, Omega) -> complex ndarray; v < 0 selects the
 * stationary closed form */
static PyObject *py_beam_receptance(PyObject *self, PyObject *args)
{
    double EI, m, K, C, v;
    PyObject *oo;
    int status;
    PyArrayObject *om = NULL, *H = NULL;
    if (!PyArg_ParseTuple(args, "dddddO", &EI, &m, &K, &C, &v, &oo))
        return NULL;
    if (!(om = in_array(oo)) || !(H = new_carray(PyArray_SIZE(om))))
        goto fail;
    Py_BEGIN_ALLOW_THREADS
    if (v < 0.0)
        status = dr_beam_receptance_stationary(EI, m, K, C, DATA(om), SIZE(om),
                                               (double complex *)PyArray_DATA(H));
    else
        status = dr_beam_receptance(EI, m, K, C, v, DATA(om), SIZE(om),
                                    (double complex *)PyArray_DATA(H));
    Py_END_ALLOW_THREADS
    if (check_error(status))
        goto fail;
    Py_DECREF(om);
    return (PyObject *)H;
fail:
    Py_XDECREF(om);
    Py_XDECREF(H);
    return NULL;
}

/* _beam_receptance_uniform(EI, m, K, C, v, dOmega, nb, step_max) -> complex ndarray (nb,) */
static PyObject *py_beam_receptance_uniform(PyObject *self, PyObject *args)
{
    double EI, m, K, C, v, dOm, smax;
    Py_ssize_t nb;
    int status;
    PyArrayObject *H = NULL;
    if (!PyArg_ParseTuple(args, "ddddddnd", &EI, &m, &K, &C, &v, &dOm, &nb, &smax))
        return NULL;
    if (nb < 1) {
        PyErr_SetString(PyExc_ValueError, "_beam_receptance_uniform: nb must be >= 1");
        return NULL;
    }
    if (!(H = new_carray(nb)))
        return NULL;
    Py_BEGIN_ALLOW_THREADS
    status = dr_beam_receptance_uniform(EI, m, K, C, v, dOm, (size_t)nb, smax,
                                        (double complex *)PyArray_DATA(H));
    Py_END_ALLOW_THREADS
    if (check_error(status)) {
        Py_DECREF(H);
        return NULL;
    }
    return (PyObject *)H;
}

/* _beam_bowl(EI, m, K, C, v, P, xi) -> ndarray */
static PyObject *py_beam_bowl(PyObject *self, PyObject *args)
{
    double EI, m, K, C, v, P;
    PyObject *xo;
    int status;
    PyArrayObject *xi = NULL, *u = NULL;
    if (!PyArg_ParseTuple(args, "ddddddO", &EI, &m, &K, &C, &v, &P, &xo))
        return NULL;
    if (!(xi = in_array(xo)) || !(u = new_array(PyArray_SIZE(xi))))
        goto fail;
    Py_BEGIN_ALLOW_THREADS
    status = dr_beam_bowl(EI, m, K, C, v, P, DATA(xi), SIZE(xi), DATA(u));
    Py_END_ALLOW_THREADS
    if (check_error(status))
        goto fail;
    Py_DECREF(xi);
    return (PyObject *)u;
fail:
    Py_XDECREF(xi);
    Py_XDECREF(u);
    return NULL;
}

/* _beam_static_shape(EI, K, P, x) -> ndarray */
static PyObject *py_beam_static_shape(PyObject *self, PyObject *args)
{
    double EI, K, P;
    PyObject *xo;
    int status;
    PyArrayObject *x = NULL, *w = NULL;
    if (!PyArg_ParseTuple(args, "dddO", &EI, &K, &P, &xo))
        return NULL;
    if (!(x = in_array(xo)) || !(w = new_array(PyArray_SIZE(x))))
        goto fail;
    Py_BEGIN_ALLOW_THREADS
    status = dr_beam_static_shape(EI, K, P, DATA(x), SIZE(x), DATA(w));
    Py_END_ALLOW_THREADS
    if (check_error(status))
        goto fail;
    Py_DECREF(x);
    return (PyObject *)w;
fail:
    Py_XDECREF(x);
    Py_XDECREF(w);
    return NULL;
}

/* _beam_decay_rate(m, K, C) -> float [1/s] */
static PyObject *py_beam_decay_rate(PyObject *self, PyObject *args)
{
    double m, K, C;
    if (!PyArg_ParseTuple(args, "ddd", &m, &K, &C))
        return NULL;
    return PyFloat_FromDouble(dr_beam_decay_rate(m, K, C));
}

/* _span_modes(EI, m, K, C, L, N) -> (k, omega, zeta, gain) */
static PyObject *py_span_modes(PyObject *self, PyObject *args)
{
    double EI, m, K, C, L, gain = 0.0;
    Py_ssize_t N;
    int status;
    PyArrayObject *k = NULL, *om = NULL, *ze = NULL;
    if (!PyArg_ParseTuple(args, "dddddn", &EI, &m, &K, &C, &L, &N))
        return NULL;
    if (N < 1) {
        PyErr_SetString(PyExc_ValueError, "_span_modes: N must be >= 1");
        return NULL;
    }
    if (!(k = new_array(N)) || !(om = new_array(N)) || !(ze = new_array(N)))
        goto fail;
    Py_BEGIN_ALLOW_THREADS
    status = dr_span_modes(EI, m, K, C, L, (size_t)N, DATA(k), DATA(om), DATA(ze), &gain);
    Py_END_ALLOW_THREADS
    if (check_error(status))
        goto fail;
    return Py_BuildValue("NNNd", k, om, ze, gain);
fail:
    Py_XDECREF(k);
    Py_XDECREF(om);
    Py_XDECREF(ze);
    return NULL;
}

/* _span_modes_for_tol(EI, K, L, tol, nmax) -> int (warns if capped) */
static PyObject *py_span_modes_for_tol(PyObject *self, PyObject *args)
{
    double EI, K, L, tol;
    Py_ssize_t nmax;
    size_t N = 0;
    if (!PyArg_ParseTuple(args, "ddddn", &EI, &K, &L, &tol, &nmax))
        return NULL;
    if (check_error(dr_span_modes_for_tol(EI, K, L, tol, nmax < 1 ? 0 : (size_t)nmax, &N)))
        return NULL;
    return PyLong_FromSize_t(N);
}

/* _span_step_coeffs(EI, m, K, C, L, v, N, d) -> (Phi (N,2,2), G0 (N,2), G1 (N,2)) */
static PyObject *py_span_step_coeffs(PyObject *self, PyObject *args)
{
    double EI, m, K, C, L, v, d;
    Py_ssize_t N;
    int status;
    PyArrayObject *Phi = NULL, *G0 = NULL, *G1 = NULL;
    if (!PyArg_ParseTuple(args, "ddddddnd", &EI, &m, &K, &C, &L, &v, &N, &d))
        return NULL;
    if (N < 1) {
        PyErr_SetString(PyExc_ValueError, "_span_step_coeffs: N must be >= 1");
        return NULL;
    }
    npy_intp d3[3] = {N, 2, 2}, d2[2] = {N, 2};
    if (!(Phi = (PyArrayObject *)PyArray_SimpleNew(3, d3, NPY_DOUBLE)) ||
        !(G0 = (PyArrayObject *)PyArray_SimpleNew(2, d2, NPY_CDOUBLE)) ||
        !(G1 = (PyArrayObject *)PyArray_SimpleNew(2, d2, NPY_CDOUBLE)))
        goto fail;
    Py_BEGIN_ALLOW_THREADS
    status = dr_span_step_coeffs(EI, m, K, C, L, v, (size_t)N, d, DATA(Phi),
                                 (double complex *)PyArray_DATA(G0),
                                 (double complex *)PyArray_DATA(G1));
    Py_END_ALLOW_THREADS
    if (check_error(status))
        goto fail;
    return Py_BuildValue("NNN", Phi, G0, G1);
fail:
    Py_XDECREF(Phi);
    Py_XDECREF(G0);
    Py_XDECREF(G1);
    return NULL;
}

/* _span_response(EI, m, K, C, L, v, x0, F, dt, N, nthreads, x, want_w)
 *   -> (w or None, W (nx, nt) or None); x None: no field */
static PyObject *py_span_response(PyObject *self, PyObject *args)
{
    double EI, m, K, C, L, v, x0, dt;
    Py_ssize_t N;
    int nth, want_w, status;
    PyObject *fo, *xo;
    PyArrayObject *F = NULL, *x = NULL, *w = NULL, *W = NULL;
    if (!PyArg_ParseTuple(args, "dddddddOdniOi", &EI, &m, &K, &C, &L, &v, &x0, &fo, &dt, &N,
                          &nth, &xo, &want_w))
        return NULL;
    if (N < 1) {
        PyErr_SetString(PyExc_ValueError, "_span_response: N must be >= 1");
        return NULL;
    }
    if (!(F = in_array(fo)))
        goto fail;
    if (xo != Py_None) {
        if (!(x = in_array(xo)))
            goto fail;
        npy_intp dims[2] = {PyArray_SIZE(x), PyArray_SIZE(F)};
        if (!(W = (PyArrayObject *)PyArray_SimpleNew(2, dims, NPY_DOUBLE)))
            goto fail;
    }
    if (want_w && !(w = new_array(PyArray_SIZE(F))))
        goto fail;
    RUN_C((double)N * (double)SIZE(F),
          status = dr_span_response(EI, m, K, C, L, v, x0, DATA(F), SIZE(F), dt, (size_t)N, nth,
                                    x ? DATA(x) : NULL, x ? SIZE(x) : 0, w ? DATA(w) : NULL,
                                    W ? DATA(W) : NULL));
    if (check_error(status))
        goto fail;
    Py_DECREF(F);
    Py_XDECREF(x);
    if (!w) {
        Py_INCREF(Py_None);
        w = (PyArrayObject *)Py_None;
    }
    if (!W) {
        Py_INCREF(Py_None);
        W = (PyArrayObject *)Py_None;
    }
    return Py_BuildValue("NN", w, W);
fail:
    Py_XDECREF(F);
    Py_XDECREF(x);
    Py_XDECREF(w);
    Py_XDECREF(W);
    return NULL;
}

/* _beam_receptance_foh(EI, m, K, C, v, dt, P) -> complex (P//2+1,) */
static PyObject *py_beam_receptance_foh(PyObject *self, PyObject *args)
{
    double EI, m, K, C, v, dt;
    Py_ssize_t P;
    int status;
    if (!PyArg_ParseTuple(args, "ddddddn", &EI, &m, &K, &C, &v, &dt, &P))
        return NULL;
    if (P < 2) {
        PyErr_SetString(PyExc_ValueError, "_beam_receptance_foh: P must be >= 2");
        return NULL;
    }
    PyArrayObject *H = new_carray(P / 2 + 1);
    if (!H)
        return NULL;
    RUN_C(P, status = dr_beam_receptance_foh(EI, m, K, C, v, dt, (size_t)P,
                                              (double complex *)PyArray_DATA(H)));
    if (check_error(status)) {
        Py_DECREF(H);
        return NULL;
    }
    return (PyObject *)H;
}

/* _beam_foh_size(EI, m, K, C, v, dt) -> exact receptance evaluations */
static PyObject *py_beam_foh_size(PyObject *self, PyObject *args)
{
    double EI, m, K, C, v, dt;
    size_t n = 0;
    if (!PyArg_ParseTuple(args, "dddddd", &EI, &m, &K, &C, &v, &dt))
        return NULL;
    if (check_error(dr_beam_foh_size(EI, m, K, C, v, dt, &n)))
        return NULL;
    return PyLong_FromSize_t(n);
}

/* _beam_foh_kernel(EI, m, K, C, v, dt, P) -> (c, tail) */
static PyObject *py_beam_foh_kernel(PyObject *self, PyObject *args)
{
    double EI, m, K, C, v, dt, tail = 0.0;
    Py_ssize_t P;
    int status;
    if (!PyArg_ParseTuple(args, "ddddddn", &EI, &m, &K, &C, &v, &dt, &P))
        return NULL;
    if (P < 2) {
        PyErr_SetString(PyExc_ValueError, "_beam_foh_kernel: P must be >= 2");
        return NULL;
    }
    PyArrayObject *c = new_array(P);
    if (!c)
        return NULL;
    RUN_C(P, status = dr_beam_foh_kernel(EI, m, K, C, v, dt, (size_t)P, DATA(c), &tail));
    if (check_error(status)) {
        Py_DECREF(c);
        return NULL;
    }
    return Py_BuildValue("Nd", c, tail);
}

/* ---------------------------------------------------------------- */
/* coupling                                                         */
/* ---------------------------------------------------------------- */
/* pack a sequence of k floats into out[k]; -1 with an exception set */
static int coupling_pack(PyObject *seq, double *out, Py_ssize_t k, const char *what)
{
    PyArrayObject *a = in_array(seq);
    if (!a)
        return -1;
    if (PyArray_SIZE(a) != k) {
        PyErr_Format(PyExc_ValueError, "%s must have %zd numbers", what, k);
        Py_DECREF(a);
        return -1;
    }
    memcpy(out, PyArray_DATA(a), (size_t)k * sizeof(double));
    Py_DECREF(a);
    return 0;
}

/* _coupling_transfer(T, H, order) -> rows complex (3, nb) */
static PyObject *py_coupling_transfer(PyObject *self, PyObject *args)
{
    PyObject *to, *ho;
    int order, status;
    PyArrayObject *t = NULL, *h = NULL, *rows = NULL;
    if (!PyArg_ParseTuple(args, "OOi", &to, &ho, &order))
        return NULL;
    if (!(t = in_carray(to)) || !(h = in_carray(ho)))
        goto fail;
    if (PyArray_SIZE(t) != PyArray_SIZE(h)) {
        PyErr_SetString(PyExc_ValueError, "_coupling_transfer: T and H must have the same size");
        goto fail;
    }
    npy_intp dims[2] = {3, PyArray_SIZE(t)};
    if (!(rows = (PyArrayObject *)PyArray_SimpleNew(2, dims, NPY_CDOUBLE)))
        goto fail;
    Py_BEGIN_ALLOW_THREADS
    status = dr_coupling_transfer((const double complex *)PyArray_DATA(t),
                                  (const double complex *)PyArray_DATA(h), SIZE(t), order,
                                  (double complex *)PyArray_DATA(rows));
    Py_END_ALLOW_THREADS
    if (check_status(status))
        goto fail;
    Py_DECREF(t);
    Py_DECREF(h);
    return (PyObject *)rows;
fail:
    Py_XDECREF(t);
    Py_XDECREF(h);
    Py_XDECREF(rows);
    return NULL;
}

/* _coupled_span_modes(beam4, L, tol, max_modes) -> int */
static PyObject *py_coupled_span_modes(PyObject *self, PyObject *args)
{
    PyObject *bo;
    double L, tol, beam[4];
    Py_ssize_t maxm;
    size_t modes = 0;
    if (!PyArg_ParseTuple(args, "Oddn", &bo, &L, &tol, &maxm))
        return NULL;
    if (coupling_pack(bo, beam, 4, "beam"))
        return NULL;
    int status = dr_coupled_span_modes(beam, L, tol, maxm < 1 ? 0 : (size_t)maxm, &modes);
    if (check_error(status))
        return NULL;
    return PyLong_FromSize_t(modes); /* capped (DR_WARN_TRUNCATED) is modes == max_modes */
}

/* _coupled_span(car6, beam4, L, xs, speed, g, z0, dx, modes, ppc, order, slope0)
 *   -> (zd, w, force, zs, zt, nsub, lifted) ; lift-off is returned (lifted = 1), not warned */
static PyObject *py_coupled_span(PyObject *self, PyObject *args)
{
    PyObject *co, *bo, *zo;
    double car[6], beam[4], L, xs, speed, g, dx, ppc, slope0;
    Py_ssize_t modes;
    size_t nsub = 0;
    int status, order;
    PyArrayObject *z = NULL, *o[5] = {NULL, NULL, NULL, NULL, NULL};
    if (!PyArg_ParseTuple(args, "OOddddOdndid", &co, &bo, &L, &xs, &speed, &g, &zo, &dx, &modes,
                          &ppc, &order, &slope0))
        return NULL;
    if (coupling_pack(co, car, 6, "car") || coupling_pack(bo, beam, 4, "beam"))
        return NULL;
    if (modes < 0) {
        PyErr_SetString(PyExc_ValueError, "_coupled_span: modes must be >= 0");
        return NULL;
    }
    if (!(z = in_array(zo)))
        goto fail;
    for (int i = 0; i < 5; i++)
        if (!(o[i] = new_array(PyArray_SIZE(z))))
            goto fail;
    RUN_C((double)SIZE(z) * (double)(modes + 4),
          status = dr_coupled_span(car, beam, L, xs, speed, g, DATA(z), SIZE(z), dx,
                                   (size_t)modes, ppc, order, slope0, DATA(o[0]), DATA(o[1]),
                                   DATA(o[2]), DATA(o[3]), DATA(o[4]), &nsub));
    if (status < 0 && check_status(status))
        goto fail;
    Py_DECREF(z);
    return Py_BuildValue("NNNNNni", o[0], o[1], o[2], o[3], o[4], (Py_ssize_t)nsub,
                         status == DR_WARN_LIFTOFF);
fail:
    Py_XDECREF(z);
    for (int i = 0; i < 5; i++)
        Py_XDECREF(o[i]);
    return NULL;
}

/* _coupled_span_substeps(car6, beam4, L, speed, dx, modes, ppc) -> nsub */
static PyObject *py_coupled_span_substeps(PyObject *self, PyObject *args)
{
    PyObject *co, *bo;
    double car[6], beam[4], L, v, dx, ppc;
    Py_ssize_t modes;
    size_t nsub = 0;
    if (!PyArg_ParseTuple(args, "OOdddnd", &co, &bo, &L, &v, &dx, &modes, &ppc))
        return NULL;
    if (coupling_pack(co, car, 6, "car") || coupling_pack(bo, beam, 4, "beam"))
        return NULL;
    if (modes < 0) {
        PyErr_SetString(PyExc_ValueError, "modes must be >= 0");
        return NULL;
    }
    if (check_status(dr_coupled_span_substeps(car, beam, L, v, dx, (size_t)modes, ppc, &nsub)))
        return NULL;
    return PyLong_FromSize_t(nsub);
}

/* _coupled_span_state(modes, slope0) -> state (float64 array, picklable) */
static PyObject *py_coupled_span_state(PyObject *self, PyObject *args)
{
    Py_ssize_t modes;
    double slope0;
    if (!PyArg_ParseTuple(args, "nd", &modes, &slope0))
        return NULL;
    if (modes < 0) {
        PyErr_SetString(PyExc_ValueError, "_coupled_span_state: modes must be >= 0");
        return NULL;
    }
    PyArrayObject *st = new_array((npy_intp)dr_coupled_span_state_size((size_t)modes));
    if (!st)
        return NULL;
    if (check_status(dr_coupled_span_init((size_t)modes, slope0, DATA(st)))) {
        Py_DECREF(st);
        return NULL;
    }
    return (PyObject *)st;
}

/* _coupled_span_run(car6, beam4, L, xs, speed, g, dx, modes, ppc, order, state, z0, finish)
 *   -> (zd, w, force, zs, zt, lifted): state (writable float64) is advanced in place; with
 *   finish = 1, z0 must be empty and the last sample is emitted */
static PyObject *py_coupled_span_run(PyObject *self, PyObject *args)
{
    PyObject *co, *bo, *so, *zo;
    double car[6], beam[4], L, xs, speed, g, dx, ppc;
    Py_ssize_t modes;
    int order, finish, status;
    size_t nout = 0;
    PyArrayObject *z = NULL, *o[5] = {NULL, NULL, NULL, NULL, NULL};
    if (!PyArg_ParseTuple(args, "OOdddddndiOOi", &co, &bo, &L, &xs, &speed, &g, &dx, &modes,
                          &ppc, &order, &so, &zo, &finish))
        return NULL;
    if (coupling_pack(co, car, 6, "car") || coupling_pack(bo, beam, 4, "beam"))
        return NULL;
    if (modes < 0 || !PyArray_Check(so) || PyArray_TYPE((PyArrayObject *)so) != NPY_DOUBLE ||
        !PyArray_IS_C_CONTIGUOUS((PyArrayObject *)so) ||
        !PyArray_ISWRITEABLE((PyArrayObject *)so) ||
        (size_t)PyArray_SIZE((PyArrayObject *)so) != dr_coupled_span_state_size((size_t)modes)) {
        PyErr_SetString(PyExc_ValueError, "_coupled_span_run: bad state array");
        return NULL;
    }
    double *state = DATA((PyArrayObject *)so);
    if (!(z = in_array(zo)))
        goto fail;
    const npy_intp nz = PyArray_SIZE(z), no = finish ? 1 : nz;
    for (int i = 0; i < 5; i++)
        if (!(o[i] = new_array(no)))
            goto fail;
    if (finish)
        RUN_C(0, status = dr_coupled_span_finish(car, beam, L, xs, speed, g, dx, (size_t)modes,
                                                 ppc, order, state, DATA(o[0]), DATA(o[1]),
                                                 DATA(o[2]), DATA(o[3]), DATA(o[4]), &nout));
    else
        RUN_C((double)nz * (double)(modes + 4),
              status = dr_coupled_span_update(car, beam, L, xs, speed, g, dx, (size_t)modes, ppc,
                                              order, state, DATA(z), SIZE(z), DATA(o[0]),
                                              DATA(o[1]), DATA(o[2]), DATA(o[3]), DATA(o[4]),
                                              &nout, NULL));
    if (status < 0 && check_status(status))
        goto fail;
    Py_DECREF(z);
    PyObject *res = PyTuple_New(6);
    if (!res)
        goto fail2;
    for (int i = 0; i < 5; i++) {
        /* a view of the first nout entries */
        PyObject *sl = PySequence_GetSlice((PyObject *)o[i], 0, (Py_ssize_t)nout);
        Py_DECREF(o[i]);
        o[i] = NULL;
        if (!sl) {
            Py_DECREF(res);
            goto fail2;
        }
        PyTuple_SET_ITEM(res, i, sl);
    }
    PyTuple_SET_ITEM(res, 5, PyLong_FromLong(status == DR_WARN_LIFTOFF));
    return res;
fail:
    Py_XDECREF(z);
fail2:
    for (int i = 0; i < 5; i++)
        Py_XDECREF(o[i]);
    return NULL;
}

/* _road_kernels(car6, beam4, v, dt, order, P, tol) -> (kF, kw, h0, lead, tail) */
static PyObject *py_road_kernels(PyObject *self, PyObject *args)
{
    PyObject *co, *bo;
    double car[6], beam[4], v, dt, tol, h0 = 0.0, tail = 0.0;
    int order, status;
    Py_ssize_t P;
    size_t lead = 0, len = 0;
    if (!PyArg_ParseTuple(args, "OOddind", &co, &bo, &v, &dt, &order, &P, &tol))
        return NULL;
    if (coupling_pack(co, car, 6, "car") || coupling_pack(bo, beam, 4, "beam"))
        return NULL;
    if (P < 64) {
        PyErr_SetString(PyExc_ValueError, "_road_kernels: P must be >= 64");
        return NULL;
    }
    PyArrayObject *kF = new_array(P), *kw = new_array(P);
    if (!kF || !kw)
        goto fail;
    RUN_C(P, status = dr_road_kernels(car, beam, v, dt, order, (size_t)P, tol, DATA(kF), DATA(kw),
                                      &h0, &lead, &len, &tail));
    if (status < 0 && check_status(status))
        goto fail;
    return Py_BuildValue("NNdnnd", kF, kw, h0, (Py_ssize_t)lead, (Py_ssize_t)len, tail);
fail:
    Py_XDECREF(kF);
    Py_XDECREF(kw);
    return NULL;
}

static void fir_capsule_free(PyObject *cap)
{
    dr_fir_plan_destroy((dr_fir_plan *)PyCapsule_GetPointer(cap, "dynrough.fir_plan"));
}

/* _fir_plan(kernels (nk, L), B, lines) -> capsule */
static PyObject *py_fir_plan(PyObject *self, PyObject *args)
{
    PyObject *ko;
    Py_ssize_t B;
    int status, lines;
    dr_fir_plan *plan = NULL;
    if (!PyArg_ParseTuple(args, "Oni", &ko, &B, &lines))
        return NULL;
    PyArrayObject *k = in_array(ko);
    if (!k)
        return NULL;
    if (PyArray_NDIM(k) != 2 || B < PyArray_DIM(k, 1)) {
        PyErr_SetString(PyExc_ValueError, "_fir_plan: kernels must be 2-D (nk, L), B >= L");
        Py_DECREF(k);
        return NULL;
    }
    RUN_C(0, status = dr_fir_plan_create(DATA(k), (size_t)PyArray_DIM(k, 0),
                                         (size_t)PyArray_DIM(k, 1), (size_t)B, lines, &plan));
    Py_DECREF(k);
    if (check_status(status))
        return NULL;
    PyObject *cap = PyCapsule_New(plan, "dynrough.fir_plan", fir_capsule_free);
    if (!cap)
        dr_fir_plan_destroy(plan);
    return cap;
}

/* _fir_run(plan, hist, x, nthreads) -> y (nk, n); hist (float64, contiguous, writable,
 * length L - 1) is replaced by the last L - 1 inputs */
static PyObject *py_fir_run(PyObject *self, PyObject *args)
{
    PyObject *cap, *ho, *xo;
    int nthreads, status;
    if (!PyArg_ParseTuple(args, "OOOi", &cap, &ho, &xo, &nthreads))
        return NULL;
    const dr_fir_plan *plan = PyCapsule_GetPointer(cap, "dynrough.fir_plan");
    if (!plan)
        return NULL;
    if (!PyArray_Check(ho) || PyArray_TYPE((PyArrayObject *)ho) != NPY_DOUBLE ||
        !PyArray_IS_C_CONTIGUOUS((PyArrayObject *)ho) ||
        !PyArray_ISWRITEABLE((PyArrayObject *)ho) ||
        (size_t)PyArray_SIZE((PyArrayObject *)ho) != dr_fir_plan_length(plan) - 1) {
        PyErr_SetString(PyExc_ValueError,
                        "_fir_run: hist must be a writable contiguous float64 array of L - 1");
        return NULL;
    }
    PyArrayObject *x = in_array(xo), *y = NULL;
    if (!x)
        return NULL;
    npy_intp dims[2] = {(npy_intp)dr_fir_plan_count(plan), PyArray_SIZE(x)};
    if (!(y = (PyArrayObject *)PyArray_SimpleNew(2, dims, NPY_DOUBLE))) {
        Py_DECREF(x);
        return NULL;
    }
    RUN_C((double)dims[1] * (double)dims[0],
          status = dr_fir_run(plan, DATA((PyArrayObject *)ho), DATA(x), SIZE(x), DATA(y),
                              nthreads));
    Py_DECREF(x);
    if (check_status(status)) {
        Py_DECREF(y);
        return NULL;
    }
    return (PyObject *)y;
}

/* ---------------------------------------------------------------- */
/* io: the tokenizer and formatter of profile files                  */
/* ---------------------------------------------------------------- */

/* A 1-D C-contiguous array of the given type and at least n elements, else NULL
 * with a ValueError naming `what`. Borrowed: no new reference. */
static PyArrayObject *io_array(PyObject *o, int type, npy_intp n, int writable, const char *what)
{
    if (!PyArray_Check(o) || PyArray_TYPE((PyArrayObject *)o) != type ||
        PyArray_NDIM((PyArrayObject *)o) != 1 || !PyArray_IS_C_CONTIGUOUS((PyArrayObject *)o) ||
        PyArray_SIZE((PyArrayObject *)o) < n ||
        (writable && !PyArray_ISWRITEABLE((PyArrayObject *)o))) {
        PyErr_Format(PyExc_ValueError, "_tok: %s must be a contiguous%s 1-D array of %zd+ elements",
                     what, writable ? " writable" : "", (Py_ssize_t)n);
        return NULL;
    }
    return (PyArrayObject *)o;
}

/* _tok_parse(buf, start, end, final, delim, decimal, comment, eol, free, trailing, max_line,
 *            mul, exp10, state, cols, row0, max_record, map_rec, map_line)
 *   -> (consumed_to, err)
 * buf: bytes-like; parses buf[start:end]; consumed_to an offset in buf; state an int64
 * array (line, record, col, last_line, nmap) updated in place; cols a tuple of float64
 * arrays (or None) of at least max_record - row0 elements; err None or
 * (kind, line, field, offset, length, count) with offset in buf. */
static PyObject *py_tok_parse(PyObject *self, PyObject *args)
{
    Py_buffer view;
    Py_ssize_t start, end, max_line, row0, max_record;
    int final, delim, decimal, comment, eol, free_format, trailing, status;
    PyObject *mulo, *expo, *stateo, *colso, *mro, *mlo;
    if (!PyArg_ParseTuple(args, "y*nniiiiiiinOOOOnnOO", &view, &start, &end, &final, &delim,
                          &decimal, &comment, &eol, &free_format, &trailing, &max_line, &mulo,
                          &expo, &stateo, &colso, &row0, &max_record, &mro, &mlo))
        return NULL;
    PyObject *result = NULL;
    double **cols = NULL;
    if (start < 0 || end < start || end > view.len || max_line < 1 || row0 < 0 ||
        max_record < row0 || !PyTuple_Check(colso) || PyTuple_GET_SIZE(colso) < 1 ||
        PyTuple_GET_SIZE(colso) > DR_TOK_MAX_COLS) {
        PyErr_SetString(PyExc_ValueError, "_tok_parse: bad offsets, sizes or columns");
        goto done;
    }
    Py_ssize_t nc = PyTuple_GET_SIZE(colso);
    PyArrayObject *mul = io_array(mulo, NPY_INT64, nc, 0, "mul");
    PyArrayObject *ex = mul ? io_array(expo, NPY_INT, nc, 0, "exp10") : NULL;
    PyArrayObject *st = ex ? io_array(stateo, NPY_INT64, 5, 1, "state") : NULL;
    PyArrayObject *mr = st ? io_array(mro, NPY_INT64, 1, 1, "map_rec") : NULL;
    PyArrayObject *ml = mr ? io_array(mlo, NPY_INT64, PyArray_SIZE(mr), 1, "map_line") : NULL;
    if (!ml)
        goto done;
    if (!(cols = PyMem_Calloc((size_t)nc, sizeof *cols))) {
        PyErr_NoMemory();
        goto done;
    }
    for (Py_ssize_t c = 0; c < nc; c++) {
        PyObject *co = PyTuple_GET_ITEM(colso, c);
        if (co == Py_None)
            continue;
        PyArrayObject *a = io_array(co, NPY_DOUBLE, max_record - row0, 1, "a column");
        if (!a)
            goto done;
        cols[c] = (double *)PyArray_DATA(a);
    }
    int64_t *sv = (int64_t *)PyArray_DATA(st);
    dr_tok_state state = {sv[0], sv[1], sv[2], sv[3], sv[4]};
    dr_tok_opts o = {delim, decimal, comment, eol, free_format, trailing, (size_t)nc,
                     (size_t)max_line, (const int64_t *)PyArray_DATA(mul),
                     (const int *)PyArray_DATA(ex)};
    dr_tok_error err;
    size_t used = 0;
    const char *base = (const char *)view.buf + start;
    RUN_C((double)(end - start) / 16.0,
          status = dr_tok_parse(&o, &state, base, (size_t)(end - start), final, cols, row0,
                                max_record, (int64_t *)PyArray_DATA(mr),
                                (int64_t *)PyArray_DATA(ml), PyArray_SIZE(mr), &used, &err));
    if (check_status(status))
        goto done;
    sv[0] = state.line;
    sv[1] = state.record;
    sv[2] = state.col;
    sv[3] = state.last_line;
    sv[4] = state.nmap;
    if (err.kind == DR_TOK_OK)
        result = Py_BuildValue("(nO)", start + (Py_ssize_t)used, Py_None);
    else
        result = Py_BuildValue("(n(iLLnnL))", start + (Py_ssize_t)used, err.kind,
                               (long long)err.line, (long long)err.field,
                               start + (Py_ssize_t)err.offset, (Py_ssize_t)err.length,
                               (long long)err.count);
done:
    PyMem_Free(cols);
    PyBuffer_Release(&view);
    return result;
}

/* _tok_number(token, decimal, mul, exp10) -> (status, value) */
static PyObject *py_tok_number(PyObject *self, PyObject *args)
{
    Py_buffer view;
    int decimal, exp10;
    long long mul;
    if (!PyArg_ParseTuple(args, "y*iLi", &view, &decimal, &mul, &exp10))
        return NULL;
    double v = 0.0;
    int status = dr_tok_number((const char *)view.buf, (size_t)view.len, decimal, (int64_t)mul,
                               exp10, &v);
    PyBuffer_Release(&view);
    return Py_BuildValue("(id)", status, v);
}

/* _tok_format(value, mul, exp10) -> str */
static PyObject *py_tok_format(PyObject *self, PyObject *args)
{
    double v;
    long long mul;
    int exp10;
    if (!PyArg_ParseTuple(args, "dLi", &v, &mul, &exp10))
        return NULL;
    char out[DR_TOK_FIELD_MAX];
    size_t len = 0;
    if (check_status(dr_tok_format(v, (int64_t)mul, exp10, out, sizeof out, &len)))
        return NULL;
    return PyUnicode_FromStringAndSize(out, (Py_ssize_t)len);
}

/* _tok_format_rows(cols, mul, exp10, delim) -> (bytes, rows, status, bad_col)
 * cols a tuple of equal-length float64 arrays; stops at the first value it cannot write. */
static PyObject *py_tok_format_rows(PyObject *self, PyObject *args)
{
    PyObject *colso, *mulo, *expo;
    int delim, status = DR_OK;
    if (!PyArg_ParseTuple(args, "OOOi", &colso, &mulo, &expo, &delim))
        return NULL;
    if (!PyTuple_Check(colso) || PyTuple_GET_SIZE(colso) < 1 ||
        PyTuple_GET_SIZE(colso) > DR_TOK_MAX_COLS) {
        PyErr_SetString(PyExc_ValueError, "_tok_format_rows: cols must be a tuple of arrays");
        return NULL;
    }
    Py_ssize_t nc = PyTuple_GET_SIZE(colso), n = -1;
    PyArrayObject *mul = io_array(mulo, NPY_INT64, nc, 0, "mul");
    PyArrayObject *ex = mul ? io_array(expo, NPY_INT, nc, 0, "exp10") : NULL;
    if (!ex)
        return NULL;
    const double **cols = PyMem_Calloc((size_t)nc, sizeof *cols);
    if (!cols)
        return PyErr_NoMemory();
    PyObject *out = NULL, *result = NULL;
    for (Py_ssize_t c = 0; c < nc; c++) {
        PyObject *co = PyTuple_GET_ITEM(colso, c);
        if (!PyArray_Check(co) || (n >= 0 && PyArray_SIZE((PyArrayObject *)co) != n)) {
            PyErr_SetString(PyExc_ValueError, "_tok_format_rows: columns of equal length");
            goto done;
        }
        n = PyArray_SIZE((PyArrayObject *)co);
        if (!io_array(co, NPY_DOUBLE, n, 0, "a column"))
            goto done;
        cols[c] = (const double *)PyArray_DATA((PyArrayObject *)co);
    }
    size_t cap = (size_t)n * ((size_t)nc * (DR_TOK_FIELD_MAX + 1)) + (size_t)nc * (DR_TOK_FIELD_MAX + 1) + 1;
    if (!(out = PyBytes_FromStringAndSize(NULL, (Py_ssize_t)cap)))
        goto done;
    size_t len = 0, rows = 0, bad = 0;
    char *buf = PyBytes_AS_STRING(out);
    RUN_C((double)n * (double)nc,
          status = dr_tok_format_rows(cols, (size_t)nc, (size_t)n, (const int64_t *)PyArray_DATA(mul),
                                      (const int *)PyArray_DATA(ex), delim, buf, cap, &len, &rows,
                                      &bad));
    if (status == DR_ERR_INTERRUPTED || status == DR_ERR_ARG) {
        check_status(status);
        goto done;
    }
    if (_PyBytes_Resize(&out, (Py_ssize_t)len) < 0)
        goto done;
    result = Py_BuildValue("(Onin)", out, (Py_ssize_t)rows, status, (Py_ssize_t)bad);
done:
    Py_XDECREF(out);
    PyMem_Free((void *)cols);
    return result;
}

/* _tok_stations(x, prev, x0, dx, i0, grid)
 *   -> (first_nan, first_step, dmin, dmax, step_dev, step_at, drift, drift_at) */
static PyObject *py_tok_stations(PyObject *self, PyObject *args)
{
    PyObject *xo;
    double prev, x0, dx;
    long long i0;
    int grid, status;
    if (!PyArg_ParseTuple(args, "OdddLi", &xo, &prev, &x0, &dx, &i0, &grid))
        return NULL;
    PyArrayObject *x = in_array(xo);
    if (!x)
        return NULL;
    dr_tok_grid g;
    RUN_C(0, status = dr_tok_stations(DATA(x), SIZE(x), prev, x0, dx, (int64_t)i0, grid, &g));
    Py_DECREF(x);
    if (check_status(status))
        return NULL;
    return Py_BuildValue("(nndddndn)", (Py_ssize_t)g.first_nan, (Py_ssize_t)g.first_step, g.dmin,
                         g.dmax, g.step_dev, (Py_ssize_t)g.step_at, g.drift, (Py_ssize_t)g.drift_at);
}

/* ---------------------------------------------------------------- */
/* inertial profiler                                                */
/* ---------------------------------------------------------------- */

/* A 2-D float64 array (rows, n) C-contiguous; NULL with an exception set. */
static PyArrayObject *in_array2(PyObject *obj, const char *what)
{
    PyArrayObject *a = in_array(obj);
    if (a && PyArray_NDIM(a) != 2) {
        PyErr_Format(PyExc_ValueError, "%s must be 2-dimensional", what);
        Py_DECREF(a);
        return NULL;
    }
    return a;
}

/* The sos array (ns, 6), 1 <= ns <= DR_BUTTER_MAX_ORDER. */
static PyArrayObject *in_sos(PyObject *obj, size_t *ns)
{
    PyArrayObject *a = in_array2(obj, "sos");
    if (!a)
        return NULL;
    if (PyArray_DIM(a, 1) != 6 || PyArray_DIM(a, 0) < 1 || PyArray_DIM(a, 0) > DR_BUTTER_MAX_ORDER) {
        PyErr_SetString(PyExc_ValueError, "sos must have shape (ns, 6), 1 <= ns <= 8");
        Py_DECREF(a);
        return NULL;
    }
    *ns = (size_t)PyArray_DIM(a, 0);
    return a;
}

/* _butter_sos(order, wn, highpass) -> ndarray (ns, 6) */
static PyObject *py_butter_sos(PyObject *self, PyObject *args)
{
    int order, hp;
    double wn;
    if (!PyArg_ParseTuple(args, "idp", &order, &wn, &hp))
        return NULL;
    if (order < 1 || order > DR_BUTTER_MAX_ORDER) {
        PyErr_SetString(PyExc_ValueError, "_butter_sos: order must be 1..8");
        return NULL;
    }
    npy_intp dims[2] = {(npy_intp)dr_butter_nsections(order), 6};
    PyArrayObject *out = (PyArrayObject *)PyArray_SimpleNew(2, dims, NPY_DOUBLE);
    if (!out)
        return NULL;
    if (check_status(dr_butter_sos(order, wn, hp, DATA(out)))) {
        Py_DECREF(out);
        return NULL;
    }
    return (PyObject *)out;
}

/* _sos_filter(sos, x, zi) -> (y, zf); zi None: at rest */
static PyObject *py_sos_filter(PyObject *self, PyObject *args)
{
    PyObject *so, *xo, *zo;
    size_t ns = 0;
    int status;
    PyArrayObject *sos = NULL, *x = NULL, *zi = NULL, *y = NULL, *zf = NULL;
    if (!PyArg_ParseTuple(args, "OOO", &so, &xo, &zo))
        return NULL;
    if (!(sos = in_sos(so, &ns)) || !(x = in_array(xo)) || !(y = new_array(PyArray_SIZE(x))) ||
        !(zf = new_array((npy_intp)(2 * ns))))
        goto fail;
    if (zo != Py_None) {
        if (!(zi = in_array(zo)))
            goto fail;
        if (SIZE(zi) != 2 * ns) {
            PyErr_SetString(PyExc_ValueError, "zi must have 2 ns elements");
            goto fail;
        }
        memcpy(DATA(zf), DATA(zi), 2 * ns * sizeof(double));
    } else {
        memset(DATA(zf), 0, 2 * ns * sizeof(double));
    }
    RUN_C(SIZE(x), status = dr_sos_filter(DATA(sos), ns, DATA(zf), DATA(x), SIZE(x), DATA(y)));
    if (check_status(status))
        goto fail;
    Py_DECREF(sos);
    Py_DECREF(x);
    Py_XDECREF(zi);
    return Py_BuildValue("NN", y, zf);
fail:
    Py_XDECREF(sos);
    Py_XDECREF(x);
    Py_XDECREF(zi);
    Py_XDECREF(y);
    Py_XDECREF(zf);
    return NULL;
}

/* _sos_filtfilt(sos, x, npad) -> y */
static PyObject *py_sos_filtfilt(PyObject *self, PyObject *args)
{
    PyObject *so, *xo;
    Py_ssize_t npad;
    size_t ns = 0;
    int status;
    PyArrayObject *sos = NULL, *x = NULL, *y = NULL;
    if (!PyArg_ParseTuple(args, "OOn", &so, &xo, &npad))
        return NULL;
    if (npad < 0) {
        PyErr_SetString(PyExc_ValueError, "npad must be >= 0");
        return NULL;
    }
    if (!(sos = in_sos(so, &ns)) || !(x = in_array(xo)) || !(y = new_array(PyArray_SIZE(x))))
        goto fail;
    RUN_C(SIZE(x), status = dr_sos_filtfilt(DATA(sos), ns, DATA(x), SIZE(x), (size_t)npad, DATA(y)));
    if (check_status(status))
        goto fail;
    Py_DECREF(sos);
    Py_DECREF(x);
    return (PyObject *)y;
fail:
    Py_XDECREF(sos);
    Py_XDECREF(x);
    Py_XDECREF(y);
    return NULL;
}

/* _leaky_integrator(w, h) -> tuple of 6 floats */
static PyObject *py_leaky_integrator(PyObject *self, PyObject *args)
{
    double w, h, c[DR_LEAKY_NCOEF];
    if (!PyArg_ParseTuple(args, "dd", &w, &h))
        return NULL;
    if (check_status(dr_leaky_integrator(w, h, c)))
        return NULL;
    return Py_BuildValue("dddddd", c[0], c[1], c[2], c[3], c[4], c[5]);
}

/* _inertial_init(nh, na, dt, dx, input, d0, laser_y, accel_y, accel_offset, time_cutoff,
 *                min_speed, h_min, h_max, hp_order, hp_cutoff) -> bytearray state */
static PyObject *py_inertial_init(PyObject *self, PyObject *args)
{
    Py_ssize_t nh, na;
    int input, order;
    double dt, dx, d0, tc, vmin, hlo, hhi, hpc;
    PyObject *lyo, *ayo, *aoo;
    PyArrayObject *ly = NULL, *ay = NULL, *ao = NULL;
    PyObject *state = NULL;
    if (!PyArg_ParseTuple(args, "nnddidOOOddddid", &nh, &na, &dt, &dx, &input, &d0, &lyo, &ayo,
                          &aoo, &tc, &vmin, &hlo, &hhi, &order, &hpc))
        return NULL;
    if (!(ly = in_array(lyo)) || !(ay = in_array(ayo)) || !(ao = in_array(aoo)))
        goto fail;
    if (nh < 1 || na < 1 || SIZE(ly) != (size_t)nh || SIZE(ay) != (size_t)na ||
        SIZE(ao) != (size_t)na) {
        PyErr_SetString(PyExc_ValueError, "_inertial_init: sizes of laser_y, accel_y, accel_offset");
        goto fail;
    }
    if (!(state = PyByteArray_FromStringAndSize(NULL, (Py_ssize_t)sizeof(dr_inertial_state))))
        goto fail;
    {
        dr_inertial_state st;
        int status = dr_inertial_init(&st, (size_t)nh, (size_t)na, dt, dx, input, d0, DATA(ly),
                                      DATA(ay), DATA(ao), tc, vmin, hlo, hhi, order, hpc);
        if (check_status(status))
            goto fail;
        memcpy(PyByteArray_AS_STRING(state), &st, sizeof st);
    }
    Py_DECREF(ly);
    Py_DECREF(ay);
    Py_DECREF(ao);
    return state;
fail:
    Py_XDECREF(ly);
    Py_XDECREF(ay);
    Py_XDECREF(ao);
    Py_XDECREF(state);
    return NULL;
}

/* The state from a bytearray of the right size (copied: the call is atomic). */
static int get_state(PyObject *obj, dr_inertial_state *st)
{
    if (!PyByteArray_Check(obj) || PyByteArray_GET_SIZE(obj) != (Py_ssize_t)sizeof *st) {
        PyErr_SetString(PyExc_ValueError, "state must be a bytearray from _inertial_init");
        return -1;
    }
    memcpy(st, PyByteArray_AS_STRING(obj), sizeof *st);
    return 0;
}

/* _inertial_state_info(state) -> (started, d0, dx, bin, nh, na) */
static PyObject *py_inertial_state_info(PyObject *self, PyObject *args)
{
    PyObject *so;
    dr_inertial_state st;
    if (!PyArg_ParseTuple(args, "O", &so) || get_state(so, &st))
        return NULL;
    return Py_BuildValue("iddLii", st.started, st.d0, st.dx, st.bin, st.nh, st.na);
}

/* _inertial_update(state, q, h (nh, n), a (na, n)) -> (z (nh, m), flags (nh, m), speed (m,),
 * first_bin, d0); the state (a bytearray) is advanced in place on success only */
static PyObject *py_inertial_update(PyObject *self, PyObject *args)
{
    PyObject *so, *qo, *ho, *ao;
    PyArrayObject *q = NULL, *h = NULL, *a = NULL, *z = NULL, *fl = NULL, *sp = NULL;
    double *zs = NULL, *ss = NULL;
    unsigned char *fs = NULL;
    dr_inertial_state st;
    int status;
    size_t cap = 0, nout = 0;
    if (!PyArg_ParseTuple(args, "OOOO", &so, &qo, &ho, &ao) || get_state(so, &st))
        return NULL;
    if (!(q = in_array(qo)) || !(h = in_array2(ho, "h")) || !(a = in_array2(ao, "a")))
        goto fail;
    {
        const size_t n = SIZE(q);
        if ((size_t)PyArray_DIM(h, 0) != (size_t)st.nh || (size_t)PyArray_DIM(h, 1) != n ||
            (size_t)PyArray_DIM(a, 0) != (size_t)st.na || (size_t)PyArray_DIM(a, 1) != n) {
            PyErr_SetString(PyExc_ValueError, "_inertial_update: h must be (nh, n), a (na, n)");
            goto fail;
        }
        status = dr_inertial_capacity(&st, DATA(q), n, &cap);
        if (check_status(status))
            goto fail;
        const long long first = st.bin;
        const size_t nh = (size_t)st.nh;
        zs = PyMem_Malloc((cap ? cap : 1) * nh * sizeof(double));
        fs = PyMem_Malloc((cap ? cap : 1) * nh);
        ss = PyMem_Malloc((cap ? cap : 1) * sizeof(double));
        if (!zs || !fs || !ss) {
            PyErr_NoMemory();
            goto fail;
        }
        RUN_C((double)n * (double)(nh + (size_t)st.na),
              status = dr_inertial_update(&st, DATA(q), DATA(h), DATA(a), n, cap, zs, fs, ss, &nout));
        if (check_status(status))
            goto fail;
        npy_intp dims[2] = {(npy_intp)nh, (npy_intp)nout};
        if (!(z = (PyArrayObject *)PyArray_SimpleNew(2, dims, NPY_DOUBLE)) ||
            !(fl = (PyArrayObject *)PyArray_SimpleNew(2, dims, NPY_UINT8)) ||
            !(sp = new_array((npy_intp)nout)))
            goto fail;
        for (size_t k = 0; k < nh; k++) {
            memcpy(DATA(z) + k * nout, zs + k * cap, nout * sizeof(double));
            memcpy((unsigned char *)PyArray_DATA(fl) + k * nout, fs + k * cap, nout);
        }
        memcpy(DATA(sp), ss, nout * sizeof(double));
        memcpy(PyByteArray_AS_STRING(so), &st, sizeof st);
        PyMem_Free(zs);
        PyMem_Free(fs);
        PyMem_Free(ss);
        Py_DECREF(q);
        Py_DECREF(h);
        Py_DECREF(a);
        return Py_BuildValue("NNNLd", z, fl, sp, first, st.d0);
    }
fail:
    PyMem_Free(zs);
    PyMem_Free(fs);
    PyMem_Free(ss);
    Py_XDECREF(q);
    Py_XDECREF(h);
    Py_XDECREF(a);
    Py_XDECREF(z);
    Py_XDECREF(fl);
    Py_XDECREF(sp);
    return NULL;
}

/* _inertial_zero_phase(sos, z, flags (uint8), pad) -> y */
static PyObject *py_inertial_zero_phase(PyObject *self, PyObject *args)
{
    PyObject *so, *zo, *fo;
    double pad;
    size_t ns = 0;
    int status;
    PyArrayObject *sos = NULL, *z = NULL, *fl = NULL, *y = NULL;
    if (!PyArg_ParseTuple(args, "OOOd", &so, &zo, &fo, &pad))
        return NULL;
    if (!(sos = in_sos(so, &ns)) || !(z = in_array(zo)) ||
        !(fl = (PyArrayObject *)PyArray_FROM_OTF(fo, NPY_UINT8, NPY_ARRAY_IN_ARRAY)))
        goto fail;
    if (SIZE(fl) != SIZE(z)) {
        PyErr_SetString(PyExc_ValueError, "flags must have the length of z");
        goto fail;
    }
    if (!(y = new_array(PyArray_SIZE(z))))
        goto fail;
    RUN_C(SIZE(z), status = dr_inertial_zero_phase(DATA(sos), ns, DATA(z),
                                                  (const unsigned char *)PyArray_DATA(fl),
                                                  SIZE(z), pad, DATA(y)));
    if (check_status(status))
        goto fail;
    Py_DECREF(sos);
    Py_DECREF(z);
    Py_DECREF(fl);
    return (PyObject *)y;
fail:
    Py_XDECREF(sos);
    Py_XDECREF(z);
    Py_XDECREF(fl);
    Py_XDECREF(y);
    return NULL;
}

/* _iri_filter(y, dx, base_length, init_length) -> ndarray */
static PyObject *py_iri_filter(PyObject *self, PyObject *args)
{
    PyObject *yo;
    double dx, base, init;
    int status;
    PyArrayObject *y = NULL, *out = NULL;
    if (!PyArg_ParseTuple(args, "Oddd", &yo, &dx, &base, &init))
        return NULL;
    if (!(y = in_array(yo)) || !(out = new_array((npy_intp)dr_iri_nsteps(SIZE(y), dx, base))))
        goto fail;
    RUN_C(SIZE(y), status = dr_iri_filter(DATA(y), SIZE(y), dx, base, init, DATA(out)));
    if (check_status(status))
        goto fail;
    Py_DECREF(y);
    return (PyObject *)out;
fail:
    Py_XDECREF(y);
    Py_XDECREF(out);
    return NULL;
}

/* _profile_agreement(x, y, offset, max_lag, min_overlap) -> (rating per lag, best, lag) */
static PyObject *py_profile_agreement(PyObject *self, PyObject *args)
{
    PyObject *xo, *yo;
    long offset, max_lag;
    Py_ssize_t min_overlap;
    double best = 0.0;
    long lag = 0;
    int status;
    PyArrayObject *x = NULL, *y = NULL, *r = NULL;
    if (!PyArg_ParseTuple(args, "OOlln", &xo, &yo, &offset, &max_lag, &min_overlap))
        return NULL;
    if (max_lag < 0 || min_overlap < 1) {
        PyErr_SetString(PyExc_ValueError, "max_lag must be >= 0, min_overlap >= 1");
        return NULL;
    }
    if (!(x = in_array(xo)) || !(y = in_array(yo)) || !(r = new_array(2 * (npy_intp)max_lag + 1)))
        goto fail;
    RUN_C((double)(2 * max_lag + 1) * (double)(SIZE(x) < SIZE(y) ? SIZE(x) : SIZE(y)),
          status = dr_profile_agreement(DATA(x), SIZE(x), DATA(y), SIZE(y), offset, max_lag,
                                        (size_t)min_overlap, DATA(r), &best, &lag));
    if (check_status(status))
        goto fail;
    Py_DECREF(x);
    Py_DECREF(y);
    return Py_BuildValue("Ndl", r, best, lag);
fail:
    Py_XDECREF(x);
    Py_XDECREF(y);
    Py_XDECREF(r);
    return NULL;
}

/* ---------------------------------------------------------------- */
/* output: fixed-decimal text                                       */
/* ---------------------------------------------------------------- */

/* _format_fixed(table, decimals, sep) -> bytes: table (ncol, n) float64, decimals a
 * sequence of ncol ints, sep a one-character str; the n rows as text (dr_format_fixed). */
static PyObject *py_format_fixed(PyObject *self, PyObject *args)
{
    PyObject *to, *dobj, *out = NULL;
    const char *sep;
    Py_ssize_t seplen;
    int status, *dec = NULL;
    size_t bytes = 0, written = 0, rows = 0;
    PyArrayObject *t = NULL;
    if (!PyArg_ParseTuple(args, "OOs#", &to, &dobj, &sep, &seplen))
        return NULL;
    if (seplen != 1) {
        PyErr_SetString(PyExc_ValueError, "sep must be one character");
        return NULL;
    }
    if (!(t = in_array(to)))
        goto fail;
    if (PyArray_NDIM(t) != 2 || PyArray_DIM(t, 0) < 1) {
        PyErr_SetString(PyExc_ValueError, "table must have shape (ncol >= 1, n)");
        goto fail;
    }
    size_t ncol = (size_t)PyArray_DIM(t, 0), n = (size_t)PyArray_DIM(t, 1);
    if (!PySequence_Check(dobj) || PySequence_Size(dobj) != (Py_ssize_t)ncol) {
        PyErr_SetString(PyExc_ValueError, "decimals must be a sequence of one int per column");
        goto fail;
    }
    if (!(dec = PyMem_Malloc(ncol * sizeof *dec))) {
        PyErr_NoMemory();
        goto fail;
    }
    for (size_t j = 0; j < ncol; j++) {
        PyObject *item = PySequence_GetItem(dobj, (Py_ssize_t)j);
        long v = item ? PyLong_AsLong(item) : -1;
        Py_XDECREF(item);
        if (v == -1 && PyErr_Occurred())
            goto fail;
        dec[j] = v < 0 || v > DR_FORMAT_DECIMALS_MAX ? -1 : (int)v;
    }
    RUN_C((double)n * (double)ncol,
          status = dr_format_fixed_size(DATA(t), ncol, n, dec, &bytes));
    if (check_status(status))
        goto fail;
    if (!(out = PyBytes_FromStringAndSize(NULL, (Py_ssize_t)bytes)))
        goto fail;
    if (n > 0) {
        RUN_C((double)n * (double)ncol,
              status = dr_format_fixed(DATA(t), ncol, n, dec, sep[0], PyBytes_AS_STRING(out),
                                       bytes, &written, &rows));
        if (check_status(status))
            goto fail;
        if (rows != n || written != bytes) {
            PyErr_SetString(PyExc_RuntimeError, "dr_format_fixed wrote fewer bytes than sized");
            goto fail;
        }
    }
    PyMem_Free(dec);
    Py_DECREF(t);
    return out;
fail:
    PyMem_Free(dec);
    Py_XDECREF(t);
    Py_XDECREF(out);
    return NULL;
}

/* ---------------------------------------------------------------- */
/* module                                                           */
/* ---------------------------------------------------------------- */

static PyMethodDef core_methods[] = {
    {"_strerror", py_strerror, METH_VARARGS, "_strerror(status) -> str"},
    {"_fftw_version", py_fftw_version, METH_NOARGS, "_fftw_version() -> str"},
    {"_fft_cleanup", py_fft_cleanup, METH_NOARGS, "_fft_cleanup() -> None"},
    {"_fft_good_size", py_fft_good_size, METH_VARARGS, "_fft_good_size(n) -> int"},
    {"_fft_filter", py_fft_filter, METH_VARARGS, "_fft_filter(x, m, H, mode) -> ndarray (nh, n)"},

    {"_detrend", py_detrend, METH_VARARGS, "_detrend(z, kind) -> ndarray"},
    {"_welch", (PyCFunction)(void (*)(void))py_welch, METH_FASTCALL,
     "_welch(z, dx, nperseg, noverlap, window, detrend[, nthreads[, want_freq]]) -> (n, G, nseg, first_constant)"},
    {"_welch_update", py_welch_update, METH_VARARGS,
     "_welch_update(carry, acc, meta, nperseg, noverlap, window, detrend, dx, z, nthreads) -> None"},
    {"_welch_finish", py_welch_finish, METH_VARARGS,
     "_welch_finish(carry, acc, meta, nperseg, noverlap, window, detrend, dx) -> (n, G, nseg)"},
    {"_welch_dof", py_welch_dof, METH_VARARGS, "_welch_dof(nperseg, noverlap, window, nseg) -> (keff, bincorr)"},
    {"_psd_simd", py_psd_simd, METH_VARARGS, "_psd_simd(limit) -> int"},
    {"_psd_fit", py_psd_fit, METH_VARARGS,
     "_psd_fit(n, G, dn, window, fraction, n0, mode, w_fixed) -> (G0, w1, w2, r2, nbands, mu)"},
    {"_psd_content", py_psd_content, METH_VARARGS,
     "_psd_content(n, G, dn, window, fraction, n0, keff, bincorr, tol) -> (first, last)"},
    {"_window", py_window, METH_VARARGS, "_window(kind, m) -> ndarray"},
    {"_band_average", py_band_average, METH_VARARGS,
     "_band_average(n, G, fraction) -> (centre, lower, upper, mean, count)"},
    {"_fit_two_slope", py_fit_two_slope, METH_VARARGS,
     "_fit_two_slope(n, G, n0, mode, w_fixed) -> (G0, w1, w2, r2)"},
    {"_two_slope", py_two_slope, METH_VARARGS, "_two_slope(n, G0, n0, w1, w2) -> ndarray"},
    {"_loglog_interp", py_loglog_interp, METH_VARARGS,
     "_loglog_interp(nt, Gt, n, extrapolate) -> ndarray"},
    {"_random_phases", py_random_phases, METH_VARARGS, "_random_phases(seed, m) -> ndarray"},
    {"_synthesize", py_synthesize, METH_VARARGS, "_synthesize(G, N, dx, seed) -> ndarray"},
    {"_synthesize_two_slope", py_synthesize_two_slope, METH_VARARGS,
     "_synthesize_two_slope(G0, n0, w1, w2, nlo, nhi, N, dx, seed) -> ndarray"},

    {"_qc_frf", py_qc_frf, METH_VARARGS, "_qc_frf(ms, mt, ks, cs, kt, ct, omega) -> (Hs, Ht)"},
    {"_qc_tyre_force_frf", py_qc_tyre_force_frf, METH_VARARGS,
     "_qc_tyre_force_frf(ms, mt, ks, cs, kt, ct, omega, definition) -> T"},
    {"_qc_response_psd", py_qc_response_psd, METH_VARARGS,
     "_qc_response_psd(ms, mt, ks, cs, kt, ct, f, G, definition) -> tuple of 9 ndarrays"},
    {"_trapezoid", py_trapezoid, METH_VARARGS, "_trapezoid(f, y) -> ndarray (m,)"},
    {"_expm", py_expm, METH_VARARGS, "_expm(M) -> ndarray"},
    {"_qc_modes", py_qc_modes, METH_VARARGS, "_qc_modes(ms, mt, ks, cs, kt, ct) -> (fu, fd, zeta)"},
    {"_qc_state_space", py_qc_state_space, METH_VARARGS, "_qc_state_space(ms, mt, ks, cs, kt, ct) -> (A, B)"},
    {"_qc_discretize", py_qc_discretize, METH_VARARGS,
     "_qc_discretize(ms, mt, ks, cs, kt, ct, dt) -> (phi, gam0, gam1, g1, g2)"},
    {"_qc_simulate", py_qc_simulate, METH_VARARGS,
     "_qc_simulate(ms, mt, ks, cs, kt, ct, z, zdot, dt, x0, g) -> (out, lift, n_lift)"},
    {"_iri_nsteps", py_iri_nsteps, METH_VARARGS, "_iri_nsteps(n, dx, base_length) -> int"},
    {"_iri", py_iri, METH_VARARGS,
     "_iri(y, dx, base_length, init_length, seg_steps, nseg, restart, want_cum) -> (iri, cum)"},
    {"_qc_run", py_qc_run, METH_VARARGS,
     "_qc_run(ms, mt, ks, cs, kt, ct, z, dt, g, x0mode, x0, outmask, want_lift, nthreads)"
     " -> (outs, lift, n_lift, n)"},
    {"_qc_stream_init", py_qc_stream_init, METH_VARARGS,
     "_qc_stream_init(ms, mt, ks, cs, kt, ct, dt, g, x0mode, x0, outmask) -> bytearray"},
    {"_qc_stream_update", py_qc_stream_update, METH_VARARGS,
     "_qc_stream_update(state, z, want_lift, nthreads) -> (outs, lift, n_lift, n)"},
    {"_qc_stream_finish", py_qc_stream_finish, METH_VARARGS,
     "_qc_stream_finish(state, want_lift) -> (outs, lift, n_lift, n)"},
    {"_iri_segments", py_iri_segments, METH_VARARGS,
     "_iri_segments(y, dx, base_length, init_length, seg_steps, restart, nthreads) -> ndarray"},
    {"_iri_value", py_iri_value, METH_VARARGS,
     "_iri_value(y, dx, base_length, init_length, nthreads) -> float"},
    {"_iri_many", py_iri_many, METH_VARARGS,
     "_iri_many(profiles, dx, base_length, init_length, nthreads) -> ndarray"},
    {"_iri_stream_init", py_iri_stream_init, METH_VARARGS,
     "_iri_stream_init(dx, base_length, init_length, seg_steps, restart) -> bytearray"},
    {"_iri_stream_update", py_iri_stream_update, METH_VARARGS,
     "_iri_stream_update(state, y, nthreads) -> ndarray"},
    {"_iri_stream_finish", py_iri_stream_finish, METH_VARARGS, "_iri_stream_finish(state) -> ndarray"},
    {"_all_finite", py_all_finite, METH_VARARGS, "_all_finite(a) -> bool"},
    {"_profile_z", py_profile_z, METH_O, "_profile_z(z) -> read-only view or None"},
    {"_cpu_count", py_cpu_count, METH_NOARGS, "_cpu_count() -> int"},
    {"_simd_level", py_simd_level, METH_NOARGS, "_simd_level() -> int"},
    {"_simd_limit", py_simd_limit, METH_VARARGS, "_simd_limit(level) -> int"},

    {"_beam_roots", py_beam_roots, METH_VARARGS, "_beam_roots(EI, m, K, C, v, Omega) -> complex (4,)"},
    {"_beam_receptance", py_beam_receptance, METH_VARARGS,
     "_beam_receptance(EI, m, K, C, v, Omega) -> complex ndarray (v < 0: stationary)"},
    {"_beam_receptance_uniform", py_beam_receptance_uniform, METH_VARARGS,
     "_beam_receptance_uniform(EI, m, K, C, v, dOmega, nb, step_max) -> complex ndarray"},
    {"_beam_bowl", py_beam_bowl, METH_VARARGS, "_beam_bowl(EI, m, K, C, v, P, xi) -> ndarray"},
    {"_beam_static_shape", py_beam_static_shape, METH_VARARGS,
     "_beam_static_shape(EI, K, P, x) -> ndarray"},
    {"_beam_decay_rate", py_beam_decay_rate, METH_VARARGS, "_beam_decay_rate(m, K, C) -> float"},
    {"_span_modes", py_span_modes, METH_VARARGS, "_span_modes(EI, m, K, C, L, N) -> (k, omega, zeta, gain)"},
    {"_span_modes_for_tol", py_span_modes_for_tol, METH_VARARGS,
     "_span_modes_for_tol(EI, K, L, tol, nmax) -> int"},
    {"_span_step_coeffs", py_span_step_coeffs, METH_VARARGS,
     "_span_step_coeffs(EI, m, K, C, L, v, N, d) -> (Phi, G0, G1)"},
    {"_span_response", py_span_response, METH_VARARGS,
     "_span_response(EI, m, K, C, L, v, x0, F, dt, N, nthreads, x, want_w) -> (w, W)"},
    {"_beam_receptance_foh", py_beam_receptance_foh, METH_VARARGS,
     "_beam_receptance_foh(EI, m, K, C, v, dt, P) -> complex (P//2+1,)"},
    {"_beam_foh_size", py_beam_foh_size, METH_VARARGS, "_beam_foh_size(EI, m, K, C, v, dt) -> int"},
    {"_beam_foh_kernel", py_beam_foh_kernel, METH_VARARGS,
     "_beam_foh_kernel(EI, m, K, C, v, dt, P) -> (c, tail)"},

    {"_coupling_transfer", py_coupling_transfer, METH_VARARGS,
     "_coupling_transfer(T, H, order) -> ndarray complex (3, nb)"},
    {"_coupled_span_modes", py_coupled_span_modes, METH_VARARGS,
     "_coupled_span_modes(beam, L, tol, max_modes) -> int"},
    {"_coupled_span", py_coupled_span, METH_VARARGS,
     "_coupled_span(car, beam, L, xs, speed, g, z0, dx, modes, ppc, order, slope0) -> (zd, w, force, zs, zt, nsub, lifted)"},
    {"_coupled_span_substeps", py_coupled_span_substeps, METH_VARARGS,
     "_coupled_span_substeps(car, beam, L, speed, dx, modes, ppc) -> nsub"},
    {"_coupled_span_state", py_coupled_span_state, METH_VARARGS,
     "_coupled_span_state(modes, slope0) -> state"},
    {"_coupled_span_run", py_coupled_span_run, METH_VARARGS,
     "_coupled_span_run(car, beam, L, xs, speed, g, dx, modes, ppc, order, state, z0, finish) -> (zd, w, force, zs, zt, lifted)"},
    {"_road_kernels", py_road_kernels, METH_VARARGS,
     "_road_kernels(car6, beam4, v, dt, order, P, tol) -> (kF, kw, h0, lead, len, tail)"},
    {"_fir_plan", py_fir_plan, METH_VARARGS, "_fir_plan(kernels (nk, L), B, lines) -> capsule"},
    {"_fir_run", py_fir_run, METH_VARARGS, "_fir_run(plan, hist, x, nthreads) -> y (nk, n)"},

    {"_tok_parse", py_tok_parse, METH_VARARGS,
     "_tok_parse(buf, start, end, final, delim, decimal, comment, eol, free, trailing, max_line, "
     "mul, exp10, state, cols, row0, max_record, map_rec, map_line) -> (consumed_to, err)"},
    {"_tok_number", py_tok_number, METH_VARARGS, "_tok_number(token, decimal, mul, exp10) -> (status, value)"},
    {"_tok_format", py_tok_format, METH_VARARGS, "_tok_format(value, mul, exp10) -> str"},
    {"_tok_format_rows", py_tok_format_rows, METH_VARARGS,
     "_tok_format_rows(cols, mul, exp10, delim) -> (bytes, rows, status, bad_col)"},
    {"_tok_stations", py_tok_stations, METH_VARARGS,
     "_tok_stations(x, prev, x0, dx, i0, grid) -> (first_nan, first_step, dmin, dmax, step_dev, "
     "step_at, drift, drift_at)"},

    {"_butter_sos", py_butter_sos, METH_VARARGS, "_butter_sos(order, wn, highpass) -> ndarray (ns, 6)"},
    {"_sos_filter", py_sos_filter, METH_VARARGS, "_sos_filter(sos, x, zi) -> (y, zf)"},
    {"_sos_filtfilt", py_sos_filtfilt, METH_VARARGS, "_sos_filtfilt(sos, x, npad) -> y"},
    {"_leaky_integrator", py_leaky_integrator, METH_VARARGS, "_leaky_integrator(w, h) -> 6 coefficients"},
    {"_inertial_init", py_inertial_init, METH_VARARGS,
     "_inertial_init(nh, na, dt, dx, input, d0, laser_y, accel_y, accel_offset, time_cutoff, "
     "min_speed, h_min, h_max, hp_order, hp_cutoff) -> bytearray"},
    {"_inertial_state_info", py_inertial_state_info, METH_VARARGS,
     "_inertial_state_info(state) -> (started, d0, dx, bin, nh, na)"},
    {"_inertial_update", py_inertial_update, METH_VARARGS,
     "_inertial_update(state, q, h, a) -> (z, flags, speed, first_bin, d0)"},
    {"_inertial_zero_phase", py_inertial_zero_phase, METH_VARARGS,
     "_inertial_zero_phase(sos, z, flags, pad) -> y"},
    {"_iri_filter", py_iri_filter, METH_VARARGS, "_iri_filter(y, dx, base_length, init_length) -> ndarray"},
    {"_profile_agreement", py_profile_agreement, METH_VARARGS,
     "_profile_agreement(x, y, offset, max_lag, min_overlap) -> (rating, best, lag)"},

    {"_format_fixed", py_format_fixed, METH_VARARGS,
     "_format_fixed(table (ncol, n), decimals, sep) -> bytes (n rows of fixed-decimal text)"},

    {NULL, NULL, 0, NULL}};

static struct PyModuleDef core_module = {
    PyModuleDef_HEAD_INIT, "dynrough._core",
    "Private C kernels of dynrough. Use the public API in the dynrough package.",
    -1, core_methods, NULL, NULL, NULL, NULL};

PyMODINIT_FUNC PyInit__core(void)
{
    import_array();
    touch_helpers();
    PyObject *m = PyModule_Create(&core_module);
    if (!m)
        return NULL;
    DynroughError = PyErr_NewExceptionWithDoc(
        "dynrough.DynroughError",
        "An error reported by the dynrough numerical core (a ValueError).",
        PyExc_ValueError, NULL);
    DynroughWarning = PyErr_NewExceptionWithDoc(
        "dynrough.DynroughWarning",
        "A warning reported by the dynrough numerical core.",
        PyExc_UserWarning, NULL);
    if (!DynroughError || !DynroughWarning)
        goto fail;
    if (PyModule_AddObjectRef(m, "DynroughError", DynroughError) < 0 ||
        PyModule_AddObjectRef(m, "DynroughWarning", DynroughWarning) < 0 ||
        PyModule_AddStringConstant(m, "__version__", dr_version()) < 0)
        goto fail;
    return m;
fail:
    Py_XDECREF(DynroughError);
    Py_XDECREF(DynroughWarning);
    Py_DECREF(m);
    return NULL;
}
