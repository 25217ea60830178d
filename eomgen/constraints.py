"""Constraints and quasi-velocities of a model, checked and put in the form A(q) q̇ + b(q, t) = 0.

Holonomic f(q, t) = 0 enters as its derivative, A = ∂f/∂q and b = ∂f/∂t (2.17);
a nonholonomic constraint is any expression linear in the speeds (2.47); a
quasi-velocity constraint v_k = 0 is row k of the map v = αᵀ(q) q̇ (2.67).
Each constraint owns a multiplier λ with generalized reaction k = −Aᵀλ (2.46), (2.48).
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np
import sympy

from eomgen.errors import Location, SpecError
from eomgen.spec.expressions import Scope, parse_smooth
from eomgen.spec.schema import Spec

SAMPLES = 3  # generic states at which rank conditions are tested
SMOOTH = (  # constraints and quasi-velocities are differentiated in time
    "constraints are differentiated: write them smooth, e.g. x**2 instead of abs(x)**2"
)


@dataclass(frozen=True)
class QuasiVelocity:
    name: str
    symbol: sympy.Symbol
    row: tuple[sympy.Expr, ...]  # row of αᵀ: v = Σ row_j q̇_j
    location: Location


@dataclass(frozen=True)
class Constraint:
    name: str
    kind: str  # "holonomic", "nonholonomic" or "quasi"
    row: tuple[sympy.Expr, ...]  # A_j
    offset: sympy.Expr  # b
    position: sympy.Expr | None  # f, for holonomic constraints
    quasi: str | None
    multiplier: sympy.Symbol
    location: Location

    def velocity_residual(self, speeds: list[sympy.Symbol]) -> sympy.Expr:
        """A q̇ + b."""
        return sympy.Add(*(a * s for a, s in zip(self.row, speeds))) + self.offset


@dataclass(frozen=True)
class DerivedConstraint:
    """A constraint formed by eomgen rather than written in the file (a wheel's contact):
    f(q, t) = 0 if holonomic, else an expression linear in the speeds."""

    name: str
    kind: str  # "holonomic" or "nonholonomic"
    expression: sympy.Expr
    location: Location


@dataclass(frozen=True)
class ConstraintSet:
    quasi: tuple[QuasiVelocity, ...]
    constraints: tuple[Constraint, ...]


def _linear_row(
    expr: sympy.Expr, speeds: list[sympy.Symbol], where: Location, what: str
) -> tuple[tuple[sympy.Expr, ...], sympy.Expr]:
    """Split expr = Σ A_j q̇_j + b, refusing anything not linear in the speeds."""
    row = _gradient(expr, speeds)
    speed_set = set(speeds)
    for a, s in zip(row, speeds):
        if a.free_symbols & speed_set:
            raise SpecError(
                where,
                f"{what} is not linear in the speeds (its {s.name} term is not)",
                "write it as a sum of speeds times functions of the coordinates and time",
            )
    offset = sympy.expand(expr - sum((a * s for a, s in zip(row, speeds)), sympy.Integer(0)))
    return row, offset


def _constraint(
    name: str,
    kind: str,
    expr: sympy.Expr,
    where: Location,
    owner: Location,
    speeds: list[sympy.Symbol],
    coordinates: list[sympy.Symbol],
    t: sympy.Symbol,
) -> Constraint:
    """A holonomic f(q, t) = 0 as A = ∂f/∂q, b = ∂f/∂t (2.17), or a nonholonomic row (2.47);
    a mistake is reported at `where` (the expression), the constraint is located at `owner`."""
    multiplier = sympy.Symbol(f"lambda_{name}")
    if kind == "holonomic":
        if expr.free_symbols & set(speeds):
            raise SpecError(
                where,
                f"holonomic constraint '{name}' contains speeds",
                "a holonomic constraint is f(q, t) = 0; declare it nonholonomic instead",
            )
        row = _gradient(expr, coordinates)
        return Constraint(
            name, "holonomic", row, sympy.diff(expr, t), expr, None, multiplier, owner
        )
    row, offset = _linear_row(expr, speeds, where, f"nonholonomic constraint '{name}'")
    if all(a == 0 for a in row):
        raise SpecError(
            where,
            f"constraint '{name}' contains no speed",
            "a position-level constraint f(q, t) = 0 is declared as holonomic",
        )
    return Constraint(name, "nonholonomic", row, offset, None, None, multiplier, owner)


def _gradient(expr: sympy.Expr, symbols: list[sympy.Symbol]) -> tuple[sympy.Expr, ...]:
    """∂expr/∂s for each s, differentiating only by the symbols expr has (a constraint of a
    1000-coordinate system names a few of them)."""
    free = expr.free_symbols
    return tuple(sympy.diff(expr, s) if s in free else sympy.S.Zero for s in symbols)


def _numeric(
    rows: list[tuple[sympy.Expr, ...]],
    symbols: list[sympy.Symbol],
    values: dict[sympy.Symbol, float],
    seed: int,
) -> np.ndarray | None:
    """The rows at one generic state (seeded random coordinates and t in [0.2, 0.9], the
    default parameters); None if an entry is not a real finite number there."""
    rng = np.random.default_rng(seed)
    subs = {s: rng.uniform(0.2, 0.9) for s in symbols}
    subs.update(values)
    result = np.zeros((len(rows), len(rows[0]) if rows else 0))
    for i, row in enumerate(rows):
        for j, entry in enumerate(row):
            if entry is sympy.S.Zero:
                continue
            try:
                value = complex(sympy.sympify(entry.xreplace(subs)).evalf())
            except (TypeError, ValueError):
                return None
            if value.imag != 0 or not np.isfinite(value.real):
                return None
            result[i, j] = value.real
    return result


def _first_dependent(rows: np.ndarray) -> int | None:
    """The smallest k such that the first k rows are linearly dependent, or None. Once some
    rows are dependent, so are they with more, so k is found by bisection: a few ranks
    rather than one per constraint."""
    if np.linalg.matrix_rank(rows) == len(rows):
        return None
    low, high = 0, len(rows)  # the first `low` rows are independent, the first `high` not
    while high - low > 1:
        middle = (low + high) // 2
        if np.linalg.matrix_rank(rows[:middle]) < middle:
            high = middle
        else:
            low = middle
    return high


def build_constraints(
    spec: Spec,
    scope: Scope,
    coordinates: list[sympy.Symbol],
    speeds: list[sympy.Symbol],
    defaults: dict[sympy.Symbol, float],
    t: sympy.Symbol,
    derived: Sequence[DerivedConstraint] = (),
) -> ConstraintSet:
    """Parse quasi-velocities and constraints, and add the `derived` ones (a wheel's rolling
    contact) after them; check linearity, α regularity and independence."""
    quasi = []
    for name, src in spec.quasi_velocities.items():
        expr = parse_smooth(src.text, src.location, scope, SMOOTH)
        row, offset = _linear_row(expr, speeds, src.location, f"quasi-velocity '{name}'")
        if offset != 0:
            raise SpecError(
                src.location,
                f"quasi-velocity '{name}' has a term without speeds: {offset}",
                "a quasi-velocity map v = αᵀ(q) q̇ is homogeneous in the speeds (2.67)",
            )
        quasi.append(QuasiVelocity(name, sympy.Symbol(name), row, src.location))
    sample_symbols = [*coordinates, t]
    if quasi:
        where = spec.quasi_location or spec.location
        if len(quasi) != len(coordinates):
            raise SpecError(
                where,
                f"{len(quasi)} quasi-velocities for {len(coordinates)} coordinates",
                "the map v = αᵀ(q) q̇ must be square: one quasi-velocity per coordinate",
            )
        rows = [v.row for v in quasi]
        states = [_numeric(rows, sample_symbols, defaults, k) for k in range(SAMPLES)]
        usable = [m for m in states if m is not None]  # where α is real (sqrt(x) at x < 0)
        if usable and all(np.linalg.matrix_rank(m) < len(quasi) for m in usable):
            raise SpecError(
                where,
                "the quasi-velocity map αᵀ is singular at generic states",
                "the quasi-velocities must be independent combinations of the speeds",
            )
    by_name = {v.name: v for v in quasi}
    constraints = []
    for decl in spec.constraints:
        multiplier = sympy.Symbol(f"lambda_{decl.name}")
        if decl.kind == "quasi":
            if decl.quasi not in by_name:
                raise SpecError(
                    decl.location,
                    f"constraint '{decl.name}': '{decl.quasi}' is not a quasi-velocity",
                    f"declared: {', '.join(by_name) or 'none (add quasi_velocities)'}",
                )
            v = by_name[decl.quasi]
            constraints.append(
                Constraint(
                    decl.name,
                    "quasi",
                    v.row,
                    sympy.Integer(0),
                    None,
                    decl.quasi,
                    multiplier,
                    decl.location,
                )
            )
            continue
        assert decl.expression is not None
        expr = parse_smooth(decl.expression.text, decl.expression.location, scope, SMOOTH)
        constraints.append(
            _constraint(
                decl.name,
                decl.kind,
                expr,
                decl.expression.location,
                decl.location,
                speeds,
                coordinates,
                t,
            )
        )
        if any(c.name != decl.name and c.multiplier == multiplier for c in constraints):
            raise SpecError(
                decl.location,
                f"constraint '{decl.name}' is declared twice",
                "every constraint needs a name of its own",
            )
    for extra in derived:
        if any(c.name == extra.name for c in constraints):
            raise SpecError(
                extra.location,
                f"constraint '{extra.name}' of this wheel is also declared in 'constraints'",
                "rename the constraint in 'constraints', or rename the wheel",
            )
        constraints.append(
            _constraint(
                extra.name,
                extra.kind,
                extra.expression,
                extra.location,
                extra.location,
                speeds,
                coordinates,
                t,
            )
        )
    rows = [c.row for c in constraints]
    states = [_numeric(rows, sample_symbols, defaults, s) for s in range(SAMPLES)]
    dependent = [_first_dependent(m) for m in states if m is not None]
    if dependent and None not in dependent:  # dependent at every generic state
        k = max(d for d in dependent if d is not None)
        raise SpecError(
            constraints[k - 1].location,
            f"constraint '{constraints[k - 1].name}' depends on the constraints before it",
            "remove it: dependent constraints make the multipliers undetermined",
        )
    if len(constraints) >= len(coordinates):
        raise SpecError(
            spec.constraints[-1].location,
            "as many constraints as coordinates leave no motion",
            "each constraint removes one speed",
        )
    return ConstraintSet(tuple(quasi), tuple(constraints))
