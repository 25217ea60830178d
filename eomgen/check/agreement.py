"""C against NumPy, the emitted NumPy against the derived expressions, and (agree_forms) the
formulations of one system against each other."""

from __future__ import annotations

from pathlib import Path
from typing import Any

import numpy as np
import sympy

from eomgen.check.context import Context
from eomgen.check.evaluate import evaluate
from eomgen.check.results import FormRuns, Result, Trajectory
from eomgen.check.runs import DEFAULT_TOLERANCES, Tolerances, integrate
from eomgen.derive.forms import FORMS
from eomgen.errors import SpecError
from eomgen.system import System

SOLVE_SLACK = 10.0  # allowed C-vs-NumPy difference after a solve, in units of cond(M) eps
EPS = float(np.finfo(float).eps)


def agreement(ctx: Context, trajectories: list[Trajectory]) -> list[Result]:
    """C against NumPy at states drawn from the runs (or random ones), and NumPy against the
    derived expressions."""
    eqs, checks = ctx.eqs, ctx.system.spec.checks
    rng = np.random.default_rng(0)
    count = checks.agreement_states
    if trajectories:
        pool = np.concatenate([tr.x for tr in trajectories])
        times = np.concatenate([tr.t for tr in trajectories])
        pick = rng.choice(len(pool), size=min(count, len(pool)), replace=False)
        x = pool[pick] * (1.0 + 0.05 * rng.standard_normal((len(pick), eqs.nx)))
        t = times[pick]
        p = trajectories[0].parameters
    else:
        x = rng.uniform(0.2, 0.9, size=(count, eqs.nx))
        t = rng.uniform(0.0, 1.0, size=count)
        p = np.asarray(eqs.parameter_defaults)
    u = rng.uniform(-1.0, 1.0, size=(len(x), len(eqs.channels)))
    results = []
    channels = u if eqs.channels else None
    solved = np.full(len(x), checks.agreement_tol)
    functions = ["rhs", "outputs"] if eqs.outputs else ["rhs"]
    if eqs.nz:  # a first-order system has no M z = F
        functions += ["mass_matrix", "forcing"]
        mass = np.asarray(ctx.module.mass_matrix(t, x, p, channels)).reshape(len(x), eqs.nz, -1)
        # rhs and outputs pass through the solve of M z = F: two backward-stable solvers may
        # differ by about cond(M) eps, so each state is allowed SOLVE_SLACK cond(M) eps too
        solved = np.maximum(solved, SOLVE_SLACK * np.linalg.cond(mass) * EPS)
    for function in functions:
        reference = np.asarray(getattr(ctx.module, function)(t, x, p, channels))
        reference = reference.reshape(len(x), -1)
        native, status, _ = ctx.native.evaluate(function, t, x, p, u)
        scale = np.maximum(np.max(np.abs(reference), axis=1), np.finfo(float).tiny)
        errors = np.max(np.abs(native - reference), axis=1) / scale
        allowed = (
            solved if function in ("rhs", "outputs") else np.full(len(x), checks.agreement_tol)
        )
        worst = int(np.argmax(errors / allowed))
        note = "" if status == 0 else f"M singular in C at {status} states"
        if status == 0 and allowed[worst] > checks.agreement_tol:
            note = f"cond(M) = {allowed[worst] / (SOLVE_SLACK * EPS):.2g} at the worst state"
        results.append(
            Result(
                ctx.name(),
                f"C = NumPy: {function} at {len(x)} states (relative)",
                float(errors[worst]) if status == 0 else np.inf,
                float(allowed[worst]),
                note,
            )
        )
    results += symbolic_agreement(ctx, t, x, p, u)
    return results


def symbolic_agreement(
    ctx: Context, t: np.ndarray, x: np.ndarray, p: np.ndarray, u: np.ndarray
) -> list[Result]:
    """The emitted NumPy code against the derived expressions, evaluated without printing."""
    eqs = ctx.eqs
    values: dict[sympy.Symbol, Any] = {eqs.t: t}
    values.update(zip(eqs.parameters, p))
    values.update((s, x[:, i]) for i, s in enumerate(eqs.states))
    values.update((s, u[:, i]) for i, s in enumerate(eqs.channels))
    inputs = u if eqs.channels else None
    unknowns = np.asarray(ctx.module.solve(t, x, p, inputs)[1])
    values.update((s, unknowns[:, i]) for i, s in enumerate(eqs.unknowns))
    cells = sorted(eqs.mass)
    pairs: dict[str, tuple[list[sympy.Expr], Any]] = {}
    if eqs.nz:
        pairs["mass_matrix"] = (
            [eqs.mass[c] for c in cells],
            ctx.module.mass_matrix(t, x, p, inputs)[
                :, [c[0] for c in cells], [c[1] for c in cells]
            ],
        )
        pairs["forcing"] = (list(eqs.forcing), ctx.module.forcing(t, x, p, inputs))
    else:  # a first-order rhs is the kinematics themselves
        pairs["rhs"] = (list(eqs.kinematics), ctx.module.rhs(t, x, p, inputs))
    if eqs.outputs:
        pairs["outputs"] = (list(eqs.outputs.values()), ctx.module.outputs(t, x, p, inputs))
    results = []
    for function, (exprs, emitted) in pairs.items():
        reference = evaluate(exprs, values, len(x))
        scale = np.maximum(np.max(np.abs(reference), axis=1), np.finfo(float).tiny)
        error = float(np.max(np.max(np.abs(np.asarray(emitted) - reference), axis=1) / scale))
        results.append(
            Result(ctx.name(), f"NumPy = derived expressions: {function} (relative)", error, 1e-12)
        )
    return results


def form_runs(
    system: System, folder: Path, dense: bool = False, tolerances: Tolerances = DEFAULT_TOLERANCES
) -> list[FormRuns]:
    """agree_forms: every run integrated in every listed formulation (none if not listed),
    with `tolerances`; `dense` keeps the continuous solutions, for the pictures."""
    checks = system.spec.checks
    if not checks.agree_forms:
        return []
    unknown = [f for f in checks.agree_forms if f not in FORMS]
    if unknown:
        raise SpecError(
            checks.location,
            f"unknown form '{unknown[0]}' in agree_forms",
            f"forms: {', '.join(FORMS)}",
        )
    result = []
    for form in checks.agree_forms:
        ctx = Context(system, system.derive(form), folder / f"agree-{form}")
        runs = tuple(integrate(ctx, run, tolerances, dense=dense) for run in checks.runs)
        result.append(FormRuns(ctx.eqs.form, ctx.eqs.nq, runs))
    return result


def form_agreement(system: System, forms: list[FormRuns]) -> list[Result]:
    """agree_forms: every listed formulation gives the same q(t) from the same initial motion
    as the first one."""
    if not forms:
        return []
    checks, first = system.spec.checks, forms[0]
    results = []
    for k, run in enumerate(checks.runs):
        reference = first.trajectories[k].x[:, : first.nq]
        for other in forms[1:]:
            error = float(np.max(np.abs(other.trajectories[k].x[:, : other.nq] - reference)))
            results.append(
                Result(
                    system.name,
                    f"{run.name}: q(t) of {other.form} = {first.form}",
                    error,
                    checks.agree_tol if run.agree_tol is None else run.agree_tol,
                )
            )
    return results
