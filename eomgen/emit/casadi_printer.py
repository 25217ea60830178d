"""The casadi printer: sympy expressions as Python text over casadi's functions, for
eomgen.emit.casadi_module (the text only: casadi is imported by the emitted module)."""

from __future__ import annotations

from collections.abc import Mapping
from typing import Any

import sympy
from sympy.core.function import Application
from sympy.printing.pycode import PythonCodePrinter

from eomgen.emit.fast_text import FastText
from eomgen.emit.printing import ORDER, DoubleLiterals, small_power
from eomgen.errors import ModelError

# sympy's name of a function -> casadi's; every other function is refused (CasadiPrinter._print)
CASADI_FUNCTIONS = {
    **{name: name for name in ("sin", "cos", "tan", "exp", "log", "sinh", "cosh", "tanh")},
    **{name: name for name in ("asin", "acos", "atan", "atan2", "asinh", "acosh", "atanh")},
    "Abs": "fabs",
    "sign": "sign",
}
CASADI_PRINTED = frozenset([*CASADI_FUNCTIONS, "Min", "Max", "Piecewise", "And", "Or", "Not"])
CASADI_RELATIONS = {"<": "lt", "<=": "le", ">": "gt", ">=": "ge", "==": "eq", "!=": "ne"}


class CasadiPrinter(FastText, DoubleLiterals, PythonCodePrinter):  # type: ignore[misc]
    """Python printer of casadi expressions (SX or MX): casadi.sin, casadi.fabs, casadi.fmin,
    casadi.if_else for Piecewise, casadi.lt and casadi.logic_and for its conditions. A function
    casadi has no counterpart for in this table is refused rather than printed as Python's."""

    def __init__(self, names: Mapping[sympy.Symbol, str]) -> None:
        super().__init__({"fully_qualified_modules": True, "order": ORDER})
        self.names = dict(names)
        self.known_functions = {k: f"casadi.{v}" for k, v in CASADI_FUNCTIONS.items()}

    def _print(self, expr: Any, **kwargs: Any) -> str:
        kind = type(expr).__name__
        if isinstance(expr, Application) and kind not in CASADI_PRINTED:
            raise ModelError(
                None,
                f"the derived equations contain {kind}(), which the casadi target does not print",
                "casadi prints the functions a system file may use (docs/spec.md); emit c or "
                "numpy for this one",
            )
        return str(super()._print(expr, **kwargs))

    def _call(self, function: str, *args: sympy.Basic) -> str:
        return f"casadi.{function}({', '.join(self._print(a) for a in args)})"

    def _print_Abs(self, expr: sympy.Expr) -> str:
        return self._call("fabs", *expr.args)

    def _print_sign(self, expr: sympy.Expr) -> str:
        return self._call("sign", *expr.args)

    def _nested(self, function: str, args: tuple[sympy.Basic, ...]) -> str:
        """function(a, function(b, c)) for an n-ary Min, Max, And or Or."""
        text = self._print(args[-1])
        for arg in reversed(args[:-1]):
            text = f"casadi.{function}({self._print(arg)}, {text})"
        return text

    def _print_Min(self, expr: sympy.Expr) -> str:
        return self._nested("fmin", expr.args)

    def _print_Max(self, expr: sympy.Expr) -> str:
        return self._nested("fmax", expr.args)

    def _print_And(self, expr: sympy.Expr) -> str:
        return self._nested("logic_and", expr.args)

    def _print_Or(self, expr: sympy.Expr) -> str:
        return self._nested("logic_or", expr.args)

    def _print_Not(self, expr: sympy.Expr) -> str:
        return self._call("logic_not", *expr.args)

    def _print_Relational(self, expr: sympy.Expr) -> str:
        return self._call(CASADI_RELATIONS[expr.rel_op], expr.lhs, expr.rhs)

    def _print_Piecewise(self, expr: sympy.Piecewise) -> str:
        """Nested casadi.if_else; a Piecewise without an otherwise branch is undefined
        somewhere and refused."""
        value, condition = expr.args[-1]
        if condition is not sympy.true:
            raise ModelError(
                None,
                f"the derived equations contain '{expr}', which is undefined where no "
                "condition holds",
                "give the piecewise expression an otherwise branch",
            )
        text = self._print(value)
        for value, condition in reversed(expr.args[:-1]):
            text = f"casadi.if_else({self._print(condition)}, {self._print(value)}, {text})"
        return text

    def _print_Pow(self, expr: sympy.Pow, rational: bool = False) -> str:
        base, exp = expr.as_base_exp()
        if exp == sympy.S.Half:
            return self._call("sqrt", base)
        if exp == -sympy.S.Half:
            return f"(1.0/{self._call('sqrt', base)})"
        return small_power(self, expr) or self._call("power", base, exp)
