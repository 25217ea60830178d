"""Many states through the batched entry: one function of the emitted code (dx/dt, outputs,
...) at every row of a state array, in chunks of rows here or on the workers of a Dask cluster,
the results stacked back in the rows' order. The compiled library is sent as its header, which
each worker builds into its own cache; the NumPy module is sent as its source."""

from __future__ import annotations

import hashlib
import tempfile
from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path
from types import ModuleType
from typing import Any

import numpy as np

from eomgen.check.modules import load_module
from eomgen.compiled import FUNCTIONS, CompiledModel, Shape, cached_header
from eomgen.ensemble.cluster import ChunkFailure, WorkerCache, chunked, run_chunks

NUMPY_FUNCTIONS = ("rhs", "outputs", "mass_matrix", "forcing", "solve")


@dataclass(frozen=True)
class _Entry:
    """The code a worker evaluates: a C header and its shape, or a NumPy module's source."""

    key: str
    function: str
    source: str
    shape: Shape | None  # None: `source` is a NumPy module


@dataclass(frozen=True)
class _Rows:
    """One chunk: its first row and its states, times, parameters and inputs (one row each)."""

    start: int
    t: np.ndarray
    x: np.ndarray
    p: np.ndarray
    u: np.ndarray


_entries: WorkerCache[CompiledModel | ModuleType] = WorkerCache()


def _loaded(entry: _Entry) -> CompiledModel | ModuleType:
    """The library or module of `entry`, built or loaded once per worker process."""
    return _entries.get(entry.key, lambda: _load(entry))


def _load(entry: _Entry) -> CompiledModel | ModuleType:
    """Compile the header of `entry` into this worker's cache, or import its NumPy module."""
    if entry.shape is not None:
        return CompiledModel(cached_header(entry.shape.name, entry.source), entry.shape)
    with tempfile.TemporaryDirectory(prefix="eomgen-ensemble-") as folder:
        path = Path(folder) / "module.py"
        path.write_text(entry.source, encoding="utf-8")
        return load_module(path)


def _evaluate_chunk(rows: _Rows, entry: _Entry) -> tuple[np.ndarray, int, int]:
    """The function at each row of one chunk, how many rows failed (M singular) and the first
    of them (-1: none), as CompiledModel.evaluate counts them."""
    code = _loaded(entry)
    if isinstance(code, CompiledModel):
        return code.evaluate(entry.function, rows.t, rows.x, rows.p, rows.u)
    p = rows.p if rows.p.shape[1] else None
    u = rows.u if rows.u.shape[1] else None
    try:
        values = getattr(code, entry.function)(rows.t, rows.x, p, u)
    except np.linalg.LinAlgError:  # the module names no row: count the chunk as failed
        return np.full((len(rows.x), 0), np.nan), len(rows.x), 0
    return np.asarray(values).reshape(len(rows.x), -1), 0, -1


def evaluate_states(
    code: CompiledModel | ModuleType,
    function: str,
    t: Any,
    x: Any,
    p: Any = None,
    u: Any = None,
    client: Any = None,
    chunk: int | None = None,
) -> np.ndarray:
    """`function` ("rhs", "outputs", "solve", ...) of a CompiledModel or an emitted NumPy
    module at each row of x (shape (k, NX)); t a number or k times, p of shape (NP,) or (k, NP),
    u of shape (NU,) or (k, NU). Chunks of `chunk` rows run here, or with a dask.distributed
    `client` on its workers; the result, shape (k, width), is the same either way. Raises
    numpy.linalg.LinAlgError where M is singular, naming the first such row."""
    entry, shape = _entry(code, function)
    states = np.atleast_2d(np.asarray(x, dtype=float))
    count = len(states)
    if states.ndim != 2 or states.shape[1] != shape.nx:
        raise ValueError(f"x must have shape (k, {shape.nx}), got {np.shape(x)}")
    times = np.broadcast_to(np.asarray(t, dtype=float), (count,))
    params = np.broadcast_to(
        np.asarray(shape.defaults if p is None else p, dtype=float).reshape(-1, shape.np)
        if shape.np
        else np.zeros((1, 0)),
        (count, shape.np),
    )
    inputs = np.broadcast_to(
        np.asarray(np.zeros(shape.nu) if u is None else u, dtype=float).reshape(-1, shape.nu)
        if shape.nu
        else np.zeros((1, 0)),
        (count, shape.nu),
    )
    ranges = chunked(count, chunk, client)
    chunks = [
        _Rows(
            r.start,
            times[r.start : r.stop].copy(),
            states[r.start : r.stop],
            params[r.start : r.stop].copy(),
            inputs[r.start : r.stop].copy(),
        )
        for r in ranges
    ]
    results = run_chunks(_evaluate_chunk, entry, chunks, client)
    return _stacked(results, chunks, count)


def _stacked(
    results: Sequence[tuple[np.ndarray, int, int] | ChunkFailure],
    chunks: Sequence[_Rows],
    count: int,
) -> np.ndarray:
    """The chunks' values in one array, or the error of the first chunk that failed."""
    failed, first = 0, -1
    for rows, result in zip(chunks, results):
        if isinstance(result, ChunkFailure):
            raise RuntimeError(
                f"rows {rows.start}-{rows.start + len(rows.x) - 1} failed on every try: "
                f"{result.message}"
            )
        if result[1] and first < 0:
            first = rows.start + result[2]
        failed += result[1]
    if failed:
        raise np.linalg.LinAlgError(
            f"singular mass matrix at {failed} of {count} states, the first at row {first}"
        )
    values = [result[0] for result in results if not isinstance(result, ChunkFailure)]
    return np.vstack(values) if values else np.zeros((0, 0))


def _entry(code: CompiledModel | ModuleType, function: str) -> tuple[_Entry, Shape]:
    """What the workers need to evaluate `function` of `code`, and the shape of its arguments."""
    if isinstance(code, CompiledModel):
        if function not in FUNCTIONS:
            raise ValueError(f"function must be one of {', '.join(FUNCTIONS)}, got {function!r}")
        source, shape, given = code.header.read_text(encoding="utf-8"), code.shape, code.shape
    else:
        if function not in NUMPY_FUNCTIONS:
            raise ValueError(
                f"function must be one of {', '.join(NUMPY_FUNCTIONS)}, got {function!r}"
            )
        source = Path(code.__file__ or "").read_text(encoding="utf-8")
        shape, given = Shape.of_module(code), None
    key = hashlib.sha256(f"{given}\0{source}".encode()).hexdigest()
    return _Entry(key, function, source, given), shape
