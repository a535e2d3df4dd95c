"""The one evaluator of SymPy expression DAGs and straight-line programs outside generated
code: vectorised over many states with numpy, or exactly in a field (rational numbers,
rational functions of free parameters).

``sympy.lambdify`` prints and compiles the whole tree (with a CSE pass that is slow on
unexpanded equations of motion).  Here the expressions are flattened once into a list of
instructions (add, multiply, power, function) over numbered slots, sharing every repeated
subexpression; running it walks that list, so a call costs one numpy operation per
instruction whatever the batch size.  The same instructions run on any number type that
has ``+``, ``*`` and ``**`` (given a ``number`` converter and the functions it has), which
is how base parameters are found exactly (:mod:`symdyn.programs.base_parameters`).

Two front ends share the instructions: :class:`ProgramEvaluator` (a program's assignments
and outputs, compiled once and run at many values) and :class:`DagEvaluator` (values given
once, expressions evaluated one after another with every shared subexpression computed
once).
"""
from __future__ import annotations

import math

import numpy as np
import sympy

_ADD, _MUL, _POW, _FUNCTION = range(4)

#: numpy versions of the functions programs and equations of motion use (others are
#: evaluated through ``sympy.lambdify`` of the one function, in floats only).
NUMPY_FUNCTIONS = {sympy.sin: np.sin, sympy.cos: np.cos, sympy.tan: np.tan,
                   sympy.exp: np.exp, sympy.log: np.log, sympy.sign: np.sign,
                   sympy.Abs: np.abs, sympy.sqrt: np.sqrt, sympy.atan2: np.arctan2}


class NotExact(ValueError):
    """A value that the exact number type cannot represent (a float, pi, cos(0.3) ...)."""


def exact_number(domain):
    """A ``number`` converter into ``domain`` (e.g. ``sympy.QQ``) that refuses floats and
    irrational constants."""

    def convert(value):
        if value.is_Rational:
            return domain.convert(value)
        raise NotExact(f"the constant {value}")

    return convert


def _power(base, exponent):
    """base ** exponent in floats for an exponent that is not a SymPy integer: a float
    exponent 1/2 as a square root, others by ``numpy.power``."""
    if isinstance(exponent, float) and exponent.is_integer() and abs(exponent) <= 8:
        return _integer_power(base, int(exponent))
    if isinstance(exponent, float) and exponent == 0.5:
        return np.sqrt(base)
    return np.power(base, exponent)


def _integer_power(base, exponent: int):
    if exponent == 2:
        return base * base
    if exponent == -1:
        return 1 / base
    return base ** exponent


def _lambdified(function, count: int):
    symbols = sympy.symbols(f"x0:{count}")
    return sympy.lambdify(symbols, function(*symbols), modules=["numpy", math])


class Instructions:
    """Expressions flattened into instructions over numbered slots.

    Slots ``0 .. len(inputs) - 1`` hold the inputs (symbols, or whole subexpressions such as
    ``sin(q1)`` taken as given); every other distinct subexpression gets one slot, written by
    one instruction (or, for a number, by its converted value) after the slots it reads.
    """

    def __init__(self, inputs):
        self.inputs = tuple(sympy.sympify(x) for x in inputs)
        self.slots = {x: i for i, x in enumerate(self.inputs)}
        self.constants = []          # (slot, sympy number)
        self.code = []               # (opcode, target slot, argument slots, extra)
        self.count = len(self.inputs)

    def _new_slot(self) -> int:
        self.count += 1
        return self.count - 1

    def compile(self, expression) -> int:
        """The slot of ``expression``, adding the instructions it needs."""
        slots = self.slots
        if expression in slots:
            return slots[expression]
        stack = [(expression, False)]
        while stack:
            node, ready = stack.pop()
            if node in slots:
                continue
            if node.is_Number or node.is_NumberSymbol:
                slot = self._new_slot()
                self.constants.append((slot, node))
                slots[node] = slot
                continue
            if node.is_Symbol:
                raise KeyError(f"no value given for {node}")
            if not ready:
                stack.append((node, True))
                stack.extend((arg, False) for arg in node.args if arg not in slots)
                continue
            slots[node] = self._instruction(node)
        return slots[expression]

    def _instruction(self, node) -> int:
        slots = self.slots
        arguments = tuple(slots[a] for a in node.args)
        if node.is_Add:
            operation = (_ADD, arguments, None)
        elif node.is_Mul:
            operation = (_MUL, arguments, None)
        elif node.is_Pow:
            exponent = node.args[1]
            if exponent.is_Integer:
                operation = (_POW, arguments[:1], int(exponent))
            else:
                operation = (_POW, arguments, None)
        elif node.is_Function and not (node.is_Relational or node.is_Boolean):
            operation = (_FUNCTION, arguments, node.func)
        else:
            raise TypeError(f"cannot evaluate {type(node).__name__}: {node}")
        target = self._new_slot()
        self.code.append((operation[0], target, operation[1], operation[2]))
        return target

    def run(self, memory: list, number=float, functions=None, constants: int = 0,
            code: int = 0) -> None:
        """Fill ``memory`` (one entry per slot, the inputs already in it) from constant
        ``constants`` and instruction ``code`` on.

        Parameters
        ----------
        number : callable
            sympy number -> the number type (default float).
        functions : dict, optional
            sympy function class -> implementation (default :data:`NUMPY_FUNCTIONS`); in
            floats a function missing from it is lambdified, otherwise it is
            :class:`NotExact`.
        """
        functions = NUMPY_FUNCTIONS if functions is None else functions
        exact = number is not float
        for slot, constant in self.constants[constants:]:
            memory[slot] = number(constant)
        for opcode, target, arguments, extra in self.code[code:]:
            if opcode == _MUL:
                value = memory[arguments[0]]
                for index in arguments[1:]:
                    value = value * memory[index]
            elif opcode == _ADD:
                value = memory[arguments[0]]
                for index in arguments[1:]:
                    value = value + memory[index]
            elif opcode == _POW:
                if extra is not None:
                    value = _integer_power(memory[arguments[0]], extra)
                elif exact:
                    raise NotExact("a power with a non-integer exponent")
                else:
                    value = _power(memory[arguments[0]], memory[arguments[1]])
            else:
                implementation = functions.get(extra)
                if implementation is None:
                    if exact:
                        raise NotExact(f"the function {extra.__name__}")
                    implementation = functions[extra] = _lambdified(extra, len(arguments))
                value = implementation(*(memory[i] for i in arguments))
            memory[target] = value


class ProgramEvaluator:
    """Evaluate ``outputs`` of a program given values of its ``inputs``.

    Parameters
    ----------
    assignments : sequence of (sympy.Symbol, sympy.Expr)
        In order; each right-hand side uses inputs and earlier symbols.
    outputs : sequence of sympy.Expr
    inputs : sequence of sympy.Expr
        What is given: symbols, or whole subexpressions (``sin(q1)``) to be taken as given.
    """

    def __init__(self, assignments, outputs, inputs):
        self._instructions = Instructions(inputs)
        self.inputs = self._instructions.inputs
        slots = self._instructions.slots
        for symbol, value in assignments:
            if symbol in slots:
                continue
            slots[symbol] = self._instructions.compile(sympy.sympify(value))
        self.outputs = tuple(self._instructions.compile(sympy.sympify(x)) for x in outputs)

    def __call__(self, values, number=float, functions=None) -> list:
        """The outputs at ``values`` (one per input, numbers or arrays of one shape); see
        :meth:`Instructions.run` for ``number`` and ``functions``."""
        if len(values) != len(self.inputs):
            raise ValueError(f"expected {len(self.inputs)} input values, got {len(values)}")
        memory = [None] * self._instructions.count
        memory[:len(values)] = list(values)
        self._instructions.run(memory, number, functions)
        return [memory[slot] for slot in self.outputs]


class DagEvaluator:
    """Evaluate expressions at values given for their symbols, in floats.

    Parameters
    ----------
    values : dict
        symbol (or subexpression taken as given) -> float or numpy array (all arrays of one
        shape, e.g. (N,)).
    """

    def __init__(self, values: dict):
        self._instructions = Instructions(values)
        self._memory = list(values.values())
        self._functions = dict(NUMPY_FUNCTIONS)

    def __call__(self, expression):
        """The value of ``expression`` (every subexpression computed once per evaluator)."""
        instructions = self._instructions
        constants, code = len(instructions.constants), len(instructions.code)
        slot = instructions.compile(sympy.sympify(expression))
        self._memory.extend([None] * (instructions.count - len(self._memory)))
        instructions.run(self._memory, float, self._functions, constants, code)
        return self._memory[slot]


def evaluate_matrix(matrix, values: dict, shape: tuple) -> np.ndarray:
    """Evaluate every entry of a SymPy matrix; returns an array of ``shape + matrix.shape``."""
    evaluator = DagEvaluator(values)
    rows, columns = matrix.shape
    out = np.empty(tuple(shape) + (rows, columns))
    for i in range(rows):
        for j in range(columns):
            out[..., i, j] = evaluator(matrix[i, j])
    return out
