"""`eomgen simulate`: one run of a system file integrated by the compiled C (the machinery of
eomgen.check.runs), and its trajectory as named columns — time, states, input channels,
outputs and multipliers — for a CSV or NPZ file or a short summary."""

from __future__ import annotations

import dataclasses
import io
import tempfile
import time
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from eomgen.archives import npz_bytes as archive_npz
from eomgen.check.context import Context
from eomgen.check.plot_units import Units
from eomgen.check.runs import DEFAULT_TOLERANCES, Tolerances, integrate
from eomgen.derive.lagrange import speed_name
from eomgen.emit.files import shown
from eomgen.errors import Location, SpecError
from eomgen.spec.limits import MAX_SAMPLES
from eomgen.spec.schema import Run, Source
from eomgen.system import System

DEFAULT_T_END = 10.0  # s, for a file without runs
DEFAULT_SAMPLES = 1001  # samples of a run that has no `samples` of its own
SUMMARY_COLUMNS = 16  # columns the summary shows before it says how many more there are
KINDS = ("time", "coordinate", "speed", "input", "output", "multiplier")


@dataclass(frozen=True)
class Simulation:
    """A sampled trajectory: data[:, k] is the column named columns[k], in units[k] ("" when
    the file does not say)."""

    system: str
    form: str
    run: str
    tolerances: Tolerances
    method: str
    columns: tuple[str, ...]
    units: tuple[str, ...]
    kinds: tuple[str, ...]  # of each column: one of KINDS
    data: np.ndarray
    seconds: float  # wall time of the integration and sampling

    def column(self, name: str) -> np.ndarray:
        return np.asarray(self.data[:, self.columns.index(name)])


def choose_run(system: System, name: str | None) -> Run:
    """The run called `name` in the file's checks, else its first run, else a run of
    DEFAULT_T_END seconds from rest at q = 0."""
    runs = system.spec.checks.runs
    if name is not None:
        for run in runs:
            if run.name == name:
                return run
        raise SpecError(
            None,
            f"--run: '{system.spec.path}' has no run named '{name}'",
            f"runs: {', '.join(repr(r.name) for r in runs)}" if runs else "the file has no runs",
        )
    if runs:
        return runs[0]
    return Run(
        name="from rest",
        t_end=DEFAULT_T_END,
        samples=DEFAULT_SAMPLES,
        parameters={},
        initial={},
        inputs={},
        expect=(),
        conserved=(),
        decreasing=(),
        location=system.spec.location,
    )


def adjusted_run(
    run: Run,
    initial: list[str],
    inputs: list[str],
    t_end: float | None,
    samples: int | None,
    system: System | None = None,
) -> Run:
    """`run` with --initial and --input NAME=EXPRESSION items put over its own values, and
    --t-end and --samples replacing its own. An item is located as <--initial>:k:col. With
    `system`, initial speeds q_dot given here replace the run's quasi-velocities, and the other
    way round: a run gives its initial motion one way (eomgen.check.runs.initial_state)."""
    t_end = run.t_end if t_end is None else t_end
    if not (np.isfinite(t_end) and t_end > 0.0):
        raise SpecError(None, f"--t-end must be a positive number, got {t_end:g}", "e.g. 10")
    samples = samples if samples is not None else max(run.samples, DEFAULT_SAMPLES)
    if not 2 <= samples <= MAX_SAMPLES:
        raise SpecError(
            None, f"--samples must be between 2 and {MAX_SAMPLES}, got {samples}", "e.g. 1001"
        )
    return dataclasses.replace(
        run,
        t_end=t_end,
        samples=samples,
        initial=with_initial(run, _items(initial, "--initial"), system),
        inputs={**run.inputs, **_items(inputs, "--input")},
    )


def with_initial(run: Run, given: dict[str, Source], system: System | None) -> dict[str, Source]:
    """The run's initial values with `given` put over them. With `system`, speeds q_dot in
    `given` replace the run's quasi-velocities and the other way round."""
    kept = dict(run.initial)
    if system is not None:
        speeds = {speed_name(c.name) for c in system.model.coordinates}
        quasi = {v.name for v in system.model.constraints.quasi}
        names = {key.replace(" ", "") for key in given}
        for mine, other in ((speeds, quasi), (quasi, speeds)):
            if names & mine:
                kept = {k: v for k, v in kept.items() if k.replace(" ", "") not in other}
    return {**kept, **given}


def _items(items: list[str], option: str) -> dict[str, Source]:
    """NAME=EXPRESSION pairs, each a Source located in its own command-line argument."""
    result: dict[str, Source] = {}
    for k, item in enumerate(items, 1):
        name, sep, text = item.partition("=")
        if not sep or not name.strip() or not text.strip():
            raise SpecError(
                None, f"{option} expects NAME=VALUE, got '{item}'", f"e.g. {option} theta=0.3"
            )
        if name.strip() in result:
            raise SpecError(None, f"{option} gives '{name.strip()}' twice", "give each once")
        result[name.strip()] = Source(text, Location(f"<{option}>", k, len(name) + 2))
    return result


def simulate(
    system: System,
    run: Run,
    form: str | None = None,
    tolerances: Tolerances = DEFAULT_TOLERANCES,
    progress: Callable[[float], None] | None = None,
) -> Simulation:
    """Derive `form`, compile its C and integrate `run` (eomgen.check.runs.integrate)."""
    return simulated(simulation_context(system, form), run, tolerances, progress)


def simulation_context(system: System, form: str | None = None) -> Context:
    """`form` derived, its C emitted into a temporary folder and compiled (the library stays
    in the build cache, so the folder is removed at once)."""
    eqs = system.derive(form)
    with tempfile.TemporaryDirectory(prefix="eomgen-simulate-") as folder:
        return Context(system, eqs, Path(folder), numpy=False)


def simulated(
    context: Context,
    run: Run,
    tolerances: Tolerances = DEFAULT_TOLERANCES,
    progress: Callable[[float], None] | None = None,
) -> Simulation:
    """`run` integrated with the compiled C of `context` and sampled into named columns."""
    eqs = context.eqs
    start = time.perf_counter()
    traj = integrate(context, run, tolerances, progress)
    seconds = time.perf_counter() - start
    multipliers = traj.z[
        :, eqs.nz - len(eqs.multipliers) :
    ]  # the last unknowns (hamilton: after q̇, q̈)
    names, units, kinds = layout(context)
    return Simulation(
        context.system.name,
        eqs.form,
        run.name,
        tolerances,
        tolerances.method or run.method,
        names,
        units,
        kinds,
        np.hstack([traj.t[:, None], traj.x, traj.u, traj.y, multipliers]),
        seconds,
    )


def layout(context: Context) -> tuple[tuple[str, ...], tuple[str, ...], tuple[str, ...]]:
    """The names, units and kinds of a simulation's columns: t, the states, input channels,
    outputs and multipliers."""
    eqs = context.eqs
    names = ["t", *eqs.state_names, *(c.name for c in eqs.channels), *eqs.outputs]
    for name in eqs.multiplier_names:  # the sleigh's output lambda_skate is also its multiplier
        names.append(f"multiplier:{name}" if name in names else name)
    known = Units(context.system)
    units = [known.of(name) for name in names]  # coordinates and their rates, t; "" otherwise
    counts = [1, eqs.nq, eqs.nx - eqs.nq, len(eqs.channels), len(eqs.outputs)]
    counts.append(len(names) - sum(counts))
    kinds = [kind for kind, count in zip(KINDS, counts) for _ in range(count)]
    return tuple(names), tuple(units), tuple(kinds)


def _title(sim: Simulation) -> str:
    """One line: a control character in a run's name (a newline) is escaped."""
    return shown(
        f"eomgen simulate: system {sim.system}, {sim.form} form, run '{sim.run}', "
        f"{sim.method} at rtol {sim.tolerances.rtol:g}, atol {sim.tolerances.atol:g}"
    )


def csv_text(sim: Simulation) -> str:
    """Two comment lines (what was run; the units), a header of column names, then one row
    per sample with every number at full double precision."""
    out = io.StringIO()
    out.write(f"# {_title(sim)}\n# units: {','.join(sim.units)}\n{','.join(sim.columns)}\n")
    np.savetxt(out, sim.data, fmt="%.17g", delimiter=",")
    return out.getvalue()


def npz_bytes(sim: Simulation) -> bytes:
    """A NumPy .npz archive: `data` (samples × columns), `columns`, `units`, `kinds` (time,
    coordinate, speed, input, output or multiplier) and `title`; the same run gives the same
    bytes."""
    return archive_npz(
        {
            "data": sim.data,
            "columns": np.array(sim.columns),
            "units": np.array(sim.units),
            "kinds": np.array(sim.kinds),
            "title": np.array(_title(sim)),
        }
    )


def summary(sim: Simulation) -> str:
    """A short table: each column's first, last, least and greatest value."""
    t = sim.column("t")
    lines = [
        _title(sim),
        f"{len(t)} samples on [0, {t[-1]:g}] s, integrated in {sim.seconds:.3g} s",
        "",
        f"| {'quantity':<20} | {'t = 0':>13} | {'t = end':>13} | {'min':>13} | {'max':>13} |",
        f"|{'-' * 22}|{'-' * 15}|{'-' * 15}|{'-' * 15}|{'-' * 15}|",
    ]
    shown = range(1, min(len(sim.columns), SUMMARY_COLUMNS + 1))
    for k in shown:
        values = sim.data[:, k]
        unit = f" [{sim.units[k]}]" if sim.units[k] else ""
        label = f"{sim.columns[k]}{unit}"
        numbers = (values[0], values[-1], np.min(values), np.max(values))
        lines.append(f"| {label:<20} | " + " | ".join(f"{v:>13.6g}" for v in numbers) + " |")
    more = len(sim.columns) - 1 - len(shown)
    if more > 0:
        lines.append(f"... and {more} more columns: write them all with -o FILE.csv")
    return "\n".join(lines) + "\n"
