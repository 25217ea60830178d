"""The target-independent part of emission: what each function computes, after one CSE.

Each emitted function is a list of (slot, expression) pairs — a slot is a named
array and an index, e.g. ("M", (0, 1)) or ("dxdt", 3) — reduced by a single CSE
(eomgen.derive.cost.reduce_expressions). The C and NumPy emitters only print the same plan
differently.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass
from functools import cached_property

import symengine
import sympy

from eomgen.derive.cost import in_order_of_use, reduce_expressions, temporary_names
from eomgen.derive.engine import EngineExpr, Rebuilder
from eomgen.equations import Equations, MassStructure

Slot = tuple[str, tuple[int, ...]]


@dataclass(frozen=True, eq=False)
class FunctionPlan:
    """CSE temporaries and the assignments of one function, with its operation count.

    The expressions stay in SymEngine (`pairs`, `exprs`): the C and NumPy printers print them
    as they are (eomgen.emit.engine_text); `rebuild` gives them in SymPy, the temporaries
    renamed, for the printers that need SymPy trees (`temps`, `values`)."""

    slots: tuple[Slot, ...]
    pairs: tuple[tuple[EngineExpr, EngineExpr], ...]
    exprs: tuple[EngineExpr, ...]
    operations: int
    rebuild: Rebuilder

    @cached_property
    def temps(self) -> tuple[tuple[sympy.Symbol, sympy.Expr], ...]:
        return tuple((self.rebuild(old), self.rebuild(value)) for old, value in self.pairs)

    @cached_property
    def values(self) -> tuple[sympy.Expr, ...]:
        return tuple(self.rebuild(e) for e in self.exprs)


@dataclass(frozen=True)
class Plan:
    mass_matrix: FunctionPlan
    forcing: FunctionPlan
    rhs: FunctionPlan
    # F[first_block:] after the first solve, for two-stage forms (else empty); it uses the
    # temporaries of rhs, in the same function (second_alone: without them)
    second: FunctionPlan
    rates: FunctionPlan  # ẋ after the solve, for forms with Equations.rates (else empty)
    outputs: FunctionPlan
    diagonal: bool
    constant_mass: bool  # dense M of parameters only: the C code factors it once

    def operations(self) -> dict[str, int]:
        counts = {
            name: getattr(self, name).operations
            for name in ("rhs", "mass_matrix", "forcing", "outputs")
        }
        counts["rhs"] += self.second.operations + self.rates.operations  # the end of the rhs
        return counts


def reduce_function(
    slots: list[Slot],
    exprs: Sequence[sympy.Expr | EngineExpr],
    prefix: str = "_w",
    given: Sequence[tuple[EngineExpr, EngineExpr]] = (),
) -> FunctionPlan:
    """One function: a single CSE (eomgen.derive.cost.reduce_expressions) over its expressions,
    given in SymPy or SymEngine, with its operation count; the plan keeps the SymEngine result.
    The expressions may use the temporaries of `given` (eomgen.emit.partials.Chained)."""
    reduction = reduce_expressions(exprs, given)
    rebuild = Rebuilder(temporary_names(reduction, prefix))
    return FunctionPlan(
        tuple(slots), reduction.pairs, reduction.values, reduction.operations, rebuild
    )


def second_alone(eqs: Equations) -> FunctionPlan:
    """F[first_block:] with temporaries of its own, for a target that evaluates the second
    block apart from the first (the CasADi module)."""
    first, nz = eqs.first_block, eqs.nz
    return reduce_function([("F", (i,)) for i in range(first, nz)], list(eqs.forcing[first:]), "_s")


def _staged(
    rhs_slots: list[Slot],
    rhs_values: list[sympy.Expr],
    second_slots: list[Slot],
    second_values: list[sympy.Expr],
) -> tuple[FunctionPlan, FunctionPlan]:
    """The rhs up to the first solve and the second block's forcing after it, from one CSE:
    the rhs holds the temporaries its values use, the second block the rest, and it may use
    those of the rhs (it runs after them, in the same function), so what the two blocks share
    (the sines and cosines of the angles) is computed once."""
    joint = reduce_expressions([*rhs_values, *second_values])
    rebuild = Rebuilder(temporary_names(joint, "_w"))
    before = in_order_of_use(joint.pairs, joint.values[: len(rhs_values)])
    early = {old for old, _ in before}
    in_rhs = [old in early for old, _ in joint.pairs]
    parts = []
    for wanted, slots, outputs in (
        (True, rhs_slots, slice(0, len(rhs_values))),
        (False, second_slots, slice(len(rhs_values), None)),
    ):
        kept = [k for k, flag in enumerate(in_rhs) if flag is wanted]
        ops = sum(int(symengine.count_ops(joint.pairs[k][1])) for k in kept) + sum(
            int(symengine.count_ops(v)) for v in joint.values[outputs]
        )
        pairs = tuple(joint.pairs[k] for k in kept)
        parts.append(FunctionPlan(tuple(slots), pairs, joint.values[outputs], ops, rebuild))
    return parts[0], parts[1]


def plan(eqs: Equations) -> Plan:
    """CSE every emitted function of `eqs` once; both emitters print the same plan."""
    nz = eqs.nz
    upper = eqs.mass_upper
    # a two-stage form is solved block by block (by LDLᵀ) even when M is diagonal
    diagonal = eqs.mass_structure is MassStructure.DIAGONAL and not eqs.first_block
    mass_values = [eqs.mass[c] for c in upper]
    mass = reduce_function([("M", c) for c in upper], mass_values)
    forcing = reduce_function([("F", (i,)) for i in range(nz)], list(eqs.forcing))
    first = eqs.first_block or nz  # F[:first] is known before any solve
    # a constant M is factored once, outside the rhs (not done for two-stage forms)
    constant = not diagonal and eqs.mass_is_constant and not eqs.first_block
    rhs_slots: list[Slot] = [("dxdt", (i,)) for i in range(len(eqs.kinematics))]
    if not constant:
        rhs_slots += [("Md", (c[0],)) for c in upper] if diagonal else [("M", c) for c in upper]
    rhs_slots += [("F", (i,)) for i in range(first)]
    rhs_mass = [] if constant else mass_values
    rhs_values = list(eqs.kinematics) + rhs_mass + list(eqs.forcing[:first])
    second_slots: list[Slot] = [("F", (i,)) for i in range(first, nz)]
    if eqs.first_block:
        rhs, second = _staged(rhs_slots, rhs_values, second_slots, list(eqs.forcing[first:]))
    else:
        rhs = reduce_function(rhs_slots, rhs_values)
        second = reduce_function([], [])
    rates = reduce_function([("dxdt", (i,)) for i in range(len(eqs.rates))], list(eqs.rates), "_r")
    outputs = reduce_function(
        [("y", (i,)) for i in range(len(eqs.outputs))], list(eqs.outputs.values())
    )
    return Plan(mass, forcing, rhs, second, rates, outputs, diagonal, constant)
