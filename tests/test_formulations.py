"""The constrained formulations against the seed: the sleigh's (2.203), (2.204), (2.206) from
every form; (2.75), (2.79) and the quasi-velocity equations (2.76)-(2.78), (2.80)-(2.85)."""

from __future__ import annotations

import random
import textwrap
from pathlib import Path

import pytest
import sympy
from conftest import REPO

from eomgen.api import load, loads
from eomgen.check.runner import check_system
from eomgen.derive.inverse import inverse
from eomgen.derive.quasi import quasi_gamma
from eomgen.derive.trig import trig_reduce

m, J, l = sympy.symbols("m J l")
x, y, psi, xd, yd, psid = sympy.symbols("x y psi x_dot y_dot psi_dot")
u, v, w, ud, wd = sympy.symbols("u v omega u_dot omega_dot")
SLEIGH_U_DOT = l * w**2  # (2.203)
SLEIGH_W_DOT = -m * l * u * w / (J + m * l**2)  # (2.206)
SLEIGH_F_R = m * (u * w + l * SLEIGH_W_DOT)  # (2.204) with (2.206)
ON_CONSTRAINT = {
    xd: u * sympy.cos(psi) - l * w * sympy.sin(psi),
    yd: u * sympy.sin(psi) + l * w * sympy.cos(psi),
    psid: w,
}  # (2.207) for G, with the skate's v = 0


def _zero(expr: sympy.Expr) -> bool:
    return sympy.simplify(sympy.expand_trig(expr)) == 0


def _vanishes(expr: sympy.Expr) -> bool:
    """expr == 0 identically: with sin a = 2τ/(1 + τ²), cos a = (1 − τ²)/(1 + τ²) for each angle
    (τ = tan(a/2)) it becomes a rational function, which cancel() decides exactly."""
    rational = {}
    for atom in expr.atoms(sympy.sin, sympy.cos, sympy.tan):
        tau = sympy.Symbol(f"tau_{atom.args[0]}")
        sin, cos = 2 * tau / (1 + tau**2), (1 - tau**2) / (1 + tau**2)
        rational[atom] = {sympy.sin: sin, sympy.cos: cos, sympy.tan: sin / cos}[type(atom)]
    return sympy.cancel(expr.xreplace(rational)) == 0


@pytest.mark.parametrize("form", ["quasi", "minimal"])
def test_sleigh_in_quasi_speeds_is_2_203_and_2_206(form: str) -> None:
    eqs = load(REPO / "systems" / "sleigh.yaml").derive(form)
    assert eqs.speed_names == ("u", "omega")
    u_dot, w_dot = eqs.explicit_accelerations()
    assert _zero(u_dot - SLEIGH_U_DOT)
    assert _zero(w_dot - SLEIGH_W_DOT)
    reaction = eqs.outputs["F_r"].xreplace({ud: u_dot, wd: w_dot})
    assert _zero(reaction - SLEIGH_F_R)


def test_sleigh_multiplier_form_gives_2_203_2_206_and_the_reaction() -> None:
    eqs = load(REPO / "systems" / "sleigh.yaml").derive("multipliers")
    solved = eqs.mass_matrix.LUsolve(eqs.forcing)  # (q_ddot, lambda)
    xdd, ydd, psidd, lam = (e.xreplace(ON_CONSTRAINT) for e in solved)
    # u = x_dot cos psi + y_dot sin psi, so u_dot = x_ddot cos + y_ddot sin + (y_dot cos - x_dot sin) psi_dot
    u_dot = xdd * sympy.cos(psi) + ydd * sympy.sin(psi) + l * w * w
    assert _zero(u_dot - SLEIGH_U_DOT)
    assert _zero(psidd - SLEIGH_W_DOT)
    assert _zero(-lam - SLEIGH_F_R)  # F_r = -lambda_skate (v = 0 is -(2.209))


def test_sleigh_minimal_form_with_the_automatic_rule(tmp_path: Path) -> None:
    """Without independent_speeds the rule makes psi_dot dependent (its column, -l, is constant)."""
    text = (
        (REPO / "systems" / "sleigh.yaml").read_text().replace("independent_speeds: [u, omega]", "")
    )
    path = tmp_path / "sleigh.yaml"
    path.write_text(text)
    eqs = load(path).derive("minimal")
    assert eqs.speed_names == ("x_dot", "y_dot")
    assert _zero(eqs.kinematics[2] - (yd * sympy.cos(psi) - xd * sympy.sin(psi)) / l)


def _planar_body(tmp_path: Path) -> Path:
    path = tmp_path / "body.yaml"
    path.write_text(
        textwrap.dedent("""\
        name: body
        parameters: {m: 2.0, J: 0.5}
        coordinates: [x, y, psi]
        kinetic: m/2*(x_dot**2 + y_dot**2) + J/2*psi_dot**2
        quasi_velocities:
          u: x_dot*cos(psi) + y_dot*sin(psi)
          v: -x_dot*sin(psi) + y_dot*cos(psi)
          omega: psi_dot
        """)
    )
    return path


def test_example_2_8_gamma_2_75() -> None:
    """α⁻¹γ of (2.73) for α of (2.74) is the matrix printed as (2.75) (labelled α⁻ᵀγ there)."""
    alpha_t = sympy.Matrix(
        [[sympy.cos(psi), sympy.sin(psi), 0], [-sympy.sin(psi), sympy.cos(psi), 0], [0, 0, 1]]
    )
    qdot = list(alpha_t.inv() * sympy.Matrix([u, v, w]))
    gamma = quasi_gamma(alpha_t.T, [x, y, psi], qdot)
    printed = sympy.Matrix([[0, -w, 0], [w, 0, 0], [-v, u, 0]])
    assert (alpha_t.T.inv() * gamma).applyfunc(sympy.simplify) == printed


def test_example_2_8_equations_2_76_to_2_78(tmp_path: Path) -> None:
    eqs = load(_planar_body(tmp_path)).derive("quasi")
    u_dot, v_dot, w_dot = eqs.explicit_accelerations()
    # T = m/2 (u² + v²) + J/2 ω²: (2.76) m u̇ − ω m v = 0, (2.77) m v̇ + ω m u = 0, (2.78) J ω̇ = 0
    assert _zero(u_dot - w * v) and _zero(v_dot + w * u) and w_dot == 0


def _space_alpha_t() -> tuple[sympy.Matrix, list[sympy.Symbol]]:
    """αᵀ of Example 2.9 (yaw θ, pitch μ, roll φ), as printed before (2.79)."""
    th, mu, ph = sympy.symbols("theta mu phi")
    c, s = sympy.cos, sympy.sin
    rows = [
        [c(th) * c(mu), s(th) * c(mu), -s(mu), 0, 0, 0],
        [
            -s(th) * c(ph) + c(th) * s(mu) * s(ph),
            c(th) * c(ph) + s(th) * s(mu) * s(ph),
            c(mu) * s(ph),
            0,
            0,
            0,
        ],
        [
            s(th) * s(ph) + c(th) * s(mu) * c(ph),
            -c(th) * s(ph) + s(th) * s(mu) * c(ph),
            c(mu) * c(ph),
            0,
            0,
            0,
        ],
        [0, 0, 0, -s(mu), 0, 1],
        [0, 0, 0, c(mu) * s(ph), c(ph), 0],
        [0, 0, 0, c(mu) * c(ph), -s(ph), 0],
    ]
    return sympy.Matrix(rows), [*sympy.symbols("x y z"), th, mu, ph]


def test_example_2_9_gamma_2_79() -> None:
    """α⁻¹γ for the αᵀ of Example 2.9 is (2.79): exactly after the sin² + cos² = 1 reduction
    the quasi form applies, and numerically at random states without it."""
    alpha_t, coords = _space_alpha_t()
    vs = sympy.symbols("u v w omega_x omega_y omega_z")
    alpha_t_inv = inverse(alpha_t)  # block by block; the rotation block is transposed
    qdot = list(alpha_t_inv * sympy.Matrix(vs))
    gamma = quasi_gamma(alpha_t.T, coords, qdot)
    product = alpha_t_inv.T * gamma
    uu, vv, ww, wx, wy, wz = vs
    printed = sympy.Matrix(
        [
            [0, -wz, wy, 0, 0, 0],
            [wz, 0, -wx, 0, 0, 0],
            [-wy, wx, 0, 0, 0, 0],
            [0, -ww, vv, 0, -wz, wy],
            [ww, 0, -uu, wz, 0, -wx],
            [-vv, uu, 0, -wy, wx, 0],
        ]
    )
    assert product.applyfunc(trig_reduce) == printed
    for seed in range(3):
        assert all(abs(_at_random_state(e, seed)) < 1e-12 for e in product - printed)


RIGID_BODY = REPO / "systems" / "rigid_body.yaml"


def test_example_2_9_equations_2_80_to_2_85() -> None:
    """The quasi form of the free rigid body (general symmetric J, V = m g z) is, row by row,
    (2.80)-(2.85) with ∂L/∂v and ∂L/∂z of L = m/2 |(u, v, w)|² + ½ ωᵀJω − m g z."""
    eqs = load(RIGID_BODY).derive("quasi")
    uu, vv, ww, wx, wy, wz = vs = sympy.symbols("u v w omega_x omega_y omega_z")
    assert eqs.speeds == vs
    mass, grav, zz, mu, ph = sympy.symbols("m g z mu phi")
    names = ["xx", "xy", "xz", "xy", "yy", "yz", "xz", "yz", "zz"]
    inertia = sympy.Matrix(3, 3, [sympy.Symbol(f"J{n}") for n in names])
    omega = sympy.Matrix([wx, wy, wz])
    lag = mass / 2 * (uu**2 + vv**2 + ww**2) + (omega.T * inertia * omega)[0] / 2 - mass * grav * zz
    d = {s: sympy.diff(lag, s) for s in (*vs, zz)}  # ∂L/∂v and ∂L/∂z
    vdots = sympy.symbols("u_dot v_dot w_dot omega_x_dot omega_y_dot omega_z_dot")
    rate = {s: sum(sympy.diff(d[s], r) * a for r, a in zip(vs, vdots)) for s in vs}  # d/dt ∂L/∂v
    seed = [
        rate[uu] - wz * d[vv] + wy * d[ww] + sympy.sin(mu) * d[zz],  # (2.80)
        rate[vv] + wz * d[uu] - wx * d[ww] - sympy.cos(mu) * sympy.sin(ph) * d[zz],  # (2.81)
        rate[ww] - wy * d[uu] + wx * d[vv] - sympy.cos(mu) * sympy.cos(ph) * d[zz],  # (2.82)
        rate[wx] - ww * d[vv] + vv * d[ww] - wz * d[wy] + wy * d[wz],  # (2.83)
        rate[wy] + ww * d[uu] - uu * d[ww] + wz * d[wx] - wx * d[wz],  # (2.84)
        rate[wz] - vv * d[uu] + uu * d[vv] - wy * d[wx] + wx * d[wy],  # (2.85)
    ]  # k = 0: gravity is in L
    assert tuple(eqs.accelerations) == tuple(sympy.Symbol(str(a)) for a in vdots)
    lhs = eqs.mass_matrix * sympy.Matrix(eqs.accelerations) - eqs.forcing
    for row, (got, want) in enumerate(zip(lhs, seed)):
        assert _vanishes(got - want), f"row {row}: {sympy.expand(got - want)}"
    alpha_t, coords = _space_alpha_t()
    assert eqs.coordinates == tuple(coords)
    assert all(_vanishes(e) for e in alpha_t * sympy.Matrix(eqs.kinematics) - sympy.Matrix(vs))


def test_rigid_body_quasi_form_passes_its_checks() -> None:
    """The emitted quasi form integrates the fall: parabola, energy and |Jω| (the default form,
    lagrange, is checked in test_systems, with agree_forms comparing the two)."""
    results = check_system(load(RIGID_BODY), "quasi")
    assert [r.check for r in results if not r.passed] == []
    assert any("h_squared" in r.check for r in results)


DISC = REPO / "systems" / "rolling_disc.yaml"
phi, th, phid, thd, g, R = sympy.symbols("phi theta phi_dot theta_dot g R")


def _disc_seed_rates() -> list[sympy.Expr]:
    """(2.273)-(2.275) solved for psi_ddot, phi_ddot, theta_ddot."""
    psidd = 2 * thd * phid / sympy.sin(phi)
    phidd = (
        -(
            4 * sympy.cos(phi) * g / R
            + 6 * sympy.sin(phi) * thd * psid
            + 5 * sympy.sin(phi) * sympy.cos(phi) * psid**2
        )
        / 5
    )
    thdd = (5 * sympy.sin(phi) * phid * psid - 3 * sympy.cos(phi) * psidd) / 3
    return [psidd, phidd, thdd]


def _at_random_state(expr: sympy.Expr, seed: int) -> float:
    import numpy as np

    rng = np.random.default_rng(seed)
    free = sorted(expr.free_symbols, key=str)
    values = {s: rng.uniform(0.3, 1.3) for s in free}
    return float(expr.xreplace(values))


def test_disc_minimal_form_is_2_273_to_2_275() -> None:
    eqs = load(DISC).derive("minimal")
    assert eqs.speed_names == ("psi_dot", "phi_dot", "theta_dot")  # x, y, z are dependent (det = 1)
    rates = eqs.mass_matrix.LUsolve(eqs.forcing)
    for got, want in zip(rates, _disc_seed_rates()):
        for seed in range(3):
            assert abs(_at_random_state(got - want, seed)) < 1e-9


def test_disc_multiplier_form_is_2_273_to_2_275_with_the_contact_force() -> None:
    eqs = load(DISC).derive("multipliers")
    plain = eqs.forcing.xreplace({sympy.Symbol("kb"): 0})  # the seed has no Baumgarte terms
    solved = eqs.mass_matrix.LUsolve(plain)  # x, y, z, psi, phi, theta accelerations, then λ
    x_ddot, y_ddot, z_ddot = solved[0], solved[1], solved[2]
    on_manifold = {
        sympy.Symbol("x_dot"): R
        * (
            psid * sympy.cos(psi) * sympy.cos(phi)
            - phid * sympy.sin(psi) * sympy.sin(phi)
            + thd * sympy.cos(psi)
        ),
        sympy.Symbol("y_dot"): R
        * (
            psid * sympy.sin(psi) * sympy.cos(phi)
            + phid * sympy.cos(psi) * sympy.sin(phi)
            + thd * sympy.sin(psi)
        ),
        sympy.Symbol("z_dot"): -R * sympy.cos(phi) * phid,
    }
    for got, want in zip(solved[3:6], _disc_seed_rates()):
        for seed in range(3):
            assert abs(_at_random_state((got - want).xreplace(on_manifold), seed)) < 1e-9
    mm = sympy.Symbol("m")
    lam_z, lam_x, lam_y = (
        solved[6],
        solved[7],
        solved[8],
    )  # constraint order: contact, roll_x, roll_y
    for got, want in ((-lam_x, mm * x_ddot), (-lam_y, mm * y_ddot), (-lam_z, mm * z_ddot - mm * g)):
        assert (
            abs(_at_random_state((got - want).xreplace(on_manifold), 4)) < 1e-9
        )  # (2.290)-(2.292)


def test_disc_case_1_of_table_2_1_is_impossible() -> None:
    """phi0 = 3 pi/4 with r_C = 0: steady motion needs psi_dot**2 < 0, as (2.281) predicts."""
    eqs = load(DISC).derive("minimal")
    phidd = eqs.mass_matrix.LUsolve(eqs.forcing)[1]
    r_c = 0
    steady = phidd.xreplace({phid: 0, thd: r_c / R * psid, phi: 3 * sympy.pi / 4})
    (psi_sq,) = sympy.solve(steady.subs(psid**2, sympy.Symbol("s")), sympy.Symbol("s"))
    assert float(psi_sq.subs({g: 9.81, R: 0.025})) < 0


DRIVEN_TRACK = """
name: driven_track
parameters: {m: 1.0}
coordinates: [x, y]
kinetic: m/2*(x_dot**2 + y_dot**2)
constraints:
  track: {nonholonomic: y_dot - sin(x)*x_dot + t*cos(y)}
"""


def test_the_acceleration_row_of_a_constraint_is_minus_its_velocity_bias() -> None:
    """A = (−sin x, 1), b = t cos y: −(Ȧ q̇ + ḃ) = cos(x) ẋ² − cos(y) + t sin(y) ẏ, written out
    here against the multiplier form's constraint row (velocity_bias, in SymEngine)."""
    eqs = loads(DRIVEN_TRACK).derive("multipliers")
    t, x, y, x_dot, y_dot = sympy.symbols("t x y x_dot y_dot")
    want = sympy.cos(x) * x_dot**2 - sympy.cos(y) + t * sympy.sin(y) * y_dot
    rng = random.Random(2)
    for _ in range(4):
        point = {s: rng.uniform(-1.5, 1.5) for s in (t, x, y, x_dot, y_dot)}
        got = float(eqs.forcing[2].subs(point))
        assert abs(got - float(want.subs(point))) <= 1e-12
