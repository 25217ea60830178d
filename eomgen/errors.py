"""Error types: user errors carry a source location and a hint; internal errors do not."""

from __future__ import annotations

from dataclasses import dataclass


@dataclass(frozen=True)
class Location:
    """A position in a source file (1-based line and column)."""

    path: str
    line: int
    column: int

    def shifted(self, columns: int) -> Location:
        """The location `columns` characters further along the same line."""
        return Location(self.path, self.line, self.column + columns)

    def brief(self) -> str:
        """This place as a message names it beside another one: `line 3`."""
        return f"line {self.line}"

    def __str__(self) -> str:
        return f"{self.path}:{self.line}:{self.column}"


class SpecError(Exception):
    """A mistake in the user's system file, reported as `file:line:col: message` plus a hint."""

    def __init__(self, location: Location | None, message: str, hint: str = "") -> None:
        super().__init__(message)
        self.location = location
        self.message = message
        self.hint = hint

    def __str__(self) -> str:
        where = f"{self.location}: " if self.location else ""
        text = f"{where}error: {self.message}"
        if self.hint:
            text += f"\n  hint: {self.hint}"
        return text


class ModelError(SpecError):
    """The spec is well-formed but the mechanics it describes cannot be derived (e.g. singular M)."""


class InternalError(Exception):
    """A bug in eomgen itself, never the user's fault."""
