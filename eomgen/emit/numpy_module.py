"""NumPy module emitter: the plan's functions vectorised over x of shape (..., nx)."""

from __future__ import annotations

from typing import Any

from eomgen.emit.layout import argument_names, layout
from eomgen.emit.plan import Plan, Slot
from eomgen.emit.printing import PyPrinter, print_function
from eomgen.equations import Equations


def _slot(slot: Slot) -> str:
    kind, index = slot
    return f"{kind}[..., {', '.join(str(i) for i in index)}]"


def numpy_context(eqs: Equations, plan: Plan) -> dict[str, Any]:
    """Everything the NumPy template needs, as strings and numbers."""
    lay = layout(eqs)
    names = argument_names(eqs, "_x{}", "_p{}", "_u{}", "_z{}")
    mirror = [f"M[..., {j}, {i}] = M[..., {i}, {j}]" for i, j in eqs.mass_upper if i != j]
    return {
        "name": eqs.name,
        "nq": eqs.nq,
        "ns": eqs.ns,
        "nz": eqs.nz,
        "form": eqs.form,
        "multiplier_names": list(eqs.multiplier_names),
        "nx": eqs.nx,
        "state_names": list(eqs.state_names),
        "parameter_names": [s.name for s in lay.parameters],
        "parameter_defaults": [repr(float(v)) for v in eqs.parameter_defaults],
        "input_names": [s.name for s in lay.channels],
        "output_names": [s.name for s in lay.outputs],
        "diagonal": plan.diagonal,
        "constant_mass": plan.constant_mass,
        "mass": print_function(plan.mass_matrix, PyPrinter(names), _slot),
        "forcing": print_function(plan.forcing, PyPrinter(names), _slot),
        "rhs": print_function(plan.rhs, PyPrinter(names), _slot),
        "rates": print_function(plan.rates, PyPrinter(names), _slot) if eqs.rates else None,
        "outputs": print_function(plan.outputs, PyPrinter(names), _slot),
        "mirror": mirror,
        "outputs_need_rhs": lay.uses_accelerations,
        "forcing_needs_solve": lay.forcing_uses_unknowns,
        "first": eqs.first_block,
        "second": print_function(plan.second, PyPrinter(names), _slot),
        "operations": plan.operations(),
    }
