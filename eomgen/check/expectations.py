"""The checks of one run: `expect` (a quantity against its closed form), `bounded`,
`conserved` and `decreasing`, each a Result from the run's samples."""

from __future__ import annotations

from typing import Any

import numpy as np
import sympy

from eomgen.check.context import Context
from eomgen.check.results import Result, Trajectory, short, window_mask, window_text
from eomgen.errors import SpecError
from eomgen.spec.schema import Source


def run_results(ctx: Context, traj: Trajectory) -> list[Result]:
    run = traj.run
    arrays = ctx.sample_values(traj)
    results = []
    for exp in run.expect:
        quantity = ctx.parse(Source(exp.quantity, exp.location))
        value = ctx.parse(exp.value)
        both = ctx.values(exp.location, [quantity, value], arrays, len(traj.t))
        mask = window_mask(exp, traj)
        window = window_text(exp.start, exp.stop)
        if not mask.any():
            raise SpecError(
                exp.location,
                f"the window{window} holds no samples of run '{run.name}'",
                f"samples lie in [0, {run.t_end}]",
            )
        error = float(np.max(np.abs(both[mask, 0] - both[mask, 1])))
        shown = short(exp.value.text)
        results.append(
            Result(ctx.name(), f"{run.name}: {exp.quantity} = {shown}{window}", error, exp.tol)
        )
    for exp in run.bounded:
        quantity = ctx.parse(Source(exp.quantity, exp.location))
        both = ctx.values(exp.location, [quantity, ctx.parse(exp.value)], arrays, len(traj.t))
        margin = float(np.max(both[:, 0] - both[:, 1]))
        results.append(
            Result(
                ctx.name(),
                f"{run.name}: {exp.quantity} <= {short(exp.value.text)}",
                margin,
                0.0,
                f"closest approach {-margin:.3g}" if margin <= 0 else "",
            )
        )
    for bound in run.conserved:
        series_ = series(ctx, bound.quantity, bound.location, arrays, len(traj.t))
        results.append(
            Result(
                ctx.name(),
                f"{run.name}: {bound.quantity} conserved",
                float(np.max(np.abs(series_ - series_[0]))),
                bound.tol,
            )
        )
    for bound in run.decreasing:
        series_ = series(ctx, bound.quantity, bound.location, arrays, len(traj.t))
        rise = float(max(0.0, np.max(np.diff(series_))))
        drop = series_[0] - series_[-1]
        results.append(
            Result(
                ctx.name(),
                f"{run.name}: {bound.quantity} never increases",
                rise if drop > 0 else np.inf,
                bound.tol,
                f"total decrease {drop:.3g}",
            )
        )
    return results


def series(
    ctx: Context, quantity: str, location: Any, arrays: dict[sympy.Symbol, Any], samples: int
) -> np.ndarray:
    """One quantity (any expression) at every sample of a run."""
    values: np.ndarray = ctx.values(
        location, [ctx.parse(Source(quantity, location))], arrays, samples
    )
    return values[:, 0]
