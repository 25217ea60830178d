"""Printers: a FunctionPlan becomes plain strings for a template (print first, render second)."""

from __future__ import annotations

import math
from collections.abc import Callable, Mapping
from dataclasses import dataclass
from typing import Any

import sympy
from sympy.printing.c import C99CodePrinter
from sympy.printing.numpy import NumPyPrinter

from eomgen.emit.plan import FunctionPlan, Slot
from eomgen.errors import ModelError

SMALL_POWER = 4  # x**k for |k| <= 4 is printed as products: exact and faster than pow()
PI = "3.14159265358979323846"
E = "2.71828182845904523536"


@dataclass(frozen=True)
class Block:
    """Printed code for one function: `temps` then `assignments`, as (target, text) pairs."""

    temps: tuple[tuple[str, str], ...]
    assignments: tuple[tuple[str, str], ...]
    operations: int


# Terms and factors print in SymPy's own (deterministic) argument order: sorting them for
# display took about half of the emission time of large systems (N = 24 pendulum: 19 s -> 10 s).
ORDER = "none"
EXACT_INTEGERS = 2**53  # every integer up to this size is a double: printed as written


def double_literal(value: float | int | sympy.Rational) -> str:
    """`value` as the shortest literal that reads back as the correctly rounded double, the same
    text in C and Python (`0.5`, `0.3333333333333333`, `1e+20`, `1e-320`).

    Exact numbers are rounded once, by Python's correctly rounded integer division, so a
    30-digit integer or p/q with 400-digit p and q print right where `p.0/q.0` would
    overflow or round twice. A value beyond the range of a double is refused.
    """
    try:
        number = value.p / value.q if isinstance(value, sympy.Rational) else float(value)
    except OverflowError:
        number = math.inf
    if not math.isfinite(number):
        raise ModelError(
            None,
            f"the derived equations contain the constant {_short(value)}, which is not a "
            "finite double",
            "rescale the parameters or units so that every constant stays below 1.8e308",
        )
    return repr(number)


def _short(value: object) -> str:
    text = str(value)
    return text if len(text) <= 40 else f"{text[:20]}...({len(text)} digits)"


def _refuse(printer: Any, expr: sympy.Expr) -> str:
    """Infinite, undefined and complex constants have no place in real-valued code."""
    raise ModelError(
        None,
        f"the derived equations contain '{expr}', which is not a finite real number",
        "a function is taken outside its real domain (e.g. a negative number to a "
        "fractional power) or at a pole",
    )


def _print_integer(printer: Any, expr: sympy.Integer) -> str:
    """Integers that are doubles exactly as themselves; larger ones as rounded doubles."""
    if abs(int(expr)) <= EXACT_INTEGERS:
        return str(int(expr))
    return double_literal(expr)


def _print_rational(printer: Any, expr: sympy.Rational) -> str:
    return double_literal(expr)


def _parenthesize(printer: Any, item: sympy.Basic, level: int, strict: bool = False) -> str:
    """A non-negative number prints as one literal token: no parentheses around it."""
    if isinstance(item, sympy.Rational) and item >= 0:
        return str(printer._print(item))
    return str(super(type(printer), printer).parenthesize(item, level, strict))


def _small_power(printer: Any, expr: sympy.Pow) -> str | None:
    base, exp = expr.as_base_exp()
    if exp.is_Integer and 2 <= abs(int(exp)) <= SMALL_POWER:
        text = "*".join([printer.parenthesize(base, 100)] * abs(int(exp)))
        return f"({text})" if exp > 0 else f"(1.0/({text}))"  # a power binds tighter than * and /
    return None


class CPrinter(C99CodePrinter):  # type: ignore[misc]
    """C99 printer that maps symbols to array elements and avoids non-C99 macros (M_PI)."""

    def __init__(self, names: Mapping[sympy.Symbol, str]) -> None:
        super().__init__({"strict": False, "order": ORDER})
        self.names = dict(names)
        self.math_macros: dict[
            sympy.Expr, str
        ] = {}  # M_SQRT2, M_LN10, M_PI_2 ... are POSIX, not C99: print numbers

    def _print_Symbol(self, expr: sympy.Symbol) -> str:
        return str(self.names.get(expr) or super()._print_Symbol(expr))

    def _print_Pow(self, expr: sympy.Pow) -> str:
        return _small_power(self, expr) or super()._print_Pow(expr)

    def _print_Pi(self, expr: sympy.Expr) -> str:
        return PI

    def _print_Exp1(self, expr: sympy.Expr) -> str:
        return E

    _print_Integer = _print_integer
    _print_Rational = _print_rational
    parenthesize = _parenthesize
    _print_Infinity = _print_NegativeInfinity = _print_ComplexInfinity = _refuse
    _print_NaN = _print_ImaginaryUnit = _refuse


class PyPrinter(NumPyPrinter):  # type: ignore[misc]
    """NumPy printer that maps symbols to local names."""

    def __init__(self, names: Mapping[sympy.Symbol, str]) -> None:
        super().__init__({"fully_qualified_modules": True, "order": ORDER})
        self.names = dict(names)

    def _print_Symbol(self, expr: sympy.Symbol) -> str:
        return str(self.names.get(expr) or super()._print_Symbol(expr))

    def _print_Pow(self, expr: sympy.Pow, rational: bool = False) -> str:
        return _small_power(self, expr) or super()._print_Pow(expr, rational)

    def _print_Pi(self, expr: sympy.Expr) -> str:
        return PI

    def _print_Exp1(self, expr: sympy.Expr) -> str:
        return E

    _print_Integer = _print_integer
    _print_Rational = _print_rational
    parenthesize = _parenthesize
    _print_Infinity = _print_NegativeInfinity = _print_ComplexInfinity = _refuse
    _print_NaN = _print_ImaginaryUnit = _refuse


def print_function(
    fp: FunctionPlan, printer: CPrinter | PyPrinter, slot: Callable[[Slot], str]
) -> Block:
    """Print one planned function; `slot` names the target of each assignment."""
    for sym, _ in fp.temps:
        printer.names[sym] = sym.name
    temps = tuple((sym.name, printer.doprint(value)) for sym, value in fp.temps)
    assignments = tuple((slot(s), printer.doprint(v)) for s, v in zip(fp.slots, fp.values))
    return Block(temps, assignments, fp.operations)
