"""Writing generated files atomically, and `--check` comparison with what is on disk."""

from __future__ import annotations

import os
import tempfile
from pathlib import Path


def stale_files(files: dict[Path, str]) -> list[Path]:
    """The files whose content on disk differs from `files` (or that are missing)."""
    stale = []
    for path, text in files.items():
        try:
            current = path.read_text(encoding="utf-8")
        except OSError:
            current = None
        if current != text:
            stale.append(path)
    return stale


def write_atomically(files: dict[Path, str]) -> None:
    """Write every file via a temporary file and rename, so no reader sees half a file."""
    for path, text in files.items():
        path.parent.mkdir(parents=True, exist_ok=True)
        fd, tmp = tempfile.mkstemp(dir=path.parent, prefix=f".{path.name}.", suffix=".tmp")
        try:
            with os.fdopen(fd, "w", encoding="utf-8", newline="\n") as handle:
                handle.write(text)
            os.replace(tmp, path)
        except BaseException:
            Path(tmp).unlink(missing_ok=True)
            raise
