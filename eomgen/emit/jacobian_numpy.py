"""The sparse Jacobians (eomgen.emit.jacobian) printed as NumPy, for templates/numpy/module.py.j2.

The module solves M Y = G for a whole batch of states at once, one connected block of M at a
time: the blocks of one size go to a single numpy.linalg.solve (a division for 1 × 1 blocks),
each with the columns its rows of Y can hold. Index tables, module constants, say where each
entry of M, G and Y sits in those blocks, and which products ∂R/∂z Y (and, in a two-stage form,
∂F/∂z Y) add to which entry, summed by numpy.add.reduceat.
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import Any

from eomgen.emit.jacobian import Jacobian, JacobianPlan, listed, products
from eomgen.emit.jacobian_c import int_table
from eomgen.emit.layout import argument_names
from eomgen.emit.partials import Cell
from eomgen.emit.plan import Plan, Slot
from eomgen.emit.printing import PyPrinter, print_function
from eomgen.equations import Equations

Group = tuple[int, int, list[tuple[int, ...]]]  # (stage, size, the blocks of that size)


def _index(values: Sequence[int], indent: str = " " * 8) -> str:
    """`values` as the text of an index array of the generated module."""
    return f"_index([{int_table(values, indent) if values else ''}])"


def jacobian_numpy_context(eqs: Equations, plan: Plan, jp: JacobianPlan) -> dict[str, Any]:
    """What the NumPy template's Jacobian section needs, as strings and numbers."""
    names = argument_names(eqs, "_x{}", "_p{}", "_u{}", "_z{}")
    groups: list[Group] = []
    for block in jp.components:  # first stage first; within a stage, by size
        stage = int(block[0] >= jp.first)
        found = [g for g in groups if g[0] == stage and g[1] == len(block)]
        if found:
            found[0][2].append(block)
        else:
            groups.append((stage, len(block), [block]))
    groups.sort(key=lambda g: (g[0], g[1]))
    upper = {cell: e for e, cell in enumerate(jp.mass_cells)}
    blocks = []
    for stage, size, members in groups:
        m_from, m_to = [], []
        for c, rows in enumerate(members):
            for a, i in enumerate(rows):
                for b, j in enumerate(rows):
                    cell = (min(i, j), max(i, j))
                    if cell in upper:
                        m_from.append(upper[cell])
                        m_to.append((c * size + a) * size + b)
        blocks.append(f"({stage}, {size}, {len(members)}, {_index(m_from)}, {_index(m_to)})")

    def common_slot(slot: Slot) -> str:
        return f"{slot[0]}[..., {slot[1][0]}]"

    return {
        "solved": eqs.nz > 0,
        "diagonal": plan.diagonal,
        "blocks": blocks,
        "common": print_function(jp.common, PyPrinter(names), common_slot),
        "sizes": (len(jp.mass_cells), len(jp.rate_cells), len(jp.coupling_cells)),
        "functions": [_function(jp, jac, groups, names) for jac in jp.jacobians],
        "names": ("Jacobians " if len(jp.jacobians) > 1 else "Jacobian ")
        + listed(
            [f"{'jacobian' if k == 0 else ''}_{j.argument}" for k, j in enumerate(jp.jacobians)]
        ),
    }


def _function(
    jp: JacobianPlan, jac: Jacobian, groups: list[Group], names: dict[Any, str]
) -> dict[str, Any]:
    """One of jacobian_x, _u, _p: its pattern, tables and printed parts."""
    y_cells = sorted(jac.solved_cells)
    y_index = {cell: e for e, cell in enumerate(y_cells)}
    g_cells = list(jac.forcing_cells + jac.coupled_cells)
    columns: dict[int, list[int]] = {}  # the columns of Y's rows
    for k, j in y_cells:
        columns.setdefault(k, []).append(j)
    solves = []
    for _, size, members in groups:
        width = max(len(columns.get(rows[0], [])) for rows in members)
        where = {}  # (k, j) -> position in the group's right-hand sides
        for c, rows in enumerate(members):
            for a, k in enumerate(rows):
                for b, j in enumerate(columns.get(k, [])):
                    where[k, j] = (c * size + a) * width + b
        g = [(e, where[cell]) for e, cell in enumerate(g_cells) if cell in where]
        y = [(y_index[cell], where[cell]) for cell in y_cells if cell in where]
        solves.append(
            f"({width}, {_index([e for e, _ in g])}, {_index([w for _, w in g])}, "
            f"{_index([w for _, w in y])}, {_index([e for e, _ in y])})"
        )

    def slot(s: Slot) -> str:
        return f"{'values' if s[0] == 'J' else 'g'}[..., {s[1][0]}]"

    return {
        "argument": jac.argument,
        "upper": jac.argument.upper(),
        "nnz": len(jac.cells),
        "rows": int_table([i for i, _ in jac.cells], " " * 4),
        "cols": int_table([j for _, j in jac.cells], " " * 4),
        "ng": len(g_cells),
        "ny": len(y_cells),
        "solves": solves,
        "coupling": _sums(products(jac, g_cells, jp.coupling_cells), y_index),
        "rates": _sums(products(jac, jac.cells, jp.rate_cells), y_index),
        "block": print_function(jac.function, PyPrinter(names), slot),
    }


def _sums(terms: list[tuple[int, int, Cell]], y_index: dict[Cell, int]) -> str:
    """The table (to, start, left, right) of target[to] += the sums of left × y over runs."""
    to: list[int] = []
    start: list[int] = []
    for n, (e, _, _) in enumerate(terms):
        if not to or to[-1] != e:
            to.append(e)
            start.append(n)
    left = [a for _, a, _ in terms]
    right = [y_index[cell] for _, _, cell in terms]
    return f"({_index(to)}, {_index(start)}, {_index(left)}, {_index(right)})"
