"""Equilibria of Section 2.6 (Theorems 2.1 and 2.2) and trim states of ẋ = f(x).

- Theorem 2.1: for L = ½ q̇ᵀM(q)q̇ − V(q) with no forces at rest, the equilibria are q₀ with
  ∂V/∂q = 0 (2.176) and p = 0; solved symbolically for small systems, linearly when V is
  quadratic. Theorem 2.2: a strict minimum of V is Lyapunov stable.
- A first-order system ẋ = f(x): trim states f(x₀) = 0, symbolically where SymPy can, else
  numerically from a start point.
"""

from __future__ import annotations

from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass

import numpy as np
import symengine
import sympy

from eomgen.derive.engine import free_symbols, gradient, to_engine, to_sympy
from eomgen.linear.linearize import FirstOrder
from eomgen.system import System

SYMBOLIC_LIMIT = 3  # Theorem 2.1 is solved with sympy.solve for at most this many coordinates


@dataclass(frozen=True)
class Equilibrium:
    """q₀ of Theorem 2.1 with the eigenvalues of the Hessian of V there and the verdict."""

    coordinates: tuple[float, ...]
    hessian_eigenvalues: tuple[float, ...]
    kind: str  # "minimum", "not a minimum" or "degenerate"
    stable: bool | None  # Theorem 2.2 (True), unstable (False) or undecided (None)


def potential(system: System) -> sympy.Expr | None:
    """V(q) = −L(q, 0) when Theorem 2.1 applies: no constraints, inputs, explicit time or forces,
    and L − L(q, 0) quadratic in the speeds (no gyroscopic T₁ terms); else None."""
    model = system.model
    if (
        model.constrained
        or model.channels
        or model.explicit_inputs
        or any(f != 0 for f in model.forces)
    ):
        return None
    speeds = [c.speed for c in model.coordinates]
    rest = {s: sympy.Integer(0) for s in speeds}
    lagrangian = model.lagrangian
    if model.t in lagrangian.free_symbols:
        return None
    kinetic = sympy.expand(lagrangian - lagrangian.xreplace(rest))
    scale = sympy.Symbol("_scale")
    scaled = kinetic.xreplace({s: scale * s for s in speeds})
    if sympy.expand(scaled - scale**2 * kinetic) != 0:
        return None
    return -lagrangian.xreplace(rest)


def potential_equilibria(system: System, values: Mapping[sympy.Symbol, float]) -> list[Equilibrium]:
    """Theorem 2.1 and 2.2 (module docstring); [] when the theorem does not apply or when no
    stationary point is found."""
    v = potential(system)
    if v is None:
        return []
    qs = [c.q for c in system.model.coordinates]
    numbers = {s: sympy.nsimplify(val, rational=True) for s, val in values.items()}
    v = v.xreplace(numbers)
    engine_qs = [to_engine(q) for q in qs]
    engine_gradient = gradient(to_engine(v), engine_qs)
    hessian = sympy.zeros(len(qs), len(qs))
    position = {q: j for j, q in enumerate(engine_qs)}
    for i, g in enumerate(engine_gradient):  # sparse: only the coordinates each one contains
        for q in free_symbols(g) & set(engine_qs):
            hessian[i, position[q]] = to_sympy(g.diff(q))
    gradient_v = [to_sympy(g) for g in engine_gradient]
    points: list[tuple[float, ...]] = []
    if not any(
        e.free_symbols & set(qs) for e in hessian.values()
    ):  # V quadratic: solve K q = −∇V(0)
        k = np.array(hessian, dtype=float)
        rhs = -np.array([float(g.xreplace(dict.fromkeys(qs, 0))) for g in gradient_v])
        if np.linalg.matrix_rank(k) == len(qs):
            points.append(tuple(float(c) for c in np.linalg.solve(k, rhs) + 0.0))
    elif len(qs) <= SYMBOLIC_LIMIT:
        for sol in sympy.solve(gradient_v, qs, dict=True):
            if len(sol) == len(qs) and all(sympy.im(sympy.N(sol[q])) == 0 for q in qs):
                points.append(tuple(float(sympy.N(sol[q])) + 0.0 for q in qs))
    return [_classify(v, hessian, qs, q0) for q0 in sorted(set(points))]


def _classify(
    v: sympy.Expr, hessian: sympy.Matrix, qs: Sequence[sympy.Symbol], q0: tuple[float, ...]
) -> Equilibrium:
    at = dict(zip(qs, q0))
    k = np.array(hessian.xreplace(at), dtype=float)
    eig = np.linalg.eigvalsh((k + k.T) / 2)
    tol = 1e-10 * max(1.0, float(np.max(np.abs(eig))))
    if np.all(eig > tol):
        return Equilibrium(q0, tuple(eig), "minimum", True)
    if np.any(eig < -tol):
        return Equilibrium(q0, tuple(eig), "not a minimum", False)
    if len(qs) == 1:  # first non-vanishing derivative: even order and positive is a minimum
        for order in range(3, 9):
            d = float(sympy.diff(v, qs[0], order).xreplace(at))
            if abs(d) > tol:
                if order % 2 == 0 and d > 0:
                    return Equilibrium(q0, tuple(eig), "minimum", True)
                return Equilibrium(q0, tuple(eig), "not a minimum", False)
    return Equilibrium(q0, tuple(eig), "degenerate", None)


@dataclass(frozen=True)
class FixedPoint:
    """One x₀ with f(x₀) = 0 of a first-order system, with the spectrum of ∂f/∂x there."""

    exact: tuple[sympy.Expr, ...]
    exact_eigenvalues: tuple[sympy.Expr, ...]  # empty where SymPy finds no closed form
    eigenvalues: np.ndarray

    @property
    def eigenvalue_text(self) -> tuple[str, ...]:
        if self.exact_eigenvalues:
            return tuple(str(e) for e in self.exact_eigenvalues)
        return tuple(f"{complex(v):.6g}" for v in np.sort_complex(self.eigenvalues))


def fixed_points(system: FirstOrder, limit: int = 16) -> list[FixedPoint]:
    """The fixed points of trim_states, with exact eigenvalues of the Jacobian where SymPy finds
    them; a state in which f is 2π-periodic (an angle) is shown in [−π, π)."""
    jacobian = system.jacobian()
    periodic = [
        all(sympy.simplify(f.subs(x, x + 2 * sympy.pi) - f) == 0 for f in system.rates)
        for x in system.states
    ]
    result = []
    for point in trim_states(system)[:limit]:
        shown = tuple(
            sympy.Mod(v + sympy.pi, 2 * sympy.pi) - sympy.pi if angle else v
            for v, angle in zip(point, periodic)
        )
        jac = jacobian.xreplace(dict(zip(system.states, point)))
        try:
            exact = [e for e, k in jac.eigenvals().items() for _ in range(k)]
            ordered = tuple(sorted(exact, key=sympy.default_sort_key))
        except (NotImplementedError, sympy.polys.polyerrors.PolynomialError):
            ordered = ()
        values = np.linalg.eigvals(np.array(jac.evalf(), dtype=float))
        result.append(FixedPoint(shown, ordered, values))
    return sorted(result, key=lambda f: [float(v) for v in f.exact])


def trim_states(
    system: FirstOrder, start: Sequence[float] | None = None
) -> list[tuple[sympy.Expr, ...]]:
    """x₀ with f(x₀) = 0: symbolically with sympy.solve, or, when that fails or `start` is
    given, numerically from `start` (scipy.optimize.root, then checked)."""
    if start is None:
        try:
            found = sympy.solve(list(system.rates), list(system.states), dict=True)
        except NotImplementedError:
            found = []
        points = [
            tuple(sol[s] for s in system.states) for sol in found if len(sol) == len(system.states)
        ]
        if points:
            return points
        start = [0.0] * len(system.states)
    function = compile_numeric(system.states, list(system.rates))
    jacobian = compile_numeric(system.states, list(system.jacobian()))
    n = len(system.states)
    # imported when used: SciPy's import took 0.5 s of every `eomgen derive`
    import scipy.optimize

    sol = scipy.optimize.root(
        lambda x: np.asarray(function(x), dtype=float),
        np.asarray(start, dtype=float),
        jac=lambda x: np.asarray(jacobian(x), dtype=float).reshape(n, n),
        tol=1e-14,
    )
    if not sol.success or np.max(np.abs(function(sol.x))) > 1e-10:
        return []
    return [tuple(sympy.Float(v) for v in sol.x)]


def compile_numeric(
    args: Sequence[sympy.Symbol], exprs: list[sympy.Expr]
) -> Callable[[np.ndarray], np.ndarray]:
    """A numeric function of one vector of `args` (SymEngine's Lambdify: no Python eval)."""
    if not exprs:
        return lambda values: np.zeros(0)
    function = symengine.Lambdify([to_engine(a) for a in args], [to_engine(e) for e in exprs])
    return lambda values: np.asarray(function(np.asarray(values, dtype=float)), dtype=float).ravel()
