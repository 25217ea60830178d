"""`eomgen check`: integrate the emitted code and compare it with the checks of the YAML file.

For one system: derive, emit C and NumPy into a scratch folder, import the
NumPy module, compile the C header, then for each check produce a Result
(max error against tolerance). Runs integrate the C right-hand side (through
ctypes) with SciPy's DOP853, or the run's `method`, at rtol 1e-10, atol 1e-12;
outputs and accelerations along the run come from the NumPy module, and C and
NumPy are compared at states drawn from the runs.
"""

from __future__ import annotations

import importlib.util
import tempfile
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path
from types import ModuleType
from typing import Any

import numpy as np
import sympy
from scipy.integrate import solve_ivp

from eomgen.api import System, generated_files
from eomgen.check.evaluate import constant, evaluate
from eomgen.check.native import NativeModel
from eomgen.derive import FORMS
from eomgen.derive.lagrange import speed_name
from eomgen.emit.files import write_atomically
from eomgen.equations import Equations
from eomgen.errors import SpecError
from eomgen.spec.expressions import Scope, parse_expression
from eomgen.spec.schema import Expectation, Run, Source

RTOL, ATOL = 1e-10, 1e-12
SOLVE_SLACK = 10.0  # allowed C-vs-NumPy difference after a solve, in units of cond(M) eps
EPS = float(np.finfo(float).eps)


@dataclass(frozen=True)
class Result:
    system: str
    check: str
    error: float
    tol: float
    note: str = ""

    @property
    def passed(self) -> bool:
        return bool(np.isfinite(self.error)) and self.error <= self.tol


@dataclass
class Trajectory:
    """Samples of one run: times, states, accelerations, outputs and channel inputs."""

    run: Run
    parameters: np.ndarray
    t: np.ndarray
    x: np.ndarray
    z: np.ndarray  # the unknowns of M z = F: speed derivatives, then multipliers
    y: np.ndarray
    u: np.ndarray


class Checker:
    """Holds the emitted modules of one system while its checks run."""

    def __init__(self, system: System, eqs: Equations, folder: Path) -> None:
        self.system, self.eqs = system, eqs
        write_atomically(generated_files(eqs, folder))
        self.module = _import(folder / eqs.name / f"{eqs.name}.py", eqs.name)
        self.native = NativeModel(
            folder / eqs.name / f"{eqs.name}.h",
            eqs.name,
            eqs.nx,
            eqs.nz,
            len(eqs.outputs),
            len(eqs.channels),
        )
        self.output_symbols = {name: sympy.Symbol(name) for name in eqs.outputs}
        base = system.model.output_scope()
        names = {**base.names, **self.output_symbols}
        if "energy" in self.output_symbols:  # every form but first_order has E (2.87)
            names["energy"] = self.output_symbols["energy"]
        self.scope = Scope(names, base.families)
        self.parameter_scope = Scope(
            {p.name: p for p in eqs.parameters}
            | {"t": eqs.t}
            | {k: sympy.Integer(v) for k, v in system.model.sizes.items()}
        )
        constant = set(eqs.parameters) | {eqs.t}
        for name, src in system.spec.checks.let.items():  # named helpers, each may use the earlier
            if name in names:
                raise SpecError(src.location, f"'{name}' in checks.let clashes with another name")
            names[name] = parse_expression(src.text, src.location, self.scope)
            self.scope = Scope(names, base.families)
            if names[name].free_symbols <= constant:  # also usable in initial values
                self.parameter_scope = Scope({**self.parameter_scope.names, name: names[name]})

    def name(self) -> str:
        return self.eqs.name

    # -- runs --------------------------------------------------------------------------------

    def integrate(self, run: Run) -> Trajectory:
        eqs = self.eqs
        params = self.run_parameters(run)
        values = dict(zip(eqs.parameters, params))
        x0 = self.initial_state(run, values)
        channel = self.channel_function(run, values)
        p = np.asarray(params)
        native_rhs = self.native.rhs_function(p)

        def f(t: float, x: np.ndarray) -> np.ndarray:
            return native_rhs(t, x, channel(t))

        t_eval = np.linspace(0.0, run.t_end, run.samples)
        try:
            sol = solve_ivp(
                f,
                (0.0, run.t_end),
                x0,
                method=run.method,
                rtol=RTOL,
                atol=self.absolute_tolerance(x0, p),
                t_eval=t_eval,
            )
        except FloatingPointError as exc:
            raise SpecError(run.location, f"run '{run.name}': {exc}") from None
        if not sol.success:
            raise SpecError(run.location, f"run '{run.name}' failed to integrate: {sol.message}")
        x = sol.y.T
        u = (
            np.stack([channel(np.asarray(t)) for t in sol.t])
            if eqs.channels
            else np.zeros((len(sol.t), 0))
        )
        z = self.module.solve(sol.t, x, p, u if eqs.channels else None)[1]
        y = self.module.outputs(sol.t, x, p, u if eqs.channels else None)
        return Trajectory(run, p, sol.t, x, z, y, u)

    def absolute_tolerance(self, x0: np.ndarray, p: np.ndarray) -> np.ndarray:
        """ATOL per state. A momentum p_i = M_ij q̇_j gets ATOL M_ii (M at x0): the error in
        q̇ = M⁻¹(p − b) is then about ATOL, as in the Lagrange form, instead of ATOL/M_ii
        (a thin disc's inertia 1.5e-4 kg m² turns ATOL on p into 7e-9 rad/s on its spin)."""
        atol = np.full(self.eqs.nx, ATOL)
        if self.eqs.rates:  # the speeds of the hamilton form are momenta
            channels = np.zeros(len(self.eqs.channels)) if self.eqs.channels else None
            mass = np.asarray(self.module.mass_matrix(0.0, x0, p, channels))
            scale = np.abs(np.diag(mass)[: self.eqs.ns])
            atol[self.eqs.nq :] *= np.where(scale > 0.0, scale, 1.0)  # an indefinite M may have 0
        return atol

    def run_parameters(self, run: Run) -> list[float]:
        eqs = self.eqs
        values = dict(zip(eqs.parameters, eqs.parameter_defaults))
        by_name = {p.name: p for p in eqs.parameters}
        for key, src in run.parameters.items():
            if key not in by_name:
                raise SpecError(
                    src.location,
                    f"run '{run.name}' sets unknown parameter '{key}'",
                    "only non-structural parameters can be changed per run",
                )
            expr = parse_expression(src.text, src.location, self.parameter_scope)
            values[by_name[key]] = _constant(expr, values, src)
        return [values[p] for p in eqs.parameters]

    def initial_state(self, run: Run, values: dict[sympy.Symbol, float]) -> np.ndarray:
        """x(0) from the run's coordinates and either its speeds q̇ or its quasi-velocities v
        (unnamed ones are zero), checked against the constraints, mapped to this form's states."""
        model = self.system.model
        coords = model.coordinates
        q_names = [c.name for c in coords]
        qd_names = [speed_name(c.name) for c in coords]
        v_names = [v.name for v in model.constraints.quasi]
        q0, qd0, v0 = np.zeros(len(coords)), np.zeros(len(coords)), np.zeros(len(v_names))
        used_v = used_qd = False
        for key, src in run.initial.items():
            name = key.replace(" ", "")
            value = _constant(
                parse_expression(src.text, src.location, self.parameter_scope), values, src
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
        point: dict[sympy.Symbol, Any] = {**values, model.t: 0.0}
        point.update(zip((c.q for c in coords), q0))
        if used_v:
            rows = [list(v.row) for v in model.constraints.quasi]
            alpha_t = evaluate([e for row in rows for e in row], point, 1).reshape(
                len(rows), len(coords)
            )
            qd0 = np.linalg.solve(alpha_t, v0)
        point.update(zip((c.speed for c in coords), qd0))
        for con in model.constraints.constraints:
            residual = float(
                evaluate([con.velocity_residual([c.speed for c in coords])], point, 1)[0, 0]
            )
            if abs(residual) > 1e-9 * max(1.0, float(np.max(np.abs(qd0)))):
                raise SpecError(
                    run.location,
                    f"the initial speeds of run '{run.name}' violate constraint "
                    f"'{con.name}' (residual {residual:.3g})",
                    "give speeds that satisfy the constraints, or quasi-velocities",
                )
            if con.position is not None:
                drift = float(evaluate([con.position], point, 1)[0, 0])
                if abs(drift) > 1e-9:
                    raise SpecError(
                        run.location,
                        f"the initial coordinates of run '{run.name}' violate "
                        f"constraint '{con.name}' (f = {drift:.3g})",
                    )
        state: np.ndarray = evaluate(list(self.eqs.initial_state), point, 1)[0]
        return state

    def channel_function(
        self, run: Run, values: dict[sympy.Symbol, float]
    ) -> Callable[[Any], np.ndarray]:
        channels = [c.name for c in self.eqs.channels]
        exprs: list[sympy.Expr] = [sympy.Integer(0)] * len(channels)
        for key, src in run.inputs.items():
            if key not in channels:
                raise SpecError(src.location, f"'{key}' is not an input channel of this system")
            exprs[channels.index(key)] = parse_expression(
                src.text, src.location, self.parameter_scope
            )
        if not channels:
            return lambda t: np.zeros(0)
        if not any(self.eqs.t in e.free_symbols for e in exprs):
            fixed = np.array([_constant(e, values, run.location) for e in exprs])
            return lambda t: fixed
        t = self.eqs.t
        return lambda tt: evaluate(exprs, {**values, t: float(tt)}, 1)[0]

    def run_results(self, traj: Trajectory) -> list[Result]:
        run = traj.run
        arrays = self.sample_values(traj)
        results = []
        for exp in run.expect:
            quantity = self.parse(Source(exp.quantity, exp.location))
            value = self.parse(exp.value)
            both = self.values(exp.location, [quantity, value], arrays, len(traj.t))
            mask = window_mask(exp, traj)
            window = _window(exp.start, exp.stop)
            if not mask.any():
                raise SpecError(
                    exp.location,
                    f"the window{window} holds no samples of run '{run.name}'",
                    f"samples lie in [0, {run.t_end}]",
                )
            error = float(np.max(np.abs(both[mask, 0] - both[mask, 1])))
            shown = _short(exp.value.text)
            results.append(
                Result(self.name(), f"{run.name}: {exp.quantity} = {shown}{window}", error, exp.tol)
            )
        for exp in run.bounded:
            quantity = self.parse(Source(exp.quantity, exp.location))
            both = self.values(exp.location, [quantity, self.parse(exp.value)], arrays, len(traj.t))
            margin = float(np.max(both[:, 0] - both[:, 1]))
            results.append(
                Result(
                    self.name(),
                    f"{run.name}: {exp.quantity} <= {_short(exp.value.text)}",
                    margin,
                    0.0,
                    f"closest approach {-margin:.3g}" if margin <= 0 else "",
                )
            )
        for bound in run.conserved:
            series = self.series(bound.quantity, bound.location, arrays, len(traj.t))
            results.append(
                Result(
                    self.name(),
                    f"{run.name}: {bound.quantity} conserved",
                    float(np.max(np.abs(series - series[0]))),
                    bound.tol,
                )
            )
        for bound in run.decreasing:
            series = self.series(bound.quantity, bound.location, arrays, len(traj.t))
            rise = float(max(0.0, np.max(np.diff(series))))
            drop = series[0] - series[-1]
            results.append(
                Result(
                    self.name(),
                    f"{run.name}: {bound.quantity} never increases",
                    rise if drop > 0 else np.inf,
                    bound.tol,
                    f"total decrease {drop:.3g}",
                )
            )
        return results

    def series(
        self, quantity: str, location: Any, arrays: dict[sympy.Symbol, Any], samples: int
    ) -> np.ndarray:
        """One quantity (any expression) at every sample of a run."""
        values: np.ndarray = self.values(
            location, [self.parse(Source(quantity, location))], arrays, samples
        )
        return values[:, 0]

    def parse(self, src: Source) -> sympy.Expr:
        expr = parse_expression(src.text, src.location, self.scope)
        return expr.xreplace(self.system.model.explicit_inputs).xreplace(self.eqs.substitutions)

    def sample_values(self, traj: Trajectory) -> dict[sympy.Symbol, Any]:
        eqs = self.eqs
        values: dict[sympy.Symbol, Any] = {eqs.t: traj.t}
        values.update(zip(eqs.parameters, traj.parameters))
        values.update((s, traj.x[:, i]) for i, s in enumerate(eqs.states))
        values.update((s, traj.z[:, i]) for i, s in enumerate(eqs.unknowns))
        values.update((s, traj.u[:, i]) for i, s in enumerate(eqs.channels))
        values.update((self.output_symbols[n], traj.y[:, i]) for i, n in enumerate(eqs.outputs))
        return values

    def values(
        self, location: Any, exprs: list[sympy.Expr], arrays: dict[sympy.Symbol, Any], samples: int
    ) -> np.ndarray:
        try:
            return evaluate(exprs, arrays, samples)
        except KeyError as exc:
            raise SpecError(
                location,
                f"check uses {exc.args[0]}, which has no value in a run",
                "add an output for it (momenta p_q, for example, are not sampled)",
            ) from None

    # -- C against NumPy ---------------------------------------------------------------------

    def agreement(self, trajectories: list[Trajectory]) -> list[Result]:
        eqs, checks = self.eqs, self.system.spec.checks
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
            mass = np.asarray(self.module.mass_matrix(t, x, p, channels)).reshape(
                len(x), eqs.nz, -1
            )
            # rhs and outputs pass through the solve of M z = F: two backward-stable solvers may
            # differ by about cond(M) eps, so each state is allowed SOLVE_SLACK cond(M) eps too
            solved = np.maximum(solved, SOLVE_SLACK * np.linalg.cond(mass) * EPS)
        for function in functions:
            reference = np.asarray(getattr(self.module, function)(t, x, p, channels))
            reference = reference.reshape(len(x), -1)
            native, status = self.native(function, t, x, p, u)
            scale = np.maximum(np.max(np.abs(reference), axis=1), np.finfo(float).tiny)
            errors = np.max(np.abs(native - reference), axis=1) / scale
            allowed = (
                solved if function in ("rhs", "outputs") else np.full(len(x), checks.agreement_tol)
            )
            worst = int(np.argmax(errors / allowed))
            note = "" if status == 0 else f"C returned status {status}"
            if status == 0 and allowed[worst] > checks.agreement_tol:
                note = f"cond(M) = {allowed[worst] / (SOLVE_SLACK * EPS):.2g} at the worst state"
            results.append(
                Result(
                    self.name(),
                    f"C = NumPy: {function} at {len(x)} states (relative)",
                    float(errors[worst]) if status == 0 else np.inf,
                    float(allowed[worst]),
                    note,
                )
            )
        results += self.symbolic_agreement(t, x, p, u)
        return results

    def symbolic_agreement(
        self, t: np.ndarray, x: np.ndarray, p: np.ndarray, u: np.ndarray
    ) -> list[Result]:
        """The emitted NumPy code against the derived expressions, evaluated without printing."""
        eqs = self.eqs
        values: dict[sympy.Symbol, Any] = {eqs.t: t}
        values.update(zip(eqs.parameters, p))
        values.update((s, x[:, i]) for i, s in enumerate(eqs.states))
        values.update((s, u[:, i]) for i, s in enumerate(eqs.channels))
        inputs = u if eqs.channels else None
        unknowns = np.asarray(self.module.solve(t, x, p, inputs)[1])
        values.update((s, unknowns[:, i]) for i, s in enumerate(eqs.unknowns))
        cells = sorted(eqs.mass)
        pairs: dict[str, tuple[list[sympy.Expr], Any]] = {}
        if eqs.nz:
            pairs["mass_matrix"] = (
                [eqs.mass[c] for c in cells],
                self.module.mass_matrix(t, x, p, inputs)[
                    :, [c[0] for c in cells], [c[1] for c in cells]
                ],
            )
            pairs["forcing"] = (list(eqs.forcing), self.module.forcing(t, x, p, inputs))
        else:  # a first-order rhs is the kinematics themselves
            pairs["rhs"] = (list(eqs.kinematics), self.module.rhs(t, x, p, inputs))
        if eqs.outputs:
            pairs["outputs"] = (list(eqs.outputs.values()), self.module.outputs(t, x, p, inputs))
        results = []
        for function, (exprs, emitted) in pairs.items():
            reference = evaluate(exprs, values, len(x))
            scale = np.maximum(np.max(np.abs(reference), axis=1), np.finfo(float).tiny)
            error = float(np.max(np.max(np.abs(np.asarray(emitted) - reference), axis=1) / scale))
            results.append(
                Result(
                    self.name(), f"NumPy = derived expressions: {function} (relative)", error, 1e-12
                )
            )
        return results

    # -- symbolic and modal checks -----------------------------------------------------------

    def accelerations(self) -> list[Result]:
        expected = self.system.spec.checks.accelerations
        if not expected or self.eqs.rates:  # with rates (hamilton), z is q̇ and q̈ is not solved
            return []
        eqs, model = self.eqs, self.system.model
        solved = eqs.explicit_accelerations()
        results = []
        for key, src in expected.items():
            if key not in eqs.coordinate_names:
                raise SpecError(src.location, f"'{key}' in accelerations is not a coordinate")
            i = eqs.coordinate_names.index(key)
            want = parse_expression(src.text, src.location, model.output_scope())
            want = want.xreplace(model.explicit_inputs).xreplace(
                dict(zip(eqs.accelerations, solved))
            )
            difference = sympy.simplify(solved[i] - want)
            error = 0.0 if difference == 0 else _sampled_size(difference, eqs)
            note = "symbolically equal" if difference == 0 else f"differs by {difference}"
            results.append(Result(self.name(), f"{key}_ddot equals {src.text}", error, 0.0, note))
        return results

    def modes(self) -> list[Result]:
        modes = self.system.spec.checks.modes
        if modes is None:
            return []
        eqs = self.eqs
        p = np.asarray(eqs.parameter_defaults)
        h = 1e-5  # central differences: truncation ~h**2 relative, rounding ~1e-16/h
        x = np.vstack([np.eye(eqs.nx) * h, -np.eye(eqs.nx) * h])
        f = np.asarray(
            self.module.rhs(
                0.0, x, p, np.zeros((2 * eqs.nx, len(eqs.channels))) if eqs.channels else None
            )
        )
        jacobian = ((f[: eqs.nx] - f[eqs.nx :]) / (2 * h)).T
        eig = np.linalg.eigvals(jacobian)
        found = np.sort(np.abs(eig.imag[eig.imag > 0]))
        index = sympy.Symbol(modes.index)
        scope = Scope({**self.parameter_scope.names, modes.index: index})
        expr = parse_expression(modes.frequency.text, modes.frequency.location, scope)
        values: dict[sympy.Symbol, Any] = dict(zip(eqs.parameters, p))
        values[index] = np.arange(1, eqs.nq + 1, dtype=float)
        want = np.sort(evaluate([expr], values, eqs.nq)[:, 0])
        if len(found) != len(want):
            return [
                Result(
                    self.name(),
                    "modal frequencies",
                    np.inf,
                    modes.tol,
                    f"found {len(found)} oscillatory modes, expected {len(want)}",
                )
            ]
        error = float(np.max(np.abs(found - want) / want))
        return [
            Result(
                self.name(),
                f"{eqs.nq} modal frequencies = {_short(modes.frequency.text)} (relative)",
                error,
                modes.tol,
            )
        ]


def window_mask(exp: Expectation, traj: Trajectory) -> np.ndarray:
    """The samples an expectation is checked on: from ≤ t ≤ to, inclusive."""
    slack = 1e-9 * traj.run.t_end  # sample times are rounded: a window [a, a] still finds t = a
    mask = np.ones(len(traj.t), dtype=bool)
    if exp.start is not None:
        mask &= traj.t >= exp.start - slack
    if exp.stop is not None:
        mask &= traj.t <= exp.stop + slack
    return mask


def _window(start: float | None, stop: float | None) -> str:
    if start is None and stop is None:
        return ""
    if stop is None:
        return f" for t >= {start:g}"
    if start is None:
        return f" for t <= {stop:g}"
    return f" on [{start:g}, {stop:g}]"


def _short(text: str, width: int = 40) -> str:
    """An expression as one short line for the table."""
    flat = " ".join(text.split())
    return flat if len(flat) <= width else flat[: width - 3] + "..."


def _constant(expr: sympy.Expr, values: dict[sympy.Symbol, float], src: Any) -> float:
    location = src.location if hasattr(src, "location") else src
    if expr.free_symbols - set(values):
        raise SpecError(location, "this value may use only numbers and parameters")
    return constant(expr, values)


def _sampled_size(expr: sympy.Expr, eqs: Equations) -> float:
    rng = np.random.default_rng(1)
    symbols = sorted(expr.free_symbols, key=lambda s: s.name)
    values: dict[sympy.Symbol, Any] = {s: rng.uniform(0.2, 0.9, size=8) for s in symbols}
    values.update(zip(eqs.parameters, eqs.parameter_defaults))
    return float(np.max(np.abs(evaluate([expr], values, 8))))


def _import(path: Path, name: str) -> ModuleType:
    spec = importlib.util.spec_from_file_location(f"eomgen_generated_{name}", path)
    assert spec is not None and spec.loader is not None
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


def check_system(
    system: System, form: str | None = None, plot_dir: Path | None = None
) -> list[Result]:
    """Every check of one system, in scratch folders that are removed afterwards; with
    `plot_dir`, a picture of each run in plot_dir/<name>/ (eomgen.check.plot)."""
    eqs = system.derive(form)
    with tempfile.TemporaryDirectory(prefix="eomgen-check-") as folder:
        checker = Checker(system, eqs, Path(folder) / eqs.form)
        for run in system.spec.checks.runs:  # a bad `plot` entry fails with or without --plot
            for src in (s for pair in run.plot for s in pair):
                checker.parse(src)
        trajectories = [checker.integrate(run) for run in system.spec.checks.runs]
        if plot_dir is not None:
            from eomgen.check.plot import plot_run  # matplotlib loads only when asked for

            for traj in trajectories:
                plot_run(checker, traj, plot_dir)
        results = checker.agreement(trajectories)
        for traj in trajectories:
            results += checker.run_results(traj)
        results += checker.accelerations()
        results += checker.modes()
        results += _form_agreement(system, Path(folder))
    return results


def _form_agreement(system: System, folder: Path) -> list[Result]:
    """agree_forms: every listed formulation gives the same q(t) from the same initial motion."""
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
    checkers = [
        Checker(system, system.derive(f), folder / f"agree-{f}") for f in checks.agree_forms
    ]
    results = []
    for run in checks.runs:
        runs = [c.integrate(run) for c in checkers]
        reference = runs[0].x[:, : checkers[0].eqs.nq]
        for checker, traj in zip(checkers[1:], runs[1:]):
            error = float(np.max(np.abs(traj.x[:, : checker.eqs.nq] - reference)))
            results.append(
                Result(
                    system.name,
                    f"{run.name}: q(t) of {checker.eqs.form} = {checkers[0].eqs.form}",
                    error,
                    checks.agree_tol if run.agree_tol is None else run.agree_tol,
                )
            )
    return results
