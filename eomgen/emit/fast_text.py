"""The text of sums, products and symbols without SymPy's generic printing machinery.

SymPy's code printers find a method for every node by walking its class's MRO, compute
each factor's precedence through `could_extract_minus_sign` (which builds −expr to compare
it with expr) and walk the whole tree once more for `re()` before printing: that made up
most of the emission time of large systems (the N = 32 pendulum: 6.5 of 10 s under a
profiler). `FastText` prints the nodes emitted code consists of (Symbol, Add, Mul, integers
and rationals) by direct dispatch on their type, with the same rules and the same text as
SymPy 1.14's StrPrinter._print_Add, CodePrinter._print_Mul and precedence(); every other node
(functions, powers, floats, Piecewise) goes to SymPy's own method, whose children come back
here. An expression that SymPy's doprint would treat specially (an `re` or UnevaluatedExpr,
something unsupported, a number constant to declare, code over several lines) is printed by
SymPy's doprint instead, so the text is always SymPy's (tests/test_fast_text.py compares the
two on random and derived expressions).
"""

from __future__ import annotations

from collections.abc import Callable
from typing import Any

import sympy
from sympy.core.mul import _keep_coeff
from sympy.printing.precedence import PRECEDENCE, precedence

ADD: int = PRECEDENCE["Add"]
MUL: int = PRECEDENCE["Mul"]
POW: int = PRECEDENCE["Pow"]
ATOM: int = PRECEDENCE["Atom"]
SMALL_POWER = 4  # x**k for |k| <= 4 is printed as products: exact and faster than pow()
UNARY_MINUS = 0.5 * (PRECEDENCE["Pow"] + PRECEDENCE["Mul"])  # as CodePrinter._print_Mul


class _Special(Exception):
    """An expression SymPy's doprint rewrites or annotates: print it the slow way."""


SPECIAL = (sympy.re, sympy.UnevaluatedExpr)  # doprint rewrites re() of a real UnevaluatedExpr


def fast_precedence(item: Any) -> float:
    """precedence(item) of sympy.printing.precedence for the common nodes, without
    Mul.could_extract_minus_sign (a canonical product is negative by its leading number)."""
    kind = type(item)
    if kind is sympy.Add:
        return ADD
    if kind is sympy.Mul:
        first = item.args[0]
        return ADD if first.is_Number and first.is_extended_negative else MUL
    if kind is sympy.Symbol or kind is sympy.Dummy:
        return ATOM
    if kind is sympy.Pow:
        return POW
    if isinstance(item, sympy.Integer):
        return ADD if int(item.p) < 0 else ATOM
    if isinstance(item, sympy.Rational):
        return ADD if int(item.p) < 0 else MUL
    return float(precedence(item))


class FastText:
    """A mixin for eomgen's SymPy code printers (listed before them): `doprint` with direct
    dispatch for Symbol, Add, Mul and exact numbers, and the parenthesizing of all eomgen's
    printers: a non-negative number is one literal token, never parenthesized."""

    names: dict[sympy.Symbol, str]
    _print_level: int  # set by sympy's Printer
    _fast = False

    def doprint(self, expr: Any, assign_to: Any = None) -> str:
        if assign_to is not None or not isinstance(expr, sympy.Basic):
            return str(super().doprint(expr, assign_to))  # type: ignore[misc]
        self._not_supported: set[Any] = set()
        self._number_symbols: set[Any] = set()
        self._fast = True
        try:
            lines = self._print(expr).splitlines()
        except _Special:
            lines = []
        finally:
            self._fast = False
        if self._not_supported or self._number_symbols or len(lines) != 1:
            return str(super().doprint(expr))  # type: ignore[misc]
        return "\n".join(self._format_code(lines))  # type: ignore[attr-defined]

    def _print(self, expr: Any, **kwargs: Any) -> str:
        method = FAST.get(type(expr)) if self._fast and not kwargs else None
        if method is None:
            if self._fast and isinstance(expr, SPECIAL):
                raise _Special
            return str(super()._print(expr, **kwargs))  # type: ignore[misc]
        self._print_level += 1
        try:
            return method(self, expr)
        finally:
            self._print_level -= 1

    def parenthesize(self, item: Any, level: float, strict: bool = False) -> str:
        """A non-negative number as one literal token; otherwise StrPrinter.parenthesize."""
        if isinstance(item, sympy.Rational) and item.p >= 0:
            return self._print(item)
        prec = fast_precedence(item)
        if prec < level or (not strict and prec <= level):
            return f"({self._print(item)})"
        return self._print(item)

    def _fast_symbol(self, expr: sympy.Symbol) -> str:
        name = self.names.get(expr)
        return name if name else str(super()._print(expr))  # type: ignore[misc]

    def _fast_add(self, expr: sympy.Add) -> str:
        """StrPrinter._print_Add with the terms in their own order (order='none')."""
        parts: list[str] = []
        for term in expr.args:
            text = self._print(term)
            is_add = term.is_Add
            if text.startswith("-") and not is_add:
                sign, text = "-", text[1:]
            else:
                sign = "+"
            parts.append(sign)
            parts.append(f"({text})" if fast_precedence(term) < ADD or is_add else text)
        sign = parts.pop(0)
        return ("" if sign == "+" else sign) + " ".join(parts)

    def _fast_mul(self, expr: sympy.Mul) -> str:
        """CodePrinter._print_Mul (order='none'): a leading minus, the factors with negative
        rational exponents as the denominator."""
        prec = fast_precedence(expr)
        coeff, rest = expr.as_coeff_Mul()
        sign = ""
        if coeff.is_extended_negative:
            expr, sign = _keep_coeff(-coeff, rest), "-"
        numerator: list[Any] = []
        denominator: list[Any] = []
        bracketed: list[Any] = []  # x**-1 of a product, parenthesized once more
        for item in sympy.Mul.make_args(expr):
            exp = item.exp if item.is_Pow else None
            if item.is_commutative and exp is not None and exp.is_Rational and exp.is_negative:
                if exp != -1:
                    denominator.append(sympy.Pow(item.base, -exp, evaluate=False))
                else:
                    if len(item.args[0].args) != 1 and isinstance(item.base, sympy.Mul):
                        bracketed.append(item)
                    denominator.append(sympy.Pow(item.base, -exp))
            else:
                numerator.append(item)
        numerator = numerator or [sympy.S.One]
        if len(numerator) == 1 and sign == "-":
            top = [self.parenthesize(numerator[0], UNARY_MINUS)]
        else:
            top = [self.parenthesize(x, prec) for x in numerator]
        bottom = [self.parenthesize(x, prec) for x in denominator]
        for item in bracketed:
            if item.base in denominator:
                k = denominator.index(item.base)
                bottom[k] = f"({bottom[k]})"
        if not denominator:
            return sign + "*".join(top)
        if len(denominator) == 1:
            return sign + "*".join(top) + "/" + bottom[0]
        return sign + "*".join(top) + "/(" + "*".join(bottom) + ")"

    def _fast_integer(self, expr: sympy.Integer) -> str:
        return str(self._print_Integer(expr))  # type: ignore[attr-defined]

    def _fast_rational(self, expr: sympy.Rational) -> str:
        return str(self._print_Rational(expr))  # type: ignore[attr-defined]


FAST: dict[type, Callable[[Any, Any], str]] = {
    sympy.Symbol: FastText._fast_symbol,
    sympy.Dummy: FastText._fast_symbol,
    sympy.Add: FastText._fast_add,
    sympy.Mul: FastText._fast_mul,
    sympy.Rational: FastText._fast_rational,
    type(sympy.S.Half): FastText._fast_rational,
}
for _integer in (sympy.Integer(2), sympy.S.One, sympy.S.Zero, sympy.S.NegativeOne):
    FAST[type(_integer)] = FastText._fast_integer
