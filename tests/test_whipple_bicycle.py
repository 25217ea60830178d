"""The Whipple bicycle written with frames and wheels (systems/whipple_bicycle.yaml) against
the benchmark of Meijaard, Papadopoulos, Ruina and Schwab (2007, Proc. R. Soc. A 463).

eomgen forms the wheels' five constraints from the geometry (the rear wheel's height holds
by the choice of the rear contact as coordinates); upright straight running at forward speed
v is a steady motion of the emitted multiplier form whose contact forces carry the weight as
statics gives them. The linearisation of the minimal form (numeric elimination) about that
motion gives the paper's M q̈ + v C1 q̇ + (g K0 + v² K2) q = f in q = (φ, δ), f = (T_φ, T_δ):
with A and B of ẋ = A x + B u, M = B_qu⁻¹ (the φ̈, δ̈ rows and the torque columns), v C1 =
−M A_qq̇ and g K0 + v² K2 = −M A_qq, from the linearisations at v = 0 and v = 5 m/s. These
and the eigenvalues at 5 m/s are compared with the paper's printed 14 to 15 digits, and the
weave and capsize speeds with those the paper gives, found by `eomgen sweep`'s Sweeper.
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

import numpy as np
import pytest
from conftest import REPO

import eomgen
from eomgen.linear import Linearization, linearize
from eomgen.linear.sweep import Sweeper

BICYCLE = REPO / "systems" / "whipple_bicycle.yaml"
# the paper's Section 5 (its equation (A 24) and Table 2), as printed
PAPER_M = [[80.81722, 2.31941332208709], [2.31941332208709, 0.29784188199686]]
PAPER_C1 = [[0.0, 33.86641391492494], [-0.85035641456978, 1.68540397397560]]
PAPER_K0 = [[-80.95, -2.59951685249872], [-2.59951685249872, -0.80329488458618]]
PAPER_K2 = [[0.0, 76.59734589573222], [0.0, 2.65431523794604]]
PAPER_EIGENVALUES_5 = [-14.07838969279822, -0.32286642900409]
PAPER_WEAVE = -0.77534188219585 + 4.46486771378823j
WEAVE_SPEED, CAPSIZE_SPEED = 4.29238253634111, 6.02426201538837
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


@pytest.fixture(scope="module")
def linear() -> tuple[Any, dict[float, Linearization], float]:
    system = eomgen.load(BICYCLE)
    eqs = system.derive("minimal")
    assert eqs.first_block == 5  # the dependent speeds are solved in the code
    p = np.array(eqs.parameter_defaults, dtype=float)
    names = [s.name for s in eqs.parameters]
    result = {}
    for v in (0.0, 5.0):
        x = np.zeros(eqs.nx)
        x[eqs.state_names.index("thR_dot")] = -v / p[names.index("rR")]
        result[v] = linearize(eqs, x, p, np.zeros(2))
    return eqs, result, float(p[names.index("g")])


def _lean_steer(eqs: Any, lin: Linearization) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """M, C(v) and K(v) of M q̈ + C q̇ + K q = f (module docstring)."""
    rows = [eqs.state_names.index(n) for n in ("phi_dot", "delta_dot")]
    q = [eqs.state_names.index(n) for n in ("phi", "delta")]
    mass = np.linalg.inv(lin.b[np.ix_(rows, [0, 1])])
    return mass, -mass @ lin.a[np.ix_(rows, rows)], -mass @ lin.a[np.ix_(rows, q)]


def test_the_linear_model_is_the_papers(linear: tuple[Any, dict, float]) -> None:
    eqs, lins, g = linear
    assert eqs.channels[0].name == "T_phi" and eqs.channels[1].name == "T_delta"
    m0, c0, k0 = _lean_steer(eqs, lins[0.0])
    m5, c5, k5 = _lean_steer(eqs, lins[5.0])
    np.testing.assert_allclose(m0, m5, rtol=1e-13)  # M does not depend on the speed
    np.testing.assert_allclose(c0, 0.0, atol=1e-13)  # nor does anything at rest move
    k_0 = k0 / g
    for got, want in ((m5, PAPER_M), (c5 / 5, PAPER_C1), (k_0, PAPER_K0)):
        np.testing.assert_allclose(got, want, rtol=1e-12, atol=1e-12)
    np.testing.assert_allclose((k5 - g * k_0) / 25, PAPER_K2, rtol=1e-12, atol=1e-12)


def test_the_eigenvalues_at_5_m_s_are_the_papers(linear: tuple[Any, dict, float]) -> None:
    """Four eigenvalues of the lean and steer motion; the other seven states (the contact
    point, yaw, the wheel angles, the pitch the front contact holds, and the forward speed)
    are split off with λ = 0 exactly."""
    _, lins, _ = linear
    lin = lins[5.0]
    decoupled = {name for name, _ in lin.decoupled}
    assert decoupled == {"x", "y", "psi", "theta", "thR", "thF", "thR_dot"}
    values = lin.eigenvalues
    moving = values[values != 0]
    assert moving.size == 4
    real = np.sort(moving[moving.imag == 0].real)
    np.testing.assert_allclose(real, PAPER_EIGENVALUES_5, rtol=1e-12)
    weave = moving[moving.imag > 0]
    assert weave.size == 1 and abs(weave[0] - PAPER_WEAVE) < 1e-12 * abs(PAPER_WEAVE)
    assert np.conj(weave[0]) in moving


def test_the_sweep_finds_the_weave_and_capsize_speeds() -> None:
    """Stable between the weave speed (a complex pair crosses) and the capsize speed (a
    real eigenvalue crosses), as Table 2 of the paper gives them."""
    system = eomgen.load(BICYCLE)
    sweep = Sweeper(system, system.derive("minimal"), "v", {}, {}).run(0.0, 10.0, 21)
    assert sweep.boundaries == pytest.approx((WEAVE_SPEED, CAPSIZE_SPEED), rel=1e-10)
    stable = sweep.values[~sweep.unstable]
    assert stable.min() > WEAVE_SPEED and stable.max() < CAPSIZE_SPEED
