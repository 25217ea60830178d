"""eomgen.derive.trig: the sin² + cos² = 1 reduction is exact, canonical and leaves what it
cannot treat alone."""

from __future__ import annotations

import numpy as np
import pytest
import sympy
from sympy import cos, sin, tan

from eomgen.derive.trig import reduce_in, trig_reduce

a, b, m, g, l, t, u, v = sympy.symbols("a b m g l t u v")

CASES = [
    (sin(a) ** 2 + cos(a) ** 2, sympy.Integer(1)),
    (sin(a) ** 3 / cos(a) + sin(a) * cos(a), sin(a) / cos(a)),
    (tan(a) * cos(a), sin(a)),
    (sin(a) ** 4 - cos(a) ** 4, 1 - 2 * cos(a) ** 2),
    ((1 - sin(b) ** 2) / cos(b), cos(b)),
    (sympy.sqrt(g / l) * (sin(a) ** 2 + cos(a) ** 2), sympy.sqrt(g / l)),
    (sympy.exp(t) * sin(a + b) ** 2 + sympy.exp(t) * cos(a + b) ** 2, sympy.exp(t)),
    (m / 2, m / 2),
    (sympy.Integer(0), sympy.Integer(0)),
]


@pytest.mark.parametrize("expr,reduced", CASES)
def test_reduction_gives_the_short_form(expr: sympy.Expr, reduced: sympy.Expr) -> None:
    assert trig_reduce(expr) == reduced


def test_rotation_about_two_axes_is_orthogonal() -> None:
    """Rᵀ R − I of a yaw-pitch rotation reduces to the zero matrix (the test inverse() uses)."""
    yaw = sympy.Matrix([[cos(a), -sin(a), 0], [sin(a), cos(a), 0], [0, 0, 1]])
    pitch = sympy.Matrix([[cos(b), 0, sin(b)], [0, 1, 0], [-sin(b), 0, cos(b)]])
    r = yaw * pitch
    assert (r.T * r - sympy.eye(3)).applyfunc(trig_reduce).is_zero_matrix


def test_reduction_keeps_the_value() -> None:
    expr = (sin(a) ** 3 * cos(b) + u * sin(b) ** 2 * tan(a)) / (cos(a) * (1 + sin(b) ** 2)) + v**2
    reduced = reduce_in(expr, [u, v])
    rng = np.random.default_rng(3)
    for _ in range(5):
        point = {s: rng.uniform(-1.3, 1.3) for s in (a, b, u, v)}
        assert abs(float(reduced.xreplace(point)) - float(expr.xreplace(point))) < 1e-13


def test_reduce_in_groups_by_the_speed_monomials() -> None:
    expr = u * sin(a) ** 2 / cos(a) + u * cos(a) + v**2 * m * (sin(a) ** 2 + cos(a) ** 2) / 2
    assert reduce_in(expr, [u, v]) == u / cos(a) + m * v**2 / 2


def test_speeds_in_a_denominator_are_left_alone() -> None:
    expr = u * sin(a) ** 2 / (1 + v)
    assert reduce_in(expr, [u, v]) == expr


def test_minimal_outputs_lose_the_pythagorean_factors() -> None:
    """The sleigh's energy in the minimal form, after v = 0 and ẋ, ẏ from u, ω are put in,
    is (2.215) exactly, m u²/2 + (J + m l²) ω²/2, without sin θ or cos θ."""
    from conftest import REPO

    from eomgen.api import load

    eqs = load(REPO / "systems" / "sleigh.yaml").derive("minimal")
    J, w = sympy.symbols("J omega")
    assert sympy.expand(eqs.outputs["energy"] - (m * u**2 / 2 + (J + m * l**2) * w**2 / 2)) == 0
    assert not eqs.outputs["energy"].atoms(sin, cos)
