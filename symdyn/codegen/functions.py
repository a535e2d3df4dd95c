"""Which functions a generated module contains, and the expressions behind each.

A :class:`FunctionSpec` names a function, its input vectors (``q``, ``dq``, ``ddq``,
``tau``), and the matrix of expressions it returns.  A function whose entries are followed
by more code names a template macro as its ``epilogue`` (``cholesky_solve``: the entries
are M's lower triangle and h, and the macro solves M ddq = tau - h in place;
``clamped_square_roots``: the entries are squared rotor speeds, clamped at zero;
``cholesky_derivatives``: the entries are M's lower triangle and h, and the macro solves
for ddq, calls the function named in ``calls`` (dtau) at it and multiplies by M^-1), and
says what the integer it returns means (``status``); the manifest carries both, so neither
the templates' callers nor the runtime test function names.  A function returning several
arrays (``dtau``: dtau_dq and dtau_dv, v = dq) has a flat output whose layout, the names and
shapes of its parts in order, is ``outputs``; the manifest carries it and the runtime
splits the output by it.  One table per model kind
(:func:`manipulator_functions`, :func:`quadrotor_functions`) is registered in
:mod:`symdyn.registry` as the kind's ``functions`` slot.
"""
from __future__ import annotations

from dataclasses import dataclass, field, replace

import sympy

from ..programs.christoffel import coriolis_code
from ..programs.composite import gravity_program, mass_matrix_program
from ..programs.derivatives import closed_form_jacobians, torque_derivatives_program
from ..programs.newton_euler import newton_euler_program
from ..programs.program import Program
from ..symbolic.jacobian import potential_energy
from ..symbolic.kinematics import chain_kinematics, forward_kinematics

EPILOGUES = (None, "cholesky_solve", "clamped_square_roots", "cholesky_derivatives")
STATUSES = (None, "error", "count")
#: The groups of functions a compiled backend puts into translation units of their own
#: (:mod:`symdyn.codegen.units`): ``core``, what a first call needs, compiled first;
#: ``derivatives``, compiled after it (in the background, or when first used).
UNITS = ("core", "derivatives")
#: The ``unit`` of a function compiled in units of its own (``NAME_<function>.c`` and its
#: blocked twin, after the core): a function so large that one compiler run on it is
#: minutes (a contact set's derivatives), so that it compiles beside the others.
OWN_UNIT = "own"


@dataclass(frozen=True)
class FunctionSpec:
    """One generated function.

    Attributes
    ----------
    name : str
        ``M``, ``C``, ``g``, ``tau``, ``h``, ``fd``, ``fk``, ``friction`` or ``V`` (a
        manipulator); ``f``, ``A_hover``, ... (a quadrotor).
    inputs : tuple of str
        Names of the input vectors, in argument order.
    shape : tuple of int
        Shape of the output, e.g. (n, n) or (n,) or (4, 4).
    expressions : tuple of sympy.Expr
        The entries the function computes, row-major (for an epilogue, what it consumes).
    description : str
        One line for the header / docstring, with units.
    sizes : tuple of int
        Length of each input vector.
    assignments : tuple of (sympy.Symbol, sympy.Expr)
        A straight-line program the expressions refer to (empty for closed forms).
    block : symdyn.programs.optimisation.Block or None
        The optimised code, where it was already made while choosing between forms.
    reused_entries : tuple of (str, tuple of int)
        When given, the block is the concatenation of these entries of earlier functions'
        blocks (what they share is computed once), instead of a new optimisation.
    epilogue : {None, "cholesky_solve", "clamped_square_roots"}
        The template macro that follows the entries.
    status : {None, "error", "count"}
        What the returned int means: nothing is returned (None); the number of states that
        failed, each failure an error (``status_message`` says what failed); a count the
        caller gets back (clamped rotors).
    calls : tuple of str
        Generated functions of the same module that the epilogue calls (``dfd`` calls
        ``dtau``); the operation counts, counted from the emitted code
        (:mod:`symdyn.codegen.counting`), include their arithmetic.
    outputs : tuple of (str, tuple of int)
        The parts of a flat output, in order: name and shape of each (empty: one output of
        ``shape``).
    labels : tuple of str
        What each part stands for where its name is not it (a tree's frames whose names are
        not identifiers: ``link_0.0`` for the part ``link_0_0``); the runtime keys the
        parts by these (empty: by the part names).
    returns : tuple of str
        The parts, by name and in order, that the runtime's method of the same name returns
        (empty: all of ``outputs``); ``dfd`` returns its derivatives, not ``ddq``.
    unit : {"core", "derivatives", "own"}
        The group of translation units it is compiled in (:data:`UNITS`, or
        :data:`OWN_UNIT`: units of its own, named after it): a function calls only
        functions of its own group.
    compact : bool
        Compiled backends: the single-state function takes sin and cos of its inputs by
        the blocked kernels' polynomials (one reduction per angle, no libm call), and the
        blocked kernel stores each distinct computed output once per lane, its entry point
        writing the constant and repeated outputs of each state (wide outputs with many
        zeros or a symmetric matrix); what is computed is unchanged.
    subset_search : bool
        Whether the common-subexpression search also looks for common subsets of the terms
        of sums and the factors of products
        (:func:`symdyn.programs.optimisation.optimise`); the manipulators' straight-line
        programs of M, g, tau and h go without it (it saves 0 - 3 % of their operations
        there and is most of the search's time); dtau keeps it (5 % on the Puma 560).
    zero_filled : bool
        C: the single-state function may clear its output by one ``memset`` and store only
        the entries that are not exact zeros
        (:func:`symdyn.codegen.emission.zero_filled` decides by their number).
    manifest_fields : tuple of (str, object)
        Top-level manifest fields that say how the function was made where its kind has a
        choice (a tree's ``fd``: ``fd_method``, ``fd_operation_counts``), as (key,
        JSON-ready value) pairs; the manifest is written from the emitted functions, so
        what it says travels with the function (empty: none).
    early_stores : bool
        C: the temporaries in the order the outputs demand them, and each output that is
        one temporary stored right after it, in the single-state function and in the
        compact blocked kernel, instead of all at the end
        (:mod:`symdyn.codegen.store_placement`; ``out`` must not overlap the inputs: the
        pointers are ``restrict``).
    """

    name: str
    inputs: tuple
    shape: tuple
    expressions: tuple
    description: str
    sizes: tuple = ()
    assignments: tuple = ()
    block: object = field(default=None, compare=False)
    reused_entries: tuple = ()
    epilogue: str | None = None
    status: str | None = None
    status_message: str = ""
    calls: tuple = ()
    outputs: tuple = ()
    labels: tuple = ()
    returns: tuple = ()
    unit: str = "core"
    compact: bool = False
    subset_search: bool = True
    zero_filled: bool = False
    manifest_fields: tuple = field(default=(), compare=False)
    early_stores: bool = False

    def __post_init__(self):
        if self.epilogue not in EPILOGUES or self.status not in STATUSES:
            raise ValueError(f"{self.name}: unknown epilogue {self.epilogue!r} or status "
                             f"{self.status!r}")
        if self.unit not in (*UNITS, OWN_UNIT):
            raise ValueError(f"{self.name}: unknown unit {self.unit!r}; expected one of "
                             f"{', '.join((*UNITS, OWN_UNIT))}")
        if self.outputs and sum(_product(shape) for _, shape in self.outputs) != self.size:
            raise ValueError(f"{self.name}: the parts of its output do not add up to {self.size}")
        if not set(self.returns) <= {name for name, _ in self.outputs}:
            raise ValueError(f"{self.name}: it returns parts its output does not have")

    @property
    def size(self) -> int:
        return _product(self.shape)


def _product(shape) -> int:
    total = 1
    for extent in shape:
        total *= extent
    return total


def layout_text(outputs) -> str:
    """``"a (n, n) at 0, b (n, n) at 36"``: where each part of a flat output starts."""
    pieces, offset = [], 0
    for name, shape in outputs:
        pieces.append(f"{name} {tuple(shape)} at {offset}")
        offset += _product(shape)
    return ", ".join(pieces)


def _entries(matrix) -> tuple:
    return tuple(sympy.sympify(x) for x in sympy.Matrix(matrix))


def lower_triangle(matrix) -> tuple:
    """Entries (i, j) with j <= i, row by row."""
    n = matrix.shape[0]
    return tuple(matrix[i, j] for i in range(n) for j in range(i + 1))


def lower_triangle_indices(n: int) -> tuple:
    """Row-major flat indices of the entries (i, j), j <= i, of an (n, n) matrix."""
    return tuple(i * n + j for i in range(n) for j in range(i + 1))


#: The common-subexpression search of the manipulators' straight-line programs of M, g,
#: tau and h (FunctionSpec ``subset_search``): without SymPy's subset search, which saves
#: 0 - 3 % of their operations and is most of the search's time.
PROGRAM_SUBSET_SEARCH = False


def manipulator_functions(eom, derivatives: bool = True) -> list[FunctionSpec]:
    """The functions emitted for a manipulator (docs/DESIGN.md, "Generated code").

    Every function is a straight-line program: M and g are the Euler–Lagrange sums
    evaluated through composite pseudo-inertias
    (:mod:`symdyn.programs.composite`); C is built from ``eom``'s Christoffel
    symbols, each named once, in Pythagorean-reduced form where that is smaller; tau and h
    come from the customised Newton–Euler recursion
    (:mod:`symdyn.programs.newton_euler`); fd solves with M and h.  The backend
    checks compare each emitted function with the closed-form model and the numeric RNEA.
    With ``derivatives`` the table ends with :func:`derivative_functions`.
    """
    n = eom.dof
    zeros = [sympy.Integer(0)] * n
    reserved = [*eom.q, *eom.dq, *eom.ddq, *eom.params]
    mass_program, mass_matrix = mass_matrix_program(eom.robot, eom.q, Program("wm", reserved))
    gravity_steps, gravity = gravity_program(eom.robot, eom.q, Program("wg", reserved))
    bias_program, h = newton_euler_program(eom.robot, eom.q, eom.dq, zeros,
                                           program=Program("wh", reserved))
    coriolis_block = coriolis_code(eom, reserved)
    torque_program, tau = newton_euler_program(eom.robot, eom.q, eom.dq, eom.ddq,
                                               program=Program("wt", reserved))
    pose = forward_kinematics(eom.robot, eom.q)
    specs = [
        FunctionSpec("M", ("q",), (n, n), _entries(mass_matrix),
                     "joint-space inertia matrix M(q), (n, n), kg m^2 / kg",
                     assignments=tuple(mass_program.assignments), subset_search=PROGRAM_SUBSET_SEARCH),
        FunctionSpec("C", ("q", "dq"), (n, n), coriolis_block.outputs,
                     "Coriolis/centrifugal matrix C(q, dq) from Christoffel symbols, (n, n)",
                     block=coriolis_block),
        FunctionSpec("g", ("q",), (n,), _entries(gravity), "gravity torques g(q) = dV/dq, (n,)",
                     assignments=tuple(gravity_steps.assignments), subset_search=PROGRAM_SUBSET_SEARCH),
        FunctionSpec("tau", ("q", "dq", "ddq"), (n,), _entries(tau),
                     "inverse dynamics tau = M ddq + C dq + g + friction (by the customised "
                     "Newton-Euler recursion), (n,), N m / N",
                     assignments=tuple(torque_program.assignments), subset_search=PROGRAM_SUBSET_SEARCH),
        FunctionSpec("h", ("q", "dq"), (n,), _entries(h),
                     "bias forces h = C dq + g + friction, (n,)",
                     assignments=tuple(bias_program.assignments), subset_search=PROGRAM_SUBSET_SEARCH),
        FunctionSpec("fd", ("q", "dq", "tau"), (n,),
                     lower_triangle(mass_matrix) + _entries(h),
                     "forward dynamics ddq = M^-1 (tau - h) by Cholesky, (n,)",
                     assignments=tuple(mass_program.assignments + bias_program.assignments),
                     reused_entries=(("M", lower_triangle_indices(n)), ("h", tuple(range(n)))),
                     epilogue="cholesky_solve", status="error",
                     status_message="the mass matrix is not positive definite"),
        FunctionSpec("fk", ("q",), (4, 4), _entries(pose),
                     "pose of the tool frame (the last link frame ^0T_n unless the robot has "
                     "a tool transform), (4, 4) row-major, m"
                     if eom.robot.tool is not None else
                     "pose of the last link frame ^0T_n, (4, 4) row-major, m"),
        FunctionSpec("friction", ("dq",), (n,), _entries(eom.friction),
                     "joint friction Fv dq + Fc sign(dq), (n,)"),
        FunctionSpec("V", ("q",), (1,),
                     (potential_energy(eom.robot, chain_kinematics(eom.robot, eom.q)),),
                     "potential energy V(q) = -sum m_k g0 . p_ck, (1,), J"),
    ]
    specs = [replace(spec, sizes=(n,) * len(spec.inputs)) for spec in specs]
    if derivatives:
        specs += derivative_functions(eom, specs)
    return specs


def derivative_functions(eom, functions) -> list[FunctionSpec]:
    """``dtau`` and ``dfd`` of a manipulator, from the entries ``tau``, ``M`` and ``h`` of
    ``functions`` (its table without derivatives).

    Names are Pinocchio's, with v = dq: dtau(q, dq, ddq) gives dtau_dq = dtau/dq and
    dtau_dv = dtau/dv by reverse-mode differentiation of the tau program
    (:mod:`symdyn.programs.derivatives`); dtau/d(ddq) = M.  dfd(q, dq, tau):
    ddq = fd(q, dq, tau) by Cholesky, then dtau at that ddq (a call of ``dtau``, so its
    code is in the module once and a batch runs each step over all states with the code
    of one step in the instruction cache), then ddq_dq = -M^-1 dtau/dq,
    ddq_dv = -M^-1 dtau/dv and ddq_dtau = M^-1 from the same factor (the
    ``cholesky_derivatives`` epilogue).  The Coulomb term's sign(dq) has zero derivative;
    viscous friction gives Fv on the diagonal of dtau/dv.
    """
    n = eom.dof
    named = {spec.name: spec for spec in functions}
    torque, mass, bias = named["tau"], named["M"], named["h"]
    steps, dtau_dq, dtau_dv = torque_derivatives_program(
        eom.robot, eom.q, eom.dq, eom.ddq, torque=(torque.assignments, torque.expressions))
    square = (n, n)
    dtau_parts = (("dtau_dq", square), ("dtau_dv", square))
    dfd_parts = (("ddq", (n,)), ("ddq_dq", square), ("ddq_dv", square),
                 ("ddq_dtau", square))
    mass_lower = lower_triangle(sympy.Matrix(n, n, mass.expressions))
    specs = [
        FunctionSpec("dtau", ("q", "dq", "ddq"), (2 * n * n,),
                     _entries(dtau_dq) + _entries(dtau_dv),
                     "derivatives of the inverse dynamics: dtau_dq = dtau/dq and dtau_dv = "
                     "dtau/dv with v = dq (dtau/d(ddq) is M), row-major; out: "
                     + layout_text(dtau_parts),
                     assignments=tuple(steps.assignments), outputs=dtau_parts,
                     unit="derivatives"),
        FunctionSpec("dfd", ("q", "dq", "tau"), (n + 3 * n * n,),
                     mass_lower + tuple(bias.expressions),
                     "forward dynamics ddq and its derivatives at ddq = fd(q, dq, tau): "
                     "ddq_dq = -M^-1 dtau/dq, ddq_dv = -M^-1 dtau/dv with v = dq, "
                     "ddq_dtau = M^-1, by one Cholesky factor; out: "
                     + layout_text(dfd_parts),
                     assignments=mass.assignments + bias.assignments,
                     reused_entries=(("M", lower_triangle_indices(n)), ("h", tuple(range(n)))),
                     calls=("dtau",), epilogue="cholesky_derivatives", status="error",
                     status_message="the mass matrix is not positive definite",
                     outputs=dfd_parts, returns=("ddq_dq", "ddq_dv", "ddq_dtau"),
                     unit="derivatives"),
    ]
    return [replace(spec, sizes=(n,) * len(spec.inputs)) for spec in specs]


def manipulator_manifest(eom) -> dict:
    """What a manipulator's manifest adds: each coordinate's joint name, type, axis and
    limits (those known), the named frames (``fk`` is the pose of the tool frame) and, for
    a robot with mimic joints, each one's relation q_k = multiplier q_joint + offset
    (``mimics``; :mod:`symdyn.model.mimic`)."""
    robot = eom.robot
    joints = []
    names = robot.link_joint_names
    for index in robot.coordinates:
        link = robot.links[index]
        entry = {"name": names[index], "type": link.joint,
                 "axis": [float(v) for v in link.axis] if link.is_general else [0.0, 0.0, 1.0]}
        entry.update(link.limits.as_dict())
        joints.append(entry)
    extra = {"mimics": [
        {"name": names[index], "type": link.joint, "joint": names[link.mimic.joint],
         "multiplier": float(link.mimic.multiplier), "offset": float(link.mimic.offset)}
        for index, link in enumerate(robot.links) if link.mimic is not None]}
    return {"joints": joints, "frames": [frame.name for frame in robot.frames],
            "fk_frame": "tool" if robot.tool is not None else "last link",
            **(extra if extra["mimics"] else {})}


def quadrotor_functions(model) -> list[FunctionSpec]:
    """The functions emitted for a quadrotor: f, df (A = df/dx and B = df/du at any state
    and input, by reverse-mode differentiation of f's program), A_hover, B_hover, mixer,
    rotor_speeds, hover."""
    squared = sympy.Matrix([w ** 2 for w in model.u])
    inverse = model.mixer.inv()
    steps, jacobian = closed_form_jacobians(list(model.f), [*model.x, *model.u], "wq",
                                            [*model.x, *model.u, *model.params])
    df_parts = (("A", (12, 12)), ("B", (12, 4)))
    return [
        FunctionSpec("f", ("x", "u"), (12,), _entries(model.f),
                     "state derivative dx/dt = f(x, u), (12,)", sizes=(12, 4)),
        FunctionSpec("df", ("x", "u"), (12 * 16,),
                     _entries(jacobian[:, :12]) + _entries(jacobian[:, 12:]),
                     "Jacobians of f at (x, u): A = df/dx (12, 12), B = df/du (12, 4) per "
                     "rad/s, row-major; out: " + layout_text(df_parts), sizes=(12, 4),
                     assignments=tuple(steps.assignments), outputs=df_parts,
                     unit="derivatives"),
        FunctionSpec("A_hover", (), (12, 12), _entries(model.A),
                     "A = df/dx at hover, (12, 12)"),
        FunctionSpec("B_hover", (), (12, 4), _entries(model.B),
                     "B = df/du at hover, (12, 4), per rad/s"),
        FunctionSpec("mixer", ("u",), (4,), _entries(model.mixer * squared),
                     "wrench [T, tau_x, tau_y, tau_z] from rotor speeds, (4,), N / N m",
                     sizes=(4,)),
        FunctionSpec("rotor_speeds", ("wrench",), (4,),
                     _entries(inverse * sympy.Matrix(model.wrench)),
                     "rotor speeds (rad/s) for a wrench [T, tau_x, tau_y, tau_z]; negative "
                     "squares are clamped to 0 and counted", sizes=(4,),
                     epilogue="clamped_square_roots", status="count"),
        FunctionSpec("hover", (), (4,), _entries(model.hover_speeds),
                     "rotor speeds at hover, (4,), rad/s"),
    ]
