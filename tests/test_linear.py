"""Equilibria, stability and linearisation against Section 2.6 and the seed's examples:
Theorems 2.1-2.3, Example 2.6 (Hamiltonian matrices), Example 2.18, the sleigh's linearisation
(2.8) and the rolling disc's straight-running stability (2.293)-(2.300)."""

from __future__ import annotations

import importlib

import numpy as np
import pytest
import sympy
from conftest import REPO

import eomgen
from eomgen.errors import SpecError
from eomgen.linear import (
    FirstOrder,
    base_form,
    default_point,
    eigenvalues,
    hamiltonian_defect,
    hamiltonian_matrix,
    linearize,
    operating_point,
    parameter_values,
    potential_equilibria,
    quadratic_approximation,
    require_steady,
    second_order_matrix,
    state_matrix,
    steady_motion,
    trim_states,
)
from eomgen.linear.equilibria import fixed_points
from eomgen.linear.sweep import Sweeper

SYSTEMS = REPO / "systems"


def _load(name: str, overrides: dict[str, float] | None = None) -> eomgen.System:
    return eomgen.load(SYSTEMS / f"{name}.yaml", overrides)


def _symbols(eqs: eomgen.Equations) -> dict[str, sympy.Symbol]:
    names = dict(zip(eqs.state_names, eqs.states))
    names.update({p.name: p for p in eqs.parameters})
    return names


# -- Example 2.18: a first-order system through the Python API ---------------------------------


def test_example_2_18_fixed_points_and_eigenvalues() -> None:
    """(2.181) is not a Lagrangian system, so it goes in as FirstOrder: the four fixed points
    (±π/2, ±π/2) with eigenvalues (1, 3), ±√3, ±√3 and (−1, −3)."""
    x, y = sympy.symbols("x y", real=True)
    system = FirstOrder(
        (x, y), (-2 * sympy.cos(x) - sympy.cos(y), -2 * sympy.cos(y) - sympy.cos(x))
    )
    points = trim_states(system)
    wrapped = {tuple(sympy.Mod(v + sympy.pi, 2 * sympy.pi) - sympy.pi for v in p) for p in points}
    half = sympy.pi / 2
    assert wrapped == {(half, half), (half, -half), (-half, half), (-half, -half)}
    want = {
        (half, half): {1: 1, 3: 1},
        (half, -half): {sympy.sqrt(3): 1, -sympy.sqrt(3): 1},
        (-half, half): {sympy.sqrt(3): 1, -sympy.sqrt(3): 1},
        (-half, -half): {-1: 1, -3: 1},
    }
    for point in wrapped:
        jac = system.jacobian().xreplace(dict(zip((x, y), point)))
        assert jac.eigenvals() == want[point]


def test_example_2_18_numerical_trim_from_a_start_point() -> None:
    x, y = sympy.symbols("x y", real=True)
    system = FirstOrder(
        (x, y), (-2 * sympy.cos(x) - sympy.cos(y), -2 * sympy.cos(y) - sympy.cos(x))
    )
    (found,) = trim_states(system, start=(-1.3, -1.8))
    assert np.allclose([float(v) for v in found], [-np.pi / 2, -np.pi / 2], atol=1e-12)


def test_example_2_18_from_its_system_file() -> None:
    """systems/first_order/example_2_18.yaml: `eomgen linearize` finds the same four fixed points
    with the eigenvalues of the seed, exactly."""
    model = eomgen.load(REPO / "systems" / "first_order" / "example_2_18.yaml").model
    points = fixed_points(FirstOrder(tuple(model.first_order), tuple(model.first_order.values())))
    half = sympy.pi / 2
    got = {p.exact: sorted(p.exact_eigenvalues, key=float) for p in points}
    r3 = sympy.sqrt(3)
    assert got == {
        (-half, -half): [-3, -1],  # the attractor
        (-half, half): [-r3, r3],
        (half, -half): [-r3, r3],
        (half, half): [1, 3],
    }
    assert all(
        np.allclose(sorted(p.eigenvalues.real), [float(v) for v in got[p.exact]]) for p in points
    )


# -- Theorems 2.1 and 2.2 --------------------------------------------------------------------


def test_theorem_2_1_spring_pendulum_equilibria() -> None:
    """∂V/∂q = 0 for V = k r²/2 − m g (r0 + r) cos θ: r = ±m g/k at θ = 0, π; the hanging one
    is the minimum of V (Theorem 2.2), the inverted one is not."""
    system = _load("spring_pendulum")
    found = potential_equilibria(system, parameter_values(system, {}))
    stretch = 1.0 * 9.81 / 40.0
    got = np.array([eq.coordinates for eq in found])
    assert np.allclose(got, [(-stretch, np.pi), (stretch, 0.0)], rtol=0, atol=1e-14)
    assert [eq.stable for eq in found] == [False, True]


def test_theorem_2_2_degenerate_minimum_of_the_well() -> None:
    """V = (x⁴ − x⁶)/2 of Example 2.17: x = 0 has V'' = 0 but V'''' = 12 > 0, a minimum;
    x = ±√(2/3) are maxima (V'' = −8/3)."""
    system = _load("well_potential")
    found = potential_equilibria(system, {})
    root = np.sqrt(2 / 3)
    assert [eq.coordinates[0] for eq in found] == pytest.approx([-root, 0.0, root], abs=1e-14)
    assert [eq.kind for eq in found] == ["not a minimum", "minimum", "not a minimum"]
    assert found[0].hessian_eigenvalues[0] == pytest.approx(-8 / 3, rel=1e-13)


def test_theorem_2_1_does_not_apply_with_forces_or_constraints() -> None:
    for name in ("damped_pendulum", "rolling_disc", "pendulum_driven_pivot"):
        system = _load(name)
        assert potential_equilibria(system, parameter_values(system, {})) == []


# -- Theorem 2.3 against the Jacobian route --------------------------------------------------


@pytest.mark.parametrize("name", ["spring_pendulum", "n_link_pendulum", "two_mass_relative"])
def test_theorem_2_3_quadratic_approximation_equals_jacobian(name: str) -> None:
    """M(q₀) and the Hessian of V give the same A as differentiating the full M q̈ = F."""
    system = _load(name)
    eqs = system.derive(base_form(system))
    values = parameter_values(system, {})
    (stable,) = [eq for eq in potential_equilibria(system, values) if eq.stable][:1]
    at = dict(zip(eqs.coordinates, stable.coordinates))
    mass, stiffness = quadratic_approximation(
        system.model.lagrangian, eqs.coordinates, eqs.speeds, at
    )
    numbers = {s: values[s] for s in eqs.parameters}
    quadratic = np.array(second_order_matrix(mass, stiffness).xreplace(numbers), dtype=float)
    x0 = np.concatenate([stable.coordinates, np.zeros(eqs.ns)])
    jacobian = linearize(eqs, x0, np.array(list(numbers.values()))).a
    assert np.max(np.abs(jacobian - quadratic)) <= 1e-12 * np.max(np.abs(quadratic))


# -- Example 2.6: Hamiltonian matrices ---------------------------------------------------------


def test_example_2_6_mass_chain_is_hamiltonian_with_symmetric_eigenvalues() -> None:
    """JH = (JH)ᵀ exactly for the chain's canonical matrix, its eigenvalues come in ±λ pairs
    and are ±iω with the chain's modal frequencies ω_j = 2√(k/m) sin(jπ/(2(n+1)))."""
    n = 5
    system = _load("mass_chain", {"n": n})
    eqs = system.derive("lagrange")
    mass, stiffness = quadratic_approximation(
        system.model.lagrangian, eqs.coordinates, eqs.speeds, dict.fromkeys(eqs.coordinates, 0)
    )
    h = hamiltonian_matrix(mass, stiffness)
    assert hamiltonian_defect(h) == sympy.zeros(2 * n, 2 * n)
    values = parameter_values(system, {})
    numeric = np.array(h.xreplace(values), dtype=float)
    lam = np.linalg.eigvals(numeric)
    assert max(np.min(np.abs(lam + one)) for one in lam) < 1e-12  # −λ is an eigenvalue too
    assert np.max(np.abs(lam.real)) < 1e-12
    k, m = values[sympy.Symbol("k")], values[sympy.Symbol("m")]
    omega = 2 * np.sqrt(k / m) * np.sin(np.arange(1, n + 1) * np.pi / (2 * (n + 1)))
    assert np.allclose(np.sort(lam.imag[lam.imag > 0]), omega, rtol=1e-12)


def test_example_2_6_form_2_58_needs_symmetric_inverse_mass_times_stiffness() -> None:
    """With p = q̇ as in (2.57)-(2.58), [[0, −M⁻¹K], [I, 0]] is Hamiltonian only when M⁻¹K is
    symmetric: true for the chain (M = m I), false for two_mass_relative (M not diagonal),
    whose canonical (q, p) matrix is Hamiltonian all the same."""
    system = _load("two_mass_relative")
    eqs = system.derive("lagrange")
    mass, stiffness = quadratic_approximation(
        system.model.lagrangian, eqs.coordinates, eqs.speeds, dict.fromkeys(eqs.coordinates, 0)
    )
    n = mass.shape[0]
    seed_form = sympy.Matrix.vstack(
        sympy.Matrix.hstack(sympy.zeros(n), -mass.inv() * stiffness),
        sympy.Matrix.hstack(sympy.eye(n), sympy.zeros(n)),
    )
    assert hamiltonian_defect(seed_form) != sympy.zeros(2 * n, 2 * n)
    assert hamiltonian_defect(hamiltonian_matrix(mass, stiffness)) == sympy.zeros(2 * n, 2 * n)


# -- the sleigh (Section 2.8) ------------------------------------------------------------------


def test_sleigh_linearisation_decouples_and_omega_decays() -> None:
    """About u = u*, ω = 0: u̇ = 0 and ω̇ = −m l u* ω/(J + m l²), decoupled."""
    system = _load("sleigh")
    eqs = system.derive("minimal")
    s = _symbols(eqs)
    u_star = sympy.Symbol("u_star", positive=True)
    point = {s["x"]: 0, s["y"]: 0, s["psi"]: 0, s["u"]: u_star, s["omega"]: 0}
    a = state_matrix(eqs, point)
    m, j, l = s["m"], s["J"], s["l"]
    speeds = a[eqs.nq :, eqs.nq :]
    assert speeds == sympy.Matrix([[0, 0], [0, -m * l * u_star / (j + m * l**2)]])
    assert a[eqs.nq :, : eqs.nq] == sympy.zeros(2, 3)


def test_sleigh_linear_model_does_not_conserve_energy() -> None:
    """Along δẋ = A δx the quadratic part of E = (m u² + (J + m l²) ω²)/2 changes at the rate
    δxᵀ ∇²E A δx = −m l u* δω²: the linear model dissipates, the nonlinear sleigh does not."""
    system = _load("sleigh")
    eqs = system.derive("minimal")
    s = _symbols(eqs)
    u_star = sympy.Symbol("u_star", positive=True)
    point = {s["x"]: 0, s["y"]: 0, s["psi"]: 0, s["u"]: u_star, s["omega"]: 0}
    a = state_matrix(eqs, point)
    energy = sympy.trigsimp(eqs.outputs["energy"])
    x = sympy.Matrix(eqs.states)
    gradient = sympy.Matrix([energy]).jacobian(x).xreplace(point)
    hessian = sympy.hessian(energy, list(x)).xreplace(point)
    assert (gradient * a).applyfunc(sympy.simplify) == sympy.zeros(1, 5)  # first order: 0
    rate = ((hessian * a + (hessian * a).T) / 2).applyfunc(sympy.simplify)
    want = sympy.zeros(5, 5)
    want[4, 4] = -s["m"] * s["l"] * u_star
    assert rate == want
    lin = linearize(eqs, np.array([0, 0, 0, 2.0, 0]), np.array(eqs.parameter_defaults))
    assert np.sort(lin.eigenvalues.real)[0] == pytest.approx(
        -1.0 * 0.1 * 2.0 / (0.1 + 0.01), rel=1e-13
    )


# -- the rolling disc (Section 2.10.6) ---------------------------------------------------------


def test_rolling_disc_xi_of_2_299_and_the_root_pattern() -> None:
    """Linearised on the minimal form about the steady motion (φ₀, ψ̇₀, θ̇₀), with g eliminated
    through the steady condition (2.274): det(sI − A) = s⁷ (s² + Ξ) with Ξ of (2.299). The
    seed's sixth-order det M(s) has roots {±iλ or ±λ, 0, 0, 0, 0}; x, y and z add three zeros."""
    system = _load("rolling_disc")
    eqs = system.derive("minimal")
    s = _symbols(eqs)
    phi0, psi0, theta0 = sympy.symbols("phi_0 psi_0 theta_0")
    r, g = s["R"], s["g"]
    point: dict[sympy.Symbol, sympy.Expr] = {
        s[n]: sympy.Integer(0) for n in ("x", "y", "psi", "theta", "phi_dot")
    }
    point.update(
        {s["z"]: -r * sympy.sin(phi0), s["phi"]: phi0, s["psi_dot"]: psi0, s["theta_dot"]: theta0}
    )
    roll = eqs.forcing.xreplace(point)[1]
    (g_steady,) = sympy.solve(roll, g)
    point[g] = g_steady
    a = state_matrix(eqs, point)
    lam = sympy.Symbol("lam")
    xi = (
        sympy.Rational(12, 5) * theta0**2
        + sympy.Rational(14, 5) * sympy.cos(phi0) * theta0 * psi0
        + psi0**2
        - 4 * g / (5 * r) * sympy.sin(phi0)
    )
    poly = sympy.Poly(a.charpoly(lam).as_expr(), lam)
    assert sympy.simplify(poly.as_expr() - lam**7 * (lam**2 + xi.xreplace({g: g_steady}))) == 0


def test_rolling_disc_case_2_roots_match_xi() -> None:
    """Table 2.1 case 2 (the first run): seven zero eigenvalues and ±i√Ξ."""
    system = _load("rolling_disc")
    eqs = system.derive("minimal")
    point = default_point(system, eqs, {})
    assert point.steady and point.origin.startswith("first run")
    values = eigenvalues(linearize(eqs, point.state, point.parameters).a)
    phi0, psi0, theta0 = point.state[4], point.state[6], point.state[8]
    r, g = 0.025, 9.81
    xi = (
        12 / 5 * theta0**2
        + 14 / 5 * np.cos(phi0) * theta0 * psi0
        + psi0**2
        - 4 * g / (5 * r) * np.sin(phi0)
    )
    assert np.sum(np.abs(values) < 1e-9) == 7
    assert np.sort(values.imag)[[0, -1]] == pytest.approx([-np.sqrt(xi), np.sqrt(xi)], rel=1e-10)
    assert np.max(np.abs(values.real)) < 1e-9


def test_rolling_disc_straight_running_threshold_2_300() -> None:
    """φ₀ = π/2, ψ̇₀ = 0: Ξ = 12/5 θ̇₀² − 4g/(5R), stable rolling for θ̇₀ > √(g/(3R)); the sweep
    finds the boundary there, with ±λ real below it and ±iλ above it."""
    system = _load("rolling_disc")
    eqs = system.derive("minimal")
    at = {"phi": "pi/2", "z": "-R", "theta_dot": "theta0_dot", "x_dot": "R*theta0_dot"}
    sweep = Sweeper(system, eqs, "theta0_dot", at, {}).run(5.0, 20.0, 16)
    r, g = 0.025, 9.81
    threshold = np.sqrt(g / (3 * r))
    assert sweep.boundaries == pytest.approx((threshold,), rel=1e-9)
    for value, row in zip(sweep.values, sweep.eigenvalues):
        xi = 12 / 5 * value**2 - 4 * g / (5 * r)
        nonzero = row[np.abs(row) > 1e-9]
        want = np.sqrt(abs(xi)) * (1j if xi > 0 else 1)
        assert np.sort_complex(nonzero) == pytest.approx(np.sort_complex([-want, want]), rel=1e-9)
    assert list(sweep.unstable) == [v < threshold for v in sweep.values]


def test_rolling_disc_steady_motion_by_fixing_the_spin_table_2_1() -> None:
    """Case 2 of Table 2.1: with φ₀ = 3π/4 and θ̇₀ = 73.422 fixed, ṡ = 0 gives ψ̇₀ = 3.671."""
    system = _load("rolling_disc")
    eqs = system.derive("minimal")
    values = parameter_values(system, {})
    at = {"phi": "3*pi/4", "z": "-R*sin(3*pi/4)", "theta_dot": "73.422", "psi_dot": "3"}
    start = operating_point(system, eqs, at, values)
    found = steady_motion(eqs, start, ["psi_dot"])
    assert found.state[6] == pytest.approx(3.671, abs=5e-4)
    require_steady(eqs, found)


# -- operating points are checked --------------------------------------------------------------


def test_refuses_a_point_that_is_not_an_equilibrium() -> None:
    system = _load("spring_pendulum")
    eqs = system.derive("lagrange")
    point = operating_point(system, eqs, {"theta": "0.3"}, parameter_values(system, {}))
    with pytest.raises(SpecError, match="not an equilibrium"):
        require_steady(eqs, point)


def test_refuses_speeds_that_violate_the_constraints() -> None:
    system = _load("rolling_disc")
    eqs = system.derive("minimal")
    at = {"phi": "pi/2", "z": "-R", "theta_dot": "10", "x_dot": "0.3"}
    with pytest.raises(SpecError, match=r"x_dot = 0\.3 violates the constraints"):
        operating_point(system, eqs, at, parameter_values(system, {}))


def test_a_holonomic_constraint_completes_the_dependent_coordinate() -> None:
    """The disc's contact z + R sin(phi) = 0 gives z = -R at phi = pi/2 (Newton, from z = 0)."""
    system = _load("rolling_disc")
    eqs = system.derive("minimal")
    point = operating_point(system, eqs, {"phi": "pi/2"}, parameter_values(system, {}))
    radius = next(p.default for p in system.model.parameters if p.name == "R")
    assert point.state[eqs.state_names.index("z")] == pytest.approx(-radius, rel=1e-14)


def test_refuses_a_holonomic_constraint_without_a_solution() -> None:
    """A four-bar whose ground link is longer than the other three together cannot close."""
    system = _load("four_bar_linkage")
    eqs = system.derive("minimal")
    with pytest.raises(SpecError, match=r"no solution .* constraint 'loop_x' = "):
        operating_point(system, eqs, {"q1": "0"}, parameter_values(system, {"d": 1.0}))


def test_a_kepler_circle_is_the_steady_motion_of_the_default_rule() -> None:
    """θ cyclic, θ̇ = 1.2 fixed from the first run: r = (κ/θ̇²)^(1/3), eigenvalues ±iθ̇, 0, 0."""
    system = _load("kepler")
    eqs = system.derive("lagrange")
    point = default_point(system, eqs, {})
    assert point.steady and point.state[0] == pytest.approx((1 / 1.2**2) ** (1 / 3), rel=1e-12)
    values = eigenvalues(linearize(eqs, point.state, point.parameters).a)
    assert np.sort(values.imag) == pytest.approx([-1.2, 0, 0, 1.2], abs=1e-12)


def test_the_compiled_arrays_replace_the_interpreted_ones_with_the_same_values(
    monkeypatch: pytest.MonkeyPatch,
) -> None:
    """The arrays are interpreted first and compiled after COMPILE_AFTER evaluations: the
    linearisation is the same on both sides of the switch (the rolling disc, minimal form)."""
    lin_module = importlib.import_module("eomgen.linear.linearize")
    eqs = eomgen.load(REPO / "systems" / "rolling_disc.yaml").derive("minimal")
    monkeypatch.setattr(lin_module, "COMPILE_AFTER", 6)
    p = np.array(eqs.parameter_defaults, float)
    rng = np.random.default_rng(5)
    x = rng.uniform(0.2, 0.8, size=eqs.nx)
    interpreted = lin_module.linearize(eqs, x, p)  # a few evaluations, below the switch
    compiled = lin_module._compiled(eqs)
    assert 0 < compiled.evaluations < 6
    interpreter = compiled.function
    for _ in range(3):
        again = lin_module.linearize(eqs, x, p)
    assert compiled.evaluations > 6 and compiled.function is not interpreter
    for name in ("a", "b", "c", "d"):
        want, got = getattr(interpreted, name), getattr(again, name)
        scale = max(1.0, float(np.max(np.abs(want), initial=0.0)))
        assert np.allclose(got, want, rtol=1e-12, atol=1e-12 * scale)
