"""Printers: a FunctionPlan becomes plain strings for a template (print first, render second)."""

from __future__ import annotations

from collections.abc import Callable, Mapping
from dataclasses import dataclass
from typing import Any

import sympy
from sympy.printing.c import C99CodePrinter
from sympy.printing.numpy import NumPyPrinter

from eomgen.emit.plan import FunctionPlan, Slot

SMALL_POWER = 4  # x**k for |k| <= 4 is printed as products: exact and faster than pow()
PI = "3.14159265358979323846"
E = "2.71828182845904523536"


@dataclass(frozen=True)
class Block:
    """Printed code for one function: `temps` then `assignments`, as (target, text) pairs."""

    temps: tuple[tuple[str, str], ...]
    assignments: tuple[tuple[str, str], ...]
    operations: int


def _small_power(printer: Any, expr: sympy.Pow) -> str | None:
    base, exp = expr.as_base_exp()
    if exp.is_Integer and 2 <= abs(int(exp)) <= SMALL_POWER:
        text = "*".join([printer.parenthesize(base, 100)] * abs(int(exp)))
        return f"({text})" if exp > 0 else f"(1.0/({text}))"  # a power binds tighter than * and /
    return None


class CPrinter(C99CodePrinter):  # type: ignore[misc]
    """C99 printer that maps symbols to array elements and avoids non-C99 macros (M_PI)."""

    def __init__(self, names: Mapping[sympy.Symbol, str]) -> None:
        super().__init__({"strict": False})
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


class PyPrinter(NumPyPrinter):  # type: ignore[misc]
    """NumPy printer that maps symbols to local names."""

    def __init__(self, names: Mapping[sympy.Symbol, str]) -> None:
        super().__init__({"fully_qualified_modules": True})
        self.names = dict(names)

    def _print_Symbol(self, expr: sympy.Symbol) -> str:
        return str(self.names.get(expr) or super()._print_Symbol(expr))

    def _print_Pow(self, expr: sympy.Pow, rational: bool = False) -> str:
        return _small_power(self, expr) or super()._print_Pow(expr, rational)

    def _print_Pi(self, expr: sympy.Expr) -> str:
        return PI

    def _print_Exp1(self, expr: sympy.Expr) -> str:
        return E


def print_function(
    fp: FunctionPlan, printer: CPrinter | PyPrinter, slot: Callable[[Slot], str]
) -> Block:
    """Print one planned function; `slot` names the target of each assignment."""
    for sym, _ in fp.temps:
        printer.names[sym] = sym.name
    temps = tuple((sym.name, printer.doprint(value)) for sym, value in fp.temps)
    assignments = tuple((slot(s), printer.doprint(v)) for s, v in zip(fp.slots, fp.values))
    return Block(temps, assignments, fp.operations)
