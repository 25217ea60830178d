"""Pictures of the checked runs (`eomgen check --plot DIR`): one PNG per run,
DIR/<system>/<k>-<run name>.png, with one panel per check of the run (eomgen.check.plot_cells):

* the run's `plot` paths, or without them its coordinates over time;
* each `expect` quantity against its closed form, above its error |computed − expected| on
  a log scale beside the shaded tolerance band;
* each `bounded` quantity against its bound, the excluded side shaded;
* each `conserved` quantity as its drift Q(t) − Q(0) inside the band ±tolerance;
* each `decreasing` quantity, above its steps between samples;
* with `agree_forms`, q(t) of every form over one another, above their differences.

Axes are labelled with units where the file states them (eomgen.check.plot_units) and tick
labels carry whole values, never an offset.
"""

from __future__ import annotations

import io
import re
from collections.abc import Sequence
from pathlib import Path

from matplotlib.figure import Figure, SubFigure

from eomgen.check.context import Context
from eomgen.check.plot_axes import text
from eomgen.check.plot_cells import Panels
from eomgen.check.plot_units import Units
from eomgen.check.results import Trajectory
from eomgen.emit.files import write_atomically

CELL = (5.4, 4.2)  # inches per panel
COLUMNS = 2
DPI = 100


def plot_run(
    ctx: Context,
    traj: Trajectory,
    folder: Path,
    others: Sequence[tuple[str, Trajectory]] = (),
    degrees: bool = False,
) -> tuple[Path, list[str]]:
    """Draw one run into folder/<system>/<k>-<run name>.png (k: its position in the file);
    returns the file and the panel titles."""
    target, image, titles = render_run(ctx, traj, folder, others, degrees)
    write_atomically({target: image}, "--plot")
    return target, titles


def render_run(
    ctx: Context,
    traj: Trajectory,
    folder: Path,
    others: Sequence[tuple[str, Trajectory]] = (),
    degrees: bool = False,
) -> tuple[Path, bytes, list[str]]:
    """The picture of one run (see plot_run) as PNG bytes, with its path and panel titles."""
    fig, panels = figure(ctx, traj, others, degrees)
    position = ctx.system.spec.checks.runs.index(traj.run) + 1  # run names need not be unique
    target = folder / ctx.name() / f"{position}-{slug(traj.run.name)}.png"
    image = io.BytesIO()
    fig.savefig(image, format="png", dpi=DPI)
    return target, image.getvalue(), [title for title, _ in panels]


def figure(
    ctx: Context,
    traj: Trajectory,
    others: Sequence[tuple[str, Trajectory]] = (),
    degrees: bool = False,
) -> tuple[Figure, list[tuple[str, SubFigure]]]:
    """The figure of one run, and its panels in order, each a title and the part of the
    figure it is drawn in. `others`: the run integrated in each form of `agree_forms`, the
    first being the reference."""
    cells = Panels(ctx, traj, Units(ctx.system, degrees), others).cells()
    columns = min(COLUMNS, len(cells))
    rows = -(-len(cells) // columns)
    fig = Figure(figsize=(CELL[0] * columns, CELL[1] * rows + 0.4), layout="constrained")
    fig.suptitle(
        text(f"{ctx.name()} ({ctx.eqs.form} form), run '{traj.run.name}'"), fontsize="x-large"
    )
    parts = list(fig.subfigures(rows, columns, squeeze=False).flat)
    for cell, part in zip(cells, parts):
        part.suptitle(text(cell.title), fontweight="bold")
        cell.draw(part)
        if cell.caption:
            part.supxlabel(cell.caption, fontsize="small", x=0.02, ha="left")
    return fig, [(cell.title, part) for cell, part in zip(cells, parts)]


def slug(name: str) -> str:
    """A run name as a file name: 'u0 = -1.99' becomes 'u0--1.99'."""
    return re.sub(r"[^A-Za-z0-9.+-]+", "-", name).strip("-") or "run"
