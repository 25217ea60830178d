"""The planar N-link pendulum every pendulum benchmark measures, and its closed form.

System: N point masses ``m`` on massless rods of length ``l``, absolute angles
``theta_i`` from the downward vertical, gravity ``g``; bob ``i`` sits at
``x_i = sum_{j<=i} l sin(theta_j)``, ``y_i = -sum_{j<=i} l cos(theta_j)``.
State ``x = [theta_0..theta_{N-1}, u_0..u_{N-1}]`` (``u = dtheta/dt``),
parameters ``p = [m, l, g]``. eomgen reads it from ``systems/n_link_pendulum.yaml``;
the peers build it themselves; :func:`pendulum_rhs_numpy`, written without either,
checks them all.
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np
import numpy.typing as npt

FloatArray = npt.NDArray[np.float64]
Vector = Sequence[float] | FloatArray

PARAMS: tuple[float, float, float] = (1.0, 1.0, 9.81)  # m, l, g


def pendulum_state(n: int) -> FloatArray:
    """Benchmark state: ``theta_i = 0.1*i``, ``u_i = 0.05*(i+1)``."""
    return np.array(
        [0.1 * i for i in range(n)] + [0.05 * (i + 1) for i in range(n)], dtype=np.float64
    )


def pendulum_rhs_numpy(x: Vector, p: Sequence[float] = PARAMS) -> FloatArray:
    """Independent closed-form NumPy rhs of the pendulum, used to validate peers.

    ``M_jk = m l^2 (N - max(j,k)) cos(th_j - th_k)``,
    ``F_j = -sum_k m l^2 (N - max(j,k)) sin(th_j - th_k) u_k^2 - m g l (N - j) sin th_j``.
    """
    xa = np.asarray(x, dtype=float)
    n = xa.size // 2
    th, u = xa[:n], xa[n:]
    m, ln, g = p
    idx = np.arange(n)
    w = n - np.maximum.outer(idx, idx)
    d = th[:, None] - th[None, :]
    mm = m * ln**2 * w * np.cos(d)
    f = -(m * ln**2 * w * np.sin(d)) @ (u**2) - m * g * ln * (n - idx) * np.sin(th)
    out: FloatArray = np.concatenate([u, np.linalg.solve(mm, f)])
    return out


def rhs_error(values: Vector, n: int) -> float:
    """Largest absolute difference of ``values`` from the closed form at the benchmark state."""
    ref = pendulum_rhs_numpy(pendulum_state(n))
    got = np.asarray(values, dtype=float)
    if got.shape != ref.shape:
        return float("inf")
    return float(np.max(np.abs(got - ref)))
