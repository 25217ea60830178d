"""NumPy module emitter: the plan's functions vectorised over x of shape (..., nx).

The state derivative is evaluated with the states in columns (`_columns` in the template):
every quantity is one array over a block of states, M z = F is solved by the written-out
sparse LDLᵀ of eomgen.emit.ldl on those arrays instead of a stack of LAPACK calls, and each
temporary is deleted after its last use, so that the next one reuses its memory while it is
still in the CPU cache.
"""

from __future__ import annotations

import re
from collections.abc import Sequence
from typing import Any

from eomgen.emit.layout import argument_names, layout, positive_blocks
from eomgen.emit.ldl import ldl_numpy_lines
from eomgen.emit.plan import Plan, Slot
from eomgen.emit.printing import Block, PyPrinter, double_literal, print_function
from eomgen.equations import Equations


def _slot(slot: Slot) -> str:
    kind, index = slot
    return f"{kind}[..., {', '.join(str(i) for i in index)}]"


def _column_slot(by_name: bool) -> Any:
    """Targets inside `_columns`: rows of dxdt, Md and F, or (`by_name`, for the LDLᵀ) the
    names _M{i}_{j} and _F{i}."""

    def target(slot: Slot) -> str:
        kind, index = slot
        if by_name and kind in ("M", "F"):
            return f"_{kind}{'_'.join(str(i) for i in index)}"
        return f"{kind}[{index[0]}]"

    return target


# arrays made inside _columns that no template line reads (it reads _F{i} and _z{i})
_TEMPORARY = re.compile(r"\b_(?:[Mal]\d+_\d+|[wsr]\d+)\b")


def _statements(block: Block) -> list[str]:
    return [f"{target} = {text}" for target, text in block.temps + block.assignments]


def _freed(blocks: Sequence[list[str]]) -> list[list[str]]:
    """The blocks, which run in this order, with `del` after each temporary's last use."""
    last: dict[str, tuple[int, int]] = {}
    for b, lines in enumerate(blocks):
        for i, line in enumerate(lines):
            last.update((name, (b, i)) for name in _TEMPORARY.findall(line))
    dead: dict[tuple[int, int], list[str]] = {}
    for name, where in last.items():
        dead.setdefault(where, []).append(name)
    return [
        [
            text
            for i, line in enumerate(lines)
            for text in (line, f"del {', '.join(dead[b, i])}" if (b, i) in dead else None)
            if text is not None
        ]
        for b, lines in enumerate(blocks)
    ]


def numpy_context(eqs: Equations, plan: Plan) -> dict[str, Any]:
    """Everything the NumPy template needs, as strings and numbers."""
    lay = layout(eqs)
    names = argument_names(eqs, "_x{}", "_p{}", "_u{}", "_z{}")
    mirror = [f"M[..., {j}, {i}] = M[..., {i}, {j}]" for i, j in eqs.mass_upper if i != j]
    nz, first = eqs.nz, eqs.first_block
    by_name = not plan.diagonal and not plan.constant_mass  # M and F go to the LDLᵀ
    blocks = [(0, first), (first, nz)] if first else [(0, nz)]
    ldl = None
    if by_name:  # pivots of M are > 0, those of −A M⁻¹ Aᵀ < 0 (eomgen.emit.ldl)
        ldl = ldl_numpy_lines(nz, nz - len(eqs.multipliers), list(eqs.mass), blocks)
    column = _column_slot(by_name)
    rates = print_function(plan.rates, PyPrinter(names), column) if eqs.rates else None
    factor, solves = ldl if ldl else ([], [[] for _ in blocks])
    steps = _freed(
        [
            _statements(print_function(plan.rhs, PyPrinter(names), column)),
            factor,
            solves[0],
            _statements(print_function(plan.second, PyPrinter(names), column)),
            solves[-1] if first else [],
            _statements(rates) if rates else [],
        ]
    )
    return {
        "name": eqs.name,
        "nq": eqs.nq,
        "ns": eqs.ns,
        "nz": nz,
        "nm": len(eqs.multipliers),
        "form": eqs.form,
        "multiplier_names": list(eqs.multiplier_names),
        "nx": eqs.nx,
        "state_names": list(eqs.state_names),
        "parameter_names": [s.name for s in lay.parameters],
        "parameter_defaults": [double_literal(v) for v in eqs.parameter_defaults],
        "input_names": [s.name for s in lay.channels],
        "output_names": [s.name for s in lay.outputs],
        "diagonal": plan.diagonal,
        "constant_mass": plan.constant_mass,
        "mass": print_function(plan.mass_matrix, PyPrinter(names), _slot),
        "forcing": print_function(plan.forcing, PyPrinter(names), _slot),
        "rhs": steps[0],
        "rates": steps[5] if rates else None,
        "outputs": print_function(plan.outputs, PyPrinter(names), _slot),
        "mirror": mirror,
        "ldl_factor": steps[1] if ldl else None,
        "ldl_solve": [steps[2], steps[4]],
        "outputs_need_rhs": lay.uses_accelerations,
        "forcing_needs_solve": lay.forcing_uses_unknowns,
        "first": first,
        "positive_blocks": positive_blocks(eqs) if first else None,
        "dependent_speeds": eqs.solves_dependent_speeds,
        "second": steps[3],
        "operations": plan.operations(),
    }
