"""Writing generated files all-or-nothing and atomically, and `--check` comparison with what
is on disk.

One call of write_atomically writes every file or none: each file first goes to a temporary
beside its target, and only when every temporary is complete are they renamed into place. A
failure (an -o that is a file, a folder that cannot be created, a name too long for the file
system, a full disk) removes the temporaries and the folders the call created, and is reported
as a SpecError naming the path and the reason.
"""

from __future__ import annotations

import contextlib
import errno
import os
import re
import tempfile
from collections.abc import Mapping, Sequence
from pathlib import Path

from eomgen.errors import SpecError


def shown(path: Path | str) -> str:
    """A path as printable text on one line: bytes that are not UTF-8 (carried by Python as
    surrogate escapes) and control characters such as a newline appear as \\xNN instead of
    breaking the output."""
    text = os.fspath(path)
    if isinstance(text, bytes):
        return text.decode("utf-8", errors="backslashreplace")
    try:
        raw = text.encode("utf-8", errors="surrogateescape")
    except UnicodeEncodeError:  # a surrogate that stands for no byte
        raw = text.encode("utf-8", errors="backslashreplace")
    decoded = raw.decode("utf-8", errors="backslashreplace")
    return CONTROL.sub(lambda m: f"\\x{ord(m.group()):02x}", decoded)


CONTROL = re.compile("[\x00-\x1f\x7f]")


def stale_files(files: Mapping[Path, str]) -> list[Path]:
    """The files whose content on disk differs from `files` (or that are missing)."""
    stale = []
    for path, text in files.items():
        try:
            current = path.read_text(encoding="utf-8")
        except (OSError, UnicodeDecodeError):
            current = None
        if current != text:
            stale.append(path)
    return stale


HINTS = {
    errno.ENAMETOOLONG: "the file system limits a name to 255 bytes: use a shorter system name "
    "or output folder",
    errno.ENOTDIR: "a part of the path is a file, not a folder: choose another output folder",
    errno.EEXIST: "a part of the path is a file, not a folder: choose another output folder",
    errno.EISDIR: "the output is an existing folder: give a file name inside it",
    errno.ENOSPC: "the disk is full: free some space or write elsewhere",
}


def output_error(path: Path, exc: OSError, option: str | None = None) -> SpecError:
    """The one-line error for a file that could not be written."""
    reason = exc.strerror or type(exc).__name__
    prefix = f"{option}: " if option else ""
    hint = HINTS.get(exc.errno or 0, "choose an output path you can write to")
    return SpecError(None, f"{prefix}cannot write '{shown(path)}': {reason}", hint)


def _encoded(content: str | bytes) -> bytes:
    if isinstance(content, bytes):
        return content
    return content.encode("utf-8", errors="backslashreplace")  # a lone surrogate cannot be UTF-8


def _make_folders(folder: Path, created: list[Path]) -> None:
    """Create `folder` and its missing parents, remembering each one created."""
    missing = []
    for parent in (folder, *folder.parents):
        if parent.is_dir():
            break
        missing.append(parent)
    for parent in reversed(missing):
        parent.mkdir()
        created.append(parent)


def _name_max(folder: Path) -> int:
    try:
        return os.pathconf(folder, "PC_NAME_MAX")
    except (OSError, ValueError):
        return 255


def write_atomically(
    files: Mapping[Path, str | bytes],
    option: str | None = None,
    inputs: Sequence[str | Path] = (),
) -> None:
    """Write every file of `files` (text as UTF-8 with \\n line ends, or bytes), all or none
    (module docstring). Each file gets the usual mode (0666 less the umask), not the private
    mode of a temporary file. `option` (e.g. "-o") is named in the error message. A file that
    is one of `inputs` (the command's system files) is refused before anything is written."""
    for path in files:
        for source in inputs:
            if _same_file(path, Path(source)):
                raise SpecError(
                    None,
                    f"{option or 'output'}: '{shown(path)}' would overwrite the system file "
                    f"'{shown(source)}'",
                    "keep system files out of the output folder, or choose another one",
                )
    umask = os.umask(0)
    os.umask(umask)
    created: list[Path] = []
    temporaries: dict[Path, str] = {}
    current = Path()
    try:
        for path, content in files.items():
            current = path
            if path.is_dir():
                raise IsADirectoryError(errno.EISDIR, os.strerror(errno.EISDIR), str(path))
            _make_folders(path.parent, created)
            if len(os.fsencode(path.name)) > _name_max(path.parent):  # else only the rename fails
                raise OSError(errno.ENAMETOOLONG, os.strerror(errno.ENAMETOOLONG), str(path))
            fd, tmp = tempfile.mkstemp(dir=path.parent, prefix=".eomgen-", suffix=".tmp")
            temporaries[path] = tmp
            with os.fdopen(fd, "wb") as handle:
                handle.write(_encoded(content))
            os.chmod(tmp, 0o666 & ~umask)
        for path, tmp in temporaries.items():
            current = path
            os.replace(tmp, path)
    except BaseException as exc:
        for tmp in temporaries.values():
            Path(tmp).unlink(missing_ok=True)
        for folder in reversed(created):
            with contextlib.suppress(OSError):  # something else now lives there: leave it
                folder.rmdir()
        if isinstance(exc, OSError):
            raise output_error(current, exc, option) from None
        raise


def check_writable(
    path: Path, option: str, folder: bool = False, inputs: Sequence[str | Path] = ()
) -> None:
    """Refuse, before any work is done, an output `path` (a file, or a `folder`) that cannot
    be written: one below a file, an existing folder where a file is wanted (or the reverse),
    a name longer than the file system allows, a parent that is not writable, or one of the
    `inputs` (the system files of the command, which it would overwrite)."""
    for source in inputs:
        if not folder and _same_file(path, Path(source)):
            raise SpecError(
                None,
                f"{option}: '{shown(path)}' is the system file itself",
                "write the output to another file",
            )
    try:
        for part in path.parts:
            if len(os.fsencode(part)) > 255:
                raise OSError(errno.ENAMETOOLONG, os.strerror(errno.ENAMETOOLONG), str(path))
        if folder and path.exists() and not path.is_dir():
            raise NotADirectoryError(errno.ENOTDIR, os.strerror(errno.ENOTDIR), str(path))
        if not folder and path.is_dir():
            raise IsADirectoryError(errno.EISDIR, os.strerror(errno.EISDIR), str(path))
        start = path if folder else path.parent
        ancestor = next((p for p in (start, *start.parents) if p.exists()), Path("."))
        if not ancestor.is_dir():
            raise NotADirectoryError(errno.ENOTDIR, os.strerror(errno.ENOTDIR), str(ancestor))
        if not os.access(ancestor, os.W_OK | os.X_OK):
            raise PermissionError(errno.EACCES, os.strerror(errno.EACCES), str(ancestor))
    except OSError as exc:
        raise output_error(path, exc, option) from None


def _same_file(a: Path, b: Path) -> bool:
    try:
        return a.exists() and b.exists() and os.path.samefile(a, b)
    except OSError:
        return False
