"""YAML read into located nodes, so that every later error can name file:line:col.

PyYAML's composer keeps the marks of every node; we keep only what the spec
needs: mappings (with the location of each key), sequences and scalars, and for a scalar
whose text is folded, escaped or spread over lines, the file position of every character.
"""

from __future__ import annotations

import re
from dataclasses import dataclass, field

import yaml

from eomgen.errors import Location, SpecError
from eomgen.names import short
from eomgen.spec.limits import MAX_DEPTH, MAX_YAML_NODES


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


_LINE = "\r\n\x85\u2028\u2029"  # the line breaks YAML knows
_HEX_DIGITS = {"x": 2, "u": 4, "U": 8}  # after the escapes \x, \u and \U


def _quoted_offsets(raw: str, double: bool) -> list[int]:
    """The index in `raw` (the text after the opening quote) of each character of a quoted
    scalar's value, by PyYAML's folding and escape rules replayed with positions: an escape
    maps to its backslash, a line break folded into a space to the break."""
    out: list[int] = []
    n = len(raw)

    def after_break(j: int) -> int:
        return j + 2 if raw.startswith("\r\n", j) else j + 1

    def blank_lines(j: int) -> int:  # each blank line after a fold is one '\n' of the value
        while True:
            while j < n and raw[j] in " \t":
                j += 1
            if j >= n or raw[j] not in _LINE:
                return j
            out.append(j)
            j = after_break(j)

    quote = '"' if double else "'"
    i = 0
    while i < n:
        ch = raw[i]
        if ch == quote and not (not double and raw.startswith("''", i)):
            break
        if ch == quote or (double and ch == "\\" and raw[i + 1 : i + 2] not in ("", *_LINE)):
            out.append(i)  # '' in single quotes, or an escape such as \t or \x41
            i += 2 + (_HEX_DIGITS.get(raw[i + 1], 0) if ch == "\\" else 0)
        elif double and ch == "\\":  # an escaped line break joins the lines
            i = blank_lines(after_break(i + 1))
        elif ch in " \t" + _LINE:
            j = i
            while j < n and raw[j] in " \t":
                j += 1
            if j < n and raw[j] in _LINE:
                mark = len(out)
                i = blank_lines(after_break(j))
                if raw[j] in "\u2028\u2029":
                    out.insert(mark, j)
                elif len(out) == mark:  # one line break between text folds into a space
                    out.append(j)
            else:
                out.extend(range(i, j))
                i = j
        else:
            out.append(i)
            i += 1
    return out


def _plain_offsets(raw: str, value: str) -> list[int]:
    """The index in `raw` of each character of a plain or block scalar's value: folding and
    indentation only drop or replace blanks, so every other character is the next one of
    `raw` that is not blank."""
    out: list[int] = []
    j, n = 0, len(raw)
    for ch in value:
        if not ch.isspace():
            while j < n and raw[j] != ch and raw[j].isspace():
                j += 1
        out.append(min(j, n))
        if j < n and (not ch.isspace() or raw[j].isspace()):
            j += 1
    return out


def _text_start(path: str, text: str, node: yaml.ScalarNode) -> Location | None:
    """A TextLocation for a scalar whose value is not its source text on one line, else None."""
    value, style = str(node.value), node.style
    start, end = node.start_mark, node.end_mark
    raw_start = start.index + (1 if style in ("'", '"') else 0)
    if style in ("|", ">"):  # the text starts on the line after the block indicator
        found = [b for b in (text.find(c, start.index, end.index) for c in _LINE) if b >= 0]
        first = min(found, default=end.index)
        raw_start = first + (2 if text.startswith("\r\n", first) else 1) if found else first
    raw = text[raw_start : end.index]
    if (style is None and value == raw) or (style in ("'", '"') and value == raw[:-1]):
        return None  # one line, written as is: text_location's arithmetic is exact
    offsets = _quoted_offsets(raw, style == '"') if style in ("'", '"') else []
    if len(offsets) != len(value):
        offsets = _plain_offsets(raw, value)
    if not offsets:
        return None
    line, column, index = start.line + 1, start.column + 1, start.index
    where: list[tuple[int, int]] = []  # (line, column) of every character of `raw`, and past it
    while index < end.index:
        if index >= raw_start:
            where.append((line, column))
        ch = text[index]
        index += 1
        if ch in _LINE and not (ch == "\r" and text[index : index + 1] == "\n"):
            line, column = line + 1, 1
        elif ch != "\ufeff":
            column += 1
    where.append((line, column))
    positions = tuple(where[min(k, len(where) - 1)] for k in offsets)
    return TextLocation(path, *positions[0], positions=positions)


def _without_properties(path: str, text: str, node: yaml.Node) -> yaml.Node:
    """The node with its start moved past an anchor (&a) written before it, so that
    locations count from its own text. A tag (!!str, !custom) is refused: system files have
    no use for one, and PyYAML's safe composer would ignore it silently."""
    mark = node.start_mark
    index, line, column = mark.index, mark.line, mark.column
    while index < node.end_mark.index and text[index] in "&!":
        first, first_column = index, column
        while index < len(text) and not text[index].isspace() and text[index] not in "[{":
            index, column = index + 1, column + 1
        if text[first] == "!":
            tag = text[first:index]
            raise SpecError(
                Location(path, line + 1, first_column + 1),
                f"YAML tag '{short(tag)}': tags are not used in system files",
                "remove the tag; quote a value that is meant as text",
            )
        while index < node.end_mark.index and text[index] in " \t\r\n":
            if text[index] == "\n":
                line, column = line + 1, -1
            index, column = index + 1, column + 1
    if index == mark.index or not isinstance(node, yaml.ScalarNode):
        return node
    moved = yaml.Mark(mark.name, index, line, column, mark.buffer, mark.pointer)
    return yaml.ScalarNode(node.tag, node.value, moved, node.end_mark, node.style)


class _Loader(yaml.SafeLoader):
    """PyYAML's safe composer, bounding what aliases expand to and how deep nodes nest.

    Anchors and aliases are allowed (`initial: *steady` repeats a run's initial state), but
    the tree they stand for is counted as if written out: at most MAX_YAML_NODES nodes and
    MAX_DEPTH levels, so that a few hundred bytes of nested aliases cannot expand to 10⁹."""

    def __init__(self, text: str, path: str) -> None:
        super().__init__(text)
        self.path = path
        self.depth = 0
        self.nodes = 0
        self.sizes: dict[int, tuple[int, int]] = {}  # id(node) -> (nodes, height), expanded

    def compose_node(self, parent: yaml.Node | None, index: yaml.Node | int | None) -> yaml.Node:
        event = self.peek_event()  # type: ignore[no-untyped-call]
        mark = event.start_mark
        nested = isinstance(event, (yaml.SequenceStartEvent, yaml.MappingStartEvent))
        if nested:
            self.enter(1, mark)
        node = super().compose_node(parent, index)
        assert node is not None  # PyYAML composes a node or raises (older stubs said None)
        if isinstance(event, yaml.AliasEvent):
            if id(node) not in self.sizes:
                raise SpecError(
                    _location(self.path, mark),
                    f"alias '*{event.anchor}' is inside the node it names",
                    "a YAML alias repeats a finished node; this one would repeat forever",
                )
            size, height = self.sizes[id(node)]
            self.enter(height, mark)
            self.depth -= height
            self.count(size, mark)
            return node
        children: list[yaml.Node] = []
        if isinstance(node, yaml.SequenceNode):
            children = list(node.value)
        elif isinstance(node, yaml.MappingNode):
            children = [part for pair in node.value for part in pair]
        sizes = [self.sizes[id(c)] for c in children]
        self.sizes[id(node)] = (
            1 + sum(s for s, _ in sizes),
            int(nested) + max((h for _, h in sizes), default=0),
        )
        self.count(1, mark)
        if nested:
            self.depth -= 1
        return node

    def enter(self, levels: int, mark: yaml.Mark) -> None:
        self.depth += levels
        if self.depth > MAX_DEPTH:
            raise SpecError(
                _location(self.path, mark),
                f"mappings and lists are nested more than {MAX_DEPTH} levels deep",
                "a system file needs a few levels; check the brackets and the aliases",
            )

    def count(self, nodes: int, mark: yaml.Mark) -> None:
        self.nodes += nodes
        if self.nodes > MAX_YAML_NODES:
            raise SpecError(
                _location(self.path, mark),
                f"the file has more than {MAX_YAML_NODES} YAML values, aliases expanded",
                "a system file needs far fewer; an alias of an alias multiplies its size",
            )


def _convert(path: str, node: yaml.Node, text: str, done: dict[int, Node]) -> Node:
    """The located Node of a YAML node; `done` keeps the nodes converted already, so that
    the targets of aliases are converted once."""
    if id(node) in done:
        return done[id(node)]
    identity = id(node)  # of the composed node, which aliases share
    node = _without_properties(path, text, node)
    loc = _location(path, node.start_mark)
    result: Node
    if isinstance(node, yaml.ScalarNode):
        start = _text_start(path, text, node)
        result = Scalar(str(node.value), node.tag, loc, node.style in ("'", '"'), start)
    elif isinstance(node, yaml.SequenceNode):
        result = Sequence(tuple(_convert(path, item, text, done) for item in node.value), loc)
    else:
        entries: dict[str, tuple[Scalar, Node]] = {}
        for key_node, value_node in node.value:
            key = _convert(path, key_node, text, done)
            if not isinstance(key, Scalar):
                raise SpecError(
                    key.location,
                    "mapping keys must be plain names",
                    "a key is a name or an expression, not a list or mapping",
                )
            if key.text in entries:
                first = entries[key.text][0].location
                raise SpecError(
                    key.location,
                    f"duplicate key '{key.text}'",
                    f"it was already given at line {first.line}",
                )
            entries[key.text] = (key, _convert(path, value_node, text, done))
        result = Mapping(entries, loc)
    done[identity] = result
    return result


BOM = re.compile("\ufeff")  # allowed as the file's first character only
DUPLICATE_ANCHOR = re.compile(r"found duplicate anchor '?([^';]*)'?;")
NOT_PRINTABLE = re.compile(
    "[^\x09\x0a\x0d\x20-\x7e\x85\xa0-\ud7ff\ue000-\ufffd\U00010000-\U0010ffff]"
)  # what YAML 1.1 allows in a stream


def _refuse_unprintable(path: str, text: str) -> None:
    """A control character (NUL, form feed, DEL, C1), a lone surrogate or a byte-order mark
    after the first character is refused where it is; the YAML reader would only name its
    offset, or read the mark as part of a key that then looks right but is unknown."""
    found = NOT_PRINTABLE.search(text) or BOM.search(text, 1)
    if found is None:
        return
    before = text[: found.start()]
    line = before.count("\n") + 1
    column = found.start() - (before.rfind("\n") + 1) + 1
    code = ord(found.group())
    hint = "remove it; inside double quotes a character can be written as an escape such as \\t"
    if code == 0:
        hint = "a file with NUL bytes is not text: if it is UTF-16, save it as UTF-8"
    what = f"the control character U+{code:04X}"
    if code == 0xFEFF:
        what = "a byte-order mark (U+FEFF) after its start"
        hint = "remove it: an editor or a concatenation of files put it there"
    raise SpecError(Location(path, line, column), f"the file contains {what}", hint)


def read_yaml(path: str, text: str) -> Node:
    """Parse YAML text into located nodes; syntax errors become SpecErrors."""
    _refuse_unprintable(path, text)
    loader = _Loader(text, path)
    try:
        root = loader.get_single_node()
    except yaml.MarkedYAMLError as exc:
        mark = exc.problem_mark or exc.context_mark
        loc = _location(path, mark) if mark else Location(path, 1, 1)
        said = exc.problem or exc.context or "unreadable"
        hint = "check indentation and quote expressions that contain ':' or '#'"
        if exc.context and exc.problem and exc.context_mark:
            said = f"{exc.context} (line {exc.context_mark.line + 1}), {exc.problem}"
        anchor = DUPLICATE_ANCHOR.match(exc.context or "")
        if anchor and exc.context_mark:
            said = (
                f"the anchor '{anchor.group(1)}' is defined twice "
                f"(first at line {exc.context_mark.line + 1})"
            )
            hint = "rename one of the anchors, and the aliases (*name) meant for it"
        raise SpecError(loc, f"YAML syntax: {said}", hint) from None
    except yaml.YAMLError as exc:
        raise SpecError(
            Location(path, 1, 1), f"YAML: {exc}", "the file must be one YAML document"
        ) from None
    finally:
        loader.dispose()
    if root is None:
        raise SpecError(Location(path, 1, 1), "the file is empty", "start with 'name: mysystem'")
    return _convert(path, root, text, {})
