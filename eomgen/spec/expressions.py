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
import math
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
MAX_DIGITS = 1000  # an exact number a**b may have at most this many decimal digits
MAX_SUM_TERMS = 100_000
MAX_TOTAL_TERMS = 1_000_000  # terms built by all the (nested) sums of one expression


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
    # Line breaks (block or continued YAML scalars) become spaces: the expression is
    # one line to Python, and character offsets still match `text` for locations.
    source = text.strip().replace("\r", " ").replace("\n", " ")
    lead = len(text) - len(text.lstrip())
    if not source:
        raise SpecError(location, "empty expression", "write an expression such as 'm*g*l'")
    if "#" in source:  # Python would drop the rest of the line as a comment, silently
        raise SpecError(
            location.shifted(lead + source.index("#")),
            f"'#' is not allowed in expression '{source}'",
            "a YAML comment needs a space before '#' and cannot sit inside quotes or a block scalar",
        )
    try:
        tree = ast.parse(source, mode="eval")
    except SyntaxError as exc:
        # offset is 1-based in characters; 0 (or past the end) means the text ended too early
        col = exc.offset - 1 if exc.offset and exc.offset <= len(source) else len(source)
        raise SpecError(
            location.shifted(lead + col),
            f"cannot parse expression '{source}': {exc.msg}",
            "expressions use Python syntax: ** for powers, * for products",
        ) from None
    except (RecursionError, MemoryError, ValueError):
        raise SpecError(location, "expression is too deeply nested or malformed") from None
    walker = _Walker(source, location, lead, scope)
    try:
        return walker.build(tree.body, {})
    except RecursionError:
        raise SpecError(location, "expression is too deeply nested") from None


def parse_smooth(text: str, location: Location, scope: Scope, hint: str) -> sympy.Expr:
    """parse_expression for an expression that will be differentiated: abs() and sign() are
    refused at `location`, with `hint` saying what to write instead."""
    expr = parse_expression(text, location, scope)
    if expr.has(sympy.Abs, sympy.sign):
        raise SpecError(
            location, "abs() and sign() cannot appear here: this expression is differentiated", hint
        )
    return expr


class _Walker:
    def __init__(self, source: str, location: Location, lead: int, scope: Scope) -> None:
        self.source = source
        self.location = location  # where the text (before `lead` blanks) starts
        self.lead = lead
        self.scope = scope
        self.encoded = source.encode("utf-8")
        self.terms = 0

    def column(self, byte_offset: int) -> int:
        """Character offset in `source` of an ast column (which counts UTF-8 bytes)."""
        return len(self.encoded[:byte_offset].decode("utf-8", errors="ignore"))

    def at(self, offset: int) -> Location:
        """Location of character `offset` of `source` (shifted once: see TextLocation)."""
        return self.location.shifted(self.lead + offset)

    def where(self, node: ast.AST) -> Location:
        return self.at(self.column(getattr(node, "col_offset", 0)))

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
            raise self.fail(
                node, f"attribute access '{self.piece(node)}' is not allowed in expressions"
            )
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
        if not math.isfinite(value):
            raise self.fail(node, f"number '{self.piece(node)}' is too large for a double")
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
                node,
                f"'{ident}' is an indexed family",
                f"index it: {ident}[{fam.first}]..{ident}[{fam.last}]",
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
            start = self.column(node.left.end_col_offset or 0)
            caret = self.source.find("^", start)
            raise SpecError(
                self.at(caret) if caret >= 0 else self.where(node),
                f"'^' in '{self.piece(node)}' is not a power",
                "write powers as a**b",
            )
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
            if (
                right.is_Number
                and left.is_number
                and left != 0
                and self.digits(left, right) > MAX_DIGITS
            ):
                raise self.fail(node, f"'{self.piece(node)}' is too large a number")
            return self.finite(node, sympy.Pow(left, right))
        raise self.fail(node, f"operator in '{self.piece(node)}' is not allowed", "use + - * / **")

    @staticmethod
    def digits(base: sympy.Expr, exponent: sympy.Expr) -> float:
        """About how many decimal digits the exact number base**exponent would have (0 if unknown)."""
        try:
            magnitude = float(sympy.log(abs(base), 10).evalf(15))
        except (TypeError, ValueError):
            return 0.0
        return abs(float(exponent) * magnitude) if math.isfinite(magnitude) else 0.0

    def call(self, node: ast.Call, bound: dict[str, sympy.Expr]) -> sympy.Expr:
        if not isinstance(node.func, ast.Name):
            raise self.fail(
                node,
                f"'{self.piece(node)}' is not a call to a math function",
                f"allowed functions: {', '.join(FUNCTIONS)}, sum",
            )
        fname = node.func.id
        odd = [a for a in node.args if isinstance(a, ast.Starred)] + list(node.keywords)
        if odd:
            first = min(odd, key=lambda a: self.column(a.col_offset))
            raise self.fail(
                first,
                f"'{self.piece(node)}': keyword or starred arguments are not allowed",
                f"pass plain arguments: {fname}(x)",
            )
        if fname == "sum":
            return self.sum(node, bound)
        if fname not in FUNCTIONS:
            close = difflib.get_close_matches(fname, [*FUNCTIONS, "sum"], n=1)
            hint = (
                f"did you mean '{close[0]}'?" if close else f"allowed: {', '.join(FUNCTIONS)}, sum"
            )
            raise self.fail(node, f"'{fname}' is not an allowed function", hint)
        if len(node.args) != ARITY[fname]:
            raise self.fail(node, f"{fname} takes {ARITY[fname]} argument(s), got {len(node.args)}")
        return self.finite(node, FUNCTIONS[fname](*(self.build(a, bound) for a in node.args)))

    def finite(self, node: ast.AST, value: sympy.Expr) -> sympy.Expr:
        """Refuse a constant that is infinite, undefined or complex, e.g. 0**-1, log(0), sqrt(-1)."""
        if value in (sympy.zoo, sympy.oo, -sympy.oo, sympy.nan):
            raise self.fail(
                node,
                f"'{self.piece(node)}' is infinite or undefined",
                "it divides by zero or takes a function at a pole",
            )
        if value.is_number and value.is_extended_real is False:
            raise self.fail(
                node,
                f"'{self.piece(node)}' is not a real number",
                "a function is taken outside its real domain",
            )
        return value

    def sum(self, node: ast.Call, bound: dict[str, sympy.Expr]) -> sympy.Expr:
        usage = "write sum(body, i, first, last), e.g. sum(k/2*q[i]**2, i, 1, n)"
        if len(node.args) != 4:
            raise self.fail(node, f"sum takes 4 arguments, got {len(node.args)}", usage)
        body, index, first, last = node.args
        if not isinstance(index, ast.Name):
            raise self.fail(index, f"sum index '{self.piece(index)}' must be a plain name", usage)
        taken = (self.scope.names, self.scope.families, bound, FUNCTIONS, CONSTANTS, ("sum",))
        if any(index.id in names for names in taken):
            raise self.fail(
                index, f"sum index '{index.id}' hides a name already in use", "pick another letter"
            )
        lo, hi = (self.integer(b, bound) for b in (first, last))
        if hi - lo + 1 > MAX_SUM_TERMS:
            raise self.fail(node, f"sum over {hi - lo + 1} terms is too large")
        self.terms += max(hi - lo + 1, 0)
        if self.terms > MAX_TOTAL_TERMS:
            raise self.fail(
                node, f"the sums in this expression build more than {MAX_TOTAL_TERMS} terms"
            )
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
            hint = ""
            if isinstance(node.value, ast.Name):
                plain = (
                    base in bound
                    or base in self.scope.names
                    or base in CONSTANTS
                    or base in FUNCTIONS
                )
                single = f"'{base}' is a single name, not a family such as q[1..n]"
                hint = single if plain else self.suggest(base, bound)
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
