"""Validate located YAML nodes into a `Spec`: every key, type and name is checked here
(the sections are read by eomgen.spec.sections, .body_decls and .checks). The nodes come
from a file, from YAML text, or from a Python mapping (eomgen.spec.pynodes)."""

from __future__ import annotations

import difflib
import hashlib
import os
import stat
from pathlib import Path

from eomgen.errors import Location, SpecError
from eomgen.spec.body_decls import read_bodies, read_vector
from eomgen.spec.checks import read_checks
from eomgen.spec.frame_decls import read_frames, read_points, read_wheels
from eomgen.spec.limits import MAX_FILE_BYTES
from eomgen.spec.pynodes import MAPPING, read_mapping
from eomgen.spec.readers import (
    as_mapping,
    as_scalar,
    check_keys,
    identifier,
    named_sources,
    optional_source,
    output_sources,
    plain_text,
    state_sources,
)
from eomgen.spec.schema import (
    CoordinateDecl,
    Input,
    Parameter,
    Spec,
)
from eomgen.spec.sections import (
    read_analysis,
    read_baumgarte,
    read_constraints,
    read_coordinates,
    read_elimination,
    read_inputs,
    read_parameters,
    read_speeds,
)
from eomgen.spec.yamlnodes import Mapping, Node, read_yaml

STRING = "<string>"  # the `path` of YAML text given as a string, as Python's compile() has it
TOP_KEYS = {
    "name": True,
    "description": False,
    "parameters": False,
    "coordinates": True,
    "inputs": False,
    "lagrangian": False,
    "kinetic": False,
    "potential": False,
    "bodies": False,
    "gravity": False,
    "frames": False,
    "joints": False,
    "points": False,
    "wheels": False,
    "forces": False,
    "outputs": False,
    "quasi_velocities": False,
    "constraints": False,
    "independent_speeds": False,
    "elimination": False,
    "baumgarte": False,
    "checks": False,
    "analysis": False,
    "first_order": False,
}


def load_spec(path: str | Path) -> Spec:
    """Read and validate one system file; raises SpecError with file:line:col on any mistake."""
    shown = _display_path(Path(path))
    try:
        kind = os.stat(path).st_mode
        if not (stat.S_ISREG(kind) or stat.S_ISDIR(kind)):  # a FIFO would block the open
            raise SpecError(
                None,
                f"cannot read '{shown}': not a regular file (a pipe, socket or device)",
                "give the path of a system file saved on disk",
            )
        with open(path, "rb") as handle:
            raw = handle.read(MAX_FILE_BYTES + 1)
    except OSError as exc:
        hint = "give the path of a system file"
        if "\n" in str(path):
            hint += "; for YAML text use eomgen.loads(text)"
        raise SpecError(None, f"cannot read '{shown}': {exc.strerror}", hint) from None
    if len(raw) > MAX_FILE_BYTES:
        raise SpecError(
            Location(shown, 1, 1),
            f"the file is larger than {MAX_FILE_BYTES // 1024} KiB",
            "a system file is a few KiB: describe repeated parts with families and sums",
        )
    try:
        text = raw.decode("utf-8")
    except UnicodeDecodeError as exc:
        before = raw[: exc.start].decode("utf-8")
        line = before.count("\n") + 1
        column = len(before) - (before.rfind("\n") + 1) + 1
        raise SpecError(
            Location(shown, 1, 1),
            f"the file is not UTF-8 text: byte 0x{raw[exc.start]:02X} at line {line}, "
            f"column {column}",
            "save the file as UTF-8",
        ) from None
    root = read_yaml(shown, text)
    return _spec(shown, hashlib.sha256(raw).hexdigest(), as_mapping(root, "the system file"))


def text_spec(text: str) -> Spec:
    """Validate the YAML `text` of a system file; its places are `<string>:line:col`."""
    raw = text.encode("utf-8", "surrogatepass")  # a lone surrogate is refused where it is
    if len(raw) > MAX_FILE_BYTES:
        raise SpecError(
            Location(STRING, 1, 1),
            f"the text is longer than {MAX_FILE_BYTES // 1024} KiB",
            "a system file is a few KiB: describe repeated parts with families and sums",
        )
    root = read_yaml(STRING, text)
    return _spec(STRING, hashlib.sha256(raw).hexdigest(), as_mapping(root, "the system"))


def mapping_spec(value: object) -> Spec:
    """Validate a system given as a Python mapping (see eomgen.spec.pynodes); its places are
    key paths such as `<mapping>:parameters.m`."""
    root, digest = read_mapping(value)
    return _spec(MAPPING, digest, as_mapping(root, "the system"))


def _display_path(path: Path) -> str:
    """The path as generated files record it: relative to the working folder when inside it,
    so `systems/x.yaml` and its absolute spelling give the same bytes."""
    try:
        return path.resolve().relative_to(Path.cwd().resolve()).as_posix()
    except (ValueError, OSError):
        return path.as_posix()


def _spec(path: str, digest: str, top: Mapping) -> Spec:
    check_keys(top, TOP_KEYS, "a system file")
    name = identifier(as_scalar(top.get("name"), "name"))
    _energy_keys(top)
    description = plain_text(top.get("description"), "description")
    parameters = tuple(read_parameters(top.get("parameters")))
    coordinates = tuple(read_coordinates(top))
    inputs = tuple(read_inputs(top.get("inputs")))
    _force_keys(top.get("forces"), coordinates)
    _output_keys(top.get("outputs"), parameters, coordinates, inputs)
    outputs, output_units = output_sources(top.get("outputs"))
    return Spec(
        path=path,
        text_hash=digest,
        name=name.text,
        description=description,
        parameters=parameters,
        coordinates=coordinates,
        inputs=inputs,
        lagrangian=optional_source(top.get("lagrangian"), "lagrangian"),
        kinetic=optional_source(top.get("kinetic"), "kinetic"),
        potential=optional_source(top.get("potential"), "potential"),
        forces=state_sources(top.get("forces"), "forces", "the force on"),
        outputs=outputs,
        output_units=output_units,
        checks=read_checks(top.get("checks")),
        location=top.location,
        name_location=name.location,
        constraints=tuple(read_constraints(top.get("constraints"))),
        quasi_velocities=named_sources(top.get("quasi_velocities"), "quasi_velocities"),
        quasi_location=top.key_location("quasi_velocities")
        if top.get("quasi_velocities")
        else None,
        independent_speeds=read_speeds(top.get("independent_speeds")),
        elimination=read_elimination(top.get("elimination")),
        baumgarte=read_baumgarte(top.get("baumgarte")),
        bodies=tuple(read_bodies(top.get("bodies"))),
        frames=read_frames(top.get("frames"), top.get("joints")),
        points=read_points(top.get("points")),
        wheels=read_wheels(top.get("wheels")),
        gravity=read_vector(top.get("gravity"), "gravity")
        if top.get("gravity") is not None
        else (),
        bodies_location=top.key_location("bodies") if "bodies" in top.entries else None,
        analysis=read_analysis(top.get("analysis")),
        first_order=state_sources(top.get("first_order"), "first_order", "the rate of"),
        name_locations=_key_locations(top, ("outputs", "quasi_velocities")),
        first_order_location=top.key_location("first_order")
        if "first_order" in top.entries
        else None,
    )


def _key_locations(top: Mapping, sections: tuple[str, ...]) -> dict[str, Location]:
    """Where each key of the mappings `sections` is written (outputs and quasi-velocities
    are named by their keys, which is where a clash of their names is reported)."""
    result: dict[str, Location] = {}
    for section in sections:
        node = top.get(section)
        if isinstance(node, Mapping):
            result.update({key: k.text_location for key, (k, _) in node.entries.items()})
    return result


def _energy_keys(top: Mapping) -> None:
    """L is given as `lagrangian`, or as `kinetic` (and `potential`) and/or `bodies`; or the
    file is a first-order system ẋ = f(x, t) (`first_order`), which has none of these."""
    if "first_order" in top.entries:
        mechanical = (
            "lagrangian",
            "kinetic",
            "potential",
            "bodies",
            "gravity",
            "frames",
            "joints",
            "points",
            "wheels",
            "forces",
            "constraints",
            "quasi_velocities",
            "independent_speeds",
            "elimination",
            "baumgarte",
        )
        clash = [key for key in top.entries if key in mechanical]
        if clash:
            raise SpecError(
                top.key_location(clash[0]),
                f"'{clash[0]}' cannot be given beside 'first_order'",
                "a first-order system gives the rates of its coordinates directly",
            )
        return
    has_l = top.get("lagrangian") is not None
    has_tv = top.get("kinetic") is not None or top.get("potential") is not None
    has_bodies = top.get("bodies") is not None
    keys = list(top.entries)
    if has_l and (has_tv or has_bodies):  # point at the later of the two keys
        other = next(key for key in keys if key in ("kinetic", "potential", "bodies"))
        later = max("lagrangian", other, key=keys.index)
        raise SpecError(
            top.key_location(later),
            f"give either 'lagrangian' or '{other}', not both",
            "with 'bodies', write further energy terms in 'kinetic' and 'potential'"
            if other == "bodies"
            else "e.g. kinetic: m/2*q_dot**2 and potential: k/2*q**2",
        )
    if not (has_l or has_tv or has_bodies):
        raise SpecError(
            top.location,
            "give 'lagrangian', 'kinetic' (and optionally 'potential') or 'bodies'",
            "e.g. kinetic: m/2*q_dot**2 and potential: k/2*q**2",
        )
    if top.get("potential") is not None and top.get("kinetic") is None and not has_bodies:
        raise SpecError(
            top.key_location("potential"),
            "'potential' needs a 'kinetic' beside it",
            "L = T - V: give T as 'kinetic', or write L whole as 'lagrangian'",
        )
    for key in ("frames", "joints", "points", "wheels"):
        if key in top.entries and not has_bodies:
            raise SpecError(
                top.key_location(key),
                f"'{key}' carry 'bodies', and this file declares none",
                "attach bodies to the frames (bodies: {B: {frame: F, mass: m, ...}})",
            )
    if top.get("gravity") is not None and not has_bodies:
        raise SpecError(
            top.key_location("gravity"),
            "'gravity' acts on 'bodies', and this file declares none",
            "declare the bodies, or write the gravitational energy in 'potential'",
        )


def _force_keys(node: Node | None, coordinates: tuple[CoordinateDecl, ...]) -> None:
    """Force keys name a declared coordinate (q, or q[i] for a family); ranges are checked later."""
    if not isinstance(node, Mapping):
        return
    decls = {c.name: c for c in coordinates}
    for key, (key_node, _) in node.entries.items():
        base, bracket, _ = key.partition("[")
        base = base.strip()
        if base not in decls:
            names = [c.name if c.first is None else f"{c.name}[i]" for c in coordinates]
            close = difflib.get_close_matches(base, list(decls), n=1)
            hint = f"did you mean '{close[0]}'?" if close else f"coordinates: {', '.join(names)}"
            raise SpecError(key_node.text_location, f"'{key}' in forces is not a coordinate", hint)
        decl = decls[base]
        if decl.first is not None and not bracket:
            raise SpecError(
                key_node.text_location,
                f"'{key}' in forces is an indexed family",
                f"give each element its own force: {base}[{decl.first.text.strip()}]: ...",
            )
        if decl.first is None and bracket:
            raise SpecError(
                key_node.text_location,
                f"'{key}' in forces: '{base}' is not an indexed family",
                f"write '{base}:'",
            )


def _output_keys(
    node: Node | None,
    parameters: tuple[Parameter, ...],
    coordinates: tuple[CoordinateDecl, ...],
    inputs: tuple[Input, ...],
) -> None:
    """An output may not reuse a declared name; checked here, where the key's location is known."""
    if not isinstance(node, Mapping):
        return
    taken = {"t": "the time", "energy": "the energy output"}
    taken |= {p.name: "a parameter" for p in parameters}
    taken |= {i.name: "an input" for i in inputs}
    for i in inputs:
        if i.expression is not None:  # an explicit input also brings u_dot and u_ddot
            taken |= {i.name + d: f"derived from input '{i.name}'" for d in ("_dot", "_ddot")}
    for c in coordinates:
        for pattern in ("{}", "{}_dot", "{}_ddot", "p_{}"):
            taken.setdefault(pattern.format(c.name), f"derived from coordinate '{c.name}'")
    for key, (key_node, _) in node.entries.items():
        if key in taken:
            raise SpecError(
                key_node.text_location,
                f"output '{key}' clashes with a declared name",
                f"'{key}' is {taken[key]}; pick another output name",
            )
