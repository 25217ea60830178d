"""Constraint drift of the multiplier form, with and without Baumgarte stabilisation, on the
kicked (non-steady) runs of systems/rolling_disc.yaml (Section 2.10), whose gain kb is a
parameter: the same emitted code runs both ways."""

from __future__ import annotations

from pathlib import Path

import numpy as np
from conftest import REPO

from eomgen.api import load
from eomgen.check.runner import Checker

KEYS = ("position_contact", "residual_contact", "residual_roll_x", "residual_roll_y")


def test_baumgarte_holds_the_holonomic_constraint_tighter(tmp_path: Path) -> None:
    system = load(REPO / "systems" / "rolling_disc.yaml")
    eqs = system.derive("multipliers")
    checker = Checker(system, eqs, tmp_path)
    runs = {run.name: run for run in system.spec.checks.runs}
    drift = {}
    for name in ("kicked wobble, no stabilisation", "kicked wobble, Baumgarte kb = 20"):
        traj = checker.integrate(runs[name])
        phi = traj.x[:, eqs.coordinate_names.index("phi")]
        assert np.ptp(phi) > 0.05  # the disc really wobbles
        names = list(eqs.outputs)
        drift[name] = {k: float(np.max(np.abs(traj.y[:, names.index(k)]))) for k in KEYS}
    plain, stabilised = drift.values()
    assert runs["kicked wobble, Baumgarte kb = 20"].parameters["kb"].text == "20"
    for values in (plain, stabilised):  # bounded either way at rtol 1e-10 over 5 s
        assert max(values.values()) < 1e-10, values
    # without stabilisation f = z + R sin(phi) integrates the velocity error; with it, it decays
    assert stabilised["position_contact"] < plain["position_contact"] / 10
