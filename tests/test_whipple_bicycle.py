"""The Whipple bicycle written with frames and wheels (systems/whipple_bicycle.yaml).

What holds today: eomgen forms the wheels' five constraints from the geometry (the rear
wheel's height holds by the choice of the rear contact as coordinates), the front wheel
touches the ground in the reference configuration at any speed, and upright straight running
at forward speed v is a steady motion of the emitted multiplier form whose contact forces
carry the weight as statics gives them. The benchmark comparison of Meijaard, Papadopoulos,
Ruina and Schwab (2007) needs the minimal form's linearisation, which is not yet fast
enough to run here (docs/bodies.md, "The Whipple bicycle").
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

import numpy as np
import pytest
from conftest import REPO

import eomgen

BICYCLE = REPO / "systems" / "whipple_bicycle.yaml"
pytestmark = pytest.mark.slow  # the multiplier form derives and emits in about 10 s


@pytest.fixture(scope="module")
def bicycle(tmp_path_factory: pytest.TempPathFactory) -> tuple[Any, Any, dict[str, float]]:
    system = eomgen.load(BICYCLE)
    eqs = system.derive("multipliers")
    out: Path = tmp_path_factory.mktemp("bicycle")
    module = eomgen.load_module(eomgen.generate(eqs, "numpy", out)[0])
    values = {p.symbol.name: float(p.default) for p in system.model.parameters}
    return system, module, values


def test_the_wheels_give_five_constraints(bicycle: tuple[Any, Any, dict[str, float]]) -> None:
    system, _, _ = bicycle
    cons = system.model.constraints.constraints
    assert [(c.name, c.kind) for c in cons] == [
        ("rear_roll_x", "nonholonomic"),
        ("rear_roll_y", "nonholonomic"),
        ("front_contact", "holonomic"),
        ("front_roll_x", "nonholonomic"),
        ("front_roll_y", "nonholonomic"),
    ]
    assert "rear_force_z" not in system.model.outputs  # h ≡ 0: no normal-force multiplier


def test_upright_straight_running_is_steady_and_the_wheels_carry_the_weight(
    bicycle: tuple[Any, Any, dict[str, float]],
) -> None:
    """At v = 5 m/s upright: every acceleration vanishes, the contact forces have no
    horizontal part, and the normal forces are the statics of a beam on two supports: the
    front wheel carries Σ m_i x_i / w of the weight (x_i the mass centres ahead of the rear
    contact), the rear wheel the rest."""
    _, module, p = bicycle
    names = list(module.STATE_NAMES)
    x = np.zeros(len(names))
    x[names.index("thR_dot")] = -5.0 / p["rR"]
    # the front wheel turns at its own rate: ẋ = v and the front no-slip rows fix thF_dot
    x[names.index("x_dot")] = 5.0
    x[names.index("thF_dot")] = -5.0 / p["rF"]
    rates = module.rhs(0.0, x)
    np.testing.assert_allclose(rates[len(names) // 2 :], 0.0, atol=1e-12)
    out = dict(zip(module.OUTPUT_NAMES, module.outputs(0.0, x)))
    for name in ("rear_force_x", "rear_force_y", "front_force_x", "front_force_y"):
        assert abs(out[name]) < 1e-10, (name, out[name])
    for name in ("residual_rear_roll_x", "residual_front_roll_x", "residual_front_contact"):
        assert abs(out[name]) < 1e-12, (name, out[name])
    ahead = {"mR": 0.0, "mB": p["xB"], "mH": p["xH"], "mF": p["w"]}  # of the rear contact
    front = p["g"] * sum(p[m] * at for m, at in ahead.items()) / p["w"]
    np.testing.assert_allclose(out["front_force_z"], -front, rtol=1e-12)  # z down: it pushes up
    np.testing.assert_allclose(out["speed"], 5.0, rtol=1e-14)
