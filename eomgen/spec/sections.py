"""The sections of a system file that declare names: parameters, coordinates, inputs,
constraints and their companions."""

from __future__ import annotations

from eomgen.errors import SpecError
from eomgen.names import identifier_problem, short
from eomgen.spec.limits import MAX_CONSTRAINTS
from eomgen.spec.readers import (
    as_mapping,
    as_scalar,
    boolean,
    check_keys,
    identifier,
    named_sources,
    optional_source,
    plain_text,
    source,
    state_sources,
    usable_name,
)
from eomgen.spec.schema import (
    AnalysisDecl,
    Baumgarte,
    ConstraintDecl,
    CoordinateDecl,
    Input,
    Parameter,
    Source,
)
from eomgen.spec.yamlnodes import Mapping, Node, Scalar, Sequence

CONSTRAINT_KINDS = ("holonomic", "nonholonomic", "quasi")


def read_parameters(node: Node | None) -> list[Parameter]:
    if node is None:
        return []
    result = []
    for key, (key_node, value) in as_mapping(node, "'parameters'").entries.items():
        identifier(key_node)
        where = f"parameters.{key}"
        if isinstance(value, Mapping):
            check_keys(
                value,
                {"value": True, "integer": False, "units": False, "description": False},
                where,
            )
            result.append(
                Parameter(
                    key,
                    source(value.get("value"), f"{where}.value"),
                    boolean(value.get("integer"), f"{where}.integer")
                    if value.get("integer")
                    else False,
                    plain_text(value.get("units"), f"{where}.units"),
                    plain_text(value.get("description"), f"{where}.description"),
                    key_node.location,
                )
            )
        else:
            result.append(Parameter(key, source(value, where), False, "", "", key_node.location))
    return result


def read_coordinates(top: Mapping) -> list[CoordinateDecl]:
    """`coordinates`: a list whose items are a name, a family `q[1..n]`, or either of them
    with its units as a one-entry mapping, `psi: {units: rad}` (docs/spec.md)."""
    node = top.get("coordinates")
    if not isinstance(node, Sequence) or not node.items:
        loc = node.location if node is not None else top.location
        raise SpecError(
            loc, "'coordinates' must be a non-empty list", "e.g. coordinates: [r, theta]"
        )
    result = []
    for item in node.items:
        if isinstance(item, Mapping):
            scalar, units = _with_units(item)
        else:
            scalar, units = as_scalar(item, "coordinates"), ""
        family = family_key(scalar.text)
        loc = scalar.text_location
        if family:
            (name, at), (first, first_at), (last, last_at) = family
            problem = identifier_problem(name)
            if problem:
                offset, message, hint = problem
                raise SpecError(loc.shifted(at + offset), message, hint)
            bounds = (Source(first, loc.shifted(first_at)), Source(last, loc.shifted(last_at)))
            result.append(CoordinateDecl(name, *bounds, loc.shifted(at), units))
        else:
            identifier(scalar)
            result.append(CoordinateDecl(scalar.text, None, None, loc, units))
    return result


def _with_units(item: Mapping) -> tuple[Scalar, str]:
    """One `name: {units: TEXT}` item of `coordinates`: the name's node and the units, one
    line of text such as `m`, `rad` or `kg m^2`."""
    if len(item.entries) != 1:
        raise SpecError(
            item.location,
            "an item of 'coordinates' with units names one coordinate",
            "write one item per coordinate: coordinates: [x, {psi: {units: rad}}]",
        )
    ((key, (key_node, value)),) = item.entries.items()
    where = f"coordinates.{short(key)}"
    if not isinstance(value, Mapping):
        raise SpecError(
            value.location,
            f"'{where}' must be a mapping {{units: ...}}",
            f"write {short(key)}: {{units: rad}}, or the bare name without a colon",
        )
    check_keys(value, {"units": True}, where)
    units = as_scalar(value.get("units"), f"{where}.units")
    text = units.text.strip()
    if len(text.splitlines()) != 1:  # empty, or broken over lines
        raise SpecError(
            units.location,
            f"the units of coordinate '{short(key)}' must be one line of text, "
            f"got {short(units.text)!r}",
            "e.g. units: m, units: rad or units: kg m^2",
        )
    return key_node, text


def family_key(text: str) -> tuple[tuple[str, int], ...] | None:
    """`q[1..n]` as ((name, offset), (first, offset), (last, offset)); None if `text` is not
    written as a family (read without a regular expression, which could take quadratic time)."""
    body = text.rstrip()
    opening = body.find("[")
    if opening < 0 or not body.endswith("]"):
        return None
    dots = body.find("..", opening)
    if dots < 0 or dots > len(body) - 2:
        return None
    name = body[:opening].strip()
    if not name or dots == opening + 1 or dots + 2 == len(body) - 1:
        return None
    at = len(body[:opening]) - len(body[:opening].lstrip())
    return (name, at), (body[opening + 1 : dots], opening + 1), (body[dots + 2 : -1], dots + 2)


def read_inputs(node: Node | None) -> list[Input]:
    if node is None:
        return []
    result = []
    for key, (key_node, value) in as_mapping(node, "'inputs'").entries.items():
        identifier(key_node)
        where = f"inputs.{key}"
        if isinstance(value, Mapping):
            check_keys(value, {"expression": False, "channel": False, "reaction": False}, where)
            channel = value.get("channel") is not None and boolean(
                value.get("channel"), f"{where}.channel"
            )
            expression = optional_source(value.get("expression"), f"{where}.expression")
            if channel == (expression is not None):
                raise SpecError(
                    value.location,
                    f"input '{key}' needs exactly one of 'expression' or 'channel: true'",
                    "an explicit input is a function of t; a channel is passed at run time in u[]",
                )
            reaction = None
            if value.get("reaction") is not None:
                if channel:
                    raise SpecError(
                        value.key_location("reaction"),
                        "only explicit inputs have a reaction",
                        "a channel's force is what the caller passes: remove 'reaction'",
                    )
                reaction = usable_name(as_scalar(value.get("reaction"), f"{where}.reaction")).text
            result.append(Input(key, expression, reaction, key_node.location))
        else:
            result.append(Input(key, source(value, where), None, key_node.location))
    return result


def read_constraints(node: Node | None) -> list[ConstraintDecl]:
    if node is None:
        return []
    result: list[ConstraintDecl] = []
    for key, (key_node, value) in as_mapping(node, "'constraints'").entries.items():
        identifier(key_node)
        if len(result) == MAX_CONSTRAINTS:
            raise SpecError(
                key_node.location,
                f"more than {MAX_CONSTRAINTS} constraints",
                f"a system has at most {MAX_CONSTRAINTS} constraints",
            )
        where = f"constraints.{key}"
        cm = as_mapping(value, f"'{where}'")
        check_keys(cm, dict.fromkeys(CONSTRAINT_KINDS, False), where)
        given = [k for k in CONSTRAINT_KINDS if k in cm.entries]
        if len(given) != 1:
            raise SpecError(
                cm.location,
                f"constraint '{key}' needs exactly one of {', '.join(CONSTRAINT_KINDS)}",
                "holonomic: f(q, t) = 0; nonholonomic: an expression linear in the speeds; "
                "quasi: the name of a quasi-velocity that is zero",
            )
        kind = given[0]
        if kind == "quasi":
            quasi = identifier(as_scalar(cm.get("quasi"), f"{where}.quasi")).text
            result.append(ConstraintDecl(key, kind, None, quasi, key_node.location))
        else:
            expr = source(cm.get(kind), f"{where}.{kind}")
            result.append(ConstraintDecl(key, kind, expr, None, key_node.location))
    return result


def read_speeds(node: Node | None) -> tuple[Source, ...]:
    if node is None:
        return ()
    if not isinstance(node, Sequence) or not node.items:
        raise SpecError(
            node.location,
            "'independent_speeds' must be a non-empty list of speeds",
            "e.g. independent_speeds: [x_dot, y_dot]",
        )
    items = [as_scalar(item, "independent_speeds") for item in node.items]
    return tuple(Source(item.text, item.text_location) for item in items)


ELIMINATIONS = ("symbolic", "numeric")


def read_elimination(node: Node | None) -> Source | None:
    """`elimination: symbolic | numeric`: how the minimal form eliminates dependent speeds."""
    if node is None:
        return None
    value = as_scalar(node, "elimination")
    if value.text not in ELIMINATIONS:
        raise SpecError(
            value.text_location,
            f"'elimination' must be one of {', '.join(ELIMINATIONS)}, not '{short(value.text)}'",
            "numeric solves the constraints for the dependent speeds in the emitted code; "
            "symbolic (the default) eliminates them in closed form",
        )
    return Source(value.text, value.text_location)


def read_baumgarte(node: Node | None) -> Baumgarte | None:
    if node is None:
        return None
    bm = as_mapping(node, "'baumgarte'")
    check_keys(bm, {"alpha": True, "beta": True}, "'baumgarte'")
    alpha, beta = (source(bm.get(k), f"baumgarte.{k}") for k in ("alpha", "beta"))
    return Baumgarte(alpha, beta, bm.location)


def read_analysis(node: Node | None) -> AnalysisDecl:
    """`analysis: {integrals: {name: F}, involution: {coordinate: phi}}`; names are checked
    against the coordinates when the analysis builds them (eomgen.analysis)."""
    if node is None:
        return AnalysisDecl()
    am = as_mapping(node, "'analysis'")
    check_keys(am, {"integrals": False, "involution": False}, "'analysis'")
    return AnalysisDecl(
        named_sources(am.get("integrals"), "analysis.integrals"),
        state_sources(am.get("involution"), "analysis.involution", "the image of"),
        am.location,
    )
