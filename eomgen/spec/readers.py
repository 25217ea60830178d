"""Small typed readers of located YAML nodes: each returns a value or raises a SpecError
that names the node's file:line:col."""

from __future__ import annotations

import difflib
import math
import re

from eomgen.errors import SpecError
from eomgen.spec.schema import (
    Source,
)
from eomgen.spec.yamlnodes import Mapping, Node, Scalar

IDENT = re.compile(r"[A-Za-z][A-Za-z0-9_]*\Z")


def as_mapping(node: Node | None, what: str) -> Mapping:
    if not isinstance(node, Mapping):
        loc = node.location if node is not None else None
        raise SpecError(loc, f"{what} must be a mapping of 'key: value' lines")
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
        raise SpecError(loc, f"'{what}' must be a single value, not a list or mapping")
    return node


def check_keys(node: Mapping, allowed: dict[str, bool], what: str) -> None:
    for key, (key_node, _) in node.entries.items():
        if key not in allowed:
            close = difflib.get_close_matches(key, list(allowed), n=1)
            hint = f"did you mean '{close[0]}'?" if close else f"allowed keys: {', '.join(allowed)}"
            raise SpecError(key_node.location, f"unknown key '{key}' in {what}", hint)
    for key, required in allowed.items():
        if required and key not in node.entries:
            raise SpecError(node.location, f"missing key '{key}' in {what}")


def identifier(node: Scalar) -> Scalar:
    if not IDENT.match(node.text):
        raise SpecError(
            node.text_location,
            f"'{node.text}' is not a valid name",
            "names start with a letter and use letters, digits and '_'",
        )
    return node


def plain_text(node: Node | None, what: str) -> str:
    return "" if node is None else as_scalar(node, what).text


def source(node: Node | None, what: str) -> Source:
    scalar = as_scalar(node, what)
    if scalar.tag.endswith(":bool"):
        raise SpecError(scalar.location, f"'{what}' must be an expression, got '{scalar.text}'")
    return Source(scalar.text, scalar.text_location)


def optional_source(node: Node | None, what: str) -> Source | None:
    return None if node is None else source(node, what)


def number(node: Node | None, what: str) -> float:
    scalar = as_scalar(node, what)
    try:
        value = float(scalar.text)
    except ValueError:
        raise SpecError(
            scalar.location, f"'{what}' must be a number, got '{scalar.text}'"
        ) from None
    if not math.isfinite(value):
        raise SpecError(scalar.location, f"'{what}' must be a finite number, got '{scalar.text}'")
    return value


def whole_number(node: Node | None, what: str) -> int:
    scalar = as_scalar(node, what)
    if not re.fullmatch(r"[0-9]+", scalar.text):
        raise SpecError(scalar.location, f"'{what}' must be a whole number, got '{scalar.text}'")
    return int(scalar.text)


def boolean(node: Node | None, what: str) -> bool:
    scalar = as_scalar(node, what)
    if not scalar.tag.endswith(":bool"):
        raise SpecError(scalar.location, f"'{what}' must be true or false, got '{scalar.text}'")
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
        identifier(key_node)
    return sources(mapping, what)
