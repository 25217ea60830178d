"""Bodies in the system file: T (2.29) and gravity V (2.36) formed by eomgen.

Each Lagrangian from `bodies` is compared with the one written by hand from the seed,
as an exact symbolic identity, and the derived equations of the rolling disc are compared
numerically with those of the hand-written (2.285). Mistakes are SpecErrors at file:line:col;
the (line, column) were counted by hand on each snippet.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest
import sympy
from conftest import SYSTEMS

import eomgen
from eomgen.errors import SpecError

S = sympy.Symbol
m, R, g, l, J, A, w = (S(n) for n in ("m", "R", "g", "l", "J", "A", "w"))
x, y, z, psi, phi, theta = (S(n) for n in ("x", "y", "z", "psi", "phi", "theta"))
xd, yd, zd, psid, phid, thetad = (S(f"{n}_dot") for n in ("x", "y", "z", "psi", "phi", "theta"))

DISC = """\
name: disc_bodies
parameters: {m: 1.0, R: 0.025, g: 9.81}
coordinates: [x, y, z, psi, phi, theta]
gravity: [0, 0, g]
bodies:
  disc:
    mass: m
    position: [x, y, z]
    inertia: [m*R**2/4, m*R**2/4, m*R**2/2]
    orientation: ORIENTATION
"""
ZXZ = "{sequence: zxz, angles: [psi, phi, theta]}"
# R = Rz(psi) Rx(phi) Rz(theta) written out (2.258), for the matrix form of `orientation`.
ZXZ_MATRIX = (
    "{matrix: ["
    "[cos(psi)*cos(theta) - sin(psi)*cos(phi)*sin(theta), "
    "-cos(psi)*sin(theta) - sin(psi)*cos(phi)*cos(theta), sin(psi)*sin(phi)], "
    "[sin(psi)*cos(theta) + cos(psi)*cos(phi)*sin(theta), "
    "-sin(psi)*sin(theta) + cos(psi)*cos(phi)*cos(theta), -cos(psi)*sin(phi)], "
    "[sin(phi)*sin(theta), sin(phi)*cos(theta), cos(phi)]]}"
)
# (2.285) and V = -m g z (2.286), z pointing down.
DISC_L = (
    m / 2 * (xd**2 + yd**2 + zd**2)
    + m * R**2 / 8 * (phid**2 + psid**2 * sympy.sin(phi) ** 2)
    + m * R**2 / 4 * (thetad + psid * sympy.cos(phi)) ** 2
    + m * g * z
)


def write(tmp_path: Path, text: str) -> Path:
    path = tmp_path / "system.yaml"
    path.write_text(text, encoding="utf-8")
    return path


def lagrangian(tmp_path: Path, text: str) -> sympy.Expr:
    return eomgen.load(write(tmp_path, text)).model.lagrangian


def same(a: sympy.Expr, b: sympy.Expr) -> bool:
    return sympy.simplify(sympy.trigsimp(sympy.expand(a - b))) == 0


@pytest.mark.parametrize("orientation", [ZXZ, ZXZ_MATRIX], ids=["sequence", "matrix"])
def test_disc_from_a_body_is_2_285(tmp_path: Path, orientation: str) -> None:
    assert same(lagrangian(tmp_path, DISC.replace("ORIENTATION", orientation)), DISC_L)


def test_rolling_disc_yaml_derives_the_equations_of_hand_written_2_285(tmp_path: Path) -> None:
    """systems/rolling_disc.yaml (a body) and the same file with T (2.285) and V (2.286)
    written by hand derive the same M and F of the multiplier form, numerically."""
    body_file = SYSTEMS[[p.stem for p in SYSTEMS].index("rolling_disc")]
    text = body_file.read_text(encoding="utf-8")
    start, stop = text.index("gravity:"), text.index("constraints:")
    hand = (
        "kinetic: m/2*(x_dot**2 + y_dot**2 + z_dot**2)"
        " + m*R**2/8*(phi_dot**2 + psi_dot**2*sin(phi)**2)"
        " + m*R**2/4*(theta_dot + psi_dot*cos(phi))**2\npotential: -m*g*z\n"
    )
    hand_file = write(tmp_path, text[:start] + hand + text[stop:])
    assert same(eomgen.load(hand_file).model.lagrangian, DISC_L)
    states = np.random.default_rng(7).uniform(-1.2, 1.2, size=(5, 12))
    results = []
    for path in (hand_file, body_file):
        eqs = eomgen.load(path).derive("multipliers")
        f = sympy.lambdify([*eqs.states, *eqs.parameters], [eqs.mass_matrix, eqs.forcing])
        values = [f(*s, *eqs.parameter_defaults) for s in states]
        results.append([[np.array(a, dtype=float) for a in v] for v in values])
    for (m1, f1), (m2, f2) in zip(*results):
        np.testing.assert_allclose(m1, m2, rtol=1e-13, atol=1e-15)
        np.testing.assert_allclose(f1, f2, rtol=1e-12, atol=1e-13)


def test_compound_pendulum_single_axis(tmp_path: Path) -> None:
    """A rod swinging about z: T = ½ (m l² + J) θ̇², V = −m g l cos θ (gravity along −y)."""
    text = """\
name: compound_pendulum
parameters: {m: 2, l: 0.5, J: 0.1, g: 9.81}
coordinates: [theta]
gravity: [0, -g, 0]
bodies:
  rod:
    mass: m
    position: [l*sin(theta), -l*cos(theta), 0]
    inertia: [J, J, J]
    orientation: {sequence: z, angles: [theta]}
"""
    theta_d = S("theta_dot")
    expected = (m * l**2 + J) / 2 * theta_d**2 + m * g * l * sympy.cos(theta)
    assert same(lagrangian(tmp_path, text), expected)


def test_particle_with_a_driven_pivot_keeps_the_input_symbols(tmp_path: Path) -> None:
    """A bob under a pivot at x = xP(t): (2.100), with xP and xP_dot kept as symbols so that
    the pivot's reaction can still be formed from L; it matches pendulum_driven_pivot.yaml."""
    text = """\
name: driven_bob
parameters: {m: 1.0, l: 0.8, g: 9.81, A: 0.1, w: 5.0}
coordinates: [theta]
inputs:
  xP: {expression: A*sin(w*t), reaction: k_xP}
gravity: [0, -g, 0]
bodies:
  bob: {mass: m, position: [xP + l*sin(theta), -l*cos(theta), 0]}
"""
    hand = eomgen.load(SYSTEMS[[p.stem for p in SYSTEMS].index("pendulum_driven_pivot")])
    assert same(lagrangian(tmp_path, text), hand.model.lagrangian)
    derived = eomgen.load(write(tmp_path, text)).derive()
    expected = hand.derive()
    assert same(derived.outputs["k_xP"], expected.outputs["k_xP"])


def test_general_inertia_and_two_axis_sequence(tmp_path: Path) -> None:
    """½ ωᵀ J ω with a full symmetric J and R = Rz(a) Ry(b): body rates (2.169) are
    ω = Ry(b)ᵀ e_z ȧ + e_y ḃ, compared with unskew(Rᵀ Ṙ) computed here independently."""
    text = """\
name: tumbling
parameters: {Jxx: 3, Jyy: 4, Jzz: 5, Jxy: 0.5, Jxz: -0.25, Jyz: 0.125}
coordinates: [a, b]
bodies:
  block:
    mass: 1
    position: [0, 0, 0]
    inertia: [[Jxx, Jxy, Jxz], [Jxy, Jyy, Jyz], [Jxz, Jyz, Jzz]]
    orientation: {sequence: zy, angles: [a, b]}
"""
    a, b, ad, bd = S("a"), S("b"), S("a_dot"), S("b_dot")
    rot = sympy.rot_axis3(-a) * sympy.rot_axis2(-b)  # SymPy's rot_axis_i(t) is R_i(−t)
    rot_dot = rot.diff(a) * ad + rot.diff(b) * bd
    skew = rot.T * rot_dot
    omega = sympy.Matrix([skew[2, 1], skew[0, 2], skew[1, 0]])
    names = ("Jxx", "Jxy", "Jxz", "Jxy", "Jyy", "Jyz", "Jxz", "Jyz", "Jzz")
    inertia = sympy.Matrix(3, 3, [S(n) for n in names])
    expected = (omega.T * inertia * omega)[0, 0] / 2
    assert same(lagrangian(tmp_path, text), expected)


def test_bodies_add_to_kinetic_and_potential(tmp_path: Path) -> None:
    """A spring written in `potential` and a hand-written term in `kinetic` add to the bodies'."""
    text = """\
name: mixed
parameters: {m: 1, k: 2, c: 3}
coordinates: [x]
kinetic: c/2*x_dot**2
potential: k/2*x**2
bodies:
  cart: {mass: m, position: [x, 0, 0]}
"""
    k, c = S("k"), S("c")
    assert same(lagrangian(tmp_path, text), (m + c) / 2 * xd**2 - k / 2 * x**2)


BAD = [
    (
        "lagrangian and bodies",
        "name: a\ncoordinates: [x]\nlagrangian: x_dot**2\nbodies:\n  b: {mass: 1, position: [x, 0, 0]}\n",
        (4, 1),
        "give either 'lagrangian' or 'bodies'",
    ),
    (
        "gravity without bodies",
        "name: a\ncoordinates: [x]\nkinetic: x_dot**2\ngravity: [0, 0, 1]\n",
        (4, 1),
        "'gravity' acts on 'bodies'",
    ),
    (
        "position of two components",
        "name: a\ncoordinates: [x]\nbodies:\n  b: {mass: 1, position: [x, 0]}\n",
        (4, 26),
        "must be a list of 3 components",
    ),
    (
        "inertia without orientation",
        "name: a\ncoordinates: [x]\nbodies:\n  b: {mass: 1, position: [x, 0, 0], inertia: [1, 1, 1]}\n",
        (4, 37),
        "has inertia but no orientation",
    ),
    (
        "unknown body key",
        "name: a\ncoordinates: [x]\nbodies:\n  b: {mass: 1, position: [x, 0, 0], spin: 2}\n",
        (4, 37),
        "unknown key 'spin' in body 'b'",
    ),
    (
        "bad sequence",
        "name: a\ncoordinates: [x]\nbodies:\n  b:\n    mass: 1\n    position: [0, 0, 0]\n"
        "    inertia: [1, 1, 1]\n    orientation: {sequence: zzx, angles: [x, x, x]}\n",
        (8, 29),
        "'zzx' is not a rotation sequence",
    ),
    (
        "angle count",
        "name: a\ncoordinates: [x]\nbodies:\n  b:\n    mass: 1\n    position: [0, 0, 0]\n"
        "    inertia: [1, 1, 1]\n    orientation: {sequence: zx, angles: [x]}\n",
        (8, 41),
        "must list 2 angle(s)",
    ),
    (
        "mass depends on a coordinate",
        "name: a\ncoordinates: [x]\nbodies:\n  b: {mass: 1 + x, position: [x, 0, 0]}\n",
        (4, 13),
        "the mass '1 + x' depends on 'x'",
    ),
    (
        "mass not positive",
        "name: a\nparameters: {m: -1}\ncoordinates: [x]\nbodies:\n  b: {mass: m, position: [x, 0, 0]}\n",
        (5, 13),
        "mass of body 'b' is not positive",
    ),
    (
        "inertia not symmetric",
        "name: a\ncoordinates: [x]\nbodies:\n  b:\n    mass: 1\n    position: [0, 0, 0]\n"
        "    inertia: [[1, 0.1, 0], [0, 1, 0], [0, 0, 1]]\n"
        "    orientation: {sequence: z, angles: [x]}\n",
        (7, 29),
        "is not symmetric",
    ),
    (
        "inertia violates the triangle inequality",
        "name: a\ncoordinates: [x]\nbodies:\n  b:\n    mass: 1\n    position: [0, 0, 0]\n"
        "    inertia: [1, 1, 3]\n    orientation: {sequence: z, angles: [x]}\n",
        (7, 15),
        "is not that of a real body",
    ),
    (
        "matrix that is not a rotation",
        "name: a\ncoordinates: [x]\nbodies:\n  b:\n    mass: 1\n    position: [0, 0, 0]\n"
        "    inertia: [1, 1, 1]\n"
        "    orientation: {matrix: [[cos(x), sin(x), 0], [sin(x), cos(x), 0], [0, 0, 1]]}\n",
        (8, 18),
        "is not a rotation",
    ),
    (
        "position with a speed",
        "name: a\ncoordinates: [x]\nbodies:\n  b: {mass: 1, position: [x_dot, 0, 0]}\n",
        (4, 27),
        "'x_dot' depends on a speed",
    ),
    (
        "position moved by an input channel",
        "name: a\ncoordinates: [x]\ninputs:\n  F: {channel: true}\n"
        "bodies:\n  b: {mass: 1, position: [x + F, 0, 0]}\n",
        (6, 27),
        "'F' cannot move a body here",
    ),
    (
        "abs in a position",
        "name: a\ncoordinates: [x]\nbodies:\n  b: {mass: 1, position: [abs(x), 0, 0]}\n",
        (4, 27),
        "abs() and sign() cannot appear here",
    ),
]


@pytest.mark.parametrize(
    ("text", "where", "message"), [c[1:] for c in BAD], ids=[c[0] for c in BAD]
)
def test_body_mistakes_are_located(
    tmp_path: Path, text: str, where: tuple[int, int], message: str
) -> None:
    path = write(tmp_path, text)
    with pytest.raises(SpecError) as info:
        eomgen.load(path)
    err = info.value
    assert message in err.message
    assert err.hint
    assert err.location is not None
    assert (err.location.path, err.location.line, err.location.column) == (path.as_posix(), *where)
