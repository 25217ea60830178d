"""Axis furniture shared by the panels of `eomgen check --plot`: tick labels without an
offset or a common factor, limits that show a constant as constant, tolerance bands, the
log-scale error axis, and user text made safe for matplotlib."""

from __future__ import annotations

import textwrap
from collections.abc import Sequence
from itertools import cycle

import numpy as np
from matplotlib import ticker
from matplotlib.axes import Axes
from matplotlib.typing import LineStyleType

from eomgen.check.plot_units import label

TIME = "t [s]"
MINUS = "\N{MINUS SIGN}"
ALLOWED = "tab:green"  # the band a compared quantity must stay in
EXCLUDED = "tab:red"  # the region a bounded quantity must stay out of
SERIES = ("tab:blue", "tab:orange", "tab:purple", "tab:brown", "tab:pink", "tab:olive")
STEADY = 1e-6  # a series whose spread is below this fraction of its size is drawn as constant
RESOLUTION = 10.0  # ... or below this many tolerances of the check it is drawn for
CAPTION_WIDTH = 72  # characters per line of a panel's caption
HEADROOM = 0.6  # an error axis reaches this fraction of its decades above the errors per
# row of its legend, which sits there


def number(value: float, digits: int = 3) -> str:
    """A number as a person writes it: 1.5e-10, 0.25, 4, −3e6 (no '+', no leading zeros
    in the exponent, a true minus sign)."""
    text = f"{value:.{digits}g}"
    mantissa, e, exponent = text.partition("e")
    if e:
        text = f"{mantissa}e{int(exponent)}"
    return text.replace("-", MINUS)


class PlainTicks(ticker.Formatter):
    """Each tick labelled with its whole value (`5e-10`, `4.0001`): no offset such as
    `1e-10+4` and no common factor above the axis for the reader to apply."""

    def __call__(self, x: float, pos: int | None = None) -> str:
        assert self.axis is not None
        low, high = self.axis.get_view_interval()
        if abs(x) <= 1e-9 * abs(high - low):  # zero, up to the rounding of the tick position
            return "0"
        return number(x, 6)


def plain(ax: Axes, log_y: bool = False) -> None:
    """Plain tick labels on the linear axes of `ax`."""
    ax.xaxis.set_major_formatter(PlainTicks())
    if not log_y:
        ax.yaxis.set_major_formatter(PlainTicks())


def steady_limits(ax: Axes, values: np.ndarray, resolution: float = 0.0) -> None:
    """Widen the y range of values that hardly vary, to ± 5 % of their size and at least
    ± `resolution`, so that they are drawn as the constant they are rather than as magnified
    rounding noise: 4 ± 1e-9, or a closed form 0 that a quantity follows to 1e-10 with a
    tolerance of 1e-8 (resolution: RESOLUTION tolerances)."""
    finite = values[np.isfinite(values)]
    if not len(finite):
        return
    low, high = float(finite.min()), float(finite.max())
    size = max(abs(low), abs(high))
    if high - low <= max(STEADY * size, resolution):
        middle = (low + high) / 2
        half = max(0.05 * size, resolution) or 1.0
        ax.set_ylim(middle - half, middle + half)


def text(value: str) -> str:
    """User text shown verbatim: a '$' would start matplotlib's math mode."""
    return value.replace("$", r"\$")


def caption(*lines: str) -> str:
    """A panel's caption: each line wrapped to the panel's width."""
    return "\n".join(textwrap.fill(text(line), CAPTION_WIDTH) for line in lines if line)


def error_axis(
    ax: Axes,
    t: np.ndarray,
    series: list[tuple[str, np.ndarray]],
    tol: float,
    what: str,
    units: str,
    styles: Sequence[LineStyleType] = ("-",),
) -> None:
    """Errors (each a name and its values at `t`) on a log scale beside their tolerance: a
    band shaded from the bottom of the axis up to `tol` and labelled with its value, the
    legend above both; `styles`: the line style of each series in turn. Errors of exactly 0
    are drawn on the bottom edge."""
    every = np.concatenate([e for _, e in series])
    positive = every[every > 0.0]
    top = max(float(every.max(initial=0.0)), tol) or 1e-15
    smallest = min(float(positive.min()) if len(positive) else top, tol if tol > 0 else top)
    bottom = max(smallest / 3.0, top * 1e-9)
    for (name, error), colour, style in zip(series, cycle(SERIES), cycle(styles)):
        worst = f"max {number(float(error.max(initial=0.0)))}"
        shown = f"{text(name)}: {worst}" if name else worst
        single = {"marker": "x", "linestyle": "none"} if len(t) == 1 else {"linestyle": style}
        drawn = np.maximum(error, bottom)
        ax.semilogy(  # unclipped: errors of 0 stay visible on the bottom edge
            t, drawn, color=colour, label=shown, clip_on=False, **single
        )
    if tol > 0.0:
        ax.axhspan(bottom / 10, tol, color=ALLOWED, alpha=0.18, label=f"tolerance {number(tol)}")
        ax.axhline(tol, color=ALLOWED, linewidth=1.0)
    else:  # nothing to shade: the error must be exactly 0
        ax.plot([], [], " ", label="tolerance 0")
    rows = (len(series) + 2) // 2  # the series and the tolerance, two to a row
    ax.set_ylim(bottom, top * (top / bottom) ** (HEADROOM * rows))
    ax.set_ylabel(label(what, units))
    ax.set_xlabel(TIME)
    plain(ax, log_y=True)
    ax.yaxis.set_minor_formatter(ticker.NullFormatter())  # a short range labels minor ticks
    ax.legend(fontsize="small", loc="upper right", ncols=2)
