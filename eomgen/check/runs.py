"""One run of `checks.runs`: its parameters, initial state and channel inputs, and its
integration (the compiled C right-hand side, eomgen.compiled, with SciPy's DOP853 or the run's
`method`, at rtol 1e-10 and atol 1e-12 unless the caller gives Tolerances; the implicit methods
get the emitted Jacobian d(dx/dt)/dx)."""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass
from typing import Any

import numpy as np
import sympy

from eomgen.check.completion import complete_coordinates, complete_speeds
from eomgen.check.context import Context, fixed_value
from eomgen.check.evaluate import evaluate, function_of
from eomgen.check.results import Trajectory
from eomgen.derive.lagrange import speed_name
from eomgen.errors import SpecError
from eomgen.spec.expressions import parse_expression
from eomgen.spec.schema import Run

RTOL, ATOL = 1e-10, 1e-12
MAX_SAMPLES = 10_000_000  # samples of one run: its arrays take about (NX + NZ + NY) × 8 bytes each
MAX_RHS_CALLS = 5_000_000  # right-hand-side calls of one run (the slipping ball needs 1.4 million)
PROGRESS_CALLS = 500  # right-hand-side calls between two progress reports
IMPLICIT = ("Radau", "BDF", "LSODA")  # the methods that take the Jacobian
SPARSE_STATES = 64  # above this many states, Radau and BDF get it as a sparse matrix (LSODA: dense)


class _TooManyCalls(Exception):
    """The integrator called the right-hand side more than MAX_RHS_CALLS times."""


@dataclass(frozen=True)
class Tolerances:
    """How a run is integrated: solve_ivp's rtol, the base atol (scaled per state by
    absolute_tolerance) and the method (None: the run's own `method`)."""

    rtol: float = RTOL
    atol: float = ATOL
    method: str | None = None


DEFAULT_TOLERANCES = Tolerances()


def integrate(
    ctx: Context,
    run: Run,
    tolerances: Tolerances = DEFAULT_TOLERANCES,
    progress: Callable[[float], None] | None = None,
    dense: bool = False,
) -> Trajectory:
    """Integrate one run and sample it at `run.samples` equally spaced times; `progress`, if
    given, is told the time reached every PROGRESS_CALLS right-hand-side calls. `dense` also
    keeps the continuous solution, for the pictures only: it holds an interpolant per step
    (checking the slipping ball, whose first run takes 370 000 steps, peaks at 620 MB with
    them and 160 MB without)."""
    eqs = ctx.eqs
    if run.samples > MAX_SAMPLES:
        raise SpecError(
            run.location,
            f"run '{run.name}' asks for {run.samples} samples, more than {MAX_SAMPLES}",
            "a few thousand samples resolve any closed form a check compares with",
        )
    params = run_parameters(ctx, run)
    values = dict(zip(eqs.parameters, params))
    x0 = initial_state(ctx, run, values)
    channel = channel_function(ctx, run, values)
    p = np.asarray(params)
    native_rhs = ctx.native.rhs_function(p)
    calls = 0

    def f(t: float, x: np.ndarray) -> np.ndarray:
        nonlocal calls
        calls += 1
        if calls > MAX_RHS_CALLS:
            raise _TooManyCalls(t)
        if progress is not None and calls % PROGRESS_CALLS == 0:
            progress(t)
        return native_rhs(t, x, channel(t))

    t_eval = np.linspace(0.0, run.t_end, run.samples)
    if not np.all(np.diff(t_eval) > 0.0):  # t_end below samples × the smallest double
        raise SpecError(
            run.location,
            f"run '{run.name}': t_end = {run.t_end:g} is too short for {run.samples} distinct "
            "sample times",
            "give a t_end of at least 1e-300, or fewer samples",
        )
    method = tolerances.method or run.method
    options: dict[str, Any] = {}
    if method in IMPLICIT:  # the emitted Jacobian, instead of finite differences of f
        native_jac = ctx.native.jacobian_function(
            p, sparse=method != "LSODA" and eqs.nx > SPARSE_STATES
        )
        options["jac"] = lambda t, x: native_jac(t, x, channel(t))
    from scipy.integrate import solve_ivp  # here: SciPy's import is 0.7 s of every CLI call

    try:
        sol = solve_ivp(
            f,
            (0.0, run.t_end),
            x0,
            method=method,
            rtol=tolerances.rtol,
            atol=absolute_tolerance(ctx, x0, p, tolerances.atol),
            t_eval=t_eval,
            dense_output=dense,
            **options,
        )
    except np.linalg.LinAlgError as exc:
        raise SpecError(
            run.location,
            f"run '{run.name}': {exc}",
            "the run reaches a state where the equations cannot be solved for the accelerations",
        ) from None
    except _TooManyCalls as stop:
        raise SpecError(
            run.location,
            f"run '{run.name}' stopped at t = {stop.args[0]:.6g} of t_end = {run.t_end:g}: "
            f"the integrator evaluated the equations {MAX_RHS_CALLS} times",
            "shorten t_end, look for a blow-up or a pole of an input near that time, or give "
            "a stiff system `method: Radau`",
        ) from None
    if not sol.success:
        raise SpecError(
            run.location,
            f"run '{run.name}' failed to integrate: {sol.message}",
            "the solution may blow up or become stiff: shorten t_end or try another `method`",
        )
    return sampled(ctx, run, p, sol.t, sol.y.T, channel, sol.sol)


def sampled(
    ctx: Context,
    run: Run,
    p: np.ndarray,
    t: np.ndarray,
    x: np.ndarray,
    channel: Callable[[Any], np.ndarray],
    solution: Any = None,
) -> Trajectory:
    """The trajectory at times t and states x: its inputs u(t), unknowns z and outputs y,
    from the compiled C."""
    eqs = ctx.eqs
    u = np.stack([channel(np.asarray(s)) for s in t]) if eqs.channels else np.zeros((len(t), 0))
    z = ctx.native.solve_batch(t, x, p, u)[:, eqs.nx :]
    y = ctx.native.outputs_batch(t, x, p, u)
    return Trajectory(run, p, t, x, z, y, u, solution)


def absolute_tolerance(
    ctx: Context, x0: np.ndarray, p: np.ndarray, base: float = ATOL
) -> np.ndarray:
    """`base` (ATOL) per state. A momentum p_i = M_ij q̇_j gets ATOL M_ii (M at x0): the error
    in q̇ = M⁻¹(p − b) is then about ATOL, as in the Lagrange form, instead of ATOL/M_ii
    (a thin disc's inertia 1.5e-4 kg m² turns ATOL on p into 7e-9 rad/s on its spin)."""
    eqs = ctx.eqs
    atol = np.full(eqs.nx, base)
    if eqs.form == "hamilton":  # its speeds are momenta
        mass = ctx.native.mass_matrix(0.0, x0, p)
        scale = np.abs(np.diag(mass)[: eqs.ns])
        atol[eqs.nq :] *= np.where(scale > 0.0, scale, 1.0)  # an indefinite M may have 0
    return atol


def run_parameters(ctx: Context, run: Run) -> list[float]:
    """The parameter values of one run: the defaults, with the run's `parameters` put in."""
    eqs = ctx.eqs
    values = dict(zip(eqs.parameters, eqs.parameter_defaults))
    by_name = {p.name: p for p in eqs.parameters}
    for key, src in run.parameters.items():
        if key not in by_name:
            raise SpecError(
                src.location,
                f"run '{run.name}' sets unknown parameter '{key}'",
                "only non-structural parameters can be changed per run",
            )
        expr = parse_expression(src.text, src.location, ctx.parameter_scope)
        what = f"parameter {key} = {src.text} of run '{run.name}'"
        values[by_name[key]] = fixed_value(expr, values, src.location, what)
    return [values[p] for p in eqs.parameters]


def initial_state(ctx: Context, run: Run, values: dict[sympy.Symbol, float]) -> np.ndarray:
    """x(0) from the run's coordinates and either its speeds q̇ or its quasi-velocities v
    (unnamed ones are zero), completed through the constraints (eomgen.check.completion: the
    dependent coordinates by Newton's method, the dependent speeds not given by a solve),
    checked against them, mapped to this form's states."""
    model = ctx.system.model
    coords = model.coordinates
    q_names = [c.name for c in coords]
    qd_names = [speed_name(c.name) for c in coords]
    v_names = [v.name for v in model.constraints.quasi]
    q0, qd0, v0 = np.zeros(len(coords)), np.zeros(len(coords)), np.zeros(len(v_names))
    used_v = used_qd = False
    given_qd: set[int] = set()
    for key, src in run.initial.items():
        name = key.replace(" ", "")
        expr = parse_expression(src.text, src.location, ctx.parameter_scope)
        value = fixed_value(
            expr, values, src.location, f"initial value {key} = {src.text} of run '{run.name}'"
        )
        if name in q_names:
            q0[q_names.index(name)] = value
        elif name in qd_names and model.first_order:
            raise SpecError(
                src.location,
                f"'{key}': a first-order system's initial state is its coordinates",
                f"give {', '.join(q_names)}",
            )
        elif name in qd_names:
            qd0[qd_names.index(name)], used_qd = value, True
            given_qd.add(qd_names.index(name))
        elif name in v_names:
            v0[v_names.index(name)], used_v = value, True
        else:
            known = [*q_names, *qd_names, *v_names]
            raise SpecError(
                src.location,
                f"'{key}' in initial is not a coordinate, speed or quasi-velocity",
                f"known: {', '.join(known[:10])}{' ...' if len(known) > 10 else ''}",
            )
    if used_v and used_qd:
        raise SpecError(
            run.location,
            f"run '{run.name}' gives both speeds and quasi-velocities",
            "give the initial motion one way: q_dot values or quasi-velocity values",
        )
    what = f"the initial coordinates of run '{run.name}'"
    q0 = complete_coordinates(model, q0, values, 0.0, run.location, what)
    point: dict[sympy.Symbol, Any] = {**values, model.t: 0.0}
    point.update(zip((c.q for c in coords), q0))
    if used_v:
        rows = [list(v.row) for v in model.constraints.quasi]
        alpha_t = evaluate([e for row in rows for e in row], point, 1).reshape(
            len(rows), len(coords)
        )
        try:
            qd0 = np.linalg.solve(alpha_t, v0)
        except np.linalg.LinAlgError:
            raise SpecError(
                run.location,
                f"the quasi-velocities of run '{run.name}' do not determine the speeds at its "
                "initial coordinates (their matrix αᵀ(q) is singular there)",
                "start the run at other coordinates, or give the speeds q_dot instead",
            ) from None
    else:
        qd0 = complete_speeds(model, point, qd0, given_qd)
    point.update(zip((c.speed for c in coords), qd0))
    _check_constraints(ctx, run, point, qd0)
    state: np.ndarray = evaluate(list(ctx.eqs.initial_state), point, 1)[0]
    if not np.all(np.isfinite(state)):
        bad = ctx.eqs.state_names[int(np.argmin(np.isfinite(state)))]
        raise SpecError(
            run.location,
            f"the initial state of run '{run.name}' has {bad} = {state[~np.isfinite(state)][0]} "
            f"in the {ctx.eqs.form} form",
            "the form's states are undefined at these initial values: start elsewhere",
        )
    return state


def _check_constraints(
    ctx: Context, run: Run, point: dict[sympy.Symbol, Any], qd0: np.ndarray
) -> None:
    """Refuse initial speeds or coordinates that violate a constraint."""
    coords = ctx.system.model.coordinates
    for con in ctx.system.model.constraints.constraints:
        residual = float(
            evaluate([con.velocity_residual([c.speed for c in coords])], point, 1)[0, 0]
        )
        if not abs(residual) <= 1e-9 * max(1.0, float(np.max(np.abs(qd0)))):
            raise SpecError(
                run.location,
                f"the initial speeds of run '{run.name}' violate constraint "
                f"'{con.name}' (residual {residual:.3g})",
                "give speeds that satisfy the constraints, or quasi-velocities",
            )
        if con.position is not None:
            drift = float(evaluate([con.position], point, 1)[0, 0])
            if not abs(drift) <= 1e-9:
                raise SpecError(
                    run.location,
                    f"the initial coordinates of run '{run.name}' violate "
                    f"constraint '{con.name}' (f = {drift:.3g})",
                    "give coordinates that satisfy the holonomic constraints",
                )


def channel_function(
    ctx: Context, run: Run, values: dict[sympy.Symbol, float]
) -> Callable[[Any], np.ndarray]:
    """u(t) of one run: its `inputs`, each an expression of t and the parameters (unlisted
    channels are 0)."""
    eqs = ctx.eqs
    channels = [c.name for c in eqs.channels]
    exprs: list[sympy.Expr] = [sympy.Integer(0)] * len(channels)
    sources = {}
    for key, src in run.inputs.items():
        if key not in channels:
            raise SpecError(
                src.location,
                f"'{key}' is not an input channel of this system",
                f"channels: {', '.join(channels) or 'none'}",
            )
        exprs[channels.index(key)] = parse_expression(src.text, src.location, ctx.parameter_scope)
        sources[channels.index(key)] = src
    if not channels:
        return lambda t: np.zeros(0)
    if not any(eqs.t in e.free_symbols for e in exprs):
        fixed = np.array(
            [
                fixed_value(
                    e,
                    values,
                    sources[k].location if k in sources else run.location,
                    f"input {channels[k]} of run '{run.name}'",
                )
                for k, e in enumerate(exprs)
            ]
        )
        return lambda t: fixed
    at = function_of(exprs, values, eqs.t)
    return lambda tt: at(float(tt))
