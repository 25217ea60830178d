"""The Newton–Euler projection for bodies on frames (eomgen.derive.projection) against
Euler–Lagrange differentiation of the same Lagrangian.

lagrange_terms(model) builds the bodies' M, F and p by projection and only differentiates
the rest of L; lagrange_terms(model, projection=False) differentiates all of L (the tree's
T included) with d/dt(∂L/∂q̇) − ∂L/∂q. Both must give the same M, F, p, E = q̇·p − L
(2.87) and M q̈ at random states, parameters and times, to a relative 1e-11.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest
import symengine
import sympy
from conftest import REPO
from test_jacobians import check_agreement, check_differences, emit, states

import eomgen
from eomgen.derive.engine import to_engine
from eomgen.derive.lagrange import LagrangeTerms, lagrange_terms
from eomgen.model import Model

SYSTEMS = REPO / "systems"
RTOL = 1e-11

# A hull turned about z and moved along x carries an arm on a spherical joint at an offset, whose second angle
# is driven by an explicit input u(t); a slider on the arm starts at a point of the arm and
# moves along its x axis; on it a wheel turns about a tilted axis, and a disc spins about its
# z axis on the arm (symmetric: its spin angle leaves ωᵀJω). Off-diagonal inertia, mass
# centres off the frames' origins.
SPATIAL = """\
name: spatial_chain
parameters: {m1: 1.3, m2: 0.7, m3: 0.4, m4: 0.3, l: 0.6, c: 0.2, b: 0.3, w: 1.7, amp: 0.4,
             J1: 0.05, J2: 0.07, J3: 0.09, J4: 0.01, g: 9.81}
coordinates: [x, psi, a, s, q, r]
inputs:
  u: {expression: amp*sin(w*t)}
gravity: [0, 0, -g]
frames:
  hull: {parent: world, rotation: {axis: z, angle: psi}, origin: [x, 0, 0]}
joints:
  arm: {spherical: xy, parent: hull, angles: [a, u + b], origin: [c, 0, l]}
  slider: {prismatic: x, parent: arm, distance: s, origin: tip}
  wheel: {revolute: [0, sin(b), cos(b)], parent: slider, angle: q, origin: [0, c, 0]}
  disc: {revolute: z, parent: arm, angle: r, origin: [0, c, -l/2]}
points:
  tip: {frame: arm, offset: [0, 0, -l]}
bodies:
  hull: {frame: hull, mass: m1, centre: [0, c, 0], inertia: [[J1, J4, 0], [J4, J2, 0], [0, 0, J3]]}
  arm: {frame: arm, mass: m2, centre: [0, c, -l/2], inertia: [J1, J2, J3]}
  slider: {frame: slider, mass: m4}
  wheel: {frame: wheel, mass: m3, centre: [c, 0, 0], inertia: [J1, J2, J3]}
  disc: {frame: disc, mass: m4, inertia: [J1, J1, J3]}
"""

# The joint-angle pendulum with a hand-written spring potential, a rotor's kinetic energy on
# the second joint and a damping force: M, F and p add the projection's and Euler–Lagrange's.
WITH_POTENTIAL = """\
name: sprung_pendulum
parameters:
  N: {value: 3, integer: true}
  m: 1.0
  l: 0.8
  g: 9.81
  k: 4.0
  Jr: 0.3
  d: 0.2
coordinates: ["a[1..N]"]
kinetic: Jr/2*a_dot[2]**2
potential: k/2*(a[1]**2 + a[2]**2) + k*cos(a[3])
forces:
  "a[1]": -d*a_dot[1]
gravity: [0, -g, 0]
frames:
  "link[0]": {parent: world}
joints:
  "link[1..N]": {revolute: z, parent: "link[i-1]", angle: "a[i]", origin: "tip[i-1]"}
points:
  "tip[0]": {frame: "link[0]", offset: [0, 0, 0]}
  "tip[1..N]": {frame: "link[i]", offset: [0, -l, 0]}
bodies:
  "bob[1..N]": {frame: "link[i]", mass: m, centre: "tip[i]"}
"""


def _values(model: Model, terms: LagrangeTerms) -> list[sympy.Expr]:
    """M (dense, row by row), F, p, E and M q̈ (as the route writes it, or Σ_k M_ik q̈_k)."""
    n = len(model.coordinates)
    zero = sympy.Integer(0)
    mass = [terms.mass.get((i, j), zero) for i in range(n) for j in range(n)]
    accels = [c.accel for c in model.coordinates]
    inertia = terms.inertia or [
        sympy.Add(*(mass[n * i + k] * accels[k] for k in range(n))) for i in range(n)
    ]
    return [*mass, *terms.forcing, *terms.momenta, terms.energy, *inertia]


def _compare(model: Model, seed: int) -> None:
    assert model.frame_bodies is not None  # the projection route is taken
    new, old = lagrange_terms(model), lagrange_terms(model, projection=False)
    assert new.inertia is not None and old.inertia is None
    assert set(new.mass) <= set(old.mass) | {c for c, e in new.mass.items() if e == 0}
    both = [_values(model, new), _values(model, old)]
    symbols = sorted(set().union(*(e.free_symbols for v in both for e in v)), key=str)
    assert model.t in symbols or not model.explicit_inputs
    engine = [to_engine(s) for s in symbols]
    evaluate = [symengine.Lambdify(engine, [to_engine(e) for e in v], cse=True) for v in both]
    n = len(model.coordinates)
    sizes = [n**2, n, n, 1, n]
    rng = np.random.default_rng(seed)
    for _ in range(6):
        point = rng.uniform(0.3, 1.5, size=len(symbols)) * rng.choice([-1.0, 1.0], len(symbols))
        got, expected = (np.asarray(f(point), dtype=float).ravel() for f in evaluate)
        start = 0
        for size in sizes:  # M, F, p, E, M q̈ each to a relative RTOL of its largest entry
            part = slice(start, start + size)
            scale = max(float(np.max(np.abs(expected[part]))), 1.0)
            np.testing.assert_allclose(got[part], expected[part], rtol=0, atol=RTOL * scale)
            start += size


@pytest.mark.parametrize("n", [3, 6])
def test_joint_pendulum_projection_equals_euler_lagrange(n: int) -> None:
    _compare(eomgen.load(SYSTEMS / "n_link_pendulum_joints.yaml", {"N": n}).model, n)


def test_rolling_disc_on_frames_projection_equals_euler_lagrange() -> None:
    _compare(eomgen.load(SYSTEMS / "rolling_disc_frames.yaml").model, 7)


def test_spatial_chain_projection_equals_euler_lagrange() -> None:
    """Offsets, points in other frames, sequences, a tilted axis, a slider, a driven angle
    (∂/∂t terms), a symmetric spinning disc and off-diagonal inertia."""
    model = eomgen.loads(SPATIAL).model
    assert model.explicit_inputs
    _compare(model, 11)


def test_user_energy_terms_add_to_the_projection() -> None:
    model = eomgen.loads(WITH_POTENTIAL).model
    assert model.base_lagrangian.has(sympy.Symbol("k"), sympy.Symbol("Jr"))
    _compare(model, 13)


def test_model_lagrangian_still_holds_the_bodies_kinetic_energy() -> None:
    """Model.lagrangian = base_lagrangian + Σ T_b, T_b formed from the tree on demand, and for
    this scleronomic system ½ q̇ᵀ M q̇ (M from the projection) is all of its kinetic energy."""
    model = eomgen.loads(WITH_POTENTIAL).model
    assert model.frame_bodies is not None
    bodies = sum((b.kinetic_energy for b in model.frame_bodies.bodies), sympy.Integer(0))
    assert sympy.expand(model.lagrangian - model.base_lagrangian - bodies) == 0
    speeds = [c.speed for c in model.coordinates]
    rotor = sympy.Symbol("Jr") / 2 * speeds[1] ** 2
    mass = lagrange_terms(model).mass
    quadratic = sum((e * speeds[i] * speeds[j] for (i, j), e in mass.items()), sympy.Integer(0))
    difference = quadratic / 2 - bodies - rotor
    symbols = sorted(difference.free_symbols, key=str)
    evaluate = sympy.lambdify(symbols, difference)
    for point in np.random.default_rng(3).uniform(-1.5, 1.5, size=(5, len(symbols))):
        assert abs(evaluate(*point)) < 1e-12


@pytest.mark.parametrize("case", ["pendulum", "spatial"])
def test_jacobians_from_the_written_out_inertia_forces(case: str, tmp_path: Path) -> None:
    """The lagrange form of the route gives (M q̈) written out (mass_times_unknowns), which the
    Jacobians differentiate instead of M: the emitted ∂ẋ/∂x, ∂ẋ/∂u, ∂ẋ/∂p against central
    differences of the emitted rhs, and C against NumPy, as in tests/test_jacobians.py."""
    system = (
        eomgen.load(SYSTEMS / "n_link_pendulum_joints.yaml", {"N": 5})
        if case == "pendulum"
        else eomgen.loads(SPATIAL)
    )
    eqs = system.derive("lagrange")
    assert len(eqs.mass_times_unknowns) == eqs.nz
    emitted = emit(eqs, tmp_path)
    check_differences(emitted.module, *states(emitted.module))
    check_agreement(emitted, *states(emitted.module, seed=1))
