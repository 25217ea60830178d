"""Conversion between SymPy (parsing, simplification, printing) and SymEngine (differentiation).

SymEngine differentiates the Lagrangians of eomgen's benchmark systems 30-200×
faster than SymPy (measured in benchmarks/RESULTS.md); the conversion both ways
is cheap. Only SymPy objects built by eomgen's own parser are converted: no text.
"""

from __future__ import annotations

from typing import Any

import sympy
import symengine
from symengine.lib.symengine_wrapper import sympy2symengine

EngineExpr = Any  # symengine.Basic; SymEngine ships no type information


def to_engine(expr: sympy.Expr) -> EngineExpr:
    """Convert a SymPy expression tree to SymEngine."""
    if not isinstance(expr, sympy.Basic):
        raise TypeError(f"expected a SymPy expression, got {type(expr).__name__}")
    return sympy2symengine(expr, True)


def to_sympy(expr: EngineExpr) -> sympy.Expr:
    """Convert a SymEngine expression back to SymPy."""
    return expr._sympy_()


def free_symbols(expr: EngineExpr) -> set[Any]:
    return set(expr.free_symbols)


def zero() -> EngineExpr:
    return symengine.Integer(0)


def gradient(expr: EngineExpr, symbols: list[EngineExpr]) -> list[EngineExpr]:
    """∂expr/∂s for every s, differentiating only the terms of a sum that contain s.

    For the large sparse Lagrangians of chains and baths this is linear in the
    size of L instead of (number of symbols × size of L).
    """
    terms = expr.args if isinstance(expr, symengine.Add) else (expr,)
    position = {s: k for k, s in enumerate(symbols)}
    buckets: list[list[EngineExpr]] = [[] for _ in symbols]
    for term in terms:
        for s in term.free_symbols:
            k = position.get(s)
            if k is not None:
                buckets[k].append(term)
    return [symengine.Add(*b).diff(s) if b else zero() for b, s in zip(buckets, symbols)]
