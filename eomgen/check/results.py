"""What one check produces (Result), the samples of one run (Trajectory) and of every run in
each form of agree_forms (FormRuns), and the small text helpers of the check table."""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass

import numpy as np

from eomgen.spec.schema import Expectation, Run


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
    """Samples of one run: times, states, accelerations, outputs and channel inputs, and the
    integrator's continuous solution x(t) between them (SciPy's OdeSolution: times -> states
    by column), which the pictures sample more finely than the checks."""

    run: Run
    parameters: np.ndarray
    t: np.ndarray
    x: np.ndarray
    z: np.ndarray  # the unknowns of M z = F: speed derivatives, then multipliers
    y: np.ndarray
    u: np.ndarray
    solution: Callable[[np.ndarray], np.ndarray] | None = None  # None: samples only


@dataclass(frozen=True)
class FormRuns:
    """One formulation's trajectories of every run, as `agree_forms` compares them."""

    form: str
    nq: int  # q(t) is x[:, :nq]; the coordinates are the same in every form
    trajectories: tuple[Trajectory, ...]


def window_mask(exp: Expectation, traj: Trajectory) -> np.ndarray:
    """The samples an expectation is checked on: from ≤ t ≤ to, inclusive."""
    slack = 1e-9 * traj.run.t_end  # sample times are rounded: a window [a, a] still finds t = a
    mask = np.ones(len(traj.t), dtype=bool)
    if exp.start is not None:
        mask &= traj.t >= exp.start - slack
    if exp.stop is not None:
        mask &= traj.t <= exp.stop + slack
    return mask


def window_text(start: float | None, stop: float | None) -> str:
    if start is None and stop is None:
        return ""
    if stop is None:
        return f" for t >= {start:g}"
    if start is None:
        return f" for t <= {stop:g}"
    return f" on [{start:g}, {stop:g}]"


def short(text: str, width: int = 40) -> str:
    """An expression as one short line for the table."""
    flat = " ".join(text.split())
    return flat if len(flat) <= width else flat[: width - 3] + "..."
