/* symdyn_native: fast Python calls of generated dynamics (part of symdyn's runtime).
 *
 * One small CPython extension module for every robot and both backends: a `Spec` holds the
 * addresses of one generated function's single-state and batched entry points (the C
 * library's `NAME_FUNC` and `NAME_FUNC_blocked`/`NAME_FUNC_batch`, or numba cfuncs with the
 * same C signatures), the input sizes and the output shape.  `function(spec, doc)` returns a
 * builtin (METH_FASTCALL | METH_KEYWORDS) bound to the spec:
 *
 *     f(input_1, ..., input_k, params=None, *, out=None, threads=None)
 *
 * Inputs that are exact float64 numpy arrays, C-contiguous and aligned, of shape (n,) or
 * (N, n), take the fast path: the output is allocated (or `out=` is checked and written)
 * and the entry point is called directly; a batch releases the GIL and is split over
 * `threads` POSIX threads (each state is computed the same way whichever thread takes it,
 * so the results do not depend on `threads`).  Anything else - lists, other dtypes, wrong
 * shapes, dict parameters, dask arrays, unknown keywords - goes to the spec's `fallback`,
 * the Python implementation, which converts or raises the project's clear errors.
 *
 * `Spec.run(inputs, params, out, threads)` is the checked low-level call the Python side
 * uses after its own validation; it returns the entry point's status.
 *
 * The entry points are `[int|void] f(const double *in_1, ..., [const double *params,]
 * double *out)` and `[int|void] f_batch(long count, <the same pointers>)`.  Compiled by
 * symdyn.runtime.extension into the cache (keyed by this source, the compiler, flags, the
 * Python ABI and the numpy version).
 */
#define PY_SSIZE_T_CLEAN
#include <Python.h>
#define NPY_NO_DEPRECATED_API NPY_1_7_API_VERSION
#include <numpy/arrayobject.h>
#include <pthread.h>
#include <string.h>

#define MAX_INPUTS 6
#define MAX_POINTERS (MAX_INPUTS + 2)
#define MAX_DIMENSIONS 4
#define MAX_THREADS 256            /* threads started at most */
#define MAX_THREAD_REQUEST 4096    /* threads= accepted at most (symdyn.runtime.threads) */
#define MAX_PARTS 8
#define STATES_PER_THREAD 1024   /* fewer states per thread: fewer threads (~30 us each) */

enum { STATUS_NONE = 0, STATUS_ERROR = 1, STATUS_COUNT = 2 };

typedef struct {
    PyObject_HEAD
    void *single;                       /* entry point addresses (NULL: not bound yet) */
    void *batch;
    int returns_int;
    int input_count;
    Py_ssize_t sizes[MAX_INPUTS];
    Py_ssize_t parameter_count;         /* -1: the function takes no params pointer */
    int output_ndim;
    npy_intp output_shape[MAX_DIMENSIONS];
    Py_ssize_t output_size;
    int status_kind;
    PyObject *name;                     /* str */
    PyObject *failure;                  /* callable(inputs, status, batched) -> message */
    PyObject *error;                    /* exception class raised for STATUS_ERROR */
    PyObject *fallback;                 /* callable: the Python path */
    PyObject *binder;                   /* callable(spec) binding the addresses, or None */
    PyObject *owner;                    /* keeps the library / cfuncs alive */
    PyObject *doc;                      /* str, for the builtin's docstring */
    int part_count;                     /* > 0: return a tuple of views of the output */
    Py_ssize_t part_offset[MAX_PARTS];  /* in doubles from the start of a state's output */
    int part_ndim[MAX_PARTS];
    npy_intp part_shape[MAX_PARTS][MAX_DIMENSIONS];
    PyMethodDef method;
} Spec;

static PyObject *keyword_params, *keyword_out, *keyword_threads;

/* ---- calling an entry point through its address ---------------------------------- */

typedef const double *In;
typedef double *Out;

/* An entry point takes 1 to MAX_POINTERS pointers (inputs, params, out), the batched one
 * after a leading `long count`, and returns int or nothing: C can only call it through a
 * pointer of its exact type, so each case is spelled out once here, by macros. */
#define TYPES_1 Out
#define TYPES_2 In, TYPES_1
#define TYPES_3 In, TYPES_2
#define TYPES_4 In, TYPES_3
#define TYPES_5 In, TYPES_4
#define TYPES_6 In, TYPES_5
#define TYPES_7 In, TYPES_6
#define TYPES_8 In, TYPES_7
#define POINTERS_1 p[0]
#define POINTERS_2 POINTERS_1, p[1]
#define POINTERS_3 POINTERS_2, p[2]
#define POINTERS_4 POINTERS_3, p[3]
#define POINTERS_5 POINTERS_4, p[4]
#define POINTERS_6 POINTERS_5, p[5]
#define POINTERS_7 POINTERS_6, p[6]
#define POINTERS_8 POINTERS_7, p[7]
#define SINGLE_TYPES
#define SINGLE_LEAD
#define BATCH_TYPES long,
#define BATCH_LEAD n,
#define RETURN_int(call) return call;
#define RETURN_void(call) call; return 0;
#define CALL_CASE(k, RESULT, FORM) \
    case k: RETURN_##RESULT(((RESULT (*)(FORM##_TYPES TYPES_##k))f)(FORM##_LEAD POINTERS_##k))
#define CALL_CASES(RESULT, FORM) \
    CALL_CASE(1, RESULT, FORM) CALL_CASE(2, RESULT, FORM) CALL_CASE(3, RESULT, FORM) \
    CALL_CASE(4, RESULT, FORM) CALL_CASE(5, RESULT, FORM) CALL_CASE(6, RESULT, FORM) \
    CALL_CASE(7, RESULT, FORM) CALL_CASE(8, RESULT, FORM)

/* Calls `f` (the single-state entry point, or with `batched` the batched one for `n`
 * states) with the `count` pointers `p`; returns its status (0 for a void function). */
static int call_entry(const Spec *spec, void *f, int batched, long n, double **p, int count)
{
    if (batched && spec->returns_int) { switch (count) { CALL_CASES(int, BATCH) } }
    else if (batched) { switch (count) { CALL_CASES(void, BATCH) } }
    else if (spec->returns_int) { switch (count) { CALL_CASES(int, SINGLE) } }
    else { switch (count) { CALL_CASES(void, SINGLE) } }
    (void)n;
    return 0;                             /* not reached: 1 <= count <= MAX_POINTERS */
}

static int call_single(const Spec *spec, double **p, int count)
{
    return call_entry(spec, spec->single, 0, 1, p, count);
}

static int call_batch(const Spec *spec, long n, double **p, int count)
{
    return call_entry(spec, spec->batch, 1, n, p, count);
}

/* ---- batches over threads ---------------------------------------------------------- */

typedef struct {
    const Spec *spec;
    long count;
    double *pointers[MAX_POINTERS];
    int pointer_count;
    int status;
} Job;

static void *run_job(void *argument)
{
    Job *job = (Job *)argument;
    job->status = call_batch(job->spec, job->count, job->pointers, job->pointer_count);
    return NULL;
}

/* The batch of `count` states over `threads` threads (the GIL is released by the caller).
 * States are split into contiguous chunks, a multiple of 8 states (a block) but the last. */
static int run_batch(const Spec *spec, long count, double **pointers, int pointer_count,
                     long threads)
{
    if (threads > count / STATES_PER_THREAD) threads = count / STATES_PER_THREAD;
    if (threads < 2) return call_batch(spec, count, pointers, pointer_count);
    if (threads > MAX_THREADS) threads = MAX_THREADS;
    Job jobs[MAX_THREADS];
    pthread_t handles[MAX_THREADS];
    int started[MAX_THREADS];
    long chunk = (count + threads - 1) / threads;
    chunk = (chunk + 7) / 8 * 8;
    long first = 0;
    int used = 0;
    for (; used < threads && first < count; ++used) {
        Job *job = &jobs[used];
        long take = count - first < chunk ? count - first : chunk;
        job->spec = spec;
        job->count = take;
        job->pointer_count = pointer_count;
        for (int i = 0; i < spec->input_count; ++i)
            job->pointers[i] = pointers[i] + first * spec->sizes[i];
        for (int i = spec->input_count; i < pointer_count - 1; ++i)
            job->pointers[i] = pointers[i];                    /* params: shared */
        job->pointers[pointer_count - 1] = pointers[pointer_count - 1] + first * spec->output_size;
        first += take;
    }
    for (int t = 1; t < used; ++t)
        started[t] = pthread_create(&handles[t], NULL, run_job, &jobs[t]) == 0;
    run_job(&jobs[0]);
    int total = jobs[0].status;
    for (int t = 1; t < used; ++t) {
        if (started[t]) pthread_join(handles[t], NULL);
        else run_job(&jobs[t]);                          /* no thread: do it here */
        total += jobs[t].status;
    }
    return total;
}

/* ---- argument checks ---------------------------------------------------------------- */

/* A float64 array in native byte order, C-contiguous and aligned. */
static int plain_array(PyObject *object)
{
    if (!PyArray_CheckExact(object)) return 0;
    PyArrayObject *array = (PyArrayObject *)object;
    return PyArray_TYPE(array) == NPY_DOUBLE && PyArray_ISNOTSWAPPED(array)
           && PyArray_IS_C_CONTIGUOUS(array) && PyArray_ISALIGNED(array);
}

static int overlaps(PyArrayObject *a, PyArrayObject *b)
{
    const char *a0 = PyArray_BYTES(a), *b0 = PyArray_BYTES(b);
    const char *a1 = a0 + PyArray_NBYTES(a), *b1 = b0 + PyArray_NBYTES(b);
    return a0 < b1 && b0 < a1;
}

static int bind(Spec *spec)
{
    if (spec->single != NULL) return 0;
    if (spec->binder == NULL || spec->binder == Py_None) {
        PyErr_SetString(PyExc_RuntimeError, "symdyn: a function with no entry point");
        return -1;
    }
    PyObject *result = PyObject_CallOneArg(spec->binder, (PyObject *)spec);
    if (result == NULL) return -1;
    Py_DECREF(result);
    if (spec->single == NULL) {
        PyErr_SetString(PyExc_RuntimeError, "symdyn: the binder did not bind the function");
        return -1;
    }
    return 0;
}

/* Checks the arrays of one call: 1 = fine (pointers, count and batched set), 0 = not the
 * fast case, -1 = an exception is set. */
static int gather(Spec *spec, PyObject *const *inputs, PyObject *params, PyObject *out,
                  double **pointers, long *count, int *batched)
{
    int ndim = 1;
    *count = 1;
    for (int i = 0; i < spec->input_count; ++i) {
        if (!plain_array(inputs[i])) return 0;
        PyArrayObject *array = (PyArrayObject *)inputs[i];
        int here = PyArray_NDIM(array);
        if (here != 1 && here != 2) return 0;
        if (PyArray_DIM(array, here - 1) != spec->sizes[i]) return 0;
        if (i == 0) {
            ndim = here;
            *count = here == 2 ? (long)PyArray_DIM(array, 0) : 1;
        } else if (here != ndim || (here == 2 && PyArray_DIM(array, 0) != *count)) {
            return 0;
        }
        pointers[i] = (double *)PyArray_DATA(array);
    }
    *batched = ndim == 2;
    int next = spec->input_count;
    if (spec->parameter_count >= 0) {
        if (params == NULL || params == Py_None || !plain_array(params)) return 0;
        PyArrayObject *array = (PyArrayObject *)params;
        if (PyArray_NDIM(array) != 1 || PyArray_DIM(array, 0) != spec->parameter_count)
            return 0;
        pointers[next++] = (double *)PyArray_DATA(array);
    } else if (params != NULL && params != Py_None) {
        return 0;
    }
    if (out != NULL) {
        if (!plain_array(out) || !PyArray_ISWRITEABLE((PyArrayObject *)out)) return 0;
        PyArrayObject *array = (PyArrayObject *)out;
        int offset = *batched ? 1 : 0;
        if (PyArray_NDIM(array) != spec->output_ndim + offset) return 0;
        if (*batched && PyArray_DIM(array, 0) != *count) return 0;
        for (int d = 0; d < spec->output_ndim; ++d)
            if (PyArray_DIM(array, d + offset) != spec->output_shape[d]) return 0;
        for (int i = 0; i < spec->input_count; ++i)
            if (overlaps(array, (PyArrayObject *)inputs[i])) return 0;
        if (spec->parameter_count >= 0 && overlaps(array, (PyArrayObject *)params)) return 0;
        pointers[next] = (double *)PyArray_DATA(array);
    }
    return 1;
}

static PyObject *new_output(const Spec *spec, long count, int batched)
{
    npy_intp dims[MAX_DIMENSIONS + 1];
    int nd = 0;
    if (batched) dims[nd++] = count;
    for (int d = 0; d < spec->output_ndim; ++d) dims[nd++] = spec->output_shape[d];
    return PyArray_SimpleNew(nd, dims, NPY_DOUBLE);
}

/* The parts of a flat output (one state: (size,), a batch: (N, size)) as a tuple of
   views, each (shape) or (N, shape); steals the reference to `result`. */
static PyObject *split_output(const Spec *spec, PyObject *result, long count, int batched)
{
    PyObject *parts = PyTuple_New(spec->part_count);
    if (parts == NULL) { Py_DECREF(result); return NULL; }
    char *data = PyArray_DATA((PyArrayObject *)result);
    for (int k = 0; k < spec->part_count; ++k) {
        npy_intp dims[MAX_DIMENSIONS + 1], strides[MAX_DIMENSIONS + 1];
        int nd = 0, ndim = spec->part_ndim[k];
        if (batched) {
            dims[nd] = count;
            strides[nd++] = (npy_intp)(spec->output_size * sizeof(double));
        }
        npy_intp stride = sizeof(double);
        for (int d = ndim - 1; d >= 0; --d) {
            dims[nd + d] = spec->part_shape[k][d];
            strides[nd + d] = stride;
            stride *= spec->part_shape[k][d];
        }
        nd += ndim;
        PyObject *view = PyArray_New(&PyArray_Type, nd, dims, NPY_DOUBLE, strides,
                                     data + spec->part_offset[k] * sizeof(double), 0,
                                     NPY_ARRAY_ALIGNED | NPY_ARRAY_WRITEABLE, NULL);
        if (view == NULL) { Py_DECREF(parts); Py_DECREF(result); return NULL; }
        Py_INCREF(result);
        if (PyArray_SetBaseObject((PyArrayObject *)view, result) < 0) {
            Py_DECREF(view); Py_DECREF(parts); Py_DECREF(result); return NULL;
        }
        PyTuple_SET_ITEM(parts, k, view);
    }
    Py_DECREF(result);
    return parts;
}

/* Runs the entry point; returns its status (>= 0). */
static int execute(const Spec *spec, double **pointers, long count, int batched,
                   long threads)
{
    int pointer_count = spec->input_count + (spec->parameter_count >= 0 ? 1 : 0) + 1;
    int status = 0;
    if (!batched) return call_single(spec, pointers, pointer_count);
    if (count == 0) return 0;
    Py_BEGIN_ALLOW_THREADS
    status = run_batch(spec, count, pointers, pointer_count, threads);
    Py_END_ALLOW_THREADS
    return status;
}

/* Raises spec->error with the message spec->failure(inputs, status, batched) gives (it
 * says which input is not finite, if one is, else what the status means). */
static PyObject *status_error(const Spec *spec, PyObject *const *inputs, int status,
                              int batched)
{
    PyObject *arrays = PyTuple_New(spec->input_count);
    if (arrays == NULL) return NULL;
    for (int i = 0; i < spec->input_count; ++i) {
        Py_INCREF(inputs[i]);
        PyTuple_SET_ITEM(arrays, i, inputs[i]);
    }
    PyObject *message = PyObject_CallFunction(spec->failure, "Oii", arrays, status, batched);
    Py_DECREF(arrays);
    if (message == NULL) return NULL;
    PyErr_SetObject(spec->error, message);
    Py_DECREF(message);
    return NULL;
}

/* threads= as a count of 1..MAX_THREAD_REQUEST, or 0: not the fast case (the Python path
 * raises its clear error). */
static long thread_count(PyObject *threads)
{
    if (threads == NULL || threads == Py_None) return 1;
    if (!PyLong_CheckExact(threads)) return 0;
    long value = PyLong_AsLong(threads);
    if (value == -1 && PyErr_Occurred()) { PyErr_Clear(); return 0; }
    return value >= 1 && value <= MAX_THREAD_REQUEST ? value : 0;
}

/* The builtin: f(inputs..., params=None, *, out=None, threads=None). */
static PyObject *call(PyObject *self, PyObject *const *args, Py_ssize_t nargs,
                      PyObject *kwnames)
{
    Spec *spec = (Spec *)self;
    PyObject *params = NULL, *out = NULL, *threads = NULL;
    if (nargs < spec->input_count || nargs > spec->input_count + 1) goto fallback;
    if (nargs == spec->input_count + 1) params = args[spec->input_count];
    if (kwnames != NULL) {
        Py_ssize_t keywords = PyTuple_GET_SIZE(kwnames);
        for (Py_ssize_t i = 0; i < keywords; ++i) {
            PyObject *key = PyTuple_GET_ITEM(kwnames, i);
            PyObject *value = args[nargs + i];
            if (key == keyword_params || PyUnicode_Compare(key, keyword_params) == 0) {
                if (params != NULL) goto fallback;
                params = value;
            } else if (key == keyword_out || PyUnicode_Compare(key, keyword_out) == 0) {
                out = value == Py_None ? NULL : value;
            } else if (key == keyword_threads
                       || PyUnicode_Compare(key, keyword_threads) == 0) {
                threads = value;
            } else {
                goto fallback;
            }
        }
    }
    long thread_number = thread_count(threads);
    if (thread_number == 0) goto fallback;
    if (spec->single == NULL && bind(spec) < 0) return NULL;
    double *pointers[MAX_POINTERS];
    long count;
    int batched;
    int fine = gather(spec, args, params, out, pointers, &count, &batched);
    if (fine < 0) return NULL;
    if (fine == 0 || (batched && spec->batch == NULL)) goto fallback;
    if (out != NULL && spec->part_count > 0) goto fallback;
    PyObject *result = out;
    if (result == NULL) {
        result = new_output(spec, count, batched);
        if (result == NULL) return NULL;
        pointers[spec->input_count + (spec->parameter_count >= 0 ? 1 : 0)] =
            (double *)PyArray_DATA((PyArrayObject *)result);
    } else {
        Py_INCREF(result);
    }
    int status = execute(spec, pointers, count, batched, thread_number);
    if (spec->status_kind == STATUS_ERROR && status != 0) {
        Py_DECREF(result);
        return status_error(spec, args, status, batched);
    }
    if (spec->status_kind == STATUS_COUNT) {
        PyObject *pair = Py_BuildValue("(Ni)", result, status);
        return pair;
    }
    if (spec->part_count > 0) return split_output(spec, result, count, batched);
    return result;

fallback:
    return PyObject_Vectorcall(spec->fallback, args, nargs, kwnames);
}

/* ---- the Spec type ------------------------------------------------------------------ */

static PyObject *address_of(PyObject *value, void **address)
{
    if (value == Py_None) { *address = NULL; return value; }
    void *pointer = PyLong_AsVoidPtr(value);
    if (pointer == NULL && PyErr_Occurred()) return NULL;
    *address = pointer;
    return value;
}

/* Reads a tuple of positive extents (input sizes, a shape) into `extents`; 0 or -1 with
 * an exception set.  `product`, if not NULL, gets their product. */
static int read_extents(PyObject *tuple, int most, npy_intp *extents, Py_ssize_t *product,
                        const char *what)
{
    Py_ssize_t count = PyTuple_GET_SIZE(tuple), size = 1;
    if (count > most) {
        PyErr_Format(PyExc_ValueError, "symdyn_native: too many %s", what);
        return -1;
    }
    for (Py_ssize_t i = 0; i < count; ++i) {
        extents[i] = PyLong_AsSsize_t(PyTuple_GET_ITEM(tuple, i));
        if (extents[i] < 1) {
            if (!PyErr_Occurred()) PyErr_Format(PyExc_ValueError, "symdyn_native: bad %s", what);
            return -1;
        }
        size *= extents[i];
    }
    if (product != NULL) *product = size;
    return 0;
}

/* parts: ((offset, (extent, ...)), ...) within one state's flat output. */
static int read_parts(Spec *self, PyObject *parts)
{
    self->part_count = 0;
    if (parts == NULL) return 0;
    Py_ssize_t count = PyTuple_GET_SIZE(parts);
    if (count < 1 || count > MAX_PARTS || self->status_kind == STATUS_COUNT
            || self->output_ndim != 1) {
        PyErr_SetString(PyExc_ValueError, "symdyn_native: bad parts");
        return -1;
    }
    for (Py_ssize_t k = 0; k < count; ++k) {
        PyObject *extents;
        Py_ssize_t offset, size;
        if (!PyArg_ParseTuple(PyTuple_GET_ITEM(parts, k), "nO!", &offset, &PyTuple_Type,
                              &extents))
            return -1;
        if (read_extents(extents, MAX_DIMENSIONS, self->part_shape[k], &size, "part extents")
                < 0)
            return -1;
        self->part_ndim[k] = (int)PyTuple_GET_SIZE(extents);
        if (self->part_ndim[k] < 1 || offset < 0 || offset + size > self->output_size) {
            PyErr_SetString(PyExc_ValueError, "symdyn_native: a part lies outside the output");
            return -1;
        }
        self->part_offset[k] = offset;
    }
    self->part_count = (int)count;
    return 0;
}

/* Spec(single, batch, returns_int, sizes, parameter_count, shape, status, name, failure,
 *      error, fallback, binder, owner, doc, parts=None) */
static int Spec_init(Spec *self, PyObject *args, PyObject *kwargs)
{
    static char *names[] = {"single", "batch", "returns_int", "sizes", "parameter_count",
                            "shape", "status", "name", "failure", "error", "fallback",
                            "binder", "owner", "doc", "parts", NULL};
    PyObject *single, *batch, *sizes, *shape, *name, *failure, *error, *fallback, *binder,
             *owner, *doc, *parts = NULL;
    int returns_int, status;
    Py_ssize_t parameter_count;
    if (!PyArg_ParseTupleAndKeywords(args, kwargs, "OOpO!nO!iUOOOOOU|O!", names, &single,
                                     &batch, &returns_int, &PyTuple_Type, &sizes,
                                     &parameter_count, &PyTuple_Type, &shape, &status, &name,
                                     &failure, &error, &fallback, &binder, &owner, &doc,
                                     &PyTuple_Type, &parts))
        return -1;
    if (address_of(single, &self->single) == NULL || address_of(batch, &self->batch) == NULL)
        return -1;
    if (!PyCallable_Check(fallback) || !PyCallable_Check(failure)
            || !PyExceptionClass_Check(error)) {
        PyErr_SetString(PyExc_TypeError, "symdyn_native: fallback and failure must be "
                                         "callable and error an exception class");
        return -1;
    }
    npy_intp input_sizes[MAX_INPUTS];
    if (read_extents(sizes, MAX_INPUTS, input_sizes, NULL, "inputs") < 0
            || read_extents(shape, MAX_DIMENSIONS, self->output_shape, &self->output_size,
                            "output dimensions") < 0)
        return -1;
    self->input_count = (int)PyTuple_GET_SIZE(sizes);
    for (int i = 0; i < self->input_count; ++i) self->sizes[i] = input_sizes[i];
    self->output_ndim = (int)PyTuple_GET_SIZE(shape);
    if (self->output_ndim < 1) {
        PyErr_SetString(PyExc_ValueError, "symdyn_native: an output has a dimension or more");
        return -1;
    }
    self->returns_int = returns_int;
    self->parameter_count = parameter_count;
    self->status_kind = status;
    if (read_parts(self, parts) < 0) return -1;
    PyObject **fields[] = {&self->name, &self->failure, &self->error, &self->fallback,
                           &self->binder, &self->owner, &self->doc};
    PyObject *values[] = {name, failure, error, fallback, binder, owner, doc};
    for (size_t k = 0; k < sizeof(values) / sizeof(values[0]); ++k) {
        Py_INCREF(values[k]);
        Py_XSETREF(*fields[k], values[k]);
    }
    self->method.ml_name = PyUnicode_AsUTF8(self->name);
    self->method.ml_meth = (PyCFunction)(void (*)(void))call;
    self->method.ml_flags = METH_FASTCALL | METH_KEYWORDS;
    self->method.ml_doc = PyUnicode_AsUTF8(self->doc);
    if (self->method.ml_name == NULL || self->method.ml_doc == NULL) return -1;
    return 0;
}

static int Spec_traverse(Spec *self, visitproc visit, void *arg)
{
    Py_VISIT(self->name); Py_VISIT(self->failure); Py_VISIT(self->error);
    Py_VISIT(self->fallback); Py_VISIT(self->binder); Py_VISIT(self->owner);
    Py_VISIT(self->doc);
    return 0;
}

static int Spec_clear(Spec *self)
{
    Py_CLEAR(self->fallback); Py_CLEAR(self->binder); Py_CLEAR(self->owner);
    Py_CLEAR(self->error); Py_CLEAR(self->failure);
    return 0;
}

static void Spec_dealloc(Spec *self)
{
    PyObject_GC_UnTrack(self);
    Spec_clear(self);
    Py_CLEAR(self->name); Py_CLEAR(self->doc);
    Py_TYPE(self)->tp_free((PyObject *)self);
}

/* spec.bind(single, batch, owner): set the entry points (numba cfuncs compiled late). */
static PyObject *Spec_bind(Spec *self, PyObject *args)
{
    PyObject *single, *batch, *owner;
    if (!PyArg_ParseTuple(args, "OOO", &single, &batch, &owner)) return NULL;
    void *single_address, *batch_address;
    if (address_of(single, &single_address) == NULL) return NULL;
    if (address_of(batch, &batch_address) == NULL) return NULL;
    if (single_address == NULL) {
        PyErr_SetString(PyExc_ValueError, "symdyn_native: no single-state entry point");
        return NULL;
    }
    self->single = single_address;
    self->batch = batch_address;
    Py_INCREF(owner);
    Py_XSETREF(self->owner, owner);
    Py_RETURN_NONE;
}

/* spec.run(inputs, params, out, threads) -> status: the call after Python's checks. */
static PyObject *Spec_run(Spec *self, PyObject *args)
{
    PyObject *inputs, *params, *out;
    long threads;
    if (!PyArg_ParseTuple(args, "O!OOl", &PyTuple_Type, &inputs, &params, &out, &threads))
        return NULL;
    if (PyTuple_GET_SIZE(inputs) != self->input_count) {
        PyErr_SetString(PyExc_TypeError, "symdyn_native: wrong number of inputs");
        return NULL;
    }
    if (self->single == NULL && bind(self) < 0) return NULL;
    double *pointers[MAX_POINTERS];
    long count;
    int batched;
    int fine = gather(self, &PyTuple_GET_ITEM(inputs, 0), params, out, pointers, &count,
                      &batched);
    if (fine < 0) return NULL;
    if (fine == 0 || (batched && self->batch == NULL) || threads < 1) {
        PyErr_Format(PyExc_TypeError, "symdyn_native: %U got arrays it cannot take",
                     self->name);
        return NULL;
    }
    return PyLong_FromLong(execute(self, pointers, count, batched, threads));
}

static PyMethodDef Spec_methods[] = {
    {"bind", (PyCFunction)Spec_bind, METH_VARARGS, "bind(single, batch, owner)"},
    {"run", (PyCFunction)Spec_run, METH_VARARGS, "run(inputs, params, out, threads) -> status"},
    {NULL, NULL, 0, NULL}
};

static PyObject *Spec_bound(Spec *self, void *closure)
{
    (void)closure;
    return PyBool_FromLong(self->single != NULL);
}

static PyGetSetDef Spec_getset[] = {
    {"bound", (getter)Spec_bound, NULL, "whether the entry points are set", NULL},
    {NULL, NULL, NULL, NULL, NULL}
};

static PyTypeObject SpecType = {
    PyVarObject_HEAD_INIT(NULL, 0)
    .tp_name = "symdyn_native.Spec",
    .tp_basicsize = sizeof(Spec),
    .tp_flags = Py_TPFLAGS_DEFAULT | Py_TPFLAGS_HAVE_GC,
    .tp_doc = "One generated function's entry points, sizes and fallback.",
    .tp_new = PyType_GenericNew,
    .tp_init = (initproc)Spec_init,
    .tp_dealloc = (destructor)Spec_dealloc,
    .tp_traverse = (traverseproc)Spec_traverse,
    .tp_clear = (inquiry)Spec_clear,
    .tp_methods = Spec_methods,
    .tp_getset = Spec_getset,
};

/* function(spec) -> the builtin bound to spec. */
static PyObject *function(PyObject *module, PyObject *argument)
{
    (void)module;
    if (!PyObject_TypeCheck(argument, &SpecType)) {
        PyErr_SetString(PyExc_TypeError, "symdyn_native.function takes a Spec");
        return NULL;
    }
    Spec *spec = (Spec *)argument;
    return PyCFunction_NewEx(&spec->method, argument, NULL);
}

static PyMethodDef module_methods[] = {
    {"function", function, METH_O, "function(spec) -> the builtin of the spec"},
    {NULL, NULL, 0, NULL}
};

static struct PyModuleDef module_definition = {
    PyModuleDef_HEAD_INIT, "symdyn_native",
    "Fast Python calls of symdyn's generated functions.", -1, module_methods,
    NULL, NULL, NULL, NULL
};

PyMODINIT_FUNC PyInit_symdyn_native(void)
{
    import_array();
    if (PyType_Ready(&SpecType) < 0) return NULL;
    keyword_params = PyUnicode_InternFromString("params");
    keyword_out = PyUnicode_InternFromString("out");
    keyword_threads = PyUnicode_InternFromString("threads");
    if (keyword_params == NULL || keyword_out == NULL || keyword_threads == NULL) return NULL;
    PyObject *module = PyModule_Create(&module_definition);
    if (module == NULL) return NULL;
    Py_INCREF(&SpecType);
    if (PyModule_AddObject(module, "Spec", (PyObject *)&SpecType) < 0) {
        Py_DECREF(&SpecType);
        Py_DECREF(module);
        return NULL;
    }
    if (PyModule_AddIntConstant(module, "MAX_INPUTS", MAX_INPUTS) < 0
            || PyModule_AddIntConstant(module, "MAX_THREAD_REQUEST", MAX_THREAD_REQUEST) < 0) {
        Py_DECREF(module);
        return NULL;
    }
    return module;
}
