"""Numeric evaluation of check expressions (closed forms, initial values) over sample arrays.

Expressions come from eomgen's own parser; SymEngine's Lambdify compiles them
to native callbacks, so nothing is ever handed to Python's `eval`.
"""

from __future__ import annotations

from collections.abc import Callable, Mapping, Sequence

import numpy as np
import symengine
import sympy

from eomgen.derive.engine import to_engine


def evaluate(
    exprs: Sequence[sympy.Expr], values: Mapping[sympy.Symbol, np.ndarray | float], samples: int
) -> np.ndarray:
    """Evaluate `exprs` at `samples` points; `values` maps every free symbol to an array or a number."""
    symbols = sorted({s for e in exprs for s in e.free_symbols}, key=lambda s: s.name)
    missing = [s.name for s in symbols if s not in values]
    if missing:
        raise KeyError(", ".join(missing))
    if not symbols:
        constant = [float(sympy.N(e)) for e in exprs]
        return np.tile(np.asarray(constant), (samples, 1))
    args = np.empty((samples, len(symbols)))
    for k, s in enumerate(symbols):
        args[:, k] = np.broadcast_to(np.asarray(values[s], dtype=float), (samples,))
    function = symengine.Lambdify(
        [to_engine(s) for s in symbols], [to_engine(e) for e in exprs], real=True
    )
    return np.asarray(function(args), dtype=float).reshape(samples, len(exprs))


def constant(expr: sympy.Expr, values: Mapping[sympy.Symbol, float]) -> float:
    """Evaluate an expression that must reduce to a number once `values` are substituted."""
    return float(evaluate([expr], values, 1)[0, 0])


def function_of(
    exprs: Sequence[sympy.Expr], values: Mapping[sympy.Symbol, float], variable: sympy.Symbol
) -> Callable[[float], np.ndarray]:
    """`exprs` as a compiled function of `variable` alone, the other symbols fixed at `values`
    (compiled once: a run's channel inputs are called at every step of the integrator)."""
    symbols = sorted({s for e in exprs for s in e.free_symbols} | {variable}, key=lambda s: s.name)
    missing = [s.name for s in symbols if s not in values and s != variable]
    if missing:
        raise KeyError(", ".join(missing))
    function = symengine.Lambdify(
        [to_engine(s) for s in symbols], [to_engine(e) for e in exprs], real=True
    )
    base = np.array([0.0 if s == variable else float(values[s]) for s in symbols])
    slot = symbols.index(variable)

    def at(value: float) -> np.ndarray:
        args = base.copy()
        args[slot] = value
        return np.asarray(function(args), dtype=float).reshape(len(exprs))

    return at
