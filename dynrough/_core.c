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

/* @@vehicle-wrappers@@ */


/* ---------------------------------------------------------------- */
/* pavement                                                         */
/* ---------------------------------------------------------------- */
/* @@pavement-wrappers@@ */


/* ---------------------------------------------------------------- */
/* coupling                                                         */
/* ---------------------------------------------------------------- */
/* @@coupling-wrappers@@ */


/* ---------------------------------------------------------------- */
/* module                                                           */
/* ---------------------------------------------------------------- */

static PyMethodDef core_methods[] = {
    {"_strerror", py_strerror, METH_VARARGS, "_strerror(status) -> str"},
    {"_fftw_version", py_fftw_version, METH_NOARGS, "_fftw_version() -> str"},
    {"_fft_cleanup", py_fft_cleanup, METH_NOARGS, "_fft_cleanup() -> None"},

    {"_detrend", py_detrend, METH_VARARGS, "_detrend(z, kind) -> ndarray"},
    /* @@road-methods@@ */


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
    /* @@vehicle-methods@@ */


    /* @@pavement-methods@@ */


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
