"""Pictures of the checked runs (`eomgen check --plot DIR`): one PNG per run,
DIR/<system>/<k>-<run name>.png.

Panels, in order: the run's `plot` paths (vertical against horizontal, equal scales, the start
marked), then each `expect` quantity over time against its closed form (dashed), and last the
error |computed − expected| of every expectation on a log scale with its tolerance (dotted).
A run with neither shows its coordinates over time.
"""

from __future__ import annotations

import io
import re
from collections.abc import Callable
from functools import partial
from pathlib import Path

import numpy as np
from matplotlib.axes import Axes
from matplotlib.figure import Figure

from eomgen.check.results import Trajectory, window_mask
from eomgen.check.runner import Checker
from eomgen.emit.files import write_atomically
from eomgen.spec.schema import Expectation, Source

PANEL = (4.6, 3.4)  # inches per panel
COLUMNS = 2
FLOOR = 1e-17  # errors of exactly 0 are drawn here on the log scale


def plot_run(checker: Checker, traj: Trajectory, folder: Path) -> tuple[Path, list[str]]:
    """Draw one run into folder/<system>/<k>-<run name>.png (k: its position in the file);
    returns the file and the panel titles."""
    target, image, titles = render_run(checker, traj, folder)
    write_atomically({target: image}, "--plot")
    return target, titles


def render_run(checker: Checker, traj: Trajectory, folder: Path) -> tuple[Path, bytes, list[str]]:
    """The picture of one run (see plot_run) as PNG bytes, with its path and panel titles."""
    run = traj.run
    drawing = _Drawing(checker, traj)
    panels: list[tuple[str, Callable[[Axes], None]]] = []
    if run.plot:
        panels.append(("path (o: start)", drawing.paths))
    for exp in run.expect:
        panels.append((_short(f"{exp.quantity} = {exp.value.text}"), partial(drawing.follows, exp)))
    if run.expect:
        panels.append(("|computed − expected| (dotted: tolerance)", drawing.errors))
    if not panels:
        panels = [
            (name, partial(drawing.coordinate, k))
            for k, name in enumerate(checker.eqs.coordinate_names)
        ]
    rows = (len(panels) + COLUMNS - 1) // COLUMNS
    fig = Figure(figsize=(PANEL[0] * COLUMNS, PANEL[1] * rows), layout="constrained")
    fig.suptitle(f"{checker.name()} ({checker.eqs.form}): {run.name}")
    for k, (title, draw) in enumerate(panels):
        ax = fig.add_subplot(rows, COLUMNS, k + 1)
        ax.set_title(title, fontsize="medium")
        draw(ax)
    position = checker.system.spec.checks.runs.index(run) + 1  # run names need not be unique
    target = folder / checker.name() / f"{position}-{_slug(run.name)}.png"
    image = io.BytesIO()
    fig.savefig(image, format="png", dpi=100)
    return target, image.getvalue(), [title for title, _ in panels]


class _Drawing:
    """The samples of one run and how to draw each kind of panel from them."""

    def __init__(self, checker: Checker, traj: Trajectory) -> None:
        self.checker, self.traj = checker, traj
        self.arrays = checker.sample_values(traj)

    def series(self, src: Source) -> np.ndarray:
        return self.checker.series(src.text, src.location, self.arrays, len(self.traj.t))

    def pair(self, exp: Expectation) -> np.ndarray:
        quantity = self.checker.parse(Source(exp.quantity, exp.location))
        exprs = [quantity, self.checker.parse(exp.value)]
        return self.checker.values(exp.location, exprs, self.arrays, len(self.traj.t))

    def paths(self, ax: Axes) -> None:
        for horizontal, vertical in self.traj.run.plot:
            h, v = self.series(horizontal), self.series(vertical)
            (line,) = ax.plot(h, v, label=f"({horizontal.text}, {vertical.text})")
            ax.plot(h[:1], v[:1], "o", color=line.get_color())
        ax.set_aspect("equal", adjustable="datalim")
        ax.legend(fontsize="small")

    def follows(self, exp: Expectation, ax: Axes) -> None:
        both, mask, t = self.pair(exp), window_mask(exp, self.traj), self.traj.t
        ax.plot(t, both[:, 0], label="computed")
        if not mask.any():  # the checker reports the empty window as an error
            return
        ax.plot(t[mask], both[mask, 1], "--" if mask.sum() > 1 else "x", label="expected")
        if not mask.all():
            ax.axvspan(t[mask][0], t[mask][-1], color="0.85", label="checked window")
        ax.set_xlabel("t")
        ax.legend(fontsize="small")

    def errors(self, ax: Axes) -> None:
        for exp in self.traj.run.expect:
            both, mask = self.pair(exp), window_mask(exp, self.traj)
            if not mask.any():
                continue
            error = np.maximum(np.abs(both[mask, 0] - both[mask, 1]), FLOOR)
            style = "-" if mask.sum() > 1 else "x"
            (line,) = ax.semilogy(self.traj.t[mask], error, style, label=exp.quantity)
            ax.axhline(exp.tol, linestyle=":", color=line.get_color())
        ax.set_xlabel("t")
        ax.legend(fontsize="small" if len(self.traj.run.expect) <= 4 else "x-small", ncols=2)

    def coordinate(self, index: int, ax: Axes) -> None:
        ax.plot(self.traj.t, self.traj.x[:, index])
        ax.set_xlabel("t")


def _short(text: str, width: int = 48) -> str:
    text = " ".join(text.split())
    return text if len(text) <= width else text[: width - 1] + "…"


def _slug(name: str) -> str:
    """A run name as a file name: 'u0 = -1.99' becomes 'u0--1.99'."""
    return re.sub(r"[^A-Za-z0-9.+-]+", "-", name).strip("-") or "run"
