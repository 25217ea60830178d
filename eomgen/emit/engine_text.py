"""SymEngine trees printed as SymPy's printers print them, without building the SymPy tree.

Emission CSEs in SymEngine; converting every reduced expression back to SymPy
(eomgen.derive.engine.Rebuilder) only to print it took as long as the printing (the N = 32
pendulum: 1 s of 3.5 s). `EngineText.engine_doprint(e, rebuild)` gives exactly the text of
`doprint(rebuild(e))` (tests/test_fast_text.py): sums, products, symbols, exact numbers and
small integer powers are printed from the SymEngine nodes with the rules of FastText (SymPy
1.14's), and any other node is rebuilt in SymPy and printed by FastText, at the depth it would
have had (SymPy's Float printing depends on it). An expression SymPy's doprint would treat
specially goes through `doprint(rebuild(e))` itself.
"""

from __future__ import annotations

from collections.abc import Callable
from typing import Any

import symengine
import sympy

from eomgen.derive.engine import EngineExpr, Rebuilder
from eomgen.emit.fast_text import (
    ADD,
    ATOM,
    MUL,
    POW,
    SMALL_POWER,
    UNARY_MINUS,
    FastText,
    _Special,
    fast_precedence,
)

STRUCTURAL = (sympy.Add, sympy.Mul, sympy.Pow, sympy.Rational)  # what a product looks into
_ADD, _MUL, _POW, _SYMBOL = symengine.Add, symengine.Mul, symengine.Pow, symengine.Symbol
_RATIONAL, _INTEGER, _NUMBER = symengine.Rational, symengine.Integer, symengine.Number


class EngineText(FastText):
    """FastText that also prints SymEngine trees (`engine_doprint`)."""

    _rebuild: Rebuilder
    _atoms: dict[EngineExpr, str]  # the text of each symbol and integer met with _rebuild

    def one(self) -> str:
        """The literal 1.0 in the printer's type, for 1.0/(x*x)."""
        return "1.0"

    def engine_doprint(self, expr: EngineExpr, rebuild: Rebuilder) -> str:
        """doprint(rebuild(expr)), from the SymEngine tree; the temporaries renamed by
        `rebuild` are printed by their names."""
        self._not_supported = set()
        self._number_symbols = set()
        if getattr(self, "_rebuild", None) is not rebuild:
            self._rebuild = rebuild
            self._atoms = {}
        self._fast = True
        try:
            lines = self._engine(expr, 1).splitlines()
        except _Special:
            lines = []
        finally:
            self._fast = False
        if self._not_supported or self._number_symbols or len(lines) != 1:
            return self.doprint(rebuild(expr))
        return "\n".join(self._format_code(lines))  # type: ignore[attr-defined]

    def _engine(self, expr: EngineExpr, depth: int) -> str:
        """The text of the node at `depth` (the root is at depth 1, as in Printer._print)."""
        kind = type(expr)
        if kind is _SYMBOL or kind is _INTEGER:  # the same text at every depth
            text = self._atoms.get(expr)
            if text is None:
                name = self._rebuild.rename.get(expr)  # a temporary's
                text = self._sympy_text(expr, depth) if name is None else name
                self._atoms[expr] = text
            return text
        if kind is _MUL:
            return self._engine_mul(expr, depth)
        if kind is _ADD:
            return self._engine_add(expr, depth)
        if kind is _POW:
            text = self._engine_small_power(expr, depth)
            if text is not None:
                return text
        return self._sympy_text(expr, depth)

    def _sympy_text(self, expr: EngineExpr, depth: int) -> str:
        """The node rebuilt in SymPy and printed by FastText, at its depth."""
        return self._at_depth(depth, self._print, self._rebuild(expr))

    def _at_depth(self, depth: int, method: Callable[[Any], str], node: sympy.Basic) -> str:
        """method(node) for a SymPy node at `depth` (Printer._print counts the levels)."""
        level = self._print_level
        self._print_level = depth - 1
        try:
            return method(node)
        finally:
            self._print_level = level

    def _native(self, item: EngineExpr) -> bool:
        """Whether the node is printed from SymEngine (its rebuilt SymPy node is of the same
        kind); a function, exp(x) or a float is rebuilt, and the rebuilt node may be of
        another kind (exp(x) is evaluated)."""
        kind = type(item)
        if kind is _ADD or kind is _MUL or kind is _SYMBOL or isinstance(item, _RATIONAL):
            return True
        return kind is _POW and item.args[0] != symengine.E

    def _engine_parenthesize(self, item: EngineExpr, level: float, depth: int) -> str:
        """FastText.parenthesize of the rebuilt item."""
        if not self._native(item):
            rebuilt = self._rebuild(item)
            return self._at_depth(depth, lambda node: self.parenthesize(node, level), rebuilt)
        if isinstance(item, _RATIONAL) and not item.is_negative:
            return self._engine(item, depth)
        prec = self._native_precedence(item)
        text = self._engine(item, depth)
        return f"({text})" if prec <= level else text

    @staticmethod
    def _native_precedence(item: EngineExpr) -> float:
        """fast_precedence of the rebuilt item, for a node printed from SymEngine (_native)."""
        kind = type(item)
        if kind is _ADD:
            return ADD
        if kind is _MUL:
            first = item.args[0]
            return ADD if isinstance(first, _NUMBER) and first.is_negative else MUL
        if kind is _SYMBOL:
            return ATOM
        if kind is _POW:
            return POW
        if isinstance(item, _INTEGER):
            return ADD if item.is_negative else ATOM
        return ADD if item.is_negative else MUL  # a rational

    def _engine_add(self, expr: EngineExpr, depth: int) -> str:
        """FastText._fast_add of the rebuilt sum (its terms in SymEngine's order)."""
        parts: list[str] = []
        for term in expr.args:
            text = self._engine(term, depth + 1)
            if self._native(term):
                is_add, prec = False, self._native_precedence(term)
            else:  # a term of a SymEngine sum is never a sum; a rebuilt one may be
                rebuilt = self._rebuild(term)
                is_add, prec = rebuilt.is_Add, fast_precedence(rebuilt)
            if text.startswith("-") and not is_add:
                sign, text = "-", text[1:]
            else:
                sign = "+"
            parts.append(sign)
            parts.append(f"({text})" if prec < ADD or is_add else text)
        sign = parts.pop(0)
        return ("" if sign == "+" else sign) + " ".join(parts)

    def _engine_mul(self, expr: EngineExpr, depth: int) -> str:
        """FastText._fast_mul of the rebuilt product."""
        args = expr.args
        for arg in args:
            if not self._native(arg) and isinstance(self._rebuild(arg), STRUCTURAL):
                return self._sympy_text(expr, depth)  # SymPy sees other factors
        prec = self._native_precedence(expr)
        first = args[0]
        sign = ""
        items: list[EngineExpr] = list(args)
        if isinstance(first, _NUMBER) and first.is_negative:
            rest = args[1:]
            if len(rest) == 1 and type(rest[0]) is _POW and isinstance(rest[0].args[0], _NUMBER):
                return self._sympy_text(expr, depth)  # -c * 2**(1/2) may merge in SymPy
            sign = "-"
            minus_one = isinstance(first, _INTEGER) and first == -1  # -1.0 stays: -1.0*x
            items = list(rest) if minus_one else [-first, *rest]
        numerator: list[EngineExpr] = []
        denominator: list[tuple[EngineExpr, EngineExpr]] = []  # (base, -exponent)
        for item in items:
            if type(item) is _POW:
                base, exp = item.args
                if isinstance(exp, _RATIONAL) and exp.is_negative and base != symengine.E:
                    if exp == -1 and type(base) is _MUL:  # SymEngine distributes those
                        return self._sympy_text(expr, depth)
                    denominator.append((base, -exp))
                    continue
            numerator.append(item)
        if not numerator:
            top = ["1"]
        elif len(numerator) == 1 and sign == "-":
            top = [self._engine_parenthesize(numerator[0], UNARY_MINUS, depth + 1)]
        else:
            top = [self._engine_parenthesize(x, prec, depth + 1) for x in numerator]
        bottom = [
            self._engine_parenthesize(base, prec, depth + 1)
            if exp == 1
            else self._engine_power(base, exp, depth + 1)  # Pow(base, -exp): 60 > prec
            for base, exp in denominator
        ]
        if not denominator:
            return sign + "*".join(top)
        if len(denominator) == 1:
            return sign + "*".join(top) + "/" + bottom[0]
        return sign + "*".join(top) + "/(" + "*".join(bottom) + ")"

    def _engine_power(self, base: EngineExpr, exp: EngineExpr, depth: int) -> str:
        """The text of Pow(base, exp, evaluate=False) at `depth`, exp > 0."""
        if isinstance(exp, _INTEGER) and 2 <= int(exp) <= SMALL_POWER:
            return f"({self._factors(base, int(exp), depth)})"
        power = sympy.Pow(self._rebuild(base), self._rebuild(exp), evaluate=False)
        return self._at_depth(depth, self._print, power)

    def _engine_small_power(self, expr: EngineExpr, depth: int) -> str | None:
        """small_power (eomgen.emit.printing) of the rebuilt power, or None for SymPy's rule."""
        base, exp = expr.args
        if not isinstance(exp, _INTEGER) or base == symengine.E or isinstance(base, _RATIONAL):
            return None  # exp(x); Pow(1/q, e) reads (q, -e) in SymPy's as_base_exp
        k = int(exp)
        if not 2 <= abs(k) <= SMALL_POWER:
            return None
        text = self._factors(base, abs(k), depth)
        return f"({text})" if k > 0 else f"({self.one()}/({text}))"

    def _factors(self, base: EngineExpr, k: int, depth: int) -> str:
        """base*base*...*base, k times, for the power at `depth` (small_power's product)."""
        return "*".join([self._engine_parenthesize(base, 100, depth + 1)] * k)
