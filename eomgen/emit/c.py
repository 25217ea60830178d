"""C99 header emitter: prints the plan's functions as C, for templates/c/header.h.j2."""

from __future__ import annotations

from typing import Any

from eomgen.emit.layout import (
    argument_names,
    before_multipliers,
    layout,
    positive_blocks,
    unknowns_text,
)
from eomgen.emit.ldl import ldl_factor_lines, ldl_solve_lines, ldl_substitution_lines
from eomgen.emit.plan import Plan, Slot
from eomgen.emit.printing import DOUBLE, CPrinter, Scalar, print_function
from eomgen.equations import Equations


def c_context(eqs: Equations, plan: Plan, scalar: Scalar = DOUBLE) -> dict[str, Any]:
    """Everything the C template needs, as strings and numbers, computing in `scalar`."""
    lay = layout(eqs)
    nq = eqs.nq
    names = argument_names(eqs, "x[{}]", "p[{}]", "u[{}]", "_z[{}]")
    solved = argument_names(eqs, "x[{}]", "p[{}]", "u[{}]", "z[{}]")  # inside _solve

    nz = eqs.nz
    positive = nz - len(eqs.multipliers)  # pivots of M are > 0, those of −A M⁻¹ Aᵀ < 0
    cells = list(eqs.mass)
    rhs, plain = (lambda slot: _slot(slot, nz, True)), (lambda slot: _slot(slot, nz, False))
    return {
        **scalar.template_variables(),
        "lower": eqs.name,
        "upper": eqs.name.upper(),
        "nq": nq,
        "ns": eqs.ns,
        "nz": eqs.nz,
        "nm": len(eqs.multipliers),
        "form": eqs.form,
        "multipliers": lay.multipliers,
        "unknowns": unknowns_text(eqs),
        "dependent_speeds": eqs.solves_dependent_speeds,
        "before_multipliers": before_multipliers(eqs, eqs.name.upper()),
        "nx": eqs.nx,
        "np": len(eqs.parameters),
        "nu": len(eqs.channels),
        "ny": len(eqs.outputs),
        "states": lay.states,
        "parameters": lay.parameters,
        "parameter_defaults": [scalar.literal(v) for v in eqs.parameter_defaults],
        "channels": lay.channels,
        "outputs": lay.outputs,
        "diagonal": plan.diagonal,
        "mass_full": len(eqs.mass) == eqs.nz * eqs.nz,  # no structural zeros to clear
        "ldl": None
        if plan.diagonal or eqs.first_block
        else ldl_solve_lines(nz, positive, cells, scalar=scalar),
        "staged": _staged(eqs, positive, cells, scalar) if eqs.first_block else None,
        "constant_mass": plan.constant_mass,
        "mass": print_function(plan.mass_matrix, CPrinter(names, scalar), plain),
        "forcing": print_function(plan.forcing, CPrinter(names, scalar), plain),
        "rhs": print_function(plan.rhs, CPrinter(names, scalar), rhs),
        "rates": print_function(plan.rates, CPrinter(solved, scalar), rhs) if eqs.rates else None,
        "outputs_block": print_function(plan.outputs, CPrinter(names, scalar), plain),
        "outputs_need_rhs": lay.uses_accelerations,
        "forcing_needs_solve": lay.forcing_uses_unknowns,
        "second": print_function(plan.second, CPrinter(solved, scalar), rhs),
        "operations": plan.operations(),
    }


def _staged(
    eqs: Equations, positive: int, cells: list[tuple[int, int]], scalar: Scalar
) -> dict[str, Any]:
    """The two-stage solve: one sparse LDLᵀ of the block-diagonal M (None above its size
    limit), then a substitution on each block in turn."""
    nz, first = eqs.nz, eqs.first_block
    return {
        "first": first,
        "positive": positive_blocks(eqs),
        "factor": ldl_factor_lines(nz, positive, cells, scalar=scalar),
        "solve_first": ldl_substitution_lines(nz, cells, 0, first),
        "solve_second": ldl_substitution_lines(nz, cells, first, nz),
    }


def _slot(slot: Slot, nz: int, in_solve: bool) -> str:
    """C lvalue of a planned slot; inside _solve, M is the local _mat, M_ii is _m[i] and F is z."""
    kind, index = slot
    if kind == "M":
        return f"{'_mat' if in_solve else 'M'}[{index[0] * nz + index[1]}]"
    if kind == "Md":
        return f"_m[{index[0]}]"
    if kind == "F" and in_solve:
        return f"z[{index[0]}]"
    return f"{kind}[{index[0]}]"
