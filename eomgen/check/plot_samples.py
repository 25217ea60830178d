"""The values `eomgen check --plot` draws: quantities along a run, at the run's own samples
(what the checks compare with their tolerances) or at FINE times from the integrator's
continuous solution (the motion itself, drawn smooth)."""

from __future__ import annotations

import numpy as np

from eomgen.check.context import Context
from eomgen.check.results import Trajectory
from eomgen.check.runs import channel_function, sampled
from eomgen.spec.schema import Source

FINE = 2000  # times a smooth curve is drawn through


def refined(ctx: Context, traj: Trajectory) -> Trajectory:
    """The run at FINE equally spaced times, from its continuous solution; the run itself
    when it has no solution kept or is already sampled as finely."""
    if traj.solution is None or len(traj.t) >= FINE:
        return traj
    t = np.linspace(0.0, traj.run.t_end, FINE)
    x = np.asarray(traj.solution(t)).T
    channel = channel_function(ctx, traj.run, dict(zip(ctx.eqs.parameters, traj.parameters)))
    return sampled(ctx, traj.run, traj.parameters, t, x, channel)


class Sampler:
    """Quantities (expressions of the file) evaluated along one trajectory."""

    def __init__(self, ctx: Context, traj: Trajectory) -> None:
        self.ctx, self.traj = ctx, traj
        self.arrays = ctx.sample_values(traj)

    @property
    def t(self) -> np.ndarray:
        return self.traj.t

    def __call__(self, *sources: Source) -> np.ndarray:
        """One column per expression, one row per sample."""
        exprs = [self.ctx.parse(src) for src in sources]
        return self.ctx.values(sources[0].location, exprs, self.arrays, len(self.traj.t))
