"""YAML read into located nodes, so that every later error can name file:line:col.

PyYAML's `compose` keeps the marks of every node; we keep only what the spec
needs: mappings (with the location of each key), sequences and scalars.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import yaml

from eomgen.errors import Location, SpecError


@dataclass(frozen=True, eq=False)
class TextLocation(Location):
    """The start of a scalar whose text does not sit on one line as written.

    Block scalars (`|`, `>`), plain scalars continued on further lines and quoted
    scalars with escapes or line breaks: `positions[i]` is the (line, column) in
    the file of character i of the scalar's value, so `shifted(i)` lands on the
    character itself rather than further along the first line. It compares and
    hashes as the plain Location it starts at.
    """

    positions: tuple[tuple[int, int], ...] = field(default=(), repr=False)

    def shifted(self, columns: int) -> Location:
        if not self.positions or columns < 0:
            return Location(self.path, self.line, self.column + columns)
        if columns < len(self.positions):
            return Location(self.path, *self.positions[columns])
        line, column = self.positions[-1]
        return Location(self.path, line, column + columns - len(self.positions) + 1)

    def __eq__(self, other: object) -> bool:
        if not isinstance(other, Location):
            return NotImplemented
        return (self.path, self.line, self.column) == (other.path, other.line, other.column)

    def __hash__(self) -> int:
        return hash((self.path, self.line, self.column))


@dataclass(frozen=True)
class Scalar:
    """A YAML scalar: its text, its resolved tag and where its text starts."""

    text: str
    tag: str
    location: Location
    quoted: bool
    start: Location | None = (
        None  # where the text starts, when it is not at `location` (+1 if quoted)
    )

    @property
    def text_location(self) -> Location:
        """Location of the first character of the scalar's text (inside any quote)."""
        if self.start is not None:
            return self.start
        return self.location.shifted(1) if self.quoted else self.location


@dataclass(frozen=True)
class Sequence:
    items: tuple[Node, ...]
    location: Location


@dataclass(frozen=True)
class Mapping:
    entries: dict[str, tuple[Scalar, Node]]
    location: Location

    def get(self, key: str) -> Node | None:
        entry = self.entries.get(key)
        return entry[1] if entry else None

    def key_location(self, key: str) -> Location:
        return self.entries[key][0].location


Node = Scalar | Sequence | Mapping


def _location(path: str, mark: yaml.Mark) -> Location:
    return Location(path, mark.line + 1, mark.column + 1)


_BREAKS = "\n\x85\u2028\u2029"


def _text_start(path: str, text: str, node: yaml.ScalarNode) -> Location | None:
    """A TextLocation for a scalar whose value is not its source text on one line, else None.

    The value's characters are matched in order against the source between the
    node's marks (folding, indentation and escapes only drop or replace characters).
    """
    value, style = str(node.value), node.style
    start, end = node.start_mark, node.end_mark
    raw_start = start.index + (1 if style in ("'", '"') else 0)
    if style in ("|", ">"):  # the text starts on the line after the block indicator
        breaks = [text.find(b, start.index, end.index) for b in _BREAKS]
        found = [b for b in breaks if b >= 0]
        raw_start = min(found) + 1 if found else end.index
    raw = text[raw_start : end.index]
    if (style is None and value == raw) or (style in ("'", '"') and value == raw[:-1]):
        return None  # one line, written as is: text_location's arithmetic is exact

    line, column, index = start.line + 1, start.column + 1, start.index
    where: list[tuple[int, int]] = []  # (line, column) of every character of `raw`
    while index < end.index:
        if index >= raw_start:
            where.append((line, column))
        ch = text[index]
        index += 1
        if ch in _BREAKS or (ch == "\r" and text[index : index + 1] != "\n"):
            line, column = line + 1, 1
        elif ch != "\ufeff":
            column += 1
    where.append((line, column))
    positions: list[tuple[int, int]] = []
    j = 0
    for ch in value:
        if ch.isspace():
            positions.append(where[j])
            if j < len(raw) and raw[j].isspace():
                j += 1
            continue
        k = raw.find(ch, j)
        if k < 0:  # an escape produced a character not written in the file
            positions.append(where[j])
            continue
        positions.append(where[k])
        j = k + 1
    if not positions:
        return None
    return TextLocation(path, *positions[0], positions=tuple(positions))


def _convert(path: str, node: yaml.Node, text: str = "") -> Node:
    loc = _location(path, node.start_mark)
    if isinstance(node, yaml.ScalarNode):
        start = _text_start(path, text, node) if text else None
        return Scalar(str(node.value), node.tag, loc, node.style in ("'", '"'), start)
    if isinstance(node, yaml.SequenceNode):
        return Sequence(tuple(_convert(path, item, text) for item in node.value), loc)
    if isinstance(node, yaml.MappingNode):
        entries: dict[str, tuple[Scalar, Node]] = {}
        for key_node, value_node in node.value:
            key = _convert(path, key_node, text)
            if not isinstance(key, Scalar):
                raise SpecError(key.location, "mapping keys must be plain names")
            if key.text in entries:
                first = entries[key.text][0].location
                raise SpecError(
                    key.location,
                    f"duplicate key '{key.text}'",
                    f"it was already given at line {first.line}",
                )
            entries[key.text] = (key, _convert(path, value_node, text))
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
    return _convert(path, root, text)
