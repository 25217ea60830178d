"""The panels of one run's picture (`eomgen check --plot`), one per check of the run.

Each panel is a Cell: a short title (the check and its quantity), a caption with the full
expressions, and a drawing into its own part of the figure. The motion (paths, values,
coordinates) is drawn through FINE times of the integrator's continuous solution; what a
check compares with a tolerance (errors, drifts, steps) is drawn at the run's samples,
where the check measures it, so the picture shows the numbers of the table.
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from dataclasses import dataclass
from itertools import cycle

import numpy as np
from matplotlib.artist import Artist
from matplotlib.axes import Axes
from matplotlib.figure import SubFigure
from matplotlib.lines import Line2D
from matplotlib.typing import LineStyleType

from eomgen.check.context import Context
from eomgen.check.plot_axes import (
    ALLOWED,
    EXCLUDED,
    RESOLUTION,
    SERIES,
    TIME,
    caption,
    error_axis,
    number,
    plain,
    steady_limits,
    text,
)
from eomgen.check.plot_samples import Sampler, refined
from eomgen.check.plot_units import Units, joint_label, label
from eomgen.check.results import Trajectory, window_mask, window_text
from eomgen.spec.schema import Bound, Expectation, Source

MAX_LINES = 6  # coordinates drawn in one panel
LEGEND_COLUMNS = 4
NAME_WIDTH = 28  # a longer quantity is called Q in its panel and written out in the caption
FORM_STYLES: tuple[LineStyleType, ...] = ("-", "--", ":", "-.", (0, (8, 3)))
STYLE_NAMES = ("solid", "dashed", "dotted", "dash-dotted", "long-dashed")
SPLIT = {"height_ratios": (3, 2)}  # a value above, what is compared with a tolerance below


@dataclass(frozen=True)
class Cell:
    title: str
    caption: str
    draw: Callable[[SubFigure], None]


class Panels:
    """The panels of one run: `others` are the run in each form of `agree_forms`."""

    def __init__(
        self,
        ctx: Context,
        traj: Trajectory,
        units: Units,
        others: Sequence[tuple[str, Trajectory]] = (),
    ) -> None:
        self.ctx, self.run, self.units, self.others = ctx, traj.run, units, others
        self.coarse = Sampler(ctx, traj)
        self.fine = Sampler(ctx, refined(ctx, traj))

    def cells(self) -> list[Cell]:
        run = self.run
        cells = [self.paths() if run.plot else self.coordinates()]
        cells += [self.expect(exp) for exp in run.expect]
        cells += [self.bounded(exp) for exp in run.bounded]
        cells += [self.conserved(bound) for bound in run.conserved]
        cells += [self.decreasing(bound) for bound in run.decreasing]
        if len(self.others) > 1:
            cells.append(self.agreement())
        return cells

    def paths(self) -> Cell:
        pairs = self.run.plot

        def draw(sub: SubFigure) -> None:
            ax = sub.subplots()
            for horizontal, vertical in pairs:
                h, v = self.units.shown(horizontal.text), self.units.shown(vertical.text)
                both = self.fine(horizontal, vertical) * [h.factor, v.factor]
                name = f"({text(horizontal.text)}, {text(vertical.text)})"
                (line,) = ax.plot(both[:, 0], both[:, 1], label=name)
                ax.plot(both[:1, 0], both[:1, 1], "o", color=line.get_color())
            ax.plot([], [], "o", color="0.4", label="start")
            for axis, side in ((ax.xaxis, 0), (ax.yaxis, 1)):
                names = list(dict.fromkeys(pair[side].text for pair in pairs))
                axis.set_label_text(
                    text(joint_label(names, [self.units.shown(n).units for n in names]))
                )
            shown = [
                (self.units.shown(h.text).units, self.units.shown(v.text).units) for h, v in pairs
            ]
            if not any(hu and vu and hu != vu for hu, vu in shown):  # a plane, not a phase portrait
                ax.set_aspect("equal", adjustable="datalim")
            plain(ax)
            ax.legend(fontsize="small")

        return Cell("path", "", draw)

    def coordinates(self) -> Cell:
        names = self.ctx.eqs.coordinate_names
        drawn = names[:MAX_LINES]

        def draw(sub: SubFigure) -> None:
            ax = sub.subplots()
            t, x = self.fine.t, self.fine.traj.x
            shown = [self.units.shown(n) for n in drawn]
            keys = []
            for k, (name, how, colour) in enumerate(zip(drawn, shown, cycle(SERIES))):
                ax.plot(t, x[:, k] * how.factor, color=colour)
                keys.append(Line2D([], [], color=colour, label=text(label(name, how.units))))
            common = {how.units for how in shown}
            ax.set_ylabel(label("coordinates", common.pop() if len(common) == 1 else ""))
            _time_axis(ax)
            _legend_above(ax, *_in_rows([keys], LEGEND_COLUMNS))

        more = f" (the first {len(drawn)} of {len(names)})" if len(drawn) < len(names) else ""
        return Cell(f"coordinates{more}", "", draw)

    def expect(self, exp: Expectation) -> Cell:
        quantity = Source(exp.quantity, exp.location)
        name, defined = _named(exp.quantity)
        how = self.units.shown(exp.quantity)

        def draw(sub: SubFigure) -> None:
            top, bottom = sub.subplots(2, 1, sharex=True, gridspec_kw=SPLIT)
            fine = self.fine(quantity, exp.value) * how.factor
            coarse = self.coarse(quantity, exp.value)
            inside, t = window_mask(exp, self.coarse.traj), self.coarse.t
            top.plot(self.fine.t, fine[:, 0], label="computed")
            if inside.sum() > 1:
                fine_inside = window_mask(exp, self.fine.traj)
                top.plot(self.fine.t[fine_inside], fine[fine_inside, 1], "--", label="expected")
            else:
                top.plot(t[inside], coarse[inside, 1] * how.factor, "x", label="expected")
            if not inside.all():
                top.axvspan(t[inside][0], t[inside][-1], color="0.85", label="checked window")
            top.set_ylabel(text(label(name, how.units)))
            plain(top)
            steady_limits(top, fine, RESOLUTION * exp.tol)
            _legend_above(top, ncols=3)
            error = np.abs(coarse[inside, 0] - coarse[inside, 1])
            units = self.units.of(exp.quantity)
            error_axis(bottom, t[inside], [("", error)], exp.tol, "|error|", units)

        units = " in the file's units" if how.factor != 1.0 else ""
        window = window_text(exp.start, exp.stop)
        lines = [
            defined,
            f"expected: {exp.value.text}",
            f"error{units} at the {_samples(self._checked(exp))}{window}",
        ]
        return Cell(f"expect: {name}", caption(*lines), draw)

    def bounded(self, exp: Expectation) -> Cell:
        quantity = Source(exp.quantity, exp.location)
        name, defined = _named(exp.quantity)
        how = self.units.shown(exp.quantity)

        def draw(sub: SubFigure) -> None:
            ax = sub.subplots()
            fine = self.fine(quantity, exp.value) * how.factor
            coarse = self.coarse(quantity, exp.value)
            margin = coarse[:, 0] - coarse[:, 1]
            k = int(np.argmax(margin))
            t = self.coarse.t
            ax.plot(self.fine.t, fine[:, 0], label=text(name))
            ax.plot(self.fine.t, fine[:, 1], "--", color=EXCLUDED, label="bound")
            gap = number(abs(float(margin[k])))
            where = "below it" if margin[k] <= 0 else "OVER it"
            ax.plot(
                t[k],
                coarse[k, 0] * how.factor,
                "v",
                color="black",
                label=f"nearest the bound: {gap} {where}, t = {number(float(t[k]))} s",
            )
            finite = fine[np.isfinite(fine)]
            low, high = (float(finite.min()), float(finite.max())) if len(finite) else (0.0, 1.0)
            pad = 0.08 * (high - low) or 0.05 * max(abs(high), 1.0)
            ax.fill_between(
                self.fine.t, fine[:, 1], high + pad, color=EXCLUDED, alpha=0.12, label="excluded"
            )
            ax.set_ylim(low - pad, high + pad)
            ax.set_ylabel(text(label(name, how.units)))
            _time_axis(ax)
            _legend_above(ax, ncols=2)

        lines = [defined, f"{name} ≤ {exp.value.text} at each of the {self.run.samples} samples"]
        return Cell(f"bounded: {name}", caption(*lines), draw)

    def conserved(self, bound: Bound) -> Cell:
        quantity = Source(bound.quantity, bound.location)
        name, defined = _named(bound.quantity)
        values = self.coarse(quantity)[:, 0]

        def draw(sub: SubFigure) -> None:
            ax = sub.subplots()
            drift = values - values[0]
            worst = number(float(np.max(np.abs(drift))))
            ax.plot(self.coarse.t, drift, label=f"max |drift| {worst}")
            ax.axhspan(
                -bound.tol,
                bound.tol,
                color=ALLOWED,
                alpha=0.18,
                label=f"tolerance ±{number(bound.tol)}",
            )
            steady_limits(ax, drift)
            drifted = label(f"{name}(t) − {name}(0)", self.units.of(bound.quantity))
            ax.set_ylabel(text(drifted))
            _time_axis(ax)
            ax.legend(fontsize="small")

        start = f"{name}(0) = {number(float(values[0]), 8)}; the drift at the {self.run.samples} samples"
        return Cell(f"conserved: {name}", caption(defined, start), draw)

    def decreasing(self, bound: Bound) -> Cell:
        quantity = Source(bound.quantity, bound.location)
        name, defined = _named(bound.quantity)
        how = self.units.shown(bound.quantity)
        values = self.coarse(quantity)[:, 0]
        steps = np.diff(values)

        def draw(sub: SubFigure) -> None:
            top, bottom = sub.subplots(2, 1, sharex=True, gridspec_kw=SPLIT)
            fine = self.fine(quantity)[:, 0] * how.factor
            top.plot(self.fine.t, fine)
            top.set_ylabel(text(label(name, how.units)))
            plain(top)
            steady_limits(top, fine)
            rise = number(max(0.0, float(steps.max(initial=0.0))))
            bottom.plot(self.coarse.t[1:], steps, label=f"largest rise {rise}")
            low = min(float(steps.min(initial=0.0)), bound.tol)
            high = max(float(steps.max(initial=0.0)), bound.tol)
            pad = 0.1 * (high - low) or 1.0
            bottom.axhspan(
                bound.tol,
                high + pad,
                color=EXCLUDED,
                alpha=0.12,
                label=f"excluded: a rise over {number(bound.tol)}",
            )
            bottom.set_ylim(low - 6 * pad, high + pad)  # room below the steps for the legend
            bottom.set_ylabel(text(label(f"Δ{name}", self.units.of(bound.quantity))))
            _time_axis(bottom)
            bottom.legend(fontsize="small", loc="lower right", ncols=2)

        drop = number(float(values[0] - values[-1]))
        lines = [defined, f"total decrease {drop}; Δ{name} between consecutive samples"]
        return Cell(f"decreasing: {name}", caption(*lines), draw)

    def agreement(self) -> Cell:
        """q(t) of every form of `agree_forms` drawn over one another, and each form's largest
        difference from the first."""
        nq = self.ctx.eqs.nq
        names = self.ctx.eqs.coordinate_names
        drawn = min(nq, MAX_LINES)
        shown = [self.units.shown(n) for n in names[:drawn]]
        forms = [form for form, _ in self.others]
        tol = (
            self.ctx.system.spec.checks.agree_tol
            if self.run.agree_tol is None
            else self.run.agree_tol
        )

        def draw(sub: SubFigure) -> None:
            top, bottom = sub.subplots(2, 1, sharex=True, gridspec_kw=SPLIT)
            for (_, traj), style in zip(self.others, cycle(FORM_STYLES)):
                t, q = _coordinates(traj, self.fine.t, nq)
                for k, (how, colour) in enumerate(zip(shown, cycle(SERIES))):
                    top.plot(t, q[:, k] * how.factor, linestyle=style, color=colour, linewidth=1.3)
            coordinates = [
                Line2D([], [], color=colour, label=text(label(n, how.units)))
                for n, how, colour in zip(names, shown, cycle(SERIES))
            ]
            styles = [
                Line2D([], [], color="0.3", linestyle=style, label=form)
                for form, style in zip(forms, cycle(FORM_STYLES))
            ]
            _legend_above(top, *_in_rows([coordinates, styles], LEGEND_COLUMNS))
            common = {how.units for how in shown}
            top.set_ylabel(label("q", common.pop() if len(common) == 1 else ""))
            plain(top)
            reference = self.others[0][1].x[:, :nq]
            series = [
                (form, np.max(np.abs(traj.x[:, :nq] - reference), axis=1))
                for form, traj in self.others[1:]
            ]
            same = {self.units.of(n) for n in names}
            units = same.pop() if len(same) == 1 else ""
            error_axis(bottom, self.others[0][1].t, series, tol, "max |Δq|", units, FORM_STYLES[1:])

        lines = [
            f"each form integrated from the same initial motion; {forms[0]} {STYLE_NAMES[0]}, then "
            + ", ".join(f"{f} {s}" for f, s in zip(forms[1:], cycle(STYLE_NAMES[1:]))),
            f"Δq = q − q({forms[0]}), the largest over the {nq} coordinates, at the "
            f"{self.run.samples} samples",
        ]
        more = f" (the first {drawn} of {nq})" if drawn < nq else ""
        return Cell(f"forms agree: q(t){more}", caption(*lines), draw)

    def _checked(self, exp: Expectation) -> int:
        return int(window_mask(exp, self.coarse.traj).sum())


def _samples(count: int) -> str:
    return "1 checked sample" if count == 1 else f"{count} checked samples"


def _named(quantity: str) -> tuple[str, str]:
    """What a quantity is called in its panel, and the caption line that defines it."""
    flat = " ".join(quantity.split())
    return (flat, "") if len(flat) <= NAME_WIDTH else ("Q", f"Q = {flat}")


def _legend_above(ax: Axes, ncols: int, handles: Sequence[Artist] | None = None) -> None:
    """A legend between the panel's title and its axes, for panels whose curves fill them."""
    if handles is None:
        handles = ax.get_legend_handles_labels()[0]
    ax.legend(
        handles=handles,
        loc="lower center",
        bbox_to_anchor=(0.5, 1.0),
        ncols=ncols,
        fontsize="small",
    )


def _in_rows(groups: list[list[Line2D]], columns: int) -> tuple[int, list[Line2D]]:
    """Legend keys laid out row by row, each group starting a new row (matplotlib fills a
    legend column by column): the number of columns and the keys in matplotlib's order."""
    columns = min(columns, max(len(group) for group in groups))
    rows: list[list[Line2D]] = []
    for group in groups:
        for first in range(0, len(group), columns):
            row = group[first : first + columns]
            rows.append(row + [Line2D([], [], linestyle="none", label=" ")] * (columns - len(row)))
    return columns, [row[k] for k in range(columns) for row in rows]


def _time_axis(ax: Axes) -> None:
    ax.set_xlabel(TIME)
    plain(ax)


def _coordinates(traj: Trajectory, t: np.ndarray, nq: int) -> tuple[np.ndarray, np.ndarray]:
    """Times and q at them: `t` from the continuous solution, else the run's samples."""
    if traj.solution is None:
        return traj.t, traj.x[:, :nq]
    return t, np.asarray(traj.solution(t))[:nq].T
