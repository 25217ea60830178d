"""Timing of eomgen's compiled Python entry (eomgen.compiled): one state from Python, as
PyDy's per-call timing, and one batch per C call, as the NumPy module's batched timing."""

from __future__ import annotations

import statistics
import time
from pathlib import Path
from types import ModuleType
from typing import Any

import numpy as np

from benchmarks.measure import PYDY_CALL_BUDGET_S, time_python_calls
from eomgen.compiled import CompiledModel, Shape

BATCH_BUDGET_S = 0.25  # per round; 3 rounds, as the NumPy batch timing


def compiled_timings(
    header: Path, module: ModuleType, x: np.ndarray, batch: np.ndarray, ncalls: int
) -> tuple[dict[str, Any], np.ndarray, np.ndarray]:
    """µs per single-state `rhs` call and ns per state of `rhs_batch` for the header beside
    `module`; also the values at x and at the batch, for validation."""
    model = CompiledModel(header, Shape.of_module(module))
    single = model.rhs(0.0, x)
    call_us, ncalled, rounds = time_python_calls(
        lambda: model.rhs(0.0, x), ncalls, PYDY_CALL_BUDGET_S
    )
    out = model.rhs_batch(0.0, batch)
    round_medians: list[float] = []
    for _ in range(3):
        samples: list[float] = []
        start = time.perf_counter()
        while len(samples) < 3 or (
            time.perf_counter() - start < BATCH_BUDGET_S and len(samples) < 25
        ):
            c0 = time.process_time()
            model.rhs_batch(0.0, batch)
            samples.append(time.process_time() - c0)
        round_medians.append(statistics.median(samples))
    med = min(round_medians)
    result = {
        "single_call_us": call_us,
        "single_round_medians_us": rounds,
        "single_calls_timed": ncalled,
        "batch_size": int(batch.shape[0]),
        "batch_call_s": med,
        "batch_round_medians_s": round_medians,
        "batch_clock": "process CPU time",
        "batch_ns_per_state": 1e9 * med / batch.shape[0],
    }
    return result, single, out
