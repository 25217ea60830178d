"""The cost of evaluating expressions after common-subexpression elimination.

One CSE and SymEngine's operation count (an n-ary sum or product counts n - 1, a power or
a function call one): the emitters reduce every function this way
(eomgen.emit.plan), and a formulation that can write its equations in two equivalent ways
picks the cheaper by the same measure, so both agree on what "cheaper" means.

The elimination runs in SymEngine, whose `cse` follows the same algorithm as SymPy's
(repeated subtrees, then common argument subsets of sums and products) about ten times
faster; the temporaries are renamed `<prefix>0`, `<prefix>1`, ... in their order of
definition and printed from SymEngine (or rebuilt in SymPy for printers that need it).
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import symengine
import sympy

from eomgen.derive.engine import EngineExpr, to_engine


@dataclass(frozen=True)
class Reduction:
    """One CSE in SymEngine: the temporaries in order of use, the reduced expressions and the
    operations of both."""

    pairs: tuple[tuple[EngineExpr, EngineExpr], ...]
    values: tuple[EngineExpr, ...]
    operations: int


def reduce_expressions(
    exprs: Sequence[sympy.Expr | EngineExpr], given: Sequence[tuple[EngineExpr, EngineExpr]] = ()
) -> Reduction:
    """One CSE over `exprs` (SymPy or SymEngine expressions).

    `given` are definitions (temporary, value), in order of use, that the expressions may
    refer to (eomgen.emit.partials.chained_matrix): their values take part in the CSE, and
    they become temporaries too, of those the expressions use, in order of use."""
    engine = [v for _, v in given] + [
        e if isinstance(e, symengine.Basic) else to_engine(e) for e in exprs
    ]
    pairs, reduced = symengine.cse(engine)
    if given:
        defined = [*pairs, *zip((s for s, _ in given), reduced[: len(given)])]
        reduced = reduced[len(given) :]
        pairs = in_order_of_use(defined, reduced)
    ops = sum(int(symengine.count_ops(v)) for _, v in pairs) + sum(
        int(symengine.count_ops(v)) for v in reduced
    )
    return Reduction(tuple(pairs), tuple(reduced), ops)


def temporary_names(reduction: Reduction, prefix: str = "_w") -> dict[EngineExpr, str]:
    """Names for the temporaries of `reduction`: `<prefix>k` in order, skipping any name an
    expression already uses (keys: the temporaries, SymEngine symbols)."""
    pairs, reduced = reduction.pairs, reduction.values
    # the inputs' symbols, read off the small trees CSE leaves (free_symbols of a shared
    # subtree is walked once per path through it)
    temporaries = {old for old, _ in pairs}
    after = set().union(*(e.free_symbols for e in (*(v for _, v in pairs), *reduced)))
    taken = {str(s) for s in after - temporaries}
    names = (f"{prefix}{k}" for k in range(len(pairs) + len(taken) + 1))
    fresh = (name for name in names if name not in taken)
    return {old: next(fresh) for old, _ in pairs}


def in_order_of_use(
    definitions: Sequence[tuple[EngineExpr, EngineExpr]], outputs: Sequence[EngineExpr]
) -> list[tuple[EngineExpr, EngineExpr]]:
    """The definitions the outputs use, each after those it uses, otherwise in the order
    given (a list already in order of use comes back as it is, less what is unused)."""
    value = dict(definitions)
    uses = {s: [u for u in v.free_symbols if u in value] for s, v in definitions}
    needed: set[EngineExpr] = set()
    stack = [s for e in outputs for s in e.free_symbols if s in value]
    while stack:
        s = stack.pop()
        if s not in needed:
            needed.add(s)
            stack.extend(uses[s])
    ordered: list[tuple[EngineExpr, EngineExpr]] = []
    placed: set[EngineExpr] = set()
    for root, _ in definitions:
        if root not in needed or root in placed:
            continue
        stack = [root]
        while stack:  # depth first: a definition is placed once all it uses are
            s = stack[-1]
            waiting = [u for u in uses[s] if u not in placed]
            if waiting:
                stack.extend(waiting)
                continue
            stack.pop()
            if s not in placed:
                placed.add(s)
                ordered.append((s, value[s]))
    return ordered


def operations_after_cse(exprs: Sequence[sympy.Expr]) -> int:
    """How many operations evaluating `exprs` costs after one CSE."""
    return reduce_expressions(exprs).operations
