"""The target-independent part of emission: what each function computes, after one CSE.

Each emitted function is a list of (slot, expression) pairs — a slot is a named
array and an index, e.g. ("M", (0, 1)) or ("dxdt", 3) — reduced by a single CSE
(eomgen.derive.cost.reduce_expressions); mass_matrix and forcing are cut from the CSE of the
rhs, which computes M and F too, with the temporaries they use. The C and NumPy emitters
only print the same plan differently.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass, field
from functools import cached_property

import symengine
import sympy

from eomgen.derive.cost import Reduction, in_order_of_use, reduce_expressions, temporary_names
from eomgen.derive.engine import EngineExpr, Rebuilder
from eomgen.emit.engine_text import TextMemo
from eomgen.equations import Equations, MassStructure

Slot = tuple[str, tuple[int, ...]]


@dataclass(frozen=True, eq=False)
class FunctionPlan:
    """CSE temporaries and the assignments of one function, with its operation count.

    The expressions stay in SymEngine (`pairs`, `exprs`): the C and NumPy printers print them
    as they are (eomgen.emit.engine_text); `rebuild` gives them in SymPy, the temporaries
    renamed, for the printers that need SymPy trees (`temps`, `values`). The C and NumPy
    printers share the `memo` of its printed trees (eomgen.emit.engine_text.Shape)."""

    slots: tuple[Slot, ...]
    pairs: tuple[tuple[EngineExpr, EngineExpr], ...]
    exprs: tuple[EngineExpr, ...]
    operations: int
    rebuild: Rebuilder
    memo: TextMemo = field(default_factory=TextMemo, repr=False)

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
    return _function(reduce_expressions(exprs, given), slots, prefix)


def _function(reduction: Reduction, slots: Sequence[Slot], prefix: str) -> FunctionPlan:
    """The function whose slots take the values of `reduction`, its temporaries named from
    `prefix`."""
    rebuild = Rebuilder(temporary_names(reduction, prefix))
    return FunctionPlan(
        tuple(slots), reduction.pairs, reduction.values, reduction.operations, rebuild
    )


def second_alone(eqs: Equations) -> FunctionPlan:
    """F[first_block:] with temporaries of its own, for a target that evaluates the second
    block apart from the first (the CasADi module)."""
    first, nz = eqs.first_block, eqs.nz
    return reduce_function([("F", (i,)) for i in range(first, nz)], list(eqs.forcing[first:]), "_s")


def _part(joint: Reduction, slots: list[Slot], outputs: Sequence[int]) -> FunctionPlan:
    """The function of `joint`'s values at `outputs`: the temporaries they use, in order of
    use, named afresh, so that a function taken from a larger CSE reads as if it had its
    own."""
    values = tuple(joint.values[k] for k in outputs)
    pairs = tuple(in_order_of_use(joint.pairs, values))
    ops = sum(int(symengine.count_ops(v)) for _, v in pairs) + sum(
        int(symengine.count_ops(v)) for v in values
    )
    return _function(Reduction(pairs, values, ops), slots, "_w")


def _staged(
    joint: Reduction, rhs_slots: list[Slot], second_slots: list[Slot]
) -> tuple[FunctionPlan, FunctionPlan]:
    """The rhs up to the first solve and the second block's forcing after it, from one CSE
    `joint` of both: the rhs holds the temporaries its values use, the second block the rest,
    and it may use those of the rhs (it runs after them, in the same function), so what the
    two blocks share (the sines and cosines of the angles) is computed once."""
    rebuild = Rebuilder(temporary_names(joint, "_w"))
    n_rhs = len(rhs_slots)
    before = in_order_of_use(joint.pairs, joint.values[:n_rhs])
    early = {old for old, _ in before}
    in_rhs = [old in early for old, _ in joint.pairs]
    parts = []
    for wanted, slots, outputs in (
        (True, rhs_slots, slice(0, n_rhs)),
        (False, second_slots, slice(n_rhs, None)),
    ):
        kept = [k for k, flag in enumerate(in_rhs) if flag is wanted]
        ops = sum(int(symengine.count_ops(joint.pairs[k][1])) for k in kept) + sum(
            int(symengine.count_ops(v)) for v in joint.values[outputs]
        )
        pairs = tuple(joint.pairs[k] for k in kept)
        parts.append(FunctionPlan(tuple(slots), pairs, joint.values[outputs], ops, rebuild))
    return parts[0], parts[1]


def plan(eqs: Equations) -> Plan:
    """CSE every emitted function of `eqs` once; both emitters print the same plan. The rhs
    computes M and F, so mass_matrix and forcing are taken from its CSE (_part) rather than
    reduced again, except a constant M, which the rhs does not compute."""
    nz = eqs.nz
    upper = eqs.mass_upper
    # a two-stage form is solved block by block (by LDLᵀ) even when M is diagonal
    diagonal = eqs.mass_structure is MassStructure.DIAGONAL and not eqs.first_block
    mass_values = [eqs.mass[c] for c in upper]
    mass_slots: list[Slot] = [("M", c) for c in upper]
    first = eqs.first_block or nz  # F[:first] is known before any solve
    # a constant M is factored once, outside the rhs (not done for two-stage forms)
    constant = not diagonal and eqs.mass_is_constant and not eqs.first_block
    n_kin = len(eqs.kinematics)
    rhs_slots: list[Slot] = [("dxdt", (i,)) for i in range(n_kin)]
    if not constant:
        rhs_slots += [("Md", (c[0],)) for c in upper] if diagonal else mass_slots
    rhs_slots += [("F", (i,)) for i in range(first)]
    rhs_mass = [] if constant else mass_values
    rhs_values = list(eqs.kinematics) + rhs_mass + list(eqs.forcing[:first])
    second_slots: list[Slot] = [("F", (i,)) for i in range(first, nz)]
    joint = reduce_expressions([*rhs_values, *eqs.forcing[first:]])
    if eqs.first_block:
        rhs, second = _staged(joint, rhs_slots, second_slots)
    else:
        rhs = _function(joint, rhs_slots, "_w")
        second = reduce_function([], [])
    at_forcing = n_kin + len(rhs_mass)  # F[:first], then F[first:], in `joint`'s values
    forcing = _part(joint, [("F", (i,)) for i in range(nz)], range(at_forcing, at_forcing + nz))
    if constant:
        mass = reduce_function(mass_slots, mass_values)
    else:
        mass = _part(joint, mass_slots, range(n_kin, n_kin + len(upper)))
    rates = reduce_function([("dxdt", (i,)) for i in range(len(eqs.rates))], list(eqs.rates), "_r")
    outputs = reduce_function(
        [("y", (i,)) for i in range(len(eqs.outputs))], list(eqs.outputs.values())
    )
    return Plan(mass, forcing, rhs, second, rates, outputs, diagonal, constant)
