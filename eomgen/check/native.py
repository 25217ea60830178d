"""Compile an emitted C header into a shared library with the system compiler and call it."""

from __future__ import annotations

import atexit
import contextlib
import ctypes
import functools
import hashlib
import os
import shutil
import stat
import subprocess
import tempfile
from collections.abc import Callable
from pathlib import Path

import numpy as np

from eomgen.errors import SpecError

WRAPPER = """#include "{name}.h"
#define EXPORT __attribute__((visibility("default")))
EXPORT int eomgen_call(int which, int count, const double *t, const double *x, const double *p,
                       const double *u, double *out)
{{
    int k, status = 0, width;
    width = which == 0 ? {upper}_NX : which == 1 ? {upper}_NY : which == 2 ? {upper}_NZ * {upper}_NZ : {upper}_NZ;
    for (k = 0; k < count; ++k) {{
        const double *xk = x + k * {upper}_NX;
        const double *uk = u + k * ({upper}_NU > 0 ? {upper}_NU : 1);
        double *ok = out + k * width;
        int s = which == 0 ? {name}_rhs(t[k], xk, p, uk, ok)
              : which == 1 ? {name}_outputs(t[k], xk, p, uk, ok)
              : which == 2 ? {name}_mass_matrix(t[k], xk, p, uk, ok)
              : {name}_forcing(t[k], xk, p, uk, ok);
        if (s != 0) status = s;
    }}
    return status;
}}
"""
COMPILER_HINT = (
    "check that $CC (or cc) builds a C99 program; if it does, this is an eomgen bug: "
    "rerun with EOMGEN_DEBUG=1 and report it"
)
FUNCTIONS = {"rhs": 0, "outputs": 1, "mass_matrix": 2, "forcing": 3}


def compiler() -> str:
    """The system C compiler ($CC, else cc or gcc)."""
    for candidate in (os.environ.get("CC"), "cc", "gcc"):
        if candidate and shutil.which(candidate):
            return candidate
    raise SpecError(None, "no C compiler found", "install gcc or set CC")


def _mine(path: Path, kind: Callable[[int], bool], closed: int) -> bool:
    """True if `path` itself (not a link) is of `kind`, belongs to this user, and has none of
    the permission bits `closed`."""
    try:
        info = path.lstat()
    except OSError:
        return False
    return kind(info.st_mode) and info.st_uid == os.geteuid() and not info.st_mode & closed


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
        "-O2",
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


class NativeModel:
    """The emitted C functions, called through ctypes on batches of states."""

    def __init__(self, header: Path, name: str, nx: int, nz: int, ny: int, nu: int) -> None:
        self.nx, self.nz, self.ny, self.nu = nx, nz, ny, nu
        source = WRAPPER.format(name=name, upper=name.upper())
        digest = hashlib.sha256(header.read_bytes() + source.encode()).hexdigest()[:16]
        build = build_folder()
        library = build / f"{name}-{digest}.so"
        self.library = library
        if not _mine(library, stat.S_ISREG, stat.S_IWGRP | stat.S_IWOTH):  # only we may write it
            compile_library(header, source, library)
        try:
            self._lib = ctypes.CDLL(str(library))
        except OSError:  # a damaged library in our own cache (a full disk, an interrupted copy)
            compile_library(header, source, library)
            try:
                self._lib = ctypes.CDLL(str(library))
            except OSError as exc:
                raise SpecError(
                    None, f"cannot load the compiled {library.name}: {exc}", COMPILER_HINT
                ) from None
        self._call = self._lib.eomgen_call
        self._call.restype = ctypes.c_int

    def rhs_function(self, p: np.ndarray) -> Callable[[float, np.ndarray, np.ndarray], np.ndarray]:
        """A fast single-state rhs(t, x, u) for the integrator, with preallocated buffers."""
        params = np.ascontiguousarray(p if p.size else np.zeros(1), dtype=float)
        out = np.zeros(self.nx)
        t_buf = np.zeros(1)
        x_buf = np.zeros(self.nx)
        u_buf = np.zeros(max(self.nu, 1))
        args = [ctypes.c_void_p(a.ctypes.data) for a in (t_buf, x_buf, params, u_buf, out)]
        call = self._call

        def rhs(t: float, x: np.ndarray, u: np.ndarray) -> np.ndarray:
            t_buf[0] = t
            x_buf[:] = x
            if self.nu:
                u_buf[: self.nu] = u
            if call(0, 1, *args) != 0:
                raise FloatingPointError(f"singular mass matrix at t = {t:.6g}")
            return out.copy()

        return rhs

    def __call__(
        self, function: str, t: np.ndarray, x: np.ndarray, p: np.ndarray, u: np.ndarray
    ) -> tuple[np.ndarray, int]:
        """Evaluate `function` at each row of x (shape (k, nx)); returns (values, status)."""
        which = FUNCTIONS[function]
        count = x.shape[0]
        width = [self.nx, self.ny, self.nz * self.nz, self.nz][which]
        out = np.zeros((count, width))
        x = np.ascontiguousarray(x, dtype=float)
        t = np.ascontiguousarray(np.broadcast_to(t, (count,)), dtype=float)
        u = np.ascontiguousarray(
            u.reshape(count, -1) if self.nu else np.zeros((count, 1)), dtype=float
        )
        p = np.ascontiguousarray(p if p.size else np.zeros(1), dtype=float)

        def ptr(a: np.ndarray) -> ctypes.c_void_p:
            return a.ctypes.data_as(ctypes.c_void_p)

        status = self._call(which, count, ptr(t), ptr(x), ptr(p), ptr(u), ptr(out))
        return out, int(status)
