"""The sparse Jacobians (eomgen.emit.jacobian) printed as C, for templates/c/header.h.j2.

The header solves M Y = G column by column with the factors the rhs uses (the written-out
LDLᵀ of eomgen.emit.ldl, LU with partial pivoting where that fails or M is constant, division
where M is diagonal), driven by index tables that the functions keep as static constants.
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import Any

from eomgen.emit.jacobian import Jacobian, JacobianPlan, listed
from eomgen.emit.layout import argument_names
from eomgen.emit.ldl import ldl_factor_lines, ldl_substitution_lines
from eomgen.emit.plan import Plan, Slot
from eomgen.emit.printing import DOUBLE, CPrinter, Scalar, print_function
from eomgen.equations import Equations

WIDTH = 96  # characters of a line of an index table


def int_table(values: Sequence[int], indent: str) -> str:
    """The body of a C (or Python) initialiser list of `values`, wrapped; "0" for none (a
    placeholder: C has no empty arrays)."""
    if not values:
        return "0"
    lines, line = [], ""
    for text in (str(v) for v in values):
        if line and len(indent) + len(line) + len(text) + 2 > WIDTH:
            lines.append(line.rstrip())
            line = ""
        line += text + ", "
    lines.append(line.rstrip(", "))
    return f"\n{indent}".join(lines)


def starts(keys: Sequence[int], count: int) -> list[int]:
    """Run starts of the sorted `keys` over 0..count-1 (count + 1 offsets, as in CSR)."""
    result = [0] * (count + 1)
    for key in keys:
        result[key + 1] += 1
    for i in range(count):
        result[i + 1] += result[i]
    return result


def jacobian_c_context(
    eqs: Equations, plan: Plan, jp: JacobianPlan, scalar: Scalar = DOUBLE
) -> dict[str, Any]:
    """What the C template's Jacobian section needs, as strings and numbers, in `scalar`."""
    nz, first = eqs.nz, jp.first
    positive = nz - len(eqs.multipliers)  # pivots of M are > 0, those of −A M⁻¹ Aᵀ < 0
    cells = list(eqs.mass)
    # a two-stage form whose second forcing does not use the first unknowns is one block solve
    staged = bool(jp.coupling_cells)
    blocks = [(0, first), (first, nz)] if staged else [(0, nz)]
    factor = None
    if not plan.diagonal and not plan.constant_mass:  # as the rhs: a constant M is LU-factored
        factor = ldl_factor_lines(nz, positive, cells, scalar=scalar)

    def common_slot(slot: Slot) -> str:
        kind, (e,) = slot
        if kind == "m":
            i, j = jp.mass_cells[e]
            return f"_d[{i}]" if plan.diagonal else f"_mat[{i * nz + j}]"
        return f"{kind}[{e}]"

    names = argument_names(eqs, "x[{}]", "p[{}]", "u[{}]", "z[{}]")
    rz_rows = [i for i, _ in jp.rate_cells]
    fz_rows = [r - first for r, _ in jp.coupling_cells]
    return {
        "solved": nz > 0,
        "diagonal": plan.diagonal,
        "staged": staged,
        "first": first,
        "mass_full": len(eqs.mass) == nz * nz,
        "ldl_factor": factor,
        # the substitution of each block (the two of a two-stage form), on the column b
        "ldl_blocks": [ldl_substitution_lines(nz, cells, lo, hi, b="b") for lo, hi in blocks]
        if factor
        else None,
        "common": print_function(jp.common, CPrinter(names, scalar), common_slot),
        "nrz": max(len(jp.rate_cells), 1),
        "rz_start": int_table(starts(rz_rows, eqs.nx), " " * 8),
        "rz_cols": int_table([k for _, k in jp.rate_cells], " " * 8),
        "nfz": max(len(jp.coupling_cells), 1),
        "fz_start": int_table(starts(fz_rows, nz - first), " " * 8),
        "fz_cols": int_table([m for _, m in jp.coupling_cells], " " * 8),
        "functions": [_function(eqs, jp, jac, scalar) for jac in jp.jacobians],
        "names": listed([f"d(dx/dt)/d{jac.argument}" for jac in jp.jacobians]),
    }


WIDTHS = {"x": "NX", "u": "NU", "p": "NP"}


def _function(eqs: Equations, jp: JacobianPlan, jac: Jacobian, scalar: Scalar) -> dict[str, Any]:
    """One of <name>_jacobian_x, _u, _p: its pattern tables and printed parts."""
    names = argument_names(eqs, "x[{}]", "p[{}]", "u[{}]", "_z[{}]")

    def slot(s: Slot) -> str:
        kind, (e,) = s
        return f"values[{e}]" if kind == "J" else f"_g[{e}]"

    fed = sorted(jp.fed_cells(jac), key=lambda e: (jac.cells[e][1], jac.cells[e][0]))
    direct = sum(1 for kind, _ in jac.function.slots if kind == "J")
    return {
        "argument": jac.argument,
        "upper": jac.argument.upper(),
        "width": WIDTHS[jac.argument],
        "nnz": len(jac.cells),
        "rows": int_table([i for i, _ in jac.cells], " " * 4),
        "cols": int_table([j for _, j in jac.cells], " " * 4),
        "row_start": int_table(starts([i for i, _ in jac.cells], eqs.nx), " " * 4),
        "zero_fill": direct < len(jac.cells),
        "ng": max(len(jac.forcing_cells), 1),
        "g_start": int_table(starts([j for _, j in jac.forcing_cells], jac.columns), " " * 8),
        "g_rows": int_table([k for k, _ in jac.forcing_cells], " " * 8),
        "nfed": max(len(fed), 1),
        "fed_start": int_table(starts([jac.cells[e][1] for e in fed], jac.columns), " " * 8),
        "fed_pos": int_table(fed, " " * 8),
        "fed_rows": int_table([jac.cells[e][0] for e in fed], " " * 8),
        "block": print_function(jac.function, CPrinter(names, scalar), slot),
        "operations": jac.function.operations + jp.common.operations,
    }
