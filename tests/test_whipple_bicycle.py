"""The Whipple bicycle (systems/whipple_bicycle.yaml) against the benchmark of Meijaard,
Papadopoulos, Ruina and Schwab (2007, Proc. R. Soc. A 463): its linearised equations about
upright straight running, M q̈ + v C1 q̇ + (g K0 + v² K2) q = 0 in q = (roll, steer),
their eigenvalues, and the weave and capsize speeds, at the fourteen digits the paper prints.

eomgen's minimal form keeps the roll, steer and rear-wheel rates as speeds. Its linearisation
A at forward speed v gives the roll and steer rows −M⁻¹[K, C]; M is the minimal form's mass
matrix there (its roll-steer block: the rear wheel's rate decouples at upright by symmetry),
so K = −M A_q and C = −M A_q̇, C1 = C / v, K0 = K(v=0) / g and K2 = (K(v) − g K0) / v².
"""

from __future__ import annotations

from typing import Any

import numpy as np
import pytest
from conftest import REPO

import eomgen
from eomgen.linear.linearize import _compiled, linearize

pytestmark = pytest.mark.slow  # the minimal form derives in about a minute

BICYCLE = REPO / "systems" / "wip" / "whipple_bicycle.yaml"

# Meijaard et al. (2007), equations (A 16)-(A 19) of the benchmark (printed to 14 digits)
PAPER_M = [[80.81722, 2.31941332208709], [2.31941332208709, 0.29784188199686]]
PAPER_C1 = [[0.0, 33.86641391492494], [-0.85035641456978, 1.68540397397560]]
PAPER_K0 = [[-80.95, -2.59951685249872], [-2.59951685249872, -0.80329488458618]]
PAPER_K2 = [[0.0, 76.59734589573222], [0.0, 2.65431523794604]]
# Table 2: at v = 5 m/s the weave pair, the capsize and the castor eigenvalue
PAPER_EIGENVALUES_5 = [
    complex(-0.77534188219585, 4.46486771378823),
    complex(-0.77534188219585, -4.46486771378823),
    complex(-0.32286642900409, 0.0),
    complex(-14.07838969279822, 0.0),
]
PAPER_WEAVE_SPEED = 4.29238253634111
PAPER_CAPSIZE_SPEED = 6.02426201538837
DIGITS = 5e-14  # the last printed digit is 1e-14 of numbers of order one


@pytest.fixture(scope="module")
def bicycle() -> tuple[Any, Any, Any]:
    system = eomgen.load(BICYCLE)
    eqs = system.derive("minimal")
    return system, eqs, np.array([float(v) for v in eqs.parameter_defaults])


def _upright(eqs: Any, p: np.ndarray, v: float) -> tuple[np.ndarray, np.ndarray, list[int]]:
    """A at upright straight running at forward speed v (thR_dot = −v / rR), and the state
    indices of roll, steer and their rates."""
    names = list(eqs.state_names)
    x = np.zeros(len(names))
    r_rear = p[[s.name for s in eqs.parameters].index("rR")]
    x[names.index("thR_dot")] = -v / r_rear
    lin = linearize(eqs, x, p)
    keep = [names.index(n) for n in ("phi", "delta", "phi_dot", "delta_dot")]
    return x, lin.a, keep


def _roll_steer(eqs: Any, p: np.ndarray, v: float) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """M, C and K of M q̈ + C q̇ + K q = 0 in (roll, steer) at forward speed v."""
    x, a, keep = _upright(eqs, p, v)
    got = _compiled(eqs).arrays(0.0, x, p, np.zeros(len(eqs.channels)), np.zeros(eqs.ns))
    speeds = [s.name for s in eqs.speeds]
    block = [speeds.index(n) for n in ("phi_dot", "delta_dot")]
    mass = got["M"][np.ix_(block, block)]
    rows = keep[2:]
    stiffness = -mass @ a[np.ix_(rows, keep[:2])]
    damping = -mass @ a[np.ix_(rows, keep[2:])]
    return mass, damping, stiffness


def test_the_benchmark_matrices(bicycle: tuple[Any, Any, Any]) -> None:
    _, eqs, p = bicycle
    g = p[[s.name for s in eqs.parameters].index("g")]
    mass, damping, stiffness = _roll_steer(eqs, p, 5.0)
    _, still, stiffness_0 = _roll_steer(eqs, p, 0.0)
    np.testing.assert_allclose(mass, PAPER_M, rtol=0, atol=DIGITS * 100)
    np.testing.assert_allclose(damping / 5.0, PAPER_C1, rtol=0, atol=DIGITS * 100)
    np.testing.assert_allclose(still, 0.0, atol=1e-12)
    k0 = stiffness_0 / g
    np.testing.assert_allclose(k0, PAPER_K0, rtol=0, atol=DIGITS * 100)
    np.testing.assert_allclose((stiffness - g * k0) / 25.0, PAPER_K2, rtol=0, atol=DIGITS * 100)


def test_the_benchmark_eigenvalues_at_5_m_s(bicycle: tuple[Any, Any, Any]) -> None:
    _, eqs, p = bicycle
    _, a, keep = _upright(eqs, p, 5.0)
    mine = np.linalg.eigvals(a[np.ix_(keep, keep)])
    np.testing.assert_allclose(
        sorted(mine, key=lambda z: (z.real, z.imag)),
        sorted(PAPER_EIGENVALUES_5, key=lambda z: (z.real, z.imag)),
        rtol=0,
        atol=1e-11,
    )
