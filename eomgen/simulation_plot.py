"""The picture of a simulated trajectory (`eomgen simulate --plot DIR`), one
panel per kind of column (coordinates, speeds, inputs, outputs, multipliers) and per unit,
at most MAX_LINES lines each, against t, labelled with units where the file states them and
with whole-valued ticks (eomgen.check.plot_axes)."""

from __future__ import annotations

import io
import math

from matplotlib.figure import Figure

from eomgen.check.plot_axes import SERIES, TIME, plain, steady_limits, text
from eomgen.check.plot_units import DEGREE_UNITS, joint_label
from eomgen.simulation import KINDS, Simulation

CELL = (5.4, 3.6)  # inches per panel
COLUMNS = 2
DPI = 100
MAX_LINES = 6  # quantities in one panel
MAX_PANELS = 12  # panels in one picture; the columns beyond them are named in the title
STYLES = ("-", "--", ":", "-.")
LABELLED = 2  # a panel of more quantities says "value" on its axis and names them in its legend


def panels(sim: Simulation) -> list[tuple[str, list[int]]]:
    """The panels in order: a title and the columns drawn in it, grouped by kind and units."""
    result: list[tuple[str, list[int]]] = []
    for kind in KINDS[1:]:
        members = [k for k, c in enumerate(sim.kinds) if c == kind]
        for units in dict.fromkeys(sim.units[k] for k in members):
            same = [k for k in members if sim.units[k] == units]
            for start in range(0, len(same), MAX_LINES):
                result.append((f"{kind}s", same[start : start + MAX_LINES]))
    return result


def render(sim: Simulation, degrees: bool = False) -> tuple[bytes, list[str]]:
    """The picture as PNG bytes, and the panel titles."""
    chosen = panels(sim)
    shown, left = chosen[:MAX_PANELS], chosen[MAX_PANELS:]
    columns = min(COLUMNS, len(shown))
    rows = -(-len(shown) // columns)
    fig = Figure(figsize=(CELL[0] * columns, CELL[1] * rows + 0.6), layout="constrained")
    title = f"{sim.system} ({sim.form} form), run '{sim.run}'"
    if left:
        hidden = sum(len(members) for _, members in left)
        title += f"; {hidden} more columns in -o FILE"
    fig.suptitle(text(title), fontsize="x-large")
    axes = fig.subplots(rows, columns, squeeze=False).flat
    t = sim.column("t")
    for (name, members), ax in zip(shown, axes):
        units = sim.units[members[0]]
        factor = 1.0
        if degrees and units in DEGREE_UNITS:
            units, factor = DEGREE_UNITS[units], 180.0 / math.pi
        for k, column in enumerate(members):
            ax.plot(
                t,
                factor * sim.data[:, column],
                color=SERIES[k % len(SERIES)],
                linestyle=STYLES[k // len(SERIES) % len(STYLES)],
                label=text(sim.columns[column]),
            )
        ax.set_title(text(name), fontweight="bold")
        ax.set_xlabel(TIME)
        names = [sim.columns[c] for c in members] if len(members) <= LABELLED else ["value"]
        ax.set_ylabel(text(joint_label(names, [units] * len(names))))  # the legend names them
        plain(ax)
        steady_limits(ax, factor * sim.data[:, members].ravel())
        ax.grid(alpha=0.3)
        ax.legend(fontsize="small", loc="best")
    for ax in list(axes):  # the unused cells of the last row
        ax.set_visible(False)
    image = io.BytesIO()
    fig.savefig(image, format="png", dpi=DPI)
    return image.getvalue(), [name for name, _ in shown]
