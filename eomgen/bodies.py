"""Rigid bodies and particles of a system file: T (2.29) and the gravitational potential (2.36).

A body has a mass m, its mass centre r_G in the inertial axes as an expression of the
coordinates (and t), and, if it is rigid rather than a particle, its inertia J_G about G in
its own axes and the rotation R that takes body axes to inertial axes. Then

    T = ½ m v_G·v_G + ½ ωᵀ J_G ω,    v_G = dr_G/dt,    S(ω) = Rᵀ Ṙ          (2.29), (2.169)

with ω in body axes, and V = −Σ m r_G·g (2.36) for the gravity vector g in inertial axes.
For an orientation given as intrinsic elementary rotations R = R1(a1) R2(a2) R3(a3) (2.155),
ω = (R2 R3)ᵀ e1 ȧ1 + R3ᵀ e2 ȧ2 + e3 ȧ3 exactly, with no simplification needed: this follows from
Rᵀ Ṙ = Σ_k Q_kᵀ (R_kᵀ Ṙ_k) Q_k with Q_k = R_{k+1}⋯R_n, R_kᵀ Ṙ_k = S(e_k) ȧ_k and
Qᵀ S(e) Q = S(Qᵀ e).
"""

from __future__ import annotations

import random
from collections.abc import Sequence
from dataclasses import dataclass
from typing import Protocol

import numpy as np
import sympy

from eomgen.derive.engine import pythagoras, to_engine, to_sympy
from eomgen.errors import Location, SpecError
from eomgen.kinematics import sequence_kinematics, unskew
from eomgen.names import short
from eomgen.spec.expressions import Scope, parse_smooth
from eomgen.spec.schema import BodyDecl, OrientationDecl, Source

SAMPLE_STATES = 2
ROTATION_TOL = 1e-9  # |RᵀR − I| and |det R − 1| at the sample states
INERTIA_TOL = 1e-9  # relative, for the principal moments' signs and triangle inequality


@dataclass(frozen=True)
class Body:
    """One body with its kinematics as SymPy expressions of q, q̇ and t."""

    name: str
    mass: sympy.Expr
    position: sympy.Matrix  # r_G, inertial axes
    velocity: sympy.Matrix  # v_G = dr_G/dt
    inertia: sympy.Matrix | None  # J_G, body axes (None for a particle)
    rotation: sympy.Matrix | None  # R, body axes → inertial axes
    angular_velocity: sympy.Matrix | None  # ω in body axes, S(ω) = Rᵀ Ṙ (2.169)

    def kinetic_energy(self, speeds: Sequence[sympy.Symbol]) -> sympy.Expr:
        """T = ½ m v_G·v_G + ½ ωᵀ J_G ω (2.29), as Σ c(q, t) × (monomial in the speeds)
        with each c reduced by sin² = 1 − cos² where that shortens it (equal moments of
        inertia give sin² + cos² = 1, which would otherwise reach the emitted code)."""
        energy = self.mass / 2 * self.velocity.dot(self.velocity)
        if self.inertia is not None and self.angular_velocity is not None:
            omega = self.angular_velocity
            energy += (omega.T * self.inertia * omega)[0, 0] / 2
        present = [s for s in speeds if energy.has(s)]
        if not present:
            return energy
        poly = sympy.Poly(sympy.expand(energy), *present)
        return sympy.Add(
            *(
                to_sympy(pythagoras(to_engine(coefficient)))
                * sympy.Mul(*(s**k for s, k in zip(present, powers)))
                for powers, coefficient in poly.terms()
            )
        )


@dataclass(frozen=True)
class Kinematics:
    """What a body's expressions may depend on, and how to differentiate them in time."""

    t: sympy.Symbol
    coordinates: tuple[sympy.Symbol, ...]
    speeds: tuple[sympy.Symbol, ...]
    input_rates: dict[sympy.Symbol, sympy.Symbol]  # explicit input u -> u_dot, u_dot -> u_ddot
    unknown_rates: tuple[sympy.Symbol, ...]  # input channels and u_ddot: no derivative known
    defaults: dict[sympy.Symbol, float]  # parameter values for the numeric checks

    def time_derivative(self, expr: sympy.Expr, src: Source) -> sympy.Expr:
        """d/dt of a function of q, t and explicit inputs: Σ ∂e/∂q_i q̇_i + ∂e/∂t + Σ ∂e/∂u u̇."""
        free = expr.free_symbols
        if free & set(self.speeds):
            raise SpecError(
                src.location,
                f"'{src.text.strip()}' depends on a speed",
                "positions and angles are functions of the coordinates and t only",
            )
        if free & set(self.unknown_rates):
            name = sorted(free & set(self.unknown_rates), key=str)[0]
            raise SpecError(
                src.location,
                f"'{name}' cannot move a body here: its time derivative is not known",
                "a body may move with explicit inputs u and u_dot; input channels have no rate",
            )
        rate = sympy.diff(expr, self.t)
        for q, speed in [*zip(self.coordinates, self.speeds), *self.input_rates.items()]:
            if q in free:  # a constant offset of a frame in a chain of N: no N derivatives
                rate += sympy.diff(expr, q) * speed
        return rate


def build_bodies(spec_bodies: Sequence[BodyDecl], scope: Scope, kin: Kinematics) -> list[Body]:
    """Parse and check every body: constant positive mass, a symmetric physically possible
    J_G, and a rotation matrix that is orthogonal with determinant +1."""
    bodies = []
    for decl in spec_bodies:
        mass = body_mass(decl, scope, kin)
        position = sympy.Matrix([smooth(s, scope) for s in decl.position])
        velocity = sympy.Matrix(
            [kin.time_derivative(r, s) for r, s in zip(position, decl.position)]
        )
        inertia = rot = omega = None
        if decl.inertia is not None and decl.orientation is not None:
            inertia = body_inertia(decl, scope, kin)
            rot, omega = _orientation(decl.orientation, scope, kin)
        bodies.append(Body(decl.name, mass, position, velocity, inertia, rot, omega))
    return bodies


def body_mass(decl: BodyDecl, scope: Scope, kin: Kinematics) -> sympy.Expr:
    """m: constant, and positive with the default parameters."""
    return positive_constant(decl.mass, scope, kin, "mass", f"body '{decl.name}'")


def positive_constant(
    src: Source, scope: Scope, kin: Kinematics, what: str, owner: str
) -> sympy.Expr:
    """A constant that is positive with the default parameters (a mass, a wheel's radius)."""
    value = constant(src, scope, kin, f"the {what}")
    if default_value(value, src, kin, f"the {what}") <= 0:
        raise SpecError(
            src.location,
            f"the {what} of {owner} is not positive with the default parameters",
            f"give the {owner.split()[0]} a positive {what}",
        )
    return value


class Massive(Protocol):
    """Anything with a mass and a mass centre in the inertial axes."""

    @property
    def mass(self) -> sympy.Expr: ...

    @property
    def position(self) -> sympy.Matrix: ...


def gravity_potential(
    bodies: Sequence[Massive], gravity: Sequence[Source], scope: Scope, kin: Kinematics
) -> sympy.Expr:
    """V = −Σ m r_G·g (2.36), g a constant vector in the inertial axes."""
    if not gravity:
        return sympy.Integer(0)
    g = [constant(s, scope, kin, "gravity") for s in gravity]
    for component, src in zip(g, gravity):
        default_value(component, src, kin, "gravity")
    # r_G·g over g's non-zero components: SymPy's dot multiplies every coordinate of r_G by
    # 0 too, and each such product asks whether the coordinate is finite (a chain of 16
    # links spent 0.1 s there)
    heights = [sympy.Add(*(x * c for x, c in zip(b.position, g) if c != 0)) for b in bodies]
    return -sympy.Add(*(b.mass * h for b, h in zip(bodies, heights)))


def smooth(src: Source, scope: Scope) -> sympy.Expr:
    """A position, angle or matrix entry, which is differentiated in time."""
    return parse_smooth(
        src.text, src.location, scope, "a body's position and orientation are smooth"
    )


def constant(
    src: Source,
    scope: Scope,
    kin: Kinematics,
    what: str,
    hint: str = "masses, inertias in body axes and gravity are constant: use parameters only",
) -> sympy.Expr:
    """A mass, an inertia or gravity (or an axis): a constant, which enters T or V and so is
    smooth; `hint` is the advice given if it depends on the motion."""
    expr = parse_smooth(
        src.text, src.location, scope, "masses, inertias and gravity enter the energy: no abs()"
    )
    moving = expr.free_symbols & {
        kin.t,
        *kin.coordinates,
        *kin.speeds,
        *kin.input_rates,
        *kin.unknown_rates,
    }
    if moving:
        name = sorted(moving, key=str)[0]
        raise SpecError(
            src.location,
            f"{what} '{src.text.strip()}' depends on '{name}'",
            hint,
        )
    return expr


def default_value(expr: sympy.Expr, src: Source, kin: Kinematics, what: str) -> float:
    """A constant's value with the default parameters, refused unless finite and real
    (sqrt(-m), or m/(l - 1) at l = 1, is no mass)."""
    value = expr.subs(kin.defaults).evalf()
    if not (value.is_real and value.is_finite):
        raise SpecError(
            src.location,
            f"{what} '{short(src.text.strip())}' is not a finite real number with the default "
            "parameters",
            "a function is taken outside its real domain or at a pole: check the parameters",
        )
    return float(value)


def body_inertia(decl: BodyDecl, scope: Scope, kin: Kinematics) -> sympy.Matrix:
    assert decl.inertia is not None
    rows = [[constant(s, scope, kin, "the inertia") for s in row] for row in decl.inertia]
    inertia = sympy.Matrix(rows)
    for i, j in ((1, 0), (2, 0), (2, 1)):
        if sympy.simplify(inertia[i, j] - inertia[j, i]) != 0:
            raise SpecError(
                decl.inertia[i][j].location,
                f"the inertia matrix of body '{decl.name}' is not symmetric: "
                f"entry ({i + 1}, {j + 1}) differs from ({j + 1}, {i + 1})",
                "J_G is symmetric: write each product of inertia twice alike",
            )
    where = decl.inertia[0][0].location
    values = np.array(
        [
            [default_value(inertia[i, j], decl.inertia[i][j], kin, "the inertia") for j in range(3)]
            for i in range(3)
        ]
    )
    moments = np.linalg.eigvalsh(values)
    scale = max(float(np.max(np.abs(moments))), 1e-300)
    if moments[0] < -INERTIA_TOL * scale or moments[0] + moments[1] < moments[2] * (
        1 - INERTIA_TOL
    ):
        shown = ", ".join(f"{m:.6g}" for m in moments)
        raise SpecError(
            where,
            f"the inertia of body '{decl.name}' is not that of a real body "
            f"(principal moments {shown} with the default parameters)",
            "principal moments are non-negative and each is at most the sum of the other two",
        )
    return inertia


def _orientation(
    decl: OrientationDecl, scope: Scope, kin: Kinematics
) -> tuple[sympy.Matrix, sympy.Matrix]:
    """R and the body-axis ω: exact for a rotation sequence, S(ω) = Rᵀ Ṙ (2.169) for a matrix."""
    if decl.sequence is not None:
        angles = [smooth(s, scope) for s in decl.angles]
        rates = [kin.time_derivative(a, s) for a, s in zip(angles, decl.angles)]
        return sequence_kinematics(decl.sequence, angles, rates)
    assert decl.matrix is not None
    rot = sympy.Matrix([[smooth(s, scope) for s in row] for row in decl.matrix])
    _check_rotation(rot, kin, decl.location, [s for row in decl.matrix for s in row])
    rot_dot = sympy.Matrix(
        3,
        3,
        [kin.time_derivative(rot[i, j], decl.matrix[i][j]) for i in range(3) for j in range(3)],
    )
    return rot, unskew(rot.T * rot_dot)


def _check_rotation(
    rot: sympy.Matrix, kin: Kinematics, where: Location, sources: Sequence[Source]
) -> None:
    """RᵀR = I and det R = 1 at sample states (default parameters, seeded random q and t);
    `sources` are the entries as written, row by row, to point at one that is not real."""
    rng = random.Random(1)
    symbols = [kin.t, *kin.coordinates, *kin.input_rates]
    for _ in range(SAMPLE_STATES):
        values = {**kin.defaults, **{s: rng.uniform(-1.3, 1.3) for s in symbols}}
        entries = rot.subs(values).evalf()
        bad = next((k for k, e in enumerate(entries) if not (e.is_real and e.is_finite)), None)
        if bad is not None:
            raise SpecError(
                sources[bad].location,
                f"the orientation matrix entry '{short(sources[bad].text.strip())}' is not a "
                "finite real number at a sample state",
                "its entries are real functions of the coordinates and t, e.g. cos(q)",
            )
        sample = np.array(entries, dtype=float)
        orthogonal = float(np.max(np.abs(sample.T @ sample - np.eye(3))))
        if orthogonal > ROTATION_TOL or abs(float(np.linalg.det(sample)) - 1) > ROTATION_TOL:
            raise SpecError(
                where,
                "the orientation matrix is not a rotation: RᵀR ≠ I or det R ≠ 1 at a sample state",
                "give R as body axes to inertial axes, e.g. with a rotation sequence",
            )
