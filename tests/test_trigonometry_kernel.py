"""The polynomial sin and cos's constants (symdyn/codegen/trigonometry_kernel.py): right, and
the one source of every template that prints them (C blocked kernels, JAX and CasADi).

The accuracy test runs the C kernels' arithmetic (templates/c/blocked.jinja) in Python's
doubles, in the same order, against ``math.sin``/``math.cos``; the template tests render the
macros with stand-in values, so a literal written into a template again makes them fail."""
import math
import random
import re
from fractions import Fraction

import pytest
import sympy

from symdyn.codegen import trigonometry_kernel as kernel
from symdyn.codegen.templates import code_environment

HALF_PI = [float.fromhex(part) for part in kernel.HALF_PI_PARTS]
SINE = [float(value) for value in kernel.SINE]
COSINE = [float(value) for value in kernel.COSINE]
SHIFT = float(kernel.ROUNDING_SHIFT)


def _horner(z, coefficients):
    value = coefficients[-1]
    for coefficient in reversed(coefficients[:-1]):
        value = coefficient + z * value
    return value


def _sincos(x):
    """symdyn_block_reduce, symdyn_block_kernel_sin/_cos and the quadrant of
    symdyn_sincos_polynomial, operation by operation."""
    j = (x * float(kernel.TWO_OVER_PI) + SHIFT) - SHIFT
    quadrant = j - 4.0 * (((j * 0.25 - 0.375) + SHIFT) - SHIFT)
    r = ((x - j * HALF_PI[0]) - j * HALF_PI[1]) - j * HALF_PI[2]
    z = r * r
    sine = r + z * r * _horner(z, SINE)
    half = 0.5 * z
    w = 1.0 - half
    cosine = w + (((1.0 - w) - half) + z * (z * _horner(z, COSINE)))
    first, second = (cosine, sine) if quadrant in (1.0, 3.0) else (sine, cosine)
    return (-first if quadrant >= 2.0 else first,
            -second if quadrant in (1.0, 2.0) else second)


def test_the_parts_of_half_pi_are_33_bits_each_and_sum_to_half_pi():
    for part in HALF_PI:
        numerator = Fraction(part).numerator          # odd, or a power of 2 times an odd
        odd = numerator >> ((numerator & -numerator).bit_length() - 1)
        assert odd.bit_length() <= 33
    total = sum(sympy.Rational(Fraction(part)) for part in HALF_PI)
    assert abs((total - sympy.pi / 2) / (sympy.pi / 2)).evalf(60) < 1e-30


def test_the_kernels_are_within_an_ulp_of_one_of_libm_up_to_the_limit():
    """Absolute error at most 2^-52 (ulp of 1) for |x| <= LIMIT, multiples of pi/4 (near
    the zeros) included; relative error at most 2 ulp on the kernels' own |x| <= pi/4 and on
    random x (measured: 1 and 2 ulp)."""
    limit = float(kernel.LIMIT)
    generator = random.Random(21)
    small = [generator.uniform(-math.pi / 4, math.pi / 4) for _ in range(3000)]
    large = [generator.uniform(-limit, limit) for _ in range(3000)]
    special = [k * math.pi / 4 for k in range(-64, 65)] + [limit, -limit, 1e-300, -0.0]
    worst_absolute, worst_relative = 0.0, 0.0
    for x in small + large + special:
        for value, exact in zip(_sincos(x), (math.sin(x), math.cos(x))):
            worst_absolute = max(worst_absolute, abs(value - exact))
            if x not in special:
                worst_relative = max(worst_relative, abs(value - exact) / math.ulp(exact))
    assert worst_absolute <= 2.0 ** -52, worst_absolute
    assert worst_relative <= 2.0, worst_relative


def test_the_reduction_rounds_to_the_nearest_quadrant_number():
    for x in (0.3, 0.9, -0.9, 2.5, 1e4 + 0.1, -7.7e4):
        j = (x * float(kernel.TWO_OVER_PI) + SHIFT) - SHIFT
        assert j == round(x * 2 / math.pi)


def _stand_ins():
    """TEMPLATE_VALUES with every literal replaced by a distinct name."""
    return {"limit": "LIMIT_", "two_over_pi": "TWO_OVER_PI_", "rounding_shift": "SHIFT_",
            "half_pi_parts": tuple(f"HALF_PI_{i}_" for i in range(3)),
            "sine": tuple(f"SINE_{i}_" for i in range(6)),
            "cosine": tuple(f"COSINE_{i}_" for i in range(6))}


def _numbers(text):
    """The floating-point literals of ``text`` that look like the kernel's (ten digits or a
    hexadecimal fraction)."""
    return set(re.findall(r"\d\.\d{10,}e[-+]\d+|0x1\.[0-9a-f]+p[-+]\d+|6755399441055744", text))


@pytest.mark.parametrize("template, macro", [("c/blocked.jinja", "support"),
                                             ("c/blocked.jinja", "compact_support"),
                                             ("python/straight_line.jinja",
                                              "trigonometry_constants")])
def test_the_templates_print_the_kernels_constants_from_the_one_module(template, macro):
    environment = code_environment()
    written = getattr(environment.get_template(template).make_module(
        {"trigonometry": _stand_ins()}), macro)()
    assert not _numbers(written), _numbers(written)
    if macro != "compact_support":
        for name in ("SINE_5_", "COSINE_5_", "HALF_PI_2_", "LIMIT_"):
            assert name in written
    real = getattr(environment.get_template(template).make_module({}), macro)()
    assert _numbers(real) <= _numbers(" ".join(
        [kernel.TWO_OVER_PI, kernel.ROUNDING_SHIFT, *kernel.HALF_PI_PARTS, *kernel.SINE,
         *kernel.COSINE]))


def test_the_python_constants_are_the_kernels_values():
    written = code_environment().get_template("python/straight_line.jinja").make_module(
        {}).trigonometry_constants()
    namespace = {}
    exec(written, namespace)
    assert namespace["_SINE"] == tuple(SINE) and namespace["_COSINE"] == tuple(COSINE)
    assert namespace["_HALF_PI"] == tuple(HALF_PI)
    assert namespace["_TRIG_LIMIT"] == float(kernel.LIMIT)
    assert namespace["_TWO_OVER_PI"] == float(kernel.TWO_OVER_PI)
