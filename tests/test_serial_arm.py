"""The PUMA 560 of systems/serial_arm_6dof.yaml against an independent formulation: the same
arm built here with sympy.physics.mechanics (frames turned by the standard Denavit-Hartenberg
transform Rz(q_i) Tz(d_i) Tx(a_i) Rx(alpha_i), rigid bodies, joint torques acting between
neighbouring links) and KanesMethod with u = q̇, so that Kane's M u̇ = F is the Euler-Lagrange
M q̈ = F of eomgen entry by entry. The file's own checks (energy, the momentum about the base
axis, C = NumPy) run in tests/test_systems.py with every other system."""

from __future__ import annotations

from typing import Any

import numpy as np
import pytest
import sympy
from conftest import REPO

import eomgen
from eomgen.equations import Equations

FILE = REPO / "systems" / "serial_arm_6dof.yaml"
PI = sympy.pi
# The published numbers, written out here (not read from the file): standard DH kinematics of
# Corke and Armstrong-Hélouvry (1994); the inertial parameters of Armstrong, Khatib and Burdick
# (1986) in the standard-DH link frames. Per link: (d, a, alpha), mass, mass centre, inertia
# about it. Link 1's mass and its two moments off its axis are the file's placeholders.
G = 9.81
DH = [(0, 0, PI / 2), (0, 0.4318, 0), (0.15005, 0.0203, -PI / 2), (0.4318, 0, PI / 2)]
DH += [(0, 0, -PI / 2), (0, 0, 0)]
MASS = [1.0, 17.4, 4.8, 0.82, 0.34, 0.09]
CENTRE = [(0, 0, 0), (-0.3638, 0.006, 0.2275), (-0.0203, -0.014, 0.070), (0, -0.019, 0)]
CENTRE += [(0, 0, 0), (0, 0, 0.032)]
INERTIA = [(0.175, 0.35, 0.175), (0.130, 0.524, 0.539), (0.066, 0.066, 0.0125)]
INERTIA += [(1.8e-3, 1.3e-3, 1.8e-3), (0.3e-3, 0.4e-3, 0.3e-3), (0.15e-3, 0.15e-3, 0.04e-3)]


def _kane() -> Any:
    """f(q, u, tau) -> (M, F) of Kane's equations M u̇ = F for the arm, with u = q̇."""
    from sympy.physics import mechanics as me

    q, u = me.dynamicsymbols("q1:7"), me.dynamicsymbols("u1:7")
    tau = sympy.symbols("tau1:7")
    inertial = me.ReferenceFrame("N")
    base = me.Point("O")
    base.set_vel(inertial, 0)
    parent, origin = inertial, base
    bodies, loads = [], []
    for i, (d, a, alpha) in enumerate(DH):
        turned = me.ReferenceFrame(f"J{i + 1}")  # Rz(q_i): the joint
        turned.orient_axis(parent, parent.z, q[i])
        turned.set_ang_vel(parent, u[i] * parent.z)
        link = me.ReferenceFrame(f"L{i + 1}")  # Rx(alpha_i): the twist, fixed in the link
        link.orient_axis(turned, turned.x, alpha)
        joint = origin.locatenew(f"P{i + 1}", d * parent.z + a * turned.x)  # Tz(d_i) Tx(a_i)
        joint.v2pt_theory(origin, inertial, turned)
        centre = joint.locatenew(f"G{i + 1}", sum(c * e for c, e in zip(CENTRE[i], link)))
        centre.v2pt_theory(joint, inertial, link)
        dyadic = me.inertia(link, *INERTIA[i])
        bodies.append(me.RigidBody(f"B{i + 1}", centre, link, MASS[i], (dyadic, centre)))
        loads += [(centre, -MASS[i] * G * inertial.z), (turned, tau[i] * parent.z)]
        if parent is not inertial:  # the reaction of the joint torque on the link before
            loads.append((parent, -tau[i] * parent.z))
        parent, origin = link, joint
    kane = me.KanesMethod(
        inertial, q_ind=q, u_ind=u, kd_eqs=[qi.diff() - ui for qi, ui in zip(q, u)]
    )
    kane.kanes_equations(bodies, loads)
    return sympy.lambdify((q, u, tau), (kane.mass_matrix, kane.forcing), cse=True)


@pytest.fixture(scope="module")
def equations() -> Equations:
    return eomgen.load(FILE).derive()


@pytest.fixture(scope="module")
def module(equations: Equations, tmp_path_factory: pytest.TempPathFactory) -> Any:
    written = eomgen.generate(equations, "numpy", tmp_path_factory.mktemp("arm"))
    return eomgen.load_module(written[0])


@pytest.fixture(scope="module")
def kane() -> Any:
    return _kane()


def _states(count: int) -> list[tuple[np.ndarray, np.ndarray]]:
    """(x, tau): angles anywhere on the circle, speeds up to 2 rad/s, torques up to 20 N m."""
    rng = np.random.default_rng(560)
    return [
        (
            np.concatenate([rng.uniform(-np.pi, np.pi, 6), rng.uniform(-2.0, 2.0, 6)]),
            rng.uniform(-20.0, 20.0, 6),
        )
        for _ in range(count)
    ]


def test_the_file_carries_the_published_parameters(module: Any) -> None:
    names = dict(zip(module.PARAMETER_NAMES, module.DEFAULT_PARAMETERS))
    dh = [(names.get(f"d{i + 1}", 0), names.get(f"a{i + 1}", 0)) for i in range(6)]
    assert dh == [(d, a) for d, a, _ in DH]
    assert [names[f"m{i + 1}"] for i in range(6)] == MASS
    axes = "xyz"
    centre = [tuple(names.get(f"r{i + 1}{k}", 0) for k in axes) for i in range(6)]
    assert centre == [tuple(float(c) for c in row) for row in CENTRE]
    moments = [tuple(names[f"I{i + 1}{k}"] for k in axes) for i in range(1, 6)]
    assert moments == INERTIA[1:]
    assert (names["I1o"], names["I1"], names["I1o"]) == INERTIA[0]
    assert names["g"] == G


@pytest.mark.slow
def test_mass_matrix_and_forcing_are_kanes(module: Any, kane: Any) -> None:
    """M and F at 8 random states and torques, each to 1e-12 of its largest entry (they
    agree to ~1e-15: the two are sums of the same terms in different orders)."""
    for x, tau in _states(8):
        m_kane, f_kane = (np.asarray(v, dtype=float) for v in kane(x[:6], x[6:], tau))
        m_ours = module.mass_matrix(0.0, x, u=tau)
        f_ours = module.forcing(0.0, x, u=tau)
        np.testing.assert_allclose(m_ours, m_kane, rtol=0, atol=1e-12 * np.abs(m_kane).max())
        np.testing.assert_allclose(
            f_ours, f_kane.ravel(), rtol=0, atol=1e-12 * np.abs(f_kane).max()
        )


@pytest.mark.slow
def test_accelerations_are_kanes(module: Any, kane: Any) -> None:
    """q̈ from eomgen's rhs against Kane's M⁻¹F. M's condition number reaches ~1e5 at these
    states (the wrist's inertias are 1e-4 of the arm's), so two solves of equations that agree
    to ~1e-15 may differ by cond(M) times that, ~1e-10 of the largest acceleration."""
    for x, tau in _states(8):
        m_kane, f_kane = (np.asarray(v, dtype=float) for v in kane(x[:6], x[6:], tau))
        expected = np.linalg.solve(m_kane, f_kane.ravel())
        xdot = module.rhs(0.0, x, u=tau)
        np.testing.assert_array_equal(xdot[:6], x[6:])
        np.testing.assert_allclose(xdot[6:], expected, rtol=0, atol=1e-10 * np.abs(expected).max())


def test_link_1_placeholders_do_not_enter(equations: Equations) -> None:
    """Link 1's mass and its moments off its axis, which AKB did not give, are absent from M
    and F: its mass centre is on the fixed joint-1 axis."""
    placeholders = {p for p in equations.parameters if p.name in ("m1", "I1o")}
    assert len(placeholders) == 2
    used: set[sympy.Basic] = set(equations.forcing.free_symbols)
    for entry in equations.mass.values():
        used |= entry.free_symbols
    assert not placeholders & used
    assert {p.name for p in equations.parameters if p in used} >= {"m2", "I1", "I6z", "d4"}


def test_the_base_axis_momentum_is_an_output(equations: Equations) -> None:
    """q1 is cyclic (gravity is along joint 1's axis), so p_q1 is the output the file's runs
    check as conserved; it does not depend on q1."""
    assert "base_momentum" in equations.outputs
    q1 = equations.coordinates[0]
    assert q1 not in equations.outputs["base_momentum"].free_symbols
