"""YAML read into located nodes, so that every later error can name file:line:col.

PyYAML's `compose` keeps the marks of every node; we keep only what the spec
needs: mappings (with the location of each key), sequences and scalars.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import yaml

from eomgen.errors import Location, SpecError


@dataclass(frozen=True)
class Scalar:
    """A YAML scalar: its text, its resolved tag and where its text starts."""

    text: str
    tag: str
    location: Location
    quoted: bool

    @property
    def text_location(self) -> Location:
        """Location of the first character of the scalar's text (inside any quote)."""
        return self.location.shifted(1) if self.quoted else self.location


@dataclass(frozen=True)
class Sequence:
    items: tuple[Node, ...]
    location: Location


@dataclass(frozen=True)
class Mapping:
    entries: dict[str, tuple[Scalar, Node]] = field(default_factory=dict)
    location: Location = Location("?", 1, 1)

    def get(self, key: str) -> Node | None:
        entry = self.entries.get(key)
        return entry[1] if entry else None

    def key_location(self, key: str) -> Location:
        return self.entries[key][0].location


Node = Scalar | Sequence | Mapping


def _location(path: str, mark: yaml.Mark) -> Location:
    return Location(path, mark.line + 1, mark.column + 1)


def _convert(path: str, node: yaml.Node) -> Node:
    loc = _location(path, node.start_mark)
    if isinstance(node, yaml.ScalarNode):
        return Scalar(str(node.value), node.tag, loc, node.style in ("'", '"'))
    if isinstance(node, yaml.SequenceNode):
        return Sequence(tuple(_convert(path, item) for item in node.value), loc)
    if isinstance(node, yaml.MappingNode):
        entries: dict[str, tuple[Scalar, Node]] = {}
        for key_node, value_node in node.value:
            key = _convert(path, key_node)
            if not isinstance(key, Scalar):
                raise SpecError(key.location, "mapping keys must be plain names")
            if key.text in entries:
                first = entries[key.text][0].location
                raise SpecError(
                    key.location,
                    f"duplicate key '{key.text}'",
                    f"it was already given at line {first.line}",
                )
            entries[key.text] = (key, _convert(path, value_node))
        return Mapping(entries, loc)
    raise SpecError(loc, "unsupported YAML node (anchors and tags are not part of the spec)")


def read_yaml(path: str, text: str) -> Node:
    """Parse YAML text into located nodes; syntax errors become SpecErrors."""
    try:
        root = yaml.compose(text, Loader=yaml.SafeLoader)
    except yaml.MarkedYAMLError as exc:
        mark = exc.problem_mark or exc.context_mark
        loc = _location(path, mark) if mark else Location(path, 1, 1)
        raise SpecError(
            loc,
            f"YAML syntax: {exc.problem or exc.context}",
            "check indentation and quote expressions that contain ':' or '#'",
        ) from None
    except yaml.YAMLError as exc:
        raise SpecError(Location(path, 1, 1), f"YAML: {exc}") from None
    if root is None:
        raise SpecError(Location(path, 1, 1), "the file is empty", "start with 'name: mysystem'")
    return _convert(path, root)
