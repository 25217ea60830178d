"""The emitted sparse LDLᵀ (eomgen.emit.ldl), run statement by statement in Python on
random sparse symmetric systems, against numpy.linalg.solve; and in C, the fallback to LU
with pivoting when T is indefinite."""

from __future__ import annotations

import re
from pathlib import Path

import numpy as np
import pytest

from eomgen.api import load
from eomgen.check.runner import Checker
from eomgen.emit.ldl import (
    LDL_LIMIT,
    ldl_factor_lines,
    ldl_solve_lines,
    ldl_substitution_lines,
)


class Refused(Exception):
    """The elimination met a pivot of the wrong sign."""


def run_lines(lines: list[str], a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """Interpret the emitted C statements on flat copies of a and b. They use five forms only:
    `X = E;`, `X -= P * Q;`, `X *= Y;`, `X /= Y;` with E a sum `Y - P * Q - ...` (whose first
    term may be a product too) or `1.0 / Y`, and the pivot guard
    `if (!(...)) { _ok = 0; break; }`. As in the emitted functions, only a's structural
    non-zeros on and above the diagonal are filled in: every other cell holds NaN, which
    reading it before writing it would spread to z."""
    given = np.where(np.triu(np.ones_like(a, dtype=bool)) & (a != 0), a, np.nan)
    arrays = {
        "_mat": given.ravel(),
        "z": b.copy(),
        "_d": np.zeros(len(b)),
        "_w": np.zeros(len(b)),
    }
    scalars = {"_r": 0.0}

    def value(token: str) -> float:
        token = token.strip()
        ref = re.fullmatch(r"(\w+)\[(\d+)\]", token)
        if ref:
            return float(arrays[ref.group(1)][int(ref.group(2))])
        return scalars[token] if token in scalars else float(token)

    def assign(target: str, number: float) -> None:
        ref = re.fullmatch(r"(\w+)\[(\d+)\]", target.strip())
        if ref:
            arrays[ref.group(1)][int(ref.group(2))] = number
        else:
            scalars[target.strip()] = number

    def expression(text: str) -> float:
        if text.startswith("1.0 / "):
            return 1.0 / value(text[6:])
        first, *products = text.split(" - ")
        factors = first.split(" * ")
        total = value(factors[0]) * (value(factors[1]) if len(factors) == 2 else 1.0)
        for product in products:
            left, right = product.split(" * ")
            total -= value(left) * value(right)
        return total

    for line in lines:
        guard = re.fullmatch(r"if \(!\((.*)\)\) \{ _ok = 0; break; \}", line)
        if guard:
            d, low, high = re.fullmatch(
                r"(\S+) ([<>]) 0\.0 && \S+ [<>] (-?1\.0e308)", guard.group(1)
            ).groups()
            pivot = value(d)
            if not (pivot > 0.0 if low == ">" else pivot < 0.0) or abs(pivot) >= abs(float(high)):
                raise Refused
            continue
        for statement in filter(None, (part.strip() for part in line.split(";"))):
            target, op, rest = re.fullmatch(r"(\S+) ([-*/]?=) (.*)", statement).groups()
            if op == "=":
                assign(target, expression(rest))
            elif op == "-=":
                left, right = rest.split(" * ")
                assign(target, value(target) - value(left) * value(right))
            elif op == "*=":
                assign(target, value(target) * value(rest))
            else:
                assign(target, value(target) / value(rest))
    return arrays["z"]


def saddle(rng: np.random.Generator, n: int, m: int, density: float) -> np.ndarray:
    """[[M, Aᵀ], [A, 0]] with M sparse SPD and A sparse of full row rank."""
    pattern = rng.random((n, n)) < density
    low = np.tril(rng.standard_normal((n, n)) * pattern, -1)
    mass = low @ low.T + np.diag(rng.uniform(0.5, 2.0, n))
    a = rng.standard_normal((m, n)) * (rng.random((m, n)) < 0.5)
    a[np.arange(m), rng.choice(n, m, replace=False)] += 2.0  # full row rank
    return np.block([[mass, a.T], [a, np.zeros((m, m))]])


@pytest.mark.parametrize("seed", range(12))
def test_sparse_ldl_solves_spd_and_saddle_systems(seed: int) -> None:
    rng = np.random.default_rng(seed)
    n, m = int(rng.integers(1, 8)), int(rng.integers(0, 4))
    matrix = saddle(rng, n, m, density=float(rng.uniform(0.0, 0.6)))
    cells = [(i, j) for i in range(n + m) for j in range(n + m) if matrix[i, j] != 0]
    lines = ldl_solve_lines(n + m, n, cells)
    assert lines is not None
    b = rng.standard_normal(n + m)
    z = run_lines(lines, matrix, b)
    np.testing.assert_allclose(z, np.linalg.solve(matrix, b), rtol=1e-10, atol=1e-12)


def test_wrong_sign_pivot_is_refused_and_limit_respected() -> None:
    indefinite = np.array([[0.2, 1.0], [1.0, 0.0]])  # T = 0.1 x'^2 + x' y': d_1 = -5 < 0
    lines = ldl_solve_lines(2, 2, [(0, 0), (0, 1), (1, 0)])
    assert lines is not None
    with pytest.raises(Refused):
        run_lines(lines, indefinite, np.ones(2))
    dense = [(i, j) for i in range(40) for j in range(40)]
    assert ldl_solve_lines(40, 40, dense) is None  # 40³/6 updates exceed LDL_LIMIT
    assert LDL_LIMIT < 40**3 // 6


def test_indefinite_kinetic_energy_falls_back_to_pivoting_lu(tmp_path: Path) -> None:
    """A regular but indefinite T (M = [[0.2, cos x], [cos x, 0]], d_1 = −5 cos² x < 0):
    the emitted C still solves M z = F, through the fallback."""
    path = tmp_path / "indefinite.yaml"
    path.write_text(
        "name: indefinite\ncoordinates: [x, y]\n"
        "kinetic: x_dot**2/10 + cos(x)*x_dot*y_dot\npotential: x**2/2 + y**2 + x*y/4\n",
        encoding="utf-8",
    )
    system = load(path)
    eqs = system.derive()
    checker = Checker(system, eqs, tmp_path / "code")
    x = np.random.default_rng(3).uniform(-1, 1, size=(8, 4))
    t, p, u = np.zeros(8), np.zeros(0), np.zeros((8, 0))
    rhs, status, _ = checker.native.evaluate("rhs", t, x, p, u)
    assert status == 0
    mass = checker.native.batch("mass_matrix", t, x, p, u)
    forcing = checker.native.batch("forcing", t, x, p, u)
    for k in range(8):
        expected = np.linalg.solve(mass[k].reshape(2, 2), forcing[k])
        np.testing.assert_allclose(rhs[k, 2:], expected, rtol=1e-13)


@pytest.mark.parametrize("seed", range(6))
def test_block_substitutions_solve_each_block_of_a_block_diagonal_matrix(seed: int) -> None:
    """The two-stage forms: one factorisation of diag(M, [[M, Aᵀ], [A, 0]]), then the first
    block alone and the second block alone, as the hamilton form of a constrained system."""
    rng = np.random.default_rng(100 + seed)
    n, m = int(rng.integers(1, 6)), int(rng.integers(0, 3))
    inner = saddle(rng, n, m, density=0.4)
    size = 2 * n + m
    matrix = np.zeros((size, size))
    matrix[:n, :n] = inner[:n, :n]
    matrix[n:, n:] = inner
    cells = [(i, j) for i in range(size) for j in range(size) if matrix[i, j] != 0]
    factor = ldl_factor_lines(size, 2 * n, cells)
    assert factor is not None
    b = rng.standard_normal(size)
    first = run_lines(factor + ldl_substitution_lines(size, cells, 0, n), matrix, b)
    np.testing.assert_allclose(first[:n], np.linalg.solve(matrix[:n, :n], b[:n]), rtol=1e-10)
    np.testing.assert_array_equal(first[n:], b[n:])  # the second block is not touched
    second = run_lines(factor + ldl_substitution_lines(size, cells, n, size), matrix, b)
    np.testing.assert_allclose(second[n:], np.linalg.solve(inner, b[n:]), rtol=1e-10, atol=1e-12)
    with pytest.raises(ValueError, match="coupled"):
        ldl_substitution_lines(n + m, [(0, n)] if m else [(0, 0), (0, 1)], 0, 1)


def test_two_stage_fallback_to_pivoting_lu(tmp_path: Path) -> None:
    """The indefinite T above with an output that needs q̈: its hamilton form solves in two
    stages, and the LU fallback of each stage gives the NumPy module's z."""
    path = tmp_path / "indefinite.yaml"
    path.write_text(
        "name: indefinite\ncoordinates: [x, y]\n"
        "kinetic: x_dot**2/10 + cos(x)*x_dot*y_dot\npotential: x**2/2 + y**2 + x*y/4\n"
        "outputs:\n  acc: x_ddot\n",
        encoding="utf-8",
    )
    system = load(path)
    eqs = system.derive("hamilton")
    assert eqs.first_block == 2
    checker = Checker(system, eqs, tmp_path / "code")
    x = np.random.default_rng(5).uniform(-1, 1, size=(8, 4))
    t, p, u = np.zeros(8), np.zeros(0), np.zeros((8, 0))
    for function in ("rhs", "outputs", "forcing"):
        native, status, _ = checker.native.evaluate(function, t, x, p, u)
        assert status == 0
        want = np.asarray(getattr(checker.module, function)(t, x)).reshape(8, -1)
        np.testing.assert_allclose(native, want, rtol=1e-12, atol=1e-12)
