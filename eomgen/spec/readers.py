"""Small typed readers of located YAML nodes: each returns a value or raises a SpecError
that names the node's file:line:col."""

from __future__ import annotations

import difflib
import math
import re

from eomgen.errors import SpecError
from eomgen.names import identifier_problem, short
from eomgen.spec.schema import Source
from eomgen.spec.scope import RESERVED
from eomgen.spec.yamlnodes import Mapping, Node, Scalar

MAX_WHOLE_DIGITS = 18  # a whole number field such as `samples` (its limit is far lower)


def as_mapping(node: Node | None, what: str) -> Mapping:
    if not isinstance(node, Mapping):
        loc = node.location if node is not None else None
        raise SpecError(
            loc,
            f"{what} must be a mapping of 'key: value' lines",
            "write one 'key: value' per line, or {key: value, ...}",
        )
    return node


def as_scalar(node: Node | None, what: str) -> Scalar:
    if isinstance(node, Scalar) and node.tag.endswith(":null"):
        raise SpecError(
            node.location,
            f"'{what}' has no value",
            f"write a value after '{what.rpartition('.')[2]}:'",
        )
    if not isinstance(node, Scalar):
        loc = node.location if node is not None else None
        raise SpecError(
            loc,
            f"'{what}' must be a single value, not a list or mapping",
            "quote a value that starts with '[' or '{'",
        )
    return node


def check_keys(node: Mapping, allowed: dict[str, bool], what: str) -> None:
    for key, (key_node, _) in node.entries.items():
        if key not in allowed:
            close = difflib.get_close_matches(key, list(allowed), n=1) if len(key) < 100 else []
            hint = f"did you mean '{close[0]}'?" if close else f"allowed keys: {', '.join(allowed)}"
            raise SpecError(key_node.location, f"unknown key '{short(key)}' in {what}", hint)
    for key, required in allowed.items():
        if required and key not in node.entries:
            raise SpecError(
                node.location,
                f"missing key '{key}' in {what}",
                f"add '{key}: ...'; keys: {', '.join(allowed)}",
            )


def identifier(node: Scalar) -> Scalar:
    """A declared name: ASCII, not a Python keyword, at most MAX_NAME_LENGTH characters."""
    problem = identifier_problem(node.text)
    if problem:
        offset, message, hint = problem
        raise SpecError(node.text_location.shifted(offset), message, hint)
    return node


def usable_name(node: Scalar) -> Scalar:
    """An identifier that expressions can use: not `t`, `pi`, `energy`, `sum` or a function
    (an output named `pi` would mean the output in checks and the number elsewhere)."""
    identifier(node)
    if node.text in RESERVED:
        raise SpecError(
            node.text_location,
            f"'{node.text}' is reserved",
            f"reserved names: {', '.join(sorted(RESERVED))}",
        )
    return node


def plain_text(node: Node | None, what: str) -> str:
    return "" if node is None else as_scalar(node, what).text


def source(node: Node | None, what: str) -> Source:
    scalar = as_scalar(node, what)
    if scalar.tag.endswith(":bool"):
        raise SpecError(
            scalar.location,
            f"'{what}' must be an expression, got '{scalar.text}'",
            "YAML reads yes/no/true/false/on/off as booleans: write a number or expression",
        )
    return Source(scalar.text, scalar.text_location)


def optional_source(node: Node | None, what: str) -> Source | None:
    return None if node is None else source(node, what)


def number(node: Node | None, what: str, minimum: float | None = None) -> float:
    """A plain finite number (not an expression), at least `minimum` if given."""
    scalar = as_scalar(node, what)
    try:
        value = float(scalar.text)
    except ValueError:
        raise SpecError(
            scalar.location,
            f"'{what}' must be a number, got '{short(scalar.text)}'",
            "tolerances, times and windows are plain numbers such as 1e-8, not expressions",
        ) from None
    if not math.isfinite(value):
        raise SpecError(
            scalar.location,
            f"'{what}' must be a finite number, got '{short(scalar.text)}'",
            "write a number such as 1e-8",
        )
    if minimum is not None and value < minimum:
        raise SpecError(
            scalar.location,
            f"'{what}' must be at least {minimum:g}, got '{short(scalar.text)}'",
            "a tolerance is an absolute error: 0 or more",
        )
    return value


def whole_number(node: Node | None, what: str, minimum: int, maximum: int) -> int:
    """A whole number written in digits, within [minimum, maximum]."""
    scalar = as_scalar(node, what)
    text = scalar.text
    if not re.fullmatch(r"[0-9]+", text):
        raise SpecError(
            scalar.location,
            f"'{what}' must be a whole number, got '{short(text)}'",
            "write digits only, e.g. 201",
        )
    value = int(text) if len(text.lstrip("0")) <= MAX_WHOLE_DIGITS else maximum + 1
    if not minimum <= value <= maximum:
        raise SpecError(
            scalar.location,
            f"'{what}' must be between {minimum} and {maximum}, got {short(text)}",
            "see 'Limits' in docs/spec.md",
        )
    return value


def boolean(node: Node | None, what: str) -> bool:
    scalar = as_scalar(node, what)
    if not scalar.tag.endswith(":bool"):
        raise SpecError(
            scalar.location,
            f"'{what}' must be true or false, got '{short(scalar.text)}'",
            "write true or false",
        )
    return scalar.text.lower() in ("true", "yes", "on")


def sources(node: Node | None, what: str) -> dict[str, Source]:
    if node is None:
        return {}
    mapping = as_mapping(node, f"'{what}'")
    return {key: source(value, f"{what}.{key}") for key, (_, value) in mapping.entries.items()}


def named_sources(node: Node | None, what: str) -> dict[str, Source]:
    if node is None:
        return {}
    mapping = as_mapping(node, f"'{what}'")
    for key_node, _ in mapping.entries.values():
        usable_name(key_node)
    return sources(mapping, what)


def output_sources(node: Node | None) -> tuple[dict[str, Source], dict[str, str]]:
    """`outputs`: each `name: expression`, or `name: {value: expression, units: TEXT}`; the
    expressions, and the units of those that state them."""
    if node is None:
        return {}, {}
    mapping = as_mapping(node, "'outputs'")
    expressions: dict[str, Source] = {}
    units: dict[str, str] = {}
    for key, (key_node, value) in mapping.entries.items():
        usable_name(key_node)
        where = f"outputs.{key}"
        if isinstance(value, Mapping):
            check_keys(value, {"value": True, "units": False}, where)
            expressions[key] = source(value.get("value"), f"{where}.value")
            if value.get("units") is not None:
                units[key] = one_line(value.get("units"), f"{where}.units")
        else:
            expressions[key] = source(value, where)
    return expressions, units


def one_line(node: Node | None, what: str) -> str:
    """Text such as units: one non-empty line, stripped."""
    scalar = as_scalar(node, what)
    text = scalar.text.strip()
    if len(text.splitlines()) != 1:
        raise SpecError(
            scalar.location,
            f"'{what}' must be one line of text, got {short(scalar.text)!r}",
            "e.g. units: m, units: rad or units: kg m^2",
        )
    return text


def state_sources(node: Node | None, what: str, each: str) -> dict[str, Source]:
    """A mapping keyed by coordinate or state names (`x`, `"q[1]"`), which eomgen reads
    without spaces: two keys that differ only in spaces name the same one, and the second
    is refused at its value. `each` names one entry, e.g. "the force on"."""
    result = sources(node, what)
    seen: dict[str, Source] = {}
    for key, src in result.items():
        name = key.replace(" ", "")
        if name in seen:
            raise SpecError(
                src.location,
                f"{each} '{short(name)}' is given twice",
                f"it was already given at {seen[name].location.brief()}; "
                "spaces in a key do not make it another name",
            )
        seen[name] = src
    return result
