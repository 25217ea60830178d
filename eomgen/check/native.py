"""The system C compiler, and the private folder where compiled libraries are kept and built
(the libraries are loaded by eomgen.compiled)."""

from __future__ import annotations

import atexit
import contextlib
import functools
import os
import shutil
import stat
import subprocess
import tempfile
from collections.abc import Callable
from pathlib import Path

from eomgen.errors import SpecError

COMPILER_HINT = (
    "check that $CC (or cc) builds a C99 program; if it does, this is an eomgen bug: "
    "rerun with EOMGEN_DEBUG=1 and report it"
)


def compiler() -> str:
    """The system C compiler ($CC, else cc or gcc)."""
    for candidate in (os.environ.get("CC"), "cc", "gcc"):
        if candidate and shutil.which(candidate):
            return candidate
    raise SpecError(None, "no C compiler found", "install gcc or set CC")


OPTIMIZE = "EOMGEN_OPTIMIZE"  # the environment variable that sets the -O level


def optimization() -> str:
    """The -O flag libraries are compiled with: -O2, or -O$EOMGEN_OPTIMIZE (0 to 3). -O0
    builds a bicycle's 600 kB header in 1 s instead of 30 s (the test suite uses it); the
    results are the same bits, as no level reorders floating point (-ffp-contract=off)."""
    level = os.environ.get(OPTIMIZE, "2")
    if level not in ("0", "1", "2", "3"):
        raise SpecError(
            None,
            f"{OPTIMIZE}={level!r} is not an optimisation level",
            f"set {OPTIMIZE} to 0, 1, 2 or 3, or unset it (2)",
        )
    return f"-O{level}"


def _mine(path: Path, kind: Callable[[int], bool], closed: int) -> bool:
    """True if `path` itself (not a link) is of `kind`, belongs to this user, and has none of
    the permission bits `closed`."""
    try:
        info = path.lstat()
    except OSError:
        return False
    return kind(info.st_mode) and info.st_uid == os.geteuid() and not info.st_mode & closed


def owned_file(path: Path) -> bool:
    """True if `path` is a regular file of this user's that no one else may write: a library
    or header in the build folder that can be used as it is."""
    return _mine(path, stat.S_ISREG, stat.S_IWGRP | stat.S_IWOTH)


def _safe_ancestors(path: Path) -> bool:
    """True if no one but this user and root can rename or replace anything on the way to
    `path`: each folder above it is theirs, or is not writable by others, or is sticky (/tmp)."""
    for folder in path.resolve().parents:
        try:
            info = folder.lstat()
        except OSError:
            return False
        if info.st_uid not in (0, os.geteuid()):
            return False
        shared = info.st_mode & (stat.S_IWGRP | stat.S_IWOTH)
        if shared and not info.st_mode & stat.S_ISVTX:
            return False
    return True


@functools.cache
def build_folder() -> Path:
    """Where compiled libraries are kept: a folder only this user can write.

    $EOMGEN_CACHE_DIR, else $XDG_CACHE_HOME/eomgen/native, else ~/.cache/eomgen/native,
    created with mode 0700. A library found there is loaded (and its constructors run),
    so the folder is used only if it is this user's, closed to everyone else, and reached
    through folders no one else can swap; otherwise a fresh private folder from
    `tempfile.mkdtemp` serves this process and is removed at exit. A shared folder with a
    predictable name, such as $TMPDIR/eomgen-native, is never used.
    """
    configured = os.environ.get("EOMGEN_CACHE_DIR")
    if configured:
        folder = Path(configured)
    else:
        base = os.environ.get("XDG_CACHE_HOME", "")
        if not os.path.isabs(base):  # the XDG rule: a relative value is ignored
            base = str(Path.home() / ".cache")
        folder = Path(base) / "eomgen" / "native"
    with contextlib.suppress(OSError):  # an unusable place is caught just below
        folder.mkdir(mode=0o700, parents=True, exist_ok=True)
    if _mine(folder, stat.S_ISDIR, stat.S_IRWXG | stat.S_IRWXO) and _safe_ancestors(folder):
        return folder
    scratch = Path(tempfile.mkdtemp(prefix="eomgen-native-"))  # mode 0700, a new name
    atexit.register(shutil.rmtree, scratch, True)
    return scratch


def compile_library(header: Path, source: str, library: Path) -> None:
    """Compile the wrapper `source` of `header` into `library`, atomically (a partial file
    renamed into place), so a concurrent or interrupted build never leaves half a library."""
    wrapper = library.with_suffix(".c")
    wrapper.write_text(source, encoding="utf-8")
    partial = library.with_suffix(f".{os.getpid()}.so")
    command = [
        compiler(),
        optimization(),
        "-std=c99",
        "-ffp-contract=off",
        "-fPIC",
        "-shared",
        f"-iquote{header.parent}",  # only for "name.h": never a <math.h> planted there
        str(wrapper),
        "-o",
        str(partial),
        "-lm",
    ]
    try:
        result = subprocess.run(command, capture_output=True, text=True, check=False)
    except OSError as exc:
        raise SpecError(
            None, f"cannot run the C compiler '{command[0]}': {exc.strerror}", COMPILER_HINT
        ) from None
    if result.returncode != 0:
        first = next((ln for ln in result.stderr.splitlines() if "error" in ln), "")
        raise SpecError(
            None,
            f"'{command[0]}' could not compile the emitted {header.name}: "
            f"{first.strip() or 'exit status ' + str(result.returncode)}",
            COMPILER_HINT,
        )
    try:
        os.replace(partial, library)
    except OSError as exc:
        partial.unlink(missing_ok=True)
        raise SpecError(
            None,
            f"cannot store the compiled library as {library}: {exc.strerror}",
            "remove what is in its place, or set EOMGEN_CACHE_DIR to another folder",
        ) from None
