"""eomgen's own expression parser: Python `ast` with an allow-list, built into SymPy directly.

User text is never evaluated: `ast.parse` only builds a syntax tree, and the
walker below accepts numbers, declared names, + - * / **, unary signs, calls
to a fixed list of math functions, indexing of declared families (`q[i+1]`)
and the sum form `sum(body, i, first, last)` (both bounds included).
Anything else is refused with a message that quotes the offending piece.
"""

from __future__ import annotations

import ast
import difflib
from collections.abc import Callable, Mapping
from dataclasses import dataclass, field
from fractions import Fraction

import sympy

from eomgen.errors import Location, SpecError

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
    "abs": sympy.Abs,
    "sign": sympy.sign,
}
ARITY = {name: 2 if name == "atan2" else 1 for name in FUNCTIONS}
CONSTANTS: dict[str, sympy.Expr] = {"pi": sympy.pi}
MAX_EXPONENT = 1000
MAX_SUM_TERMS = 100_000


@dataclass(frozen=True)
class Family:
    """An indexed family such as `q[1..n]`: element(i) for first <= i <= last."""

    name: str
    first: int
    last: int
    element: Callable[[int], sympy.Expr]


@dataclass(frozen=True)
class Scope:
    """The names an expression may use: plain names and indexed families."""

    names: Mapping[str, sympy.Expr]
    families: Mapping[str, Family] = field(default_factory=dict)
    hints: Mapping[str, str] = field(default_factory=dict)

    def known(self) -> list[str]:
        return [*self.names, *self.families, *FUNCTIONS, *CONSTANTS]


def parse_expression(text: str, location: Location, scope: Scope) -> sympy.Expr:
    """Parse `text` (found at `location`) into a SymPy expression over `scope`."""
    source = text.strip()
    lead = len(text) - len(text.lstrip())
    if not source:
        raise SpecError(location, "empty expression", "write an expression such as 'm*g*l'")
    try:
        tree = ast.parse(source, mode="eval")
    except SyntaxError as exc:
        col = (exc.offset or 1) - 1
        raise SpecError(
            location.shifted(lead + col),
            f"cannot parse expression '{source}': {exc.msg}",
            "expressions use Python syntax: ** for powers, * for products",
        ) from None
    except (RecursionError, MemoryError, ValueError):
        raise SpecError(location, "expression is too deeply nested or malformed") from None
    walker = _Walker(source, location.shifted(lead), scope)
    try:
        return walker.build(tree.body, {})
    except RecursionError:
        raise SpecError(location, "expression is too deeply nested") from None


def parse_integer(text: str, location: Location, scope: Scope) -> int:
    """Parse an expression that must evaluate to an integer (bounds, structural sizes)."""
    value = parse_expression(text, location, scope)
    if not (value.is_Integer):
        raise SpecError(location, f"'{text.strip()}' must evaluate to an integer, got {value}")
    return int(value)


class _Walker:
    def __init__(self, source: str, location: Location, scope: Scope) -> None:
        self.source = source
        self.location = location
        self.scope = scope

    def where(self, node: ast.AST) -> Location:
        if getattr(node, "lineno", 1) == 1:
            return self.location.shifted(getattr(node, "col_offset", 0))
        return Location(self.location.path, self.location.line + node.lineno - 1, node.col_offset + 1)

    def piece(self, node: ast.AST) -> str:
        return ast.get_source_segment(self.source, node) or type(node).__name__

    def fail(self, node: ast.AST, message: str, hint: str = "") -> SpecError:
        return SpecError(self.where(node), message, hint)

    def build(self, node: ast.AST, bound: dict[str, sympy.Expr]) -> sympy.Expr:
        if isinstance(node, ast.Constant):
            return self.number(node)
        if isinstance(node, ast.Name):
            return self.name(node, bound)
        if isinstance(node, ast.BinOp):
            return self.binary(node, bound)
        if isinstance(node, ast.UnaryOp) and isinstance(node.op, (ast.USub, ast.UAdd)):
            operand = self.build(node.operand, bound)
            return -operand if isinstance(node.op, ast.USub) else operand
        if isinstance(node, ast.Call):
            return self.call(node, bound)
        if isinstance(node, ast.Subscript):
            return self.subscript(node, bound)
        if isinstance(node, ast.Attribute):
            raise self.fail(node, f"attribute access '{self.piece(node)}' is not allowed in expressions")
        raise self.fail(
            node,
            f"'{self.piece(node)}' is not allowed in expressions",
            "allowed: numbers, declared names, + - * / **, math functions, q[i], sum(body, i, a, b)",
        )

    def number(self, node: ast.Constant) -> sympy.Expr:
        value = node.value
        if isinstance(value, bool) or not isinstance(value, (int, float)):
            raise self.fail(node, f"'{self.piece(node)}' is not a real number")
        if isinstance(value, int):
            if abs(value) > 10**30:
                raise self.fail(node, f"integer literal '{self.piece(node)}' is too large")
            return sympy.Integer(value)
        literal = self.piece(node).replace("_", "")
        try:
            return sympy.Rational(Fraction(literal).numerator, Fraction(literal).denominator)
        except (ValueError, ZeroDivisionError):
            raise self.fail(node, f"cannot read number '{literal}'") from None

    def name(self, node: ast.Name, bound: dict[str, sympy.Expr]) -> sympy.Expr:
        ident = node.id
        if ident in bound:
            return bound[ident]
        if ident in self.scope.names:
            return self.scope.names[ident]
        if ident in CONSTANTS:
            return CONSTANTS[ident]
        if ident in self.scope.families:
            fam = self.scope.families[ident]
            raise self.fail(
                node, f"'{ident}' is an indexed family", f"index it: {ident}[{fam.first}]..{ident}[{fam.last}]"
            )
        if ident in FUNCTIONS:
            raise self.fail(node, f"'{ident}' is a function", f"call it: {ident}(...)")
        raise self.fail(node, f"unknown symbol '{ident}'", self.suggest(ident, bound))

    def suggest(self, ident: str, bound: Mapping[str, sympy.Expr]) -> str:
        if ident in self.scope.hints:
            return self.scope.hints[ident]
        close = difflib.get_close_matches(ident, [*bound, *self.scope.known()], n=1)
        if close:
            return f"did you mean '{close[0]}'?"
        return "declare it under 'parameters', 'coordinates' or 'inputs'"

    def binary(self, node: ast.BinOp, bound: dict[str, sympy.Expr]) -> sympy.Expr:
        if isinstance(node.op, ast.BitXor):
            raise self.fail(node, f"'^' in '{self.piece(node)}' is not a power", "write powers as a**b")
        left = self.build(node.left, bound)
        right = self.build(node.right, bound)
        op = node.op
        if isinstance(op, ast.Add):
            return left + right
        if isinstance(op, ast.Sub):
            return left - right
        if isinstance(op, ast.Mult):
            return left * right
        if isinstance(op, ast.Div):
            if right == 0:
                raise self.fail(node, f"division by zero in '{self.piece(node)}'")
            return left / right
        if isinstance(op, ast.Pow):
            if right.is_Number and abs(right) > MAX_EXPONENT:
                raise self.fail(node, f"exponent in '{self.piece(node)}' is too large")
            return sympy.Pow(left, right)
        raise self.fail(node, f"operator in '{self.piece(node)}' is not allowed", "use + - * / **")

    def call(self, node: ast.Call, bound: dict[str, sympy.Expr]) -> sympy.Expr:
        if not isinstance(node.func, ast.Name):
            raise self.fail(
                node,
                f"'{self.piece(node)}' is not a call to a math function",
                f"allowed functions: {', '.join(FUNCTIONS)}, sum",
            )
        fname = node.func.id
        if node.keywords or any(isinstance(a, ast.Starred) for a in node.args):
            raise self.fail(node, f"'{self.piece(node)}': keyword or starred arguments are not allowed")
        if fname == "sum":
            return self.sum(node, bound)
        if fname not in FUNCTIONS:
            close = difflib.get_close_matches(fname, [*FUNCTIONS, "sum"], n=1)
            hint = f"did you mean '{close[0]}'?" if close else f"allowed: {', '.join(FUNCTIONS)}, sum"
            raise self.fail(node, f"'{fname}' is not an allowed function", hint)
        if len(node.args) != ARITY[fname]:
            raise self.fail(node, f"{fname} takes {ARITY[fname]} argument(s), got {len(node.args)}")
        return FUNCTIONS[fname](*(self.build(a, bound) for a in node.args))

    def sum(self, node: ast.Call, bound: dict[str, sympy.Expr]) -> sympy.Expr:
        usage = "write sum(body, i, first, last), e.g. sum(k/2*q[i]**2, i, 1, n)"
        if len(node.args) != 4:
            raise self.fail(node, "sum takes 4 arguments", usage)
        body, index, first, last = node.args
        if not isinstance(index, ast.Name):
            raise self.fail(index, f"sum index '{self.piece(index)}' must be a plain name", usage)
        if index.id in self.scope.names or index.id in self.scope.families or index.id in bound:
            raise self.fail(index, f"sum index '{index.id}' hides a name already in use", "pick another letter")
        lo, hi = (self.integer(b, bound) for b in (first, last))
        if hi - lo + 1 > MAX_SUM_TERMS:
            raise self.fail(node, f"sum over {hi - lo + 1} terms is too large")
        terms = [self.build(body, {**bound, index.id: sympy.Integer(i)}) for i in range(lo, hi + 1)]
        return sympy.Add(*terms)

    def integer(self, node: ast.AST, bound: dict[str, sympy.Expr]) -> int:
        value = self.build(node, bound)
        if not value.is_Integer:
            raise self.fail(node, f"'{self.piece(node)}' must be an integer here, got {value}")
        return int(value)

    def subscript(self, node: ast.Subscript, bound: dict[str, sympy.Expr]) -> sympy.Expr:
        if not isinstance(node.value, ast.Name) or node.value.id not in self.scope.families:
            base = self.piece(node.value)
            hint = self.suggest(base, bound) if isinstance(node.value, ast.Name) else ""
            raise self.fail(node, f"'{base}' is not an indexed family", hint)
        fam = self.scope.families[node.value.id]
        index = self.integer(node.slice, bound)
        if not fam.first <= index <= fam.last:
            raise self.fail(
                node,
                f"index {index} of '{fam.name}' is out of range {fam.first}..{fam.last}",
                f"'{self.piece(node)}' must stay within the family's declared range",
            )
        return fam.element(index)
