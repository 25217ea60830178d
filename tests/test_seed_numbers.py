"""Numbers from the seed that need more than one run of one system."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest
from conftest import REPO

from eomgen.api import load
from eomgen.check.runner import Checker


def _checker(name: str, tmp: Path, **overrides: float) -> Checker:
    system = load(REPO / "systems" / f"{name}.yaml", overrides or None)
    return Checker(system, system.derive(), tmp)


def test_chain_modes_equal_eigenvalues_of_minv_k(tmp_path: Path) -> None:
    """Example 2.6: the emitted model linearised at rest has the frequencies sqrt(eig(M^-1 K)),
    with M and K assembled here from (2.55) and (2.56), not by eomgen."""
    checker = _checker("mass_chain", tmp_path)
    module, n = checker.module, checker.eqs.nq
    m, k = module.DEFAULT_PARAMETERS  # order of PARAMETER_NAMES
    assert module.PARAMETER_NAMES == ("m", "k")
    mass = np.diag(np.full(n, m))
    stiffness = 2 * k * np.eye(n) - k * np.eye(n, k=1) - k * np.eye(n, k=-1)
    expected = np.sort(np.sqrt(np.linalg.eigvals(np.linalg.solve(mass, stiffness)).real))
    h = 1e-4
    x = np.vstack([np.eye(2 * n) * h, -np.eye(2 * n) * h])
    f = module.rhs(0.0, x)
    jacobian = ((f[: 2 * n] - f[2 * n :]) / (2 * h)).T
    eig = np.linalg.eigvals(jacobian)
    found = np.sort(eig.imag[eig.imag > 0])
    np.testing.assert_allclose(found, expected, rtol=1e-9)
    np.testing.assert_allclose(eig.real, 0.0, atol=1e-9)  # the Hamiltonian pairs ±iω (2.58)


def _admittance_errors(tmp: Path, n: int, k: float, m: float) -> tuple[float, float]:
    checker = _checker("transmission_line", tmp, n=n, k=k, m=m)
    traj = checker.integrate(checker.system.spec.checks.runs[0])
    t, v = traj.t, traj.x[:, checker.eqs.nq]
    before = (t >= 5) & (t <= 45)
    after = (t >= 75) & (t <= 95)
    return (float(np.max(np.abs(1 / v[before] - 80))), float(np.max(np.abs(1 / v[after] + 80))))


@pytest.mark.slow
def test_transmission_line_converges_to_the_continuous_line(tmp_path: Path) -> None:
    """Example 2.20: halving the cell (k -> 2k, m -> m/2, twice the masses) keeps sqrt(k m) = 80
    and the round trip of 50 s, and shrinks both departures from the continuous line:
    before the reflection the Bessel tail (2 sqrt(k/m) t)^(-3/2) falls by 2^(3/2); after it the
    dispersive ripple of the reflected front falls by about sqrt(2)."""
    coarse = _admittance_errors(tmp_path / "coarse", 500, 1600.0, 4.0)
    fine = _admittance_errors(tmp_path / "fine", 1001, 3200.0, 2.0)
    assert coarse[0] / fine[0] == pytest.approx(2**1.5, rel=0.1)
    assert 1.25 < coarse[1] / fine[1] < 1.7
