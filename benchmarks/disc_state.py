"""The rolling disc's benchmark state, and the quantities its descriptions are compared on.

eomgen's ``systems/rolling_disc.yaml`` describes the disc by its mass centre ``x, y, z``
(z down) and the z-x-z Euler angles ``psi, phi, theta``; the KanesMethod disc of ``disc.py``
by the contact point ``x_c, y_c`` and its body rates ``u1, u2, u3`` (with ``u4 = x_c'``,
``u5 = y_c'``). :data:`STATE` gives one physical state in the terms both share,
:func:`full_state` every coordinate and rate of both descriptions at it, and
:func:`batch_states` the seeded batch around it.

Every implementation is compared at one physical state through :func:`quantities`: the
rates ``psi', phi', theta', x_c', y_c'``, the accelerations ``psi'', phi'', theta''`` and,
where the state has them, the contact point's ``x_c'', y_c''``. The contact point is
``x_c = x - R cos(phi) sin(psi)``, ``y_c = y + R cos(phi) cos(psi)``; its second
derivatives are written out in :func:`quantities`.
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from typing import Any

import numpy as np
import numpy.typing as npt

FloatArray = npt.NDArray[np.float64]

# The benchmark state: a wobbling, non-steady motion (every acceleration is non-zero),
# on the scale of Table 2.1 case 2 (psi_dot 3.7, theta_dot 73 rad/s). sin(phi) > 0: the
# mass centre is above the plane.
STATE: dict[str, float] = {
    "psi": 0.3,
    "phi": 2.0,
    "theta": 0.7,
    "psi_dot": 3.0,
    "phi_dot": -1.5,
    "theta_dot": 40.0,
    "x_c": 0.1,
    "y_c": -0.2,
}
# standard deviations of the seeded noise of the batch, per entry of STATE
NOISE: dict[str, float] = {
    "psi": 0.3,
    "phi": 0.3,
    "theta": 0.3,
    "psi_dot": 1.0,
    "phi_dot": 1.0,
    "theta_dot": 10.0,
    "x_c": 0.1,
    "y_c": 0.1,
}


def full_state(s: Mapping[str, Any], r: float) -> dict[str, Any]:
    """Every coordinate and rate of both descriptions at the state ``s`` (see STATE).

    ``s`` holds floats or equally shaped arrays. The mass centre follows from the
    contact point and the constraints: ``z = -R sin(phi)`` (2.265), ``x_dot, y_dot``
    from (2.266)-(2.267), ``z_dot = -R cos(phi) phi_dot``.
    """
    psi, phi, theta = s["psi"], s["phi"], s["theta"]
    psid, phid, thd = s["psi_dot"], s["phi_dot"], s["theta_dot"]
    c, sn, cp, sp = np.cos(phi), np.sin(phi), np.cos(psi), np.sin(psi)
    xd = r * (psid * cp * c - phid * sp * sn + thd * cp)
    yd = r * (psid * sp * c + phid * cp * sn + thd * sp)
    return {
        "x": s["x_c"] + r * c * sp,
        "y": s["y_c"] - r * c * cp,
        "z": -r * sn,
        "psi": psi,
        "phi": phi,
        "theta": theta,
        "x_dot": xd,
        "y_dot": yd,
        "z_dot": -r * c * phid,
        "psi_dot": psid,
        "phi_dot": phid,
        "theta_dot": thd,
        "x_c": s["x_c"],
        "y_c": s["y_c"],
        "u1": phid,
        "u2": psid * sn,
        "u3": thd + psid * c,
        # the contact point moves with d/dt(x - R cos(phi) sin(psi)), d/dt(y + R cos(phi) cos(psi))
        "u4": xd - r * (c * cp * psid - sn * sp * phid),
        "u5": yd - r * (c * sp * psid + sn * cp * phid),
    }


def state_vector(names: Sequence[str], s: Mapping[str, Any], r: float) -> FloatArray:
    """The state ``x`` in the order ``names`` (eomgen's STATE_NAMES or ``disc.KANE_STATE``)."""
    full = full_state(s, r)
    return np.stack([np.asarray(full[n], dtype=float) for n in names], axis=-1)


def batch_states(n: int, seed: int) -> dict[str, FloatArray]:
    """``n`` seeded states: STATE plus normal noise of the NOISE standard deviations."""
    rng = np.random.default_rng(seed)
    return {k: v + NOISE[k] * rng.standard_normal(n) for k, v in STATE.items()}


def quantities(names: Sequence[str], x: FloatArray, dxdt: FloatArray, r: float) -> dict[str, float]:
    """The quantities every description can be compared on, from a state and its derivative.

    ``names`` are the state's names: eomgen's (``..., psi_dot, ...``) or ``disc.KANE_STATE``.
    Kane's speeds give ``phi'' = u1'``, ``psi'' = (u2' - psi' phi' cos(phi)) / sin(phi)``,
    ``theta'' = u3' - psi'' cos(phi) + psi' phi' sin(phi)``, ``x_c'' = u4'``, ``y_c'' = u5'``.
    eomgen's contact point (``c = cos(phi), s = sin(phi)``, ``C = cos(psi), S = sin(psi)``):
    ``x_c'' = x'' + R (c S (phi'^2 + psi'^2) + s S phi'' + 2 s C phi' psi' - c C psi'')``,
    ``y_c'' = y'' - R (c C (phi'^2 + psi'^2) + s C phi'' - 2 s S phi' psi' + c S psi'')``.
    """
    val = dict(zip(names, (float(v) for v in x)))
    der = {f"d_{k}": float(v) for k, v in zip(names, dxdt)}
    c, sn = math.cos(val["phi"]), math.sin(val["phi"])
    cp, sp = math.cos(val["psi"]), math.sin(val["psi"])
    if "u1" in val:
        psid, phid = der["d_psi"], der["d_phi"]
        psidd = (der["d_u2"] - psid * phid * c) / sn
        return {
            "psi_dot": psid,
            "phi_dot": phid,
            "theta_dot": der["d_theta"],
            "x_c_dot": der["d_x_c"],
            "y_c_dot": der["d_y_c"],
            "psi_ddot": psidd,
            "phi_ddot": der["d_u1"],
            "theta_ddot": der["d_u3"] - psidd * c + psid * phid * sn,
            "x_c_ddot": der["d_u4"],
            "y_c_ddot": der["d_u5"],
        }
    psid, phid = der["d_psi"], der["d_phi"]
    psidd, phidd = der["d_psi_dot"], der["d_phi_dot"]
    out = {
        "psi_dot": psid,
        "phi_dot": phid,
        "theta_dot": der["d_theta"],
        "x_c_dot": der["d_x"] - r * (c * cp * psid - sn * sp * phid),
        "y_c_dot": der["d_y"] - r * (c * sp * psid + sn * cp * phid),
        "psi_ddot": psidd,
        "phi_ddot": phidd,
        "theta_ddot": der["d_theta_dot"],
    }
    if "d_x_dot" in der:  # the multiplier form carries the mass centre's speeds
        w2 = phid**2 + psid**2
        out["x_c_ddot"] = der["d_x_dot"] + r * (
            c * sp * w2 + sn * sp * phidd + 2 * sn * cp * phid * psid - c * cp * psidd
        )
        out["y_c_ddot"] = der["d_y_dot"] - r * (
            c * cp * w2 + sn * cp * phidd - 2 * sn * sp * phid * psid + c * sp * psidd
        )
    return out


def disagreement(got: Mapping[str, float], ref: Mapping[str, float]) -> float:
    """Largest absolute difference over the quantities both have (inf if they share none)."""
    common = sorted(set(got) & set(ref))
    if not common:
        return float("inf")
    return max(abs(got[k] - ref[k]) for k in common)
