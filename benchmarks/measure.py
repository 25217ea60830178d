"""How the benchmarks time Python code and record what they measured.

Wall-time helpers (:func:`timed`, :func:`repeated`, :func:`median_time`), the per-call
timing of a Python function exactly as PyDy's per-call numbers are taken
(:func:`time_python_calls`), the single-state and batched timing of an emitted NumPy
module (:func:`numpy_timings`), the best of several C passes (:func:`combine_passes`),
and the records of a failed or skipped measurement. The C side is ``ctiming.py``.
"""

from __future__ import annotations

import importlib.util
import math
import statistics
import time
import traceback
from collections.abc import Callable, Sequence
from pathlib import Path
from types import ModuleType
from typing import Any

import numpy as np

from benchmarks.config import BATCH_BUDGET_S, Json

PYDY_CALLS = 2000
PYDY_CALL_BUDGET_S = 1.0  # stop the per-call loop early past this much time


# --------------------------------------------------------------------------- wall time


def timed(fn: Callable[[], Any]) -> tuple[Any, float]:
    t0 = time.perf_counter()
    value = fn()
    return value, time.perf_counter() - t0


def repeated(fn: Callable[[], Any], repeats: int) -> tuple[Any, float, list[float], list[float]]:
    """Run ``fn`` ``repeats`` times, nothing cleared in between.

    Returns the last value, the median wall time and the wall and process-CPU
    samples (CPU well below wall means other processes took the cores).
    """
    samples: list[float] = []
    cpu: list[float] = []
    value = None
    for _ in range(max(1, repeats)):
        c0 = time.process_time()
        value, dt = timed(fn)
        cpu.append(time.process_time() - c0)
        samples.append(dt)
    return value, statistics.median(samples), samples, cpu


def median_time(fn: Callable[[], Any], repeats: int, budget_s: float) -> tuple[float, list[float]]:
    """Run ``fn`` up to ``repeats`` times (fewer once ``budget_s`` is spent), median wall time."""
    times: list[float] = []
    spent = 0.0
    for _ in range(max(1, repeats)):
        t0 = time.perf_counter()
        fn()
        dt = time.perf_counter() - t0
        times.append(dt)
        spent += dt
        if spent >= budget_s:
            break
    return statistics.median(times), times


def clear_sympy_cache() -> None:
    from sympy.core.cache import clear_cache

    clear_cache()


def count_ops(expr: Any) -> int:
    """Operations of one expression by eomgen's own measure (SymEngine's count_ops, as
    eomgen.derive.cost counts the emitted code), so that the peers' counts compare."""
    import symengine

    return int(symengine.count_ops(symengine.sympify(expr)))


# --------------------------------------------------------------------------- calls from Python


def time_python_calls(
    fn: Callable[[], Any], ncalls: int, budget_s: float, rounds: int = 3
) -> tuple[float, int, list[float]]:
    """µs per call of ``fn``: ``rounds`` rounds of up to ``ncalls`` individually timed calls.

    Each round stops early after ``budget_s``. Returns (min over rounds of the
    round median, calls timed in total, the round medians).
    """
    for _ in range(min(20, ncalls)):
        fn()
    clock = time.perf_counter
    medians: list[float] = []
    total = 0
    for _ in range(max(1, rounds)):
        samples: list[float] = []
        start = clock()
        for _ in range(ncalls):
            t0 = clock()
            fn()
            samples.append(clock() - t0)
            if t0 - start > budget_s:
                break
        medians.append(1e6 * statistics.median(samples))
        total += len(samples)
    return min(medians), total, medians


def import_module(path: Path, name: str) -> ModuleType:
    spec = importlib.util.spec_from_file_location(name, path)
    if spec is None or spec.loader is None:
        raise ImportError(f"cannot import {path}")
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


def numpy_timings(
    module: ModuleType, x: np.ndarray, batch: np.ndarray, ncalls: int
) -> tuple[Json, np.ndarray, np.ndarray]:
    """Single-state µs/call (as PyDy's per-call timing) and batched ns/state of ``module.rhs``."""
    single = np.asarray(module.rhs(0.0, x), dtype=float)
    call_us, ncalled, rounds = time_python_calls(
        lambda: module.rhs(0.0, x), ncalls, PYDY_CALL_BUDGET_S
    )
    out = np.asarray(module.rhs(0.0, batch), dtype=float)  # warm-up, and kept for validation
    # CPU time of this (single-threaded) process: one batched call takes milliseconds,
    # long enough to be preempted when other processes share the cores
    round_medians: list[float] = []
    times: list[float] = []
    walls: list[float] = []
    for _ in range(3):
        samples: list[float] = []
        start = time.perf_counter()
        while len(samples) < 3 or (
            time.perf_counter() - start < BATCH_BUDGET_S and len(samples) < 25
        ):
            w0, c0 = time.perf_counter(), time.process_time()
            module.rhs(0.0, batch)
            samples.append(time.process_time() - c0)
            walls.append(time.perf_counter() - w0)
        round_medians.append(statistics.median(samples))
        times += samples
    med = min(round_medians)
    result = {
        "single_call_us": call_us,
        "single_round_medians_us": rounds,
        "single_calls_timed": ncalled,
        "batch_size": int(batch.shape[0]),
        "batch_call_s": med,
        "batch_round_medians_s": round_medians,
        "batch_call_samples_s": times,
        "batch_call_wall_samples_s": walls,
        "batch_clock": "process CPU time",
        "batch_ns_per_state": 1e9 * med / batch.shape[0],
        "batch_states_per_s": batch.shape[0] / med,
    }
    return result, single, out


# --------------------------------------------------------------------------- records


def max_err(got: Sequence[float] | np.ndarray, ref: np.ndarray) -> float:
    a = np.asarray(got, dtype=float)
    if a.shape != ref.shape:
        return float("inf")
    return float(np.max(np.abs(a - ref)))


def combine_passes(results: list[Json]) -> Json:
    """One implementation's passes: fields of the first, ns_per_call = min over passes."""
    out = dict(results[0])
    values = [x.get("ns_per_call") for x in results]
    numbers = [v for v in values if isinstance(v, (int, float))]
    if len(numbers) == len(values):
        out["ns_per_call"] = min(numbers)
    out["ns_per_call_passes"] = values
    errors = [x.get("max_abs_err") for x in results]
    error_numbers = [v for v in errors if isinstance(v, (int, float))]
    if len(error_numbers) == len(errors):
        out["max_abs_err"] = max(error_numbers)
    if not all(x.get("ok") for x in results):
        out["ok"] = False
        out.setdefault("error", next(x.get("error") for x in results if not x.get("ok")))
    return out


def failure(exc: BaseException) -> Json:
    """The record of a measurement of eomgen that raised ``exc``."""
    return {
        "ok": False,
        "error": f"{type(exc).__name__}: {exc}",
        "traceback_tail": traceback.format_exc().strip().splitlines()[-6:],
    }


def peer_failure(exc: BaseException, **extra: Any) -> Json:
    """The record of a peer measurement that raised ``exc``, with ``extra`` fields."""
    return {
        "ok": False,
        "skipped": False,
        "error": f"{type(exc).__name__}: {exc}",
        "traceback_tail": traceback.format_exc().strip().splitlines()[-6:],
        **extra,
    }


def peer_skip(reason: str, **extra: Any) -> Json:
    """The record of a peer measurement not made, and why."""
    return {"ok": False, "skipped": True, "reason": reason, **extra}


def err_suffix(r: Json) -> str:
    """A log line's tail: the error of a failed record, else its max err."""
    if r.get("error"):
        return f"  ERROR {r['error'][:200]}"
    err = r.get("max_abs_err")
    return f"  (max err {err:.1e})" if isinstance(err, float) else ""


def json_safe(obj: Any) -> Any:
    """``obj`` with NaN and infinities as None, keys as strings, NumPy scalars as Python's."""
    if isinstance(obj, float):
        return obj if math.isfinite(obj) else None
    if isinstance(obj, dict):
        return {str(k): json_safe(v) for k, v in obj.items()}
    if isinstance(obj, (list, tuple)):
        return [json_safe(v) for v in obj]
    if isinstance(obj, np.generic):
        return json_safe(obj.item())
    return obj
