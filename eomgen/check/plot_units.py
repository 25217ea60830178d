"""The units of the quantities `eomgen check --plot` draws, for its axis labels.

A unit is known only where the file states it: t is in s; a coordinate has its `units`
(docs/spec.md, "Coordinates"), its speed those per s and its acceleration those per s²;
a parameter and an output have their `units`. A quantity is labelled with a unit when it is one of these
names, or its negative or absolute value (`-s_dot`, `abs(psi)`); anything else (an output
without `units`, `energy`, an expression) is drawn without one, so that no label states a
wrong unit.

With `degrees`, a quantity in rad, rad/s or rad/s^2 is drawn in deg, deg/s or deg/s^2.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

from eomgen.system import System

ANGLE = "rad"  # a coordinate is an angle when its units are exactly this
DEGREE_UNITS = {"rad": "deg", "rad/s": "deg/s", "rad/s^2": "deg/s^2"}


@dataclass(frozen=True)
class Shown:
    """How one quantity is drawn: its value times `factor`, labelled with `units` ("" when
    not known)."""

    units: str
    factor: float = 1.0


class Units:
    """The known units of one system's names, and how a quantity of them is drawn."""

    def __init__(self, system: System, degrees: bool = False) -> None:
        self.degrees = degrees
        known: dict[str, str] = {"t": "s"}
        family_units = {decl.name: decl.units for decl in system.spec.coordinates}
        for c in system.model.coordinates:
            units = family_units.get(c.name.partition("[")[0], "")
            if units:
                known[c.q.name] = units
                known[c.speed.name] = per_second(units)
                known[c.accel.name] = per_second(per_second(units))
        known.update((p.name, p.units) for p in system.spec.parameters if p.units)
        known.update(system.spec.output_units)
        self.known = known

    def of(self, quantity: str) -> str:
        """The units of a quantity in the file's terms, "" when not known."""
        text = "".join(quantity.split())
        while True:
            if text.startswith("-"):
                text = text[1:]
            elif text.startswith("abs(") and text.endswith(")"):
                text = text[4:-1]
            elif text.startswith("(") and text.endswith(")"):
                text = text[1:-1]
            else:
                return self.known.get(text, "")

    def shown(self, quantity: str) -> Shown:
        """How a quantity is drawn: in degrees if asked for and it is an angle (or its rate)."""
        units = self.of(quantity)
        if self.degrees and units in DEGREE_UNITS:
            return Shown(DEGREE_UNITS[units], 180.0 / math.pi)
        return Shown(units)


def per_second(units: str) -> str:
    """`units` divided by s: m -> m/s, m/s -> m/s^2, rad/s^2 -> rad/s^3, N m -> N m/s;
    anything else with a / in it -> (units)/s."""
    head, slash, tail = units.partition("/")
    if not slash:
        return f"{units}/s"
    if tail == "s":
        return f"{head}/s^2"
    if tail.startswith("s^") and tail[2:].isdigit():
        return f"{head}/s^{int(tail[2:]) + 1}"
    return f"({units})/s"


def label(name: str, units: str) -> str:
    """An axis label: the name, and its units in brackets when they are known."""
    return f"{name} [{units}]" if units else name


def joint_label(names: list[str], units: list[str]) -> str:
    """One label for several quantities on one axis: `x, x_C [m]` when they share known
    units, `x [m], y_C` when they do not."""
    if units and all(u == units[0] for u in units) and units[0]:
        return label(", ".join(names), units[0])
    return ", ".join(label(n, u) for n, u in zip(names, units))
