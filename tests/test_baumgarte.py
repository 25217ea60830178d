"""Constraint drift of the multiplier form, with and without Baumgarte stabilisation,
on a non-steady motion of the rolling disc (Section 2.10)."""

from __future__ import annotations

import dataclasses
from pathlib import Path

import numpy as np
from conftest import REPO

from eomgen.api import load
from eomgen.check.runner import Checker
from eomgen.spec.schema import Source


def _drift(tmp_path: Path, gains: str) -> dict[str, float]:
    text = (
        (REPO / "systems" / "rolling_disc.yaml")
        .read_text()
        .replace("outputs:", gains + "outputs:", 1)
    )
    tmp_path.mkdir()
    path = tmp_path / "disc.yaml"
    path.write_text(text)
    system = load(path)
    eqs = system.derive("multipliers")
    run = system.spec.checks.runs[0]
    initial = dict(run.initial)  # the steady motion of case 2, with the roll rate kicked to 3 rad/s
    for key, value in {"phi_dot": "3", "y_dot": "3*R*sin(phi0)", "z_dot": "-3*R*cos(phi0)"}.items():
        initial[key] = Source(value, run.location)
    run = dataclasses.replace(run, initial=initial, t_end=5.0, samples=501, name="kicked")
    traj = Checker(system, eqs, tmp_path / "out").integrate(run)
    assert np.ptp(traj.x[:, eqs.coordinate_names.index("phi")]) > 0.05  # the disc really wobbles
    names = list(eqs.outputs)
    keys = ("position_contact", "residual_contact", "residual_roll_x", "residual_roll_y")
    return {k: float(np.max(np.abs(traj.y[:, names.index(k)]))) for k in keys}


def test_baumgarte_holds_the_holonomic_constraint_tighter(tmp_path: Path) -> None:
    plain = _drift(tmp_path / "plain", "")
    stabilised = _drift(tmp_path / "baumgarte", "baumgarte: {alpha: 20, beta: 20}\n")
    for drift in (plain, stabilised):  # bounded either way at rtol 1e-10 over 5 s
        assert max(drift.values()) < 1e-10, drift
    # without stabilisation f = z + R sin(phi) integrates the velocity error; with it, it decays
    assert stabilised["position_contact"] < plain["position_contact"] / 10
