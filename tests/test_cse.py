"""The one CSE every emitted function goes through (eomgen.derive.cost): its result,
rebuilt from SymEngine into SymPy (FunctionPlan.temps, .values), must equal its input, with
temporaries that clash with no symbol of the input."""

from __future__ import annotations

import random

import pytest
import sympy
from conftest import REPO

from eomgen.api import load
from eomgen.emit.plan import plan, reduce_function

x, y, z, w0 = sympy.symbols("x y z _w0")


def eliminate(exprs, prefix="_w", given=()):  # type: ignore[no-untyped-def]
    """(temporaries, values, operations) of one CSE, in SymPy, as the emitters take it."""
    function = reduce_function([("v", (i,)) for i in range(len(exprs))], exprs, prefix, given)
    return function.temps, function.values, function.operations


def expand_back(temps, values):  # type: ignore[no-untyped-def]
    """The reduced expressions with every temporary substituted back, last first."""
    result = list(values)
    for sym, value in reversed(temps):
        result = [r.xreplace({sym: value}) for r in result]
    return result


def test_values_equal_the_input_at_random_points() -> None:
    exprs = [
        sympy.sin(x + y) ** 2 * z + sympy.cos(x + y) * sympy.sin(x + y) - 3 * x / (y + 2),
        sympy.exp(-x * y) * sympy.sin(x + y) + sympy.sqrt(z**2 + 1) * (x - y) ** 3,
        sympy.atan2(y, x + 1) * sympy.exp(-x * y) + sympy.Rational(7, 3) * (x - y) ** 3,
        sympy.Piecewise((x * sympy.sin(x + y), x > y), (sympy.exp(-x * y), True)),
    ]
    temps, values, ops = eliminate(exprs)
    assert len(temps) >= 3 and ops > 0  # sin(x + y), exp(-x y) and (x - y)**3 are shared
    rebuilt = expand_back(temps, values)
    rng = random.Random(3)
    for _ in range(20):
        point = {s: rng.uniform(-2, 2) for s in (x, y, z)}
        for original, back in zip(exprs, rebuilt):
            a, b = float(original.evalf(subs=point)), float(back.evalf(subs=point))
            assert abs(a - b) <= 1e-13 * max(1.0, abs(a))


def test_exponentials_come_back_as_exp() -> None:
    temps, values, _ = eliminate([sympy.exp(x) * y + sympy.exp(x) * z])
    assert any(isinstance(v, sympy.exp) for _, v in temps) or values[0].has(sympy.exp)
    assert not any(
        isinstance(p, sympy.Pow) and p.base is sympy.E
        for expr in [*values, *(v for _, v in temps)]
        for p in expr.atoms(sympy.Pow)
    )


def test_temporaries_avoid_the_symbols_of_the_input() -> None:
    exprs = [sympy.sin(x) * w0 + sympy.sin(x) ** 2, sympy.cos(x) * sympy.sin(x) + w0]
    temps, values, _ = eliminate(exprs)
    names = [sym.name for sym, _ in temps]
    assert names and "_w0" not in names and names[0] == "_w1"
    assert all(sympy.simplify(a - b) == 0 for a, b in zip(expand_back(temps, values), exprs))


def test_the_prefix_names_the_temporaries_in_order() -> None:
    temps, _, _ = eliminate(
        [sympy.sin(x) ** 2 + sympy.sin(x), sympy.cos(y) ** 2 + sympy.cos(y)], "_s"
    )
    assert [sym.name for sym, _ in temps] == [f"_s{k}" for k in range(len(temps))]


@pytest.mark.parametrize(
    ("system", "form"),
    [
        ("mass_chain", "lagrange"),  # a constant M, reduced on its own
        ("kepler", "lagrange"),  # a diagonal M
        ("sleigh", "hamilton"),  # two stages
        ("rolling_disc", "minimal"),
        ("four_bar_linkage", "multipliers"),
    ],
)
def test_mass_matrix_and_forcing_taken_from_the_rhs_are_m_and_f(system: str, form: str) -> None:
    """plan() takes mass_matrix and forcing from the rhs's CSE: each, its temporaries
    substituted back, is M's upper triangle and F at random points."""
    eqs = load(REPO / "systems" / f"{system}.yaml").derive(form)
    shared = plan(eqs)
    free = sorted(
        set().union(*(e.free_symbols for e in (*eqs.mass.values(), *eqs.forcing))), key=str
    )
    rng = random.Random(3)
    for function, slots, want in (
        (
            shared.mass_matrix,
            [("M", c) for c in eqs.mass_upper],
            [eqs.mass[c] for c in eqs.mass_upper],
        ),
        (shared.forcing, [("F", (i,)) for i in range(eqs.nz)], list(eqs.forcing)),
    ):
        assert list(function.slots) == slots
        got = expand_back(function.temps, function.values)
        assert len(got) == len(want)
        for _ in range(3):
            point = {s: rng.uniform(0.3, 1.3) for s in free}
            for a, b in zip(got, want):
                va, vb = complex(a.evalf(subs=point)), complex(b.evalf(subs=point))
                assert abs(va - vb) <= 1e-12 * max(1.0, abs(vb))
