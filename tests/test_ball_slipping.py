"""The slipping ball of Example 2.24 (systems/ball_slipping.yaml): its generalized forces are
the contact force (2.256) at P, and it approaches the rolling circle of Example 2.22 like 1/Cs."""

from __future__ import annotations

import dataclasses
import math
from itertools import pairwise
from pathlib import Path

import numpy as np
import sympy
from conftest import REPO

import eomgen
from eomgen.check.runner import Checker
from eomgen.spec.schema import Source

SYSTEM = REPO / "systems" / "ball_slipping.yaml"


def test_forces_are_the_contact_force_at_p() -> None:
    """Q_j = F . dv_P/dq_dot_j with v_P = r_G_dot + a omega x k, omega from (2.263) and
    F = -Cs (v_P - Omega x r_G)/D (2.255)-(2.256), D regularised by v0."""
    model = eomgen.load(SYSTEM).model
    p = {info.name: info.symbol for info in model.parameters}
    a, cs, omega, v0 = p["a"], p["Cs"], p["Omega"], p["v0"]
    x, y, psi, phi, _ = (c.q for c in model.coordinates)
    speeds = [c.speed for c in model.coordinates]
    xd, yd, psid, phid, thetad = speeds
    w = sympy.Matrix(
        [
            thetad * sympy.sin(phi) * sympy.sin(psi) + phid * sympy.cos(psi),
            phid * sympy.sin(psi) - thetad * sympy.sin(phi) * sympy.cos(psi),
            psid + thetad * sympy.cos(phi),
        ]
    )
    k = sympy.Matrix([0, 0, 1])
    r = sympy.Matrix([x, y, 0])
    r_dot = sympy.Matrix([xd, yd, 0])
    surface = (omega * k).cross(r)
    v_p = r_dot + a * w.cross(k)
    relative = r_dot - surface
    force = -cs * (v_p - surface) / sympy.sqrt(relative.dot(relative) + v0**2)
    for coordinate, q_force, speed in zip(model.coordinates, model.forces, speeds):
        expected = force.dot(v_p.diff(speed))
        assert sympy.simplify(q_force - expected) == 0, coordinate.name


def _max_off_circle(checker: Checker, cs: float, method: str) -> float:
    """Largest distance over 25 pi s from the rolling solution of Example 2.22."""
    level = checker.system.spec.checks.runs[0]
    run = dataclasses.replace(
        level,
        parameters={"Cs": Source(repr(cs), level.location)},
        method=method,
        expect=(),
        conserved=(),
        decreasing=(),
    )
    traj = checker.integrate(run)
    w = 0.4  # mu Omega/(1 + mu)
    x, y = traj.x[:, 0], traj.x[:, 1]
    off = np.hypot(x + 1.5 - 2.5 * np.cos(w * traj.t), y - 2.5 * np.sin(w * traj.t))
    return float(np.max(off))


def test_slipping_approaches_rolling_like_one_over_cs(tmp_path: Path) -> None:
    system = eomgen.load(SYSTEM)
    checker = Checker(system, system.derive(), tmp_path)
    # Cs = 10 is not stiff for DOP853 (9 s), and LSODA stops there at t = 18.9 on a
    # non-finite state
    stiffness = {10.0: "DOP853", 50.0: "LSODA", 200.0: "LSODA", 1000.0: "LSODA"}
    off = {cs: _max_off_circle(checker, cs, method) for cs, method in stiffness.items()}
    values = list(off.values())
    assert values == sorted(values, reverse=True)
    rates = [math.log(off[lo] / off[hi]) / math.log(hi / lo) for lo, hi in pairwise(off)]
    # measured 1.019, 1.004, 1.001: first order in 1/Cs, the second-order part fading
    assert all(abs(rate - 1) < 0.025 for rate in rates), rates
    assert abs(rates[-1] - 1) < 0.005, rates
