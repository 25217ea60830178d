"""Partials through a CSE of the rows (eomgen.emit.partials.chained_matrix) against the direct
partials, and the CSE that takes the chained route's temporaries as given
(eomgen.derive.cost.reduce_expressions, in_order_of_use): the same numbers at random points."""

from __future__ import annotations

import random

import symengine
import sympy

from eomgen.derive.cost import in_order_of_use
from eomgen.emit.partials import chained_matrix, matrix, smooth
from eomgen.emit.plan import reduce_function

a1, a2, a3, v1, v2, z1, k = symengine.symbols("a1 a2 a3 v1 v2 z1 k")
WRT = {s: j for j, s in enumerate((a1, a2, a3, v1, v2))}


def eliminate(exprs, prefix="_w", given=()):  # type: ignore[no-untyped-def]
    """(temporaries, values, operations) of one CSE, in SymPy, as the emitters take it."""
    function = reduce_function([("v", (i,)) for i in range(len(exprs))], exprs, prefix, given)
    return function.temps, function.values, function.operations


def rows() -> list[symengine.Basic]:
    """Rows like a chain's F − M z in joint angles: sums of angles under sin and cos, speeds
    squared, a shared subtree, abs() and sign(), and a parameter that is not differentiated."""
    s123, s23 = symengine.sin(a1 + a2 + a3), symengine.sin(a2 + a3)
    return [
        smooth(k * (v1 + v2) ** 2 * s23 - k * symengine.cos(a1 + a2) * z1 + 3 * s123),
        smooth(s123 * s23 * v1 - symengine.Abs(v2 - a3) * v2 + symengine.sign(v1) * a1),
        smooth(k * symengine.cos(a3) * (v1 + v2) ** 2 + symengine.exp(-a2 * v1) * s23),
        smooth(z1 * k),  # depends on none of the symbols differentiated by
    ]


def evaluate(definitions, exprs, point):  # type: ignore[no-untyped-def]
    """exprs at `point`, the definitions evaluated in order first."""
    values = dict(point)
    for symbol, value in definitions:
        values[symbol] = float(value.subs(values))
    return [float(e.subs(values)) for e in exprs]


def points(count: int) -> list[dict[symengine.Basic, float]]:
    rng = random.Random(11)
    return [{s: rng.uniform(-1.5, 1.5) for s in (a1, a2, a3, v1, v2, z1, k)} for _ in range(count)]


def test_chained_partials_equal_the_direct_ones() -> None:
    direct = matrix(rows(), WRT)
    chained = chained_matrix(rows(), WRT)
    assert set(chained.cells) == set(direct)  # no structural zero lost or added here
    assert all(i != 3 for i, _ in direct)  # the last row has no partials
    cells = sorted(direct)
    for point in points(10):
        want = evaluate((), [direct[c] for c in cells], point)
        got = evaluate(chained.definitions, [chained.cells[c] for c in cells], point)
        for w, g in zip(want, got):
            assert abs(w - g) <= 1e-13 * max(1.0, abs(w))


def test_a_shared_partial_is_one_temporary() -> None:
    """sin(a1 + a2 + a3), shared by two rows, is a temporary; its partial by each a_j is the
    same, one named temporary, and so is each row's partial."""
    shared = symengine.sin(a1 + a2 + a3)
    chained = chained_matrix([shared * v1 * v2, shared * v1 + k], WRT)
    for row in range(2):
        (partial,) = {chained.cells[row, j] for j in range(3)}
        assert partial != 0
    by_name = {str(s): v for s, v in chained.definitions}
    derivatives = [v for v in by_name.values() if v.has(symengine.cos(a1 + a2 + a3))]
    assert len(derivatives) == 1 and all(name.startswith("_c") for name in by_name)


def test_in_order_of_use_places_each_definition_after_what_it_uses() -> None:
    t1, t2, t3, t4 = symengine.symbols("t1 t2 t3 t4")
    definitions = [(t3, t1 + t2), (t1, a1 * 2), (t4, a2**2), (t2, t1 * a3)]
    ordered = in_order_of_use(definitions, [t3 + v1])
    assert [s for s, _ in ordered] == [t1, t2, t3]  # t4 unused; t1 before t2 before t3
    already = [(t1, a1 * 2), (t2, t1 * a3), (t3, t1 + t2)]
    assert in_order_of_use(already, [t3, t2]) == already


def test_eliminate_with_given_definitions_keeps_the_values() -> None:
    chained = chained_matrix(rows(), WRT)
    cells = sorted(chained.cells)
    temps, values, ops = eliminate([chained.cells[c] for c in cells], "_w", chained.definitions)
    assert ops > 0 and all(sym.name.startswith("_w") for sym, _ in temps)
    direct = matrix(rows(), WRT)
    for point in points(5):
        sympy_point = {sympy.Symbol(str(s)): v for s, v in point.items()}
        known = dict(sympy_point)
        for sym, value in temps:
            known[sym] = float(value.xreplace(known))
        got = [float(v.xreplace(known)) for v in values]
        want = evaluate((), [direct[c] for c in cells], point)
        for w, g in zip(want, got):
            assert abs(w - g) <= 1e-13 * max(1.0, abs(w))
