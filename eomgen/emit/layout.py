"""Names and numbering shared by every emitter: which symbol sits where in x, p, u and y."""

from __future__ import annotations

from dataclasses import dataclass

import sympy

from eomgen.derive.engine import symbols_in
from eomgen.equations import Equations
from eomgen.errors import ModelError
from eomgen.names import macro_name


@dataclass(frozen=True)
class Slot:
    """One element of an argument array: its display name, macro suffix and index."""

    name: str
    macro: str
    index: int


@dataclass(frozen=True)
class Layout:
    states: tuple[Slot, ...]
    parameters: tuple[Slot, ...]
    channels: tuple[Slot, ...]
    outputs: tuple[Slot, ...]
    multipliers: tuple[Slot, ...]  # indices in z, after the other unknowns
    uses_accelerations: bool  # the outputs use z
    forcing_uses_unknowns: bool  # F's second block uses z[:first_block] (two-stage forms)


def layout(eqs: Equations) -> Layout:
    """Number the states, parameters, channels and outputs, refusing macro clashes (a
    backstop: eomgen.emitted_names refuses them at their location when the model is built)."""

    def slots(names: list[str], what: str) -> tuple[Slot, ...]:
        result = tuple(Slot(n, macro_name(n), i) for i, n in enumerate(names))
        seen: dict[str, str] = {}
        for slot in result:
            if slot.macro in seen:
                raise ModelError(
                    None,
                    f"{what} '{slot.name}' and '{seen[slot.macro]}' give the same C macro {slot.macro}",
                    "names must differ by more than letter case",
                )
            seen[slot.macro] = slot.name
        return result

    accel = set(eqs.unknowns)
    return Layout(
        states=slots(list(eqs.state_names), "state"),
        parameters=slots([p.name for p in eqs.parameters], "parameter"),
        channels=slots([u.name for u in eqs.channels], "input"),
        outputs=slots(list(eqs.outputs), "output"),
        multipliers=tuple(
            Slot(n, macro_name(n), len(eqs.accelerations) + i)
            for i, n in enumerate(eqs.multiplier_names)
        ),
        # symbols_in visits each distinct subtree once, free_symbols every path through them
        uses_accelerations=bool(symbols_in(eqs.outputs.values()) & accel),
        forcing_uses_unknowns=bool(symbols_in(eqs.forcing) & accel),
    )


def argument_names(
    eqs: Equations, state: str, param: str, channel: str, accel: str
) -> dict[sympy.Symbol, str]:
    """Map every symbol to its printed name; the format strings take the slot index."""
    names: dict[sympy.Symbol, str] = {eqs.t: "t"}
    for i, s in enumerate(eqs.states):
        names[s] = state.format(i)
    for i, s in enumerate(eqs.parameters):
        names[s] = param.format(i)
    for i, s in enumerate(eqs.channels):
        names[s] = channel.format(i)
    for i, s in enumerate(eqs.unknowns):
        names[s] = accel.format(i)
    return names


def unknowns_text(eqs: Equations) -> str:
    """z as the comments of the emitted code name it (Equations.unknown_blocks): "(s_dot)",
    "(s_dot, multipliers)", "q_dot" (the Hamiltonian form), "(q_dot, q_ddot, multipliers)"."""
    names = [name for name, _ in eqs.unknown_blocks]
    return "q_dot" if names == ["q_dot"] else f"({', '.join(names)})"


def before_multipliers(eqs: Equations, upper: str) -> str:
    """What z holds before the multipliers, for the comment above their C macros."""
    if eqs.solves_dependent_speeds:
        return f"the {eqs.first_block} dependent speeds q_dot_d and the {upper}_NQ q_ddot"
    if eqs.first_block:
        return f"q_dot and q_ddot, {upper}_NQ each"
    return f"the {upper}_NS speed derivatives"


def positive_blocks(eqs: Equations) -> str:
    """The blocks of a two-stage M whose LDLᵀ pivots are positive, for the emitted comments
    ("... > 0 for the <this>")."""
    if eqs.solves_dependent_speeds:
        return "normal matrix A_d' A_d and the mass matrix"
    return "two copies of the mass matrix"
