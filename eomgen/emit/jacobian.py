"""Sparse Jacobians of the state derivative, ∂ẋ/∂x, ∂ẋ/∂u and ∂ẋ/∂p, for every form.

Every form's state derivative is ẋ = R(x, t, p, u, z): the form's own rates (Equations.rates,
the Hamiltonian forms), or R = (K, z[:ns]) with the kinematics K, where z solves
M(x, t, p, u) z = F(x, t, p, u) (with z[:first] first from M's leading block in a two-stage
form, whose second block's forcing uses those unknowns). Differentiating M z = F by one
argument w (a state, an input channel or a parameter) gives

    M ∂z/∂w = G,   G = ∂F/∂w − Σ_k (∂M_{:,k}/∂w) z_k  (+ ∂F/∂z ∂z/∂w: the second block),
    ∂ẋ/∂w = ∂R/∂w + ∂R/∂z ∂z/∂w.

G, ∂R/∂w, ∂R/∂z and ∂F/∂z are differentiated by SymEngine with z as symbols, which the
emitted code fills with the unknowns it has solved for. G is formed directly, or, where the
direct partials would be too large to reduce (DIRECT_LIMIT), by the chain rule through a CSE
of F − M z (eomgen.emit.partials). M is never inverted symbolically:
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

from eomgen.derive.engine import EngineExpr, distinct_nodes, to_engine
from eomgen.emit.partials import (
    Cell,
    Chained,
    chained_matrix,
    direct_size,
    kinked,
    matrix,
    partials,
    positions,
    smooth,
    term_sizes,
)
from eomgen.emit.plan import FunctionPlan, Slot, reduce_function
from eomgen.equations import Equations

ARGUMENTS = ("x", "u", "p")  # the Jacobians, by the argument they differentiate by
# G is formed directly where its direct partials (estimated, partials.direct_size) have at
# most this many operations (the absolute-angle pendulum at N = 32, 9·10⁴: they reduce in
# 0.4 s, to two thirds of the chained route's operations), and through the CSE of F − M z
# above (those of the joint-angle pendulum at N = 16, 8·10⁵, take seconds to reduce, at
# N = 24 half a minute)
DIRECT_LIMIT = 200_000
# Between DIRECT_FLOOR and DIRECT_LIMIT the two routes' work is weighed (_direct). SymEngine
# differentiates the rows of F − M z as trees: a subtree they share is differentiated at each
# use and its partials come back unshared, for the CSE to find again, so the direct route's
# work is the direct_size of the trees; the chained route's is its CSE of the rows, which
# walks each distinct subtree once, and the partials of those, about distinct nodes × columns
# each. SHARING_COST weighs the second against the first (measured on systems/: the direct
# route's operations are fewer where the trees share little, as in the absolute-angle
# pendulum, 1.6·10⁴ against 2.0·10⁴ at N = 32; the chained route's where they share much, as
# in the joint-angle pendulum's ∂/∂p at N = 16, 3.1·10³ against 3.6·10³, in two thirds of
# the time)
DIRECT_FLOOR = 60_000
SHARING_COST = 5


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
    jacobians: tuple[Jacobian, ...]  # those asked for, in the order of ARGUMENTS

    def fed_cells(self, jac: Jacobian) -> list[int]:
        """The positions in jac.cells of the entries that ∂R/∂z Y adds to."""
        rates = _rows(self.rate_cells)
        return [
            e
            for e, (i, j) in enumerate(jac.cells)
            if any((k, j) in jac.solved_cells for k in rates.get(i, ()))
        ]


def listed(names: Sequence[str]) -> str:
    """ "a", "a and b", "a, b and c": names in a sentence of the emitted comments."""
    return names[0] if len(names) == 1 else f"{', '.join(names[:-1])} and {names[-1]}"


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


def jacobian_plan(eqs: Equations, arguments: Sequence[str] = ARGUMENTS) -> JacobianPlan:
    """Differentiate `eqs` for the Jacobians by `arguments` (some of ARGUMENTS; all three by
    default) and CSE each emitted function once."""
    nz = eqs.nz
    first = eqs.first_block or nz
    rates = list(eqs.rates) if eqs.rates else [*eqs.kinematics, *eqs.unknowns[: eqs.ns]]
    unknowns = positions(eqs.unknowns)
    upper = eqs.mass_upper
    groups = (rates, [eqs.mass[c] for c in upper], eqs.forcing, eqs.mass_times_unknowns)
    engine = [[to_engine(e) for e in group] for group in groups]
    # one search of the shared trees for a kinked function (abs() among them) serves every
    # partial of the plan; abs(g) becomes g sign(g), which stays kinked
    rough = kinked(e for group in engine for e in group)
    if rough:
        engine = [[smooth(e) for e in group] for group in engine]
    rates_e, mass_list, forcing_e, inertia_e = engine
    mass_e = dict(zip(upper, mass_list))
    rate_z = matrix(rates_e, unknowns, rough)
    # ∂F/∂z: only a two-stage form's second block has forcing that uses unknowns (those of the
    # first block)
    coupling = (
        {(r, m): d for (r, m), d in matrix(forcing_e, unknowns, rough).items() if m < first}
        if eqs.first_block
        else {}
    )
    components = _components(nz, eqs.mass)
    z_e = list(unknowns)  # in the order of z
    residual = _residual(forcing_e, mass_e, z_e, inertia_e)
    stages = (range(first), range(first, nz))
    sizes = term_sizes(residual)
    nodes: list[int] = []  # the residual's distinct nodes, counted when first needed
    jacobians = []
    for argument, wrt in zip(ARGUMENTS, (eqs.states, eqs.channels, eqs.parameters)):
        if argument not in arguments:
            continue
        position = positions(wrt)
        direct = matrix(rates_e, position, rough)
        if not position:  # no input channels, say: nothing to differentiate
            g = Chained((), {})
        elif _direct(direct_size(sizes, position), len(position), residual, nodes):
            inertia = bool(inertia_e)
            g = _direct_partials(forcing_e, mass_e, z_e, position, residual, inertia, rough)
        else:
            g = chained_matrix(residual, position, rough, sizes)
        jacobians.append(
            _jacobian(argument, len(wrt), direct, g, rate_z, coupling, components, stages)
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


def _direct(size: int, columns: int, residual: Sequence[EngineExpr], nodes: list[int]) -> bool:
    """Whether G is formed directly (DIRECT_FLOOR, DIRECT_LIMIT): its direct partials have an
    estimated `size` in operations and `columns` symbols to differentiate by; `nodes` holds
    the distinct nodes of the residual once counted."""
    if size > DIRECT_LIMIT:
        return False
    if size <= DIRECT_FLOOR:
        return True
    if not nodes:
        nodes.append(distinct_nodes(residual))
    return size <= SHARING_COST * nodes[0] * columns


def _jacobian(
    argument: str,
    columns: int,
    direct: Mapping[Cell, EngineExpr],
    forcing: Chained,
    rate_z: Mapping[Cell, EngineExpr],
    coupling: Mapping[Cell, EngineExpr],
    components: Sequence[tuple[int, ...]],
    stages: tuple[range, range],
) -> Jacobian:
    """The pattern of one Jacobian (module docstring) and the CSE of its parts, with G from
    `forcing` (its cells, with the temporaries they use)."""
    g_cols: dict[int, set[int]] = {}
    for k, j in forcing.cells:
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
    forcing_cells = tuple(sorted(forcing.cells, key=lambda c: (c[1], c[0])))
    slots: list[Slot] = []
    values: list[EngineExpr] = []
    for e, cell in enumerate(cells):
        if cell in direct:
            slots.append(("J", (e,)))
            values.append(direct[cell])
    for e, cell in enumerate(forcing_cells):
        slots.append(("G", (e,)))
        values.append(forcing.cells[cell])
    return Jacobian(
        argument,
        columns,
        cells,
        forcing_cells,
        frozenset((k, j) for k, cols in y_cols.items() for j in cols),
        tuple(sorted(coupled, key=lambda c: (c[1], c[0]))),
        reduce_function(slots, values, given=forcing.definitions),
    )


def _residual(
    forcing: Sequence[EngineExpr],
    mass: Mapping[Cell, EngineExpr],
    unknowns: Sequence[EngineExpr],
    inertia: Sequence[EngineExpr],
) -> list[EngineExpr]:
    """F − M z with z as symbols: with `inertia` (M z written out,
    Equations.mass_times_unknowns), or from the upper triangle `mass` of M."""
    if inertia:
        return [f - a for f, a in zip(forcing, inertia)]
    terms: list[list[EngineExpr]] = [[f] for f in forcing]
    for (i, k), entry in mass.items():
        terms[i].append(-entry * unknowns[k])
        if i != k:
            terms[k].append(-entry * unknowns[i])
    return [symengine.Add(*row) for row in terms]


def _direct_partials(
    forcing: Sequence[EngineExpr],
    mass: Mapping[Cell, EngineExpr],
    unknowns: Sequence[EngineExpr],
    wrt: Mapping[EngineExpr, int],
    residual: Sequence[EngineExpr],
    inertia: bool,
    rough: bool,
) -> Chained:
    """G = ∂F/∂w − Σ_k (∂M_{:,k}/∂w) z_k at fixed z, differentiated directly, by its non-zero
    cells (k, j); with M z written out (`inertia`) G = ∂(F − M z)/∂w of the `residual`.
    `rough`: whether F or M may have a kinked function (partials.kinked)."""
    if inertia:
        cells = matrix(residual, wrt, rough).items()
        return Chained((), {cell: v for cell, v in cells if v != 0})
    result = dict(matrix(forcing, wrt, rough))
    for (i, k), entry in mass.items():
        for j, d in partials(entry, wrt, rough).items():
            for row, col in {(i, k), (k, i)}:  # M is symmetric: one derivative, both cells
                result[row, j] = result.get((row, j), 0) - d * unknowns[col]
    return Chained((), {cell: value for cell, value in result.items() if value != 0})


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
