"""`eomgen derive --form linear`: the emitted A, B, C, D in C and NumPy agree with each other
and with eomgen.linear.linearize, and the header compiles cleanly under gcc and g++."""

from __future__ import annotations

import ctypes
import shutil
import subprocess
from pathlib import Path
from types import ModuleType

import numpy as np
import pytest
from conftest import REPO

import eomgen
from eomgen.check.native import compile_library
from eomgen.check.runner import _import
from eomgen.linear import base_form, linearize
from eomgen.linear.emit import linear_files

CASES = [
    ("sleigh", {}),
    ("rolling_disc", {}),
    ("spring_pendulum", {}),
    ("transmission_line", {"n": 3}),
]
WRAPPER = """#include "{name}.h"
int call(int count, const double *t, const double *x, const double *p, const double *u, double *out)
{{
    int k, status = 0;
    const int nx = {upper}_NX, nu = {upper}_NU, ny = {upper}_NY;
    const int width = nx * nx + nx * nu + ny * nx + ny * nu;
    for (k = 0; k < count; ++k) {{
        double *o = out + k * width;
        status |= {name}(t[k], x + k * nx, p, u + k * (nu > 0 ? nu : 1), o, o + nx * nx,
                         o + nx * nx + nx * nu, o + nx * nx + nx * nu + ny * nx);
    }}
    return status;
}}
"""


def _emit(name: str, overrides: dict[str, float], folder: Path) -> tuple[eomgen.Equations, Path]:
    system = eomgen.load(REPO / "systems" / f"{name}.yaml", overrides)
    eqs = system.derive(base_form(system))
    for path, text in linear_files(eqs, folder).items():
        path.parent.mkdir(parents=True, exist_ok=True)
        path.write_text(text, encoding="utf-8")
    return eqs, folder / f"{eqs.name}_linear" / f"{eqs.name}_linear.h"


def _native(header: Path, name: str) -> ctypes.CDLL:
    library = header.parent / "wrapper.so"
    compile_library(header, WRAPPER.format(name=name, upper=name.upper()), library)
    return ctypes.CDLL(str(library))


@pytest.mark.parametrize("name,overrides", CASES, ids=[c[0] for c in CASES])
def test_emitted_c_equals_numpy_equals_linearize(
    name: str, overrides: dict[str, float], tmp_path: Path
) -> None:
    eqs, header = _emit(name, overrides, tmp_path)
    module: ModuleType = _import(header.with_suffix(".py"), header.stem)
    rng = np.random.default_rng(11)
    count, nx, nu, ny = 12, eqs.nx, len(eqs.channels), len(eqs.outputs)
    x = rng.uniform(0.2, 1.2, size=(count, nx))
    t = rng.uniform(0.0, 1.0, size=count)
    u = rng.uniform(-1, 1, size=(count, max(nu, 1)))
    p = np.asarray(eqs.parameter_defaults, dtype=float)
    a, b, c, d = module.matrices(t, x, p, u[:, :nu] if nu else None)
    width = nx * nx + nx * nu + ny * nx + ny * nu
    out = np.zeros((count, width))
    lib = _native(header, header.stem)

    def ptr(v: np.ndarray) -> ctypes.c_void_p:
        return np.ascontiguousarray(v).ctypes.data_as(ctypes.c_void_p)

    arrays = [np.ascontiguousarray(v, dtype=float) for v in (t, x, p if p.size else np.zeros(1), u)]
    assert lib.call(count, *(ptr(v) for v in arrays), out.ctypes.data_as(ctypes.c_void_p)) == 0
    numpy_flat = np.hstack([m.reshape(count, -1) for m in (a, b, c, d)])
    scale = np.max(np.abs(numpy_flat), axis=1, keepdims=True)
    assert np.all(np.abs(out - numpy_flat) <= 1e-12 * scale)
    for k in range(count):
        lin = linearize(eqs, x[k], p, u[k, :nu], t=float(t[k]))
        for got, want in ((a[k], lin.a), (b[k], lin.b), (c[k], lin.c), (d[k], lin.d)):
            assert np.all(
                np.abs(got - want) <= 1e-11 * max(1.0, float(np.max(np.abs(want), initial=0.0)))
            )


@pytest.mark.parametrize(
    "compiler_name,flags", [("gcc", ["-std=c99", "-x", "c"]), ("g++", ["-std=c++17", "-x", "c++"])]
)
def test_linear_header_compiles_cleanly(
    compiler_name: str, flags: list[str], tmp_path: Path
) -> None:
    if shutil.which(compiler_name) is None:
        pytest.skip(f"{compiler_name} not installed")
    for name, overrides in CASES:
        _, header = _emit(name, overrides, tmp_path)
        command = [
            compiler_name,
            *flags,
            "-Wall",
            "-Wextra",
            "-Wpedantic",
            "-Werror",
            "-fsyntax-only",
            str(header),
        ]
        result = subprocess.run(command, capture_output=True, text=True)
        assert result.returncode == 0, result.stderr


def test_linear_form_refuses_large_systems() -> None:
    system = eomgen.load(REPO / "systems" / "transmission_line.yaml")
    with pytest.raises(eomgen.errors.SpecError, match="at most 64 states"):
        linear_files(system.derive("lagrange"), "unused")


@pytest.mark.parametrize("name", ["sleigh_minimal", "rolling_disc_minimal", "spring_pendulum"])
def test_a_matches_finite_differences_of_the_golden_rhs(name: str) -> None:
    """Away from any equilibrium too (the ∂M/∂x ṡ term): A against central differences of the
    committed NumPy rhs, h = 1e-6, which are good to ~1e-9 relative."""
    golden: ModuleType = _import(REPO / "generated" / name / f"{name}.py", name + "_fd")
    system = eomgen.load(REPO / "systems" / f"{name.removesuffix('_minimal')}.yaml")
    eqs = system.derive(base_form(system))
    rng = np.random.default_rng(3)
    p = golden.DEFAULT_PARAMETERS
    h = 1e-6
    for x in rng.uniform(0.2, 1.2, size=(4, eqs.nx)):
        steps = np.vstack([x + h * np.eye(eqs.nx), x - h * np.eye(eqs.nx)])
        f = golden.rhs(0.0, steps, p)
        numeric = ((f[: eqs.nx] - f[eqs.nx :]) / (2 * h)).T
        exact = linearize(eqs, x, p).a
        assert np.max(np.abs(exact - numeric)) <= 1e-7 * max(1.0, float(np.max(np.abs(exact))))
