"""The compiled Python entry: an emitted C header built into a shared library, cached by the
header's hash, and called through ctypes, one state at a time or a batch per C call.

The header is compiled with <NAME>_IMPLEMENTATION defined, so its functions are exported
definitions (see docs/emitted-code.md); a small wrapper adds one batch loop over them.
"""

from __future__ import annotations

import ctypes
import hashlib
import os
import threading
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from eomgen.check.native import (
    COMPILER_HINT,
    build_folder,
    compile_library,
    optimization,
    owned_file,
)
from eomgen.compiled_args import fill, per_row, rows_of
from eomgen.emit.render import render
from eomgen.equations import Equations
from eomgen.errors import SpecError

BATCH = """#define {upper}_IMPLEMENTATION
#include "{header}"
#if defined(_WIN32)
#define EOMGEN_EXPORT __declspec(dllexport)
#else
#define EOMGEN_EXPORT __attribute__((visibility("default")))
#endif
/* Evaluate function `which` at `count` states: x is count x NX; t, p and u step by t_step,
 * p_step and u_step per state (0: one value for all). out is count x width. Returns the number
 * of states where the function failed (M singular), and the first of them in *first. */
EOMGEN_EXPORT long eomgen_batch(int which, long count, const double *t, long t_step,
                                const double *x, const double *p, long p_step,
                                const double *u, long u_step, double *out, long *first)
{{
    long k, failed = 0;
    const long width = which == 0 ? {upper}_NX : which == 1 ? {upper}_NY
                     : which == 2 ? {upper}_NZ * {upper}_NZ : which == 3 ? {upper}_NZ
                     : which == 4 ? {upper}_NX + {upper}_NZ : which == 5 ? {upper}_JAC_X_NNZ
                     : which == 6 ? {upper}_JAC_U_NNZ : {upper}_JAC_P_NNZ;
    *first = -1;
    for (k = 0; k < count; ++k) {{
        const double tk = t[k * t_step];
        const double *xk = x + k * {upper}_NX;
        const double *pk = p + k * p_step;
        const double *uk = u + k * u_step;
        double *ok = out + k * width;
        int s = which == 0 ? {lower}_rhs(tk, xk, pk, uk, ok)
              : which == 1 ? {lower}_outputs(tk, xk, pk, uk, ok)
              : which == 2 ? {lower}_mass_matrix(tk, xk, pk, uk, ok)
              : which == 3 ? {lower}_forcing(tk, xk, pk, uk, ok)
              : which == 4 ? {lower}_solve(tk, xk, pk, uk, ok, ok + {upper}_NX)
              : which == 5 ? {lower}_jacobian_x(tk, xk, pk, uk, ok)
              : which == 6 ? {lower}_jacobian_u(tk, xk, pk, uk, ok)
              : {lower}_jacobian_p(tk, xk, pk, uk, ok);
        if (s != 0) {{
            if (failed == 0) *first = k;
            ++failed;
        }}
    }}
    return failed;
}}
/* The pattern of Jacobian `which` (0: x, 1: u, 2: p): its number of entries, and with rows and
 * cols not NULL their row and column indices. */
EOMGEN_EXPORT int eomgen_pattern(int which, int *rows, int *cols)
{{
    const int nnz = which == 0 ? {upper}_JAC_X_NNZ : which == 1 ? {upper}_JAC_U_NNZ : {upper}_JAC_P_NNZ;
    const int *r = which == 0 ? {lower}_jac_x_rows : which == 1 ? {lower}_jac_u_rows : {lower}_jac_p_rows;
    const int *c = which == 0 ? {lower}_jac_x_cols : which == 1 ? {lower}_jac_u_cols : {lower}_jac_p_cols;
    int k;
    if (rows && cols)
        for (k = 0; k < nnz; ++k) {{ rows[k] = r[k]; cols[k] = c[k]; }}
    return nnz;
}}
"""
JACOBIANS = ("x", "u", "p")  # d(dx/dt)/dx, /du, /dp
FUNCTIONS = (
    "rhs",
    "outputs",
    "mass_matrix",
    "forcing",
    "solve",
    *(f"jacobian_{w}" for w in JACOBIANS),
)


@dataclass(frozen=True)
class Shape:
    """What a compiled header computes: its name, sizes, default parameters and the names of
    its states, parameters, input channels and outputs (as in the NumPy module)."""

    name: str
    nx: int
    nz: int
    defaults: tuple[float, ...]
    state_names: tuple[str, ...]
    parameter_names: tuple[str, ...]
    input_names: tuple[str, ...]
    output_names: tuple[str, ...]

    @staticmethod
    def of(eqs: Equations) -> Shape:
        return Shape(
            eqs.name,
            eqs.nx,
            eqs.nz,
            tuple(eqs.parameter_defaults),
            eqs.state_names,
            tuple(p.name for p in eqs.parameters),
            tuple(c.name for c in eqs.channels),
            tuple(eqs.outputs),
        )

    @staticmethod
    def of_module(module: Any) -> Shape:
        """The shape of the header emitted beside a NumPy module, from the module's constants."""
        return Shape(
            module.NAME,
            module.NX,
            module.NZ,
            tuple(float(v) for v in module.DEFAULT_PARAMETERS),
            tuple(module.STATE_NAMES),
            tuple(module.PARAMETER_NAMES),
            tuple(module.INPUT_NAMES),
            tuple(module.OUTPUT_NAMES),
        )

    @property
    def np(self) -> int:
        return len(self.parameter_names)

    @property
    def nu(self) -> int:
        return len(self.input_names)

    @property
    def ny(self) -> int:
        return len(self.output_names)


class _Buffers(threading.local):
    """One thread's argument and result arrays for single-state calls, and the ctypes
    arguments that point at them (built once: converting on every call costs more than the
    call itself)."""

    def __init__(self, shape: Shape, size: int) -> None:
        self.x = np.zeros(shape.nx)
        self.p = np.zeros(max(shape.np, 1))
        self.u = np.zeros(max(shape.nu, 1))
        self.out = np.zeros(max(size, 1))
        self.defaults = np.zeros(max(shape.np, 1))
        self.defaults[: shape.np] = shape.defaults
        self.t = ctypes.c_double(0.0)
        x, p, u, out, defaults = (
            ctypes.c_void_p(a.ctypes.data)
            for a in (self.x, self.p, self.u, self.out, self.defaults)
        )
        z = ctypes.c_void_p(self.out.ctypes.data + 8 * shape.nx)  # solve writes z after dx/dt
        self.with_defaults = (self.t, x, defaults, u, out)
        self.with_p = (self.t, x, p, u, out)
        self.z = (z,)


class CompiledModel:
    """The emitted C functions of one system in a shared library.

    rhs, outputs, mass_matrix, forcing, solve and the Jacobians (jacobian: dense;
    jacobian_sparse: CSR; jacobian_values: the entries at pattern(wrt)) evaluate one state x of
    shape (NX,) and return new arrays; p defaults to the file's parameters and u to zeros. The
    *_batch variants take X of shape (k, NX), t as a number or k times, p of shape (NP,) or (k, NP)
    and u of shape (NU,) or (k, NU), in one C call. A singular M raises
    numpy.linalg.LinAlgError (naming the first failing row in a batch), as the NumPy module
    does. Calls from several threads at once are safe.
    """

    def __init__(self, header: Path, shape: Shape) -> None:
        self.shape = shape
        self.header = header  # the C it was built from (eomgen.ensemble sends it to workers)
        source = BATCH.format(upper=shape.name.upper(), lower=shape.name, header=header.name)
        built = header.read_bytes() + source.encode() + optimization().encode()
        digest = hashlib.sha256(built).hexdigest()[:16]
        self.library = build_folder() / f"{shape.name}-{digest}.so"
        self._lib = _load(header, source, self.library)
        self._batch = self._lib.eomgen_batch
        self._batch.restype = ctypes.c_long
        self._batch.argtypes = [ctypes.c_int, ctypes.c_long, ctypes.c_void_p, ctypes.c_long]
        self._batch.argtypes += [ctypes.c_void_p] * 2 + [ctypes.c_long, ctypes.c_void_p]
        self._batch.argtypes += [ctypes.c_long, ctypes.c_void_p, ctypes.c_void_p]
        self._single = {name: self._function(name) for name in FUNCTIONS}
        self._patterns = {w: self._pattern(k) for k, w in enumerate(JACOBIANS)}
        self._widths = {
            "rhs": shape.nx,
            "outputs": shape.ny,
            "mass_matrix": shape.nz * shape.nz,
            "forcing": shape.nz,
            "solve": shape.nx + shape.nz,
            **{f"jacobian_{w}": len(rows) for w, (rows, _) in self._patterns.items()},
        }
        size = max(self._widths.values())
        self._local = _Buffers(shape, size)  # a threading.local: __init__ runs again per thread

    def _pattern(self, which: int) -> tuple[np.ndarray, np.ndarray]:
        pattern = self._lib.eomgen_pattern
        pattern.restype = ctypes.c_int
        nnz = pattern(which, None, None)
        rows, cols = np.zeros(max(nnz, 1), dtype=np.intc), np.zeros(max(nnz, 1), dtype=np.intc)
        pattern(which, ctypes.c_void_p(rows.ctypes.data), ctypes.c_void_p(cols.ctypes.data))
        return rows[:nnz].astype(np.intp), cols[:nnz].astype(np.intp)

    def _function(self, name: str) -> Any:
        function = getattr(self._lib, f"{self.shape.name}_{name}")
        function.restype = ctypes.c_int  # arguments: the prebuilt ctypes objects of _Buffers
        return function

    # -- one state -----------------------------------------------------------------------

    def rhs(self, t: float, x: Any, p: Any = None, u: Any = None) -> np.ndarray:
        """dx/dt at one state, shape (NX,)."""
        return self._one("rhs", t, x, p, u)

    def outputs(self, t: float, x: Any, p: Any = None, u: Any = None) -> np.ndarray:
        """The outputs y at one state, shape (NY,), in the order of shape.output_names."""
        return self._one("outputs", t, x, p, u)

    def mass_matrix(self, t: float, x: Any, p: Any = None, u: Any = None) -> np.ndarray:
        """M of M z = F at one state, shape (NZ, NZ)."""
        return self._one("mass_matrix", t, x, p, u).reshape(self.shape.nz, self.shape.nz)

    def forcing(self, t: float, x: Any, p: Any = None, u: Any = None) -> np.ndarray:
        """F of M z = F at one state, shape (NZ,)."""
        return self._one("forcing", t, x, p, u)

    def solve(self, t: float, x: Any, p: Any = None, u: Any = None) -> np.ndarray:
        """dx/dt and the unknowns z (speed derivatives, then multipliers), shape (NX + NZ,)."""
        return self._one("solve", t, x, p, u)

    def _one(self, function: str, t: float, x: Any, p: Any, u: Any) -> np.ndarray:
        shape, buf = self.shape, self._local
        fill(buf.x, x, "x", shape.nx)
        if p is None:
            args = buf.with_defaults
        else:
            fill(buf.p[: shape.np], p, "p", shape.np)
            args = buf.with_p
        if u is not None:
            fill(buf.u[: shape.nu], u, "u", shape.nu)
        elif shape.nu:
            buf.u[:] = 0.0
        buf.t.value = t
        status = (
            self._single[function](*args, *buf.z)
            if function == "solve"
            else (self._single[function](*args))
        )
        width = self._widths[function]
        if status != 0:
            used = (buf.x, buf.defaults if p is None else buf.p, buf.u)
            if not (np.isfinite(t) and all(np.isfinite(a).all() for a in used)):
                return np.full(width, np.nan)  # NaN in, NaN out, as in the NumPy module
            raise np.linalg.LinAlgError(f"singular mass matrix at t = {t:.6g}")
        return buf.out[:width].copy()

    def jacobian(
        self, t: float, x: Any, p: Any = None, u: Any = None, wrt: str = "x"
    ) -> np.ndarray:
        """d(dx/dt)/dx (wrt="x"), /du ("u") or /dp ("p") at one state, as a dense matrix of
        NX rows and NX, NU or NP columns."""
        values = self.jacobian_values(t, x, p, u, wrt)
        rows, cols = self._patterns[wrt]
        dense = np.zeros((self.shape.nx, self._columns(wrt)))
        dense[rows, cols] = values
        return dense

    def jacobian_sparse(
        self, t: float, x: Any, p: Any = None, u: Any = None, wrt: str = "x"
    ) -> Any:
        """The same Jacobian as a scipy.sparse CSR matrix of its structural non-zeros."""
        from scipy.sparse import csr_matrix  # only when asked for

        values = self.jacobian_values(t, x, p, u, wrt)
        rows, cols = self._patterns[wrt]
        return csr_matrix((values, (rows, cols)), shape=(self.shape.nx, self._columns(wrt)))

    def jacobian_values(
        self, t: float, x: Any, p: Any = None, u: Any = None, wrt: str = "x"
    ) -> np.ndarray:
        """The Jacobian's entries at its fixed pattern (`pattern(wrt)`), shape (nnz,)."""
        return self._one(self._jacobian(wrt), t, x, p, u)

    def jacobian_batch(self, t: Any, x: Any, p: Any = None, u: Any = None, wrt: str = "x") -> Any:
        """The Jacobian's entries at each row of x, shape (k, nnz)."""
        return self.batch(self._jacobian(wrt), t, x, p, u)

    def pattern(self, wrt: str = "x") -> tuple[np.ndarray, np.ndarray]:
        """Row and column indices of the Jacobian's structural non-zeros, by row then column."""
        rows, cols = self._patterns[self._jacobian(wrt).removeprefix("jacobian_")]
        return rows.copy(), cols.copy()

    def _jacobian(self, wrt: str) -> str:
        if wrt not in JACOBIANS:
            raise ValueError(f"wrt must be one of {', '.join(JACOBIANS)}, got {wrt!r}")
        return f"jacobian_{wrt}"

    def _columns(self, wrt: str) -> int:
        return {"x": self.shape.nx, "u": self.shape.nu, "p": self.shape.np}[wrt]

    # -- many states in one call -----------------------------------------------------------

    def rhs_batch(self, t: Any, x: Any, p: Any = None, u: Any = None) -> np.ndarray:
        """dx/dt at each row of x, shape (k, NX)."""
        return self.batch("rhs", t, x, p, u)

    def outputs_batch(self, t: Any, x: Any, p: Any = None, u: Any = None) -> np.ndarray:
        """The outputs at each row of x, shape (k, NY)."""
        return self.batch("outputs", t, x, p, u)

    def solve_batch(self, t: Any, x: Any, p: Any = None, u: Any = None) -> np.ndarray:
        """dx/dt and z at each row of x, shape (k, NX + NZ)."""
        return self.batch("solve", t, x, p, u)

    def batch(self, function: str, t: Any, x: Any, p: Any = None, u: Any = None) -> np.ndarray:
        """`function` (one of FUNCTIONS) at each row of x; raises LinAlgError if M is singular
        at some row."""
        values, failed, first = self.evaluate(function, t, x, p, u)
        if failed:
            raise np.linalg.LinAlgError(
                f"singular mass matrix at {failed} of {values.shape[0]} states, "
                f"the first at row {first}"
            )
        return values

    def evaluate(
        self, function: str, t: Any, x: Any, p: Any = None, u: Any = None
    ) -> tuple[np.ndarray, int, int]:
        """`function` at each row of x, shape (k, width), the number of rows where it failed
        (M singular) and the first of them (-1 if none); failed rows hold what the C left
        there. A row whose t, x, p or u holds NaN or inf gives NaN, as in the NumPy module."""
        if function not in FUNCTIONS:
            raise ValueError(f"function must be one of {', '.join(FUNCTIONS)}, got {function!r}")
        shape = self.shape
        states = rows_of(x, "x", shape.nx)
        count = states.shape[0]
        times, t_step = per_row(t, "t", count, None)
        params, p_step = per_row(
            np.asarray(shape.defaults, dtype=float) if p is None else p, "p", count, shape.np
        )
        inputs, u_step = per_row(np.zeros(shape.nu) if u is None else u, "u", count, shape.nu)
        out = np.zeros((count, self._widths[function]))
        first = ctypes.c_long(-1)
        failed = self._batch(
            FUNCTIONS.index(function),
            count,
            times.ctypes.data,
            t_step,
            states.ctypes.data,
            params.ctypes.data,
            p_step,
            inputs.ctypes.data,
            u_step,
            out.ctypes.data,
            ctypes.addressof(first),
        )
        if failed:  # rows with NaN or inf in their arguments give NaN, not a failure
            finite = np.isfinite(states).all(axis=1)
            for values, step in ((times, t_step), (params, p_step), (inputs, u_step)):
                rows = values.reshape(count, -1) if step else values.reshape(1, -1)
                finite &= np.isfinite(rows).all(axis=1)
            if not finite.all():
                keep = np.flatnonzero(finite)
                kept, failed, first_kept = self.evaluate(
                    function,
                    times[keep] if t_step else float(times[0]),
                    states[keep],
                    params.reshape(count, -1)[keep] if p_step else params[: shape.np],
                    inputs.reshape(count, -1)[keep] if u_step else inputs[: shape.nu],
                )
                out[:] = np.nan
                out[keep] = kept
                return out, failed, int(keep[first_kept]) if first_kept >= 0 else -1
        return out, int(failed), int(first.value)

    def rhs_function(
        self, p: np.ndarray | None = None
    ) -> Callable[[float, np.ndarray, np.ndarray], np.ndarray]:
        """rhs(t, x, u) with the parameters p fixed, for an integrator."""
        params = None if p is None else np.array(p, dtype=float)
        rhs = self.rhs
        return lambda t, x, u: rhs(t, x, params, u)

    def jacobian_function(
        self, p: np.ndarray | None = None, sparse: bool = False
    ) -> Callable[[float, np.ndarray, np.ndarray], Any]:
        """jac(t, x, u) = d(dx/dt)/dx with the parameters p fixed, for an implicit integrator:
        a dense array, or a scipy.sparse CSR matrix with `sparse`."""
        params = None if p is None else np.array(p, dtype=float)
        jacobian = self.jacobian_sparse if sparse else self.jacobian
        return lambda t, x, u: jacobian(t, x, params, u)


def compile_equations(eqs: Equations) -> CompiledModel:
    """Emit the C header of `eqs` into the private build folder and compile it (once: the
    library is cached by the header's hash)."""
    text = render(eqs, ("c",))[f"{eqs.name}.h"]
    return CompiledModel(cached_header(eqs.name, text), Shape.of(eqs))


def cached_header(name: str, text: str) -> Path:
    """The header `text` of system `name` in the private build folder, written there unless
    it already is (a worker of a cluster compiles a header sent to it this way)."""
    digest = hashlib.sha256(text.encode()).hexdigest()[:16]
    header = build_folder() / f"{name}-{digest}.h"
    if not owned_file(header) or header.read_text(encoding="utf-8") != text:
        partial = header.with_suffix(f".{os.getpid()}.{threading.get_ident()}.h")
        partial.write_text(text, encoding="utf-8")
        os.replace(partial, header)
    return header


def _load(header: Path, source: str, library: Path) -> ctypes.CDLL:
    """The library built from `source`, compiled first unless this user's cache has it; a
    damaged cached copy is rebuilt once."""
    if not owned_file(library):
        compile_library(header, source, library)
    try:
        return ctypes.CDLL(str(library))
    except OSError:  # a damaged library in our own cache (a full disk, an interrupted copy)
        compile_library(header, source, library)
        try:
            return ctypes.CDLL(str(library))
        except OSError as exc:
            raise SpecError(
                None, f"cannot load the compiled {library.name}: {exc}", COMPILER_HINT
            ) from None
