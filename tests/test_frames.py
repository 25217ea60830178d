"""Frames, points, joints and bodies on frames (docs/bodies.md, "Frames, points and joints").

The rolling disc and the N-link pendulum written with frames are compared with their
absolute-form files: the disc's T symbolically, both through the emitted rhs at random
states. Mistakes are one located line from the command line, with nothing written; each
expected place is found in the snippet by the text it must point at.
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

import numpy as np
import pytest
import sympy
from conftest import FRAME_PENDULUM, REPO

import eomgen
from eomgen.cli import main
from eomgen.errors import ModelError
from eomgen.frame_vectors import Turn, cosines, merged, product
from eomgen.kinematics import rotation, unskew

SYSTEMS = REPO / "systems"

PENDULUM = FRAME_PENDULUM


def _edit(old: str, new: str) -> str:
    assert old in PENDULUM
    return PENDULUM.replace(old, new)


# (id, file text, the text the error points at, its occurrence, part of the message)
BAD = [
    (
        "unknown parent",
        _edit("parent: world", "parent: wrold"),
        "wrold",
        0,
        "unknown frame 'wrold'",
    ),
    (
        "cycle",
        _edit(
            "  arm: {parent: world,",
            "  hand: {parent: arm}\n  arm: {parent: hand,",
        ),
        "hand: {parent: arm}",
        0,
        "cycle: hand -> arm -> hand",
    ),
    (
        "cycle through an origin",
        _edit("angle: q}}", "angle: q}, origin: tip}"),
        "arm: {",
        0,
        "cycle: arm -> tip -> arm",
    ),
    (
        "frame named twice",
        _edit("points:", "joints:\n  arm: {revolute: z, parent: world, angle: q}\npoints:"),
        "arm: {revolute",
        0,
        "frame 'arm' is declared twice",
    ),
    (
        "family overlaps a frame",
        _edit("points:", '  "arm[1..2]": {parent: world}\n  "arm[2]": {parent: world}\npoints:'),
        '"arm[2]"',
        0,
        "frame 'arm[2]' is declared twice",
    ),
    (
        "family overlaps a body",
        _edit(
            "  bob: {frame: arm, mass: m, centre: tip}",
            '  "bob[1..2]": {frame: arm, mass: m, centre: tip}\n'
            '  "bob[2]": {frame: arm, mass: m, centre: tip}',
        ),
        '"bob[2]"',
        0,
        "body 'bob[2]' is declared twice",
    ),
    (
        "point in an unknown frame",
        _edit("frame: arm, offset", "frame: leg, offset"),
        "leg",
        0,
        "unknown frame 'leg'",
    ),
    (
        "body on an unknown frame",
        _edit("frame: arm, mass", "frame: leg, mass"),
        "leg",
        0,
        "unknown frame 'leg'",
    ),
    ("unknown point", _edit("centre: tip", "centre: top"), "top", 0, "unknown point 'top'"),
    (
        "rotation with sequence and axis",
        _edit("{axis: z, angle: q}", "{axis: z, angle: q, sequence: z}"),
        "{axis: z, angle: q, sequence",
        0,
        "either 'sequence' and 'angles', or 'axis' and 'angle'",
    ),
    ("axis not x, y, z", _edit("axis: z", "axis: w"), "w, angle", 0, "'w' is not an axis"),
    (
        "axis not a unit vector",
        _edit("axis: z", "axis: [0, 0, 2]"),
        "0, 0, 2]",
        0,
        "not a unit vector",
    ),
    (
        "axis of 2 components",
        _edit("axis: z", "axis: [0, 1]"),
        "[0, 1]",
        0,
        "x, y, z or 3 components",
    ),
    (
        "origin of 2 expressions",
        _edit("angle: q}}", "angle: q}, origin: [0, 1]}"),
        "[0, 1]",
        0,
        "must be a point or 3 expressions",
    ),
    (
        "origin neither point nor vector",
        _edit("angle: q}}", "angle: q}, origin: 2*l}"),
        "2*l",
        0,
        "must be a point or 3 expressions",
    ),
    (
        "sequence not of x, y, z",
        _edit("{axis: z, angle: q}", "{sequence: zz, angles: [q, q]}"),
        "zz",
        0,
        "'zz' is not a rotation sequence",
    ),
    (
        "world declared",
        _edit("  arm: {parent: world,", "  world: {parent: world}\n  arm: {parent: world,"),
        "world: {",
        0,
        "'world' is the inertial frame",
    ),
    (
        "two joint kinds",
        _edit(
            "points:", "joints:\n  leg: {revolute: z, prismatic: x, parent: arm, angle: q}\npoints:"
        ),
        "{revolute: z, prismatic",
        0,
        "exactly one of revolute, prismatic, spherical, free",
    ),
    (
        "frames without bodies",
        PENDULUM[: PENDULUM.index("bodies:")] + "kinetic: q_dot**2\n",
        "frames:",
        0,
        "'frames' carry 'bodies'",
    ),
    ("angle of a speed", _edit("angle: q}", "angle: q_dot}"), "q_dot}", 0, "depends on a speed"),
    ("mass of a coordinate", _edit("mass: m", "mass: m*q"), "m*q", 0, "depends on 'q'"),
    (
        "family element without index",
        _edit("  arm: {parent: world,", '  "hand[1..2]": {parent: world}\n  arm: {parent: hand,'),
        "hand,",
        0,
        "unknown frame 'hand'",
    ),
]


def at(text: str, needle: str, occurrence: int) -> tuple[int, int]:
    """(line, column), 1-based, of the given occurrence of `needle` in `text`."""
    start = -1
    for _ in range(occurrence + 1):
        start = text.index(needle, start + 1)
    before = text[:start]
    return before.count("\n") + 1, start - (before.rfind("\n") + 1) + 1


@pytest.mark.parametrize(
    ("text", "needle", "occurrence", "message"), [c[1:] for c in BAD], ids=[c[0] for c in BAD]
)
def test_frame_mistakes_are_one_located_line_and_nothing_is_written(
    tmp_path: Path,
    capsys: pytest.CaptureFixture[str],
    text: str,
    needle: str,
    occurrence: int,
    message: str,
) -> None:
    bad = tmp_path / "bad.yaml"
    bad.write_text(text, encoding="utf-8")
    out = tmp_path / "out"
    assert main(["derive", "-q", str(bad), "-o", str(out)]) == 2
    captured = capsys.readouterr()
    assert "Traceback" not in captured.err and captured.out == ""
    lines = captured.err.splitlines()
    errors = [line for line in lines if ": error: " in line]
    assert len(errors) == 1, captured.err
    line, col = at(text, needle, occurrence)
    assert errors[0].startswith(f"{bad.as_posix()}:{line}:{col}: error: "), captured.err
    assert message in errors[0]
    assert lines[lines.index(errors[0]) + 1].startswith("  hint: ")
    assert not out.exists()


def test_the_good_snippet_derives() -> None:
    """The snippet the mistakes are made in is itself a correct compound-free pendulum:
    L = m l²/2 q̇² + m g l cos q."""
    m, l, g, q, qd = sympy.symbols("m l g q q_dot")
    lagrangian = eomgen.loads(PENDULUM).model.lagrangian
    expected = m * l**2 / 2 * qd**2 + m * g * l * sympy.cos(q)
    assert sympy.simplify(lagrangian - expected) == 0


def _rhs(path: Path, tmp: Path, overrides: dict[str, float] | None = None) -> Any:
    eqs = eomgen.load(path, overrides).derive()
    written = eomgen.generate(eqs, "numpy", tmp)
    return eomgen.load_module(written[0])


def test_rolling_disc_with_frames_has_the_kinetic_energy_of_the_absolute_file() -> None:
    frames = eomgen.load(SYSTEMS / "rolling_disc_frames.yaml").model.lagrangian
    absolute = eomgen.load(SYSTEMS / "rolling_disc.yaml").model.lagrangian
    assert sympy.simplify(sympy.trigsimp(sympy.expand(frames - absolute))) == 0


def test_rolling_disc_with_frames_derives_the_same_motion(tmp_path: Path) -> None:
    frames = _rhs(SYSTEMS / "rolling_disc_frames.yaml", tmp_path / "f")
    absolute = _rhs(SYSTEMS / "rolling_disc.yaml", tmp_path / "a")
    states = np.random.default_rng(11).uniform(-1.2, 1.2, size=(8, 12))
    for x in states:
        expected = absolute.rhs(0.0, x)
        np.testing.assert_allclose(frames.rhs(0.0, x), expected, rtol=1e-12, atol=1e-12)


def test_joint_angle_pendulum_moves_as_the_absolute_angle_one(tmp_path: Path) -> None:
    """θ_i = a_1 + ... + a_i: the joint-angle pendulum's (ȧ, ä), mapped by the summing
    matrix, is the absolute pendulum's (θ̇, θ̈) at the mapped state, for N = 3."""
    n = 3
    joints = _rhs(SYSTEMS / "n_link_pendulum_joints.yaml", tmp_path / "j", {"N": n})
    absolute = _rhs(SYSTEMS / "n_link_pendulum.yaml", tmp_path / "a", {"N": n})
    summing = np.tril(np.ones((n, n)))
    big = np.kron(np.eye(2), summing)
    for x in np.random.default_rng(5).uniform(-2.0, 2.0, size=(8, 2 * n)):
        expected = absolute.rhs(0.0, big @ x)
        np.testing.assert_allclose(big @ joints.rhs(0.0, x), expected, rtol=1e-12, atol=1e-12)


PRISMATIC_AND_TILTED = """\
name: slider_crank
parameters: {m: 2.0, mc: 3.0, J: 0.4, l: 0.7, b: 0.3, g: 9.81}
coordinates: [s, q]
gravity: [0, 0, -g]
joints:
  cart: {prismatic: x, parent: world, distance: s}
  arm: {revolute: [0, sin(b), cos(b)], parent: cart, angle: q, origin: [0, 0, 0]}
points:
  end: {frame: arm, offset: [l, 0, 0]}
bodies:
  cart: {frame: cart, mass: mc}
  rod: {frame: arm, mass: m, centre: end, inertia: [J, J, J]}
"""


def test_prismatic_joint_and_tilted_revolute_axis_give_the_hand_written_lagrangian() -> None:
    """A cart sliding along x carries an arm turning by q about the unit axis
    n = (0, sin b, cos b); the arm's mass centre is at l e_x of the arm. By hand:
    r_G = s e_x + l R(n, q) e_x, ω = q̇ n, T = M ṡ²/2 + m |ṙ_G|²/2 + J q̇²/2 (J isotropic)."""
    s, q, sd, qd, m, big_m, j, l, b, g = sympy.symbols("s q s_dot q_dot m mc J l b g")
    n = sympy.Matrix([0, sympy.sin(b), sympy.cos(b)])
    skew = sympy.Matrix([[0, -n[2], n[1]], [n[2], 0, -n[0]], [-n[1], n[0], 0]])
    rot = sympy.eye(3) + sympy.sin(q) * skew + (1 - sympy.cos(q)) * skew * skew
    r_g = sympy.Matrix([s, 0, 0]) + l * rot[:, 0]
    v_g = r_g.diff(s) * sd + r_g.diff(q) * qd
    expected = big_m * sd**2 / 2 + m * v_g.dot(v_g) / 2 + j * qd**2 / 2 + m * g * (-r_g[2])
    lagrangian = eomgen.loads(PRISMATIC_AND_TILTED).model.lagrangian
    values = np.random.default_rng(3).uniform(-1.5, 1.5, size=(6, 10))
    symbols = (s, q, sd, qd, m, big_m, j, l, b, g)
    difference = sympy.lambdify(symbols, lagrangian - expected)
    assert max(abs(difference(*v)) for v in values) < 1e-12


def test_direction_cosines_of_merged_chains_are_those_of_the_full_products() -> None:
    """C_ab = R_aᵀ R_b from the merged chain equals the product of all the turns, for two
    frames that share a yaw and a general turn and then branch; a planar chain merges
    into one turn by the relative angle."""
    a1, a2, a3, b1, b2 = sympy.symbols("a1 a2 a3 b1 b2")
    general = Turn("", sympy.Integer(0), rotation("x", b2) * rotation("y", b1), "g")
    shared = (Turn("z", a1), general)
    chain_a = merged((*shared, Turn("z", a2), Turn("x", b1)))
    chain_b = merged((*shared, Turn("y", a3), Turn("y", a2)))
    full = product(chain_a).T * product(chain_b)
    point = {a1: 0.3, a2: -1.1, a3: 0.7, b1: 0.4, b2: -0.9}
    np.testing.assert_allclose(
        np.array(cosines(chain_a, chain_b).subs(point), dtype=float),
        np.array(full.subs(point), dtype=float),
        atol=1e-14,
    )
    assert len(merged((*shared, Turn("y", a3), Turn("y", -a3)))) == 2
    planar = cosines(merged((Turn("z", a1), Turn("z", a2))), merged((Turn("z", a1),)))
    assert planar == rotation("z", -a2)


FREE_AND_SPHERICAL = """\
name: two_bodies
parameters: {m: 1.5, n: 0.5, J1: 0.2, J2: 0.3, J3: 0.4, J4: 0.05, l: 0.8, g: 9.81}
coordinates: [x, y, z, psi, phi, theta, a, b]
gravity: [0, 0, -g]
BODIES
"""
ON_FRAMES = """\
joints:
  hull: {free: zxy, parent: world, angles: [psi, phi, theta], origin: [x, y, z]}
  ball: {spherical: xy, parent: hull, angles: [a, b], origin: [0, 0, l]}
bodies:
  hull: {frame: hull, mass: m, inertia: [[J1, J4, 0], [J4, J2, 0], [0, 0, J3]]}
  bob: {frame: ball, mass: n, centre: [0, 0, -l], inertia: [J1, J1, J3]}
"""


def _by_hand(
    position: sympy.Matrix, rot: sympy.Matrix, coords: list[sympy.Symbol]
) -> tuple[sympy.Matrix, sympy.Matrix]:
    """v = dr/dt and the body-axis ω with S(ω) = Rᵀ Ṙ (2.169), differentiated directly."""
    speeds = [sympy.Symbol(f"{q}_dot") for q in coords]
    rate = sum((position.diff(q) * qd for q, qd in zip(coords, speeds)), sympy.zeros(3, 1))
    rot_dot = sum((rot.diff(q) * qd for q, qd in zip(coords, speeds)), sympy.zeros(3, 3))
    return rate, unskew(rot.T * rot_dot)


def test_free_and_spherical_joints_give_the_lagrangian_differentiated_by_hand() -> None:
    """A hull on a free joint (z-x-y angles, origin r) carries a bob on a spherical joint
    (x-y) at l e_z of the hull, with its mass centre at -l e_z of its own frame. By hand:
    positions in the inertial axes differentiated in time, ω from Rᵀ Ṙ."""
    coords = list(sympy.symbols("x y z psi phi theta a b"))
    x, y, z, psi, phi, theta, a, b = coords
    m, n, j1, j2, j3, j4, l, g = sympy.symbols("m n J1 J2 J3 J4 l g")
    hull = rotation("z", psi) * rotation("x", phi) * rotation("y", theta)
    turned = hull * rotation("x", a) * rotation("y", b)
    r_hull = sympy.Matrix([x, y, z])
    r_bob = r_hull + l * hull[:, 2] - l * turned[:, 2]
    j_hull = sympy.Matrix([[j1, j4, 0], [j4, j2, 0], [0, 0, j3]])
    j_bob = sympy.diag(j1, j1, j3)
    expected = -(m * g * z + n * g * r_bob[2])
    for mass, r, rot, inertia in ((m, r_hull, hull, j_hull), (n, r_bob, turned, j_bob)):
        v, omega = _by_hand(r, rot, coords)
        expected += mass * v.dot(v) / 2 + (omega.T * inertia * omega)[0, 0] / 2
    lagrangian = eomgen.loads(FREE_AND_SPHERICAL.replace("BODIES", ON_FRAMES)).model.lagrangian
    symbols = sorted(lagrangian.free_symbols | expected.free_symbols, key=str)
    difference = sympy.lambdify(symbols, lagrangian - expected)
    values = np.random.default_rng(2).uniform(-1.5, 1.5, size=(6, len(symbols)))
    assert max(abs(difference(*v)) for v in values) < 1e-12


WHEEL = """\
name: wheel
parameters: {J1: 0.4, J2: 0.5, J3: 0.7, l: 0.4}
coordinates: [psi, phi, theta]
frames:
  fork: {parent: world, rotation: {sequence: zx, angles: [psi, phi]}}
joints:
  wheel: {revolute: y, parent: fork, angle: theta, origin: [0, 0, l]}
bodies:
  wheel: {frame: wheel, mass: 1, inertia: INERTIA}
"""


@pytest.mark.parametrize("inertia", ["[J1, J3, J1]", "[J1, J2, J3]"], ids=["symmetric", "general"])
def test_a_spinning_wheel_has_the_rotational_energy_differentiated_by_hand(inertia: str) -> None:
    """A wheel spinning by theta about its y axis on a yawed and rolled fork: with J symmetric
    about y the spin angle is taken out of ωᵀ J ω (it must not appear in L), with a general J
    it stays; either way L is ½ ωᵀ J ω + ½ |v|² with ω from Rᵀ Ṙ by hand."""
    coords = list(sympy.symbols("psi phi theta"))
    psi, phi, theta = coords
    j1, j2, j3, l = sympy.symbols("J1 J2 J3 l")
    fork = rotation("z", psi) * rotation("x", phi)
    wheel = fork * rotation("y", theta)
    v, omega = _by_hand(l * fork[:, 2], wheel, coords)
    moments = {"[J1, J3, J1]": (j1, j3, j1), "[J1, J2, J3]": (j1, j2, j3)}[inertia]
    expected = v.dot(v) / 2 + (omega.T * sympy.diag(*moments) * omega)[0, 0] / 2
    lagrangian = eomgen.loads(WHEEL.replace("INERTIA", inertia)).model.lagrangian
    assert (theta in lagrangian.free_symbols) == (inertia == "[J1, J2, J3]")
    symbols = sorted(lagrangian.free_symbols | expected.free_symbols, key=str)
    difference = sympy.lambdify(symbols, lagrangian - expected)
    values = np.random.default_rng(4).uniform(-1.5, 1.5, size=(6, len(symbols)))
    assert max(abs(difference(*x)) for x in values) < 1e-12


TWIN_JOINTS = """
name: twin
parameters: {m: 1.0, l: 1.0}
coordinates: [q1, q2]
frames:
  a: {parent: world, rotation: {axis: z, angle: q1}}
  b: {parent: a, rotation: {axis: z, angle: q2}}
bodies:
  rod: {frame: b, mass: m, centre: [l, 0, 0], inertia: [0.1, 0.1, 0.2]}
"""


@pytest.mark.parametrize("extra", ["", "kinetic: m/2*q1_dot**2\n"])
def test_two_joints_about_one_axis_leave_the_mass_matrix_singular(extra: str) -> None:
    """The body turns by q1 + q2 alone: M has rank one (with a hand-written term in q1_dot
    too), which the projection's M z rows, evaluated column by column, must show."""
    system = eomgen.loads(TWIN_JOINTS + extra)
    if extra:  # m q1_dot²/2 more makes M regular
        assert system.derive().mass_matrix.shape == (2, 2)
        return
    with pytest.raises(ModelError, match="singular at generic states"):
        system.derive()
