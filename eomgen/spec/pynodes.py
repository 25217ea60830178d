"""A Python mapping (as yaml.safe_load or json.loads give, or as written in Python) read into
the located nodes of eomgen.spec.yamlnodes, so that it is validated exactly as a file is.

A mapping has no lines: a place in it is the path of keys and list indices that leads there,
shown as `<mapping>:checks.runs[0].t_end`, and for a character inside a string as
`<mapping>:kinetic:7` (the 7th character of the string). The same limits hold as for a file:
at most MAX_DEPTH levels, MAX_YAML_NODES values (a part referred to twice counts twice) and
MAX_FILE_BYTES of text in its keys, strings and numbers. Only what YAML itself produces is
read: mappings (dicts) with string keys, lists (or tuples), strings, ints, finite floats,
booleans and None; anything else, and a container that contains itself, is refused where it is.
"""

from __future__ import annotations

import dataclasses
import hashlib
import math
import re
from collections.abc import Mapping as AnyMapping
from dataclasses import dataclass

from eomgen.errors import Location, SpecError
from eomgen.names import short
from eomgen.spec.limits import MAX_DEPTH, MAX_FILE_BYTES, MAX_NUMBER_DIGITS, MAX_YAML_NODES
from eomgen.spec.yamlnodes import BOM, NOT_PRINTABLE, Mapping, Node, Scalar, Sequence

MAPPING = "<mapping>"  # the `path` of every place in a mapping
TAG = "tag:yaml.org,2002:"  # the tags YAML's resolver gives the same values
NAME = re.compile(r"[A-Za-z_][A-Za-z0-9_]*")
MAX_INT_BITS = 4 * MAX_NUMBER_DIGITS  # beyond this an int is refused before it is printed


@dataclass(frozen=True)
class KeyPath(Location):
    """A place in a mapping: `keys` leads to a value, `column` > 1 points at a character of a
    string. `line` numbers the values in the order they are read, so that places in one
    mapping sort as they would in a file."""

    keys: str = ""

    def shifted(self, columns: int) -> Location:
        return dataclasses.replace(self, column=self.column + columns)

    def brief(self) -> str:
        return self.keys or "the top level"

    def __str__(self) -> str:
        where = f"{self.path}:{self.keys}" if self.keys else self.path
        return where if self.column == 1 else f"{where}:{self.column}"


def _step(keys: str, key: str | int) -> str:
    """The key path one step further: `.name`, `['q[1]']` for a key that is not a name, `[0]`."""
    if isinstance(key, int):
        return f"{keys}[{key}]"
    if NAME.fullmatch(key):
        return f"{keys}.{key}" if keys else key
    return f"{keys}[{short(repr(key))}]"


def _described(value: object, other: str = "a value of type {}") -> str:
    """A value that is not text, as a message shows it: itself if it is short, else its type
    put into `other`."""
    if (
        value is None
        or type(value) in (bool, float)
        or (type(value) is int and value.bit_length() < 64)
    ):
        return repr(value)
    return other.format(type(value).__name__)


class _Reader:
    """One reading of a mapping: the count of its values and text against the limits, the
    containers being read (to find a cycle), and a digest of what was read."""

    def __init__(self) -> None:
        self.nodes = 0
        self.size = 0
        self.open: set[int] = set()
        self.digest = hashlib.sha256()

    def place(self, keys: str) -> KeyPath:
        self.nodes += 1
        where = KeyPath(MAPPING, self.nodes, 1, keys)
        if self.nodes > MAX_YAML_NODES:
            raise SpecError(
                where,
                f"the mapping has more than {MAX_YAML_NODES} values (keys, list items, strings "
                "and numbers), a part referred to twice counted twice",
                "a system needs far fewer; describe repeated parts with families and sums",
            )
        return where

    def scalar(self, text: str, kind: str, where: KeyPath) -> Scalar:
        self.size += len(text.encode("utf-8", "surrogatepass"))
        if self.size > MAX_FILE_BYTES:
            raise SpecError(
                where,
                f"the mapping's strings and numbers are longer than {MAX_FILE_BYTES // 1024} KiB "
                "together",
                "a system file is a few KiB: describe repeated parts with families and sums",
            )
        found = NOT_PRINTABLE.search(text) or BOM.search(text)
        if found:
            code = ord(found.group())
            raise SpecError(
                where.shifted(found.start()),
                f"the string contains the character U+{code:04X}",
                "remove it: a system holds printable text (tabs and line breaks are allowed)",
            )
        self.digest.update(repr((kind, text)).encode("ascii", "backslashreplace"))
        return Scalar(text, TAG + kind, where, False)

    def node(self, value: object, keys: str, depth: int) -> Node:
        where = self.place(keys)
        if isinstance(value, (AnyMapping, list, tuple)):
            if id(value) in self.open:
                raise SpecError(
                    where,
                    "this value contains itself (a cycle of references)",
                    "a system is a tree: copy the repeated part instead of referring to an "
                    "enclosing one",
                )
            if depth > MAX_DEPTH:
                raise SpecError(
                    where,
                    f"mappings and lists are nested more than {MAX_DEPTH} levels deep",
                    "a system file needs a few levels; check for a part nested in itself",
                )
            self.open.add(id(value))
            result = self.container(value, keys, depth, where)
            self.open.discard(id(value))
            return result
        if isinstance(value, str):
            return self.scalar(str.__str__(value), "str", where)
        if value is None:
            return self.scalar("null", "null", where)
        if isinstance(value, bool):
            return self.scalar("true" if value else "false", "bool", where)
        if isinstance(value, int):
            if value.bit_length() > MAX_INT_BITS:
                raise SpecError(
                    where,
                    f"the number has more than {MAX_NUMBER_DIGITS} digits",
                    "a double has at most 17 significant digits; see 'Limits' in docs/spec.md",
                )
            return self.scalar(int.__repr__(value), "int", where)
        if isinstance(value, float):
            if not math.isfinite(value):
                raise SpecError(
                    where,
                    f"the number {float.__repr__(value)} is not finite",
                    "give a finite number",
                )
            return self.scalar(float.__repr__(value), "float", where)
        hint = "convert it first, e.g. with float(...), str(...) or list(...)"
        if isinstance(value, (set, frozenset)):
            hint = "a set has no order: give a list"
        raise SpecError(
            where,
            f"{_described(value)} cannot be read: a system holds dicts, lists, strings, "
            "numbers, booleans and None, as YAML does",
            hint,
        )

    def container(
        self,
        value: AnyMapping[object, object] | list[object] | tuple[object, ...],
        keys: str,
        depth: int,
        where: KeyPath,
    ) -> Node:
        if not isinstance(value, AnyMapping):
            items = list(value)
            self.digest.update(repr(("[", len(items))).encode())
            return Sequence(
                tuple(self.node(item, _step(keys, i), depth + 1) for i, item in enumerate(items)),
                where,
            )
        pairs = list(value.items())
        self.digest.update(repr(("{", len(pairs))).encode())
        entries: dict[str, tuple[Scalar, Node]] = {}
        for key, item in pairs:
            if not isinstance(key, str):
                raise SpecError(
                    dataclasses.replace(where, keys=f"{keys}[{_described(key, '<{}>')}]"),
                    f"the key {_described(key)} is not a string",
                    "keys are names: yaml.safe_load reads yes/no/on/off as booleans and digits "
                    "as numbers, so quote such a key, or pass the YAML text to eomgen.loads",
                )
            text = str.__str__(key)
            inner = _step(keys, text)
            entries[text] = (
                self.scalar(text, "str", self.place(inner)),
                self.node(item, inner, depth + 1),
            )
        return Mapping(entries, where)


def read_mapping(value: object) -> tuple[Node, str]:
    """The located nodes of a Python value and the SHA-256 (hex) of what they hold."""
    reader = _Reader()
    root = reader.node(value, "", 1)
    return root, reader.digest.hexdigest()
