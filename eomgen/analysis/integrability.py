"""Integrability of Pfaffian constraints Σ_j A_j dq_j (+ b dt) = 0, (2.16)–(2.19).

Frobenius: one form ω is integrable (has an integrating factor β with βω = dh, (2.18)) iff
ω ∧ dω = 0; m forms are integrable together iff dω_k ∧ ω_1 ∧ … ∧ ω_m = 0 for every k.
Where the condition is a non-zero function, its coordinate-dependent common factors are
the surfaces on which it vanishes (Example 2.2's (2.21), Example 2.3's ψ = kπ); on such a
surface the restricted form is integrated when SymPy can. Its common factors of the
parameters alone are not assumed non-zero: where one vanishes the constraint is integrable
everywhere (dq3 − c q1 dq2 has ω ∧ dω = −c dq1 ∧ dq2 ∧ dq3: integrable when c = 0).
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass
from functools import reduce

import numpy as np
import symengine
import sympy

from eomgen.derive.engine import to_engine
from eomgen.model import Model

Form = dict[tuple[int, ...], sympy.Expr]  # sorted index tuple -> coefficient


@dataclass(frozen=True)
class Surface:
    """A factor g of the Frobenius condition, the solutions of g = 0 for one coordinate,
    and on each solution the restricted constraint's holonomic equivalent h = const (None
    when SymPy finds none; 0 when the surface itself satisfies the constraint)."""

    factor: sympy.Expr
    variable: sympy.Symbol | None
    solutions: tuple[sympy.Expr, ...]
    holonomic: tuple[sympy.Expr | None, ...]  # one per solution
    satisfies_constraint: bool


@dataclass(frozen=True)
class Integrability:
    names: tuple[str, ...]  # the constraint(s) tested together
    # for general parameter values: "integrable", "not integrable" or "integrable only on a
    # surface"
    verdict: str
    condition: tuple[sympy.Expr, ...]  # the non-zero components of the Frobenius condition
    surfaces: tuple[Surface, ...]
    # the condition's common factors g of the parameters alone: integrable where any g = 0
    integrable_when: tuple[sympy.Expr, ...]
    holonomic: sympy.Expr | None  # h with βω = dh, when integrable and SymPy finds it
    declared_holonomic: bool = False
    # False when the condition was too large to factor: surfaces where it vanishes not sought
    factored: bool = True


def wedge(a: Form, b: Form) -> Form:
    """The exterior product of two forms in components."""
    out: Form = {}
    for ia, ca in a.items():
        for ib, cb in b.items():
            if set(ia) & set(ib):
                continue
            merged = ia + ib
            order = sorted(range(len(merged)), key=merged.__getitem__)
            sign = _permutation_sign(order)
            key = tuple(merged[k] for k in order)
            out[key] = out.get(key, sympy.Integer(0)) + sign * ca * cb
    return {k: v for k, v in out.items() if v != 0}


def _permutation_sign(order: list[int]) -> int:
    sign = 1
    seen = [False] * len(order)
    for start in range(len(order)):
        length = 0
        k = start
        while not seen[k]:
            seen[k] = True
            k = order[k]
            length += 1
        if length and length % 2 == 0:
            sign = -sign
    return sign


def one_form(row: Sequence[sympy.Expr]) -> Form:
    return {(j,): a for j, a in enumerate(row) if a != 0}


def exterior_derivative(form: Form, variables: Sequence[sympy.Symbol]) -> Form:
    """d of a form: Σ ∂c/∂x_i dx_i ∧ (the basis of c)."""
    out: Form = {}
    for i, x in enumerate(variables):
        for key, c in form.items():
            dc = sympy.diff(c, x)
            if dc != 0:
                for k, v in wedge({(i,): dc}, {key: sympy.Integer(1)}).items():
                    out[k] = out.get(k, sympy.Integer(0)) + v
    return {k: v for k, v in out.items() if v != 0}


def frobenius(
    rows: Sequence[Sequence[sympy.Expr]], variables: Sequence[sympy.Symbol]
) -> tuple[tuple[sympy.Expr, ...], bool]:
    """The non-zero components of dω_k ∧ ω_1 ∧ … ∧ ω_m over all k (ω ∧ dω for one form), and
    whether they are simplified and factored. A component is first evaluated at SAMPLES
    random points (random parameters too): one that is non-zero there is non-zero, one that
    vanishes at all of them is taken as zero without SymPy's simplify; a non-zero one above
    FACTOR_LIMIT operations (a bicycle's five constraints together) is kept as formed."""
    forms = [one_form(r) for r in rows]
    top = reduce(wedge, forms)
    components = []
    factored = True
    for form in forms:
        for value in wedge(exterior_derivative(form, variables), top).values():
            if _vanishes(value, variables):
                continue
            if int(symengine.count_ops(to_engine(value))) > FACTOR_LIMIT:  # fast in C++
                components.append(value)
                factored = False
                continue
            simplified = sympy.factor(sympy.simplify(value))
            if simplified != 0:
                components.append(simplified)
    return tuple(components), factored


SAMPLES = 3
FACTOR_LIMIT = 200  # operations of a component above which it is not simplified or factored


def _vanishes(value: sympy.Expr, variables: Sequence[sympy.Symbol]) -> bool:
    """Whether `value` is zero at SAMPLES random points, to 1e-9 of its largest term there
    (the rounding of a sum that cancels exactly is far below that)."""
    symbols = sorted(value.free_symbols, key=lambda s: s.name)
    terms = list(sympy.Add.make_args(value))
    function = symengine.Lambdify([to_engine(s) for s in symbols], [to_engine(t) for t in terms])
    rng = np.random.default_rng(29)
    moving = set(variables)
    for _ in range(SAMPLES):
        point = [rng.uniform(0.3, 1.2) if s in moving else rng.uniform(0.5, 1.5) for s in symbols]
        parts = np.asarray(function(point) if symbols else [complex(t) for t in terms], complex)
        if abs(parts.sum()) > 1e-9 * max(1.0, float(np.max(np.abs(parts)))):
            return False
    return True


def potential(row: Sequence[sympy.Expr], variables: Sequence[sympy.Symbol]) -> sympy.Expr | None:
    """h with βω = dh for β = 1 or 1/A_j (2.18), integrated variable by variable; None if no
    such β makes ω closed (2.19) or SymPy cannot integrate it."""
    nonzero = [a for a in row if a != 0]
    candidates = [sympy.Integer(1), 1 / reduce(sympy.gcd, nonzero), *(1 / a for a in nonzero)]
    for beta in candidates:
        scaled = [sympy.simplify(beta * a) for a in row]
        closed = all(
            sympy.simplify(
                sympy.diff(scaled[i], variables[j]) - sympy.diff(scaled[j], variables[i])
            )
            == 0
            for i in range(len(row))
            for j in range(i)
        )
        if not closed:
            continue
        h = sympy.Integer(0)
        for a, x in zip(scaled, variables, strict=True):
            remainder = sympy.simplify(a - sympy.diff(h, x))
            if remainder != 0:
                term = sympy.integrate(remainder, x)
                if term.has(sympy.Integral):
                    break
                h += term
        else:
            if all(sympy.simplify(sympy.diff(h, x) - a) == 0 for a, x in zip(scaled, variables)):
                return sympy.simplify(h)
    return None


def common_factors(condition: tuple[sympy.Expr, ...]) -> list[sympy.Expr]:
    """The irreducible non-numeric factors of the components' common numerator; none when
    SymPy cannot take it apart."""
    try:  # the zero set is that of the numerator
        common = sympy.numer(sympy.together(reduce(sympy.gcd, condition)))
        return [f for f, _ in sympy.factor_list(common)[1]]
    except sympy.PolynomialError:
        return []


def _surfaces(
    factors: Sequence[sympy.Expr],
    row: Sequence[sympy.Expr] | None,
    variables: Sequence[sympy.Symbol],
) -> list[Surface]:
    """The surfaces where coordinate-dependent common factors of the condition vanish and,
    for one constraint, the restriction of ω to each surface."""
    moving = set(variables)
    surfaces = []
    for factor in factors:
        variable: sympy.Symbol | None = None
        solutions: tuple[sympy.Expr, ...] = ()
        for x in sorted(
            factor.free_symbols & moving, key=lambda s: (-_degree_rank(factor, s), s.name)
        ):
            try:
                found = sympy.solve(factor, x)
            except NotImplementedError:  # a transcendental factor SymPy cannot solve
                continue
            if found:
                variable, solutions = x, tuple(found)
                break
        holonomic: list[sympy.Expr | None] = []
        satisfies = False
        if row is not None and variable is not None:
            j = list(variables).index(variable)
            rest = [x for x in variables if x != variable]
            for solution in solutions:
                restricted = [
                    sympy.simplify(
                        (row[i] + row[j] * sympy.diff(solution, x)).xreplace({variable: solution})
                    )
                    for i, x in enumerate(variables)
                    if x != variable
                ]
                satisfies = all(r == 0 for r in restricted)
                holonomic.append(sympy.Integer(0) if satisfies else potential(restricted, rest))
        surfaces.append(Surface(factor, variable, solutions, tuple(holonomic), satisfies))
    return surfaces


def _degree_rank(expr: sympy.Expr, x: sympy.Symbol) -> int:
    """Prefer solving for a variable that enters linearly (q3 in Example 2.2)."""
    try:
        return 1 if sympy.degree(expr, x) == 1 else 0
    except sympy.PolynomialError:
        return 0


def classify(
    names: Sequence[str],
    rows: Sequence[Sequence[sympy.Expr]],
    variables: Sequence[sympy.Symbol],
) -> Integrability:
    """Frobenius test of the Pfaffian forms `rows` over `variables`; every other symbol is a
    parameter."""
    condition, factored = frobenius(rows, variables)
    if not condition:
        holonomic = potential(rows[0], variables) if len(rows) == 1 else None
        return Integrability(tuple(names), "integrable", (), (), (), holonomic)
    factors = common_factors(condition) if factored else []
    moving = [f for f in factors if f.free_symbols & set(variables)]
    fixed = tuple(f for f in factors if not f.free_symbols & set(variables))
    surfaces = _surfaces(moving, rows[0] if len(rows) == 1 else None, variables)
    verdict = "integrable only on a surface" if surfaces else "not integrable"
    return Integrability(
        tuple(names), verdict, condition, tuple(surfaces), fixed, None, factored=factored
    )


def integrability(model: Model) -> tuple[Integrability, ...]:
    """Each constraint alone, then all of them together when there are several; a
    rheonomic constraint's b dt term makes t one more variable."""
    constraints = model.constraints.constraints
    if not constraints:
        return ()
    variables = [c.q for c in model.coordinates]
    timed = any(c.offset.has(model.t) or any(a.has(model.t) for a in c.row) for c in constraints)
    offsets = any(c.offset != 0 for c in constraints)
    if timed or offsets:
        variables.append(model.t)
    rows = [list(c.row) + ([c.offset] if len(variables) > len(c.row) else []) for c in constraints]
    results = []
    for c, row in zip(constraints, rows, strict=True):
        if c.kind == "holonomic":
            results.append(
                Integrability(
                    (c.name,), "integrable", (), (), (), c.position, declared_holonomic=True
                )
            )
        else:
            results.append(classify([c.name], [row], variables))
    if len(constraints) > 1:
        results.append(classify([c.name for c in constraints], rows, variables))
    return tuple(results)
