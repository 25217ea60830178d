"""Symbolic inverses of the small kinematic matrices (αᵀ of a quasi-velocity map, A_d of the
dependent speeds) — never of a mass matrix. Block-diagonal structure is used, and an
orthogonal block (a rotation) is inverted by transposing it; the orthogonality test and
the determinant use the exact sin² + cos² = 1 reduction of eomgen.derive.trig."""

from __future__ import annotations

import sympy
from sympy.matrices.exceptions import NonInvertibleMatrixError

from eomgen.derive.trig import trig_reduce


def blocks(matrix: sympy.Matrix) -> list[list[int]]:
    """Index groups of the connected components of the matrix's non-zero pattern."""
    n = matrix.rows
    parent = list(range(n))

    def find(i: int) -> int:
        while parent[i] != i:
            parent[i] = parent[parent[i]]
            i = parent[i]
        return i

    for i in range(n):
        for j in range(n):
            if matrix[i, j] != 0:
                parent[find(i)] = find(j)
    groups: dict[int, list[int]] = {}
    for i in range(n):
        groups.setdefault(find(i), []).append(i)
    return sorted(groups.values())


def inverse(matrix: sympy.Matrix) -> sympy.Matrix:
    """matrix⁻¹, block by block, each block simplified."""
    n = matrix.rows
    result = sympy.zeros(n, n)
    for group in blocks(matrix):
        block = matrix.extract(group, group)
        if (block.T * block - sympy.eye(len(group))).applyfunc(trig_reduce).is_zero_matrix:
            inv = block.T
        else:
            det = trig_reduce(block.det())
            if det == 0:
                raise NonInvertibleMatrixError("the matrix is singular")
            inv = (block.adjugate() / det).applyfunc(trig_reduce)
        for a, i in enumerate(group):
            for b, j in enumerate(group):
                result[i, j] = inv[a, b]
    return result
