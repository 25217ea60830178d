"""Ensemble tables: the CSV file an ensemble is read from (a header of names, then one member
per line, every cell a plain number) and the deterministic bytes of the tables written back
(NPZ here; CSV by the commands' own writers; Parquet through pyarrow, an optional extra)."""

from __future__ import annotations

import math
import os
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any, Union

import numpy as np

from eomgen.emit.files import shown
from eomgen.errors import Location, SpecError

MAX_TABLE_BYTES = 64 * 1024 * 1024  # a million members of a dozen numbers


@dataclass(frozen=True)
class Table:
    """The members of an ensemble: values[k, j] is member k + 1's value of names[j], read from
    line lines[k], column columns[k, j] of the file `path` (as messages show it)."""

    path: str
    names: tuple[str, ...]
    values: np.ndarray  # (members, names)
    lines: tuple[int, ...]
    columns: np.ndarray  # (members, names): 1-based character column of each cell
    name_columns: tuple[int, ...]  # of each name in the header line
    header_line: int

    def __len__(self) -> int:
        return len(self.lines)

    def cell(self, member: int, name: str) -> Location:
        """Where member `member` (1-based) gives `name`."""
        j = self.names.index(name)
        return Location(self.path, self.lines[member - 1], int(self.columns[member - 1, j]))

    def header(self, name: str) -> Location:
        """Where the header names `name`."""
        return Location(self.path, self.header_line, self.name_columns[self.names.index(name)])


def _cells(line: str) -> list[tuple[int, str]]:
    """The comma-separated cells of one line with the 1-based column where each begins."""
    cells, start = [], 0
    for text in line.split(","):
        stripped = text.strip()
        offset = len(text) - len(text.lstrip())
        cells.append((start + offset + 1, stripped))
        start += len(text) + 1
    return cells


def read_table(path: Path, known: Mapping[str, str], option: str = "--ensemble") -> Table:
    """The ensemble table at `path`. `known` maps each name a column may have to what it is
    ("parameter", "initial value", ...), for the hint of an unknown column. Lines that are blank
    or begin with # are skipped; a cell is a decimal number (never an expression)."""
    where = shown(path)
    try:
        with open(path, "rb") as handle:
            raw = handle.read(MAX_TABLE_BYTES + 1)
    except OSError as exc:
        raise SpecError(
            None, f"{option}: cannot read '{where}': {exc.strerror or exc}", "give a CSV file"
        ) from None
    if len(raw) > MAX_TABLE_BYTES:
        raise SpecError(
            Location(where, 1, 1),
            f"the table is larger than {MAX_TABLE_BYTES // 2**20} MiB",
            "split the ensemble into several tables",
        )
    try:
        text = raw.decode("utf-8-sig")
    except UnicodeDecodeError as exc:
        line = raw[: exc.start].count(b"\n") + 1
        raise SpecError(
            Location(where, line, 1), "the table is not UTF-8 text", "save it as UTF-8 CSV"
        ) from None
    rows = [
        (number, line)
        for number, line in enumerate(text.splitlines(), 1)
        if line.strip() and not line.lstrip().startswith("#")
    ]
    if not rows:
        raise SpecError(
            Location(where, 1, 1),
            "the table has no header",
            "the first line names the columns, e.g. m,theta; each later line is a member",
        )
    header_line, header = rows[0]
    names = _names(where, header_line, header, known)
    values = np.zeros((len(rows) - 1, len(names)))
    columns = np.zeros((len(rows) - 1, len(names)), dtype=int)
    for k, (number, text) in enumerate(rows[1:]):
        cells = _cells(text)
        if len(cells) != len(names):
            raise SpecError(
                Location(where, number, cells[min(len(cells), len(names)) - 1][0]),
                f"member {k + 1} has {len(cells)} cells, the header names {len(names)}",
                "give one number for every column on each line",
            )
        for j, (column, cell) in enumerate(cells):
            values[k, j] = _number(Location(where, number, column), cell, names[j][0])
            columns[k, j] = column
    if not len(values):
        raise SpecError(
            Location(where, header_line, 1),
            "the table has a header but no members",
            "add one line of numbers per member",
        )
    return Table(
        where,
        tuple(name for name, _ in names),
        values,
        tuple(number for number, _ in rows[1:]),
        columns,
        tuple(column for _, column in names),
        header_line,
    )


def _names(where: str, number: int, header: str, known: Mapping[str, str]) -> list[tuple[str, int]]:
    """The header's names and their columns, each known and given once."""
    names: list[tuple[str, int]] = []
    for column, name in _cells(header):
        at = Location(where, number, column)
        if name not in known:
            kinds: dict[str, list[str]] = {}
            for key, kind in known.items():
                kinds.setdefault(kind, []).append(key)
            listed = "; ".join(
                f"{_plural(kind)}: {', '.join(keys[:8])}{' ...' if len(keys) > 8 else ''}"
                for kind, keys in kinds.items()
            )
            raise SpecError(
                at, f"unknown column '{name}'" if name else "a column has no name", listed
            )
        if name in (n for n, _ in names):
            raise SpecError(at, f"column '{name}' is given twice", "name each column once")
        names.append((name, column))
    return names


def _plural(kind: str) -> str:
    return kind[:-1] + "ies" if kind.endswith("y") else kind + "s"


def _number(at: Location, cell: str, name: str) -> float:
    """One cell as a finite float (Python's own float syntax, never an expression)."""
    try:
        value = float(cell)
    except ValueError:
        value = math.nan
        if cell.lower() not in ("nan", "+nan", "-nan"):
            raise SpecError(
                at,
                f"'{cell}' in column '{name}' is not a number"
                if cell
                else f"empty cell in '{name}'",
                "cells are plain numbers such as 0.3 or -1.5e-3; expressions are not evaluated",
            ) from None
    if not math.isfinite(value):
        raise SpecError(at, f"'{cell}' in column '{name}' is not finite", "give a finite number")
    return value


TableLike = Union[str, "os.PathLike[str]", Mapping[str, Sequence[float]], Table]


def as_table(table: TableLike, known: Mapping[str, str]) -> Table:
    """A Table from a CSV path (read_table), a mapping of columns (table_of) or a Table."""
    if isinstance(table, Table):
        return table
    if isinstance(table, Mapping):
        return table_of(table)
    return read_table(Path(table), known)


def table_of(columns: Mapping[str, Sequence[float]], where: str = "<mapping>") -> Table:
    """An ensemble table from Python: columns[name][k] is member k + 1's value of `name`. A
    place in it is `<mapping>:member:column` (both counted from 1; member 0: the name)."""
    names = tuple(columns)
    lengths = {len(values) for values in columns.values()}
    if not names or len(lengths) != 1 or 0 in lengths:
        raise SpecError(
            Location(where, 1, 1),
            "an ensemble needs at least one column, all of the same length, and one member",
            "e.g. {'u0': [1.0, 1.5], 'psi': [0.0, 0.3]}",
        )
    values = np.zeros((lengths.pop(), len(names)))
    for j, name in enumerate(names):
        for k, value in enumerate(columns[name]):
            at = Location(where, k + 1, j + 1)
            number = isinstance(value, (int, float, np.integer, np.floating))
            plain = number and not isinstance(value, (bool, np.bool_))
            text = repr(float(value)) if plain else str(value)  # the number, not its digits
            values[k, j] = _number(at, text, name)
    count = len(values)
    return Table(
        where,
        names,
        values,
        tuple(range(1, count + 1)),
        np.tile(np.arange(1, len(names) + 1), (count, 1)),
        tuple(range(1, len(names) + 1)),
        0,
    )


def parquet_modules() -> tuple[Any, Any]:
    """pyarrow and pyarrow.parquet, or a SpecError saying how to install them."""
    try:
        import pyarrow
        import pyarrow.parquet
    except ImportError:
        raise SpecError(
            None,
            "-o FILE.parquet needs pyarrow, which is not installed",
            "pip install 'eomgen[parquet]', or write a .csv or .npz table",
        ) from None
    return pyarrow, pyarrow.parquet


def parquet_bytes(columns: Mapping[str, np.ndarray], metadata: Mapping[str, str]) -> bytes:
    """An Apache Parquet file of `columns` (one array each, of equal length) with `metadata`
    in its schema; the same columns give the same bytes."""
    pa, pq = parquet_modules()
    table = pa.table(dict(columns)).replace_schema_metadata(dict(metadata))
    out = pa.BufferOutputStream()
    pq.write_table(table, out)
    return bytes(out.getvalue().to_pybytes())
