"""Straight-line LU with partial pivoting for small dense systems (n <= UNROLL_LIMIT).

The loop version in the C template is general; for a few unknowns its loop
and index overhead is a large part of the right-hand side, so the emitter
writes the elimination out in full. Pivoting compares each candidate row with
the current pivot row and swaps when it is larger, which leaves the largest
|A[i][k]| of rows k..n-1 on the diagonal, as partial pivoting requires.
"""

from __future__ import annotations

UNROLL_LIMIT = 4


def unrolled_lu_solve(n: int, a: str = "_M", b: str = "z") -> list[str]:
    """C statements that solve a[n*n] z = b[n] in place (b becomes z); `return 1` if singular."""
    lines: list[str] = []

    def cell(i: int, j: int) -> str:
        return f"{a}[{i * n + j}]"

    for k in range(n):
        for i in range(k + 1, n):
            swaps = [
                f"_t = {cell(k, j)}; {cell(k, j)} = {cell(i, j)}; {cell(i, j)} = _t;"
                for j in range(k, n)
            ]
            swaps.append(f"_t = {b}[{k}]; {b}[{k}] = {b}[{i}]; {b}[{i}] = _t;")
            lines.append(f"if (fabs({cell(i, k)}) > fabs({cell(k, k)})) {{ {' '.join(swaps)} }}")
        lines.append(f"if (!(fabs({cell(k, k)}) > 0.0) || fabs({cell(k, k)}) > 1.0e308) return 1;")
        for i in range(k + 1, n):
            lines.append(f"_f = {cell(i, k)} / {cell(k, k)};")
            lines.extend(f"{cell(i, j)} -= _f * {cell(k, j)};" for j in range(k + 1, n))
            lines.append(f"{b}[{i}] -= _f * {b}[{k}];")
    for i in reversed(range(n)):
        terms = "".join(f" - {cell(i, j)} * {b}[{j}]" for j in range(i + 1, n))
        lines.append(f"{b}[{i}] = ({b}[{i}]{terms}) / {cell(i, i)};")
    return lines
