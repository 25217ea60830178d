"""Issue 11: `eomgen linearize --json` and `eomgen sweep --json` reproduce the Python API's
numbers bit for bit; --at holds a pendulum with its input channel (eigenvalues against the
closed form); the default point of a spherical pendulum, singular at both equilibria, ends in
a located error."""

from __future__ import annotations

import json
import math
from pathlib import Path
from typing import Any

import numpy as np
import pytest
from conftest import REPO

import eomgen
from eomgen.cli import main
from eomgen.linear import (
    base_form,
    default_point,
    eigenvalues,
    linear_result,
    linearize_point,
    operating_point,
    parameter_values,
    require_steady,
)
from eomgen.linear.sweep import Sweeper

SYSTEMS = REPO / "systems"
HELD = REPO / "tests" / "linear_systems" / "held_pendulum.yaml"
SPHERICAL = REPO / "tests" / "linear_systems" / "spherical_pendulum.yaml"
DISC_STRAIGHT = ["--at", "phi=pi/2", "--at", "z=-R", "--at", "theta_dot=theta0_dot"]
HOLD = ["--at", "theta=0.5", "--at", "tau=m*g*l*sin(0.5)"]


def _json(args: list[str], capsys: pytest.CaptureFixture[str]) -> Any:
    assert main(args) == 0
    return json.loads(capsys.readouterr().out)


def _error(args: list[str], capsys: pytest.CaptureFixture[str]) -> str:
    """The error line of a refused command (exit 2, one error line, then a hint)."""
    assert main(args) == 2
    lines = capsys.readouterr().err.splitlines()
    assert len(lines) == 2 and lines[1].startswith("  hint: "), lines
    return "\n".join(lines)


def _bits(values: Any, like: np.ndarray) -> bytes:
    """The bytes of `values` as doubles shaped like `like`: equal bytes are the same doubles,
    down to the sign of a zero."""
    return np.asarray(values, dtype=np.float64).reshape(like.shape).tobytes()


def _same(entry: dict[str, Any], eqs: eomgen.Equations, point: Any, lin: Any) -> None:
    """A JSON entry holds exactly the numbers of the Python API, bit for bit."""
    for key in ("A", "B", "C", "D"):
        expected = getattr(lin, key.lower())
        assert _bits(entry[key], expected) == expected.tobytes(), key
    values = eigenvalues(lin.a)
    assert _bits([e["re"] for e in entry["eigenvalues"]], values.real) == values.real.tobytes()
    assert _bits([e["im"] for e in entry["eigenvalues"]], values.imag) == values.imag.tobytes()
    state = entry["operating_point"]["state"]
    assert list(state) == list(eqs.state_names)
    assert _bits(list(state.values()), point.state) == point.state.tobytes()
    assert _bits(list(entry["parameters"].values()), point.parameters) == point.parameters.tobytes()
    assert list(entry["parameters"]) == [s.name for s in eqs.parameters]


@pytest.mark.parametrize(
    ("name", "at"),
    [("sleigh", {"u": "2"}), ("rolling_disc", {}), ("n_link_pendulum", {})],
)
def test_json_reproduces_the_python_api_bit_for_bit(
    name: str, at: dict[str, str], capsys: pytest.CaptureFixture[str]
) -> None:
    path = SYSTEMS / f"{name}.yaml"
    args = [x for k, v in at.items() for x in ("--at", f"{k}={v}")]
    doc = _json(["linearize", str(path), "--json", *args], capsys)
    system = eomgen.load(path)
    eqs = system.derive(base_form(system))
    if at:
        point = operating_point(system, eqs, at, parameter_values(system, {}))
        require_steady(eqs, point)
    else:
        point = default_point(system, eqs, {})
    lin = linearize_point(system, eqs, point)
    assert (doc["system"], doc["form"], doc["format"]) == (name, eqs.form, 1)
    _same(doc, eqs, point, lin)
    assert doc["state_names"] == list(eqs.state_names)
    assert doc["output_names"] == list(lin.output_names)
    assert doc["stability"]["verdict"] in ("unstable", "asymptotically stable", "marginal")


def test_json_verdicts_of_the_sleigh_and_the_disc(capsys: pytest.CaptureFixture[str]) -> None:
    """The sleigh about u = 2 has u̇ = 0 and ω decaying (marginal: the zero of u, x, y, ψ);
    the disc of Table 2.1 case 2 has the roll mode ±110.435i."""
    sleigh = _json(["linearize", str(SYSTEMS / "sleigh.yaml"), "--json", "--at", "u=2"], capsys)
    assert sleigh["stability"]["verdict"] == "marginal"
    assert min(e["re"] for e in sleigh["eigenvalues"]) == pytest.approx(-1.81818181818, rel=1e-10)
    disc = _json(["linearize", str(SYSTEMS / "rolling_disc.yaml"), "--json"], capsys)
    assert max(e["im"] for e in disc["eigenvalues"]) == pytest.approx(110.435, abs=5e-4)
    assert disc["operating_point"]["steady"] is True


def test_json_to_a_file_is_the_printed_document(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    args = ["linearize", str(SYSTEMS / "sleigh.yaml"), "--json", "--at", "u=2"]
    assert main(args) == 0
    printed = capsys.readouterr().out
    target = tmp_path / "sleigh.json"
    assert main([*args, "-o", str(target)]) == 0
    assert target.read_text(encoding="utf-8") == printed
    assert sorted(p.name for p in tmp_path.iterdir()) == ["sleigh.json"]  # no temporary left


def test_sweep_json_steps_and_boundary_match_the_sweeper(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    """The disc running straight: unstable below Routh's sqrt(g/(3R)), stable above."""
    path = SYSTEMS / "rolling_disc.yaml"
    target = tmp_path / "sweep.json"
    args = ["sweep", str(path), *DISC_STRAIGHT, "--param", "theta0_dot"]
    assert (
        main([*args, "--from", "5", "--to", "20", "--steps", "4", "--json", "-o", str(target)]) == 0
    )
    doc = json.loads(target.read_text(encoding="utf-8"))
    system = eomgen.load(path)
    eqs = system.derive(base_form(system))
    at = {"phi": "pi/2", "z": "-R", "theta_dot": "theta0_dot"}
    sweeper = Sweeper(system, eqs, "theta0_dot", at, {})
    sweep = sweeper.run(5.0, 20.0, 4)
    assert doc["parameter"] == "theta0_dot" and len(doc["steps"]) == 4
    for entry, value in zip(doc["steps"], sweep.values):
        assert entry["value"] == value
        point, lin = sweeper.linearization(value)
        _same(entry, eqs, point, lin)
    verdicts = [entry["stability"]["verdict"] for entry in doc["steps"]]
    assert verdicts == ["unstable", "unstable", "marginal", "marginal"]
    (boundary,) = doc["boundaries"]
    assert boundary["value"] == sweep.boundaries[0]
    assert boundary["between"] == [10.0, 15.0] and boundary["becomes"] == "stable"
    g, radius = 9.81, 0.025
    assert boundary["value"] == pytest.approx(math.sqrt(g / (3 * radius)), rel=1e-9)


def test_sweep_without_json_writes_its_table(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    target = tmp_path / "table.txt"
    args = ["sweep", str(HELD), "--at", "theta=th", "--at", "tau=m*g*l*sin(th)", "--param", "th"]
    assert main([*args, "--from", "0", "--to", "3", "--steps", "4", "-o", str(target)]) == 0
    assert "stability boundary: th = 1.570796327" in target.read_text(encoding="utf-8")


# -- a pendulum held by its input channel --------------------------------------------------------


@pytest.mark.parametrize("c", [0.0, 0.3])
def test_held_pendulum_linearises_at_its_holding_torque(
    c: float, capsys: pytest.CaptureFixture[str]
) -> None:
    """m l² δθ̈ = −m g l cos(0.5) δθ − c δθ̇: λ = −c/(2ml²) ± i√(g cos(0.5)/l − (c/(2ml²))²);
    B = [0, 1/(m l²)] and D[loss] = 2 ρ τ₀, the output's derivative at the held input."""
    doc = _json(["linearize", str(HELD), "--json", *HOLD, "--set", f"c={c}"], capsys)
    m, length, g, rho = 1.5, 0.8, 9.81, 0.25
    tau0 = m * g * length * math.sin(0.5)
    assert doc["operating_point"]["inputs"] == {"tau": pytest.approx(tau0, rel=1e-15)}
    decay = c / (2 * m * length**2)
    omega = math.sqrt(g / length * math.cos(0.5) - decay**2)
    values = np.array([complex(e["re"], e["im"]) for e in doc["eigenvalues"]])
    expected = np.array([complex(-decay, -omega), complex(-decay, omega)])
    assert np.max(np.abs(values - expected)) < 1e-10  # both in the order of eigenvalues()
    assert np.array(doc["B"]) == pytest.approx(np.array([[0.0], [1 / (m * length**2)]]), rel=1e-14)
    assert doc["output_names"] == ["energy", "loss"]
    assert doc["D"][1][0] == pytest.approx(2 * rho * tau0, rel=1e-14)
    assert doc["stability"]["verdict"] == ("marginal" if c == 0 else "asymptotically stable")


def test_held_pendulum_report_lists_the_input(capsys: pytest.CaptureFixture[str]) -> None:
    assert main(["linearize", str(HELD), *HOLD]) == 0
    out = capsys.readouterr().out
    assert "Inputs: tau = 5.6438." in out and "| +3.28045i |" in out


def test_a_torque_that_does_not_hold_the_pendulum_is_refused_with_the_residual(
    capsys: pytest.CaptureFixture[str],
) -> None:
    """τ = 4 at θ = 0.5 leaves θ̈ = (4 − m g l sin 0.5)/(m l²); the hint gives τ₀."""
    err = _error(["linearize", str(HELD), "--at", "theta=0.5", "--at", "tau=4"], capsys)
    m, length, g = 1.5, 0.8, 9.81
    residual = (4 - m * g * length * math.sin(0.5)) / (m * length**2)
    assert err.startswith("command line:1:5: error: cannot linearise held_pendulum about this ")
    assert f"with tau = 4: theta_dot' = {residual:.6g} at the operating point: not an " in err
    hint = err.split("--at tau=")[1]
    assert float(hint) == pytest.approx(m * g * length * math.sin(0.5), rel=1e-14)


def test_the_sweep_holds_the_pendulum_at_every_step(capsys: pytest.CaptureFixture[str]) -> None:
    """Held at th by m g l sin(th): marginal below π/2, unstable above."""
    args = ["sweep", str(HELD), "--at", "theta=th", "--at", "tau=m*g*l*sin(th)", "--param", "th"]
    doc = _json([*args, "--from", "0", "--to", "3", "--steps", "4", "--json"], capsys)
    for entry in doc["steps"]:
        th = entry["value"]
        assert entry["operating_point"]["inputs"]["tau"] == pytest.approx(
            1.5 * 9.81 * 0.8 * math.sin(th), rel=1e-14, abs=1e-15
        )
        square = 9.81 / 0.8 * math.cos(th)  # λ² = −(g/l) cos th
        for e in entry["eigenvalues"]:
            assert abs(complex(e["re"], e["im"]) ** 2 + square) < 1e-10
    assert doc["boundaries"][0]["value"] == pytest.approx(math.pi / 2, abs=1e-9)
    assert doc["boundaries"][0]["becomes"] == "unstable"


def test_an_explicit_input_is_fixed_by_the_file(capsys: pytest.CaptureFixture[str]) -> None:
    err = _error(
        ["linearize", str(SYSTEMS / "pendulum_driven_pivot.yaml"), "--at", "xP=0.1"], capsys
    )
    assert err.startswith("command line:1:4: error: 'xP' is fixed by the explicit input 'xP'")
    assert "xP = A*sin(t*w) at every time" in err and "{channel: true}" in err


# -- the spherical pendulum: M = m l² diag(1, sin²θ) is singular at both equilibria ---------


def test_spherical_pendulum_default_point_is_a_located_error(
    capsys: pytest.CaptureFixture[str],
) -> None:
    err = _error(["linearize", str(SPHERICAL)], capsys)
    where, message = err.split(": error: ", 1)
    assert where.endswith("linear_systems/spherical_pendulum.yaml:1:7")
    assert message.startswith("spherical_pendulum: no candidate operating point")
    assert "tried rest: the mass matrix is singular there" in err
    err = _error(["linearize", str(SPHERICAL), "--at", "theta=0"], capsys)
    assert "the mass matrix is singular there" in err and "is regular" in err
    sweep = ["sweep", str(SPHERICAL), "--param", "g", "--from", "1", "--to", "2", "--steps", "2"]
    assert "tried rest (g = 1): the mass matrix is singular there" in _error(sweep, capsys)


def test_spherical_pendulum_conical_motion(capsys: pytest.CaptureFixture[str]) -> None:
    """About the cone θ₀ = 1, φ̇₀² = g/(l cos θ₀): λ = 0, 0 (φ and p_φ) and
    ±i√(g (1 + 3 cos²θ₀)/(l cos θ₀))."""
    cone = ["--at", "theta=1", "--at", "phi_dot=sqrt(g/(l*cos(1)))"]
    doc = _json(["linearize", str(SPHERICAL), "--json", *cone], capsys)
    omega = math.sqrt(9.81 * (1 + 3 * math.cos(1) ** 2) / math.cos(1))
    values = np.array([complex(e["re"], e["im"]) for e in doc["eigenvalues"]])
    assert np.max(np.abs(values - np.array([-1j * omega, 0, 0, 1j * omega]))) < 1e-10


# -- what JSON cannot hold, and options that do not go together ---------------------------------


def test_a_non_finite_entry_is_refused_at_its_output(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    """d sqrt(x²)/dx = x/|x| is NaN at x = 0: no JSON, no file, an error at the output."""
    source = tmp_path / "kinked.yaml"
    source.write_text(
        "name: kinked\nparameters: {m: 1, k: 4}\ncoordinates: [x]\n"
        "kinetic: m/2*x_dot**2\npotential: k/2*x**2\noutputs:\n  stretch: sqrt(x**2)\n",
        encoding="utf-8",
    )
    target = tmp_path / "out.json"
    err = _error(["linearize", str(source), "--json", "-o", str(target)], capsys)
    assert err.startswith(f"{source}:7:12: error: ∂stretch/∂x is nan at the operating point")
    assert "C[1][0]" in err and not target.exists()


def test_json_and_matrices_exclude_each_other(capsys: pytest.CaptureFixture[str]) -> None:
    with pytest.raises(SystemExit) as info:
        main(["linearize", str(HELD), "--json", "--matrices"])
    assert info.value.code == 2
    assert "not allowed with argument" in capsys.readouterr().err


def test_first_order_fixed_points_as_json(capsys: pytest.CaptureFixture[str]) -> None:
    """Example 2.18: an attractor, two saddles and a repeller at (±π/2, ±π/2)."""
    path = SYSTEMS / "first_order" / "example_2_18.yaml"
    doc = _json(["linearize", str(path), "--json"], capsys)
    assert doc["form"] == "first_order"
    verdicts = [p["stability"]["verdict"] for p in doc["fixed_points"]]
    assert verdicts == ["asymptotically stable", "unstable", "unstable", "unstable"]
    first = doc["fixed_points"][0]
    assert first["state"] == {"x": -math.pi / 2, "y": -math.pi / 2}
    assert [e["re"] for e in first["eigenvalues"]] == pytest.approx([-3.0, -1.0], abs=1e-12)


def test_a_swept_symbol_may_not_be_a_let_helper(capsys: pytest.CaptureFixture[str]) -> None:
    """The sleigh's checks.let defines U: sweeping --param U would read that helper in --at
    (every step the same eigenvalues), so it is refused at the helper's location."""
    argv = ["sweep", str(REPO / "systems" / "sleigh.yaml"), "--param", "U", "--at", "u=U"]
    assert main([*argv, "--from", "-2", "--to", "2", "--steps", "5"]) == 2
    err = capsys.readouterr().err
    assert "sleigh.yaml:" in err and "is a checks.let helper of sleigh" in err


SPINNING = REPO / "tests" / "linear_systems" / "spinning_frame.yaml"


def test_a_steady_motion_whose_a_turns_gets_no_verdict(capsys: pytest.CaptureFixture[str]) -> None:
    """A mass on an isotropic spring (k/m = 4), its speeds in the axes of a wheel spinning at
    w0: the mass at rest is a steady motion, but A depends on the spin angle theta, which
    turns. The eigenvalues of A at one instant are printed; no verdict is drawn from them."""
    assert main(["linearize", str(SPINNING), "--at", "w=w0"]) == 0
    report = capsys.readouterr().out
    assert "Verdict: none: A changes along this steady motion (it depends on theta" in report
    assert main(["linearize", str(SPINNING), "--at", "w=w0", "--json"]) == 0
    document = json.loads(capsys.readouterr().out)
    stability = document["stability"]
    assert stability["verdict"] is None and stability["varies_with"] == ["theta"]
    argv = ["sweep", str(SPINNING), "--param", "w0", "--at", "w=w0"]
    assert main([*argv, "--from", "1", "--to", "2", "--steps", "3"]) == 2
    assert "A changes along this steady motion" in capsys.readouterr().err


def test_the_same_system_in_inertial_speeds_keeps_its_verdict(tmp_path: Path) -> None:
    """Without the quasi-velocities (speeds x_dot, y_dot) A is constant along the spin, and
    the verdict stands: marginal, with the oscillator's ±2i and the free spin's zeros."""
    text = SPINNING.read_text(encoding="utf-8")
    plain = text.split("quasi_velocities:")[0] + "constraints:\n  plane: {holonomic: z}\n"
    path = tmp_path / "inertial.yaml"
    path.write_text(plain, encoding="utf-8")
    system = eomgen.load(path)
    lin = linear_result(system, {"theta_dot": "w0"})[2]
    assert lin.varies_with == ()
    values = np.sort_complex(lin.eigenvalues)
    assert np.allclose(sorted(abs(values.imag))[-2:], [2.0, 2.0], rtol=0, atol=1e-12)
    assert np.max(np.abs(values.real)) < 1e-12
