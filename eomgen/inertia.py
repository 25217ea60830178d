"""Inertia tensors and rigid-body kinetic energy, sections 2.2.3 and 2.2.6 of the seed.

Every function accepts plain numbers and NumPy arrays, or SymPy expressions and matrices.
When all inputs are numeric (ints, floats or arrays of them) the result is a float or a
NumPy array; otherwise it is SymPy. Vectors may be given as any 3-sequence.
"""

from __future__ import annotations

from collections.abc import Iterable
from typing import Any, NamedTuple

import numpy as np
import sympy


class Body(NamedTuple):
    """A rigid body: its mass, mass-centre position and inertia about its mass centre."""

    mass: Any
    centre: Any
    inertia: Any


def _output(value: Any, inputs: Iterable[Any]) -> Any:
    """`value` as float(s) if every input is numeric, else as is; 3×1 columns become (3,)."""
    if not all(np.asarray(x).dtype.kind in "biuf" for x in inputs):
        return value
    if isinstance(value, sympy.MatrixBase):
        array = np.array(value, dtype=float)
        return array.ravel() if value.shape[1] == 1 else array
    return float(value)


def _vector(v: Any) -> sympy.Matrix:
    return sympy.Matrix(v).reshape(3, 1)


def parallel_axis(J_G: Any, m: Any, r: Any) -> Any:
    """J_O = J_G + m (rᵀr I − r rᵀ) (2.13), r the position of the mass centre G from O."""
    r_ = _vector(r)
    J_O = sympy.Matrix(J_G) + m * (r_.dot(r_) * sympy.eye(3) - r_ * r_.T)
    return _output(J_O, (J_G, m, r))


def change_of_frame(J: Any, R: Any) -> Any:
    """J_F = Rᵀ J_I R (2.14); R's columns are the final axes in initial coordinates.

    E.g. body axes to inertial ones, (2.259), is R = R_Iᵀ: J_G = R_I J_ref R_Iᵀ.
    """
    R_ = sympy.Matrix(R)
    return _output(R_.T * sympy.Matrix(J) * R_, (J, R))


def principal_planar(J_phi: Any, J_psi: Any, J_phi_psi: Any) -> tuple[Any, Any, Any]:
    """(J1, J2, μ) of (2.15) from the roll and yaw moments and their product of inertia.

    J1 ≤ J2 are the principal moments in the plane of symmetry and μ = ½ arctan(−2 J_φψ /
    (J_φ − J_ψ)) (radians, undefined when J_φ = J_ψ) their inclination: rotation_y(μ) turns
    x and z onto the principal axes, x carrying J1 if J_φ < J_ψ and J2 otherwise. J_φψ is
    the xz entry of the inertia matrix (2.7), i.e. −∫ x z dm.
    """
    root = sympy.sqrt((J_phi - J_psi) ** 2 + 4 * J_phi_psi**2)
    J1 = (J_phi + J_psi - root) / 2
    J2 = (J_phi + J_psi + root) / 2
    mu = sympy.atan(-2 * J_phi_psi / (J_phi - J_psi)) / 2
    inputs = (J_phi, J_psi, J_phi_psi)
    return _output(J1, inputs), _output(J2, inputs), _output(mu, inputs)


def combine(bodies: Iterable[tuple[Any, Any, Any]]) -> Body:
    """One body from several (mass, mass centre, inertia about own mass centre), same axes.

    The total mass, the combined mass centre Σ m_i r_i / Σ m_i (section 2.2.2), and the
    inertia about it, Σ of (2.13) over the bodies with r the offset of each mass centre.
    """
    parts = [Body(*body) for body in bodies]
    if not parts:
        raise ValueError("combine() needs at least one body")
    m = sum(part.mass for part in parts)
    r = sum((part.mass * _vector(part.centre) for part in parts), sympy.zeros(3, 1)) / m
    J = sympy.zeros(3, 3)
    for part in parts:
        J += sympy.Matrix(parallel_axis(part.inertia, part.mass, _vector(part.centre) - r))
    inputs = [x for part in parts for x in part]
    return Body(_output(m, inputs), _output(r, inputs), _output(J, inputs))


def rigid_body_kinetic_energy(m: Any, v_G: Any, omega: Any, J_G: Any) -> Any:
    """T = ½ m v_Gᵀ v_G + ½ ωᵀ J_G ω (2.29); v_G, ω and J_G in the same axes."""
    v, w = _vector(v_G), _vector(omega)
    T = m * v.dot(v) / 2 + (w.T * sympy.Matrix(J_G) * w)[0, 0] / 2
    return _output(T, (m, v_G, omega, J_G))
