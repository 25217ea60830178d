"""Linearisation ẋ ≈ A δx + B δu, y ≈ C δx + D δu about an operating point (Section 2.6).

For the Equations IR  q̇ = K(x, t),  M(x, t) ṡ = F(x, t, u)  (lagrange or minimal form, never
the multiplier form, whose states do not keep to the constraints), differentiating M ṡ = F
gives

    A = [ ∂K/∂x ; M⁻¹ (∂F/∂x − Σ_k ∂M_{:,k}/∂x ṡ_k) ],   B = [ ∂K/∂u ; M⁻¹ ∂F/∂u ],

with M solved numerically (no symbolic inverse). Outputs y(x, ṡ, u) give
C = ∂y/∂x + ∂y/∂ṡ A_s and D = ∂y/∂u + ∂y/∂ṡ B_s. A form solved in two stages (the minimal
form with `elimination: numeric`: z = (q̇_d, q̈, λ), ẋ = (q̇, q̈_i)) is differentiated the
same way through both solves (_Compiled). A first-order system written directly as
ẋ = f(x) (like (2.181)) is a `FirstOrder`, with A = ∂f/∂x.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np
import symengine
import sympy

from eomgen.collector import cycles_collected_after
from eomgen.derive.engine import free_symbols, gradient, symbols_in, to_engine
from eomgen.equations import Equations
from eomgen.linear import kinks
from eomgen.linear.spectrum import decoupled_states, eigenvalues

KINK_TOL = 1e-12  # |argument| of abs or sign below which a point counts as on the kink


class KinkError(ValueError):
    """The operating point sits on a kink of abs or sign where the equations have no
    derivative; eomgen.linear.point turns it into a located SpecError."""

    def __init__(self, kink: kinks.Kink) -> None:
        super().__init__(f"{kink.kind.__name__}({kink.argument}) is at its kink")
        self.kink = kink


@dataclass(frozen=True)
class FirstOrder:
    """ẋ = f(x, p): a small internal representation for systems given as first-order equations."""

    states: tuple[sympy.Symbol, ...]
    rates: tuple[sympy.Expr, ...]

    def jacobian(self) -> sympy.Matrix:
        return sympy.Matrix(self.rates).jacobian(sympy.Matrix(self.states))


@dataclass(frozen=True)
class Linearization:
    """The numbers of one linearisation; rows and columns follow the names."""

    a: np.ndarray
    b: np.ndarray
    c: np.ndarray
    d: np.ndarray
    state_names: tuple[str, ...]
    input_names: tuple[str, ...]
    output_names: tuple[str, ...]
    # what moves along the steady motion and changes A (coordinate names, or "t"): then A is
    # A(t), and its eigenvalues at one instant do not decide stability (varying_along)
    varies_with: tuple[str, ...] = ()

    @property
    def eigenvalues(self) -> np.ndarray:
        return eigenvalues(self.a)

    @property
    def decoupled(self) -> list[tuple[str, str]]:
        """(state name, "cyclic" or "unchanged") of each state split off with λ = 0
        (decoupled_states)."""
        return [(self.state_names[j], kind) for j, kind in decoupled_states(self.a)]


# The arrays are evaluated by SymEngine's interpreter ("lambda") first: it is built in a
# fraction of the time LLVM takes to compile them (the bicycle's: 1.3 s against 4.3 s, most
# of a first linearisation) and evaluates them about eight times slower (3 ms against 0.4 ms,
# a linearisation takes three or four evaluations); after COMPILE_AFTER evaluations, when
# the interpreter has cost about what the compilation would, they are compiled.
COMPILE_AFTER = 1000


class _Compiled:
    """Sparse Jacobians of one Equations, differentiated and compiled once with SymEngine.

    Every form is ẋ = R(x, t, u, z) with M(x, t) z = F(x, t, u, z): R = (K, z[:ns]) unless
    the form gives its rates, and F uses z only in a two-stage form (its second block uses
    the first block's unknowns). Differentiating M z = F by x gives

        (M − ∂F/∂z) ∂z/∂x = ∂F/∂x − Σ_k ∂M_{:,k}/∂x z_k,   A = ∂R/∂x + ∂R/∂z ∂z/∂x,

    where M − ∂F/∂z is block lower triangular, regular where M is."""

    def __init__(self, eqs: Equations) -> None:
        self.eqs = eqs
        args = [eqs.t, *eqs.states, *eqs.parameters, *eqs.channels, *eqs.unknowns]
        self.args = [to_engine(s) for s in args]
        nx, nu, nz = eqs.nx, len(eqs.channels), eqs.nz
        rates = list(eqs.rates) if eqs.rates else [*eqs.kinematics, *eqs.unknowns[: eqs.ns]]
        outputs = list(eqs.outputs.values())
        # every entry is (array, row, column, expression); zero entries are never formed
        self.entries: list[tuple[str, int, int, Any]] = []
        self.kinks: list[tuple[kinks.Kink, list[sympy.Expr]]] = []
        self._arguments: Any = None
        for prefix, rows in (("R", rates), ("F", list(eqs.forcing)), ("Y", outputs)):
            self._sparse(f"{prefix}x", rows, eqs.states)
            self._sparse(f"{prefix}u", rows, eqs.channels)
            self._sparse(f"{prefix}z", rows, eqs.unknowns)
        for (i, k), entry in eqs.mass.items():
            self.entries.append(("M", i, k, to_engine(entry)))
            self._sparse(f"Mx{k}", [sympy.Integer(0)] * i + [entry], eqs.states)
        self.entries += [("F", i, 0, to_engine(e)) for i, e in enumerate(eqs.forcing)]
        self.entries += [("R", i, 0, to_engine(e)) for i, e in enumerate(rates)]
        sizes = {"R": nx, "F": nz, "Y": len(outputs)}
        self.shapes = {"M": (nz, nz), "F": (nz, 1), "R": (nx, 1)}
        for prefix, size in sizes.items():
            self.shapes.update({f"{prefix}x": (size, nx), f"{prefix}u": (size, nu)})
            self.shapes[f"{prefix}z"] = (size, nz)
        self.shapes.update({f"Mx{k}": (nz, nx) for k in range(nz)})
        # with CSE: the entries share subtrees (a bicycle's), which Lambdify would copy out
        self.exprs = [e for *_, e in self.entries]
        self.function = symengine.Lambdify(
            self.args, self.exprs, real=True, cse=True, backend="lambda"
        )
        self.evaluations = 0
        values = [e for name, *_, e in self.entries if name in ("M", "F", "R")]
        self.timed = to_engine(eqs.t) in symbols_in(values)  # inputs u(t) are substituted

    def _sparse(self, name: str, rows: Sequence[sympy.Expr], wrt: Sequence[sympy.Symbol]) -> None:
        position = {to_engine(s): j for j, s in enumerate(wrt)}
        for i, expr in enumerate(rows):
            if kinks.has_kinks(expr):  # abs and sign: SymPy's own derivative is complex
                self._kinked(name, i, expr, wrt)
                continue
            engine = to_engine(expr)
            present = sorted(
                (s for s in free_symbols(engine) if s in position), key=lambda s: position[s]
            )
            for s, d in zip(present, gradient(engine, present)):
                self.entries.append((name, i, position[s], d))

    def _kinked(self, name: str, i: int, expr: sympy.Expr, wrt: Sequence[sympy.Symbol]) -> None:
        present = [s for s in wrt if s in expr.free_symbols]
        for s, d in zip(present, kinks.gradient(expr, present)):
            if d != 0:
                self.entries.append((name, i, list(wrt).index(s), to_engine(d)))
        self.kinks += kinks.jumps(expr, present)

    def check_kinks(self, row: np.ndarray) -> None:
        """Refuse a point on a kink of abs or sign where the equations have no derivative."""
        if not self.kinks:
            return
        if self._arguments is None:
            self._arguments = symengine.Lambdify(
                self.args, [to_engine(k.argument) for k, _ in self.kinks], real=True
            )
        values = np.asarray(self._arguments(row), dtype=float).ravel()
        for (kink, terms), value in zip(self.kinks, values):
            if abs(value) > KINK_TOL or not terms:
                continue
            jumps = symengine.Lambdify(self.args, [to_engine(t) for t in terms], real=True)
            if np.any(np.abs(np.asarray(jumps(row), dtype=float)) > 1e-12):
                raise KinkError(kink)

    def arrays(
        self, t: float, x: np.ndarray, p: np.ndarray, u: np.ndarray, z: np.ndarray
    ) -> dict[str, np.ndarray]:
        row = np.concatenate([[t], x, p, u, z])
        self.evaluations += 1
        if self.evaluations == COMPILE_AFTER:  # SymEngine's default backend: LLVM if it has it
            self.function = symengine.Lambdify(self.args, self.exprs, real=True, cse=True)
        values = np.asarray(self.function(row), dtype=float).ravel()
        result = {name: np.zeros(shape) for name, shape in self.shapes.items()}
        for (name, i, j, _), v in zip(self.entries, values):
            result[name][i, j] = v
        return result

    def solved(
        self, t: float, x: np.ndarray, p: np.ndarray, u: np.ndarray
    ) -> tuple[np.ndarray, dict[str, np.ndarray]]:
        """z of M z = F at one state (block by block in a two-stage form), and the arrays
        there."""
        z = np.zeros(self.eqs.nz)
        got = self.arrays(t, x, p, u, z)
        first = self.eqs.first_block
        if not first:
            z = solve_mass(got["M"], got["F"][:, 0])
            return z, self.arrays(t, x, p, u, z)
        z[:first] = solve_mass(got["M"][:first, :first], got["F"][:first, 0])
        got = self.arrays(t, x, p, u, z)  # the second block's F uses the first's unknowns
        z[first:] = solve_mass(got["M"][first:, first:], got["F"][first:, 0])
        return z, self.arrays(t, x, p, u, z)


_CACHE: dict[int, _Compiled] = {}


@cycles_collected_after
def _compiled(eqs: Equations) -> _Compiled:
    key = id(eqs)
    if key not in _CACHE or _CACHE[key].eqs is not eqs:
        _CACHE[key] = _Compiled(eqs)
    return _CACHE[key]


def depends_on_time(eqs: Equations) -> bool:
    """Whether the equations (M, F or ẋ) depend on t explicitly (a driven pivot)."""
    return _compiled(eqs).timed


def state_rates(
    eqs: Equations, x: np.ndarray, p: np.ndarray, u: np.ndarray | None = None, t: float = 0.0
) -> np.ndarray:
    """ẋ at one state, with M z = F solved numerically."""
    u = np.zeros(len(eqs.channels)) if u is None else u
    return _compiled(eqs).solved(t, x, p, u)[1]["R"][:, 0]


def speed_derivatives(
    eqs: Equations, x: np.ndarray, p: np.ndarray, u: np.ndarray | None = None, t: float = 0.0
) -> np.ndarray:
    """ṡ, the speed rows of ẋ, at one state."""
    return state_rates(eqs, x, p, u, t)[eqs.nq :]


def kinematics(
    eqs: Equations, x: np.ndarray, p: np.ndarray, u: np.ndarray | None = None, t: float = 0.0
) -> np.ndarray:
    """q̇, the coordinate rows of ẋ, at one state: K(x, t) itself, or from the solve for a
    form whose rates use the unknowns (the dependent speeds of a numeric minimal form)."""
    if eqs.rates:
        return state_rates(eqs, x, p, u, t)[: eqs.nq]
    u = np.zeros(len(eqs.channels)) if u is None else u
    return _compiled(eqs).arrays(t, x, p, u, np.zeros(eqs.nz))["R"][: eqs.nq, 0]


SINGULAR = 1e13  # cond(M) above this counts as singular: the solve keeps only ~3 digits


def solve_mass(mass: np.ndarray, rhs: np.ndarray) -> np.ndarray:
    """M⁻¹ rhs; LinAlgError where M is singular or nearly so, or not finite (a spherical
    pendulum at its pole: sin(0)² = 0, or sin(π)² = 1.5e-32 in floating point)."""
    if not np.all(np.isfinite(mass)) or (mass.size and np.linalg.cond(mass) > SINGULAR):
        raise np.linalg.LinAlgError("the mass matrix is singular")
    return np.asarray(np.linalg.solve(mass, rhs))


def _sensitivities(got: dict[str, np.ndarray], z: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """∂z/∂x and ∂z/∂u from (M − ∂F/∂z) ∂z/∂w = ∂F/∂w − Σ_k ∂M_{:,k}/∂w z_k (the class
    docstring of _Compiled; M does not depend on u)."""
    g = got["Fx"] - sum((got[f"Mx{k}"] * z[k] for k in range(z.size)), np.zeros_like(got["Fx"]))
    system = got["M"] - got["Fz"]
    return solve_mass(system, g), solve_mass(system, got["Fu"])


def input_sensitivity(
    eqs: Equations, x: np.ndarray, p: np.ndarray, u: np.ndarray, t: float = 0.0
) -> np.ndarray:
    """∂ṡ/∂u at one state and input (the speed rows of B), with no kink check: at a kink of
    abs or sign it is the mean of the one-sided derivatives."""
    z, got = _compiled(eqs).solved(t, x, p, u)
    b: np.ndarray = got["Ru"] + got["Rz"] @ _sensitivities(got, z)[1]
    return b[eqs.nq :]


def linearize(
    eqs: Equations, x: np.ndarray, p: np.ndarray, u: np.ndarray | None = None, t: float = 0.0
) -> Linearization:
    """A, B, C, D of `eqs` at state x, parameters p and inputs u (module docstring)."""
    if eqs.multipliers and eqs.form != "minimal":
        raise ValueError("linearise the lagrange or minimal form, not one with multipliers")
    comp = _compiled(eqs)
    u = np.zeros(len(eqs.channels)) if u is None else np.asarray(u, dtype=float)
    z, got = comp.solved(t, x, p, u)
    comp.check_kinks(np.concatenate([[t], x, p, u, z]))
    y_x, y_u = _sensitivities(got, z)
    a = got["Rx"] + got["Rz"] @ y_x
    b = got["Ru"] + got["Rz"] @ y_u
    c = got["Yx"] + got["Yz"] @ y_x
    d = got["Yu"] + got["Yz"] @ y_u
    return Linearization(
        a, b, c, d, eqs.state_names, tuple(s.name for s in eqs.channels), tuple(eqs.outputs)
    )


def state_matrix(eqs: Equations, point: Mapping[sympy.Symbol, sympy.Expr]) -> sympy.Matrix:
    """A as an exact SymPy matrix at a symbolic `point` (states, and parameters if wanted), for
    analysis of small systems; ṡ at the point is solved symbolically (LU of M(point))."""
    x = sympy.Matrix(eqs.states)
    at = dict(point)
    mass = eqs.mass_matrix.xreplace(at)
    forcing = eqs.forcing.xreplace(at)
    sdot = mass.LUsolve(forcing).applyfunc(sympy.simplify)
    g = eqs.forcing.jacobian(x)
    for k in range(eqs.ns):
        if sdot[k] != 0:
            g -= eqs.mass_matrix[:, k].jacobian(x) * sdot[k]
    lower = mass.LUsolve(g.xreplace(at))
    upper = sympy.Matrix(eqs.kinematics).jacobian(x).xreplace(at)
    return sympy.Matrix.vstack(upper, lower).applyfunc(sympy.simplify)


def quadratic_approximation(
    lagrangian: sympy.Expr,
    coordinates: Sequence[sympy.Symbol],
    speeds: Sequence[sympy.Symbol],
    at: Mapping[sympy.Symbol, sympy.Expr],
) -> tuple[sympy.Matrix, sympy.Matrix]:
    """Theorem 2.3: T₂ = ½ q̇ᵀ M(q₀) q̇ and V₂ = ½ δqᵀ (∂²V/∂q∂q)(q₀) δq, returned as
    (M(q₀), Hessian of V at q₀), with V = −L(q, 0)."""
    rest = {s: sympy.Integer(0) for s in speeds}
    potential = -lagrangian.xreplace(rest)
    mass = sympy.hessian(lagrangian, list(speeds)).xreplace(rest).xreplace(dict(at))
    stiffness = sympy.hessian(potential, list(coordinates)).xreplace(dict(at))
    return mass, stiffness


def second_order_matrix(mass: sympy.Matrix, stiffness: sympy.Matrix) -> sympy.Matrix:
    """A of M δq̈ + K δq = 0 in x = (δq, δq̇): [[0, I], [−M⁻¹K, 0]]."""
    n = mass.shape[0]
    return sympy.Matrix.vstack(
        sympy.Matrix.hstack(sympy.zeros(n), sympy.eye(n)),
        sympy.Matrix.hstack(-mass.LUsolve(stiffness), sympy.zeros(n)),
    )


def hamiltonian_matrix(mass: sympy.Matrix, stiffness: sympy.Matrix) -> sympy.Matrix:
    """The canonical linear system in (q, p), p = M q̇: q̇ = M⁻¹p, ṗ = −Kq, i.e.
    H = [[0, M⁻¹], [−K, 0]] (Example 2.6 with the momenta of (2.127))."""
    n = mass.shape[0]
    return sympy.Matrix.vstack(
        sympy.Matrix.hstack(sympy.zeros(n), mass.inv()),
        sympy.Matrix.hstack(-stiffness, sympy.zeros(n)),
    )


def symplectic_unit(n: int) -> sympy.Matrix:
    """J = [[0, I_n], [−I_n, 0]] of Example 2.6."""
    return sympy.Matrix.vstack(
        sympy.Matrix.hstack(sympy.zeros(n), sympy.eye(n)),
        sympy.Matrix.hstack(-sympy.eye(n), sympy.zeros(n)),
    )


def hamiltonian_defect(h: sympy.Matrix | np.ndarray) -> sympy.Matrix | np.ndarray:
    """JH − (JH)ᵀ: zero exactly when H is a Hamiltonian matrix (Example 2.6)."""
    n = h.shape[0] // 2
    if isinstance(h, np.ndarray):
        j = np.array(symplectic_unit(n), dtype=float)
        return j @ h - (j @ h).T
    jh = symplectic_unit(n) * h
    return (jh - jh.T).applyfunc(sympy.simplify)
