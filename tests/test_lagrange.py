"""Euler–Lagrange derivations against the seed's equations, symbolically."""

from __future__ import annotations

import sympy
from conftest import REPO

from eomgen.api import load


def _system(name: str, **overrides: float):  # type: ignore[no-untyped-def]
    return load(REPO / "systems" / f"{name}.yaml", overrides or None)


def _symbols(*names: str) -> list[sympy.Symbol]:
    return [sympy.Symbol(n) for n in names]


def test_spring_pendulum_equals_2_63() -> None:
    eqs = _system("spring_pendulum").derive()
    m, k, r0, g, r, th, rd, thd = _symbols("m", "k", "r0", "g", "r", "theta", "r_dot", "theta_dot")
    seed_m = sympy.Matrix([[m, 0], [0, r0 + r]])
    seed_f = sympy.Matrix(
        [m * g * sympy.cos(th) - k * r + m * (r0 + r) * thd**2, -2 * thd * rd - g * sympy.sin(th)]
    )
    # (2.63) is our system with the theta row divided by m (r0 + r)
    scale = sympy.diag(1, 1 / (m * (r0 + r)))
    assert sympy.simplify(scale * eqs.mass_matrix - seed_m) == sympy.zeros(2, 2)
    assert sympy.simplify(scale * eqs.forcing - seed_f) == sympy.zeros(2, 1)


def test_energy_function_is_t_plus_v_for_natural_systems() -> None:
    """(2.88): E = T + V when T is quadratic in the speeds."""
    eqs = _system("spring_pendulum").derive()
    m, k, r0, g, r, th, rd, thd = _symbols("m", "k", "r0", "g", "r", "theta", "r_dot", "theta_dot")
    t_plus_v = (
        m / 2 * (rd**2 + (r0 + r) ** 2 * thd**2) + k / 2 * r**2 - m * g * (r0 + r) * sympy.cos(th)
    )
    assert sympy.expand(eqs.outputs["energy"] - t_plus_v) == 0


def test_driven_pivot_swing_and_reaction_2_101_2_105() -> None:
    eqs = _system("pendulum_driven_pivot").derive()
    m, l, g, A, w, t, th, thd, thdd = _symbols(
        "m", "l", "g", "A", "w", "t", "theta", "theta_dot", "theta_ddot"
    )
    u_ddot = sympy.diff(A * sympy.sin(w * t), t, 2)
    swing = -(u_ddot * sympy.cos(th) + g * sympy.sin(th)) / l
    assert sympy.simplify(eqs.explicit_accelerations()[0] - swing) == 0
    reaction = m * (u_ddot + l * thdd * sympy.cos(th) - l * thd**2 * sympy.sin(th))
    assert sympy.simplify(eqs.outputs["k_xP"] - reaction) == 0


def test_free_pivot_momentum_2_98() -> None:
    eqs = _system("pendulum_free_pivot").derive()
    m, mp, l, th, xd, thd = _symbols("m", "mP", "l", "theta", "xP_dot", "theta_dot")
    momentum = eqs.outputs["momentum_x"].subs(mp, 0)  # (2.98) has no carriage mass
    assert sympy.simplify(momentum - m * (xd + l * thd * sympy.cos(th))) == 0


def test_well_potential_equation_of_example_2_17() -> None:
    eqs = _system("well_potential").derive()
    (x,) = _symbols("x")
    assert sympy.expand(eqs.explicit_accelerations()[0] - (3 * x**5 - 2 * x**3)) == 0


def test_bath_equations_2_185_2_186() -> None:
    eqs = _system("caldeira_leggett", n=4).derive()
    a = eqs.explicit_accelerations()
    q, Om, gam, wc = _symbols("q", "Omega", "gamma", "omega_c")
    b = [sympy.Symbol(f"b[{i}]") for i in range(1, 5)]
    k = gam**2
    assert sympy.simplify(a[0] - (-(Om**2) * q + sum(k * (bi - q) for bi in b))) == 0
    for i, bi in enumerate(b, start=1):
        omega_i = i * wc / 4
        assert sympy.simplify(a[i] - (-(omega_i**2) * (bi - q))) == 0


def test_chain_mass_and_stiffness_2_55_2_56() -> None:
    eqs = _system("mass_chain", n=4).derive()
    m, k = _symbols("m", "k")
    assert eqs.mass_matrix == sympy.eye(4) * m
    q = eqs.coordinates
    stiffness = -sympy.Matrix(eqs.forcing).jacobian(q)
    seed_k = sympy.Matrix(
        [[2 * k, -k, 0, 0], [-k, 2 * k, -k, 0], [0, -k, 2 * k, -k], [0, 0, -k, 2 * k]]
    )
    assert stiffness == seed_k


def test_damping_force_enters_as_generalized_force() -> None:
    eqs = _system("damped_pendulum").derive()
    m, g, l, c, th, thd = _symbols("m", "g", "l", "c", "theta", "theta_dot")
    assert sympy.expand(eqs.forcing[0] - (-m * g * l * sympy.sin(th) - c * thd)) == 0


def test_equations_render_as_latex_for_notebooks() -> None:
    latex = _system("spring_pendulum").derive()._repr_latex_()
    assert latex.startswith("$\\displaystyle") and latex.endswith("$")
    assert "\\ddot{r}" in latex and "\\ddot{\\theta}" in latex and "\\dot{\\theta}" in latex
    assert "\\cos" in latex and "\\sin" in latex
