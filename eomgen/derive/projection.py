"""M, F, p and T of the bodies on frames by the Newton–Euler projection (Kane's equations).

A body on a frame has v_G = Σ_f R_f u_f, a sum of parts u_f in the axes of frames f of the
tree (eomgen.frames), each linear in the speeds, and ω in axes A that turn with ω_A (A is
the body's frame, or its parent when the spin is taken off) with J constant in A. With the
partial velocities w_fi = ∂u_f/∂q̇_i and ω_i = ∂ω/∂q̇_i, the direction cosines
C_fg = R_fᵀ R_g between frames (eomgen.frame_vectors.cosines), and at q̈ = 0 the part rates

    β_f = Σ_k ∂u_f/∂q_k q̇_k + ∂u_f/∂t + ω_f × u_f          (d(R_f u_f)/dt = R_f (u̇_f + ω_f × u_f))
    h₀ = J (Σ_k ∂ω/∂q_k q̇_k + ∂ω/∂t) + ω_A × J ω            (dH/dt at q̈ = 0, in A's axes)

the generalized inertia forces of a body, −(m v_i·a + ω_i·dH/dt) with v_i = Σ_f R_f w_fi,
equal −(d/dt ∂T/∂q̇_i − ∂T/∂q_i) for T = ½ m v_G·v_G + ½ ωᵀJω (2.29), so

    M_ij = Σ_b m Σ_fg w_fiᵀ C_fg w_gj + ω_iᵀ J ω_j,     F_i = −Σ_b m Σ_fg w_fiᵀ C_fg β_g + ω_i·h₀,
    p_i  = Σ_b m Σ_fg w_fiᵀ C_fg u_g + ω_i·J ω,         T   = Σ_b ½ m Σ_fg u_fᵀ C_fg u_g + ½ ωᵀJω,

and (M q̈)_i = Σ_b m Σ_fg w_fiᵀ C_fg (Σ_k w_gk q̈_k) + ω_iᵀ J (Σ_k ω_k q̈_k) without forming M:
a row of O(pairs) terms where Σ_k M_ik q̈_k has O(pairs) in every one of its n entries.

Nothing is differentiated but the small parts u_f and ω, and nothing is expanded. A pair of
parts that several bodies share (their parents' frames) is formed once, with the sum of
their masses, and speeds with the same partial velocity in a part are taken together: a
chain of N links costs O(N²) pairs. In C_fg the rotations the two frames share cancel, so a
planar chain gives cos(a_{j+1} + ⋯ + a_k), as in the kinetic energy the frames build.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import symengine
import sympy

from eomgen.derive.engine import EngineExpr, to_engine, zero
from eomgen.frame_vectors import Turn, merged
from eomgen.model import FrameBodies, Model

Vector = tuple[EngineExpr, EngineExpr, EngineExpr]
Group = tuple[Vector, tuple[int, ...]]  # a partial velocity and the speeds that have it
Cell = tuple[int, int]
Matrix = list[list[EngineExpr]]  # 3 × 3, by rows


@dataclass(frozen=True)
class BodyTerms:
    """The bodies' M (sparse, both triangles), F, p and T, as SymEngine expressions."""

    mass: dict[Cell, EngineExpr]
    forcing: list[EngineExpr]
    momenta: list[EngineExpr]
    kinetic: EngineExpr
    inertia: list[EngineExpr]  # (M z)_i with z = q̈ as symbols, without forming M


@dataclass(frozen=True)
class _Part:
    """A part u_f of velocities in frame f's axes, its partial velocities and its rate β_f."""

    frame: str
    value: Vector
    groups: tuple[Group, ...]
    rate: Vector
    accel: Vector  # Σ_i w_fi q̈_i: the part's share of the acceleration linear in q̈


class _Sums:
    """The terms of M (upper triangle), F, p and T, summed once at the end."""

    def __init__(self, n: int) -> None:
        self.mass: dict[Cell, list[EngineExpr]] = {}
        self.forcing: list[list[EngineExpr]] = [[] for _ in range(n)]
        self.momenta: list[list[EngineExpr]] = [[] for _ in range(n)]
        self.kinetic: list[EngineExpr] = []
        self.inertia: list[list[EngineExpr]] = [[] for _ in range(n)]

    def cell(self, i: int, j: int, term: EngineExpr, twice_on_diagonal: bool) -> None:
        key = (i, j) if i <= j else (j, i)
        self.mass.setdefault(key, []).append(2 * term if i == j and twice_on_diagonal else term)

    def row(
        self, speeds: tuple[int, ...], force: EngineExpr, momentum: EngineExpr, inertia: EngineExpr
    ) -> None:
        for i in speeds:
            self.forcing[i].append(-force)
            self.momenta[i].append(momentum)
            self.inertia[i].append(inertia)

    def terms(self) -> BodyTerms:
        upper = {c: symengine.Add(*t) for c, t in self.mass.items()}
        full = {c: e for c, e in upper.items() if e != 0}
        full.update({(j, i): e for (i, j), e in full.items()})
        return BodyTerms(
            full,
            [symengine.Add(*f) for f in self.forcing],
            [symengine.Add(*p) for p in self.momenta],
            symengine.Add(*self.kinetic),
            [symengine.Add(*a) for a in self.inertia],
        )


class _Projector:
    """Parts, direction cosines and rates in SymEngine, with the explicit inputs of t."""

    def __init__(self, model: Model, frames: FrameBodies) -> None:
        coords = model.coordinates
        self.qs = [to_engine(c.q) for c in coords]
        self.us = [to_engine(c.speed) for c in coords]
        self.zs = [to_engine(c.accel) for c in coords]
        self.index = {u: k for k, u in enumerate(self.us)}
        self.t = to_engine(model.t)
        self.explicit = {to_engine(k): to_engine(v) for k, v in model.explicit_inputs.items()}
        self.frames = frames
        self.parts: dict[tuple[str, Vector], int] = {}
        self.table: list[_Part] = []
        self.cosines: dict[tuple[str, str], Matrix] = {}

    def engine(self, expr: sympy.Expr) -> EngineExpr:
        e = to_engine(expr)
        return e.xreplace(self.explicit) if self.explicit else e

    def vector(self, v: sympy.Matrix) -> Vector:
        x, y, z = (self.engine(e) for e in v)
        return x, y, z

    def rate(self, e: EngineExpr) -> EngineExpr:
        """Σ_k ∂e/∂q_k q̇_k + ∂e/∂t: the time derivative of e at q̈ = 0."""
        present = e.free_symbols
        total = [e.diff(q) * u for q, u in zip(self.qs, self.us) if q in present]
        if self.t in present:
            total.append(e.diff(self.t))
        return symengine.Add(*total) if total else zero()

    def groups(self, v: Vector) -> tuple[Group, ...]:
        """∂v/∂q̇_k for the speeds v depends on (v is linear in them), equal ones together."""
        speeds = sorted({self.index[s] for e in v for s in e.free_symbols if s in self.index})
        together: dict[Vector, list[int]] = {}
        for k in speeds:
            x, y, z = (e.diff(self.us[k]) for e in v)
            together.setdefault((x, y, z), []).append(k)
        return tuple((w, tuple(ks)) for w, ks in together.items())

    def accel(self, groups: tuple[Group, ...]) -> Vector:
        """Σ_i w_i q̈_i, each partial velocity times the sum of its speeds' accelerations."""
        terms = [(w, symengine.Add(*(self.zs[k] for k in ks))) for w, ks in groups]
        x, y, z = (symengine.Add(*(w[c] * a for w, a in terms)) for c in range(3))
        return x, y, z

    def part(self, frame: str, local: sympy.Matrix) -> int:
        """The index of the part `local` in `frame`'s axes, registered on first sight."""
        u = self.vector(local)
        key = (frame, u)
        if key not in self.parts:
            rates = tuple(self.rate(e) for e in u)
            rate = plus(rates, cross(self.vector(self.frames.omegas[frame]), u))
            self.parts[key] = len(self.table)
            groups = self.groups(u)
            self.table.append(_Part(frame, u, groups, rate, self.accel(groups)))
        return self.parts[key]

    def cosine(self, a: str, b: str) -> Matrix | None:
        """C_ab = R_aᵀ R_b (as eomgen.frame_vectors.cosines, in SymEngine), or None for one
        frame (C = I)."""
        if a == b:
            return None
        if (a, b) not in self.cosines:
            chain_a, chain_b = self.frames.chains[a], self.frames.chains[b]
            result: Matrix | None = None
            for turn in merged((*(t.inverted() for t in reversed(chain_a)), *chain_b)):
                matrix = self.turn(turn)
                result = matrix if result is None else product(result, matrix)
            self.cosines[a, b] = result or [
                [symengine.Integer(int(i == j)) for j in range(3)] for i in range(3)
            ]
        return self.cosines[a, b]

    def turn(self, turn: Turn) -> Matrix:
        """The matrix of one turn: (2.156)–(2.158), or a frame's general rotation."""
        if turn.matrix is not None:
            matrix = turn.matrix.T if turn.inverse else turn.matrix
            return [[self.engine(e) for e in row] for row in matrix.tolist()]
        angle = self.engine(turn.angle)
        c, s, one, nil = symengine.cos(angle), symengine.sin(angle), symengine.Integer(1), zero()
        if turn.axis == "x":
            return [[one, nil, nil], [nil, c, -s], [nil, s, c]]
        if turn.axis == "y":
            return [[c, nil, s], [nil, one, nil], [-s, nil, c]]
        return [[c, -s, nil], [s, c, nil], [nil, nil, one]]


def plus(a: Vector, b: Vector) -> Vector:
    return a[0] + b[0], a[1] + b[1], a[2] + b[2]


def cross(a: Vector, b: Vector) -> Vector:
    return a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]


def dot(a: Vector, b: Vector) -> EngineExpr:
    return symengine.Add(*(x * y for x, y in zip(a, b) if x != 0 and y != 0))


def product(a: Matrix, b: Matrix) -> Matrix:
    """A B."""
    return [
        [symengine.Add(*(a[i][k] * b[k][j] for k in range(3))) for j in range(3)] for i in range(3)
    ]


def times(matrix: Any, v: Vector) -> Vector:
    """A v, for a 3 × 3 matrix given as rows (None: the identity)."""
    if matrix is None:
        return v
    x, y, z = (symengine.Add(*(m * e for m, e in zip(row, v) if m != 0)) for row in matrix)
    return x, y, z


def body_terms(model: Model) -> BodyTerms | None:
    """M, F, p and T of the bodies on frames of `model` (see the module docstring), with the
    explicit inputs written out as functions of t; None if it has no bodies on frames."""
    frames = model.frame_bodies
    if frames is None:
        return None
    proj = _Projector(model, frames)
    sums = _Sums(len(model.coordinates))
    weights: dict[Cell, list[EngineExpr]] = {}  # ordered pairs of parts -> masses of bodies
    for body in frames.bodies:
        assert body.velocity is not None
        mass = proj.engine(body.mass)
        parts = [proj.part(f, u) for f, u in body.velocity.items() if any(e != 0 for e in u)]
        for a in parts:
            for b in parts:
                weights.setdefault((a, b), []).append(mass)
        if body.omega is not None:
            assert body.inertia is not None and body.carrier is not None
            _rotation(proj, sums, body.omega, body.carrier, body.inertia)
    for (a, b), masses in weights.items():
        _translation(proj, sums, a, b, symengine.Add(*masses))
    return sums.terms()


def _translation(proj: _Projector, sums: _Sums, a: int, b: int, weight: EngineExpr) -> None:
    """The terms of the ordered pair of parts (a, b), with weight Σ m of the bodies that have
    both: M_ij from a ≤ b (both orders at once), F, p and T from every pair."""
    pa, pb = proj.table[a], proj.table[b]
    cos = proj.cosine(pa.frame, pb.frame)
    rate, value, accel = times(cos, pb.rate), times(cos, pb.value), times(cos, pb.accel)
    sums.kinetic.append(weight * dot(pa.value, value) / 2)
    for w, speeds in pa.groups:
        sums.row(speeds, weight * dot(w, rate), weight * dot(w, value), weight * dot(w, accel))
    if a > b:
        return
    for wb, speeds_b in pb.groups:
        turned = times(cos, wb)
        for wa, speeds_a in pa.groups:
            term = weight * dot(wa, turned)
            if term == 0:
                continue
            for i in speeds_a:
                for j in speeds_b:
                    if a < b:  # C_ab and C_ba = C_abᵀ give the same term in M_ij and M_ji
                        sums.cell(i, j, term, twice_on_diagonal=True)
                    elif i <= j:
                        sums.cell(i, j, term, twice_on_diagonal=False)


def _rotation(
    proj: _Projector,
    sums: _Sums,
    omega_in: sympy.Matrix,
    carrier_in: sympy.Matrix,
    inertia_in: sympy.Matrix,
) -> None:
    """ω_iᵀ J ω_j, ω_i·h₀, ω_i·J ω and ½ ωᵀ J ω of one body."""
    inertia = [[proj.engine(e) for e in row] for row in inertia_in.tolist()]
    omega = proj.vector(omega_in)
    spin = times(inertia, omega)  # J ω
    torque = plus(
        times(inertia, tuple(proj.rate(e) for e in omega)),  # type: ignore[arg-type]
        cross(proj.vector(carrier_in), spin),
    )
    sums.kinetic.append(dot(omega, spin) / 2)
    groups = proj.groups(omega)
    accel = times(inertia, proj.accel(groups))  # J Σ ω_i q̈_i
    for w, speeds in groups:
        sums.row(speeds, dot(w, torque), dot(w, spin), dot(w, accel))
        turned = times(inertia, w)
        for wa, speeds_a in groups:
            term = dot(wa, turned)
            if term != 0:
                for i in speeds_a:
                    for j in speeds:
                        if i <= j:
                            sums.cell(i, j, term, twice_on_diagonal=False)
