"""What an expression may name: the math functions, `pi`, and a `Scope` of declared names
and indexed families, with the work `Budget` shared by the expressions of one model."""

from __future__ import annotations

from collections.abc import Callable, Mapping
from dataclasses import dataclass, field

import sympy

from eomgen.spec.limits import MAX_FILE_CALLS, MAX_FILE_NODES

FUNCTIONS: dict[str, Callable[..., sympy.Expr]] = {
    "sin": sympy.sin,
    "cos": sympy.cos,
    "tan": sympy.tan,
    "exp": sympy.exp,
    "log": sympy.log,
    "sqrt": sympy.sqrt,
    "sinh": sympy.sinh,
    "cosh": sympy.cosh,
    "tanh": sympy.tanh,
    "atan": sympy.atan,
    "atan2": sympy.atan2,
    "asin": sympy.asin,
    "acos": sympy.acos,
    "asinh": sympy.asinh,
    "acosh": sympy.acosh,
    "atanh": sympy.atanh,
    "abs": sympy.Abs,
    "sign": sympy.sign,
}
ARITY = {name: 2 if name == "atan2" else 1 for name in FUNCTIONS}
NOT_SMOOTH = ("abs", "sign")  # their derivatives are not functions SymEngine or C know
CONSTANTS: dict[str, sympy.Expr] = {"pi": sympy.pi}
RESERVED = frozenset({"t", "energy", "sum", *FUNCTIONS, *CONSTANTS})  # no declaration's name


@dataclass(frozen=True)
class Family:
    """An indexed family such as `q[1..n]`: element(i) for first <= i <= last."""

    name: str
    first: int
    last: int
    element: Callable[[int], sympy.Expr]


@dataclass
class Budget:
    """The operations and distinct function calls left to the expressions that share it
    (every expression of one model shares one, see eomgen.model)."""

    nodes: int = MAX_FILE_NODES
    calls: int = MAX_FILE_CALLS


@dataclass(frozen=True)
class Scope:
    """The names an expression may use: plain names and indexed families.

    `real_powers` refuses a negative constant raised to a power that is not an integer,
    such as (-1)**x: it is complex, and its derivative puts the imaginary unit into the
    emitted code. The model sets it for every expression that reaches the equations; a
    check's closed form (`(-1)**j` in modes.frequency) is evaluated at integers only.
    `budget`, shared by the scopes the model parses its expressions in, bounds the work of
    all of them together (None: each expression only has its own limits)."""

    names: Mapping[str, sympy.Expr]
    families: Mapping[str, Family] = field(default_factory=dict)
    hints: Mapping[str, str] = field(default_factory=dict)
    real_powers: bool = False
    budget: Budget | None = field(default=None, compare=False, repr=False)

    def known(self) -> list[str]:
        return [*self.names, *self.families, *FUNCTIONS, *CONSTANTS]
