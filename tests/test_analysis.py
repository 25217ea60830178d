"""Reproductions of the seed's analyses: Poisson brackets (2.137)–(2.140) and Kepler
(Example 2.15), conservation (2.87)–(2.92), Frobenius integrability (Examples 2.2, 2.3) and
time reversal (Examples 2.16, 2.18, the sleigh of 2.8.1)."""

from __future__ import annotations

import itertools
from pathlib import Path

import numpy as np
import pytest
import sympy
from conftest import REPO

from eomgen.analysis.brackets import canonical, poisson_bracket
from eomgen.analysis.conservation import conservation
from eomgen.analysis.integrability import classify, integrability
from eomgen.analysis.reversibility import first_order, reversibility
from eomgen.api import load
from eomgen.derive.forms import derive
from eomgen.errors import SpecError
from eomgen.model import Model


def _system(tmp_path: Path, text: str) -> Model:
    path = tmp_path / "s.yaml"
    path.write_text(text)
    return load(path).model


# -- Poisson brackets ------------------------------------------------------------------------

Q = sympy.symbols("q1 q2")
P = sympy.symbols("p1 p2")
F = Q[0] ** 2 * P[1] + sympy.sin(Q[1]) * P[0]
G = P[0] * P[1] + Q[0] * Q[1]
H = (P[0] ** 2 + P[1] ** 2) / 2 + Q[0] ** 4 * Q[1]


def _pb(f: sympy.Expr, g: sympy.Expr) -> sympy.Expr:
    return poisson_bracket(f, g, Q, P)


def test_bracket_of_canonical_coordinates() -> None:
    for i, j in itertools.product(range(2), repeat=2):
        assert _pb(Q[i], P[j]) == (1 if i == j else 0)
        assert _pb(Q[i], Q[j]) == 0 and _pb(P[i], P[j]) == 0


def test_bracket_properties_2_138() -> None:
    a, b = sympy.symbols("alpha beta")
    assert sympy.expand(_pb(F, G) + _pb(G, F)) == 0
    assert sympy.expand(_pb(a * F + b * G, H) - a * _pb(F, H) - b * _pb(G, H)) == 0
    assert sympy.expand(_pb(F * G, H) - F * _pb(G, H) - _pb(F, H) * G) == 0
    jacobi = _pb(F, _pb(G, H)) + _pb(G, _pb(H, F)) + _pb(H, _pb(F, G))
    assert sympy.expand(jacobi) == 0


def test_canonical_equations_2_140_on_kepler() -> None:
    can = canonical(load(REPO / "systems" / "kepler.yaml").model)
    assert can is not None
    r, theta = can.q
    p_r, p_theta = can.p
    kappa = sympy.Symbol("kappa")
    assert sympy.simplify(can.hamiltonian - ((p_r**2 + p_theta**2 / r**2) / 2 - kappa / r)) == 0
    for q, p in zip(can.q, can.p, strict=True):
        assert can.bracket(p, can.hamiltonian) == -sympy.diff(can.hamiltonian, q)
        assert can.bracket(q, can.hamiltonian) == sympy.diff(can.hamiltonian, p)
    # q̇ = ∂H/∂p reproduces the Legendre map: p_r = r_dot, p_theta = r**2 theta_dot
    assert can.bracket(r, can.hamiltonian) == p_r
    assert sympy.simplify(can.bracket(theta, can.hamiltonian) - p_theta / r**2) == 0
    assert can.bracket(p_theta, can.hamiltonian) == 0  # p_theta is conserved


def _levi_civita(i: int, j: int, k: int) -> int:
    return int(sympy.LeviCivita(i, j, k))


def test_kepler_spatial_cartesian_algebra() -> None:
    """Example 2.15 in space, Cartesian (x, y, z): H = |p|²/2 − κ/r, angular momentum
    L = r × p (the seed's H), Laplace–Runge–Lenz K = p × L − κ r̂, and the seed's
    'Hamiltonian vector' W = p − κ (L × r)/(|L|² r), all exact."""
    kappa = sympy.Symbol("kappa", positive=True)
    q = sympy.symbols("x y z", real=True)
    p = sympy.symbols("p_x p_y p_z", real=True)
    rv, pv = sympy.Matrix(q), sympy.Matrix(p)
    r = sympy.sqrt(rv.dot(rv))
    ham = pv.dot(pv) / 2 - kappa / r
    ang = rv.cross(pv)
    lrl = pv.cross(ang) - kappa * rv / r
    hamilton = pv - kappa * ang.cross(rv) / (ang.dot(ang) * r)

    def pb(f: sympy.Expr, g: sympy.Expr) -> sympy.Expr:
        return sympy.simplify(poisson_bracket(f, g, q, p))

    for i in range(3):
        assert pb(ang[i], ham) == 0
        assert pb(lrl[i], ham) == 0
        assert pb(hamilton[i], ham) == 0
    for i, j in itertools.product(range(3), repeat=2):
        eps = [_levi_civita(i, j, k) for k in range(3)]
        assert pb(ang[i], ang[j]) == sympy.simplify(sum(e * ang[k] for k, e in enumerate(eps)))
        assert pb(ang[i], lrl[j]) == sympy.simplify(sum(e * lrl[k] for k, e in enumerate(eps)))
        want = -2 * ham * sum(e * ang[k] for k, e in enumerate(eps))
        assert sympy.simplify(pb(lrl[i], lrl[j]) - want) == 0


def test_kepler_file_integrals_commute_with_h(tmp_path: Path) -> None:
    """systems/kepler.yaml proposes p_theta and K = (K_x, K_y) (planar, polar): all pass
    (2.139); r_dot, proposed in a copy, does not."""
    text = (REPO / "systems" / "kepler.yaml").read_text()
    report = conservation(load(REPO / "systems" / "kepler.yaml").model)
    verdicts = {i.name: (i.verdict, i.rate) for i in report.integrals}
    assert verdicts == dict.fromkeys(("p_theta", "K_x", "K_y"), ("conserved", 0))
    wrong = text.replace("  integrals:\n", "  integrals:\n    radial: r_dot\n")
    (radial, *_) = conservation(_system(tmp_path, wrong)).integrals
    r, p_theta, kappa = sympy.symbols("r p_theta kappa")
    assert radial.verdict == "not conserved"
    assert sympy.simplify(radial.rate - (p_theta**2 / r**3 - kappa / r**2)) == 0


# -- conservation ----------------------------------------------------------------------------


def test_energy_function_and_rates() -> None:
    damped = load(REPO / "systems" / "damped_pendulum.yaml").model
    e = conservation(damped).energy
    m, l, g, c, theta, w = sympy.symbols("m l g c theta theta_dot")
    assert sympy.simplify(e.function - (m * l**2 * w**2 / 2 - m * g * l * sympy.cos(theta))) == 0
    assert sympy.simplify(e.rate + c * w**2) == 0 and not e.conserved
    for name in ("kepler", "sleigh", "rolling_disc", "pendulum_free_pivot"):
        assert conservation(load(REPO / "systems" / f"{name}.yaml").model).energy.conserved, name
    driven = conservation(load(REPO / "systems" / "pendulum_driven_pivot.yaml").model).energy
    assert not driven.conserved and driven.reasons == ("L depends explicitly on time (rheonomic)",)


def test_cyclic_momenta_holonomic_and_nonholonomic() -> None:
    free = conservation(load(REPO / "systems" / "pendulum_free_pivot.yaml").model).cyclic
    assert [(c.coordinate, c.verdict) for c in free] == [("xP", "conserved")]
    m, mp, l, th, xd, thd = sympy.symbols("m mP l theta xP_dot theta_dot")
    assert sympy.simplify(free[0].momentum - ((m + mp) * xd + m * l * thd * sympy.cos(th))) == 0
    sleigh = conservation(load(REPO / "systems" / "sleigh.yaml").model).cyclic
    assert {c.coordinate: c.verdict for c in sleigh} == dict.fromkeys(
        ("x", "y", "psi"), "not necessarily conserved"
    )
    lam, psi, ll = sympy.symbols("lambda_skate psi l")
    assert [c.rate for c in sleigh] == [lam * sympy.sin(psi), -lam * sympy.cos(psi), ll * lam]


def test_time_dependent_integral_and_constrained_limits(tmp_path: Path) -> None:
    """x − p t/m of a free particle: {F, H} = p/m and ∂F/∂t = −p/m cancel (2.139). On the
    sleigh, u = ẋ cos ψ + ẏ sin ψ is not reached by the skate reaction and is not
    conserved (u̇ = l ω² on the constraint); T is reached by it: undetermined."""
    free = "name: s\nparameters: {m: {value: 2}}\ncoordinates: [x]\nkinetic: m*x_dot**2/2\n"
    free += "analysis:\n  integrals:\n    F: x - p_x*t/m\n    G: x\n"
    f, g = conservation(_system(tmp_path, free)).integrals
    assert (f.verdict, f.rate) == ("conserved", 0)
    assert g.verdict == "not conserved" and g.rate == sympy.Symbol("p_x") / sympy.Symbol("m")
    sleigh = (
        (REPO / "systems" / "sleigh.yaml")
        .read_text()
        .replace(
            "checks:\n",
            "analysis:\n  integrals: {u_int: u, T_int: m/2*(x_dot**2 + y_dot**2)}\nchecks:\n",
            1,
        )
    )
    u_int, t_int = conservation(_system(tmp_path, sleigh)).integrals
    assert u_int.verdict == "not conserved"
    assert t_int.verdict == "undetermined" and "skate" in t_int.reason


def test_integral_key_errors_are_located(tmp_path: Path) -> None:
    text = (
        "name: s\ncoordinates: [x]\nkinetic: x_dot**2/2\nanalysis:\n  integrals:\n    F: x_ddot\n"
    )
    with pytest.raises(SpecError, match="uses accelerations") as info:
        conservation(_system(tmp_path, text))
    assert info.value.location is not None and info.value.location.line == 6
    with pytest.raises(SpecError, match="unknown key 'integral'"):
        _system(tmp_path, text.replace("integrals:", "integral:"))


# -- integrability ---------------------------------------------------------------------------

EXAMPLE_2_2 = """\
name: example_2_2
coordinates: [q1, q2, q3]
kinetic: (q1_dot**2 + q2_dot**2 + q3_dot**2)/2
constraints:
  c: {nonholonomic: (q2**2 - q1**2 - q3)*q1_dot + (q3 - q2**2 - q1*q2)*q2_dot + q1*q3_dot}
"""

EXAMPLE_2_3 = """\
name: vertical_disc
parameters:
  r: {value: 0.3}
coordinates: [x, y, theta, psi]
kinetic: (x_dot**2 + y_dot**2 + theta_dot**2 + psi_dot**2)/2
constraints:
  along_x: {nonholonomic: x_dot - r*theta_dot*cos(psi)}
  along_y: {nonholonomic: y_dot - r*theta_dot*sin(psi)}
"""


def test_example_2_2_integrable_only_on_2_21(tmp_path: Path) -> None:
    (result,) = integrability(_system(tmp_path, EXAMPLE_2_2))
    q1, q2, q3 = sympy.symbols("q1 q2 q3")
    surface = q1**2 - q1 * q2 + q2**2 - q3  # (2.21)
    assert result.verdict == "integrable only on a surface"
    assert sympy.expand(result.condition[0] - surface) == 0  # ω ∧ dω vanishes exactly there
    (s,) = result.surfaces
    assert s.variable == q3 and s.solutions == (q1**2 - q1 * q2 + q2**2,)
    assert s.satisfies_constraint  # substituting (2.21) in (2.20) gives 0
    q = [sympy.Function(n)(sympy.Symbol("t")) for n in ("a", "b")]
    z = q[0] ** 2 - q[0] * q[1] + q[1] ** 2
    t = sympy.Symbol("t")
    lhs = (
        (q[1] ** 2 - q[0] ** 2 - z) * q[0].diff(t)
        + (z - q[1] ** 2 - q[0] * q[1]) * q[1].diff(t)
        + q[0] * z.diff(t)
    )
    assert sympy.expand(lhs) == 0


def test_example_2_3_vertical_disc(tmp_path: Path) -> None:
    along_x, along_y, both = integrability(_system(tmp_path, EXAMPLE_2_3))
    x, y, theta, psi, r = sympy.symbols("x y theta psi r")
    assert both.verdict == "not integrable"
    for result, factor, roots, equivalents in (
        (along_x, sympy.sin(psi), (0, sympy.pi), (x - r * theta, x + r * theta)),
        (along_y, sympy.cos(psi), (sympy.pi / 2, 3 * sympy.pi / 2), (y - r * theta, y + r * theta)),
    ):
        assert result.verdict == "integrable only on a surface"  # ψ = kπ, resp. π/2 + kπ
        (s,) = result.surfaces
        assert s.factor == factor and s.variable == psi and s.solutions == roots
        assert [sympy.expand(h - e) for h, e in zip(s.holonomic, equivalents)] == [0, 0]


def test_integrable_constraint_gets_holonomic_equivalent() -> None:
    x, y, z = sympy.symbols("x y z")
    result = classify(["circle"], [[x * z, y * z, 0]], [x, y, z])  # z (x dx + y dy) = 0
    assert result.verdict == "integrable" and result.condition == ()
    assert result.holonomic is not None
    assert (
        sympy.simplify(sympy.diff(result.holonomic, x) / sympy.diff(result.holonomic, y) - x / y)
        == 0
    )


def test_surface_on_a_transcendental_condition() -> None:
    """dx + (x − cos y − y) dz: ω ∧ dω = sin y − 1, zero on y = π/2, where the restricted
    form integrates with β = 1/(x − π/2)."""
    x, y, z = sympy.symbols("x y z")
    result = classify(["w"], [[1, 0, x - sympy.cos(y) - y]], [x, y, z])
    (s,) = result.surfaces
    assert s.factor == sympy.sin(y) - 1 and s.solutions == (sympy.pi / 2,)
    (h,) = s.holonomic
    assert h is not None
    grad = [sympy.diff(h, v) for v in (x, z)]
    assert sympy.simplify(grad[1] / grad[0] - (x - sympy.pi / 2)) == 0


@pytest.mark.parametrize("name", ["sleigh", "rolling_disc", "ball_turntable"])
def test_nonholonomic_files_are_not_integrable(name: str) -> None:
    results = integrability(load(REPO / "systems" / f"{name}.yaml").model)
    for r in results:
        if not r.declared_holonomic:
            assert r.verdict != "integrable", r.names
    assert results[-1].verdict == "not integrable"


# -- time reversal ---------------------------------------------------------------------------


def test_example_2_16_pendulum_reversible_damped_not() -> None:
    damped = load(REPO / "systems" / "damped_pendulum.yaml")
    result = reversibility(damped.model)
    assert not result.reversible and result.reversible_when == (sympy.Symbol("c"),)
    lossless = load(REPO / "systems" / "damped_pendulum.yaml", {"c": 0})
    result = reversibility(lossless.model)
    assert result.reversible and result.mismatch == 0.0


def test_turning_turntable_breaks_reversal() -> None:
    """The rolling constraint r_G_dot + a ω × k = Ω k × r_G (2.241) is not invariant under
    q̇ → −q̇ unless Ω = 0: not reversible for general Ω although the file's default is 0;
    held at Ω = 0 it is."""
    path = REPO / "systems" / "ball_turntable.yaml"
    result = reversibility(load(path).model)
    assert not result.reversible and result.mismatch > 0.1
    assert result.reversible_when == (sympy.Symbol("Omega"),)
    still = reversibility(load(path, {"Omega": 0.0}).model)
    assert still.reversible and still.mismatch == 0.0 and still.held == ("Omega",)


def test_example_2_18_reversible_with_an_attractor() -> None:
    """(2.181) via the Python API: reversible under (x, y) → (−x, −y), t → −t, not under
    the identity; the fixed point (−π/2, −π/2) has eigenvalues (−1, −3): an attractor."""
    x, y, t = sympy.symbols("x y t")
    f = [-2 * sympy.cos(x) - sympy.cos(y), -2 * sympy.cos(y) - sympy.cos(x)]
    assert first_order([x, y], f, t, {x: -x, y: -y}).reversible
    assert not first_order([x, y], f, t, {}).reversible
    jac = sympy.Matrix(f).jacobian([x, y]).subs({x: -sympy.pi / 2, y: -sympy.pi / 2})
    assert sorted(jac.eigenvals()) == [-3, -1]


def test_example_2_18_from_its_file() -> None:
    """systems/first_order/example_2_18.yaml: (2.181) written as ẋ = f(x) in the spec."""
    a = load(REPO / "systems" / "first_order" / "example_2_18.yaml").analyse()
    assert a.involution is not None and a.involution.reversible and a.involution.exact
    assert not a.reversal.reversible and a.conservation is None
    half, s3 = sympy.pi / 2, sympy.sqrt(3)
    kinds = {fp.point: (fp.eigenvalues, fp.kind) for fp in a.fixed_points}
    assert kinds == {
        (half, half): ((1, 3), "repeller"),
        (half, 3 * half): ((-s3, s3), "saddle"),
        (3 * half, half): ((-s3, s3), "saddle"),
        (3 * half, 3 * half): ((-3, -1), "attractor"),  # (−π/2, −π/2) modulo 2π
    }


FIRST = "name: s\ncoordinates: [x, y]\nfirst_order:\n  x: -y\n"


@pytest.mark.parametrize(
    ("text", "message", "line"),
    [
        (FIRST + "  y: x\nkinetic: x_dot**2/2\n", "'kinetic' cannot be given beside", 6),
        (FIRST, "first_order gives no rate for 'y'", 3),
        (FIRST + "  y: x_dot\n", "the rate of 'y' uses a speed", 5),
    ],
)
def test_first_order_errors_are_located(tmp_path: Path, text: str, message: str, line: int) -> None:
    with pytest.raises(SpecError, match=message) as info:
        _system(tmp_path, text)
    assert info.value.location is not None and info.value.location.line == line


def test_first_order_files_have_only_the_first_order_form(tmp_path: Path) -> None:
    model = _system(tmp_path, FIRST + "  y: x\n")
    assert derive(model).form == "first_order"
    with pytest.raises(SpecError, match="has no lagrange form") as info:
        derive(model, "lagrange")
    assert info.value.location is not None and info.value.location.line == 3


def test_sleigh_reversible_with_invariant_reaction_2_228() -> None:
    model = load(REPO / "systems" / "sleigh.yaml").model
    result = reversibility(model)
    assert result.reversible and result.outputs["F_r"] == "even"
    assert result.outputs["speed"] == "odd" and result.outputs["yaw_rate"] == "odd"
    # on the constraint the reaction is m J u ω / (J + m l²) (2.228), even in (u, ω)
    eqs = derive(model)
    m, j, l = 1.0, 0.1, 0.1
    rng = np.random.default_rng(3)
    f_r = eqs.outputs["F_r"]
    solved = eqs.mass_matrix.LUsolve(eqs.forcing)
    values = dict(zip(eqs.unknowns, solved, strict=True))
    for _ in range(4):
        psi, u, w = rng.uniform(-1, 1, 3)
        state = {
            sympy.Symbol("psi"): psi,
            sympy.Symbol("x_dot"): u * np.cos(psi) - l * w * np.sin(psi),
            sympy.Symbol("y_dot"): u * np.sin(psi) + l * w * np.cos(psi),
            sympy.Symbol("psi_dot"): w,
            **dict(zip(eqs.parameters, eqs.parameter_defaults, strict=True)),
        }
        got = float(f_r.xreplace(values).xreplace(state).evalf())
        assert got == pytest.approx(m * j * u * w / (j + m * l**2), rel=1e-12)


def test_user_involution_from_the_file(tmp_path: Path) -> None:
    """V(x) = x³ is not even: (x, ẋ) → (−x, ẋ) fails; x⁴ passes."""
    text = (
        "name: s\ncoordinates: [x]\nkinetic: x_dot**2/2\npotential: POT\n"
        "analysis:\n  involution: {x: -x}\n"
    )
    assert reversibility(_system(tmp_path, text.replace("POT", "x**4")), standard=False).reversible
    assert not reversibility(
        _system(tmp_path, text.replace("POT", "x**3")), standard=False
    ).reversible
    with pytest.raises(SpecError, match="not an involution"):
        reversibility(_system(tmp_path, text.replace("-x}", "2*x}").replace("POT", "x**2")), False)


def test_a_bad_integral_is_reported_on_load(tmp_path: Path) -> None:
    """`eomgen derive` (through load) catches a bad proposed integral, not only `analyse`."""
    path = tmp_path / "bad.yaml"
    path.write_text(
        "name: bad\ncoordinates: [x]\nkinetic: x_dot**2/2\nanalysis:\n  integrals: {E2: x_ddot*2}\n",
        encoding="utf-8",
    )
    with pytest.raises(SpecError) as info:
        load(path)
    assert "uses accelerations" in info.value.message
    assert info.value.location is not None
    assert (info.value.location.line, info.value.location.column) == (5, 19)
