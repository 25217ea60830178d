"""Operating points: parsed from NAME=EXPR pairs, completed through the constraints, checked
to be an equilibrium or a steady motion, found as steady motions, or chosen by the default rule.

A steady motion (relative equilibrium) of a system with cyclic coordinates has every speed
derivative zero while the coordinates that move (q̇ ≠ 0) are ones the dynamics do not depend
on; it is found by fixing some states (e.g. the cyclic velocities) and solving for others.
"""

from __future__ import annotations

import math
from collections.abc import Iterator, Mapping, Sequence
from dataclasses import dataclass, replace

import numpy as np
import scipy.optimize
import sympy

from eomgen.derive.lagrange import speed_name
from eomgen.equations import Equations
from eomgen.errors import Location, SpecError
from eomgen.linear.equilibria import compile_numeric, potential_equilibria
from eomgen.linear.kinks import kink_location
from eomgen.linear.linearize import (
    KinkError,
    Linearization,
    kinematics,
    linearize,
    speed_derivatives,
)
from eomgen.spec.expressions import Scope, parse_expression
from eomgen.system import System

SHIFTS = (0.37, 1.1)  # moving coordinates and time are advanced by these to test steadiness
SINGULAR_THERE = "the mass matrix is singular there"


@dataclass(frozen=True)
class OperatingPoint:
    """A state of the Equations (x, in their order), the parameter values and the time."""

    state: np.ndarray
    parameters: np.ndarray
    t: float = 0.0
    origin: str = ""
    steady: bool = True  # False only for the fallback of default_point


def base_form(system: System) -> str:
    """Constrained systems are linearised on the minimal form, the others on Euler–Lagrange."""
    return "minimal" if system.model.constrained else "lagrange"


def _where(text: str) -> Location:
    return Location("command line", 1, 1 + len(text))


def parameter_scope(system: System, extra: Mapping[str, sympy.Symbol]) -> Scope:
    """Parameters, structural sizes, `extra` symbols and the parameter-only `checks.let` names."""
    model = system.model
    names: dict[str, sympy.Expr] = {p.name: p.symbol for p in model.parameters}
    names.update({k: sympy.Integer(v) for k, v in model.sizes.items()})
    names.update(extra)
    for name, src in system.spec.checks.let.items():
        try:
            names[name] = parse_expression(src.text, src.location, Scope(dict(names)))
        except SpecError:
            continue  # a helper that uses states: not usable in an operating point
    return Scope(names)


def parameter_values(system: System, overrides: Mapping[str, float]) -> dict[sympy.Symbol, float]:
    values = {p.symbol: p.default for p in system.model.parameters}
    known = {p.name: p.symbol for p in system.model.parameters}
    for name, value in overrides.items():
        if name not in known:
            raise SpecError(
                None,
                f"'{name}' is not a parameter of {system.name}",
                f"parameters: {', '.join(known) or 'none'}",
            )
        values[known[name]] = value
    return values


def operating_point(
    system: System,
    eqs: Equations,
    at: Mapping[str, str],
    values: Mapping[sympy.Symbol, float],
    extra: Mapping[str, sympy.Symbol] | None = None,
    origin: str = "--at",
    where: Location | None = None,
    locations: Mapping[str, Location] | None = None,
) -> OperatingPoint:
    """x₀ from NAME=EXPR pairs naming coordinates, speeds q̇, quasi-velocities or the states of
    `eqs` (unnamed ones are 0); dependent speeds follow from the constraints, and a given one
    that disagrees with them is refused, as is a violated holonomic constraint."""
    model = system.model
    scope = parameter_scope(system, extra or {})
    coords = model.coordinates
    q_names = [c.name for c in coords]
    qd_names = [speed_name(c.name) for c in coords]
    v_names = [v.name for v in model.constraints.quasi]
    number: dict[str, float] = {}
    floats = {k: sympy.Float(v) for k, v in values.items()}
    for name, text in at.items():
        location = (locations or {}).get(name, where)
        expr = parse_expression(text, location or _where(f"{name}="), scope)
        value = sympy.sympify(expr).xreplace(floats)
        if not value.is_number:
            raise SpecError(
                location,
                f"'{name}={text}' does not reduce to a number",
                "use numbers and parameters",
            )
        number[name.replace(" ", "")] = _real(name, text, value, location, values)
    unknown = [n for n in number if n not in {*q_names, *qd_names, *v_names, *eqs.state_names}]
    if unknown and unknown[0] in {c.name for c in eqs.channels}:
        raise SpecError(
            where,
            f"'{unknown[0]}' is an input channel of {system.name}: the operating point is a "
            "state, linearised about zero inputs",
            "give states with --at; B and D of the report describe the inputs",
        )
    if unknown:
        known = [*eqs.state_names, *(n for n in qd_names if n not in eqs.state_names)]
        raise SpecError(
            where,
            f"'{unknown[0]}' is not a coordinate, speed or quasi-velocity of {system.name}",
            f"known: {', '.join(known[:12])}{' ...' if len(known) > 12 else ''}",
        )
    point: dict[sympy.Symbol, float] = {**values, model.t: 0.0}
    point.update({c.q: number.get(c.name, 0.0) for c in coords})
    used_v = [n for n in number if n in v_names]
    given_qd = {n: number[n] for n in number if n in qd_names}
    if used_v and given_qd:
        raise SpecError(where, "give the speeds one way: q_dot values or quasi-velocity values")
    if used_v:
        alpha = sympy.Matrix([list(v.row) for v in model.constraints.quasi]).xreplace(point)
        v0 = sympy.Matrix([number.get(n, 0.0) for n in v_names])
        qd = np.array(alpha.LUsolve(v0), dtype=float).ravel()
    else:
        qd = np.array([given_qd.get(n, 0.0) for n in qd_names])
    point.update({c.speed: v for c, v in zip(coords, qd)})
    x0 = np.array([float(sympy.N(e.xreplace(point))) for e in eqs.initial_state])
    for k, name in enumerate(eqs.state_names):  # states of this form given by their own names
        if name in number and name not in q_names and name not in qd_names:
            x0[k] = number[name]
    p = np.array([values[s] for s in eqs.parameters], dtype=float)
    full = kinematics(eqs, x0, p)
    for name, value in given_qd.items():
        implied = full[qd_names.index(name)]
        if abs(implied - value) > 1e-9 * max(1.0, abs(value)):
            raise SpecError(
                where,
                f"{name} = {value:.12g} violates the constraints, which give {name} = {implied:.12g}",
                "give the independent speeds "
                f"({', '.join(eqs.speed_names)}) and let eomgen complete the others",
            )
    at_q = {**point, **{c.speed: v for c, v in zip(coords, full)}}
    for con in model.constraints.constraints:
        if con.position is not None:
            drift = float(sympy.N(con.position.xreplace(at_q)))
            if abs(drift) > 1e-9:
                raise SpecError(
                    where,
                    f"the operating point violates constraint '{con.name}' (f = {drift:.3g})",
                    "give coordinates that satisfy the holonomic constraints",
                )
    return OperatingPoint(x0, p, 0.0, origin)


def _real(
    name: str,
    text: str,
    value: sympy.Expr,
    location: Location | None,
    values: Mapping[sympy.Symbol, float],
) -> float:
    """The value of NAME=TEXT as a finite real number, or a located error."""
    try:
        number = complex(sympy.N(value))
    except TypeError:  # zoo, an infinity with no direction
        number = complex(math.nan)
    if number.imag == 0 and math.isfinite(number.real):
        return number.real
    settings = ", ".join(f"{s} = {v:g}" for s, v in values.items() if s.name in text)
    raise SpecError(
        location,
        f"{name} = {text} is {sympy.N(value, 6)}{f' with {settings}' if settings else ''}: "
        "not a finite real number",
        "a function is taken outside its domain (sqrt or log of a negative number, a division "
        "by zero): change the value or the parameters",
    )


def steadiness(eqs: Equations, point: OperatingPoint) -> str | None:
    """None if `point` is an equilibrium or a steady motion, else what is wrong.

    Steady: ṡ = 0, and it stays 0 when the moving coordinates (and the time, if the equations
    depend on it) are advanced by SHIFTS; a coordinate that starts to move at an advanced state
    (e.g. y of a disc rolling in a circle once psi has turned) joins the moving ones."""
    x, p = point.state, point.parameters
    timed = any(
        eqs.t in e.free_symbols for e in (*eqs.forcing, *eqs.kinematics, *eqs.mass.values())
    )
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
                sdot = speed_derivatives(eqs, y, p, t=t)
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
            rates = kinematics(eqs, y, p, t=t)
            new = {j for j in range(eqs.nq) if abs(rates[j]) > 1e-12 * max(1.0, abs(x[j]))}
            if new - moving:
                moving |= new
                grown = True
                break
    return None


def require_steady(eqs: Equations, point: OperatingPoint) -> None:
    """Refuse to linearise about a state that is neither an equilibrium nor a steady motion."""
    problem = steadiness(eqs, point)
    if problem:
        raise SpecError(
            None,
            f"cannot linearise {eqs.name} about this operating point: {problem}",
            "give --at values of an equilibrium or steady motion (the report lists equilibria)",
        )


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
        yield OperatingPoint(
            at_rest, first.parameters, 0.0, f"coordinates of run '{runs[0].name}', at rest"
        )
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
            seed = OperatingPoint(start, first.parameters, 0.0)
            fixed = ", ".join(eqs.state_names[j] for j in sorted(cyclic) if j >= eqs.nq)
            origin = f"steady motion with {fixed} of run '{runs[0].name}'"
            try:
                found = steady_motion(eqs, seed, free, holonomic)
            except np.linalg.LinAlgError:
                tried.append(f"{origin}: the search met a singular mass matrix")
            else:
                yield OperatingPoint(found.state, found.parameters, 0.0, origin)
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
    yield OperatingPoint(np.zeros(eqs.nx), p, 0.0, _label("rest", settings))
    found = sorted(potential_equilibria(system, values), key=lambda e: e.stable is not True)
    for eq in found[:1]:
        x = np.concatenate([eq.coordinates, np.zeros(eqs.ns)])
        yield OperatingPoint(x, p, 0.0, _label("equilibrium of Theorem 2.1", settings))


def _cyclic(eqs: Equations, point: OperatingPoint) -> set[int]:
    """Coordinates the speed derivatives do not depend on (tested at two shifted states), with
    their velocities (the speeds named <coordinate>_dot) when those are states."""
    try:
        base = speed_derivatives(eqs, point.state, point.parameters)
    except np.linalg.LinAlgError:
        return set()
    result: set[int] = set()
    for j in range(eqs.nq):
        same = True
        for shift in SHIFTS:
            y = point.state.copy()
            y[j] += shift
            try:
                same &= bool(
                    np.allclose(
                        speed_derivatives(eqs, y, point.parameters), base, rtol=1e-12, atol=1e-12
                    )
                )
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


def steady_motion(
    eqs: Equations,
    point: OperatingPoint,
    unknowns: Sequence[str],
    holonomic: Sequence[sympy.Expr] = (),
) -> OperatingPoint:
    """Solve ṡ = 0 (and the holonomic constraints `holonomic`, as expressions of the states) for
    the states named in `unknowns`, the others fixed at `point` (e.g. the cyclic velocities),
    starting from `point`; the result is checked with `steadiness`."""
    index = [eqs.state_names.index(n) for n in unknowns]
    constraint = compile_numeric((*eqs.states, *eqs.parameters), list(holonomic))

    def residual(free: np.ndarray) -> np.ndarray:
        x = point.state.copy()
        x[index] = free
        sdot = speed_derivatives(eqs, x, point.parameters, t=point.t)
        held = np.asarray(constraint(np.concatenate([x, point.parameters])), dtype=float)
        return np.concatenate([sdot, held.ravel()])

    sol = scipy.optimize.least_squares(
        residual, point.state[index], xtol=1e-15, ftol=1e-15, gtol=1e-15, method="lm"
    )
    x = point.state.copy()
    x[index] = sol.x
    return OperatingPoint(
        x, point.parameters, point.t, f"steady motion solved for {', '.join(unknowns)}"
    )


def linearize_point(system: System, eqs: Equations, point: OperatingPoint) -> Linearization:
    """A, B, C, D of `eqs` at `point`; a located error where a force or output written with
    abs or sign has no derivative there, or where M is singular."""
    try:
        lin = linearize(eqs, point.state, point.parameters, t=point.t)
    except KinkError as exc:
        location, what = kink_location(system.model, exc.kink)
        kind = "abs" if exc.kink.kind is sympy.Abs else "sign"
        raise SpecError(
            location,
            f"the {what} has no derivative at the operating point ({point.origin}): "
            f"{kind}({exc.kink.argument}) is at its kink, {exc.kink.argument} = 0",
            f"linearise about a point where {exc.kink.argument} is not 0, or write the force "
            "with a smooth function",
        ) from None
    except np.linalg.LinAlgError:
        raise SpecError(
            None,
            f"cannot linearise {eqs.name} at the operating point ({point.origin}): "
            "the mass matrix is singular there",
            "give a point with --at where the mass matrix is regular",
        ) from None
    if not (np.all(np.isfinite(lin.a)) and np.all(np.isfinite(lin.b))):
        raise SpecError(
            None,
            f"the linearisation of {eqs.name} at the operating point ({point.origin}) is not "
            "finite: an entry of A or B overflows",
            "a parameter value is too large or too small for doubles: rescale the units",
        )
    return lin
