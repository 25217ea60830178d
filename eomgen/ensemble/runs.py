"""Ensembles of runs: one integration per member of an ensemble table, each member a run with
the table's parameter values and initial values put over the chosen run's, integrated by the
compiled C as `eomgen simulate` does (eomgen.simulation.simulated). Chunks of members run here
or on a Dask cluster; the results come back in the table's order, and a member that fails is
reported by its line of the table instead of stopping the others."""

from __future__ import annotations

import dataclasses
import hashlib
import io
import pickle
import time
from collections.abc import Sequence
from dataclasses import dataclass
from typing import Any, Protocol, TypeVar

import numpy as np

from eomgen.archives import npz_bytes
from eomgen.check.context import Context
from eomgen.check.runs import DEFAULT_TOLERANCES, Tolerances
from eomgen.derive.lagrange import speed_name
from eomgen.emit.files import shown
from eomgen.ensemble.cluster import ChunkFailure, WorkerCache, chunked, run_chunks
from eomgen.ensemble.table import Table, TableLike, as_table, parquet_bytes
from eomgen.errors import Location, SpecError
from eomgen.simulation import Simulation, layout, simulated, simulation_context, with_initial
from eomgen.spec.schema import Run, Source
from eomgen.system import System

STRUCTURAL = "structural parameter"  # the N of the n-link pendulum: one per ensemble
COLUMNS_HINT = "columns are parameters, coordinates, speeds q_dot or quasi-velocities"


@dataclass(frozen=True)
class Failure:
    """A member that could not be integrated: where (its line of the table, or the cell at
    fault) and why."""

    member: int
    location: Location
    message: str
    hint: str = ""

    def __str__(self) -> str:
        return f"{self.location}: error: member {self.member}: {self.message}"


class Numbered(Protocol):
    """A member of an ensemble: its number (1-based, in the table's order) and table line."""

    @property
    def number(self) -> int: ...

    @property
    def line(self) -> int: ...


M = TypeVar("M", bound=Numbered)
O = TypeVar("O")


def outcomes(
    path: str,
    members: Sequence[M],
    ranges: Sequence[Sequence[int]],
    results: Sequence[ChunkFailure | Sequence[O | Failure]],
) -> tuple[list[tuple[M, O]], list[Failure]]:
    """The members that ran, with their outcome, and the failures: a member's own, or one per
    member of a chunk that failed on every try (reported at each member's line of `path`)."""
    done: list[tuple[M, O]] = []
    failures: list[Failure] = []
    for part, result in zip(ranges, results):
        if isinstance(result, ChunkFailure):
            first, last = members[part[0]], members[part[-1]]
            failures.extend(
                Failure(
                    members[i].number,
                    Location(path, members[i].line, 1),
                    f"its chunk (members {first.number}-{last.number}) failed on every try: "
                    f"{result.message}",
                    "see the workers' logs",
                )
                for i in part
            )
            continue
        for i, outcome in zip(part, result):
            if isinstance(outcome, Failure):
                failures.append(outcome)
            else:
                done.append((members[i], outcome))
    return done, failures


@dataclass(frozen=True)
class Member:
    """One line of the table as the run it stands for."""

    number: int  # 1-based, in the table's order
    line: int
    run: Run


@dataclass(frozen=True)
class _Job:
    """What every chunk needs: the system, sent to each worker once and compiled there once."""

    key: str
    table: str
    system: System
    form: str | None
    tolerances: Tolerances


@dataclass(frozen=True)
class EnsembleSimulation:
    """The members' trajectories, in the table's order: simulations[k] is that of member
    members[k]; the members that failed are in failures."""

    table: str
    system: str
    form: str
    run: str
    tolerances: Tolerances
    method: str
    count: int  # members in the table
    columns: tuple[str, ...]  # of one trajectory (without `member`)
    units: tuple[str, ...]
    kinds: tuple[str, ...]
    members: tuple[int, ...]
    simulations: tuple[Simulation, ...]
    failures: tuple[Failure, ...]
    seconds: float  # wall time of all the integrations

    def data(self) -> np.ndarray:
        """One row per member and sample: the member's number, then the trajectory's columns."""
        blocks = [
            np.hstack([np.full((len(sim.data), 1), float(number)), sim.data])
            for number, sim in zip(self.members, self.simulations)
        ]
        return np.vstack(blocks) if blocks else np.zeros((0, 1 + len(self.columns)))


def column_kinds(context: Context) -> dict[str, str]:
    """The names an ensemble table's columns may have, each with what it is."""
    model = context.system.model
    known = {p.name: "parameter" for p in context.eqs.parameters}
    for c in model.coordinates:
        known.setdefault(c.name, "coordinate")
        if not model.first_order:
            known.setdefault(speed_name(c.name), "speed")
    for v in model.constraints.quasi:
        known.setdefault(v.name, "quasi-velocity")
    for name in model.sizes:
        known.setdefault(name, STRUCTURAL)
    return known


def member_runs(table: Table, run: Run, context: Context) -> list[Member]:
    """Each line of the table as `run` with that line's parameters and initial values."""
    kinds = column_kinds(context)
    motion = ""  # speeds or quasi-velocities: a run gives its initial motion one way
    for name in table.names:
        if kinds[name] == STRUCTURAL:
            raise SpecError(
                table.header(name),
                f"'{name}' is a structural parameter: it changes the equations themselves",
                f"set it for the whole ensemble with --set {name}=VALUE",
            )
        if kinds[name] in ("speed", "quasi-velocity"):
            if motion and kinds[name] != motion:
                raise SpecError(
                    table.header(name),
                    "the table gives both speeds and quasi-velocities",
                    "give the initial motion one way: q_dot columns or quasi-velocity columns",
                )
            motion = kinds[name]
    members = []
    for k, line in enumerate(table.lines):
        values = {
            name: Source(repr(float(table.values[k, j])), table.cell(k + 1, name))
            for j, name in enumerate(table.names)
        }
        parameters = {n: s for n, s in values.items() if kinds[n] == "parameter"}
        initial = {n: s for n, s in values.items() if kinds[n] != "parameter"}
        member_run = dataclasses.replace(
            run,
            parameters={**run.parameters, **parameters},
            initial=with_initial(run, initial, context.system),
        )
        members.append(Member(k + 1, line, member_run))
    return members


_contexts: WorkerCache[Context] = WorkerCache()


def _context(job: _Job) -> Context:
    """The compiled system of `job`, built once per worker process (threads share it)."""
    return _contexts.get(job.key, lambda: simulation_context(job.system, job.form))


def _simulate_chunk(members: Sequence[Member], job: _Job) -> list[Simulation | Failure]:
    """Integrate each member of one chunk (on a worker); a member's failure is returned."""
    context = _context(job)
    results: list[Simulation | Failure] = []
    for member in members:
        try:
            results.append(simulated(context, member.run, job.tolerances))
        except SpecError as exc:
            at = exc.location
            if at is None or at.path != job.table:  # the system file's run: name the line
                at = Location(job.table, member.line, 1)
            results.append(Failure(member.number, at, exc.message, exc.hint))
    return results


@dataclass(frozen=True)
class Ensemble:
    """An ensemble read and checked, ready to run: the compiled system, the table and each of
    its members as a run."""

    system: System
    form: str | None
    run: Run
    context: Context
    table: Table
    members: tuple[Member, ...]


def ensemble(system: System, run: Run, table: TableLike, form: str | None = None) -> Ensemble:
    """`run` of `system` once per member of the ensemble table (a CSV path, a mapping of
    columns such as {"u0": [1.0, 1.5]}, or a Table), checked before anything runs."""
    context = simulation_context(system, form)
    kinds = column_kinds(context)
    table = as_table(table, kinds)
    for name in table.names:
        if name not in kinds:
            raise SpecError(table.header(name), f"unknown column '{name}'", COLUMNS_HINT)
    return Ensemble(system, form, run, context, table, tuple(member_runs(table, run, context)))


def simulate_ensemble(
    system: System,
    run: Run,
    table: TableLike,
    form: str | None = None,
    tolerances: Tolerances = DEFAULT_TOLERANCES,
    client: Any = None,
    chunk: int | None = None,
) -> EnsembleSimulation:
    """Integrate `run` once per member of the ensemble table, here one member after the other,
    or with a dask.distributed `client` in chunks of `chunk` members on its workers. Both give
    the same numbers, bit for bit."""
    return run_ensemble(ensemble(system, run, table, form), tolerances, client, chunk)


def run_ensemble(
    prepared: Ensemble,
    tolerances: Tolerances = DEFAULT_TOLERANCES,
    client: Any = None,
    chunk: int | None = None,
) -> EnsembleSimulation:
    """Integrate every member of `prepared`, as simulate_ensemble does."""
    system, form, table, members = prepared.system, prepared.form, prepared.table, prepared.members
    key = hashlib.sha256(pickle.dumps((system, form))).hexdigest()
    _contexts.put(
        key, prepared.context
    )  # this process (and in-process workers) need not compile it again
    job = _Job(key, table.path, system, form, tolerances)
    ranges = chunked(len(members), chunk, client)
    start = time.perf_counter()
    results = run_chunks(_simulate_chunk, job, [[members[i] for i in r] for r in ranges], client)
    seconds = time.perf_counter() - start
    ran, failures = outcomes(table.path, members, ranges, results)
    done = [(member.number, sim) for member, sim in ran]
    columns, units, kinds = layout(prepared.context)
    run = prepared.run
    return EnsembleSimulation(
        table.path,
        system.name,
        prepared.context.eqs.form,
        run.name,
        tolerances,
        tolerances.method or run.method,
        len(members),
        columns,
        units,
        kinds,
        tuple(number for number, _ in done),
        tuple(sim for _, sim in done),
        tuple(failures),
        seconds,
    )


def _title(result: EnsembleSimulation) -> str:
    return shown(
        f"eomgen simulate --ensemble {result.table}: system {result.system}, {result.form} "
        f"form, run '{result.run}', {result.method} at rtol {result.tolerances.rtol:g}, "
        f"atol {result.tolerances.atol:g}, {result.count} members, {len(result.failures)} failed"
    )


def csv_text(result: EnsembleSimulation) -> str:
    """Comment lines (what was run, the units, one per failed member), a header `member, t,
    ...` and one row per member and sample, the members in the table's order."""
    out = io.StringIO()
    out.write(f"# {_title(result)}\n# units: ,{','.join(result.units)}\n")
    for failure in result.failures:
        out.write(f"# failed: {shown(str(failure))}\n")
    out.write(f"member,{','.join(result.columns)}\n")
    np.savetxt(out, result.data(), fmt="%.17g", delimiter=",")
    return out.getvalue()


def ensemble_npz_bytes(result: EnsembleSimulation) -> bytes:
    """A NumPy .npz archive: `data` (one row per member and sample, `member` first), `columns`,
    `units`, `kinds`, `title`, `failed` (the failed members' numbers) and `failures` (why)."""
    return npz_bytes(
        {
            "data": result.data(),
            "columns": np.array(["member", *result.columns]),
            "units": np.array(["", *result.units]),
            "kinds": np.array(["member", *result.kinds]),
            "title": np.array(_title(result)),
            "failed": np.array([f.member for f in result.failures], dtype=np.int64),
            "failures": np.array([str(f) for f in result.failures], dtype=str),
        }
    )


def ensemble_parquet_bytes(result: EnsembleSimulation) -> bytes:
    """A Parquet table of the CSV's rows and columns (`member` an int64, the others float64);
    the title, the units (comma-separated, `member` first) and the failures (one a line) in
    its metadata."""
    data = result.data()
    names = ["member", *result.columns]
    return parquet_bytes(
        {
            name: data[:, k].astype(np.int64) if k == 0 else data[:, k]
            for k, name in enumerate(names)
        },
        {
            "title": _title(result),
            "units": ",".join(["", *result.units]),
            "failures": "\n".join(str(f) for f in result.failures),
        },
    )


def summary(result: EnsembleSimulation) -> str:
    """Each member's state at the end of its run (the first columns), and the failures."""
    shown_columns = [k for k, kind in enumerate(result.kinds) if kind != "time"][:6]
    head = " | ".join(f"{result.columns[k]:>13}" for k in shown_columns)
    lines = [
        _title(result),
        f"integrated in {result.seconds:.3g} s; each member's state at t = end:",
        "",
        f"| {'member':>6} | {head} |",
        f"|{'-' * 8}|" + "|".join("-" * 15 for _ in shown_columns) + "|",
    ]
    for number, sim in zip(result.members, result.simulations):
        end = " | ".join(f"{sim.data[-1, k]:>13.6g}" for k in shown_columns)
        lines.append(f"| {number:>6} | {end} |")
    lines.extend(f"failed: {shown(str(f))}" for f in result.failures)
    return "\n".join(lines) + "\n"
