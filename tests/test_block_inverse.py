"""The block lower triangular form of a matrix's pattern (eomgen.derive.triangular) and the
inverse built on it (eomgen.derive.inverse): the blocks of hand-made patterns, A⁻¹A = I at
random values for trigonometric matrices whose block determinants vary, and a rolling disc
whose dependent-speed columns A_d are block triangular, not block diagonal, through the
minimal form against the multiplier form."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest
import sympy
from conftest import REPO
from sympy import cos, sin
from sympy.matrices.exceptions import NonInvertibleMatrixError

from eomgen.api import load
from eomgen.check.runner import check_system
from eomgen.compiled import compile_equations
from eomgen.derive.inverse import inverse, inverse_over_determinants
from eomgen.derive.minimal import dependent_speeds
from eomgen.derive.triangular import Block, triangular_blocks

q1, q2, q3, q4 = ANGLES = sympy.symbols("q1:5")
a, b, c, d = PARAMETERS = sympy.symbols("a b c d")


def _pattern(rows: list[str]) -> sympy.Matrix:
    """A matrix with a distinct symbol wherever the row string has 'x', zero at '.'."""
    return sympy.Matrix(
        [
            [sympy.Symbol(f"e{i}{j}") if ch == "x" else 0 for j, ch in enumerate(row)]
            for i, row in enumerate(rows)
        ]
    )


def _scrambled(lower: sympy.Matrix, rows: list[int], cols: list[int]) -> sympy.Matrix:
    """A with A[rows[i], cols[j]] = lower[i, j]."""
    result = sympy.zeros(*lower.shape)
    for i in range(lower.rows):
        for j in range(lower.cols):
            result[rows[i], cols[j]] = lower[i, j]
    return result


def _assert_lower_triangular(matrix: sympy.Matrix, blocks: list[Block]) -> None:
    """Square blocks partitioning rows and columns, no non-zero above the diagonal blocks."""
    n = matrix.rows
    assert all(len(blk.rows) == len(blk.cols) for blk in blocks)
    assert sorted(i for blk in blocks for i in blk.rows) == list(range(n))
    assert sorted(j for blk in blocks for j in blk.cols) == list(range(n))
    for k, blk in enumerate(blocks):
        for later in blocks[k + 1 :]:
            assert all(matrix[i, j] == 0 for i in blk.rows for j in later.cols)


# the bicycle's pattern 1-2-2, each diagonal block full (a 2 × 2 block with a zero would be
# triangular itself, and split)
LOWER_1_2_2 = ["x....", "xxx..", "xxx..", "xxxxx", "x.xxx"]
ROWS, COLS = [3, 0, 4, 1, 2], [2, 4, 0, 3, 1]  # not the identity: A[ROWS[i], COLS[j]] = L[i, j]


def test_a_scrambled_triangular_pattern_gives_its_blocks_in_order() -> None:
    matrix = _scrambled(_pattern(LOWER_1_2_2), ROWS, COLS)
    blocks = triangular_blocks(matrix)
    _assert_lower_triangular(matrix, blocks)
    expected = [((0,), (0,)), ((1, 2), (1, 2)), ((3, 4), (3, 4))]  # in L's rows and columns
    assert [
        (tuple(sorted(ROWS[i] for i in r)), tuple(sorted(COLS[j] for j in k))) for r, k in expected
    ] == [(blk.rows, blk.cols) for blk in blocks]
    assert [i for blk in blocks for i in blk.rows] != list(range(5))  # a real permutation


def test_a_triangular_pattern_splits_into_its_finest_blocks() -> None:
    """Lower triangular with a non-zero diagonal: five 1 × 1 blocks, dependencies first (the
    order of L's rows 2 and 3, which do not depend on each other, is not fixed)."""
    matrix = _scrambled(_pattern(["x....", "xx...", ".xx..", "x..x.", "...xx"]), ROWS, COLS)
    blocks = triangular_blocks(matrix)
    _assert_lower_triangular(matrix, blocks)
    assert {(blk.rows, blk.cols) for blk in blocks} == {((r,), (k,)) for r, k in zip(ROWS, COLS)}


def test_the_matching_moves_a_row_to_free_a_column() -> None:
    """Row 0 takes column 0 first; row 1 has only column 0, so row 0 moves to column 1 (an
    augmenting path), and row 1's block comes first (row 0 depends on it)."""
    blocks = triangular_blocks(_pattern(["xx", "x."]))
    assert [(blk.rows, blk.cols) for blk in blocks] == [((1,), (0,)), ((0,), (1,))]


def test_a_block_diagonal_pattern_gives_its_components() -> None:
    matrix = _pattern(["x..x", ".xx.", ".xx.", "x..x"])
    blocks = triangular_blocks(matrix)
    _assert_lower_triangular(matrix, blocks)
    assert {(blk.rows, blk.cols) for blk in blocks} == {((0, 3), (0, 3)), ((1, 2), (1, 2))}
    permutation = triangular_blocks(_pattern([".x.", "..x", "x.."]))  # three 1 × 1 blocks
    assert {(blk.rows, blk.cols) for blk in permutation} == {
        ((0,), (1,)),
        ((1,), (2,)),
        ((2,), (0,)),
    }


def test_a_dense_pattern_is_one_block() -> None:
    """Every row reaches every column: one block, even with zeros (a cyclic pattern)."""
    for rows in (["xxx", "xxx", "xxx"], ["xx.", ".xx", "x.x"]):
        assert [(blk.rows, blk.cols) for blk in triangular_blocks(_pattern(rows))] == [
            ((0, 1, 2), (0, 1, 2))
        ]


@pytest.mark.parametrize(
    "rows",
    [
        ["xx..", "xx..", "xx..", "xxxx"],  # three rows in two columns (no zero row or column)
        ["x..", ".x.", "x.."],  # a zero column
        ["xxx", "...", "xxx"],  # a zero row
    ],
)
def test_a_structurally_singular_matrix_raises(rows: list[str]) -> None:
    matrix = _pattern(rows)
    with pytest.raises(NonInvertibleMatrixError, match="structurally singular"):
        triangular_blocks(matrix)
    with pytest.raises(NonInvertibleMatrixError):
        inverse(matrix)


def test_a_numerically_singular_block_raises() -> None:
    with pytest.raises(NonInvertibleMatrixError, match="singular"):
        inverse(sympy.Matrix([[sin(q1), 0], [cos(q1), sin(q2) ** 2 + cos(q2) ** 2 - 1]]))
    with pytest.raises(NonInvertibleMatrixError, match="singular"):
        inverse(sympy.Matrix([[1, 0, 0], [a, sin(q1), cos(q1)], [b, 2 * sin(q1), 2 * cos(q1)]]))


def _bicycle_like() -> sympy.Matrix:
    """The 1-2-2 pattern above with trigonometric entries, scrambled: every diagonal block's
    determinant varies with the angles."""
    lower = sympy.Matrix(
        [
            [a * cos(q2) * sin(q3) + b * sin(q2) * cos(q4) + 2, 0, 0, 0, 0],
            [c * sin(q1) * cos(q3), 1 + b * sin(q2) * sin(q4), a * cos(q1), 0, 0],
            [d * cos(q1) * sin(q2), c * sin(q4), b * cos(q2 + q3), 0, 0],
            [a * sin(q3), cos(q1), sin(q1), c * cos(q2) + d * sin(q3), d * cos(q1 + q4)],
            [b * cos(q3) * sin(q4), 0, cos(q1), a * sin(q2) * sin(q3) - cos(q4), b * sin(q1)],
        ]
    )
    assert _pattern(LOWER_1_2_2).applyfunc(lambda e: e != 0) == lower.applyfunc(lambda e: e != 0)
    return _scrambled(lower, ROWS, COLS)


# each with its number of diagonal blocks that are not orthogonal (one w each)
MATRICES = {
    "bicycle-like 5 x 5": (_bicycle_like(), 3),
    "triangular 3 x 3": (
        sympy.Matrix(
            [[0, cos(q1), 0], [1, sin(q2), cos(q3)], [0, sin(q1) * a, sin(q3) + 2 * cos(q2)]]
        ),
        2,  # cos(q1) and sin(q3) + 2 cos(q2); the 1 is orthogonal
    ),
    "rotation then a varying block": (
        sympy.Matrix(
            [
                [cos(q1), -sin(q1), 0, 0],
                [sin(q1), cos(q1), 0, 0],
                [a * sin(q2), 0, b + cos(q3), sin(q2)],
                [0, cos(q4), c * sin(q3), d + sin(q4)],
            ]
        ),
        1,
    ),
}


def _evaluate(expr: sympy.Matrix, point: dict[sympy.Symbol, float]) -> np.ndarray:
    return np.array(expr.xreplace(point).evalf(30), dtype=float)


@pytest.mark.parametrize("name", list(MATRICES))
def test_the_inverse_times_the_matrix_is_the_identity(name: str) -> None:
    """A⁻¹A = AA⁻¹ = I to 1e-12 at random angles and parameters, with each w put back as 1/D,
    one w per diagonal block that is not orthogonal; the zero blocks of the triangular
    inverse are exact zeros."""
    matrix, varying_blocks = MATRICES[name]
    inv, reciprocals = inverse_over_determinants(matrix, set(ANGLES))
    blocks = triangular_blocks(matrix)
    assert len(reciprocals) == varying_blocks
    assert all(not (det.free_symbols & set(reciprocals)) for det in reciprocals.values())
    for k, blk in enumerate(blocks):  # A⁻¹ maps block j's rows to block k's columns, j ≤ k
        for later in blocks[k + 1 :]:
            assert all(inv[col, row] == 0 for col in blk.cols for row in later.rows)
    back = inv.xreplace({w: 1 / det for w, det in reciprocals.items()})
    rng = np.random.default_rng(17)
    for _ in range(4):
        point = dict(zip(ANGLES, rng.uniform(-1.5, 1.5, 4)))
        point.update(zip(PARAMETERS, rng.uniform(0.3, 1.5, 4)))
        a_num, inv_num = _evaluate(matrix, point), _evaluate(back, point)
        eye = np.eye(matrix.rows)
        assert np.max(np.abs(inv_num @ a_num - eye)) <= 1e-12
        assert np.max(np.abs(a_num @ inv_num - eye)) <= 1e-12


def test_without_varying_symbols_the_inverse_has_no_reciprocals() -> None:
    matrix = MATRICES["triangular 3 x 3"][0]
    inv, reciprocals = inverse_over_determinants(matrix, frozenset())
    assert reciprocals == {}
    point = {q1: 0.3, q2: -0.8, q3: 1.1, a: 0.7}
    product = _evaluate(inv, point) @ _evaluate(matrix, point)
    assert np.max(np.abs(product - np.eye(3))) <= 1e-12


# each test system: its dependent speeds, the constraints of each diagonal block of its A_d
# in order, and how many of those blocks have a varying determinant
DISCS = {
    "disc_spin_eliminated": (["x", "phi", "theta"], [["contact"], ["roll_y"], ["roll_x"]], 2),
    "disc_roll_spin_eliminated": (["z", "phi", "theta"], [["roll_x", "roll_y"], ["contact"]], 1),
}


def _disc(name: str) -> Path:
    return REPO / "tests" / "block_systems" / f"{name}.yaml"


@pytest.mark.parametrize("name", list(DISCS))
def test_the_disc_s_dependent_columns_are_triangular_not_diagonal(name: str) -> None:
    """The test systems' A_d: the blocks in order, with a non-zero below the diagonal blocks
    (so not block diagonal), and one reciprocal symbol per varying determinant."""
    speeds, rows, varying = DISCS[name]
    model = load(_disc(name)).model
    cons = model.constraints.constraints
    dependent = dependent_speeds(model)
    assert [model.coordinates[j].name for j in dependent] == speeds
    a_d = sympy.Matrix([[con.row[j] for j in dependent] for con in cons])
    blocks = triangular_blocks(a_d)
    names = [con.name for con in cons]
    assert [[names[i] for i in blk.rows] for blk in blocks] == rows
    off_diagonal_blocks = [
        (i, j)
        for i in range(3)
        for j in range(3)
        if not any(i in b.rows and j in b.cols for b in blocks)
    ]
    assert any(a_d[i, j] != 0 for i, j in off_diagonal_blocks)
    _, reciprocals = inverse_over_determinants(a_d, {c.q for c in model.coordinates})
    assert len(reciprocals) == varying


@pytest.mark.parametrize("name", list(DISCS))
def test_the_disc_s_checks_pass_with_the_minimal_form_agreeing(name: str) -> None:
    """The file's checks, its agree_forms rows (minimal = multipliers) among them."""
    results = check_system(load(_disc(name)))
    failed = [f"{r.check}: {r.error:.3g} > {r.tol:.3g}" for r in results if not r.passed]
    assert not failed, failed
    assert sum("q(t) of minimal = multipliers" in r.check for r in results) == 2


def _disc_constraints(q: np.ndarray, r: float) -> np.ndarray:
    """A(q) of the rows roll_x, roll_y, contact in (x, y, z, psi, phi, theta), written out."""
    _, _, _, psi, phi, _ = q
    cs, ss, cf, sf = np.cos(psi), np.sin(psi), np.cos(phi), np.sin(phi)
    return np.array(
        [
            [1, 0, 0, -r * cs * cf, r * ss * sf, -r * cs],
            [0, 1, 0, -r * ss * cf, -r * cs * sf, -r * ss],
            [0, 0, 1, 0, r * cf, 0],
        ]
    )


@pytest.mark.parametrize("name", list(DISCS))
def test_the_disc_s_minimal_form_agrees_with_the_multiplier_form_pointwise(name: str) -> None:
    """At random states on the constraints (dependent speeds solved here from A(q) written
    out): the minimal form's q̇, ṡ, multipliers and energy are the multiplier form's."""
    system = load(_disc(name))
    r = 0.025  # the file's radius
    full, reduced = system.derive("multipliers"), system.derive("minimal")
    full_c, reduced_c = compile_equations(full), compile_equations(reduced)
    dependent = dependent_speeds(system.model)
    independent = [j for j in range(6) if j not in dependent]
    rng = np.random.default_rng(23)
    for _ in range(10):
        psi, phi = rng.uniform(0.4, 2.7), rng.uniform(1.8, 2.9)
        x, y, theta = rng.uniform(-1, 1, 3)
        q = np.array([x, y, -r * np.sin(phi), psi, phi, theta])
        qd = np.zeros(6)
        qd[independent] = rng.uniform(-0.5, 0.5, 3)
        a_q = _disc_constraints(q, r)
        qd[dependent] = np.linalg.solve(a_q[:, dependent], -a_q[:, independent] @ qd[independent])
        f_full = full_c.rhs(0.0, np.concatenate([q, qd]))
        f_reduced = reduced_c.rhs(0.0, np.concatenate([q, qd[independent]]))
        scale = np.max(np.abs(qd))
        np.testing.assert_allclose(f_reduced[:6], qd, rtol=1e-12, atol=1e-12 * scale)
        accel = f_full[6:][independent]
        np.testing.assert_allclose(f_reduced[6:], accel, rtol=1e-10, atol=1e-10 * scale)
        y_full = dict(zip(full.outputs, full_c.outputs(0.0, np.concatenate([q, qd]))))
        y_red = dict(
            zip(reduced.outputs, reduced_c.outputs(0.0, np.concatenate([q, qd[independent]])))
        )
        for output in ("lambda_roll_x", "lambda_roll_y", "lambda_contact", "energy"):
            assert y_red[output] == pytest.approx(y_full[output], rel=1e-10, abs=1e-12)
