"""Symbolic inverses of the small kinematic matrices (αᵀ of a quasi-velocity map, A_d of the
dependent speeds) — never of a mass matrix. Their structure is used: rows and columns are
permuted to a block lower triangular form P A Q (eomgen.derive.triangular), only the diagonal
blocks are inverted, and the rest of the inverse follows by block forward substitution. An
orthogonal block (a rotation) is inverted by transposing it; the orthogonality test and the
determinant use the exact sin² + cos² = 1 reduction of eomgen.derive.trig.

A block whose determinant D varies with the state (the loop of a four-bar linkage, the
contact rows of a rolling wheel) can be returned as adj(block)·w with a fresh symbol w
standing for 1/D: everything built from it then stays polynomial in the w's, and the
rational-function arithmetic of the reduction (a greatest common divisor per sum, with D and
its powers in every denominator) never starts. Each D is the determinant of one diagonal
block, a function of the matrix entries alone, free of every w."""

from __future__ import annotations

from collections.abc import Set

import sympy
from sympy.matrices.exceptions import NonInvertibleMatrixError

from eomgen.derive.triangular import Block, triangular_blocks
from eomgen.derive.trig import reduce_in, trig_reduce


def inverse(matrix: sympy.Matrix) -> sympy.Matrix:
    """matrix⁻¹, block by block, each entry simplified."""
    return inverse_over_determinants(matrix, frozenset())[0]


def inverse_over_determinants(
    matrix: sympy.Matrix, varying: Set[sympy.Symbol]
) -> tuple[sympy.Matrix, dict[sympy.Symbol, sympy.Expr]]:
    """(matrix⁻¹, {w: D}) in the matrix's own row and column order.

    With A_kl the block of the rows of diagonal block k and the columns of block l, P A Q is
    block lower triangular (A_kl = 0 for l > k), and so is its inverse X = Qᵀ A⁻¹ Pᵀ. From
    Σ_l A_kl X_lj = δ_kj I, block row by block row (forward substitution):

        X_kk = A_kk⁻¹,    X_kj = −A_kk⁻¹ Σ_{j ≤ l < k} A_kl X_lj   (j < k),    X_kj = 0 (j > k)

    and A⁻¹ = Q X P: the entry of X_kj at (a, b) is A⁻¹ at (column a of block k, row b of
    block j). A diagonal block is inverted by transposing it if it is orthogonal, else as
    adj(A_kk)/D_kk, or as adj(A_kk)·w_k with a fresh symbol w_k for 1/D_kk when D_kk contains
    a symbol of `varying`. A product of several w's (X_kj with j < k holds w_k w_l …) stays
    polynomial in them: each entry is reduced per monomial in the w's. Raises
    NonInvertibleMatrixError for a structurally or symbolically singular matrix."""
    order = triangular_blocks(matrix)
    reciprocals: dict[sympy.Symbol, sympy.Expr] = {}
    diagonal = [_block_inverse(_part(matrix, b, b), varying, reciprocals) for b in order]
    symbols = list(reciprocals)
    x: dict[tuple[int, int], sympy.Matrix] = {}
    for k, row_block in enumerate(order):
        x[k, k] = diagonal[k]
        for j in range(k):
            total = sympy.zeros(len(row_block.rows), len(order[j].rows))
            for l in range(j, k):
                a_kl = _part(matrix, row_block, order[l])
                if (l, j) in x and not _structurally_zero(a_kl):
                    total += a_kl * x[l, j]
            if _structurally_zero(total):
                continue
            x_kj = (-diagonal[k] * total).applyfunc(lambda e: reduce_in(e, symbols))
            if not _structurally_zero(x_kj):
                x[k, j] = x_kj
    n = matrix.rows
    result = sympy.zeros(n, n)
    for (k, j), x_kj in x.items():
        for a, col in enumerate(order[k].cols):
            for b, row in enumerate(order[j].rows):
                result[col, row] = x_kj[a, b]
    return result, reciprocals


def _block_inverse(
    block: sympy.Matrix, varying: Set[sympy.Symbol], reciprocals: dict[sympy.Symbol, sympy.Expr]
) -> sympy.Matrix:
    """block⁻¹: blockᵀ if blockᵀ block = I; else adj(block)/D, or adj(block)·w with a fresh w
    recorded as {w: D} in `reciprocals` when D = det(block) contains a symbol of `varying`."""
    if (block.T * block - sympy.eye(block.rows)).applyfunc(trig_reduce).is_zero_matrix:
        return block.T
    det = trig_reduce(block.det())
    if det == 0:
        raise NonInvertibleMatrixError("the matrix is singular")
    if det.free_symbols & varying:
        w = sympy.Dummy(f"w{len(reciprocals)}")
        reciprocals[w] = det
        return block.adjugate().applyfunc(trig_reduce) * w
    return (block.adjugate() / det).applyfunc(trig_reduce)


def _part(matrix: sympy.Matrix, rows: Block, cols: Block) -> sympy.Matrix:
    """The entries of `matrix` in the rows of block `rows` and the columns of block `cols`."""
    return matrix.extract(list(rows.rows), list(cols.cols))


def _structurally_zero(matrix: sympy.Matrix) -> bool:
    """Whether every entry is exactly zero (no simplification is attempted)."""
    return all(entry == 0 for entry in matrix)
