"""Partial derivatives of emitted expressions by the symbols at given positions, two ways.

*Directly* (`matrix`): each row is differentiated as one tree, term by term
(eomgen.derive.engine.gradient), and the emitter's CSE later finds what the partials share.
For small rows this gives the fewest operations; but a row of a chain in joint angles holds
O(N²) terms, each with a sum of up to N angles, and its partials O(N³): the N-link pendulum in
joint angles at N = 24 has 4·10⁶ operations of partials, which one CSE takes half a minute
to reduce.

*Through a CSE of the rows* (`chained_matrix`), forward-mode differentiation of the reduced
rows: one CSE writes the rows with temporaries t_k = f_k(w, t_1, …, t_{k−1}), and

    ∂t_k/∂w_j = ∂f_k/∂w_j + Σ_m (∂f_k/∂t_m) (∂t_m/∂w_j),

each non-zero one a named temporary of its own (equal expressions share one name, so the
partial of sin(a_2 + … + a_7) by each of a_2, …, a_7 is one temporary), and the partials of
a row follow from its reduced expression the same way. The work is the size of the reduced
rows times the columns each temporary depends on, and what is handed on to the emitter's
CSE are small expressions of named temporaries.

abs(g) is differentiated as g sign(g) (`smooth`), with sign' = 0 away from its kink.
"""

from __future__ import annotations

from collections.abc import Iterable, Mapping, Sequence
from dataclasses import dataclass
from itertools import count

import symengine
import sympy

from eomgen.derive.engine import (
    FUNCTIONS,
    EngineExpr,
    contains,
    contains_any,
    free_symbols,
    gradient,
    to_engine,
    to_sympy,
)
from eomgen.errors import ModelError

Cell = tuple[int, int]
Definition = tuple[EngineExpr, EngineExpr]  # (temporary, its value)

# functions whose derivatives SymEngine writes out: an expression of only these needs no search
# for unevaluated derivatives in its partials
SMOOTH = tuple(
    f
    for f in FUNCTIONS
    if f not in (symengine.Abs, symengine.sign, symengine.floor, symengine.ceiling)
)
TEMPORARY = "_c"  # names of the chained route's temporaries: no user name starts with "_"


@dataclass(frozen=True)
class Chained:
    """Partials of rows as small expressions of temporaries defined in order of use."""

    definitions: tuple[Definition, ...]
    cells: dict[Cell, EngineExpr]  # the non-zero ∂row_i/∂w_j, by (i, j)


def positions(symbols: Iterable[sympy.Symbol]) -> dict[EngineExpr, int]:
    """Each (SymPy) symbol, in SymEngine, with its index."""
    return {to_engine(s): j for j, s in enumerate(symbols)}


# the terms of each of some rows, each with its symbols and 1 + its operations
TermSizes = list[list[tuple[EngineExpr, set[EngineExpr], int]]]


def term_sizes(rows: Iterable[EngineExpr]) -> TermSizes:
    """What direct_size and chained_matrix read of `rows`, found once for every argument
    differentiated by (the symbols of every term: a tenth of the 24-link joint-angle
    pendulum's emission when each argument found them again)."""
    return [
        [
            (term, free_symbols(term), int(symengine.count_ops(term)) + 1)
            for term in (row.args if isinstance(row, symengine.Add) else (row,))
        ]
        for row in rows
    ]


def direct_size(sizes: TermSizes, wrt: Mapping[EngineExpr, int]) -> int:
    """The operations of the direct partials of the rows of `sizes` (`matrix`), estimated
    without forming them: each term of a row counted once for every symbol of `wrt` it has
    (within 1.5x of the count for the systems of systems/)."""
    return sum(
        ops * sum(1 for s in symbols if s in wrt) for row in sizes for _, symbols, ops in row
    )


def matrix(
    rows: Sequence[EngineExpr], wrt: Mapping[EngineExpr, int], rough: bool | None = None
) -> dict[Cell, EngineExpr]:
    """The non-zero ∂rows_i/∂w_j for the symbols w_j at index j of `wrt`, each row
    differentiated only by the symbols it has; `rough`: whether the rows may have a kinked
    function (`kinked`, found here if not given)."""
    rough = kinked(rows) if rough is None else rough
    return {(i, j): d for i, expr in enumerate(rows) for j, d in partials(expr, wrt, rough).items()}


def kinked(exprs: Iterable[EngineExpr]) -> bool:
    """Whether any of `exprs` has a function whose derivatives SymEngine may leave unevaluated
    (one not in SMOOTH: sign, say), searched once for all of them."""
    return contains_any(exprs, (symengine.Function,), SMOOTH)


def partials(
    expr: EngineExpr, position: Mapping[EngineExpr, int], rough: bool = True
) -> dict[int, EngineExpr]:
    """{j: ∂expr/∂w_j} for the symbols w_j of `position` that expr has, zeros left out;
    `rough=False` says expr has no kinked function (`kinked`)."""
    present = sorted((s for s in free_symbols(expr) if s in position), key=lambda s: position[s])
    found = _derivatives(expr, present, rough)
    return {position[s]: d for s, d in zip(present, found) if d != 0}


def chained_matrix(
    rows: Sequence[EngineExpr],
    wrt: Mapping[EngineExpr, int],
    rough: bool | None = None,
    sizes: TermSizes | None = None,
) -> Chained:
    """The non-zero ∂rows_i/∂w_j by the chain rule through one CSE of the rows (module
    docstring): the definitions hold the rows' temporaries and their partials; `rough` as
    for `matrix`; `sizes` the rows' term_sizes, if known."""
    terms = term_sizes(rows) if sizes is None else sizes
    pairs, reduced = symengine.cse([_depending(row, wrt) for row in terms])
    rough = kinked(rows) if rough is None else rough  # the reduced rows have the rows' functions
    names = (symengine.Symbol(f"{TEMPORARY}{k}") for k in count())
    rename: dict[EngineExpr, EngineExpr] = {}
    through: dict[EngineExpr, dict[int, EngineExpr]] = {}  # temporary: {j: ∂t/∂w_j}
    named: dict[EngineExpr, EngineExpr] = {}  # a partial's value: the temporary that holds it
    definitions: list[Definition] = []

    def chain(expr: EngineExpr) -> dict[int, EngineExpr]:
        """{j: ∂expr/∂w_j} of an expression of the w and of earlier temporaries."""
        inner = [s for s in free_symbols(expr) if s in wrt or through.get(s)]
        result: dict[int, EngineExpr] = {}
        for s, d in zip(inner, _derivatives(expr, inner, rough)):
            if d == 0:
                continue
            if s in wrt:
                result[wrt[s]] = result.get(wrt[s], 0) + d
                continue
            for j, dj in through[s].items():
                result[j] = result.get(j, 0) + d * dj
        return {j: d for j, d in sorted(result.items()) if d != 0}

    for old, value in pairs:
        symbol = rename[old] = next(names)
        value = _renamed(value, rename)
        definitions.append((symbol, value))
        through[symbol] = {}
        for j, d in chain(value).items():
            if not (isinstance(d, symengine.Symbol) or d.is_Number):
                if d not in named:
                    named[d] = next(names)
                    definitions.append((named[d], d))
                d = named[d]
            through[symbol][j] = d
    cells: dict[Cell, EngineExpr] = {}
    for i, row in enumerate(reduced):
        row = _renamed(row, rename)
        cells.update(((i, j), d) for j, d in chain(row).items())
    return Chained(tuple(definitions), cells)


def _depending(
    row: list[tuple[EngineExpr, set[EngineExpr], int]], wrt: Mapping[EngineExpr, int]
) -> EngineExpr:
    """The sum of the terms of a row (of term_sizes) that have a symbol of `wrt` (the others
    have no partials)."""
    return symengine.Add(*(t for t, symbols, _ in row if any(s in wrt for s in symbols)))


def _renamed(expr: EngineExpr, rename: Mapping[EngineExpr, EngineExpr]) -> EngineExpr:
    """expr with its symbols renamed, substituting only those it has (SymEngine converts the
    whole mapping at every call)."""
    used = {s: rename[s] for s in free_symbols(expr) if s in rename}
    return expr.subs(used) if used else expr


def _derivatives(
    expr: EngineExpr, symbols: list[EngineExpr], rough: bool = True
) -> list[EngineExpr]:
    """∂expr/∂s for each s, with the derivatives of sign() set to their value 0 (looked for
    only if `rough`: expr may have a kinked function)."""
    found = gradient(expr, symbols)
    if not rough or all(isinstance(f, SMOOTH) for f in expr.atoms(symengine.Function)):
        return found
    return [_without_sign_derivatives(d) for d in found]


def smooth(expr: EngineExpr) -> EngineExpr:
    """expr with every abs(g) written g sign(g), which differentiates by the product rule."""
    if not contains(expr, (symengine.Abs,)):
        return expr
    while True:
        found = expr.atoms(symengine.Abs)
        if not found:
            return expr
        expr = expr.subs({a: a.args[0] * symengine.sign(a.args[0]) for a in found})


def _without_sign_derivatives(d: EngineExpr) -> EngineExpr:
    """d with the derivatives of sign() set to 0 (their value away from the kink); any other
    unevaluated derivative has no code to print."""
    found = d.atoms(symengine.Subs, symengine.Derivative)
    if not found:
        return d
    for atom in found:
        inner = atom.args[0] if isinstance(atom, symengine.Subs) else atom
        if not isinstance(inner.args[0], symengine.sign):
            raise ModelError(
                None,
                f"the equations have no derivative that can be emitted ({to_sympy(atom)})",
                "write the forces with smooth functions, abs() or sign()",
            )
    return d.subs(dict.fromkeys(found, symengine.Integer(0)))
