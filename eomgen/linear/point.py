"""Operating points: parsed from NAME=EXPR pairs naming states and input channels, completed
through the constraints, and linearised (the steadiness check is eomgen.linear.steady, the
default point eomgen.linear.default)."""

from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import dataclass, replace

import numpy as np
import sympy

from eomgen.check.completion import complete_coordinates
from eomgen.derive.lagrange import speed_name
from eomgen.equations import Equations
from eomgen.errors import Location, SpecError
from eomgen.linear.kinks import kink_location
from eomgen.linear.linearize import (
    KinkError,
    Linearization,
    depends_on_time,
    kinematics,
    linearize,
)
from eomgen.spec.expressions import Scope, parse_expression
from eomgen.system import System

SHIFTS = (0.37, 1.1)  # how far moving coordinates (and t) are advanced to test a steady motion


@dataclass(frozen=True)
class OperatingPoint:
    """A state of the Equations (x, in their order), the parameter values, the values of the
    input channels (in the order of Equations.channels) and the time. `held` names the
    channels the point was given with, `where` is the place to report a point that is no
    equilibrium (the first of those channels' values on the command line)."""

    state: np.ndarray
    parameters: np.ndarray
    inputs: np.ndarray
    t: float = 0.0
    origin: str = ""
    steady: bool = True  # False only for the fallback of default_point
    held: tuple[str, ...] = ()
    where: Location | None = None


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
    """x₀ and u₀ from NAME=EXPR pairs naming coordinates, speeds q̇, quasi-velocities, the
    states of `eqs` or input channels (unnamed ones are 0); the dependent coordinates solve
    the holonomic constraints (Newton's method from their given values or 0, a located error
    if it finds no solution: eomgen.check.completion), dependent speeds follow from the
    constraints, and a given one that disagrees with them is refused. An explicit input u(t)
    is refused: the file fixes its value."""
    model = system.model
    scope = parameter_scope(system, extra or {})
    coords = model.coordinates
    q_names = [c.name for c in coords]
    qd_names = [speed_name(c.name) for c in coords]
    v_names = [v.name for v in model.constraints.quasi]
    channels = [c.name for c in eqs.channels]
    number: dict[str, float] = {}
    placed: dict[str, Location] = {}
    floats = {k: sympy.Float(v) for k, v in values.items()}
    for name, text in at.items():
        location = (locations or {}).get(name, where)
        placed[name.replace(" ", "")] = location or _where(f"{name}=")
        expr = parse_expression(text, location or _where(f"{name}="), scope)
        value = sympy.sympify(expr).xreplace(floats)
        if not value.is_number:
            raise SpecError(
                location,
                f"'{name}={text}' does not reduce to a number",
                "use numbers and parameters",
            )
        number[name.replace(" ", "")] = _real(name, text, value, location, values)
    known = {*q_names, *qd_names, *v_names, *eqs.state_names, *channels}
    unknown = [n for n in number if n not in known]
    explicit = {s.name: e for s, e in model.explicit_inputs.items()}
    if unknown and unknown[0] in explicit:
        name = unknown[0]
        base = next(i.name for i in system.spec.inputs if name in (i.name, *_rates(i.name)))
        raise SpecError(
            placed[name],
            f"'{name}' is fixed by the explicit input '{base}' of {system.name}: "
            f"{name} = {explicit[name]} at every time",
            f"declare {base} {{channel: true}} to give its value with --at",
        )
    if unknown:
        names = [*eqs.state_names, *(n for n in qd_names if n not in eqs.state_names), *channels]
        raise SpecError(
            where,
            f"'{unknown[0]}' is not a coordinate, speed, quasi-velocity or input channel of "
            f"{system.name}",
            f"known: {', '.join(names[:12])}{' ...' if len(names) > 12 else ''}",
        )
    q0 = np.array([number.get(c.name, 0.0) for c in coords])
    q0 = complete_coordinates(model, q0, values, 0.0, where, "the operating point")
    point: dict[sympy.Symbol, float] = {**values, model.t: 0.0}
    point.update({c.q: float(v) for c, v in zip(coords, q0)})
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
    u = np.array([number.get(n, 0.0) for n in channels], dtype=float)
    try:
        full = kinematics(eqs, x0, p, u)
    except np.linalg.LinAlgError:  # only where the rates need a solve (elimination: numeric)
        raise SpecError(
            where,
            f"the constraints of {eqs.name} cannot be solved for its dependent speeds at this "
            "point: their matrix is singular there",
            "give a point where the dependent speeds are determined",
        ) from None
    for name, value in given_qd.items():
        implied = full[qd_names.index(name)]
        if abs(implied - value) > 1e-9 * max(1.0, abs(value)):
            raise SpecError(
                where,
                f"{name} = {value:.12g} violates the constraints, which give {name} = {implied:.12g}",
                "give the independent speeds "
                f"({', '.join(eqs.speed_names)}) and let eomgen complete the others",
            )
    held = tuple(n for n in number if n in channels)
    return OperatingPoint(
        x0, p, u, 0.0, origin, held=held, where=placed[held[0]] if held else where
    )


def _rates(name: str) -> tuple[str, str]:
    """The derivatives an explicit input u brings: u_dot and u_ddot."""
    return f"{name}_dot", f"{name}_ddot"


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


def linearize_point(system: System, eqs: Equations, point: OperatingPoint) -> Linearization:
    """A, B, C, D of `eqs` at `point`; a located error where a force or output written with
    abs or sign has no derivative there, or where M is singular."""
    try:
        lin = linearize(eqs, point.state, point.parameters, point.inputs, t=point.t)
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
    return replace(lin, varies_with=varying_along(eqs, point, lin.a))


def varying_along(eqs: Equations, point: OperatingPoint, a: np.ndarray) -> tuple[str, ...]:
    """The coordinates that move at `point` (q̇ ≠ 0), and t if the equations depend on it, on
    which the part of A that decides stability depends: each is advanced by SHIFTS and A
    compared, to 1e-9 of its largest entry. The part that decides is A without the states no
    other state depends on (ignorable ones, found by ignorable_states): a disc's position
    x, y and yaw ψ may enter only each other's rows. If it changes (a spin angle, with speeds
    in the axes of the spinning body), A(t) is periodic and its eigenvalues at one instant
    decide nothing."""
    x, p, u = point.state, point.parameters, point.inputs
    rates = kinematics(eqs, x, p, u, t=point.t)
    scale = 1e-9 * max(1.0, float(np.max(np.abs(a))) if a.size else 1.0)
    timed = depends_on_time(eqs)
    candidates = [j for j in range(eqs.nq) if abs(rates[j]) > 1e-12] + ([-1] if timed else [])
    shifted: dict[int, list[np.ndarray]] = {}
    for j in candidates:
        for shift in SHIFTS:
            y, t = x.copy(), point.t + (shift if j < 0 else 0.0)
            if j >= 0:
                y[j] += shift
            try:
                shifted.setdefault(j, []).append(linearize(eqs, y, p, u, t=t).a)
            except (KinkError, np.linalg.LinAlgError):
                continue  # a state the motion may never reach; the others decide
    every = [a, *(m for ms in shifted.values() for m in ms)]
    kept = np.array(sorted(set(range(len(x))) - ignorable_states(every, scale)), dtype=int)
    core = np.ix_(kept, kept)
    return tuple(
        "t" if j < 0 else eqs.coordinate_names[j]
        for j, ms in shifted.items()
        if any(np.max(np.abs(m[core] - a[core]), initial=0.0) > scale for m in ms)
    )


def ignorable_states(matrices: list[np.ndarray], scale: float) -> set[int]:
    """The largest set C of states on which no state outside C depends in any of `matrices`
    (A[i, j] = 0 for i not in C, j in C): with them ordered last, A is block lower triangular,
    its eigenvalues are those of the other block and |C| zeros, and stability is the other
    block's."""
    ignorable: set[int] = set()
    size = matrices[0].shape[0]
    grown = True
    while grown:
        grown = False
        rows = [i for i in range(size) if i not in ignorable]
        for j in rows:
            if all(np.max(np.abs(m[rows, j]), initial=0.0) <= scale for m in matrices):
                ignorable.add(j)
                grown = True
                break
    return ignorable
