"""`eomgen check`: integrate the emitted code and compare it with the checks of the YAML file.

For one system: derive, emit C and NumPy into a scratch folder, import the NumPy module,
compile the C header (eomgen.check.context), then for each check produce a Result (max error
against tolerance): the runs (eomgen.check.runs, eomgen.check.expectations), C against NumPy
(eomgen.check.agreement) and the symbolic and modal checks (eomgen.check.symbolic).
"""

from __future__ import annotations

import tempfile
from pathlib import Path
from typing import Any

import numpy as np
import sympy

from eomgen.check import agreement, expectations, runs, symbolic
from eomgen.check.context import Context
from eomgen.check.modules import load_module as _import
from eomgen.check.progress import Progress
from eomgen.check.results import Result, Trajectory, window_mask
from eomgen.emit.files import write_atomically
from eomgen.spec.schema import Run
from eomgen.system import System

__all__ = [
    "Checker",
    "Result",
    "Trajectory",
    "_import",
    "check_system",
    "window_mask",
]


class Checker(Context):
    """Holds the emitted modules of one system while its checks run."""

    def integrate(
        self,
        run: Run,
        tolerances: runs.Tolerances = runs.DEFAULT_TOLERANCES,
        dense: bool = False,
    ) -> Trajectory:
        """One run, with a progress bar on a terminal once it takes more than a second."""
        bar = Progress(f"checking {self.name()}: run '{run.name}'", run.t_end)
        try:
            return runs.integrate(self, run, tolerances, bar, dense)
        finally:
            bar.close()

    def run_results(self, traj: Trajectory) -> list[Result]:
        return expectations.run_results(self, traj)

    def series(
        self, quantity: str, location: Any, arrays: dict[sympy.Symbol, Any], samples: int
    ) -> np.ndarray:
        return expectations.series(self, quantity, location, arrays, samples)

    def agreement(self, trajectories: list[Trajectory]) -> list[Result]:
        return agreement.agreement(self, trajectories)

    def accelerations(self) -> list[Result]:
        return symbolic.accelerations(self)

    def modes(self) -> list[Result]:
        return symbolic.modes(self)


def check_system(
    system: System,
    form: str | None = None,
    plot_dir: Path | None = None,
    pictures: dict[Path, bytes] | None = None,
    tolerances: runs.Tolerances = runs.DEFAULT_TOLERANCES,
    degrees: bool = False,
) -> list[Result]:
    """Every check of one system, in scratch folders that are removed afterwards, its runs
    integrated with `tolerances`. With `plot_dir`, a picture of each run in plot_dir/<name>/
    (eomgen.check.plot; `degrees`: angles in degrees): written at the end, all or none, or
    added to `pictures` for the caller to write with others."""
    eqs = system.derive(form)
    drawn: dict[Path, bytes] = {}
    dense = plot_dir is not None
    with tempfile.TemporaryDirectory(prefix="eomgen-check-") as folder:
        checker = Checker(system, eqs, Path(folder) / eqs.form)
        for run in system.spec.checks.runs:  # a bad `plot` entry fails with or without --plot
            for src in (s for pair in run.plot for s in pair):
                checker.parse(src)
        trajectories = [
            checker.integrate(run, tolerances, dense) for run in system.spec.checks.runs
        ]
        results = checker.agreement(trajectories)
        for traj in trajectories:
            results += checker.run_results(traj)
        results += checker.accelerations()
        results += checker.modes()
        forms = agreement.form_runs(system, Path(folder), dense, tolerances)
        results += agreement.form_agreement(system, forms)
        if plot_dir is not None:
            from eomgen.check.plot import render_run  # matplotlib loads only when asked for

            for k, traj in enumerate(trajectories):
                others = [(f.form, f.trajectories[k]) for f in forms]
                target, image, _ = render_run(checker, traj, plot_dir, others, degrees)
                drawn[target] = image
    if pictures is not None:
        pictures.update(drawn)
    elif drawn:
        write_atomically(drawn, "--plot")
    return results
