"""Derivatives of expressions with `abs` and `sign`, which forces and outputs may use
(docs/spec.md), for the linearisation.

SymPy's own derivative of |g| for a symbol not declared real is a complex formula (re, im and
unevaluated Derivative terms) that no emitter prints. Away from a kink the real derivatives
are d|g|/dx = sign(g) dg/dx and d sign(g)/dx = 0; here each abs(g) and sign(g) stands in as
a symbol D_k, and the chain rule is applied to those:

    dE/dx = ∂E/∂x + Σ_k ∂E/∂D_k · dD_k/dx,   dD_k/dx = sign(g_k) dg_k/dx (abs) or 0 (sign).

At a kink (g_k = 0) sign(0) = 0 makes this the mean of the two one-sided derivatives, which is
the derivative when there is one. There is none when the one-sided derivatives differ:

    abs:  2 ∂E/∂D_k · ∂g_k/∂x ≠ 0;   sign: E itself jumps by about 2 ∂E/∂D_k, or its
    derivative by 2 ∂²E/∂D_k∂x.

`jumps` gives these expressions, to be evaluated where a kink argument vanishes.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import sympy

from eomgen.derive.engine import contains
from eomgen.errors import Location
from eomgen.model import Model

KINKED = (sympy.Abs, sympy.sign)
UNDEFINED = (sympy.Derivative, sympy.Subs, sympy.DiracDelta, sympy.re, sympy.im)


def has_kinks(expr: sympy.Expr) -> bool:
    return contains(expr, KINKED)


@dataclass(frozen=True)
class Kink:
    """abs(argument) or sign(argument) of an expression; `argument` in the original symbols."""

    kind: type
    argument: sympy.Expr


class _StandIns:
    """E with every abs and sign replaced by a symbol D_k, innermost first."""

    def __init__(self, expr: sympy.Expr) -> None:
        self.table: list[tuple[sympy.Dummy, type, sympy.Expr]] = []  # D_k, kind, g_k(D_<k)
        self.expr = self._visit(expr)
        self.back: dict[sympy.Symbol, sympy.Expr] = {}
        for dummy, kind, argument in self.table:
            self.back[dummy] = kind(argument.xreplace(self.back))
        self._derivatives: dict[tuple[int, sympy.Symbol], sympy.Expr] = {}

    def _visit(self, expr: sympy.Expr) -> sympy.Expr:
        if not expr.args or not has_kinks(expr):
            return expr
        rebuilt: sympy.Expr = expr.func(*(self._visit(a) for a in expr.args))
        if isinstance(rebuilt, (sympy.Abs, sympy.sign)):
            inner: sympy.Expr = rebuilt.args[0]
            for dummy, kind, argument in self.table:  # the same kink twice: one stand-in
                if kind is type(rebuilt) and argument == inner:
                    return dummy
            dummy = sympy.Dummy(f"kink{len(self.table)}")
            self.table.append((dummy, type(rebuilt), inner))
            return dummy
        return rebuilt

    def total(self, expr: sympy.Expr, s: sympy.Symbol) -> sympy.Expr:
        """d expr/ds, expr in s and the stand-ins (result in the stand-ins too)."""
        result = sympy.diff(expr, s)
        for k, (dummy, _, _) in enumerate(self.table):
            if expr.has(dummy):
                result += sympy.diff(expr, dummy) * self.stand_in_derivative(k, s)
        return result

    def stand_in_derivative(self, k: int, s: sympy.Symbol) -> sympy.Expr:
        key = (k, s)
        if key not in self._derivatives:
            _, kind, argument = self.table[k]
            if kind is sympy.sign:
                value: sympy.Expr = sympy.Integer(0)
            else:
                value = sympy.sign(argument) * self.total(argument, s)
            self._derivatives[key] = value
        return self._derivatives[key]


def gradient(expr: sympy.Expr, wrt: Sequence[sympy.Symbol]) -> list[sympy.Expr]:
    """∂expr/∂w for every w of `wrt`, abs and sign differentiated as the module says."""
    stand = _StandIns(expr)
    return [stand.total(stand.expr, w).xreplace(stand.back) for w in wrt]


def jumps(expr: sympy.Expr, wrt: Sequence[sympy.Symbol]) -> list[tuple[Kink, list[sympy.Expr]]]:
    """For each kink of `expr` that depends on `wrt`: the expressions that must all vanish
    where its argument does, for expr to be differentiable there (module docstring)."""
    stand = _StandIns(expr)
    result = []
    for dummy, kind, argument in stand.table:
        if not any(stand.total(argument, w) != 0 for w in wrt):
            continue  # a kink in the parameters or t alone: no kink in the states
        coefficient = sympy.diff(stand.expr, dummy)
        if kind is sympy.Abs:
            terms = [coefficient * stand.total(argument, w) for w in wrt]
        else:
            terms = [coefficient, *(stand.total(coefficient, w) for w in wrt)]
        kink = Kink(kind, argument.xreplace(stand.back))
        result.append((kink, [t.xreplace(stand.back) for t in terms if t != 0]))
    return result


def undefined(expr: sympy.Expr) -> bool:
    """Whether a derivative still holds a term no emitter can print (an unevaluated
    Derivative, a Dirac delta, complex parts)."""
    return bool(expr.has(*UNDEFINED))


def kink_location(model: Model, kink: Kink) -> tuple[Location | None, str]:
    """Where the file writes `kink`: the force or output that contains it (or, if none
    matches exactly, the first that uses abs or sign), and its name."""
    spec = model.spec
    names = [c.name for c in model.coordinates]
    candidates: list[tuple[Location, str, sympy.Expr]] = []
    for key, src in spec.forces.items():
        name = key.replace(" ", "")
        if name in names:
            candidates.append((src.location, f"force on {key}", model.forces[names.index(name)]))
    for key, src in spec.outputs.items():
        if key in model.outputs:
            candidates.append((src.location, f"output {key}", model.outputs[key]))
    kinked = [c for c in candidates if has_kinks(c[2])]
    for location, what, expr in kinked:
        atoms: set[sympy.Expr] = expr.atoms(*KINKED)
        if any(a.args[0] == kink.argument and type(a) is kink.kind for a in atoms):
            return location, what
    if kinked:
        return kinked[0][0], kinked[0][1]
    return None, "the equations"
