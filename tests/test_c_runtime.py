"""Behaviour of the emitted C beyond agreement: singular M, the factor-once path."""

from __future__ import annotations

import subprocess
from pathlib import Path

import numpy as np
from conftest import REPO, golden_compiled

from eomgen.check.native import compiler
from eomgen.compiled import CompiledModel


def _native(name: str) -> CompiledModel:
    return golden_compiled(REPO / "generated" / name / f"{name}.h")


def test_diagonal_mass_matrix_singular_state_returns_status_1() -> None:
    native = _native("spring_pendulum")
    p = np.array([1.0, 40.0, 1.0, 9.81])  # r0 = 1: at r = -1 the bob sits on the pivot, M_theta = 0
    x = np.array([[-1.0, 0.3, 0.0, 0.1], [0.2, 0.3, 0.0, 0.1]])
    _, status, _ = native.evaluate("rhs", np.zeros(1), x[:1], p, np.zeros((1, 0)))
    assert status == 1
    _, status, _ = native.evaluate("rhs", np.zeros(1), x[1:], p, np.zeros((1, 0)))
    assert status == 0


def test_dense_mass_matrix_singular_state_returns_status_1() -> None:
    native = _native("pendulum_free_pivot")
    p = np.array([1.0, 0.0, 0.8, 9.81])  # no carriage mass: M is singular at theta = 0
    x = np.array([[0.0, 0.0, 0.1, 0.2]])
    _, status, _ = native.evaluate("rhs", np.zeros(1), x, p, np.zeros((1, 0)))
    assert status == 1
    _, status, _ = native.evaluate("outputs", np.zeros(1), x, p, np.zeros((1, 0)))
    assert status == 0  # the outputs of this system need no accelerations


def test_constant_mass_matrix_is_factored_once(tmp_path: Path) -> None:
    """two_mass_relative has a dense constant M: the header offers mass_factor + rhs_factored,
    and the factored path gives the same derivative as _rhs at many states."""
    source = tmp_path / "factored.c"
    source.write_text(
        f'#include <stdio.h>\n#include "{REPO}/generated/two_mass_relative/two_mass_relative.h"\n'
        "int main(void) {\n"
        "  double p[TWO_MASS_RELATIVE_NP] = TWO_MASS_RELATIVE_DEFAULT_PARAMETERS;\n"
        "  double lu[TWO_MASS_RELATIVE_NQ * TWO_MASS_RELATIVE_NQ], a[4], b[4], x[4], worst = 0.0;\n"
        "  int piv[TWO_MASS_RELATIVE_NQ], k, i;\n"
        "  if (two_mass_relative_mass_factor(p, lu, piv) != 0) return 2;\n"
        "  for (k = 0; k < 100; ++k) {\n"
        "    for (i = 0; i < 4; ++i) x[i] = 0.01 * k - 0.3 * i;\n"
        "    two_mass_relative_rhs(0.0, x, p, 0, a);\n"
        "    two_mass_relative_rhs_factored(0.0, x, p, 0, lu, piv, b);\n"
        "    for (i = 0; i < 4; ++i) worst = fabs(a[i] - b[i]) > worst ? fabs(a[i] - b[i]) : worst;\n"
        "  }\n"
        '  printf("%g\\n", worst);\n'
        "  return worst == 0.0 ? 0 : 1;\n}\n"
    )
    exe = tmp_path / "factored"
    subprocess.run(
        [
            compiler(),
            "-std=c99",
            "-Wall",
            "-Wextra",
            "-Wpedantic",
            "-Werror",
            str(source),
            "-o",
            str(exe),
            "-lm",
        ],
        check=True,
    )
    assert subprocess.run([str(exe)]).returncode == 0


def test_example_program_builds_and_runs() -> None:
    result = subprocess.run(
        ["make", "-s", "-C", str(REPO / "examples"), "run"], capture_output=True, text=True
    )
    assert result.returncode == 0, result.stdout + result.stderr
    assert "energy drift" in result.stdout
