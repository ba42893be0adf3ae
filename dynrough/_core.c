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

#include "dynrough.h"

static PyObject *DynroughError;   /* subclass of ValueError */
static PyObject *DynroughWarning; /* subclass of UserWarning */

/* ---------------------------------------------------------------- */
/* helpers                                                          */
/* ---------------------------------------------------------------- */

/* Map a C status: < 0 raises DynroughError (returns -1), > 0 issues a
 * DynroughWarning (returns -1 only if the warning was turned into an error). */
static int check_status(int status)
{
    if (status < 0) {
        PyErr_Format(DynroughError, "%s (dynrough status %d)", dr_strerror(status), status);
        return -1;
    }
    if (status > 0)
        return PyErr_WarnEx(DynroughWarning, dr_strerror(status), 2);
    return 0;
}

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
    return PyLong_FromSize_t(dr_fft_good_size(n < 1 ? 1 : (size_t)n));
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

/* @@road-wrappers@@ */


/* ---------------------------------------------------------------- */
/* vehicle                                                          */
/* ---------------------------------------------------------------- */
/* @@vehicle-wrappers@@ */


/* ---------------------------------------------------------------- */
/* pavement                                                         */
/* ---------------------------------------------------------------- */
/* @@pavement-wrappers@@ */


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
    if (check_status(status))
        return NULL;
    return PyLong_FromSize_t(modes);
}

/* _coupled_span(car6, beam4, L, xs, speed, g, z0, dx, modes, ppc)
 *   -> (zd, w, force, zs, zt, nsub) */
static PyObject *py_coupled_span(PyObject *self, PyObject *args)
{
    PyObject *co, *bo, *zo;
    double car[6], beam[4], L, xs, speed, g, dx, ppc;
    Py_ssize_t modes;
    size_t nsub = 0;
    int status;
    PyArrayObject *z = NULL, *o[5] = {NULL, NULL, NULL, NULL, NULL};
    if (!PyArg_ParseTuple(args, "OOddddOdnd", &co, &bo, &L, &xs, &speed, &g, &zo, &dx, &modes,
                          &ppc))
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
    Py_BEGIN_ALLOW_THREADS
    status = dr_coupled_span(car, beam, L, xs, speed, g, DATA(z), SIZE(z), dx, (size_t)modes, ppc,
                             DATA(o[0]), DATA(o[1]), DATA(o[2]), DATA(o[3]), DATA(o[4]), &nsub);
    Py_END_ALLOW_THREADS
    if (check_status(status))
        goto fail;
    Py_DECREF(z);
    return Py_BuildValue("NNNNNn", o[0], o[1], o[2], o[3], o[4], (Py_ssize_t)nsub);
fail:
    Py_XDECREF(z);
    for (int i = 0; i < 5; i++)
        Py_XDECREF(o[i]);
    return NULL;
}

/* @@coupling-wrappers@@ */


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
    /* @@road-methods@@ */


    /* @@vehicle-methods@@ */


    /* @@pavement-methods@@ */


    {"_coupling_transfer", py_coupling_transfer, METH_VARARGS,
     "_coupling_transfer(T, H, order) -> ndarray complex (3, nb)"},
    {"_coupled_span_modes", py_coupled_span_modes, METH_VARARGS,
     "_coupled_span_modes(beam, L, tol, max_modes) -> int"},
    {"_coupled_span", py_coupled_span, METH_VARARGS,
     "_coupled_span(car, beam, L, xs, speed, g, z0, dx, modes, ppc) -> (zd, w, force, zs, zt, nsub)"},
    /* @@coupling-methods@@ */


    {NULL, NULL, 0, NULL}};

static struct PyModuleDef core_module = {
    PyModuleDef_HEAD_INIT, "dynrough._core",
    "Private C kernels of dynrough. Use the public API in the dynrough package.",
    -1, core_methods};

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
