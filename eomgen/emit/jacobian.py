"""Sparse Jacobians of the state derivative, ∂ẋ/∂x, ∂ẋ/∂u and ∂ẋ/∂p, for every form.

Every form's state derivative is ẋ = R(x, t, p, u, z): the form's own rates (Equations.rates,
the Hamiltonian forms), or R = (K, z[:ns]) with the kinematics K, where z solves
M(x, t, p, u) z = F(x, t, p, u) (with z[:first] first from M's leading block in a two-stage
form, whose second block's forcing uses those unknowns). Differentiating M z = F by one
argument w (a state, an input channel or a parameter) gives

    M ∂z/∂w = G,   G = ∂F/∂w − Σ_k (∂M_{:,k}/∂w) z_k  (+ ∂F/∂z ∂z/∂w: the second block),
    ∂ẋ/∂w = ∂R/∂w + ∂R/∂z ∂z/∂w.

G, ∂R/∂w, ∂R/∂z and ∂F/∂z are differentiated by SymEngine with z as symbols, which the
emitted code fills with the unknowns it has solved for; M is never inverted symbolically:
the emitted code solves M Y = G numerically with the factors of M, column by column, and
applies ∂R/∂z to Y. Each emitted function is one CSE (eomgen.emit.plan.reduce_function).

The structural pattern follows the equations, not a dense matrix: a row of ẋ holds column j
if ∂R_i/∂w_j ≠ 0, or ∂R_i/∂z_k ≠ 0 for a k whose row of Y holds j. The structural non-zeros
of M⁻¹ follow the connected components of M's sparsity graph, so row k of Y holds column j
if G[k', j] ≠ 0 for some k' in k's component (the second block's G including ∂F/∂z Y of the
first). abs(g) is differentiated as g sign(g), with sign' = 0 away from its kink.
"""

from __future__ import annotations

from collections.abc import Iterable, Mapping, Sequence
from dataclasses import dataclass

import symengine
import sympy

from eomgen.derive.engine import (
    FUNCTIONS,
    EngineExpr,
    contains,
    free_symbols,
    gradient,
    to_engine,
    to_sympy,
)
from eomgen.emit.plan import FunctionPlan, Slot, reduce_function
from eomgen.equations import Equations
from eomgen.errors import ModelError

Cell = tuple[int, int]
ARGUMENTS = ("x", "u", "p")  # the Jacobians, by the argument they differentiate by


@dataclass(frozen=True)
class Jacobian:
    """One of ∂ẋ/∂x, ∂ẋ/∂u, ∂ẋ/∂p: its pattern and the function that evaluates its parts."""

    argument: str  # "x", "u" or "p"
    columns: int
    cells: tuple[Cell, ...]  # (row, column) of the structural non-zeros, row by row
    forcing_cells: tuple[Cell, ...]  # (row k, column j) of G's non-zeros, column by column
    solved_cells: frozenset[Cell]  # (row k, column j) of Y = ∂z/∂w's structural non-zeros
    coupled_cells: tuple[Cell, ...]  # second-block cells of G that only ∂F/∂z Y fills
    function: FunctionPlan  # ("J", (e,)): ∂R/∂w of cells[e]; ("G", (e,)): forcing_cells[e]


@dataclass(frozen=True)
class JacobianPlan:
    """The three Jacobians of one Equations and what they share at one state."""

    first: int  # unknowns of the first solve (all of them for a single solve)
    mass_cells: tuple[Cell, ...]  # the upper triangle of M, row by row: the "m" slots
    rate_cells: tuple[Cell, ...]  # (row i of ẋ, unknown k) of ∂R/∂z's non-zeros, row by row
    coupling_cells: tuple[Cell, ...]  # (row r >= first, unknown m < first) of ∂F/∂z, row by row
    components: tuple[tuple[int, ...], ...]  # rows of M's connected blocks, by first row
    common: FunctionPlan  # ("m", (e,)): M; ("rz", (e,)): ∂R/∂z; ("fz", (e,)): ∂F/∂z
    jacobians: tuple[Jacobian, ...]  # by ARGUMENTS

    def fed_cells(self, jac: Jacobian) -> list[int]:
        """The positions in jac.cells of the entries that ∂R/∂z Y adds to."""
        rates = _rows(self.rate_cells)
        return [
            e
            for e, (i, j) in enumerate(jac.cells)
            if any((k, j) in jac.solved_cells for k in rates.get(i, ()))
        ]


def products(
    jac: Jacobian, targets: Sequence[Cell], left: Sequence[Cell]
) -> list[tuple[int, int, Cell]]:
    """(e, a, (k, j)) for each term left[a] Y[k, j] of the sums
    target[e] += Σ_k left[i, k] Y[k, j] over the cells (i, j) = targets[e], in order of e, with
    Y = ∂z/∂w of `jac` (left: ∂R/∂z, or ∂F/∂z of a two-stage form, by their cells)."""
    rows = _rows(left)
    where = {cell: a for a, cell in enumerate(left)}
    return [
        (e, where[i, k], (k, j))
        for e, (i, j) in enumerate(targets)
        for k in rows.get(i, ())
        if (k, j) in jac.solved_cells
    ]


def _rows(cells: Iterable[Cell]) -> dict[int, list[int]]:
    """The columns of `cells` by row."""
    rows: dict[int, list[int]] = {}
    for i, k in cells:
        rows.setdefault(i, []).append(k)
    return rows


def jacobian_plan(eqs: Equations) -> JacobianPlan:
    """Differentiate `eqs` for its three Jacobians and CSE each emitted function once."""
    nz = eqs.nz
    first = eqs.first_block or nz
    rates = list(eqs.rates) if eqs.rates else [*eqs.kinematics, *eqs.unknowns[: eqs.ns]]
    rates_e = [_smooth(to_engine(r)) for r in rates]
    unknowns = _positions(eqs.unknowns)
    upper = eqs.mass_upper
    mass_e = {cell: _smooth(to_engine(eqs.mass[cell])) for cell in upper}
    forcing_e = [_smooth(to_engine(f)) for f in eqs.forcing]
    inertia_e = [_smooth(to_engine(a)) for a in eqs.mass_times_unknowns]
    rate_z = _matrix(rates_e, unknowns)
    coupling = {(r, m): d for (r, m), d in _matrix(forcing_e, unknowns).items() if m < first}
    components = _components(nz, eqs.mass)
    z_e = list(unknowns)  # in the order of z
    jacobians = []
    for argument, wrt in zip(ARGUMENTS, (eqs.states, eqs.channels, eqs.parameters)):
        position = _positions(wrt)
        direct = _matrix(rates_e, position)
        forcing = _forcing_partials(forcing_e, mass_e, z_e, position, inertia_e)
        stages = (range(first), range(first, nz))
        jacobians.append(
            _jacobian(argument, len(wrt), direct, forcing, rate_z, coupling, components, stages)
        )
    m_slots: list[Slot] = [("m", (e,)) for e in range(len(upper))]
    rate_cells = sorted(rate_z)
    coupling_cells = sorted(coupling)
    common = reduce_function(
        m_slots
        + [("rz", (e,)) for e in range(len(rate_cells))]
        + [("fz", (e,)) for e in range(len(coupling_cells))],
        [eqs.mass[c] for c in upper]
        + [rate_z[c] for c in rate_cells]
        + [coupling[c] for c in coupling_cells],
    )
    return JacobianPlan(
        first,
        tuple(upper),
        tuple(rate_cells),
        tuple(coupling_cells),
        tuple(components),
        common,
        tuple(jacobians),
    )


def _jacobian(
    argument: str,
    columns: int,
    direct: Mapping[Cell, EngineExpr],
    forcing: Mapping[Cell, EngineExpr],
    rate_z: Mapping[Cell, EngineExpr],
    coupling: Mapping[Cell, EngineExpr],
    components: Sequence[tuple[int, ...]],
    stages: tuple[range, range],
) -> Jacobian:
    """The pattern of one Jacobian (module docstring) and the CSE of its parts."""
    g_cols: dict[int, set[int]] = {}
    for k, j in forcing:
        g_cols.setdefault(k, set()).add(j)
    y_cols: dict[int, set[int]] = {}
    coupled: set[Cell] = set()
    for stage in stages:
        for r, m in coupling:  # second block: G picks up ∂F/∂z Y of the first
            if r in stage:
                extra = y_cols.get(m, set()) - g_cols.get(r, set())
                coupled |= {(r, j) for j in extra}
                g_cols.setdefault(r, set()).update(extra)
        for block in components:
            if block[0] in stage:
                cols = set().union(*(g_cols.get(k, set()) for k in block))
                y_cols.update((k, cols) for k in block)
    j_cols: dict[int, set[int]] = {}
    for i, j in direct:
        j_cols.setdefault(i, set()).add(j)
    for i, k in rate_z:
        j_cols.setdefault(i, set()).update(y_cols.get(k, ()))
    cells = tuple(sorted((i, j) for i, cols in j_cols.items() for j in cols))
    forcing_cells = tuple(sorted(forcing, key=lambda c: (c[1], c[0])))
    slots: list[Slot] = []
    values: list[EngineExpr] = []
    for e, cell in enumerate(cells):
        if cell in direct:
            slots.append(("J", (e,)))
            values.append(direct[cell])
    for e, cell in enumerate(forcing_cells):
        slots.append(("G", (e,)))
        values.append(forcing[cell])
    return Jacobian(
        argument,
        columns,
        cells,
        forcing_cells,
        frozenset((k, j) for k, cols in y_cols.items() for j in cols),
        tuple(sorted(coupled, key=lambda c: (c[1], c[0]))),
        reduce_function(slots, values),
    )


def _forcing_partials(
    forcing: Sequence[EngineExpr],
    mass: Mapping[Cell, EngineExpr],
    unknowns: Sequence[EngineExpr],
    wrt: Mapping[EngineExpr, int],
    inertia: Sequence[EngineExpr] = (),
) -> dict[Cell, EngineExpr]:
    """G = ∂F/∂w − Σ_k (∂M_{:,k}/∂w) z_k at fixed z, by its non-zero cells (k, j); with
    `inertia` (M z written out, Equations.mass_times_unknowns) G = ∂(F − M z)/∂w."""
    if inertia:
        residual = [f - a for f, a in zip(forcing, inertia)]
        return {cell: value for cell, value in _matrix(residual, wrt).items() if value != 0}
    result = dict(_matrix(forcing, wrt))
    for (i, k), entry in mass.items():
        for j, d in _partials(entry, wrt).items():
            for row, col in {(i, k), (k, i)}:  # M is symmetric: one derivative, both cells
                result[row, j] = result.get((row, j), 0) - d * unknowns[col]
    return {cell: value for cell, value in result.items() if value != 0}


def _positions(symbols: Iterable[sympy.Symbol]) -> dict[EngineExpr, int]:
    """Each symbol, in SymEngine, with its index."""
    return {to_engine(s): j for j, s in enumerate(symbols)}


def _matrix(rows: Sequence[EngineExpr], wrt: Mapping[EngineExpr, int]) -> dict[Cell, EngineExpr]:
    """The non-zero ∂rows_i/∂w_j for the symbols w_j at index j of `wrt`, each row
    differentiated only by the symbols it has."""
    return {(i, j): d for i, expr in enumerate(rows) for j, d in _partials(expr, wrt).items()}


def _partials(expr: EngineExpr, position: Mapping[EngineExpr, int]) -> dict[int, EngineExpr]:
    """{j: ∂expr/∂w_j} for the symbols w_j of `position` that expr has, zeros left out."""
    present = sorted((s for s in free_symbols(expr) if s in position), key=lambda s: position[s])
    result = {}
    plain = all(isinstance(f, SMOOTH) for f in expr.atoms(symengine.Function))
    for s, d in zip(present, gradient(expr, present)):
        d = d if plain else _without_sign_derivatives(d)
        if d != 0:
            result[position[s]] = d
    return result


# functions whose derivatives SymEngine writes out: an expression of only these needs no search
# for unevaluated derivatives in its partials
SMOOTH = tuple(
    f
    for f in FUNCTIONS
    if f not in (symengine.Abs, symengine.sign, symengine.floor, symengine.ceiling)
)


def _smooth(expr: EngineExpr) -> EngineExpr:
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


def _components(n: int, cells: Iterable[Cell]) -> list[tuple[int, ...]]:
    """The rows of each connected component of the graph with edges `cells`, by first row."""
    parent = list(range(n))

    def root(i: int) -> int:
        while parent[i] != i:
            parent[i] = parent[parent[i]]
            i = parent[i]
        return i

    for i, j in cells:
        a, b = root(i), root(j)
        if a != b:
            parent[max(a, b)] = min(a, b)
    blocks: dict[int, list[int]] = {}
    for i in range(n):
        blocks.setdefault(root(i), []).append(i)
    return [tuple(rows) for _, rows in sorted(blocks.items())]
