"""The Poisson bracket (2.137) on canonical (q, p), and H(q, p) for small systems.

`canonical` takes H = pᵀq̇ − L (2.128) and q̇(q, p) from the Hamiltonian form's Legendre
transform, which solves M symbolically and so is limited to small systems.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import sympy

from eomgen.derive.hamilton import SYMBOLIC_LIMIT, legendre
from eomgen.derive.lagrange import lagrange_terms
from eomgen.errors import ModelError
from eomgen.model import Model

MAX_MASS_OPS = 40  # the symbolic inverse of a coupled trigonometric M grows quickly (3-link)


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


def canonical(model: Model) -> Canonical | None:
    """H(q, p) and q̇(q, p) from eomgen.derive.hamilton.legendre (2.127)–(2.128); None when
    the system has more than SYMBOLIC_LIMIT coordinates, M has more than MAX_MASS_OPS
    operations, or L is not regular and quadratic in the speeds."""
    if len(model.coordinates) > SYMBOLIC_LIMIT:
        return None
    try:
        terms = lagrange_terms(model)
    except ModelError:
        return None
    if sum(sympy.count_ops(e) for e in terms.mass.values()) > MAX_MASS_OPS:
        return None
    hamiltonian, velocities = legendre(model, terms)
    return Canonical(
        model.t,
        tuple(c.q for c in model.coordinates),
        tuple(c.momentum for c in model.coordinates),
        hamiltonian,
        velocities,
    )
