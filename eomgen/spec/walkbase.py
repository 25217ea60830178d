"""What every step of the expression walk shares: where a node is in the file, the checks
that keep its numbers finite real doubles, and the count of its work against the limits."""

from __future__ import annotations

import ast
from collections.abc import Callable

import sympy

from eomgen.errors import Location, SpecError
from eomgen.names import short
from eomgen.spec.limits import MAX_EXPRESSION_NODES
from eomgen.spec.numbers import coefficient_problem, constant_problem
from eomgen.spec.scope import Scope


class WalkBase:
    """The state of one expression's walk; `smooth` is the hint for refusing abs() and
    sign(), or None where they are allowed."""

    def __init__(
        self, source: str, location: Location, lead: int, scope: Scope, smooth: str | None
    ) -> None:
        self.source = source
        self.location = location  # where the text (before `lead` blanks) starts
        self.lead = lead
        self.scope = scope
        self.smooth = smooth
        self.encoded = source.encode("utf-8")
        self.nodes = 0
        self.terms = 0  # built by the sums so far
        self.depth = 0
        self.calls: dict[tuple[str, tuple[sympy.Expr, ...]], sympy.Expr] = {}

    def column(self, byte_offset: int) -> int:
        """Character offset in `source` of an ast column (which counts UTF-8 bytes)."""
        return len(self.encoded[:byte_offset].decode("utf-8", errors="ignore"))

    def at(self, offset: int) -> Location:
        """Location of character `offset` of `source` (shifted once: see TextLocation)."""
        return self.location.shifted(self.lead + offset)

    def where(self, node: ast.AST) -> Location:
        return self.at(self.column(getattr(node, "col_offset", 0)))

    def piece(self, node: ast.AST) -> str:
        return short(ast.get_source_segment(self.source, node) or type(node).__name__)

    def fail(self, node: ast.AST, message: str, hint: str) -> SpecError:
        return SpecError(self.where(node), message, hint)

    def guard(
        self, node: ast.AST, make: Callable[..., sympy.Expr], *args: sympy.Expr
    ) -> sympy.Expr:
        """make(*args), a SymPy construction for `node`; SymPy's own failures on odd constants
        (asin(sin(1e308)) makes it compare 1e308 - k*pi with pi) are refused at `node`."""
        try:
            return make(*args)
        except (TypeError, ValueError, ArithmeticError, AttributeError, RecursionError):
            raise self.fail(
                node,
                f"SymPy cannot evaluate '{self.piece(node)}'",
                "a function of a very large or unusual constant: write its value as a number",
            ) from None

    def checked(self, node: ast.AST, value: sympy.Expr) -> sympy.Expr:
        """`value`, built at `node`, if its numbers are finite real doubles."""
        problem = constant_problem(value) if value.is_number else coefficient_problem(value)
        if problem:
            what, hint = problem
            raise self.fail(node, f"'{self.piece(node)}' {what}", hint)
        return value

    def combined(self, node: ast.AST, whole: ast.AST, number: sympy.Expr, verb: str) -> None:
        """Refuse, at `node`, a number that the terms or factors of `whole` combine into."""
        problem = constant_problem(number)
        if problem:
            what, hint = problem
            raise self.fail(
                node, f"the numbers in '{self.piece(whole)}' {verb} a value that {what}", hint
            )

    def spend(self, node: ast.AST) -> None:
        """Count one operation against this expression's and the model's limits."""
        self.nodes += 1
        budget = self.scope.budget
        if budget is not None:
            budget.nodes -= 1
        if self.nodes > MAX_EXPRESSION_NODES or (budget is not None and budget.nodes < 0):
            whole = self.nodes > MAX_EXPRESSION_NODES
            raise self.fail(
                node,
                f"this expression builds more than {MAX_EXPRESSION_NODES} operations"
                if whole
                else "the expressions of this file build too many operations together",
                "a sum's body counts once per term; see 'Limits' in docs/spec.md",
            )

    def accumulate(
        self, totals: dict[sympy.Expr, sympy.Expr], value: sympy.Expr, at: ast.AST, whole: ast.AST
    ) -> None:
        """Add the terms of `value` to the running sums of like terms in `totals`, refusing
        at `at` a coefficient that leaves the doubles (or grows past 1000 digits)."""
        for term in sympy.Add.make_args(value):
            coefficient, rest = term.as_coeff_Mul()
            totals[rest] = totals.get(rest, sympy.Integer(0)) + coefficient
            total = totals[rest] * rest if rest.is_number else totals[rest]
            self.combined(at, whole, total, "add up to")


def variable_power_depth(expr: sympy.Expr) -> int:
    """How many powers with a non-numeric exponent nest inside one another in `expr`
    (x**y**z: 2)."""
    return max(
        (1 + variable_power_depth(p.exp) for p in expr.atoms(sympy.Pow) if not p.exp.is_number),
        default=0,
    )
