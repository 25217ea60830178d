"""Writing generated files atomically, and `--check` comparison with what is on disk."""

from __future__ import annotations

import os
import tempfile
from collections.abc import Mapping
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


def write_atomically(files: Mapping[Path, str | bytes]) -> None:
    """Write every file (text as UTF-8 with \\n line ends, or bytes) via a temporary file and
    rename, so no reader sees half a file; the file gets the usual mode (0666 less the umask),
    not the private mode of a temporary file."""
    umask = os.umask(0)
    os.umask(umask)
    for path, content in files.items():
        path.parent.mkdir(parents=True, exist_ok=True)
        fd, tmp = tempfile.mkstemp(dir=path.parent, prefix=f".{path.name}.", suffix=".tmp")
        data = content.encode("utf-8") if isinstance(content, str) else content
        try:
            with os.fdopen(fd, "wb") as handle:
                handle.write(data)
            os.chmod(tmp, 0o666 & ~umask)
            os.replace(tmp, path)
        except BaseException:
            Path(tmp).unlink(missing_ok=True)
            raise
