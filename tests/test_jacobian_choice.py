"""`eomgen derive --jacobians` (render's `jacobians`): the emitted code holds the sparse
Jacobians by the arguments asked for and no others, or none; what it holds equals what the
full emission computes (C and NumPy), and a header without Jacobians compiles warning-free."""

from __future__ import annotations

import ctypes
import importlib.util
import subprocess
import sys
from pathlib import Path
from types import ModuleType

import numpy as np
import pytest
from conftest import REPO

from eomgen.api import load
from eomgen.check import native
from eomgen.emit.render import render

SYSTEM = REPO / "systems" / "cart_pole.yaml"  # has input channels, so every argument counts
WRAPPER = """#include "{name}.h"
#define EXPORT __attribute__((visibility("default")))
EXPORT int values(const double *x, const double *p, const double *u, double *out, double *dx)
{{
    int status = {name}_rhs(0.3, x, p, u, dx);
    {call}
    return status;
}}
"""
STRICT = ("-std=c99", "-Wall", "-Wextra", "-Werror", "-pedantic", "-c")


def _emit(folder: Path, jacobians: tuple[str, ...]) -> tuple[ModuleType, str, str]:
    eqs = load(SYSTEM).derive()
    files = render(eqs, ("c", "numpy"), "double", jacobians)
    folder.mkdir(parents=True, exist_ok=True)
    for name, text in files.items():
        (folder / name).write_text(text, encoding="utf-8")
    spec = importlib.util.spec_from_file_location(f"choice_{folder.name}", folder / "cart_pole.py")
    assert spec is not None and spec.loader is not None
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module, files["cart_pole.h"], files["cart_pole.py"]


@pytest.fixture(scope="module")
def full(tmp_path_factory: pytest.TempPathFactory) -> tuple[ModuleType, str, str]:
    return _emit(tmp_path_factory.mktemp("full"), ("x", "u", "p"))


def _states(module: ModuleType) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    rng = np.random.default_rng(11)
    x = rng.uniform(-1, 1, size=(5, module.NX))
    u = rng.uniform(-1, 1, size=(5, module.NU))
    return x, module.DEFAULT_PARAMETERS, u


def test_only_the_jacobian_asked_for_is_emitted_and_it_equals_the_full_ones(
    tmp_path: Path, full: tuple[ModuleType, str, str]
) -> None:
    whole, _, _ = full
    module, header, text = _emit(tmp_path / "u", ("u",))
    assert hasattr(module, "jacobian_u") and hasattr(module, "to_dense")
    assert not hasattr(module, "jacobian_x") and not hasattr(module, "jacobian_p")
    assert "cart_pole_jacobian_u(" in header and "cart_pole_jacobian_x(" not in header
    assert "cart_pole_jacobian_p(" not in header and "CART_POLE_JAC_X_NNZ" not in header
    assert "sparse Jacobian jacobian_u," in text
    x, p, u = _states(module)
    np.testing.assert_array_equal(module.JAC_U_ROWS, whole.JAC_U_ROWS)
    np.testing.assert_array_equal(module.JAC_U_COLS, whole.JAC_U_COLS)
    np.testing.assert_allclose(module.jacobian_u(0.3, x, p, u), whole.jacobian_u(0.3, x, p, u))
    # the C function of the smaller header gives the same values
    source = WRAPPER.format(
        name="cart_pole", call="status |= cart_pole_jacobian_u(0.3, x, p, u, out);"
    )
    library = tmp_path / "u" / "choice.so"
    native.compile_library(tmp_path / "u" / "cart_pole.h", source, library)
    lib = ctypes.CDLL(str(library))
    out, dx = np.zeros(module.JAC_U_NNZ), np.zeros(module.NX)
    pointers = [np.ascontiguousarray(a, dtype=float) for a in (x[0], p, u[0])]
    status = lib.values(*(ctypes.c_void_p(a.ctypes.data) for a in (*pointers, out, dx)))
    assert status == 0
    np.testing.assert_allclose(out, whole.jacobian_u(0.3, x[0], p, u[0]), rtol=1e-12, atol=1e-14)
    np.testing.assert_allclose(dx, whole.rhs(0.3, x[0], p, u[0]), rtol=1e-12, atol=1e-14)


def test_without_jacobians_the_code_holds_the_equations_alone(
    tmp_path: Path, full: tuple[ModuleType, str, str]
) -> None:
    whole, full_header, _ = full
    module, header, text = _emit(tmp_path / "none", ())
    assert "jacobian" not in header.lower() and "jacobian" not in text.lower()
    assert len(header) < len(full_header) / 1.5
    x, p, u = _states(module)
    np.testing.assert_array_equal(module.rhs(0.3, x, p, u), whole.rhs(0.3, x, p, u))
    source = tmp_path / "none" / "main.c"
    source.write_text('#include "cart_pole.h"\nint main(void) { return 0; }\n', encoding="utf-8")
    built = subprocess.run(
        [native.compiler(), *STRICT, str(source), "-o", str(tmp_path / "none" / "main.o")],
        capture_output=True,
        text=True,
    )
    assert built.returncode == 0, built.stderr


def _derive(*arguments: str) -> subprocess.CompletedProcess[str]:
    command = [sys.executable, "-m", "eomgen.cli", "derive", *arguments, str(SYSTEM)]
    return subprocess.run(command, capture_output=True, text=True)


def test_the_cli_refuses_an_unknown_argument_and_writes_nothing(tmp_path: Path) -> None:
    out = tmp_path / "out"
    run = _derive("--jacobians", "x,q", "-o", str(out))
    assert run.returncode != 0 and not out.exists()
    assert "--jacobians: no Jacobian by 'q'" in run.stderr and "Traceback" not in run.stderr
    run = _derive("--jacobians", " , ", "-o", str(out))
    assert run.returncode != 0 and not out.exists()
    assert "--jacobians: empty" in run.stderr and "Traceback" not in run.stderr
    run = _derive("-q", "--jacobians", "none", "-o", str(out))
    assert run.returncode == 0, run.stderr
    assert "jacobian" not in (out / "cart_pole" / "cart_pole.h").read_text(encoding="utf-8")
