"""The conditions the analyses state instead of assuming: the input parity under which a
system is time-reversible (2.178)–(2.180), the parameter values where a constraint is
integrable (2.16)–(2.19) and where the energy (2.87) is conserved."""

from __future__ import annotations

from collections.abc import Callable
from pathlib import Path

import numpy as np
import pytest
import sympy
from conftest import REPO
from scipy.integrate import solve_ivp

from eomgen.analysis import reversibility as rev
from eomgen.analysis.conservation import conservation
from eomgen.analysis.integrability import classify, integrability
from eomgen.analysis.report import analyse
from eomgen.api import load
from eomgen.model import Model

OSCILLATOR = """\
name: s
parameters: {w: {value: 2.0}, F0: {value: 0.5}}
coordinates: [x]
kinetic: x_dot**2/2
potential: x**2/2
"""


def _system(tmp_path: Path, text: str) -> Model:
    path = tmp_path / "s.yaml"
    path.write_text(text)
    return load(path).model


# -- time reversal with inputs ---------------------------------------------------------------


@pytest.mark.parametrize(
    ("inputs", "force", "conditions"),
    [
        ("u: {channel: true}", "u", {"u": "even"}),  # a force: even under q̇ → −q̇
        ("u: {channel: true}", "-u*x_dot", {"u": "odd"}),  # a gain on the odd q̇
        ("u: {channel: true}", "u**2", {"u": "even or odd"}),
        ("u: {channel: true}", "u - u*x_dot", {"u": "zero"}),  # neither sign: only u ≡ 0
        ("u: {channel: true}\n  v: {channel: true}", "u - v*x_dot", {"u": "even", "v": "odd"}),
    ],
)
def test_free_input_channel_reversible_under_a_parity(
    tmp_path: Path, inputs: str, force: str, conditions: dict[str, str]
) -> None:
    model = _system(tmp_path, OSCILLATOR + f"inputs:\n  {inputs}\nforces:\n  x: {force}\n")
    result = rev.reversibility(model)
    assert result.reversible and result.mismatch == 0.0
    assert result.inputs == conditions and result.channels == tuple(conditions)
    assert not result.explicit_time


def test_input_that_only_reaches_an_output_is_free(tmp_path: Path) -> None:
    model = _system(tmp_path, OSCILLATOR + "inputs:\n  u: {channel: true}\noutputs:\n  p: u*x\n")
    result = rev.reversibility(model)
    assert result.reversible and result.inputs == {} and result.channels == ()
    assert result.outputs["p"] == "even"


def test_no_input_parity_makes_a_rheonomic_channel_reversible(tmp_path: Path) -> None:
    """In u cos(w t) + u x_dot the first term asks u → u and the second u → −u: reversible
    only for u ≡ 0 (the oscillator). With u − F0 x_dot no input makes it reversible."""
    inputs = "inputs:\n  u: {channel: true}\n"
    mixed = _system(tmp_path, OSCILLATOR + inputs + "forces:\n  x: u*cos(w*t) + u*x_dot\n")
    assert rev.reversibility(mixed).inputs == {"u": "zero"}
    damped = _system(tmp_path, OSCILLATOR + inputs + "forces:\n  x: u - F0*x_dot\n")
    result = rev.reversibility(damped)
    assert not result.reversible and result.inputs == {} and result.channels == ("u",)
    assert result.mismatch > 0.1


def _reversed_motion_mismatch(rhs: Callable[[float, np.ndarray], np.ndarray]) -> float:
    """|x(t) − R x(−t)| at t = 3 for x(0) = (0.4, 0.3), with R(x, v) = (x, −v): the second
    motion integrated forward from R x(0), the first backward from x(0)."""
    opts = {"method": "DOP853", "rtol": 1e-10, "atol": 1e-12}
    back = solve_ivp(rhs, (0, -3), [0.4, 0.3], **opts).y[:, -1]
    ahead = solve_ivp(rhs, (0, 3), [0.4, -0.3], **opts).y[:, -1]
    return float(np.max(np.abs(ahead - back * np.array([1.0, -1.0]))))


@pytest.mark.parametrize(
    ("gain", "want"), [(np.sin, True), (np.cos, False)], ids=["odd u", "even u"]
)
def test_odd_gain_condition_holds_on_the_motion(gain: Callable[[float], float], want: bool) -> None:
    """The definition behind 'odd': ẍ = −x − u(t) ẋ (the gain case above) integrated with
    u = sin t has R x(−t) as a solution; with u = cos t it has not."""

    def rhs(t: float, s: np.ndarray) -> np.ndarray:
        return np.array([s[1], -s[0] - gain(t) * s[1]])

    mismatch = _reversed_motion_mismatch(rhs)
    assert (mismatch < 1e-8) == want, mismatch


@pytest.mark.parametrize(("drive", "reversible"), [("cos", True), ("sin", False)])
def test_explicit_time_function_is_tested_at_minus_t(
    tmp_path: Path, drive: str, reversible: bool
) -> None:
    """ẍ = −x + F0 drive(w t) as an explicit input: f(x, −q̇, −t) = −DR f(x, q̇, t) holds
    for the even cos drive (reversal about t = 0) and not for sin."""
    text = OSCILLATOR + f"inputs:\n  d: {{expression: F0*{drive}(w*t)}}\nforces:\n  x: d\n"
    result = rev.reversibility(_system(tmp_path, text))
    assert result.explicit_time and result.channels == () and result.inputs == {}
    assert result.reversible == reversible
    assert (result.mismatch == 0.0) if reversible else (result.mismatch > 0.1)
    f0, w = 0.5, 2.0
    mismatch = _reversed_motion_mismatch(
        lambda t, s: np.array([s[1], -s[0] + f0 * getattr(np, drive)(w * t)])
    )
    assert (mismatch < 1e-8) == reversible, mismatch


def test_first_order_inputs_and_time_are_exact() -> None:
    """ẋ = u is reversible under x → x, t → −t for odd inputs; ẋ = sin t is (x = −cos t is
    even), ẋ = cos t is not."""
    x, t, u = sympy.symbols("x t u")
    driven = rev.first_order([x], [u], t, {}, [u])
    assert driven.exact and driven.reversible and driven.inputs == {"u": "odd"}
    assert not driven.explicit_time
    assert rev.first_order([x], [sympy.sin(t)], t, {}).reversible
    timed = rev.first_order([x], [sympy.cos(t)], t, {})
    assert timed.explicit_time and not timed.reversible


def test_first_order_file_with_a_channel(tmp_path: Path) -> None:
    text = "name: s\ncoordinates: [x, y]\ninputs:\n  u: {channel: true}\n"
    text += "first_order:\n  x: y\n  y: -x + u*y\nanalysis:\n  involution: {y: -y}\n"
    a = analyse(_system(tmp_path, text))
    assert a.involution is not None
    assert a.involution.reversible and a.involution.inputs == {"u": "odd"}
    assert not a.reversal.reversible and a.reversal.channels == ("u",)


def test_many_channels_search_one_sign_for_all(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    """Past MAX_CHANNELS only one sign for every channel is tried: u even and v odd is not
    among them, u and v both even is."""
    monkeypatch.setattr(rev, "MAX_CHANNELS", 1)
    inputs = "inputs:\n  u: {channel: true}\n  v: {channel: true}\n"
    both = _system(tmp_path, OSCILLATOR + inputs + "forces:\n  x: u + v\n")
    assert rev.reversibility(both).inputs == {"u": "even", "v": "even"}
    mixed = _system(tmp_path, OSCILLATOR + inputs + "forces:\n  x: u - v*x_dot\n")
    assert rev.reversibility(mixed).inputs == {"u": "zero", "v": "zero"}


# -- time reversal for general parameter values ---------------------------------------------


def test_turntable_constraint_is_not_invariant_unless_omega_vanishes() -> None:
    """From the file's rolling constraints A q̇ + b = 0 (2.241): at a state on them the
    reversed speeds give A(−q̇) + b = 2b with b = Ω(y, −x), so the reversed state leaves the
    constraints unless Ω = 0; the analysis finds Ω and only Ω."""
    model = load(REPO / "systems" / "ball_turntable.yaml").model
    omega, x, y = sympy.symbols("Omega x y")
    offsets = [c.offset for c in model.constraints.constraints]
    assert [sympy.expand(b - e) for b, e in zip(offsets, [omega * y, -omega * x])] == [0, 0]
    assert all(not b.has(*(c.speed for c in model.coordinates)) for b in offsets)
    result = rev.reversibility(model)
    assert not result.reversible and result.reversible_when == (omega,)


MAGNETIC = """name: s
parameters: {m: {value: 1.0}, k: {value: 3.0}, B: {value: 0.0}}
coordinates: [x, y]
kinetic: m/2*(x_dot**2 + y_dot**2) + B/2*(x*y_dot - y*x_dot)
potential: k/2*(x**2 + y**2)
"""


def test_magnetic_force_breaks_reversal_whatever_its_default(tmp_path: Path) -> None:
    """A charge in a field B: the Lorentz force B(ẏ, −ẋ) is odd in q̇, so the standard
    reversal fails for B ≠ 0 although the file's default is B = 0; k and m do not restore
    it."""
    model = _system(tmp_path, MAGNETIC)
    result = rev.reversibility(model)
    assert not result.reversible and result.mismatch > 0.1
    assert result.reversible_when == (sympy.Symbol("B"),) and result.held == ()
    assert load(tmp_path / "s.yaml", {"B": 0.0}).analyse().reversal.reversible


def test_no_single_parameter_restores_two_dampers(tmp_path: Path) -> None:
    """−c1 ẋ − c2 ẋ³ needs c1 = c2 = 0: zeroing one at a time finds no condition."""
    text = OSCILLATOR.replace("w: {value: 2.0}", "c1: {value: 0.3}, c2: {value: 0.1}")
    result = rev.reversibility(_system(tmp_path, text + "forces:\n  x: -c1*x_dot - c2*x_dot**3\n"))
    assert not result.reversible and result.reversible_when == ()


def test_first_order_condition_is_the_parameter_factor() -> None:
    """ẋ = y, ẏ = −x − c d y under y → −y: the residual (0, 2 c d y) vanishes where c = 0 or
    d = 0; with ẏ = −x − (c + d) y only c + d = 0 does."""
    x, y, t, c, d = sympy.symbols("x y t c d")
    product = rev.first_order([x, y], [y, -x - c * d * y], t, {y: -y})
    assert not product.reversible and product.exact and product.reversible_when == (c, d)
    summed = rev.first_order([x, y], [y, -x - (c + d) * y], t, {y: -y})
    assert summed.reversible_when == (c + d,)
    assert rev.first_order([x, y], [y, -c * x], t, {y: -y}).reversible


def test_parameter_samples_are_away_from_zero_and_the_defaults() -> None:
    rng = np.random.default_rng(0)
    values = rev.parameter_samples([0.0, 2.0, -0.5, 7.0], [False, False, False, True], rng, 200)
    ratio = values[:, :3] / np.array([1.0, 2.0, -0.5])
    assert np.all(((ratio >= 0.5) & (ratio <= 0.8)) | ((ratio >= 1.25) & (ratio <= 2.0)))
    assert np.all(values[:, 3] == 7.0)
    assert (ratio < 1).any(axis=0).all() and (ratio > 1).any(axis=0).all()


# -- integrability where parameters vanish ---------------------------------------------------

TWISTED = """\
name: twisted
parameters: {c: {value: 0.5}}
coordinates: [q1, q2, q3]
kinetic: (q1_dot**2 + q2_dot**2 + q3_dot**2)/2
constraints:
  twist: {nonholonomic: q3_dot - c*q1*q2_dot}
"""


def test_constraint_integrable_only_when_a_parameter_vanishes(tmp_path: Path) -> None:
    """dq3 − c q1 dq2: ω ∧ dω = −c dq1 ∧ dq2 ∧ dq3, not integrable for c ≠ 0 and
    integrable (dq3 = 0) when c = 0."""
    (result,) = integrability(_system(tmp_path, TWISTED))
    c = sympy.Symbol("c")
    assert result.verdict == "not integrable" and result.surfaces == ()
    assert result.condition == (-c,) and result.integrable_when == (c,)
    q = sympy.symbols("q1 q2 q3")
    lossless = classify(["twist"], [[0, 0, 1]], q)  # the same form with c = 0
    assert lossless.verdict == "integrable" and lossless.holonomic == q[2]


def test_parameter_factors_of_a_product() -> None:
    """c (a − b) q1 dq2 + dq3: integrable when c = 0 or a = b; the coordinate factor q1 is
    not shared, the constant −1 is not a condition."""
    q1, q2, q3, a, b, c = sympy.symbols("q1 q2 q3 a b c")
    result = classify(["w"], [[0, c * (a - b) * q1, 1]], [q1, q2, q3])
    assert result.verdict == "not integrable"
    assert set(result.integrable_when) == {c, a - b}


def test_sleigh_has_no_parameter_condition_and_disc_has_its_radius() -> None:
    """The skate's ω ∧ dω = −1 vanishes for no parameters; the vertical disc's −R sin ψ does
    when R = 0, besides its surfaces ψ = kπ."""
    sleigh = integrability(load(REPO / "systems" / "sleigh.yaml").model)
    assert [r.integrable_when for r in sleigh] == [()]
    disc = integrability(load(REPO / "systems" / "rolling_disc.yaml").model)
    radius = sympy.Symbol("R")
    assert all(r.integrable_when == (radius,) for r in disc if not r.declared_holonomic)


# -- energy conserved where parameters vanish ------------------------------------------------


def test_damped_pendulum_energy_conserved_when_c_vanishes() -> None:
    energy = conservation(load(REPO / "systems" / "damped_pendulum.yaml").model).energy
    c, w = sympy.symbols("c theta_dot")
    assert not energy.conserved and sympy.expand(energy.rate + c * w**2) == 0
    assert energy.conserved_when == (c,)


@pytest.mark.parametrize(
    ("name", "when"),
    [
        ("pendulum_driven_pivot", ("A", "w")),  # x_P = A sin(w t) at rest; m scales E too
        ("ball_turntable", ("Omega",)),  # the turntable at rest: b = 0
        ("ball_slipping", ("Cs",)),  # the slip force −Cs N/D does work
        ("transmission_line", ()),  # F q_dot[0]: the input channel F is not a parameter
        ("kepler", ()),  # conserved
    ],
)
def test_energy_parameter_conditions(name: str, when: tuple[str, ...]) -> None:
    energy = conservation(load(REPO / "systems" / f"{name}.yaml").model).energy
    assert energy.conserved_when == tuple(sympy.Symbol(s) for s in when)
