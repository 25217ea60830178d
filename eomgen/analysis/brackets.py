"""The Poisson bracket (2.137) on canonical (q, p), and H(q, p) for small systems.

`canonical` forms H = pᵀq̇ − L (2.128) with q̇ solved from p = ∂L/∂q̇ (2.127); it is the
analysis' own small Legendre transform, limited to MAX_COORDINATES coordinates because it
inverts the mass matrix symbolically.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import sympy

from eomgen.model import Model

MAX_COORDINATES = 3  # the symbolic inverse of M grows quickly beyond this
MAX_MASS_OPS = 40  # and so it does for a coupled M of trigonometric entries (3-link pendulum)


@dataclass(frozen=True)
class Canonical:
    """H(q, p, t) and the map from (q, q̇) expressions to (q, p) ones."""

    t: sympy.Symbol
    q: tuple[sympy.Symbol, ...]
    p: tuple[sympy.Symbol, ...]
    hamiltonian: sympy.Expr
    velocities: dict[sympy.Symbol, sympy.Expr]  # q̇_j as a function of (q, p, t)

    def bracket(self, f: sympy.Expr, g: sympy.Expr) -> sympy.Expr:
        """{f, g} of (2.137) in these canonical coordinates."""
        return poisson_bracket(f, g, self.q, self.p)

    def in_momenta(self, expr: sympy.Expr) -> sympy.Expr:
        """An expression of (q, q̇, t) rewritten in (q, p, t)."""
        return sympy.simplify(expr.xreplace(self.velocities))


def poisson_bracket(
    f: sympy.Expr, g: sympy.Expr, q: Sequence[sympy.Symbol], p: Sequence[sympy.Symbol]
) -> sympy.Expr:
    """{f, g} = Σ ∂f/∂q_i ∂g/∂p_i − ∂f/∂p_i ∂g/∂q_i (2.137)."""
    return sympy.Add(
        *(
            sympy.diff(f, qi) * sympy.diff(g, pi) - sympy.diff(f, pi) * sympy.diff(g, qi)
            for qi, pi in zip(q, p, strict=True)
        )
    )


def lagrangian_of_time(model: Model) -> sympy.Expr:
    """L with the explicit inputs u(t), u̇(t) written out as functions of t."""
    return model.lagrangian.xreplace(model.explicit_inputs)


def canonical(model: Model) -> Canonical | None:
    """H(q, p) = pᵀq̇ − L with q̇ = M⁻¹(p − b) from p = M q̇ + b (2.127)–(2.128); None when
    the system has more than MAX_COORDINATES coordinates, M has more than MAX_MASS_OPS
    operations or is singular."""
    if len(model.coordinates) > MAX_COORDINATES:
        return None
    lag = lagrangian_of_time(model)
    speeds = [c.speed for c in model.coordinates]
    momenta = [c.momentum for c in model.coordinates]
    mass = sympy.hessian(lag, speeds)
    if mass.free_symbols & set(speeds):
        return None  # L is not quadratic in the speeds
    zero = dict.fromkeys(speeds, sympy.Integer(0))
    offset = sympy.Matrix([sympy.diff(lag, s).xreplace(zero) for s in speeds])
    if sympy.count_ops(mass) > MAX_MASS_OPS or sympy.simplify(mass.det()) == 0:
        return None
    solved = (mass.inv() * (sympy.Matrix(momenta) - offset)).applyfunc(sympy.simplify)
    velocities = dict(zip(speeds, solved, strict=True))
    momentum_terms = sympy.Add(*(p * v for p, v in zip(momenta, solved, strict=True)))
    hamiltonian = sympy.simplify(momentum_terms - lag.xreplace(velocities))
    return Canonical(
        model.t,
        tuple(c.q for c in model.coordinates),
        tuple(momenta),
        hamiltonian,
        velocities,
    )
