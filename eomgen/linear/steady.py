"""Is an operating point an equilibrium or a steady motion, and steady motions found by solving.

A steady motion (relative equilibrium) of a system with cyclic coordinates has every speed
derivative zero while the coordinates that move (q̇ ≠ 0) are ones the dynamics do not depend
on; it is found by fixing some states (e.g. the cyclic velocities) and solving for others.
The input channels u of the point take part: a pendulum held at θ₀ by a torque τ₀ is an
equilibrium only with τ₀ = m g l sin θ₀.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import replace

import numpy as np
import sympy

from eomgen.equations import Equations
from eomgen.errors import SpecError
from eomgen.linear.equilibria import compile_numeric
from eomgen.linear.linearize import (
    depends_on_time,
    input_sensitivity,
    kinematics,
    speed_derivatives,
)
from eomgen.linear.point import SHIFTS, OperatingPoint

SINGULAR_THERE = "the mass matrix is singular there"
NEWTON_STEPS = 8  # for the input that holds a state (affine inputs need one)


def steadiness(eqs: Equations, point: OperatingPoint) -> str | None:
    """None if `point` is an equilibrium or a steady motion, else what is wrong.

    Steady: ṡ = 0 at the point's inputs, and it stays 0 when the moving coordinates (and the
    time, if the equations depend on it) are advanced by SHIFTS; a coordinate that starts to
    move at an advanced state (e.g. y of a disc rolling in a circle once psi has turned) joins
    the moving ones."""
    x, p, u = point.state, point.parameters, point.inputs
    timed = depends_on_time(eqs)
    speeds = x[eqs.nq :]
    tol = 1e-8 * max(1.0, float(np.dot(speeds, speeds)))
    moving: set[int] = set()
    grown = True
    while grown:
        grown = False
        for shift in (0.0, *SHIFTS):
            y = x.copy()
            y[sorted(moving)] += shift
            t = point.t + (shift if timed else 0.0)
            try:
                sdot = speed_derivatives(eqs, y, p, u, t=t)
            except np.linalg.LinAlgError:
                return SINGULAR_THERE
            worst = int(np.argmax(np.abs(sdot))) if sdot.size else 0
            if sdot.size and abs(sdot[worst]) > tol:
                name = eqs.speed_names[worst] + "'"
                if shift == 0.0:
                    return f"{name} = {sdot[worst]:.6g} at the operating point: not an equilibrium"
                moved = ", ".join(eqs.coordinate_names[j] for j in sorted(moving))
                return (
                    f"{name} = {sdot[worst]:.6g} once {'t and ' if timed else ''}the moving "
                    f"coordinates ({moved}) advance by {shift}: the motion is not steady"
                )
            rates = kinematics(eqs, y, p, u, t=t)
            new = {j for j in range(eqs.nq) if abs(rates[j]) > 1e-12 * max(1.0, abs(x[j]))}
            if new - moving:
                moving |= new
                grown = True
                break
    return None


def require_steady(eqs: Equations, point: OperatingPoint) -> None:
    """Refuse to linearise about a state that is neither an equilibrium nor a steady motion.
    With input channels given (`point.held`) the error is located at the first of them; the
    hint gives the inputs that would hold the state, when Newton's method finds them."""
    problem = steadiness(eqs, point)
    if not problem:
        return
    hint = "give --at values of an equilibrium or steady motion (the report lists equilibria)"
    if problem == SINGULAR_THERE:
        hint = "give a point with --at where the mass matrix is regular"
    names = [c.name for c in eqs.channels]
    held = ""
    if point.held:
        held = " with " + ", ".join(
            f"{n} = {v:.12g}" for n, v in zip(names, point.inputs) if n in point.held
        )
    holding = holding_inputs(eqs, point)
    if holding is not None:
        hint = "these inputs hold the state: " + " ".join(
            f"--at {n}={float(v)!r}" for n, v in zip(names, holding)
        )
    raise SpecError(
        point.where,
        f"cannot linearise {eqs.name} about this operating point{held}: {problem}",
        hint,
    )


def holding_inputs(eqs: Equations, point: OperatingPoint) -> np.ndarray | None:
    """The input channels u that make `point`'s state steady, by Newton's method on
    ṡ(x, u) = 0 with ∂ṡ/∂u = M⁻¹ ∂F/∂u (least squares when there are more inputs than
    speeds), or None when it does not converge to a steady point."""
    if not eqs.channels:
        return None
    u = point.inputs.copy()
    for _ in range(NEWTON_STEPS):
        try:
            sdot = speed_derivatives(eqs, point.state, point.parameters, u, point.t)
            b_s = input_sensitivity(eqs, point.state, point.parameters, u, point.t)
        except np.linalg.LinAlgError:
            return None
        u = np.subtract(u, np.linalg.lstsq(b_s, sdot, rcond=None)[0])
        if steadiness(eqs, replace(point, inputs=u)) is None:
            return np.asarray(u)
    return None


def steady_motion(
    eqs: Equations,
    point: OperatingPoint,
    unknowns: Sequence[str],
    holonomic: Sequence[sympy.Expr] = (),
) -> OperatingPoint:
    """Solve ṡ = 0 (and the holonomic constraints `holonomic`, as expressions of the states) for
    the states named in `unknowns`, the others fixed at `point` (e.g. the cyclic velocities),
    starting from `point`, at its inputs; check the result with `steadiness`."""
    index = [eqs.state_names.index(n) for n in unknowns]
    constraint = compile_numeric((*eqs.states, *eqs.parameters), list(holonomic))

    def residual(free: np.ndarray) -> np.ndarray:
        x = point.state.copy()
        x[index] = free
        sdot = speed_derivatives(eqs, x, point.parameters, point.inputs, t=point.t)
        held = np.asarray(constraint(np.concatenate([x, point.parameters])), dtype=float)
        return np.concatenate([sdot, held.ravel()])

    # imported when used: SciPy's import took 0.5 s of every `eomgen derive`
    import scipy.optimize

    sol = scipy.optimize.least_squares(
        residual, point.state[index], xtol=1e-15, ftol=1e-15, gtol=1e-15, method="lm"
    )
    x = point.state.copy()
    x[index] = sol.x
    return replace(point, state=x, origin=f"steady motion solved for {', '.join(unknowns)}")
