"""The sleigh's path (2.207): the mass centre G and the skate C from the emitted code against
quadrature of the closed forms (2.220), (2.224), (2.225) of Example 2.21.

(2.207) as printed carries the transposed rotation (ẋ_G = c u + s ωl); the body-to-inertial
map is ẋ_G = c u − s ωl, ẏ_G = s u + c ωl, the only one that satisfies the skate
constraint (2.209). The test shows both.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from pathlib import Path

import numpy as np
import pytest
from conftest import REPO
from scipy.integrate import quad

from eomgen.api import load
from eomgen.check.runner import Checker

M, J, L, E = 1.0, 0.1, 0.1, 2.0  # Example 2.21, the file's defaults
U = math.sqrt(2 * E / M)
R = L * math.sqrt(2 * M * E) / (J + M * L**2)


Law = Callable[[float], float]


def closed_forms(u0: float) -> tuple[Law, Law, Law]:
    """u(t) (2.220), ω(t) (2.224) and ψ(t) (2.225) with ω(0) from the energy (2.223)."""
    w0 = math.sqrt((2 * E / M - u0**2) / (J / M + L**2))
    root = math.sqrt(U**2 - u0**2)

    def u(t: float) -> float:
        return U * (u0 + U * math.tanh(R * t)) / (U + u0 * math.tanh(R * t))

    def omega(t: float) -> float:
        return U * w0 / (U * math.cosh(R * t) + u0 * math.sinh(R * t))

    def psi(t: float) -> float:
        return (
            2
            * U
            * w0
            / (R * root)
            * (math.atan((U * math.tanh(R * t / 2) + u0) / root) - math.atan(u0 / root))
        )

    return u, omega, psi


def velocity(u0: float, t: float, printed: bool) -> tuple[float, float]:
    """ẋ_G, ẏ_G of (2.207): with the printed (transposed) matrix or the rotation itself."""
    u, omega, psi = closed_forms(u0)
    c, s = math.cos(psi(t)), math.sin(psi(t))
    a, b = u(t), L * omega(t)
    return (c * a + s * b, -s * a + c * b) if printed else (c * a - s * b, s * a + c * b)


@pytest.mark.parametrize("form", ["multipliers", "minimal", "quasi"])
@pytest.mark.parametrize("run_index", [0, 1], ids=["u0=+1.99", "u0=-1.99"])
def test_mass_centre_and_skate_follow_2_207(tmp_path: Path, form: str, run_index: int) -> None:
    system = load(REPO / "systems" / "sleigh.yaml")
    eqs = system.derive(form)
    run = system.spec.checks.runs[run_index]
    u0 = 1.99 if run_index == 0 else -1.99
    traj = Checker(system, eqs, tmp_path).integrate(run)
    names = list(eqs.coordinate_names)
    outputs = list(eqs.outputs)
    _, _, psi = closed_forms(u0)
    for k in range(0, len(traj.t), 25):
        t = float(traj.t[k])
        x_ref = quad(lambda s: velocity(u0, s, False)[0], 0, t, epsabs=1e-13, epsrel=1e-13)[0]
        y_ref = quad(lambda s: velocity(u0, s, False)[1], 0, t, epsabs=1e-13, epsrel=1e-13)[0]
        p = psi(t)
        got = {n: traj.x[k, names.index(n)] for n in ("x", "y")}
        assert abs(got["x"] - x_ref) < 1e-8 and abs(got["y"] - y_ref) < 1e-8, (t, got, x_ref, y_ref)
        skate = (traj.y[k, outputs.index("x_C")], traj.y[k, outputs.index("y_C")])
        np.testing.assert_allclose(
            skate, (x_ref - L * math.cos(p), y_ref - L * math.sin(p)), rtol=0, atol=1e-8
        )
    assert np.ptp(traj.x[:, names.index("x")]) > 1.0  # the sleigh really travels


@pytest.mark.parametrize("u0", [1.99, -1.99])
def test_printed_2_207_breaks_the_skate_constraint_2_209(u0: float) -> None:
    """0 = ωl + ẋ_G sin ψ − ẏ_G cos ψ (2.209) holds for the rotation, not for its transpose."""
    _, omega, psi = closed_forms(u0)
    worst = {True: 0.0, False: 0.0}
    for t in np.linspace(0, 3.5, 36):
        p = psi(t)
        for printed in (True, False):
            xd, yd = velocity(u0, t, printed)
            residual = omega(t) * L + xd * math.sin(p) - yd * math.cos(p)
            worst[printed] = max(worst[printed], abs(residual))
    assert worst[False] < 1e-12
    assert worst[True] > 0.1
