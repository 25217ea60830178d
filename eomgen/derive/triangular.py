"""The block-triangular form of a square matrix from its non-zero pattern alone (an entry that
is exactly zero is a structural zero, any other entry is taken to be non-zero).

For a structurally nonsingular n × n matrix A there are permutations P (of the rows) and
Q (of the columns) with

    P A Q = [ A₁₁                 ]
            [ A₂₁  A₂₂            ]
            [  ⋮         ⋱        ]
            [ A_K1  A_K2  …  A_KK ]

block lower triangular, every diagonal block square and as small as the pattern allows (the
fine Dulmage–Mendelsohn decomposition of a square matrix). It is found in two steps:

1. a maximum matching of rows to columns over the non-zero entries, grown one row at a
   time by augmenting paths (Kuhn). A row that no augmenting path can match means no
   permutation puts non-zeros all along the diagonal: det A is zero for every value of the
   entries (structural singularity, by the Frobenius–König theorem);
2. the strongly connected components (Tarjan) of the directed graph on the rows with an
   edge i → k wherever row i has a non-zero in the column matched to row k. A component's
   rows and their matched columns are one diagonal block; Tarjan completes a component only
   after every component it reaches, so in completion order row block k has non-zeros only
   in the column blocks l ≤ k.
"""

from __future__ import annotations

from dataclasses import dataclass

import sympy
from sympy.matrices.exceptions import NonInvertibleMatrixError


@dataclass(frozen=True)
class Block:
    """One diagonal block: the rows and the columns of the matrix it takes (equally many)."""

    rows: tuple[int, ...]
    cols: tuple[int, ...]


def triangular_blocks(matrix: sympy.Matrix) -> list[Block]:
    """The diagonal blocks of the block lower triangular form above, in order: the entry
    (i, j) is zero whenever i is a row of block k and j a column of block l > k. Raises
    NonInvertibleMatrixError for a non-square or structurally singular matrix."""
    if matrix.rows != matrix.cols:
        raise NonInvertibleMatrixError("the matrix is not square")
    n = matrix.rows
    pattern = [[j for j in range(n) if matrix[i, j] != 0] for i in range(n)]
    col_of = _matching(pattern)
    row_of = {j: i for i, j in enumerate(col_of)}
    edges = [[row_of[j] for j in pattern[i] if j != col_of[i]] for i in range(n)]
    return [
        Block(tuple(group), tuple(sorted(col_of[i] for i in group))) for group in _components(edges)
    ]


def _matching(pattern: list[list[int]]) -> list[int]:
    """col_of[i]: the column matched to row i in a perfect matching of rows to columns with
    a non-zero at every (i, col_of[i]), by augmenting paths; NonInvertibleMatrixError if
    there is none."""
    n = len(pattern)
    row_of: list[int | None] = [None] * n

    def augment(i: int, seen: set[int]) -> bool:
        """Whether row i can be matched, taking columns from rows that can move elsewhere."""
        for j in pattern[i]:
            if j in seen:
                continue
            seen.add(j)
            other = row_of[j]
            if other is None or augment(other, seen):
                row_of[j] = i
                return True
        return False

    for i in range(n):
        if not augment(i, set()):
            raise NonInvertibleMatrixError(
                "the matrix is structurally singular (its determinant is zero for any "
                f"values of its non-zero entries: row {i} cannot be matched to a column)"
            )
    col_of = [0] * n
    for j, matched in enumerate(row_of):
        assert matched is not None  # n rows matched to n columns
        col_of[matched] = j
    return col_of


def _components(edges: list[list[int]]) -> list[list[int]]:
    """The strongly connected components of the graph i → edges[i] (Tarjan), each sorted,
    in completion order: a component comes after every component it has an edge into."""
    n = len(edges)
    index: list[int | None] = [None] * n
    low = [0] * n
    stack: list[int] = []
    on_stack = [False] * n
    result: list[list[int]] = []
    counter = 0

    def visit(v: int) -> None:
        nonlocal counter
        index[v] = low[v] = counter
        counter += 1
        stack.append(v)
        on_stack[v] = True
        for w in edges[v]:
            seen = index[w]
            if seen is None:
                visit(w)
                low[v] = min(low[v], low[w])
            elif on_stack[w]:
                low[v] = min(low[v], seen)
        if low[v] == index[v]:
            group = []
            while True:
                w = stack.pop()
                on_stack[w] = False
                group.append(w)
                if w == v:
                    break
            result.append(sorted(group))

    for v in range(n):
        if index[v] is None:
            visit(v)
    return result
