"""The constants of the polynomial sin and cos, written once for every language that emits it.

The C blocked kernels (``templates/c/blocked.jinja``: ``symdyn_block_reduce``,
``symdyn_block_kernel_sin``/``_cos``), and the JAX and CasADi modules through
``templates/python/straight_line.jinja``'s ``trigonometry_constants``, evaluate sin and
cos without a library call:

- a Cody–Waite reduction x = j π/2 + r with j = round(x · 2/π) and |r| ≤ π/4, π/2 in three
  parts of 33 bits (:data:`HALF_PI_PARTS`), so that each product j · part is exact for
  |j| < 2^20, that is for |x| ≤ :data:`LIMIT` (beyond it the C kernels call ``<math.h>``);
  in C the rounding is the addition and subtraction of :data:`ROUNDING_SHIFT` (1.5 · 2^52);
- fdlibm's kernels on r (``__kernel_sin``, ``__kernel_cos`` with tail 0):
  sin r = r + r^3 S(r^2), cos r = 1 − r^2/2 + r^4 C(r^2), S and C of degree 5 with the
  coefficients :data:`SINE` and :data:`COSINE`, constant term first.

Each value is kept as the literal the emitted code prints (decimal, or C99 hexadecimal for
the parts of π/2, which Python reads with ``float.fromhex``), so the printed text does not
depend on how Python would print a float.  The templates read them as the code
environment's global ``trigonometry`` (:data:`TEMPLATE_VALUES`,
:func:`symdyn.codegen.templates.code_environment`).  The reduction and the choice of the
quadrant stay in each language's template: they are written differently in C (branches
and selects), JAX (``jnp.where``) and CasADi (products by the quadrant's sine and cosine).
"""
from __future__ import annotations

#: |x| up to which the reduction is exact (the C kernels' ``SYMDYN_TRIG_LIMIT``).
LIMIT = "1.0e5"
#: 2/π, the factor whose product with x rounds to the quadrant number j.
TWO_OVER_PI = "6.36619772367581382433e-01"
#: 1.5 · 2^52: (y + shift) − shift rounds y to the nearest integer (|y| < 2^51).
ROUNDING_SHIFT = "6755399441055744.0"
#: π/2 in three parts of 33 significant bits each, C99 hexadecimal literals.
HALF_PI_PARTS = ("0x1.921fb544p+0", "0x1.0b4611a6p-34", "0x1.3198a2ep-69")
#: fdlibm's S1..S6 of __kernel_sin: sin r = r + r^3 (S1 + z (S2 + ...)), z = r^2.
SINE = ("-1.66666666666666324348e-01", "8.33333333332248946124e-03",
        "-1.98412698298579493134e-04", "2.75573137070700676789e-06",
        "-2.50507602534068634195e-08", "1.58969099521155010221e-10")
#: fdlibm's C1..C6 of __kernel_cos: cos r = 1 - z/2 + z^2 (C1 + z (C2 + ...)), z = r^2.
COSINE = ("4.16666666666666019037e-02", "-1.38888888888741095749e-03",
          "2.48015872894767294178e-05", "-2.75573143513906633035e-07",
          "2.08757232129817482790e-09", "-1.13596475577881948265e-11")

#: What the templates read as ``trigonometry.<name>``.
TEMPLATE_VALUES = {"limit": LIMIT, "two_over_pi": TWO_OVER_PI,
                   "rounding_shift": ROUNDING_SHIFT, "half_pi_parts": HALF_PI_PARTS,
                   "sine": SINE, "cosine": COSINE}
