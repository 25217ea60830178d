"""CasADi module emitter: the plan's functions printed as casadi expressions, for
templates/casadi/module.py.j2.

Each planned function becomes a Python function of casadi.SX arguments (one CSE, as in C and
NumPy), wrapped in an SX casadi.Function. The emitted module composes them in MX: M z = F stays
a linear-solve node, casadi.solve(M, F, linear_solver), never an inverse. A diagonal M is
divided by, as the C and NumPy code do; a two-stage form solves its two blocks in turn.
eomgen only writes the text: casadi is imported by the emitted module, never here.
"""

from __future__ import annotations

from collections.abc import Callable
from typing import Any

from eomgen.emit.casadi_printer import CasadiPrinter
from eomgen.emit.layout import argument_names, layout
from eomgen.emit.plan import FunctionPlan, Plan, Slot, second_alone
from eomgen.emit.printing import Block, double_literal, print_function
from eomgen.equations import Equations


def _slot(offset: int = 0) -> Callable[[Slot], str]:
    """Targets inside a body: rows of the lists dxdt, Md, F (from row `offset`) and y, and
    cells of the SX matrix M."""

    def target(slot: Slot) -> str:
        kind, index = slot
        if kind == "M":
            return f"M[{index[0]}, {index[1]}]"
        return f"{kind}[{index[0] - offset if kind == 'F' else index[0]}]"

    return target


def _lines(block: Block) -> list[str]:
    return [f"{target} = {text}" for target, text in block.temps + block.assignments]


def _unpack(eqs: Equations, accel: range | None = None) -> str:
    """The body's first lines: each element of x, p and u (and of z, rows `accel`) as a name."""
    lines = [f"    _x{i} = x[{i}]" for i in range(eqs.nx)]
    lines += [f"    _p{i} = p[{i}]" for i in range(len(eqs.parameters))]
    lines += [f"    _u{i} = u[{i}]" for i in range(len(eqs.channels))]
    lines += [f"    _z{i} = z[{i}]" for i in accel or ()]
    return "\n".join(lines)


def casadi_context(eqs: Equations, plan: Plan) -> dict[str, Any]:
    """Everything the CasADi template needs, as strings and numbers."""
    lay = layout(eqs)
    names = argument_names(eqs, "_x{}", "_p{}", "_u{}", "_z{}")
    nz, first = eqs.nz, eqs.first_block

    def body(function: FunctionPlan, offset: int = 0) -> list[str]:
        return _lines(print_function(function, CasadiPrinter(names), _slot(offset)))

    every = range(nz)
    return {
        "name": eqs.name,
        "form": eqs.form,
        "nq": eqs.nq,
        "ns": eqs.ns,
        "nx": eqs.nx,
        "nz": nz,
        "nk": len(eqs.kinematics),
        "first": first,
        "state_names": list(eqs.state_names),
        "parameter_names": [s.name for s in lay.parameters],
        "parameter_defaults": [double_literal(v) for v in eqs.parameter_defaults],
        "input_names": [s.name for s in lay.channels],
        "multiplier_names": list(eqs.multiplier_names),
        "output_names": [s.name for s in lay.outputs],
        "operations": plan.operations(),
        "diagonal": plan.diagonal,
        "constant_mass": plan.constant_mass,
        "mirror": [f"M[{j}, {i}] = M[{i}, {j}]" for i, j in eqs.mass_upper if i != j],
        "unpack": _unpack(eqs),
        "unpack_all": _unpack(eqs, every),
        "unpack_first": _unpack(eqs, range(first)),
        "mass": body(plan.mass_matrix),
        "forcing": body(plan.forcing),
        "stage": body(plan.rhs),
        "second": body(second_alone(eqs), first) if first else [],
        "rates": body(plan.rates) if eqs.rates else None,
        "outputs": body(plan.outputs),
        "outputs_need_solve": lay.uses_accelerations,
        "forcing_needs_solve": lay.forcing_uses_unknowns,
    }
