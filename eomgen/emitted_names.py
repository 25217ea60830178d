"""Every identifier eomgen emits for a system, and where the file declares it.

The C header names each state, parameter, input channel, output and multiplier by a macro
(`NAME_X_THETA_DOT`, `NAME_Y_ENERGY`), which upper-cases the name and turns every run of
other characters into one `_` (eomgen.names.macro_name). Two names of one group that fold
to the same macro would clash in C, so they are refused here, at the later of the two in
the file, before any symbolic work; so is an output eomgen adds (`residual_c`, `k_q`)
whose name the file already uses for something else.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

from eomgen.errors import Location, SpecError
from eomgen.names import macro_name
from eomgen.spec.schema import Spec

HAMILTONIAN = "hamiltonian"  # the output the hamilton form adds; an output of that very
# name is refused by that form (eomgen.derive.hamilton), which the other forms allow


@dataclass(frozen=True)
class Emitted:
    """One emitted name: its text, where the file declares it (None for eomgen's own) and
    what it is, for messages."""

    text: str
    location: Location | None
    what: str


@dataclass(frozen=True)
class CoordinateName:
    """A coordinate as the emitters see it: `name` as written (q[3]), `ident` C-safe (q_3)."""

    name: str
    ident: str
    location: Location


def derived_name(pattern: str, name: str) -> str:
    """`{}_dot` of q → q_dot, of q[3] → q_dot[3]; `p_{}` of q[3] → p_q[3]."""
    base, bracket, index = name.partition("[")
    return pattern.format(base) + bracket + index


def check_emitted_names(spec: Spec, coordinates: Sequence[CoordinateName]) -> None:
    """Refuse two emitted names of one group that give the same C macro, and an output
    eomgen adds under a name the file declares otherwise."""
    prefix = spec.name.upper()
    for letter, names in _groups(spec, coordinates):
        seen: dict[str, Emitted] = {}
        for item in sorted(names, key=_position):
            macro = macro_name(item.text)
            first = seen.setdefault(macro, item)
            if first is not item and not (first.text == item.text == HAMILTONIAN):
                _refuse(
                    item,
                    first,
                    f"give the same C macro {prefix}_{letter}_{macro}",
                    "C macros upper-case names and turn other characters into '_': "
                    "rename one of them",
                )
    declared = {item.text: item for item in _declared(spec, coordinates)}
    for item in _added_outputs(spec, coordinates):
        other = declared.get(item.text)
        if other is not None:
            first, later = sorted((item, other), key=_position)
            _refuse(
                later,
                first,
                f"have the same name '{item.text}'",
                f"the constrained forms add the output '{item.text}': rename what you declared",
            )


def _refuse(later: Emitted, first: Emitted, clash: str, hint: str) -> None:
    where = f" ({first.location.brief()})" if first.location else ""
    raise SpecError(later.location, f"{later.what} and {first.what}{where} {clash}", hint)


def _position(item: Emitted) -> tuple[int, int]:
    return (item.location.line, item.location.column) if item.location else (0, 0)


def _groups(spec: Spec, coordinates: Sequence[CoordinateName]) -> list[tuple[str, list[Emitted]]]:
    """The names of each macro group (X, P, U, Y, Z); the states of each form apart."""
    coords = [Emitted(c.name, c.location, f"coordinate '{c.name}'") for c in coordinates]
    groups = [
        (
            "P",
            [
                Emitted(p.name, p.location, f"parameter '{p.name}'")
                for p in spec.parameters
                if not p.integer
            ],
        ),
        (
            "U",
            [
                Emitted(i.name, i.location, f"input '{i.name}'")
                for i in spec.inputs
                if i.expression is None
            ],
        ),
        (
            "Z",
            [
                Emitted(f"lambda_{c.name}", c.location, f"the multiplier of constraint '{c.name}'")
                for c in spec.constraints
            ],
        ),
        ("Y", _outputs(spec, coordinates)),
    ]
    if spec.first_order_location is not None:
        return [*groups, ("X", coords)]
    for kind, pattern in (("speed", "{}_dot"), ("momentum", "p_{}")):
        derived = [
            Emitted(derived_name(pattern, c.name), c.location, f"the {kind} of '{c.name}'")
            for c in coordinates
        ]
        groups.append(("X", coords + derived))
    if spec.quasi_velocities:
        quasi = [
            Emitted(name, spec.declared_at(name, src.location), f"quasi-velocity '{name}'")
            for name, src in spec.quasi_velocities.items()
        ]
        groups.append(("X", coords + quasi))
    return groups


def _outputs(spec: Spec, coordinates: Sequence[CoordinateName]) -> list[Emitted]:
    result = [
        Emitted(name, spec.declared_at(name, src.location), f"output '{name}'")
        for name, src in spec.outputs.items()
    ]
    result += [
        Emitted(i.reaction, i.location, f"the reaction output of input '{i.name}'")
        for i in spec.inputs
        if i.reaction
    ]
    if spec.first_order_location is not None:
        return result
    result += [
        Emitted("energy", None, "the energy output"),
        Emitted(HAMILTONIAN, None, "the Hamiltonian output of the hamilton form"),
    ]
    if spec.constraints:
        result += [
            Emitted(f"lambda_{c.name}", c.location, f"the multiplier of constraint '{c.name}'")
            for c in spec.constraints
        ]
    return result + _added_outputs(spec, coordinates)


def _added_outputs(spec: Spec, coordinates: Sequence[CoordinateName]) -> list[Emitted]:
    """The outputs the constrained forms add: residuals, positions and reactions k = −Aᵀλ."""
    if not spec.constraints or spec.first_order_location is not None:
        return []
    result = [
        Emitted(f"residual_{c.name}", c.location, f"the residual output of constraint '{c.name}'")
        for c in spec.constraints
    ]
    result += [
        Emitted(f"position_{c.name}", c.location, f"the position output of constraint '{c.name}'")
        for c in spec.constraints
        if c.kind == "holonomic"
    ]
    return result + [
        Emitted(f"k_{c.ident}", c.location, f"the reaction output of coordinate '{c.name}'")
        for c in coordinates
    ]


def _declared(spec: Spec, coordinates: Sequence[CoordinateName]) -> list[Emitted]:
    """Every name the file declares, with the names eomgen derives from them."""
    result = [Emitted(p.name, p.location, f"parameter '{p.name}'") for p in spec.parameters]
    for c in coordinates:
        for pattern, what in (
            ("{}", "coordinate"),
            ("{}_dot", "the speed of"),
            ("{}_ddot", "the acceleration of"),
            ("p_{}", "the momentum of"),
        ):
            text = derived_name(pattern, c.name)
            label = f"coordinate '{c.name}'" if pattern == "{}" else f"{what} '{c.name}'"
            result.append(Emitted(text, c.location, label))
    for i in spec.inputs:
        suffixes = ("", "_dot", "_ddot") if i.expression is not None else ("",)
        result += [Emitted(i.name + s, i.location, f"input '{i.name + s}'") for s in suffixes]
    result += [
        Emitted(name, spec.declared_at(name, src.location), f"quasi-velocity '{name}'")
        for name, src in spec.quasi_velocities.items()
    ]
    return result + [
        Emitted(name, spec.declared_at(name, src.location), f"output '{name}'")
        for name, src in spec.outputs.items()
    ]
