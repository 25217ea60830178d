"""Straight-line sparse LDLᵀ for M z = F, with the pivots in their natural order.

M of a mechanical system is symmetric positive definite (the Hessian of T in the speeds),
so M = L D Lᵀ exists with every d_k > 0 and needs no pivoting. The augmented matrix of the
multiplier form, [[M, Aᵀ], [A, 0]] with A of full row rank, is eliminated in the same order:
the first ns pivots are those of M (positive) and the last m those of the Schur complement
−A M⁻¹ Aᵀ (negative) — the range-space method, written as one factorisation. The sparsity of
M and A is known when the code is emitted, so the elimination (with its fill-in) is written
out for the structural non-zeros only.

A pivot of the wrong sign (an indefinite T, or dependent constraints at that state) makes the
emitted code fall back to LU with partial pivoting on the untouched matrix: the factors go
below the diagonal and into _d, so the diagonal and upper triangle keep the original M.
"""

from __future__ import annotations

from collections.abc import Iterable

LDL_LIMIT = 4000  # update statements; a larger elimination uses the loop LU instead


def ldl_solve_lines(
    n: int, positive: int, cells: Iterable[tuple[int, int]], a: str = "_M", b: str = "z"
) -> list[str] | None:
    """C statements that solve a[n*n] z = b[n] in place for a symmetric `a` whose non-zeros
    are `cells`; pivots 0..positive-1 must be > 0 and the rest < 0. They run inside
    `do { ... } while (0)` with doubles _d[n], _w[n] and _r declared, and `break` with
    `_ok = 0` on a pivot of the wrong sign, before b is touched.
    Returns None when the elimination needs more than LDL_LIMIT updates."""
    below = [set[int]() for _ in range(n)]  # below[k]: rows i > k with L[i][k] != 0
    for i, j in cells:
        if i != j:
            below[min(i, j)].add(max(i, j))
    for k in range(n):  # symbolic elimination: the fill-in of step k
        rows = sorted(below[k])
        for x, i in enumerate(rows):
            for j in rows[:x]:
                below[j].add(i)
    if sum(len(r) * (len(r) + 1) // 2 for r in below) > LDL_LIMIT:
        return None

    def cell(i: int, j: int) -> str:
        return f"{a}[{i * n + j}]"

    lines = [f"_d[{k}] = {cell(k, k)};" for k in range(n)]
    for k in range(n):
        bounds = "> 0.0 && {d} < 1.0e308" if k < positive else "< 0.0 && {d} > -1.0e308"
        d = f"_d[{k}]"
        lines.append(f"if (!({d} {bounds.format(d=d)})) {{ _ok = 0; break; }}")
        rows = sorted(below[k])
        if not rows:
            continue
        lines.append(f"_r = 1.0 / {d};")
        for i in rows:  # _w[i] = d_k l_ik before, cell(i, k) = l_ik after
            lines.append(f"_w[{i}] = {cell(i, k)}; {cell(i, k)} *= _r;")
        for x, i in enumerate(rows):
            lines.extend(f"{cell(i, j)} -= {cell(i, k)} * _w[{j}];" for j in rows[:x])
            lines.append(f"_d[{i}] -= {cell(i, k)} * _w[{i}];")
    for k in range(n):  # L y = b
        lines.extend(f"{b}[{i}] -= {cell(i, k)} * {b}[{k}];" for i in sorted(below[k]))
    lines.extend(f"{b}[{k}] /= _d[{k}];" for k in range(n))
    for k in reversed(range(n)):  # Lᵀ z = D⁻¹ y
        terms = "".join(f" - {cell(i, k)} * {b}[{i}]" for i in sorted(below[k]))
        if terms:
            lines.append(f"{b}[{k}] = {b}[{k}]{terms};")
    return lines
