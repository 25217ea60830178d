"""Wheels rolling on the ground (docs/bodies.md, "Wheels"): eomgen forms the contact point,
the no-slip and height constraints and the contact force from the geometry.

The rolling disc of Section 2.10 written with a wheel (systems/rolling_disc_frames.yaml) must
give the constraints the seed writes by hand, (2.265)–(2.267), symbolically, and the motion
and contact force of systems/rolling_disc.yaml numerically. A tilted wheel in a sequence the
seed does not treat is checked against the contact point found by brute force on its rim.
Mistakes are one located line with nothing written.
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

import numpy as np
import pytest
import sympy
from conftest import REPO, WHEEL_DISC

import eomgen
from eomgen.cli import main

SYSTEMS = REPO / "systems"


def _module(path: Path, form: str, tmp: Path) -> Any:
    eqs = eomgen.load(path).derive(form)
    return eomgen.load_module(eomgen.generate(eqs, "numpy", tmp)[0])


def test_the_disc_as_a_wheel_has_the_seeds_constraints() -> None:
    """Rows and offsets of (2.265)–(2.267) as rolling_disc.yaml writes them, exactly."""
    hand = eomgen.load(SYSTEMS / "rolling_disc.yaml").model.constraints.constraints
    wheel = eomgen.load(SYSTEMS / "rolling_disc_frames.yaml").model.constraints.constraints
    assert [c.name for c in wheel] == ["disc_contact", "disc_roll_x", "disc_roll_y"]
    assert [c.kind for c in wheel] == [c.kind for c in hand]
    for mine, theirs in zip(wheel, hand):
        assert all(sympy.expand(a - b) == 0 for a, b in zip(mine.row, theirs.row)), mine.name
        assert sympy.expand(mine.offset - theirs.offset) == 0
    assert sympy.expand(wheel[0].position - hand[0].position) == 0


@pytest.mark.parametrize("form", ["multipliers", "minimal"])
def test_the_disc_as_a_wheel_moves_and_pushes_as_the_hand_written_disc(
    tmp_path: Path, form: str
) -> None:
    wheel = _module(SYSTEMS / "rolling_disc_frames.yaml", form, tmp_path / "w")
    hand = _module(SYSTEMS / "rolling_disc.yaml", form, tmp_path / "h")
    size = len(hand.STATE_NAMES)
    rng = np.random.default_rng(3)
    for _ in range(6):
        x = rng.uniform(-1.2, 1.2, size)
        x[4] = rng.uniform(0.3, 2.8)  # roll angle phi in (0, pi): the disc stands on its rim
        np.testing.assert_allclose(wheel.rhs(0.0, x), hand.rhs(0.0, x), rtol=1e-12, atol=1e-12)
        mine, theirs = wheel.outputs(0.0, x), hand.outputs(0.0, x)
        for axis in "xyz":
            k_w = wheel.OUTPUT_NAMES.index(f"disc_force_{axis}")
            k_h = hand.OUTPUT_NAMES.index(f"F_{axis}")
            np.testing.assert_allclose(mine[k_w], theirs[k_h], rtol=1e-11, atol=1e-12)


TILTED = """\
name: tilted_wheel
parameters: {m: 1.3, R: 0.4, b: 0.3, g: 9.81}
coordinates: [x, y, z, psi, phi, beta, theta]
gravity: [0, 0, -g]
frames:
  hub: {parent: world, rotation: {sequence: zyx, angles: [psi, phi, beta]}, origin: [x, y, z]}
  rim: {parent: hub, rotation: {axis: x, angle: theta}}
bodies:
  rim: {frame: rim, mass: m, inertia: [m*R**2/2, m*R**2/4, m*R**2/4]}
wheels:
  w: {frame: rim, axle: x, radius: R}
"""


def _rotation(axis: str, angle: float) -> np.ndarray:
    c, s = np.cos(angle), np.sin(angle)
    k = "xyz".index(axis)
    i, j = (k + 1) % 3, (k + 2) % 3  # (2.156)-(2.158): a right-handed turn about e_k
    r = np.eye(3)
    r[i, i], r[i, j], r[j, i], r[j, j] = c, -s, s, c
    return r


def test_a_tilted_wheel_touches_the_ground_at_its_lowest_rim_point() -> None:
    """z up (gravity −z): the contact is the rim point of least height. Found by brute force
    over 2·10⁵ rim angles and refined by the parabola through the best three, its height
    must equal the constraint's, and the velocity of that rim point (central differences of
    the rotation) the no-slip rows' values."""
    model = eomgen.loads(TILTED).model
    cons = {c.name: c for c in model.constraints.constraints}
    assert set(cons) == {"w_contact", "w_roll_x", "w_roll_y"}
    q = [c.q for c in model.coordinates]
    qd = [c.speed for c in model.coordinates]
    rng = np.random.default_rng(8)
    for _ in range(4):
        state = rng.uniform(-0.9, 0.9, 7)
        rates = rng.uniform(-2, 2, 7)
        values = {**dict(zip(q, state)), **dict(zip(qd, rates)), sympy.Symbol("R"): 0.4}
        rot = _rotation("z", state[3]) @ _rotation("y", state[4]) @ _rotation("x", state[5])
        spin = rot @ _rotation("x", state[6])
        angles = np.linspace(0, 2 * np.pi, 200_001)
        rim = 0.4 * (np.outer(spin[:, 1], np.cos(angles)) + np.outer(spin[:, 2], np.sin(angles)))
        k = int(np.argmin(rim[2]))
        low = rim[2, k - 1 : k + 2]
        drop = (low[0] - low[2]) ** 2 / (8 * (low[0] - 2 * low[1] + low[2]))
        lowest = state[2] + low[1] - drop
        height = float(cons["w_contact"].position.xreplace(values))
        assert abs(height - (-lowest)) < 1e-11, (height, lowest)  # h = n·C + R s, n = −e_z
        # the rim point's velocity v_C + ω × (P − C) from finite rotation rates
        shift = (low[0] - low[2]) / (2 * (low[0] - 2 * low[1] + low[2]))  # vertex, in steps
        at = angles[k] + shift * (angles[1] - angles[0])
        offset = 0.4 * (spin[:, 1] * np.cos(at) + spin[:, 2] * np.sin(at))
        step = 1e-6
        moved = (
            _rotation("z", state[3] + step * rates[3])
            @ _rotation("y", state[4] + step * rates[4])
            @ _rotation("x", state[5] + step * rates[5])
            @ _rotation("x", state[6] + step * rates[6])
        )
        back = (
            _rotation("z", state[3] - step * rates[3])
            @ _rotation("y", state[4] - step * rates[4])
            @ _rotation("x", state[5] - step * rates[5])
            @ _rotation("x", state[6] - step * rates[6])
        )
        body = spin.T @ offset
        velocity = rates[:3] + (moved - back) @ body / (2 * step)
        for axis, component in (("x", 0), ("y", 1)):
            row = cons[f"w_roll_{axis}"].velocity_residual(qd)
            value = float(row.xreplace(values))
            assert abs(value - velocity[component]) < 1e-8, (axis, value, velocity)


def test_a_wheel_placed_at_its_contact_has_no_height_constraint() -> None:
    """Coordinates of the contact point (x, y) put the centre at height R by construction:
    h ≡ 0, so only the two no-slip rows are formed (and no normal-force output)."""
    text = """\
name: contact_coordinates
parameters: {m: 1.0, R: 0.3, g: 9.81}
coordinates: [x, y, psi, phi, theta]
gravity: [0, 0, g]
frames:
  lean: {parent: world, rotation: {sequence: zx, angles: [psi, phi]}, origin: [x, y, 0]}
  hub: {parent: lean, origin: [0, 0, -R]}
  rim: {parent: hub, rotation: {axis: y, angle: theta}}
bodies:
  rim: {frame: rim, mass: m, inertia: [m*R**2/4, m*R**2/2, m*R**2/4]}
wheels:
  w: {frame: rim, axle: y, radius: R}
"""
    model = eomgen.loads(text).model
    cons = model.constraints.constraints
    assert [c.name for c in cons] == ["w_roll_x", "w_roll_y"]
    assert "w_force_z" not in model.outputs and "w_force_x" in model.outputs
    # the rim point at the contact, R e_z of the lean frame below the centre, moves with
    # v_C + θ̇ e_y × R e_z = v_C + R θ̇ e_x (lean axes), and v_C = (ẋ, ẏ, 0) + terms of ψ̇, φ̇
    # that cancel: ẋ + R θ̇ cos ψ = 0 and ẏ + R θ̇ sin ψ = 0
    x_dot, y_dot, psi, theta_dot = sympy.symbols("x_dot y_dot psi theta_dot")
    rows = [sympy.expand(c.velocity_residual([s.speed for s in model.coordinates])) for c in cons]
    phi_dot, psi_dot = sympy.symbols("phi_dot psi_dot")
    r = sympy.Symbol("R")
    assert sympy.expand(rows[0] - (x_dot + r * theta_dot * sympy.cos(psi))) == 0, rows[0]
    assert sympy.expand(rows[1] - (y_dot + r * theta_dot * sympy.sin(psi))) == 0, rows[1]
    assert not {phi_dot, psi_dot} & rows[0].free_symbols


GOOD = WHEEL_DISC


def _bad(old: str, new: str) -> str:
    assert old in GOOD
    return GOOD.replace(old, new)


def _at(text: str, needle: str) -> tuple[int, int]:
    offset = text.index(needle)
    return text[:offset].count("\n") + 1, offset - (text.rfind("\n", 0, offset) + 1) + 1


BAD = [
    ("axle not a unit axis", _bad("axle: z", "axle: w"), "w, radius", "not a unit axis"),
    (
        "axle a vector",
        _bad("axle: z", "axle: [0, 0, 1]"),
        "[0, 0, 1]",
        "not a unit axis",
    ),
    ("unknown frame", _bad("frame: disc, axle", "frame: dsic, axle"), "dsic", "unknown frame"),
    ("radius not positive", _bad("radius: R", "radius: -R"), "-R}", "not positive"),
    ("radius moving", _bad("radius: R", "radius: R*phi"), "R*phi", "depends on 'phi'"),
    ("down not z", _bad("radius: R}", "radius: R, down: x}"), "x}", "must be z or -z"),
    ("unknown key", _bad("radius: R}", "radius: R, tyre: 1}"), "tyre", "unknown key 'tyre'"),
    (
        "no side of the ground",
        _bad("gravity: [0, 0, g]", "gravity: [g, 0, 0]"),
        "disc: {frame: disc, axle",
        "which side of the ground",
    ),
    (
        "clash with a constraint",
        GOOD + "constraints:\n  disc_roll_x: {holonomic: x - y}\n",
        "disc: {frame: disc, axle",
        "also declared in 'constraints'",
    ),
    (
        "a family of wheels",
        _bad("  disc: {frame: disc, axle", '  "w[1..2]": {frame: disc, axle'),
        "w[1..2]",
        "cannot be a family",
    ),
    (
        "name not an identifier",
        _bad("  disc: {frame: disc, axle", '  "d;x": {frame: disc, axle'),
        "d;x",
        "d;x",
    ),
    (
        "force output clashes with a parameter",
        _bad("g: 9.81}", "g: 9.81, disc_force_x: 1.0}"),
        "disc: {frame: disc, axle",
        "output 'disc_force_x' of wheel 'disc' clashes",
    ),
    (
        "multiplier clashes with a parameter",
        _bad("g: 9.81}", "g: 9.81, lambda_disc_roll_y: 1.0}"),
        "disc: {frame: disc, axle",
        "lambda_disc_roll_y",
    ),
    (
        "wheels without bodies",
        "name: n\ncoordinates: [q]\nkinetic: q_dot**2/2\nwheels:\n  w: {frame: f, axle: y, radius: 1}\n",
        "wheels:",
        "'wheels' carry 'bodies'",
    ),
]


@pytest.mark.parametrize(
    ("text", "needle", "message"), [c[1:] for c in BAD], ids=[c[0] for c in BAD]
)
def test_wheel_mistakes_are_one_located_line_and_nothing_is_written(
    tmp_path: Path, capsys: pytest.CaptureFixture[str], text: str, needle: str, message: str
) -> None:
    bad = tmp_path / "bad.yaml"
    bad.write_text(text, encoding="utf-8")
    out = tmp_path / "out"
    assert main(["derive", "-q", "--form", "multipliers", str(bad), "-o", str(out)]) == 2
    captured = capsys.readouterr()
    assert "Traceback" not in captured.err and captured.out == ""
    errors = [line for line in captured.err.splitlines() if ": error: " in line]
    assert len(errors) == 1, captured.err
    line, col = _at(text, needle)
    assert errors[0].startswith(f"{bad.as_posix()}:{line}:{col}: error: "), captured.err
    assert message in errors[0], errors[0]
    assert "  hint: " in captured.err
    assert not out.exists()


def test_the_good_snippet_derives() -> None:
    assert len(eomgen.loads(GOOD).model.constraints.constraints) == 3
