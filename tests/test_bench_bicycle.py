"""The peer model of bench section M (benchmarks/bicycle.py) is the same Whipple bicycle.

KanesMethod's own Linearizer takes minutes on this model (over 20 min with symbolic
parameters), so instead of the paper's M, C1, K0, K2 this checks the nonlinear equations:
Kane's M u̇ = F, solved for (φ̈, δ̈, θ̈R), against eomgen's minimal form (which the bench
checks against the paper) close to the upright with speed, off the upright at rest (gravity
alone), and off the upright with speeds and both torques. At the exact upright Kane's
symbolic solution for the dependent speeds is 0/0 (NaN), so the first state leans by 1e-3. The
state is put on the constraints by eomgen's completion; Kane's own velocity and
configuration constraints must hold there too. Nothing is timed.
"""

from __future__ import annotations

import importlib
import sys
from pathlib import Path

import numpy as np
import pytest
import sympy

ROOT = Path(__file__).resolve().parents[1]
if str(ROOT) not in sys.path:  # benchmarks/ is a package at the root, not installed
    sys.path.insert(0, str(ROOT))
bicycle = importlib.import_module("benchmarks.bicycle")

pytestmark = pytest.mark.slow  # Kane's equations and their lambdify: about a minute

STATES = (  # (q0 with θ to be solved, φ̇, δ̇, θ̇R, T_φ, T_δ)
    ((0.0, 0.0, 0.0, 1e-3, 0.0, 1e-3, 0.0, 0.0), 0.0, 0.0, -bicycle.V / 0.3, 0.0, 0.0),
    ((0.4, -0.2, 0.3, 0.1, 0.0, 0.2, 0.7, -1.1), 0.0, 0.0, 0.0, 0.0, 0.0),
    ((1.0, 2.0, -0.7, -0.3, 0.0, 0.5, 0.2, 0.9), 0.6, -1.1, -12.0, 3.0, -2.0),
)


@pytest.fixture(scope="module")
def models() -> tuple[object, object, object]:
    import eomgen

    system = eomgen.load(bicycle.BICYCLE)
    return system, system.compile("minimal"), bicycle.kane_bicycle()


def test_kane_accelerations_match_eomgen(models: tuple) -> None:
    from eomgen.check.completion import complete_coordinates, complete_speeds

    system, compiled, kane = models
    model = system.model
    values = {p.symbol: p.default for p in model.parameters}
    by_name = {p.name: p.default for p in model.parameters}
    km = kane.km
    numbers = [by_name[n] for n in kane.parameters]
    args = [*kane.parameters.values(), *kane.q, *kane.u, *kane.torques]
    kane_f = sympy.lambdify(args, [km.mass_matrix, km.forcing], cse=True)
    constraints = sympy.lambdify(args, [km._f_h, km._k_nh * sympy.Matrix(km.u)], cse=True)
    for q0, *rates, t_phi, t_delta in STATES:
        q = complete_coordinates(model, np.array(q0), values, 0.0, None, "test")
        point = {**values, model.t: 0.0, **{c.q: v for c, v in zip(model.coordinates, q)}}
        qd0 = np.zeros(8)
        qd0[[3, 5, 6]] = rates
        qd = complete_speeds(model, point, qd0, {3, 5, 6})
        at = (*numbers, *q, *qd, t_phi, t_delta)
        height, slip = (np.asarray(v, dtype=float) for v in constraints(*at))
        assert abs(height).max() < 1e-12 and abs(slip).max() < 1e-12
        mass, forcing = (np.asarray(v, dtype=float) for v in kane_f(*at))
        theirs = np.linalg.solve(mass, forcing.ravel())[:3]  # Kane's u_φ, u_δ, u_θR first
        x = np.concatenate([q, qd[[3, 5, 6]]])
        ours = compiled.rhs(0.0, x, None, np.array([t_phi, t_delta]))[8:11]
        scale = max(np.abs(theirs).max(), 1.0)
        assert np.abs(ours - theirs).max() <= 1e-10 * scale, (q0, ours, theirs)
