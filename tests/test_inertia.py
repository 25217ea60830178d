"""eomgen.inertia against sections 2.2.3 (Example 2.1), 2.2.6 and 2.10.1 of the seed."""

from __future__ import annotations

import math

import numpy as np
import pytest
import sympy
from sympy import cos, sin

from eomgen.inertia import (
    Body,
    change_of_frame,
    combine,
    parallel_axis,
    principal_planar,
    rigid_body_kinetic_energy,
)
from eomgen.kinematics import euler_sequence, rotation_y, skew

m, L = sympy.symbols("m L", positive=True)
x, y, z = sympy.symbols("x y z")
J_G = sympy.Matrix(3, 3, lambda i, j: sympy.Symbol(f"J{min(i, j)}{max(i, j)}"))

# Example 2.1: x forward, y to the rider's right, z down; b from the rear contact along x,
# h above the ground, so the mass centres are at (b, 0, -h).
MOTORCYCLE = Body(200, [0.75, 0, -0.55], np.array([[10, 0, 2], [0, 45, 0], [2, 0, 35]]))
RIDER = Body(80, [0.60, 0, -0.90], np.diag([6.5, 6.5, 4.0]))


def test_parallel_axis_2_13_is_the_sum_of_2_7_over_a_point_mass() -> None:
    """The added term is the inertia (2.7) of a point mass m at r = (x, y, z)."""
    point_mass = m * sympy.Matrix(
        [
            [y**2 + z**2, -x * y, -x * z],
            [-x * y, x**2 + z**2, -y * z],
            [-x * z, -y * z, x**2 + y**2],
        ]
    )
    assert sympy.expand(parallel_axis(J_G, m, [x, y, z]) - J_G - point_mass) == sympy.zeros(3, 3)
    numeric = parallel_axis(np.eye(3), 2.0, np.array([1.0, 0.0, 0.0]))
    assert isinstance(numeric, np.ndarray)
    np.testing.assert_allclose(numeric, np.diag([1.0, 3.0, 3.0]))


def test_change_of_frame_2_14_gives_the_disc_inertia_2_259() -> None:
    """J_G = R_I J_ref R_Iᵀ (2.259) is (2.14) with R = R_Iᵀ, the inertial axes being final."""
    psi, phi, theta, R = sympy.symbols("psi phi theta R")
    R_I = euler_sequence("zxz", psi, phi, theta)
    J_ref = sympy.diag(m * R**2 / 4, m * R**2 / 4, m * R**2 / 2)  # (2.257)
    s_psi, c_psi, s_phi, c_phi = sin(psi), cos(psi), sin(phi), cos(phi)
    printed = (
        m
        * R**2
        / 4
        * sympy.Matrix(
            [
                [s_psi**2 * s_phi**2 + 1, -c_psi * s_psi * s_phi**2, s_phi * s_psi * c_phi],
                [-c_psi * s_psi * s_phi**2, 1 + c_psi**2 * s_phi**2, -s_phi * c_psi * c_phi],
                [s_phi * s_psi * c_phi, -s_phi * c_psi * c_phi, 1 + c_phi**2],
            ]
        )
    )
    J = change_of_frame(J_ref, R_I.T)
    assert (J - printed).applyfunc(lambda e: sympy.expand(e.rewrite(sympy.exp))).is_zero_matrix


def test_principal_planar_2_15_are_the_eigenvalues_and_mu_the_principal_axes() -> None:
    J_phi, J_psi, J_pp = sympy.symbols("J_phi J_psi J_phipsi")
    J1, J2, mu = principal_planar(J_phi, J_psi, J_pp)
    assert sympy.expand(J1 + J2 - (J_phi + J_psi)) == 0  # trace
    assert sympy.expand(J1 * J2 - (J_phi * J_psi - J_pp**2)) == 0  # determinant
    # Turning the x and z axes by μ about y, (2.14) with (2.158), diagonalises the inertia.
    J = np.array([[20.0, 0, 3.0], [0, 50.0, 0], [3.0, 0, 35.0]])
    J1, J2, mu = principal_planar(J[0, 0], J[2, 2], J[0, 2])
    principal = change_of_frame(J, np.array(rotation_y(mu), dtype=float))
    np.testing.assert_allclose(principal, np.diag([J1, 50.0, J2]), atol=1e-12)
    # Seed: J_φψ > 0 and J_φ < J_ψ, "a typical motorcycle scenario", has μ > 0.
    assert mu > 0


def test_example_2_1_motorcycle_and_rider() -> None:
    total = combine([MOTORCYCLE, RIDER])
    assert total.mass == 280
    np.testing.assert_allclose(total.centre, [99 / 140, 0, -0.65], atol=1e-15)
    assert round(total.centre[0], 2) == 0.71  # b^{M+R}; the exact value is 0.7071
    assert round(-total.centre[2], 2) == 0.65  # h^{M+R}
    # Printed [[23.5, 0, -1], [0, 59.8, 0], [-1, 0, 40.3]]: 59.8 and 40.3 are rounded from
    # 837/14 = 59.786 and 282/7 = 40.286, but 23.5 and -1 are exact (see the next test).
    np.testing.assert_allclose(
        np.round(total.inertia, 1), [[23.5, 0, -1], [0, 59.8, 0], [-1, 0, 40.3]], atol=1e-12
    )
    J = total.inertia
    J1, J2, mu = principal_planar(J[0, 0], J[2, 2], J[0, 2])
    assert round(J1, 1) == 23.4  # 23.44
    assert round(J2, 1) == 40.3  # 40.35 (40.345...)
    assert round(math.degrees(mu), 1) == -3.4  # −3.397°


def test_example_2_1_exactly() -> None:
    """With exact inputs the sums are exact: J_xx = 47/2 and J_xz = −1 are not rounded.

    With z up (mass centres at +h) J_xz would be +5: the seed's axes have z down.
    """
    q = sympy.Rational
    bodies = [
        Body(200, [q("0.75"), 0, q("-0.55")], sympy.Matrix([[10, 0, 2], [0, 45, 0], [2, 0, 35]])),
        Body(80, [q("0.6"), 0, q("-0.9")], sympy.diag(q("6.5"), q("6.5"), 4)),
    ]
    total = combine(bodies)
    assert total.mass == 280
    assert total.centre == sympy.Matrix([q(99, 140), 0, q(-13, 20)])
    assert total.inertia == sympy.Matrix(
        [[q(47, 2), 0, -1], [0, q(837, 14), 0], [-1, 0, q(282, 7)]]
    )
    z_up = [Body(b.mass, [b.centre[0], 0, -b.centre[2]], b.inertia) for b in bodies]
    assert combine(z_up).inertia[0, 2] == 5


def test_combine_two_half_rods_is_one_rod() -> None:
    """Two halves (m/2, length L/2, centres at ±L/4) make the rod's m L²/12 about its centre."""
    half = sympy.diag(0, m / 2 * (L / 2) ** 2 / 12, m / 2 * (L / 2) ** 2 / 12)
    total = combine([(m / 2, [-L / 4, 0, 0], half), (m / 2, [L / 4, 0, 0], half)])
    assert total.mass == m
    assert total.centre == sympy.zeros(3, 1)
    assert sympy.simplify(
        total.inertia - sympy.diag(0, m * L**2 / 12, m * L**2 / 12)
    ).is_zero_matrix
    with pytest.raises(ValueError, match="at least one body"):
        combine([])


def test_kinetic_energy_2_29_and_about_a_fixed_point_2_30() -> None:
    """A body turning about a fixed point O with G at r from O: v_G = ω × r, and (2.29)
    equals ½ ωᵀ J_O ω (2.30) with J_O from the parallel-axis theorem (2.13)."""
    omega = sympy.Matrix(sympy.symbols("w1:4"))
    r = sympy.Matrix([x, y, z])
    v_G = skew(omega) * r
    T = rigid_body_kinetic_energy(m, v_G, omega, J_G)
    assert sympy.expand(T - (m / 2 * v_G.dot(v_G) + (omega.T * J_G * omega)[0] / 2)) == 0
    T_O = (omega.T * parallel_axis(J_G, m, r) * omega)[0] / 2
    assert sympy.expand(T - T_O) == 0
    numeric = rigid_body_kinetic_energy(2.0, [1.0, 2.0, 0.0], [0.0, 0.0, 3.0], np.diag([1, 1, 4]))
    assert isinstance(numeric, float)
    assert numeric == pytest.approx(0.5 * 2 * 5 + 0.5 * 4 * 9)
