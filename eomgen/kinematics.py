"""Rotations, frames and angular velocities of the seed's section 2.5, in SymPy.

Vectors are 3×1 sympy.Matrix columns (any 3-sequence is accepted as input); angles are
SymPy expressions or numbers. Time derivatives are taken over plain symbols:
Ṙ = Σ ∂R/∂q_i q̇_i, so no Function(t) is needed.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from itertools import product
from typing import Any

import numpy as np
import sympy

# Three elementary rotations, no two consecutive about the same axis: 6 proper Euler
# (xyx, ..., zyz) and 6 Tait–Bryan (xyz, ..., zyx) sequences.
SEQUENCES = tuple("".join(s) for s in product("xyz", repeat=3) if s[0] != s[1] and s[1] != s[2])


def _column(v: Any) -> sympy.Matrix:
    column = sympy.Matrix(v)
    if len(column) != 3:
        raise ValueError(f"expected a 3-vector, got shape {column.shape}")
    return column.reshape(3, 1)


def skew(v: Any) -> sympy.Matrix:
    """S(v) of (2.154): the matrix with S(v) b = v × b (2.162)."""
    n1, n2, n3 = _column(v)
    return sympy.Matrix([[0, -n3, n2], [n3, 0, -n1], [-n2, n1, 0]])


def unskew(S: Any) -> sympy.Matrix:
    """The vector v with S = S(v) (2.154): (S32, S13, S21); S is not checked to be skew."""
    S = sympy.Matrix(S)
    if S.shape != (3, 3):
        raise ValueError(f"expected a 3×3 matrix, got shape {S.shape}")
    return sympy.Matrix([S[2, 1], S[0, 2], S[1, 0]])


def rodrigues(n: Any, angle: Any) -> sympy.Matrix:
    """R(n, φ) = I + (1 − cos φ) S²(n) + sin φ S(n) (2.153); n must be a unit vector."""
    S = skew(n)
    return sympy.eye(3) + (1 - sympy.cos(angle)) * S * S + sympy.sin(angle) * S


def rotation_x(angle: Any) -> sympy.Matrix:
    """R(e_x, φ) of (2.157)."""
    c, s = sympy.cos(angle), sympy.sin(angle)
    return sympy.Matrix([[1, 0, 0], [0, c, -s], [0, s, c]])


def rotation_y(angle: Any) -> sympy.Matrix:
    """R(e_y, θ) of (2.158)."""
    c, s = sympy.cos(angle), sympy.sin(angle)
    return sympy.Matrix([[c, 0, s], [0, 1, 0], [-s, 0, c]])


def rotation_z(angle: Any) -> sympy.Matrix:
    """R(e_z, ψ) of (2.156)."""
    c, s = sympy.cos(angle), sympy.sin(angle)
    return sympy.Matrix([[c, -s, 0], [s, c, 0], [0, 0, 1]])


def rotation(axis: str, angle: Any) -> sympy.Matrix:
    """The elementary rotation (2.156)–(2.158) about axis 'x', 'y' or 'z'."""
    elementary = {"x": rotation_x, "y": rotation_y, "z": rotation_z}
    if axis not in elementary:
        raise ValueError(f"unknown axis {axis!r}: expected 'x', 'y' or 'z'")
    return elementary[axis](angle)


AXES = {"x": (1, 0, 0), "y": (0, 1, 0), "z": (0, 0, 1)}


def sequence_kinematics(
    axes: str, angles: Sequence[Any], rates: Sequence[Any]
) -> tuple[sympy.Matrix, sympy.Matrix]:
    """R = R1(a1) ⋯ Rn(an) (2.155) and ω in the rotated axes, exactly:
    ω = Σ_k Q_kᵀ e_k ȧ_k with Q_k = R_{k+1} ⋯ R_n, from Rᵀ Ṙ = Σ_k Q_kᵀ (R_kᵀ Ṙ_k) Q_k,
    R_kᵀ Ṙ_k = S(e_k) ȧ_k and Qᵀ S(e) Q = S(Qᵀ e); no simplification is needed."""
    factors = [rotation(axis, a) for axis, a in zip(axes, angles)]
    rot = factors[0]
    for factor in factors[1:]:
        rot = rot * factor
    turns = list(zip(axes, rates, factors))
    omega = sympy.Matrix(AXES[axes[-1]]) * rates[-1]  # Q_n = I (no product with eye(3))
    after = factors[-1]
    for axis, rate, factor in reversed(turns[:-1]):
        omega += after.T * sympy.Matrix(AXES[axis]) * rate
        after = factor * after
    return rot, omega


def euler_sequence(name: str, a1: Any, a2: Any, a3: Any) -> sympy.Matrix:
    """R = R1 R2 R3 (2.155) for a sequence such as 'zxy' (yaw–roll–pitch, (2.159)).

    The rotations are intrinsic: a2 turns about the axis already turned by a1, a3 about the
    twice-turned axis. `name` is one of SEQUENCES.
    """
    if name not in SEQUENCES:
        raise ValueError(
            f"unknown rotation sequence {name!r}: expected one of {', '.join(SEQUENCES)}"
        )
    return rotation(name[0], a1) * rotation(name[1], a2) * rotation(name[2], a3)


def axis_angle(R: Any) -> tuple[sympy.Matrix, sympy.Expr]:
    """The unit axis n (R n = n, (2.160)) and angle φ ∈ [0, π] of (2.161), R = R(n, φ).

    From (2.153), R − Rᵀ = 2 sin φ S(n) and Tr R = 1 + 2 cos φ. A matrix with free symbols
    gives n = unskew(R − Rᵀ)/|·|, valid where sin φ ≠ 0. A numeric matrix is evaluated in
    floating point: φ = 0 returns the axis e_z, and near φ = π, where R − Rᵀ vanishes, n is
    read from the symmetric part (1 − cos φ) n nᵀ instead.
    """
    R = sympy.Matrix(R)
    v = unskew(R - R.T)
    cos_angle = (R.trace() - 1) / 2
    if R.free_symbols:
        norm = sympy.sqrt(sympy.trigsimp(v.dot(v)))
        return v / norm, sympy.atan2(norm / 2, cos_angle)
    Rf = np.array(R.evalf(), dtype=float)
    vf = np.array(v.evalf(), dtype=float).ravel()
    angle = math.atan2(np.linalg.norm(vf) / 2, float(cos_angle))
    if angle == 0.0:
        return sympy.Matrix([0, 0, 1]), sympy.Float(0.0)
    if angle < math.pi / 2:
        n = vf / np.linalg.norm(vf)
    else:
        outer = (Rf + Rf.T) / 2 - math.cos(angle) * np.eye(3)  # (1 − cos φ) n nᵀ
        n = outer[:, int(np.argmax(np.diag(outer)))]
        n = n / np.linalg.norm(n)
        if n @ vf < 0:
            n = -n
    return sympy.Matrix(n), sympy.Float(angle)


def homogeneous(R: Any, r: Any) -> sympy.Matrix:
    """T = [[R, r], [0, 1]] of (2.149): frame C's orientation R and origin r in frame O."""
    T = sympy.eye(4)
    T[:3, :3] = sympy.Matrix(R)
    T[:3, 3] = _column(r)
    return T


def homogeneous_inverse(T: Any) -> sympy.Matrix:
    """T⁻¹ = [[Rᵀ, −Rᵀ r], [0, 1]] of (2.150)."""
    T = sympy.Matrix(T)
    Rt = T[:3, :3].T
    return homogeneous(Rt, -Rt * T[:3, 3])


def transform_point(T: Any, p: Any) -> sympy.Matrix:
    """r_OP = T [r_CP; 1] of (2.148): a point's coordinates in frame C mapped to frame O."""
    return (sympy.Matrix(T) * _column(p).col_join(sympy.Matrix([1])))[:3, 0]


def transform_vector(T: Any, v: Any) -> sympy.Matrix:
    """T [v; 0] of (2.152): a free vector is rotated but not translated."""
    return (sympy.Matrix(T) * _column(v).col_join(sympy.Matrix([0])))[:3, 0]


def _time_derivative(R: Any, coordinates: Sequence[Any], speeds: Sequence[Any]) -> sympy.Matrix:
    if len(coordinates) != len(speeds):
        raise ValueError(f"{len(coordinates)} coordinates but {len(speeds)} speeds")
    return sum((R.diff(q) * qd for q, qd in zip(coordinates, speeds)), sympy.zeros(3, 3))


def _simplified(omega: sympy.Matrix, speeds: Sequence[Any]) -> sympy.Matrix:
    # ω is linear in the speeds: trigsimp is much faster on the collected sum.
    return omega.applyfunc(lambda e: sympy.trigsimp(sympy.collect(sympy.expand(e), list(speeds))))


def angular_velocity_space(
    R: Any, coordinates: Sequence[Any], speeds: Sequence[Any]
) -> sympy.Matrix:
    """ω in the fixed frame, S(ω) = Ṙ Rᵀ (2.166), with Ṙ = Σ ∂R/∂q_i q̇_i."""
    R = sympy.Matrix(R)
    return _simplified(unskew(_time_derivative(R, coordinates, speeds) * R.T), speeds)


def angular_velocity_body(
    R: Any, coordinates: Sequence[Any], speeds: Sequence[Any]
) -> sympy.Matrix:
    """ω in the rotated frame's own axes, S(ω) = Rᵀ Ṙ (2.169), with Ṙ = Σ ∂R/∂q_i q̇_i."""
    R = sympy.Matrix(R)
    return _simplified(unskew(R.T * _time_derivative(R, coordinates, speeds)), speeds)
