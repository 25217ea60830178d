"""Ensembles of linearisations (`eomgen sweep --ensemble`): one operating point per member of
an ensemble table, each member a set of parameter values (and of at most one symbol used in the
--at expressions), linearised as `eomgen sweep` does each of its steps (eomgen.linear.sweep);
per member its eigenvalues and Lyapunov verdict, in the table's order, here or on Dask."""

from __future__ import annotations

import hashlib
import io
import pickle
import re
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np

from eomgen.archives import npz_bytes
from eomgen.emit.files import shown
from eomgen.ensemble.cluster import WorkerCache, chunked, run_chunks
from eomgen.ensemble.runs import Failure, outcomes
from eomgen.ensemble.table import Table, TableLike, as_table, parquet_bytes
from eomgen.equations import Equations
from eomgen.errors import Location, SpecError
from eomgen.linear.point import base_form
from eomgen.linear.spectrum import stability, tolerance
from eomgen.linear.sweep import Sweeper
from eomgen.system import System

NAME = re.compile(r"[A-Za-z_][A-Za-z_0-9]*")


@dataclass(frozen=True)
class MemberEigenvalues:
    """One member's eigenvalues (sorted as eomgen.linear.linearize.eigenvalues sorts them),
    the tolerance below which a real part counts as zero, and the verdict (STABILITY)."""

    eigenvalues: np.ndarray
    tolerance: float
    stability: str


@dataclass(frozen=True)
class _SweepJob:
    key: str
    table: str
    system: System
    at: Mapping[str, str]
    names: tuple[str, ...]


@dataclass(frozen=True)
class _SweepMember:
    number: int
    line: int
    values: tuple[float, ...]  # in the order of the table's names


@dataclass(frozen=True)
class EnsembleSweep:
    """The members' eigenvalues in the table's order: results[k] is that of members[k]."""

    table: str
    system: str
    form: str
    names: tuple[str, ...]
    count: int
    members: tuple[int, ...]
    values: tuple[tuple[float, ...], ...]  # each member's row of the table
    results: tuple[MemberEigenvalues, ...]
    failures: tuple[Failure, ...]

    def columns(self) -> list[str]:
        """member, the table's names, unstable (1 or 0), max_re, tolerance, re_k and im_k."""
        n = len(self.results[0].eigenvalues) if self.results else 0
        pairs = [f"{part}_{k}" for k in range(1, n + 1) for part in ("re", "im")]
        return ["member", *self.names, "unstable", "max_re", "tolerance", *pairs]

    def data(self) -> np.ndarray:
        rows = []
        for number, values, result in zip(self.members, self.values, self.results):
            lam = result.eigenvalues
            pairs = np.column_stack([lam.real, lam.imag]).ravel()
            head = [float(number), *values, float(result.stability == "unstable")]
            max_re = float(np.max(lam.real)) if lam.size else -np.inf
            rows.append(np.concatenate([head, [max_re, result.tolerance], pairs]))
        return np.array(rows) if rows else np.zeros((0, len(self.columns())))


def sweep_column_kinds(system: System, at: Mapping[str, str]) -> dict[str, str]:
    """The names an ensemble table of a sweep may have: the parameters, and the other names
    that the --at expressions use (the symbol of a steady motion, e.g. theta0_dot)."""
    known = {p.name: "parameter" for p in system.model.parameters}
    for text in at.values():
        for name in NAME.findall(text):
            known.setdefault(name, "--at symbol")
    return known


def sweep_members(table: Table, system: System, at: Mapping[str, str]) -> list[_SweepMember]:
    """The table's lines, checked: known names, at most one of them not a parameter."""
    kinds = sweep_column_kinds(system, at)
    free = [name for name in table.names if kinds.get(name) != "parameter"]
    for name in table.names:
        if name not in kinds:
            raise SpecError(table.header(name), f"unknown column '{name}'", "give parameters")
    if len(free) > 1:
        raise SpecError(
            table.header(free[1]),
            f"columns {', '.join(free)} are not parameters: a sweep varies at most one symbol "
            "of the --at expressions",
            "make the others parameters of the file, or fix them in --at",
        )
    return [
        _SweepMember(k + 1, line, tuple(float(v) for v in table.values[k]))
        for k, line in enumerate(table.lines)
    ]


_derived: WorkerCache[Equations] = WorkerCache()


def _equations(job: _SweepJob) -> Equations:
    """The equations of `job`, derived once per worker process."""
    return _derived.get(job.key, lambda: job.system.derive(base_form(job.system)))


def _linearize(job: _SweepJob, eqs: Equations, values: Sequence[float]) -> MemberEigenvalues:
    """One member's point (the swept name: the --at symbol, else the first column)."""
    named = dict(zip(job.names, values))
    name = _swept(job.system, job.names)
    others = {n: v for n, v in named.items() if n != name}
    _, lin = Sweeper(job.system, eqs, name, job.at, others).linearization(named[name])
    tol = tolerance(lin.a)
    return MemberEigenvalues(lin.eigenvalues, tol, stability(lin.eigenvalues, tol))


def _swept(system: System, names: Sequence[str]) -> str:
    """The name a member's Sweeper varies: the --at symbol, else the first column."""
    parameters = {p.name for p in system.model.parameters}
    return next((n for n in names if n not in parameters), names[0])


def _sweep_chunk(
    members: Sequence[_SweepMember], job: _SweepJob
) -> list[MemberEigenvalues | Failure]:
    eqs = _equations(job)
    results: list[MemberEigenvalues | Failure] = []
    for member in members:
        try:
            results.append(_linearize(job, eqs, member.values))
        except SpecError as exc:
            at = Location(job.table, member.line, 1)
            results.append(Failure(member.number, at, exc.message, exc.hint))
    return results


def sweep_ensemble(
    system: System,
    table: TableLike,
    at: Mapping[str, str] | None = None,
    client: Any = None,
    chunk: int | None = None,
) -> EnsembleSweep:
    """The eigenvalues at the operating point `at` (as for `eomgen sweep --at`; none: the
    default point) for each member of the ensemble table, here or with a dask.distributed
    `client` on its workers, the same numbers either way."""
    at = dict(at or {})
    table = as_table(table, sweep_column_kinds(system, at))
    members = sweep_members(table, system, at)
    key = hashlib.sha256(pickle.dumps(system)).hexdigest()
    job = _SweepJob(key, table.path, system, at, table.names)
    eqs = _equations(job)
    Sweeper(system, eqs, _swept(system, table.names), at, {})  # a name it forbids: refused now
    ranges = chunked(len(members), chunk, client)
    results = run_chunks(_sweep_chunk, job, [[members[i] for i in r] for r in ranges], client)
    done, failures = outcomes(table.path, members, ranges, results)
    return EnsembleSweep(
        table.path,
        system.name,
        eqs.form,
        table.names,
        len(members),
        tuple(m.number for m, _ in done),
        tuple(m.values for m, _ in done),
        tuple(r for _, r in done),
        tuple(failures),
    )


def _title(result: EnsembleSweep) -> str:
    return shown(
        f"eomgen sweep --ensemble {result.table}: system {result.system}, {result.form} form, "
        f"{result.count} members, {len(result.failures)} failed"
    )


def sweep_csv_text(result: EnsembleSweep) -> str:
    """Comment lines (what was run, one per failed member), a header and one row per member:
    its number, its values, unstable (1/0), max Re λ, the tolerance and each λ's parts."""
    out = io.StringIO()
    out.write(f"# {_title(result)}\n")
    for failure in result.failures:
        out.write(f"# failed: {shown(str(failure))}\n")
    out.write(",".join(result.columns()) + "\n")
    np.savetxt(out, result.data(), fmt="%.17g", delimiter=",")
    return out.getvalue()


def sweep_npz_bytes(result: EnsembleSweep) -> bytes:
    """`data` and `columns` as in the CSV, `stability` per member, `title`, `failed` and
    `failures`."""
    return npz_bytes(
        {
            "data": result.data(),
            "columns": np.array(result.columns()),
            "stability": np.array([r.stability for r in result.results], dtype=str),
            "title": np.array(_title(result)),
            "failed": np.array([f.member for f in result.failures], dtype=np.int64),
            "failures": np.array([str(f) for f in result.failures], dtype=str),
        }
    )


def sweep_parquet_bytes(result: EnsembleSweep) -> bytes:
    """A Parquet table of the CSV's columns and a `stability` column of words; the title and
    the failures (one a line) in its metadata."""
    data = result.data()
    columns = {name: data[:, k] for k, name in enumerate(result.columns())}
    columns["member"] = columns["member"].astype(np.int64)
    columns["stability"] = np.array([r.stability for r in result.results], dtype=object)
    return parquet_bytes(
        columns,
        {"title": _title(result), "failures": "\n".join(str(f) for f in result.failures)},
    )


def sweep_summary(result: EnsembleSweep) -> str:
    """A Markdown table: each member's values, largest real part and verdict."""
    head = " | ".join(f"{name:>12}" for name in result.names)
    lines = [
        _title(result),
        "",
        f"| {'member':>6} | {head} | {'max Re λ':>12} | verdict |",
        f"|{'-' * 8}|" + "|".join("-" * 14 for _ in result.names) + f"|{'-' * 14}|---------|",
    ]
    for number, values, r in zip(result.members, result.values, result.results):
        cells = " | ".join(f"{v:>12.6g}" for v in values)
        top = float(np.max(r.eigenvalues.real)) if r.eigenvalues.size else float("-inf")
        lines.append(f"| {number:>6} | {cells} | {top:>12.6g} | {r.stability} |")
    lines.extend(f"failed: {shown(str(f))}" for f in result.failures)
    return "\n".join(lines) + "\n"
