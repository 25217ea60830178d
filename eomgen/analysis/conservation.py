"""Conserved quantities: the energy function (2.87), cyclic coordinates (2.90)–(2.92) and
proposed integrals of the motion tested by the Poisson bracket, (2.139).

Along the motion d/dt(∂L/∂q̇) − ∂L/∂q = Q − Aᵀλ with A q̇ + b = 0, so

    dE/dt = −∂L/∂t + Q·q̇ + λᵀb             (power balance behind (2.87))
    ṗ_j  = Q_j − Σ_k A_kj λ_k               for a cyclic q_j (2.90), (2.92)
    dF/dt = {F, H} + ∂F/∂t + ∂F/∂p·(Q − Aᵀλ) in canonical (q, p)   (2.139)

A non-zero dE/dt is for general parameter values: its common factors of the parameters
alone (c in the damped pendulum's −c θ̇²) are reported, E being conserved where one vanishes,
except the factors of E itself (an overall scale m), with which E vanishes identically.
"""

from __future__ import annotations

from dataclasses import dataclass

import symengine
import sympy

from eomgen.analysis.brackets import Canonical, canonical
from eomgen.derive.engine import to_engine, to_sympy
from eomgen.derive.hamilton import lagrangian_of_time
from eomgen.errors import SpecError
from eomgen.model import Model
from eomgen.spec.expressions import parse_expression


@dataclass(frozen=True)
class Energy:
    function: sympy.Expr  # E = ∂L/∂q̇·q̇ − L (2.87)
    rate: sympy.Expr  # dE/dt along the motion, with λ and input rates as symbols
    conserved: bool  # for general parameter values
    reasons: tuple[str, ...]  # why not, when it is not
    # the common factors g of the rate in the parameters alone: conserved where any g = 0
    conserved_when: tuple[sympy.Expr, ...]


@dataclass(frozen=True)
class Cyclic:
    coordinate: str
    momentum: sympy.Expr  # p_j = ∂L/∂q̇_j (2.91)
    rate: sympy.Expr  # ṗ_j = Q_j − Σ A_kj λ_k
    verdict: str  # "conserved", "not conserved" or "not necessarily conserved"
    reason: str


@dataclass(frozen=True)
class Integral:
    name: str
    expression: sympy.Expr  # F(q, p, t)
    rate: sympy.Expr | None  # {F, H} + ∂F/∂t + ∂F/∂p·Q; None without H(q, p)
    verdict: str  # "conserved", "not conserved" or "undetermined"
    reason: str


@dataclass(frozen=True)
class Conservation:
    energy: Energy
    cyclic: tuple[Cyclic, ...]
    integrals: tuple[Integral, ...]
    canonical: Canonical | None


SIMPLIFY_OPS = 300  # larger expressions (chains of hundreds of masses) are only expanded


def _reduce(expr: sympy.Expr) -> sympy.Expr:
    """Expanded, and simplified when small: zero results are exact either way. A large one
    (a bicycle's energy function) is expanded by SymEngine, which gives the same sum of
    monomials in its symbols and functions about a hundred times faster."""
    engine = to_engine(expr)
    if int(symengine.count_ops(engine)) > SIMPLIFY_OPS:
        return to_sympy(symengine.expand(engine))
    expanded = sympy.expand(expr)
    if expanded == 0 or sympy.count_ops(expanded) > SIMPLIFY_OPS:
        return expanded
    return sympy.simplify(expanded)


def parameter_factors(expr: sympy.Expr, parameters: set[sympy.Symbol]) -> tuple[sympy.Expr, ...]:
    """The common factors of the terms of `expr` that are functions of `parameters` alone
    (sympy.factor_terms, so cheap on long sums); zero where any of them vanishes."""
    found = []
    for factor in sympy.Mul.make_args(sympy.factor_terms(expr)):
        base, exponent = factor.as_base_exp()
        if exponent.is_positive and not base.is_number and base.free_symbols <= parameters:
            found.append(base)
    return tuple(sorted(found, key=sympy.default_sort_key))


def _input_rates(model: Model, lag: sympy.Expr) -> sympy.Expr:
    """dL/dt through free input channels u(t): Σ ∂L/∂u u̇, with u̇ a symbol u_dot."""
    return sympy.Add(*(sympy.diff(lag, u) * sympy.Symbol(u.name + "_dot") for u in model.channels))


def energy(model: Model) -> Energy:
    """The energy function (2.87) and its rate; conserved when L and the constraints are
    scleronomic and the forces do no work (2.86)–(2.88)."""
    lag = lagrangian_of_time(model)
    speeds = [c.speed for c in model.coordinates]
    engine = to_engine(lag)  # SymEngine differentiates chains of hundreds of masses quickly
    function = to_sympy(sum((to_engine(s) * engine.diff(to_engine(s)) for s in speeds), -engine))
    explicit = sympy.diff(lag, model.t) + _input_rates(model, lag)
    forces = [f.xreplace(model.explicit_inputs) for f in model.forces]
    power = sympy.Add(*(f * s for f, s in zip(forces, speeds, strict=True)))
    constraint_power = sympy.Add(
        *(
            c.multiplier * c.offset.xreplace(model.explicit_inputs)
            for c in model.constraints.constraints
        )
    )
    rate = _reduce(-explicit + power + constraint_power)
    reasons = []
    if _reduce(explicit) != 0:
        reasons.append("L depends explicitly on time (rheonomic)")
    if _reduce(power) != 0:
        reasons.append("the polygenic forces do work")
    rheonomic = [c.name for c in model.constraints.constraints if _reduce(c.offset) != 0]
    if rheonomic:
        reasons.append(f"constraints with b ≠ 0 do work: {', '.join(rheonomic)}")
    function = _reduce(function)
    when: tuple[sympy.Expr, ...] = ()
    if rate != 0:  # a factor of E too (an overall scale m) makes E ≡ 0: no condition
        parameters = {p.symbol for p in model.parameters}
        factors = parameter_factors(rate, parameters)
        scale = set(parameter_factors(function, parameters)) if factors else set()
        when = tuple(g for g in factors if g not in scale)
    return Energy(function, rate, rate == 0, tuple(reasons), when)


def cyclic_coordinates(model: Model) -> tuple[Cyclic, ...]:
    """Coordinates absent from L whose speeds appear in it, and the rate of their momenta."""
    lag = lagrangian_of_time(model)
    present = lag.free_symbols
    found = []
    for j, c in enumerate(model.coordinates):
        if c.q in present or c.speed not in present:
            continue
        momentum = sympy.diff(lag, c.speed)
        acting = [k for k in model.constraints.constraints if k.row[j] != 0]
        force = model.forces[j].xreplace(model.explicit_inputs)
        rate = force - sympy.Add(*(k.row[j] * k.multiplier for k in acting))
        if rate == 0:
            verdict, reason = "conserved", "no force or constraint reaction acts on it (2.90)"
        elif force != 0:
            verdict, reason = "not conserved", "a polygenic force acts on it"
        elif any(k.kind == "holonomic" for k in acting):
            names = ", ".join(k.name for k in acting)
            verdict = "not necessarily conserved"
            reason = f"the reaction of {names} acts on it: test it on L̂ in minimal coordinates"
        else:
            names = ", ".join(k.name for k in acting)
            verdict = "not necessarily conserved"
            reason = f"the nonholonomic reaction of {names} acts on it (2.92)"
        found.append(Cyclic(c.name, _reduce(momentum), rate, verdict, reason))
    return tuple(found)


def parse_integrals(model: Model, can: Canonical | None) -> list[tuple[str, sympy.Expr]]:
    """The file's `analysis.integrals`, over q, q̇, p, t, parameters and quasi-velocities."""
    scope = model.output_scope()
    refused = {c.accel: "accelerations" for c in model.coordinates}
    refused.update({k.multiplier: "multipliers" for k in model.constraints.constraints})
    refused[model.energy] = "'energy' (the analysis reports it)"
    speeds = [c.speed for c in model.coordinates]
    quasi = {
        v.symbol: sympy.Add(*(a * s for a, s in zip(v.row, speeds, strict=True)))
        for v in model.constraints.quasi
    }
    parsed = []
    for name, src in model.spec.analysis.integrals.items():
        expr = parse_expression(src.text, src.location, scope).xreplace(quasi)
        for symbol, what in refused.items():
            if expr.has(symbol):
                raise SpecError(
                    src.location,
                    f"integral '{name}' uses {what}",
                    "an integral of the motion is a function of q, q_dot or p_q, and t",
                )
        expr = expr.xreplace(model.explicit_inputs)
        parsed.append((name, can.in_momenta(expr) if can is not None else expr))
    return parsed


def integral(model: Model, can: Canonical, name: str, expr: sympy.Expr) -> Integral:
    """Test F by dF/dt = {F, H} + ∂F/∂t + ∂F/∂p·Q (2.139); constraint reactions, if they
    reach F through ∂F/∂p·Aᵀλ, leave the test undetermined."""
    forces = [can.in_momenta(f.xreplace(model.explicit_inputs)) for f in model.forces]
    grad = [sympy.diff(expr, p) for p in can.p]
    rate = sympy.simplify(
        can.bracket(expr, can.hamiltonian)
        + sympy.diff(expr, can.t)
        + sympy.Add(*(g * f for g, f in zip(grad, forces, strict=True)))
    )
    reached = [
        k.name
        for k in model.constraints.constraints
        if sympy.simplify(
            sympy.Add(*(g * can.in_momenta(a) for g, a in zip(grad, k.row, strict=True)))
        )
        != 0
    ]
    if reached:
        return Integral(
            name, expr, rate, "undetermined", f"the reactions of {', '.join(reached)} enter dF/dt"
        )
    if rate == 0:
        return Integral(name, expr, rate, "conserved", "{F, H} + ∂F/∂t = 0 (2.139)")
    return Integral(name, expr, rate, "not conserved", "{F, H} + ∂F/∂t ≠ 0 (2.139)")


def conservation(model: Model) -> Conservation:
    """Energy, cyclic coordinates and the file's proposed integrals of `model`."""
    can = canonical(model)
    integrals = []
    for name, expr in parse_integrals(model, can):
        if can is None:
            integrals.append(
                Integral(name, expr, None, "undetermined", "no H(q, p): see canonical()")
            )
        else:
            integrals.append(integral(model, can, name, expr))
    return Conservation(energy(model), cyclic_coordinates(model), tuple(integrals), can)
