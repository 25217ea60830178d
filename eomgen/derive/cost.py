"""The cost of evaluating expressions after common-subexpression elimination.

One `sympy.cse` and SymPy's operation count: the emitters reduce every function this way
(eomgen.emit.plan), and a formulation that can write its equations in two equivalent ways
picks the cheaper by the same measure, so both agree on what "cheaper" means.
"""

from __future__ import annotations

from collections.abc import Sequence

import sympy

Temporaries = tuple[tuple[sympy.Symbol, sympy.Expr], ...]


def eliminate(
    exprs: Sequence[sympy.Expr], prefix: str = "_w"
) -> tuple[Temporaries, tuple[sympy.Expr, ...], int]:
    """(temporaries, reduced expressions, operations) of one canonical `sympy.cse` over `exprs`."""
    temps, reduced = sympy.cse(
        list(exprs), symbols=sympy.numbered_symbols(prefix), order="canonical"
    )
    ops = sum(int(sympy.count_ops(v)) for _, v in temps) + sum(
        int(sympy.count_ops(v)) for v in reduced
    )
    return tuple(temps), tuple(reduced), ops


def operations_after_cse(exprs: Sequence[sympy.Expr]) -> int:
    """How many operations evaluating `exprs` costs after one CSE."""
    return eliminate(exprs)[2]
