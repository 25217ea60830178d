"""Straight-line sparse LDLᵀ for M z = F, with the pivots in their natural order.

M of a mechanical system is symmetric positive definite (the Hessian of T in the speeds),
so M = L D Lᵀ exists with every d_k > 0 and needs no pivoting. The augmented matrix of the
multiplier form, [[M, Aᵀ], [A, 0]] with A of full row rank, is eliminated in the same order:
the first ns pivots are those of M (positive) and the last m those of the Schur complement
−A M⁻¹ Aᵀ (negative) — the range-space method, written as one factorisation. The sparsity of
M and A is known when the code is emitted, so the elimination (with its fill-in) is written
out for the structural non-zeros only.

The factorisation reads M's structural non-zeros on and above the diagonal only, and writes
its factors below the diagonal and into _d. A pivot of the wrong sign (an indefinite T, or
dependent constraints at that state) makes the emitted code fall back to LU with partial
pivoting on the whole M, evaluated again by the header's mass-matrix function.
"""

from __future__ import annotations

from collections.abc import Iterable

from eomgen.emit.printing import DOUBLE, Scalar

LDL_LIMIT = 4000  # update statements; a larger elimination uses the loop LU instead


def ldl_solve_lines(
    n: int,
    positive: int,
    cells: Iterable[tuple[int, int]],
    a: str = "_mat",
    b: str = "z",
    scalar: Scalar = DOUBLE,
) -> list[str] | None:
    """C statements that solve a[n*n] z = b[n] in place for a symmetric `a` whose non-zeros
    are `cells`; pivots 0..positive-1 must be > 0 and the rest < 0. They run inside
    `do { ... } while (0)` with `scalar`s _d[n], _w[n] and _r declared, and `break` with
    `_ok = 0` on a pivot of the wrong sign (or beyond scalar.huge), before b is touched.
    Returns None when the elimination needs more than LDL_LIMIT updates."""
    cells = list(cells)
    factor = ldl_factor_lines(n, positive, cells, a, scalar)
    return None if factor is None else factor + ldl_substitution_lines(n, cells, 0, n, a, b)


def ldl_factor_lines(
    n: int,
    positive: int,
    cells: Iterable[tuple[int, int]],
    a: str = "_mat",
    scalar: Scalar = DOUBLE,
) -> list[str] | None:
    """The factorisation half of ldl_solve_lines: L overwrites the strict lower triangle of
    `a` and D goes into _d. Only M's structural non-zeros on and above the diagonal are read
    (mirroring M into the lower triangle and zeroing the rest cost as much as a tenth of a
    bicycle's rhs): a cell of L is written before it is read, a fill-in from 0. None above
    LDL_LIMIT updates."""
    cells = list(cells)
    below = elimination(n, cells)
    if _too_large(below):
        return None

    def cell(i: int, j: int) -> str:
        return f"{a}[{i * n + j}]"

    zero, one, huge = scalar.number("0.0"), scalar.number("1.0"), scalar.huge
    given = {(max(c), min(c)) for c in cells if c[0] != c[1]}  # lower cells M has a value in
    written: set[tuple[int, int]] = set()

    def value(i: int, j: int) -> str:
        """The current value of lower cell (i, j): M's, from the upper triangle, until it is
        written (a fill-in is written before it is read)."""
        if (i, j) in written:
            return cell(i, j)
        assert (i, j) in given, f"L[{i}][{j}] read before it is written"
        return cell(j, i)

    def minus(i: int, j: int, operand: str) -> str:
        """cell(i, j) -= operand, from M's value (or 0, a fill-in) at its first update."""
        if (i, j) in written:
            return f"{cell(i, j)} -= {operand};"
        old = value(i, j) if (i, j) in given else zero
        written.add((i, j))
        return f"{cell(i, j)} = {old} - {operand};"

    diagonal = {c[0] for c in cells if c[0] == c[1]}  # a multiplier's pivot starts from 0
    lines = [f"_d[{k}] = {cell(k, k) if k in diagonal else zero};" for k in range(n)]
    for k in range(n):
        d = f"_d[{k}]"
        bounds = f"> {zero} && {d} < {huge}" if k < positive else f"< {zero} && {d} > -{huge}"
        lines.append(f"if (!({d} {bounds})) {{ _ok = 0; break; }}")
        rows = below[k]
        if not rows:
            continue
        lines.append(f"_r = {one} / {d};")
        for i in rows:  # _w[i] = d_k l_ik before, cell(i, k) = l_ik after
            lines.append(f"_w[{i}] = {value(i, k)}; {cell(i, k)} = _w[{i}] * _r;")
            written.add((i, k))
        for x, i in enumerate(rows):
            lines.extend(minus(i, j, f"{cell(i, k)} * _w[{j}]") for j in rows[:x])
            lines.append(f"_d[{i}] -= {cell(i, k)} * _w[{i}];")
    return lines


def ldl_substitution_lines(
    n: int, cells: Iterable[tuple[int, int]], lo: int, hi: int, a: str = "_mat", b: str = "z"
) -> list[str]:
    """L y = b, D w = y, Lᵀ z = w in place on b[lo:hi], with the factors of ldl_factor_lines.
    A sub-range solves one diagonal block alone when no cell couples it to the others (a
    block-diagonal M, as in the two-stage forms of eomgen.equations)."""
    below = elimination(n, cells)
    block = _block(below, lo, hi)

    def cell(i: int, j: int) -> str:
        return f"{a}[{i * n + j}]"

    lines: list[str] = []
    for k in block:  # L y = b
        lines.extend(f"{b}[{i}] -= {cell(i, k)} * {b}[{k}];" for i in below[k])
    lines.extend(f"{b}[{k}] /= _d[{k}];" for k in block)
    for k in reversed(block):  # Lᵀ z = D⁻¹ y
        terms = "".join(f" - {cell(i, k)} * {b}[{i}]" for i in below[k])
        if terms:
            lines.append(f"{b}[{k}] = {b}[{k}]{terms};")
    return lines


def _too_large(below: list[list[int]]) -> bool:
    """More than LDL_LIMIT update statements for the elimination pattern `below`."""
    return sum(len(r) * (len(r) + 1) // 2 for r in below) > LDL_LIMIT


def _block(below: list[list[int]], lo: int, hi: int) -> range:
    """range(lo, hi), refused unless no row of it couples to a row outside it."""
    block = range(lo, hi)
    if any(i not in block for k in block for i in below[k]):
        raise ValueError(f"rows {lo}..{hi - 1} are coupled to the rest of the matrix")
    return block


def elimination(n: int, cells: Iterable[tuple[int, int]]) -> list[list[int]]:
    """below[k]: the rows i > k with L[i][k] != 0, fill-in included, in increasing order."""
    below = [set[int]() for _ in range(n)]
    for i, j in cells:
        if i != j:
            below[min(i, j)].add(max(i, j))
    for k in range(n):  # symbolic elimination: the fill-in of step k
        rows = sorted(below[k])
        for x, i in enumerate(rows):
            for j in rows[:x]:
                below[j].add(i)
    return [sorted(r) for r in below]


class _Names:
    """The name holding each cell's current value while the NumPy statements are written.
    A value still held by its first name (a temporary of the emitted function, maybe shared
    with other expressions) is never changed in place: its first update makes a new array,
    under the elimination's own name, which later updates may change in place."""

    def __init__(self, first: dict[tuple[int, ...], str], own: str) -> None:
        self.current = dict(first)
        self.own = own  # format string of the elimination's names, e.g. "_a{}_{}"
        self.owned: set[tuple[int, ...]] = set()

    def __getitem__(self, key: tuple[int, ...]) -> str:
        return self.current.get(key, "0.0")  # a zero pivot: the LU fallback reports it

    def update(self, key: tuple[int, ...], op: str, operand: str) -> str:
        """The statement `cell = cell op operand` (op "-" or "/"); an absent cell is 0."""
        if key in self.owned:
            return f"{self.current[key]} {op}= {operand}"
        name = self.own.format(*key)
        old = self.current.get(key)
        self.current[key], self.owned = name, self.owned | {key}
        if old is None:  # fill-in of a structural zero (op is "-" there)
            return f"{name} = -({operand})"
        return f"{name} = {old} {op} {operand}"


def ldl_numpy_lines(
    n: int, positive: int, cells: Iterable[tuple[int, int]], blocks: Iterable[tuple[int, int]]
) -> tuple[list[str], list[list[str]]] | None:
    """The elimination of ldl_solve_lines as NumPy statements on one array per cell, each
    holding that cell for a whole batch of states. M's cell (i, j), i <= j, is read from
    `_M{i}_{j}` and b from `_F{i}`, left unchanged (the LU fallback reads them again);
    z ends in `_z{i}`, a new array for each i. Returns the factorisation, which calls
    `_inverse_pivot(d, positive)` once per pivot (it raises on a wrong sign), and the
    substitution for each (lo, hi) of
    `blocks` (see ldl_substitution_lines); None above LDL_LIMIT updates."""
    cells = list(cells)
    below = elimination(n, cells)
    if _too_large(below):
        return None
    a = _Names({(max(c), min(c)): f"_M{min(c)}_{max(c)}" for c in cells}, "_a{}_{}")
    pivots: list[str] = []
    factor: list[str] = []
    for k in range(n):
        pivots.append(a[k, k])
        check = f"_inverse_pivot({a[k, k]}, {k < positive})"
        factor.append(f"_r = {check}" if below[k] else f"{check}  # the sign test only")
        factor.extend(f"_l{i}_{k} = {a[i, k]} * _r" for i in below[k])
        for x, i in enumerate(below[k]):  # a[j, k] is still d_k l_jk: the C code's _w[j]
            factor.extend(a.update((i, j), "-", f"_l{i}_{k} * {a[j, k]}") for j in below[k][:x])
            factor.append(a.update((i, i), "-", f"_l{i}_{k} * {a[i, k]}"))
    substitutions = []
    for lo, hi in blocks:
        block = _block(below, lo, hi)
        b = _Names({(i,): f"_F{i}" for i in block}, "_z{}")  # the division makes every _z
        lines = [b.update((i,), "-", f"_l{i}_{k} * {b[k,]}") for k in block for i in below[k]]
        lines.extend(b.update((k,), "/", pivots[k]) for k in block)
        for k in reversed(block):
            lines.extend(b.update((k,), "-", f"_l{i}_{k} * {b[i,]}") for i in below[k])
        substitutions.append(lines)
    return factor, substitutions
