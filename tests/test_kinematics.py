"""eomgen.kinematics against section 2.5 of the seed and the rolling disc of section 2.10."""

from __future__ import annotations

import numpy as np
import pytest
import sympy
from sympy import cos, sin

from eomgen.kinematics import (
    SEQUENCES,
    angular_velocity_body,
    angular_velocity_space,
    axis_angle,
    euler_sequence,
    homogeneous,
    homogeneous_inverse,
    rodrigues,
    rotation,
    rotation_x,
    rotation_y,
    rotation_z,
    skew,
    transform_point,
    transform_vector,
    unskew,
)

psi, phi, theta = ANGLES = sympy.symbols("psi phi theta")
psi_d, phi_d, theta_d = SPEEDS = sympy.symbols("psi_dot phi_dot theta_dot")
E_X, E_Y, E_Z = (sympy.Matrix(v) for v in ([1, 0, 0], [0, 1, 0], [0, 0, 1]))
a = sympy.Matrix(sympy.symbols("a1:4"))
b = sympy.Matrix(sympy.symbols("b1:4"))
RNG = np.random.default_rng(20240601)


def is_zero(M: sympy.Matrix) -> bool:
    """Exact test of a trigonometric identity: in exponentials it expands to 0 (fast)."""
    return bool(M.applyfunc(lambda e: sympy.expand(e.rewrite(sympy.exp))).is_zero_matrix)


def as_float(M: sympy.Matrix) -> np.ndarray:
    return np.array(M.evalf(), dtype=float)


def random_rotation() -> sympy.Matrix:
    return euler_sequence("zxy", *RNG.uniform(-np.pi, np.pi, 3))


def test_skew_is_the_cross_product_and_unskew_inverts_it() -> None:
    """(2.154) with (2.162): S(a) b = a × b."""
    assert skew(a) * b - a.cross(b) == sympy.zeros(3, 1)
    assert skew(a) + skew(a).T == sympy.zeros(3, 3)
    assert unskew(skew(a)) == a
    assert skew([1, 2, 3]) == sympy.Matrix([[0, -3, 2], [3, 0, -1], [-2, 1, 0]])
    with pytest.raises(ValueError, match="3-vector"):
        skew([1, 2])
    with pytest.raises(ValueError, match="3×3"):
        unskew(sympy.eye(2))


# (2.156)–(2.158) as printed
PRINTED_2_156 = sympy.Matrix([[cos(psi), -sin(psi), 0], [sin(psi), cos(psi), 0], [0, 0, 1]])
PRINTED_2_157 = sympy.Matrix([[1, 0, 0], [0, cos(phi), -sin(phi)], [0, sin(phi), cos(phi)]])
PRINTED_2_158 = sympy.Matrix([[cos(theta), 0, sin(theta)], [0, 1, 0], [-sin(theta), 0, cos(theta)]])


def test_elementary_rotations_are_2_156_to_2_158_and_rodrigues_about_the_axes() -> None:
    assert rotation_z(psi) == PRINTED_2_156
    assert rotation_x(phi) == PRINTED_2_157
    assert rotation_y(theta) == PRINTED_2_158
    assert is_zero(rodrigues(E_Z, psi) - PRINTED_2_156)
    assert is_zero(rodrigues(E_X, phi) - PRINTED_2_157)
    assert is_zero(rodrigues(E_Y, theta) - PRINTED_2_158)
    assert rotation("y", theta) == rotation_y(theta)
    with pytest.raises(ValueError, match="'x', 'y' or 'z'"):
        rotation("w", theta)


def test_yaw_roll_pitch_equals_2_159() -> None:
    s_psi, c_psi, s_phi, c_phi = sin(psi), cos(psi), sin(phi), cos(phi)
    s_th, c_th = sin(theta), cos(theta)
    printed = sympy.Matrix(
        [
            [
                -s_psi * s_phi * s_th + c_psi * c_th,
                -s_psi * c_phi,
                s_psi * s_phi * c_th + c_psi * s_th,
            ],
            [
                c_psi * s_phi * s_th + s_psi * c_th,
                c_psi * c_phi,
                -c_psi * s_phi * c_th + s_psi * s_th,
            ],
            [-c_phi * s_th, s_phi, c_phi * c_th],
        ]
    )
    assert sympy.expand(euler_sequence("zxy", psi, phi, theta) - printed) == sympy.zeros(3, 3)


def test_there_are_twelve_sequences_and_others_are_refused() -> None:
    proper = {"xyx", "xzx", "yxy", "yzy", "zxz", "zyz"}
    tait_bryan = {"xyz", "xzy", "yxz", "yzx", "zxy", "zyx"}
    assert set(SEQUENCES) == proper | tait_bryan
    for name in ("xxy", "zx", "ZXY", "z-x-y", "abc"):
        with pytest.raises(ValueError, match=r"unknown rotation sequence .* xyx, .* zyz"):
            euler_sequence(name, psi, phi, theta)


@pytest.mark.parametrize("name", SEQUENCES)
def test_sequence_is_a_rotation_and_round_trips_through_axis_angle(name: str) -> None:
    """R Rᵀ = I, det R = 1, and R(n, φ) (2.153) from (2.160)–(2.161) rebuilds R."""
    for _ in range(20):
        R = euler_sequence(name, *RNG.uniform(-np.pi, np.pi, 3))
        Rf = as_float(R)
        np.testing.assert_allclose(Rf @ Rf.T, np.eye(3), atol=1e-12)
        assert np.linalg.det(Rf) == pytest.approx(1.0, abs=1e-12)
        n, angle = axis_angle(R)
        assert 0 <= angle <= np.pi
        np.testing.assert_allclose(as_float(R * n), as_float(n), atol=1e-12)  # (2.160)
        np.testing.assert_allclose(as_float(rodrigues(n, angle)), Rf, atol=1e-12)


def test_sequences_are_intrinsic() -> None:
    """R1 R2 R3 turns about the already-turned axes: for zxz it is the rolling disc's
    R̄3 R̄2 R1 with R̄2 = R(R1 e_x, φ) and R̄3 = R(R̄2 R1 e_z, θ), as section 2.10.1 observes."""
    R1 = rotation_z(psi)
    R2_bar = rodrigues(R1 * E_X, phi)
    R3_bar = rodrigues(R2_bar * R1 * E_Z, theta)
    assert is_zero(R3_bar * R2_bar * R1 - euler_sequence("zxz", psi, phi, theta))


def test_disc_rotation_equals_2_258() -> None:
    s_psi, c_psi, s_phi, c_phi = sin(psi), cos(psi), sin(phi), cos(phi)
    s_th, c_th = sin(theta), cos(theta)
    printed = sympy.Matrix(
        [
            [
                c_th * c_psi - s_th * c_phi * s_psi,
                -c_th * s_psi * c_phi - c_psi * s_th,
                s_phi * s_psi,
            ],
            [
                s_th * c_phi * c_psi + c_th * s_psi,
                c_psi * c_th * c_phi - s_psi * s_th,
                -s_phi * c_psi,
            ],
            [s_th * s_phi, c_th * s_phi, c_phi],
        ]
    )
    assert sympy.expand(euler_sequence("zxz", psi, phi, theta) - printed) == sympy.zeros(3, 3)


@pytest.mark.parametrize(
    "axis,angle",
    [
        ([0, 0, 1], 0.0),
        ([1, 0, 0], np.pi),
        ([0, 1, 0], np.pi),
        ([2 / 3, -1 / 3, 2 / 3], np.pi),
        ([2 / 3, -1 / 3, 2 / 3], np.pi - 1e-9),
        ([-0.6, 0.0, 0.8], 1e-9),
        ([-0.6, 0.0, 0.8], np.pi / 2),
    ],
)
def test_axis_angle_at_and_near_zero_and_pi(axis: list[float], angle: float) -> None:
    R = as_float(rodrigues(axis, angle))
    n, found = axis_angle(R)  # a NumPy array is accepted
    assert float(found) == pytest.approx(angle, abs=1e-12)
    assert float(n.norm()) == pytest.approx(1.0, abs=1e-12)
    np.testing.assert_allclose(as_float(rodrigues(n, found)), R, atol=1e-12)
    if 0 < angle < np.pi:
        np.testing.assert_allclose(as_float(n).ravel(), axis, atol=1e-6)


def test_axis_angle_identity_and_exact_input() -> None:
    assert axis_angle(sympy.eye(3)) == (E_Z, 0.0)
    n, angle = axis_angle(rotation_x(sympy.pi / 3))  # no free symbols: evaluated in floats
    np.testing.assert_allclose(as_float(n).ravel(), [1, 0, 0], atol=1e-15)
    assert float(angle) == pytest.approx(np.pi / 3, abs=1e-15)


def test_axis_angle_symbolic() -> None:
    """(2.161) in closed form, checked at values where sin φ ≠ 0."""
    R = euler_sequence("zxz", psi, phi, theta)
    n, angle = axis_angle(R)
    assert n.free_symbols == {psi, phi, theta}
    for _ in range(5):
        values = dict(zip(ANGLES, RNG.uniform(-np.pi, np.pi, 3)))
        Rv = as_float(R.subs(values))
        nv, angle_v = n.subs(values).evalf(), angle.subs(values).evalf()
        np.testing.assert_allclose(as_float(rodrigues(nv, angle_v)), Rv, atol=1e-12)


def test_homogeneous_inverse_and_transforms() -> None:
    """(2.148)–(2.152)."""
    R = euler_sequence("zxy", psi, phi, theta)
    r = sympy.Matrix(sympy.symbols("x y z"))
    T = homogeneous(R, r)
    assert T[3, :] == sympy.Matrix([[0, 0, 0, 1]])
    assert is_zero(homogeneous_inverse(T) * T - sympy.eye(4))
    assert is_zero(T * homogeneous_inverse(T) - sympy.eye(4))
    assert transform_point(T, a) == R * a + r  # (2.148)
    assert transform_vector(T, a) == R * a  # (2.152): no translation
    assert is_zero(transform_point(homogeneous_inverse(T), transform_point(T, a)) - a)  # (2.151)


def test_rotation_of_a_skew_matrix_2_163() -> None:
    """R S(a) Rᵀ = S(R a), i.e. rotations commute with the cross product."""
    R = euler_sequence("zxy", psi, phi, theta)
    assert is_zero(R * skew(a) * R.T - skew(R * a))


def test_elementary_angular_velocities_2_172_to_2_174() -> None:
    assert angular_velocity_body(rotation_z(psi), [psi], [psi_d]) == sympy.Matrix([0, 0, psi_d])
    assert angular_velocity_body(rotation_x(phi), [phi], [phi_d]) == sympy.Matrix([phi_d, 0, 0])
    assert angular_velocity_body(rotation_y(theta), [theta], [theta_d]) == sympy.Matrix(
        [0, theta_d, 0]
    )
    with pytest.raises(ValueError, match="2 coordinates but 1 speeds"):
        angular_velocity_body(rotation_z(psi), [psi, phi], [psi_d])


def test_yaw_roll_pitch_body_angular_velocity_2_175() -> None:
    """(2.175) as printed has c_θ θ̇ and s_θ θ̇ in rows 1 and 3 where c_θ φ̇ and s_θ φ̇ belong.

    The roll rate φ̇ is about the once-turned x axis, so it appears in the final frame as
    R3ᵀ [φ̇, 0, 0] = φ̇ [c_θ, 0, s_θ]; θ̇ is about the final y axis and can only appear in row
    2. Summing (2.172)–(2.174) in the final frame gives the corrected vector below.
    """
    R1, R2, R3 = rotation_z(psi), rotation_x(phi), rotation_y(theta)
    summed = R3.T * R2.T * sympy.Matrix([0, 0, psi_d]) + R3.T * sympy.Matrix([phi_d, 0, 0])
    summed += sympy.Matrix([0, theta_d, 0])
    corrected = sympy.Matrix(
        [
            -sin(theta) * psi_d * cos(phi) + cos(theta) * phi_d,
            sin(phi) * psi_d + theta_d,
            cos(theta) * psi_d * cos(phi) + sin(theta) * phi_d,
        ]
    )
    assert sympy.expand(summed - corrected) == sympy.zeros(3, 1)
    assert angular_velocity_body(R1 * R2 * R3, ANGLES, SPEEDS) - corrected == sympy.zeros(3, 1)
    printed = sympy.Matrix(
        [
            -sin(theta) * psi_d * cos(phi) + cos(theta) * theta_d,
            sin(phi) * psi_d + theta_d,
            cos(theta) * psi_d * cos(phi) + sin(theta) * theta_d,
        ]
    )
    assert printed != corrected
    fixed = printed.copy()
    fixed[0, 0] = fixed[0, 0].subs(theta_d, phi_d)
    fixed[2, 0] = fixed[2, 0].subs(theta_d, phi_d)
    assert fixed == corrected


@pytest.mark.parametrize("name", SEQUENCES)
def test_space_angular_velocity_is_the_rotated_body_one(name: str) -> None:
    """ω_space (2.166) = R ω_body (2.169), checked at random angles and speeds."""
    R = euler_sequence(name, *ANGLES)
    gap = angular_velocity_space(R, ANGLES, SPEEDS) - R * angular_velocity_body(R, ANGLES, SPEEDS)
    for _ in range(5):
        values = dict(zip(ANGLES + SPEEDS, RNG.uniform(-3, 3, 6)))
        np.testing.assert_allclose(as_float(gap.subs(values)), 0, atol=1e-12)


def test_rolling_disc_angular_velocity_2_263() -> None:
    """The disc yaws ψ about e_z, rolls φ about the turned e_x and spins θ about the
    twice-turned e_z (section 2.10.1): the zxz sequence R_I = R1 R2 R3 of (2.258). (2.263) is
    ω in the inertial axes Oxyz, computed by (2.166)."""
    R_I = euler_sequence("zxz", psi, phi, theta)
    printed = sympy.Matrix(
        [
            theta_d * sin(phi) * sin(psi) + phi_d * cos(psi),
            phi_d * sin(psi) - theta_d * sin(phi) * cos(psi),
            psi_d + theta_d * cos(phi),
        ]
    )
    omega = angular_velocity_space(R_I, ANGLES, SPEEDS)
    assert omega - printed == sympy.zeros(3, 1)
    # and (2.264): v_G = ω × r_PG with the unspun r_PG = R̄2 R1 [0, −R, 0] = R1 R2 [0, −R, 0]
    # of (2.260). It points from the contact P to G, as Figure 2.23 defines it and (2.262)
    # needs, although the text after (2.260) says "from the centre ... to the point of contact".
    R = sympy.Symbol("R")
    r_PG = rotation_z(psi) * rotation_x(phi) * sympy.Matrix([0, -R, 0])
    assert sympy.expand(
        r_PG + R * sympy.Matrix([-sin(psi) * cos(phi), cos(psi) * cos(phi), sin(phi)])
    ) == sympy.zeros(3, 1)
    v_G = R * sympy.Matrix(
        [
            psi_d * cos(psi) * cos(phi) - phi_d * sin(psi) * sin(phi) + theta_d * cos(psi),
            psi_d * sin(psi) * cos(phi) + phi_d * cos(psi) * sin(phi) + theta_d * sin(psi),
            -phi_d * cos(phi),
        ]
    )
    assert is_zero(skew(omega) * r_PG - v_G)
