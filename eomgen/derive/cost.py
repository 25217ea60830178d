"""The cost of evaluating expressions after common-subexpression elimination.

One CSE and SymEngine's operation count (an n-ary sum or product counts n - 1, a power or
a function call one): the emitters reduce every function this way
(eomgen.emit.plan), and a formulation that can write its equations in two equivalent ways
picks the cheaper by the same measure, so both agree on what "cheaper" means.

The elimination runs in SymEngine, whose `cse` follows the same algorithm as SymPy's
(repeated subtrees, then common argument subsets of sums and products) about ten times
faster; the temporaries are renamed `<prefix>0`, `<prefix>1`, ... in their order of
definition and the result is converted back to SymPy for printing.
"""

from __future__ import annotations

from collections.abc import Sequence

import symengine
import sympy

from eomgen.derive.engine import EngineExpr, Rebuilder, to_engine, to_sympy

Temporaries = tuple[tuple[sympy.Symbol, sympy.Expr], ...]


def eliminate(
    exprs: Sequence[sympy.Expr | EngineExpr], prefix: str = "_w"
) -> tuple[Temporaries, tuple[sympy.Expr, ...], int]:
    """(temporaries, reduced expressions, operations) of one CSE over `exprs` (SymPy or
    SymEngine expressions), with temporaries `<prefix>k` that no expression already uses."""
    engine = [e if isinstance(e, symengine.Basic) else to_engine(e) for e in exprs]
    pairs, reduced = symengine.cse(engine)
    # the inputs' symbols, read off the small trees CSE leaves (free_symbols of a shared
    # subtree is walked once per path through it)
    temporaries = {old for old, _ in pairs}
    after = set().union(*(e.free_symbols for e in (*(v for _, v in pairs), *reduced)))
    taken = {str(s) for s in after - temporaries}
    names = (f"{prefix}{k}" for k in range(len(pairs) + len(taken) + 1))
    fresh = (sympy.Symbol(name) for name in names if name not in taken)
    rebuild = Rebuilder({to_sympy(old): next(fresh) for old, _ in pairs})
    temps = tuple((rebuild(old), rebuild(value)) for old, value in pairs)
    values = tuple(rebuild(e) for e in reduced)
    ops = sum(int(symengine.count_ops(v)) for _, v in pairs) + sum(
        int(symengine.count_ops(v)) for v in reduced
    )
    return temps, values, ops


def operations_after_cse(exprs: Sequence[sympy.Expr]) -> int:
    """How many operations evaluating `exprs` costs after one CSE."""
    return eliminate(exprs)[2]
