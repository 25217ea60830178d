"""The default operating point of `eomgen linearize` without --at (docs/linearisation.md):
candidates tried in a fixed order, the first equilibrium or steady motion wins, a candidate
where the mass matrix is singular is skipped. Every candidate has zero inputs."""

from __future__ import annotations

from collections.abc import Iterator, Mapping
from dataclasses import replace

import numpy as np
import sympy

from eomgen.derive.lagrange import speed_name
from eomgen.equations import Equations
from eomgen.errors import SpecError
from eomgen.linear.equilibria import potential_equilibria
from eomgen.linear.linearize import speed_derivatives
from eomgen.linear.point import (
    SHIFTS,
    OperatingPoint,
    operating_point,
    parameter_scope,
    parameter_values,
)
from eomgen.linear.steady import SINGULAR_THERE, steadiness, steady_motion
from eomgen.spec.expressions import parse_expression
from eomgen.system import System


def default_point(system: System, eqs: Equations, overrides: Mapping[str, float]) -> OperatingPoint:
    """The rule, first success wins: (1) the first run's initial state, with its parameters;
    (2) the first run's coordinates at rest; (3) the rest state x = 0; (4) the first stable
    equilibrium of Theorem 2.1, else the first; (5) the steady motion with the first run's
    cyclic velocities, its other speeds 0 and its other coordinates solved for; then (3)-(4)
    with the parameters of each run that sets some. A candidate where M is singular, or that
    cannot be formed (a first run whose initial values are not real with these parameters),
    is skipped. If none is steady (a falling body), the first candidate with a regular M is
    returned with steady=False: a point of a trajectory, not a trim; if there is none, the
    error lists what was tried."""
    tried: list[str] = []
    fallback: tuple[OperatingPoint, str] | None = None
    for point in _candidates(system, eqs, overrides, tried):
        problem = steadiness(eqs, point)
        if problem is None:
            return point
        tried.append(f"{point.origin}: {problem}")
        if fallback is None and problem != SINGULAR_THERE:
            fallback = point, problem
    if fallback is None:  # every candidate has a singular M (a spherical pendulum at its poles)
        raise SpecError(
            system.spec.name_location or system.spec.location,
            f"{system.name}: no candidate operating point of the default rule can be "
            f"linearised; tried {'; '.join(tried)}",
            "give a point with --at where the mass matrix is regular, e.g. a steady motion",
        )
    point, problem = fallback
    return replace(point, origin=f"{point.origin}; not steady: {problem}", steady=False)


def _candidates(
    system: System, eqs: Equations, overrides: Mapping[str, float], tried: list[str]
) -> Iterator[OperatingPoint]:
    runs = system.spec.checks.runs
    values = parameter_values(system, overrides)
    p = np.array([values[s] for s in eqs.parameters], dtype=float)
    first: OperatingPoint | None = None
    if runs:
        settings = _run_values(system, 0, overrides)
        initial = {k: v.text for k, v in runs[0].initial.items()}
        origin = _label(f"first run '{runs[0].name}'", settings)
        try:
            first = operating_point(
                system,
                eqs,
                initial,
                parameter_values(system, settings),
                origin=origin,
                where=runs[0].location,
                locations={k: v.location for k, v in runs[0].initial.items()},
            )
        except SpecError as exc:
            tried.append(f"{origin}: {exc.message}")
    if first is not None:
        yield first
        at_rest = first.state.copy()
        at_rest[eqs.nq :] = 0.0
        yield replace(first, state=at_rest, origin=f"coordinates of run '{runs[0].name}', at rest")
    yield from _rest_and_equilibria(system, eqs, values, p, dict(overrides))
    if first is not None:
        cyclic = _cyclic(eqs, first)
        if cyclic:
            assert runs
            start = first.state.copy()
            speeds = [k for k in range(eqs.ns) if eqs.nq + k not in cyclic]
            start[[eqs.nq + k for k in speeds]] = 0.0
            free = [eqs.state_names[j] for j in range(eqs.nq) if j not in cyclic]
            holonomic = [
                c.position for c in system.model.constraints.constraints if c.position is not None
            ]
            fixed = ", ".join(eqs.state_names[j] for j in sorted(cyclic) if j >= eqs.nq)
            origin = f"steady motion with {fixed} of run '{runs[0].name}'"
            try:
                found = steady_motion(eqs, replace(first, state=start), free, holonomic)
            except np.linalg.LinAlgError:
                tried.append(f"{origin}: the search met a singular mass matrix")
            else:
                yield replace(found, origin=origin)
    for k, run in enumerate(runs):
        if run.parameters:
            settings = _run_values(system, k, overrides)
            run_values = parameter_values(system, settings)
            run_p = np.array([run_values[s] for s in eqs.parameters], dtype=float)
            yield from _rest_and_equilibria(system, eqs, run_values, run_p, settings)


def _rest_and_equilibria(
    system: System,
    eqs: Equations,
    values: Mapping[sympy.Symbol, float],
    p: np.ndarray,
    settings: Mapping[str, float],
) -> Iterator[OperatingPoint]:
    u = np.zeros(len(eqs.channels))
    yield OperatingPoint(np.zeros(eqs.nx), p, u, origin=_label("rest", settings))
    found = sorted(potential_equilibria(system, values), key=lambda e: e.stable is not True)
    for eq in found[:1]:
        x = np.concatenate([eq.coordinates, np.zeros(eqs.ns)])
        yield OperatingPoint(x, p, u, origin=_label("equilibrium of Theorem 2.1", settings))


def _cyclic(eqs: Equations, point: OperatingPoint) -> set[int]:
    """Coordinates the speed derivatives do not depend on (tested at two shifted states), with
    their velocities (the speeds named <coordinate>_dot) when those are states."""
    try:
        base = speed_derivatives(eqs, point.state, point.parameters, point.inputs)
    except np.linalg.LinAlgError:
        return set()
    result: set[int] = set()
    for j in range(eqs.nq):
        same = True
        for shift in SHIFTS:
            y = point.state.copy()
            y[j] += shift
            try:
                shifted = speed_derivatives(eqs, y, point.parameters, point.inputs)
                same &= bool(np.allclose(shifted, base, rtol=1e-12, atol=1e-12))
            except np.linalg.LinAlgError:
                same = False
        if same:
            result.add(j)
            velocity = speed_name(eqs.coordinate_names[j])
            if velocity in eqs.speed_names:
                result.add(eqs.nq + eqs.speed_names.index(velocity))
    return result


def _label(what: str, settings: Mapping[str, float]) -> str:
    extra = ", ".join(f"{k} = {v:g}" for k, v in settings.items())
    return f"{what} ({extra})" if extra else what


def _run_values(system: System, k: int, overrides: Mapping[str, float]) -> dict[str, float]:
    """A run's parameter settings as numbers (they may use other parameters and lets)."""
    run = system.spec.checks.runs[k]
    values = parameter_values(system, overrides)
    scope = parameter_scope(system, {})
    result = dict(overrides)
    for name, src in run.parameters.items():
        expr = parse_expression(src.text, src.location, scope).xreplace(values)
        result[name] = float(sympy.N(expr))
    return result
