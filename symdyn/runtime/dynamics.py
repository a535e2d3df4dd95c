"""The loaded dynamics of one robot: validated calls into a C library or a numba module.

Every function accepts one state, shape (n,), or a batch, shape (N, n), of float64 and
returns (n, n) / (n,) / (4, 4) — or (N, ...) for a batch — as new float64 arrays, or
writes into ``out=``; ``threads=`` splits a batch over threads.  Where the compiled
extension is available (:mod:`symdyn.runtime.extension`), the plain functions
(:attr:`Dynamics.DIRECT`) of a loaded module are the compiled functions themselves, which
do the checks of the fast case in C and hand anything else back to the methods here.
"""
from __future__ import annotations

import warnings
from pathlib import Path
from typing import NamedTuple

import numpy as np

from ..errors import InputShapeError, SymdynError
from .caller import Caller
from .linearization import (SECOND_ORDER_METHODS, semi_implicit_jacobians, state_space,
                            step_jacobians)
from .threads import thread_count

#: Names of the parts of ``dtau`` and ``dfd`` before Pinocchio's (v = dq), kept as
#: deprecated keys of :meth:`Dynamics.parts` for one release.
DEPRECATED_PART_NAMES = {"dtau_ddq": "dtau_dv", "dfd_dq": "ddq_dq", "dfd_ddq": "ddq_dv",
                         "dfd_dtau": "ddq_dtau"}


class Parts(dict):
    """The parts of a flat output by name (:meth:`Dynamics.parts`); a name of
    :data:`DEPRECATED_PART_NAMES` still gives its part, with a ``DeprecationWarning``."""

    def __missing__(self, name):
        new = DEPRECATED_PART_NAMES.get(name)
        if new is None or new not in self:
            raise KeyError(name)
        warnings.warn(f"the part {name!r} is now called {new!r} (Pinocchio's names, v = dq); "
                      "the old name goes in the next release", DeprecationWarning,
                      stacklevel=2)
        return self[new]


def as_state_array(value, n: int, name: str) -> np.ndarray:
    """A C-contiguous float64 ndarray of shape (n,) or (N, n); a clear error otherwise.

    Subclasses of ndarray (``np.memmap``, ``np.matrix``) are taken as plain arrays of
    their data (a (1, n) matrix is a batch of one state)."""
    if (type(value) is np.ndarray and value.dtype == np.float64 and value.flags.c_contiguous
            and value.flags.aligned and value.shape[-1:] == (n,) and value.ndim <= 2):
        return value                                          # the common, fast case
    if isinstance(value, np.ndarray):
        if value.dtype.kind != "f" or value.dtype.itemsize != 8:
            raise InputShapeError(f"{name}: expected a float64 array, got dtype {value.dtype}")
        # C order, aligned and native byte order (arrays received from other processes
        # may sit at an unaligned offset of their buffer), and a plain ndarray
        array = np.require(value, dtype=np.float64, requirements=("C", "A"))
        if type(array) is not np.ndarray:
            array = array.view(np.ndarray)
    else:
        try:
            array = np.ascontiguousarray(value, dtype=np.float64)
        except (TypeError, ValueError):
            raise InputShapeError(f"{name}: expected numbers, got {type(value).__name__}") \
                from None
    if array.ndim not in (1, 2) or array.shape[-1] != n:
        raise InputShapeError(f"{name}: expected shape ({n},) or (N, {n}), got {array.shape}")
    return array


class OutputPart(NamedTuple):
    """One part of a function's flat output (the manifest's ``outputs``): its name, its
    offset and size within one state's flat output, and its shape."""
    name: str
    offset: int
    size: int
    shape: tuple


class FunctionInput(NamedTuple):
    """One input of a generated function (the manifest's ``inputs`` and ``sizes``): its
    name and its size, the length of one state's vector ((size,), or (N, size) for a
    batch)."""
    name: str
    size: int


def _layouts(functions: dict) -> dict:
    """``{function: [OutputPart, ...]}`` for the functions whose flat output holds several
    arrays (the manifest's ``outputs``)."""
    layouts = {}
    for function, spec in functions.items():
        parts, offset = [], 0
        for part in spec.get("outputs") or ():
            shape = tuple(part["shape"])
            size = int(np.prod(shape, dtype=int))
            parts.append(OutputPart(part["name"], offset, size, shape))
            offset += size
        if parts:
            layouts[function] = parts
    return layouts


def is_dask_collection(value) -> bool:
    """Whether ``value`` is a dask collection (without importing dask)."""
    return type(value).__module__.split(".")[0] == "dask" and hasattr(value, "__dask_graph__")


def output_array(out, shape: tuple, arrays) -> tuple:
    """``(array to compute into, array to copy it to afterwards or None)`` for ``out=``."""
    if out is None:
        return np.empty(shape), None
    if not (isinstance(out, np.ndarray) and out.dtype == np.float64 and out.shape == shape
            and out.flags.c_contiguous and out.flags.aligned and out.flags.writeable):
        described = (f"{type(out).__name__} of shape {getattr(out, 'shape', '?')} and dtype "
                     f"{getattr(out, 'dtype', '?')}")
        raise InputShapeError(f"out: expected a writable C-contiguous float64 array of shape "
                              f"{shape}, got a {described}")
    if any(a is not None and np.may_share_memory(out, a) for a in arrays):
        return np.empty(shape), out                           # out overlaps an input
    if type(out) is not np.ndarray:                           # np.memmap: its data, plain
        return out.view(np.ndarray), None
    return out, None


class Dynamics:
    """Functions ``M, C, g, tau, h, fd, fk, friction, V`` of one generated module, and the
    derivatives ``dtau, dfd`` with ``linearize`` and ``discretize`` built on them.

    Each takes ``params=`` (free parameters), ``out=`` (an array of the result's shape to
    write into, which is returned) and ``threads=`` (threads for a batch; results do not
    depend on it).  Inputs may also be dask arrays chunked along the states, which gives a
    dask array (:mod:`symdyn.runtime.distributed`).  A loaded module pickles: it is
    loaded again from its folder (or from the sources it carries) on the other side.

    Attributes
    ----------
    name : str
    n : int
        Number of joints.
    param_names : tuple of str
        Order of the ``params=`` vector (empty if the robot has no free parameters).
    backend : str
        ``"c"``, ``"numba"``, ``"casadi"`` or ``"jax"``.
    origin : dict or None
        How :func:`symdyn.runtime.load` made it, to load it again elsewhere (pickling, dask
        blocks: :mod:`symdyn.runtime.distributed`): ``{"restore": function, "state": ...}``;
        None for one made otherwise, which does not pickle.
    """

    def __init__(self, name, n, param_names, functions: dict, backend: str, caller: Caller,
                 origin: dict | None = None):
        # n: joints of a manipulator, or the state size of a quadrotor
        self.name = name
        self.origin = origin
        self.n = n
        self.param_names = tuple(param_names)
        self.backend = backend
        self._functions = {name: dict(spec, shape_tuple=tuple(spec["shape"]),
                                      sizes_tuple=tuple(spec.get("sizes")
                                                        or [n] * len(spec["inputs"])))
                           for name, spec in functions.items()}
        self._caller = caller
        self._layouts = _layouts(functions)
        self._install_direct()

    #: Methods that are exactly ``self.call(name, *inputs, params, out, threads)``: with the
    #: compiled extension they are replaced, on the instance, by the compiled functions.
    DIRECT = ("M", "C", "g", "tau", "h", "fd", "fk", "friction")

    #: Methods that return the parts of their function's flat output that the manifest's
    #: ``returns`` names (all of ``outputs`` if it names none), as a tuple: with the
    #: compiled extension they are replaced by compiled functions that return those parts
    #: as views.
    RETURNING_PARTS = ("dtau", "dfd")

    def returned_parts(self, function: str) -> tuple:
        """The names of the parts the method ``function`` returns, in order (the
        manifest's ``returns``, else every part of its ``outputs``)."""
        spec = self._functions[function]
        return tuple(spec.get("returns") or (part.name for part in self._layouts[function]))

    def _part_places(self, function: str, names) -> list:
        """``[(offset, shape)]`` of the parts ``names`` of ``function``'s flat output, in
        that order (what :meth:`Caller.direct` takes to return them as a tuple)."""
        by_name = {part.name: part for part in self._layouts[function]}
        return [(by_name[name].offset, by_name[name].shape) for name in names]

    def _install_direct(self) -> None:
        for method in self.DIRECT:
            if method in self._functions:
                function = self._caller.direct(method, getattr(type(self), method).__get__(self))
                if function is not None:
                    setattr(self, method, function)
        for method in self.RETURNING_PARTS:
            if method in self._functions and method in self._layouts:
                parts = self._part_places(method, self.returned_parts(method))
                function = self._caller.direct(method,
                                               getattr(type(self), method).__get__(self), parts)
                if function is not None:
                    setattr(self, method, function)

    def __reduce__(self):
        # load() records how to load the module again (symdyn.runtime.distributed)
        origin = self.origin
        if origin is None:
            import pickle
            raise pickle.PicklingError(f"{self!r} was not made by symdyn.runtime.load, so it "
                                       "cannot be loaded again elsewhere")
        return origin["restore"], (origin["state"],)

    def __repr__(self):
        return (f"Dynamics({self.name!r}, n={self.n}, backend={self.backend!r}, "
                f"functions={sorted(self._functions)})")

    @classmethod
    def manifest_options(cls, manifest: dict) -> dict:
        """The keyword arguments the kind's constructor takes from the manifest besides
        its functions (:func:`symdyn.runtime.load` passes them): none here."""
        return {}

    @property
    def function_names(self) -> tuple:
        return tuple(self._functions)

    def _spec(self, function: str) -> dict:
        spec = self._functions.get(function)
        if spec is None:
            raise SymdynError(f"{self.name} has no generated function {function!r}")
        return spec

    def output_shape(self, function: str) -> tuple:
        """The shape of one state's output of ``function`` (the manifest's ``shape``)."""
        return self._spec(function)["shape_tuple"]

    def output_parts(self, function: str) -> tuple:
        """The parts of ``function``'s flat output in order, each an :class:`OutputPart`
        (the manifest's ``outputs``); empty for a function that returns one array."""
        self._spec(function)
        return tuple(self._layouts.get(function, ()))

    def inputs(self, function: str) -> tuple:
        """The inputs of ``function`` in the order it takes them, each a
        :class:`FunctionInput` (name and size; the manifest's ``inputs`` and ``sizes``);
        empty for a function without inputs.  The ``params=`` vector is not one of them
        (:attr:`param_names`)."""
        spec = self._spec(function)
        return tuple(FunctionInput(name, size)
                     for name, size in zip(spec["inputs"], spec["sizes_tuple"]))

    def casadi_function(self, function: str, target: str = "vm"):
        """The ``casadi.Function`` of generated ``function`` (a module loaded with
        ``backend="casadi"``), built from SX: named inputs (``q``, ``dq``, ``ddq`` or
        ``tau``, and ``params`` where the robot has free parameters) and outputs (one
        named after the function, or the parts of a flat output, e.g. ``dfd``'s); it
        accepts SX, MX and DM, so it goes inside an NLP, and ``.generate()`` writes C.

        ``target``: ``"vm"`` (default) for CasADi's virtual machine, where sin and cos are
        one instruction each; ``"c"`` for ``generate()`` and a C compiler: the same
        values to a few ulp (the UR5's τ within 4e-15 of ``"vm"``) with no library call
        in the written C (sin and cos of the angles by the C blocked kernels'
        polynomials, within 2.3e-16 of libm for |angle| <= 1e5 and NaN beyond, squares
        as products), faster compiled, slower in the VM.  Both solve ``fd`` and ``dfd``
        by LDLᵀ (the CasADi library's one solve; the other backends' Cholesky gives the
        same values to round-off, and ddq_0 is NaN where M is not positive definite), so
        the operations of fd and dfd are not quite the manifest's counts.  For a
        Jacobian of fd in compiled code differentiate the ``"vm"`` Function (or take
        ``dfd``): CasADi's AD through the polynomials is slower compiled (README)."""
        self._native("casadi", function)
        return self._caller.native(function, target)

    def jax_function(self, function: str):
        """The pure ``jax.numpy`` function of generated ``function`` (a module loaded
        with ``backend="jax"``), not jitted: 1-D inputs in, an array of the function's
        shape (a tuple of its parts) out; ``jax.jit``, ``jax.vmap``, ``jax.grad`` and
        ``jax.jacfwd`` compose with it."""
        return self._native("jax", function)

    def _native(self, backend: str, function: str):
        if self.backend != backend:
            raise SymdynError(f"{self.name} was loaded with backend {self.backend!r}; load "
                              f"it with backend={backend!r} for its {backend} functions")
        if function not in self._functions:
            raise SymdynError(f"{self.name} has no generated function {function!r}")
        return self._caller.native(function)

    def _parameters(self, params):
        if not self.param_names and params is None:
            return None
        if not self.param_names:
            if params is not None and len(np.atleast_1d(params)) != 0:
                raise InputShapeError(f"{self.name} has no free parameters; params= "
                                      "must be left out")
            return None
        if params is None:
            raise InputShapeError(f"{self.name} needs params= with {len(self.param_names)} "
                                  f"values: {', '.join(self.param_names)}")
        if isinstance(params, dict):
            missing = [p for p in self.param_names if p not in params]
            if missing:
                raise InputShapeError(f"params: missing {', '.join(missing)}")
            params = [params[p] for p in self.param_names]
        array = np.ascontiguousarray(params, dtype=np.float64)
        if array.shape != (len(self.param_names),):
            raise InputShapeError(f"params: expected shape ({len(self.param_names)},) in the "
                                  f"order {', '.join(self.param_names)}, got {array.shape}")
        return array

    def call(self, function: str, *inputs, params=None, return_status=False, out=None,
             threads=None):
        """Call generated ``function`` with input vectors in its declared order.

        With ``return_status`` the result is ``(out, status)``, status being what the C
        function returned (clamped rotor count for ``rotor_speeds``).  ``out``: an array
        of the result's shape to write into (returned); ``threads``: threads for a batch."""
        spec = self._spec(function)
        names = spec["inputs"]
        if len(inputs) != len(names):
            raise InputShapeError(f"{function} takes {', '.join(names)}; got {len(inputs)} "
                                  "arrays")
        threads = 1 if threads is None else thread_count(threads)
        arrays = []
        for value, size, name in zip(inputs, spec["sizes_tuple"], names):
            if type(value) is not np.ndarray and is_dask_collection(value):
                from .distributed import dask_call
                return dask_call(self, function, inputs, params, threads, return_status, out)
            arrays.append(as_state_array(value, size, name))
        batch_shape = arrays[0].shape[:-1] if arrays else ()
        for array, name in zip(arrays, names):
            if array.shape[:-1] != batch_shape:
                raise InputShapeError(f"{function}: all inputs must be (n,) or share one "
                                      f"batch size; {name} has shape {array.shape}")
        parameters = self._parameters(params) if self.param_names or params is not None \
            else None
        shape = batch_shape + spec["shape_tuple"] if batch_shape else spec["shape_tuple"]
        if out is None:
            target, copy_to = np.empty(shape), None
        else:
            target, copy_to = output_array(out, shape, [*arrays, parameters])
        status = self._caller(function, arrays, parameters, target, bool(batch_shape),
                              threads)
        if copy_to is not None:
            copy_to[...] = target
        result = target if out is None else out             # out itself, a subclass too
        return (result, status) if return_status else result

    def parts(self, function: str, *inputs, params=None, threads=None) -> dict:
        """The arrays of a function whose output has several parts (the manifest's
        ``outputs``, e.g. ``dfd``: ``ddq, ddq_dq, ddq_dv, ddq_dtau``), by name, each of
        shape (batch..., part shape), in the manifest's order.  The names before
        Pinocchio's (``dtau_ddq``, ``dfd_dq``, ``dfd_ddq``, ``dfd_dtau``) still work, with
        a ``DeprecationWarning``."""
        if function in self._functions and function not in self._layouts:
            raise SymdynError(f"{function} of {self.name} returns one array; use call()")
        out = self.call(function, *inputs, params=params, threads=threads)
        batch = out.shape[:-1]
        return Parts((name, out[..., offset:offset + size].reshape(batch + shape))
                     for name, offset, size, shape in self._layouts[function])

    def wait_compiled(self) -> None:
        """Wait until the whole module is compiled and loaded: loading a C module returns
        once its single-state core is, and compiles the rest (batch kernels, derivatives,
        the batched simulation) in the background, each waited for when first used."""
        self._caller.wait_compiled()

    def library_path(self, function: str, batched: bool = False) -> Path | None:
        """The compiled library of a C module that runs ``function`` (its batches, the
        blocked kernel where it has one, with ``batched``): the file in the compile cache
        (``load``'s ``cache_dir``, by default :func:`~symdyn.runtime.cache_root`), waiting
        for its translation unit's build.

        It is the cached copy, which stays: a library built just now was mapped from its
        build folder, removed once it is cached, so the name the loaded library carries
        (a ``ctypes.CDLL``'s) may no longer exist.  For tools that read the compiled code
        (``objdump``, ``nm``).

        Returns
        -------
        pathlib.Path or None
            None for a module without a library of its own (numba, CasADi, JAX).

        Raises
        ------
        SymdynError
            If the module has no function ``function``, or ``batched`` is asked of one
            without inputs (which has no batch).
        """
        spec = self._spec(function)
        if batched and not spec["inputs"]:
            raise SymdynError(f"{function} of {self.name} takes no inputs, so it has no batch")
        return self._caller.library_path(function, batched)

    @property
    def can_integrate(self) -> bool:
        """Whether the module has the generated C's batched simulation (``integrate``)."""
        return self._caller.integrate is not None

    def integrate(self, q0, dq0, tau, dt: float, steps: int, method: str = "rk4",
                  every: int = 1, drift_tolerance: float = float("inf"),
                  energy_floor: float = 0.0, params=None, threads=None) -> dict:
        """Integrate a batch of trajectories in the generated C (``NAME_simulate``).

        The raw entry point of :func:`symdyn.sim.simulate` for (N, n) initial states: q0,
        dq0 and the constant torques tau are (N, n); see
        :func:`symdyn.runtime.integration.c_integrator` for what it returns.
        """
        integrate = self._caller.integrate
        if integrate is None:
            raise SymdynError(f"{self.name} ({self.backend}) has no batched simulation in "
                              "generated C")
        arrays = [np.ascontiguousarray(a, dtype=np.float64) for a in (q0, dq0, tau)]
        for array, label in zip(arrays, ("q0", "dq0", "tau")):
            if array.ndim != 2 or array.shape != arrays[0].shape or array.shape[1] != self.n:
                raise InputShapeError(f"{label}: expected shape (N, {self.n}) like q0, got "
                                      f"{array.shape}")
        return integrate(*arrays, self._parameters(params), int(steps), int(every), method,
                         float(dt), float(drift_tolerance), float(energy_floor),
                         1 if threads is None else thread_count(threads))

    def M(self, q, params=None, *, out=None, threads=None):
        """Inertia matrix M(q): (n, n) or (N, n, n)."""
        return self.call("M", q, params=params, out=out, threads=threads)

    def C(self, q, dq, params=None, *, out=None, threads=None):
        """Coriolis matrix C(q, dq): (n, n) or (N, n, n)."""
        return self.call("C", q, dq, params=params, out=out, threads=threads)

    def g(self, q, params=None, *, out=None, threads=None):
        """Gravity torques g(q): (n,) or (N, n)."""
        return self.call("g", q, params=params, out=out, threads=threads)

    def tau(self, q, dq, ddq, params=None, *, out=None, threads=None):
        """Inverse dynamics tau(q, dq, ddq): (n,) or (N, n)."""
        return self.call("tau", q, dq, ddq, params=params, out=out, threads=threads)

    def h(self, q, dq, params=None, *, out=None, threads=None):
        """Bias forces h = C dq + g + friction: (n,) or (N, n)."""
        return self.call("h", q, dq, params=params, out=out, threads=threads)

    def fd(self, q, dq, tau, params=None, *, out=None, threads=None):
        """Forward dynamics ddq = M^-1 (tau - h): (n,) or (N, n)."""
        return self.call("fd", q, dq, tau, params=params, out=out, threads=threads)

    def fk(self, q, params=None, *, out=None, threads=None):
        """Pose of the last link frame, (4, 4) or (N, 4, 4)."""
        return self.call("fk", q, params=params, out=out, threads=threads)

    def friction(self, dq, params=None, *, out=None, threads=None):
        """Joint friction Fv dq + Fc sign(dq): (n,) or (N, n)."""
        return self.call("friction", dq, params=params, out=out, threads=threads)

    def V(self, q, params=None, *, threads=None):
        """Potential energy V(q) in J: a float, or (N,) for a batch."""
        value = self.call("V", q, params=params, threads=threads)[..., 0]
        return float(value) if value.ndim == 0 else value

    def dtau(self, q, dq, ddq, params=None, *, threads=None):
        """Derivatives of the inverse dynamics tau(q, v, a) with v = dq, a = ddq, analytic
        (Pinocchio's ``computeRNEADerivatives`` and names).

        Returns
        -------
        dtau_dq : ndarray (n, n) or (N, n, n)
            dtau_i/dq_j.
        dtau_dv : ndarray (n, n) or (N, n, n)
            dtau_i/dv_j, the derivative with respect to the velocity v = dq; the derivative
            with respect to the acceleration (Pinocchio's dtau_da) is M(q).  Viscous
            friction adds Fv on the diagonal; Coulomb friction's sign(dq) has zero
            derivative (away from dq = 0).
        """
        parts = self.parts("dtau", q, dq, ddq, params=params, threads=threads)
        return tuple(parts[name] for name in self.returned_parts("dtau"))

    def dfd(self, q, dq, tau, params=None, *, threads=None):
        """Derivatives of the forward dynamics ddq = fd(q, v, tau) with v = dq, analytic
        (Pinocchio's ``computeABADerivatives`` and names): ddq_dx = -M^-1 dtau_dx at
        ddq = fd(q, dq, tau), ddq_dtau = M^-1 (one Cholesky factor of M).

        Returns
        -------
        ddq_dq, ddq_dv, ddq_dtau : ndarray (n, n) or (N, n, n)
            d(ddq)/dq, d(ddq)/dv (v = dq) and d(ddq)/dtau = M^-1.  ``parts("dfd", ...)``
            also gives ``ddq`` itself.
        """
        parts = self.parts("dfd", q, dq, tau, params=params, threads=threads)
        return tuple(parts[name] for name in self.returned_parts("dfd"))

    def linearize(self, q, dq, tau, params=None, *, threads=None):
        """Continuous-time linearisation of dx/dt = (dq, fd(q, dq, tau)) for the state
        x = (q, dq) and input tau.

        Returns
        -------
        A : ndarray (2n, 2n) or (N, 2n, 2n)
            [[0, I], [ddq_dq, ddq_dv]].
        B : ndarray (2n, n) or (N, 2n, n)
            [[0], [M^-1]].
        """
        return state_space(*self.dfd(q, dq, tau, params=params, threads=threads))

    def discretize(self, q, dq, tau, dt, method: str = "rk4", params=None):
        """Jacobians of one integrator step x+ = step(x, tau) from x = (q, dq), with tau
        held over the step (zero-order hold), exactly (the chain rule through the stages).

        Parameters
        ----------
        q, dq, tau : array_like (n,) or (N, n)
        dt : float
            Step, s.
        method : {"rk4", "euler", "semi-implicit"}
            Classic RK4, explicit Euler (x+ = x + dt f), or semi-implicit Euler
            (dq+ = dq + dt fd, q+ = q + dt dq+, as ``symdyn.simulate``'s method).

        Returns
        -------
        A_d : ndarray (2n, 2n) or (N, 2n, 2n)
        B_d : ndarray (2n, n) or (N, 2n, n)
        """
        n = self.n
        if method not in SECOND_ORDER_METHODS:
            raise SymdynError(f"unknown method {method!r}; expected one of "
                              f"{', '.join(SECOND_ORDER_METHODS)}")
        if method == "semi-implicit":
            return semi_implicit_jacobians(
                lambda a, b, c: self.dfd(a, b, c, params=params), q, dq, tau, dt)

        def evaluate(x, u):
            parts = self.parts("dfd", x[..., :n], x[..., n:], u, params=params)
            A, B = state_space(parts["ddq_dq"], parts["ddq_dv"], parts["ddq_dtau"])
            return np.concatenate([x[..., n:], parts["ddq"]], -1), A, B

        x = np.concatenate([as_state_array(q, n, "q"), as_state_array(dq, n, "dq")], -1)
        return step_jacobians(evaluate, x, as_state_array(tau, n, "tau"), dt, method)


class QuadrotorDynamics(Dynamics):
    """Generated quadrotor model: ``f, df, A_hover, B_hover, mixer, rotor_speeds, hover``,
    with ``linearize`` and ``discretize`` at any state and input.

    State x (12,): position, ZYX Euler angles, world velocity, body rates; input u (4,):
    rotor speeds in rad/s.
    """

    DIRECT = Dynamics.DIRECT + ("f", "mixer")

    def f(self, x, u, params=None, *, out=None, threads=None):
        """dx/dt = f(x, u): (12,) or (N, 12)."""
        return self.call("f", x, u, params=params, out=out, threads=threads)

    def A_hover(self, params=None):
        """df/dx at hover, (12, 12)."""
        return self.call("A_hover", params=params)

    def B_hover(self, params=None):
        """df/du at hover, (12, 4)."""
        return self.call("B_hover", params=params)

    def hover(self, params=None):
        """Rotor speeds at hover, (4,) rad/s."""
        return self.call("hover", params=params)

    def linearize(self, x, u, params=None):
        """A = df/dx (12, 12) and B = df/du (12, 4) (per rad/s) at any state x and rotor
        speeds u, analytic; (N, 12, 12) and (N, 12, 4) for a batch."""
        return tuple(self.parts("df", x, u, params=params).values())

    def discretize(self, x, u, dt, method: str = "rk4", params=None):
        """Jacobians (A_d, B_d) of one integrator step from x with the rotor speeds u held
        over the step, exactly.

        Parameters
        ----------
        x : array_like (12,) or (N, 12)
        u : array_like (4,) or (N, 4), rad/s
        dt : float
            Step, s.
        method : {"rk4", "euler"}
        """
        def evaluate(state, speeds):
            A, B = self.linearize(state, speeds, params=params)
            return self.f(state, speeds, params=params), A, B

        return step_jacobians(evaluate, as_state_array(x, 12, "x"), as_state_array(u, 4, "u"),
                              dt, method)

    def mixer(self, u, params=None, *, out=None, threads=None):
        """Wrench [T, tau_x, tau_y, tau_z] of rotor speeds u: (4,) or (N, 4)."""
        return self.call("mixer", u, params=params, out=out, threads=threads)

    def rotor_speeds(self, wrench, params=None):
        """Rotor speeds for a desired wrench, and how many rotors were clamped.

        Returns
        -------
        speeds : ndarray, (4,) or (N, 4), rad/s
        clamped : int
            Number of rotors (over the batch) whose squared speed came out negative and was
            set to zero: 0 means the wrench is feasible.
        """
        return self.call("rotor_speeds", wrench, params=params, return_status=True)
