"""Initial states completed through the constraints (docs/formulations.md, "Initial states").

The dependent coordinates and speeds are those the minimal form eliminates
(eomgen.derive.minimal.dependent_speeds), the others independent. Where the holonomic
constraints f(q, t) = 0 do not hold at the given coordinates, the dependent coordinates are
found by Newton's method with the numeric Jacobian ∂f/∂q, from their given values or 0;
where the velocity constraints A q̇ + b = 0 do not hold, the dependent speeds the caller did
not give are solved from them. The Newton step is damped (Levenberg–Marquardt): it stays
short where ∂f/∂q_d is nearly singular and every accepted step lowers |f|. A start where
the gradient of |f|² vanishes without f doing so, such as a four-bar linkage stretched
straight along its ground line at q = 0, stalls any such method: then fixed starts near the
guess are tried.
"""

from __future__ import annotations

from collections.abc import Callable, Collection, Mapping
from typing import Any

import numpy as np
import symengine
import sympy

from eomgen.check.evaluate import evaluate
from eomgen.derive.engine import to_engine
from eomgen.derive.minimal import dependent_speeds
from eomgen.errors import Location, SpecError
from eomgen.model import Model

TOL = 1e-9  # |f| and |A q̇ + b| a state must reach, as the runs' constraint checks demand
STEPS = 100  # Newton steps
HALVINGS = 40  # damping increases of one step, before it is given up as not lowering |f|
DAMPING = 1.0  # the first μ, relative to the largest diagonal entry of JᵀJ
RESTARTS, RESTART_SCALE, RESTART_SEED = 8, 0.5, 7  # fixed starts tried if the guess stalls


def complete_coordinates(
    model: Model,
    q0: np.ndarray,
    values: Mapping[sympy.Symbol, float],
    t: float,
    where: Location | None,
    what: str,
) -> np.ndarray:
    """q0 with its dependent coordinates moved onto f(q, t) = 0, or q0 itself if f holds there
    to TOL; a SpecError at `where` naming `what`, the constraint and its residual if Newton's
    method stops short of a solution or ends where ∂f/∂q_d is singular."""
    holonomic = [
        (c.name, c.position) for c in model.constraints.constraints if c.position is not None
    ]
    if not holonomic:
        return q0
    fixed: dict[sympy.Symbol, sympy.Expr] = {s: sympy.Float(v) for s, v in values.items()}
    fixed[model.t] = sympy.Float(t)
    positions = [f.xreplace(model.explicit_inputs).xreplace(fixed) for _, f in holonomic]
    coords = [c.q for c in model.coordinates]
    jacobian = [[sympy.diff(f, q) for q in coords] for f in positions]
    engine = [to_engine(q) for q in coords]
    f_of = symengine.Lambdify(engine, [to_engine(f) for f in positions], real=True)
    j_of = symengine.Lambdify(engine, [to_engine(e) for row in jacobian for e in row], real=True)

    def residual(q: np.ndarray) -> np.ndarray:
        return np.asarray(f_of(q), dtype=float).reshape(len(positions))

    q, r = np.array(q0, dtype=float), residual(q0)
    if np.max(np.abs(r)) <= TOL:
        return q
    unknown = dependent_speeds(model)  # the coordinates whose speeds are dependent
    shifts = np.random.default_rng(RESTART_SEED).uniform(-1.0, 1.0, (RESTARTS, len(unknown)))
    best = q, r
    for shift in (np.zeros(len(unknown)), *(RESTART_SCALE * shifts)):
        start = np.array(q0, dtype=float)
        start[unknown] += shift
        q, r = _newton(residual, j_of, start, unknown, len(positions))
        if np.max(np.abs(r)) <= TOL:
            break
        if np.linalg.norm(r) < np.linalg.norm(best[1]):
            best = q, r
    else:
        q, r = best
    worst = int(np.argmax(np.abs(r)))
    names = ", ".join(model.coordinates[j].name for j in unknown) or "none"
    if not np.max(np.abs(r)) <= TOL:
        raise SpecError(
            where,
            f"{what}: the holonomic constraints have no solution for the dependent coordinates "
            f"({names}) near the given ones: Newton's method stops at constraint "
            f"'{holonomic[worst][0]}' = {r[worst]:.3g}",
            "check the parameters (can the loop close?), or give other independent "
            "coordinates or a guess of the dependent ones nearer a solution",
        )
    whole = np.asarray(j_of(q), dtype=float).reshape(len(positions), len(coords))
    if np.linalg.matrix_rank(whole[:, unknown]) < len(positions):
        raise SpecError(
            where,
            f"{what}: the completed coordinates are a singular configuration (the Jacobian of "
            f"the holonomic constraints in {names} is singular there)",
            "start away from it: give other independent coordinates",
        )
    return q


def _newton(
    residual: Callable[[np.ndarray], np.ndarray],
    jacobian: Callable[[np.ndarray], Any],
    start: np.ndarray,
    unknown: list[int],
    rows: int,
) -> tuple[np.ndarray, np.ndarray]:
    """(q, f(q)) where damped Newton (Levenberg–Marquardt) from `start`, moving the `unknown`
    entries, stops: at f = 0 to rounding, or where no damped step lowers |f|. The step
    δ = −(JᵀJ + μI)⁻¹Jᵀf is Newton's where J is regular and μ → 0, and short where J is
    nearly singular, so the iterates stay near the guess instead of leaping by 2π turns."""
    q, r = start, residual(start)
    mu = 0.0
    for _ in range(STEPS if unknown else 0):
        whole = np.asarray(jacobian(q), dtype=float).reshape(rows, len(q))
        j = whole[:, unknown]
        normal, gradient = j.T @ j, j.T @ r
        mu = mu or DAMPING * max(float(np.max(np.diag(normal))), 1.0)
        for _ in range(HALVINGS):
            step = np.linalg.solve(normal + mu * np.eye(len(unknown)), -gradient)
            trial = q.copy()
            trial[unknown] += step
            r_trial = residual(trial)
            if np.linalg.norm(r_trial) < np.linalg.norm(r):
                mu /= 3.0
                break
            mu *= 4.0
        else:
            break  # no damped step lowers |f|: a point of least |f| (or rounding) is reached
        q, r = trial, r_trial
    return q, r


def complete_speeds(
    model: Model,
    point: Mapping[sympy.Symbol, float],
    qd0: np.ndarray,
    given: Collection[int],
) -> np.ndarray:
    """qd0 with the dependent speeds not in `given` solved from A q̇ + b = 0 at `point` (values
    of the parameters, t and q), or qd0 itself if the constraints hold there to TOL relative
    (whether the result satisfies them is for the caller to check)."""
    cons = model.constraints.constraints
    if not cons:
        return qd0
    n = len(qd0)
    exprs = [e.xreplace(model.explicit_inputs) for c in cons for e in (*c.row, c.offset)]
    numbers = evaluate(exprs, point, 1).reshape(len(cons), n + 1)
    a, b = numbers[:, :n], numbers[:, n]
    if np.max(np.abs(a @ qd0 + b)) <= TOL * max(1.0, float(np.max(np.abs(qd0)))):
        return qd0
    unknown = [j for j in dependent_speeds(model) if j not in given]
    rest = [j for j in range(n) if j not in unknown]
    qd = np.array(qd0, dtype=float)
    if unknown:
        qd[unknown] = np.linalg.lstsq(a[:, unknown], -(a[:, rest] @ qd[rest] + b), rcond=None)[0]
    return qd
