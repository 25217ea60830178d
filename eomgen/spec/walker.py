"""The walk over an expression's syntax tree that builds SymPy objects from an allow-list.

Every node is built bottom-up and checked where it is built, so that an error names the
offending token: a constant that is not a finite real double (eomgen.spec.numbers), a
function that cannot be differentiated where the expression is, or more work than the
limits allow (eomgen.spec.limits). Chains of + and - are built as one sum, so that a long
sum costs one SymPy Add rather than one per term.
"""

from __future__ import annotations

import ast
import difflib
import operator
import re
from fractions import Fraction

import sympy

from eomgen.errors import SpecError
from eomgen.names import MAX_NAME_LENGTH, short
from eomgen.spec.limits import MAX_EXPRESSION_CALLS, MAX_SUM_TERMS
from eomgen.spec.numbers import (
    DOUBLE_MAX_LOG10,
    DOUBLE_MIN_LOG10,
    atoms_problem,
    constant_problem,
    power_magnitude,
)
from eomgen.spec.scope import ARITY, CONSTANTS, FUNCTIONS, NOT_SMOOTH
from eomgen.spec.walkbase import WalkBase, variable_power_depth

MAX_EXPONENT = 1000  # |b| in a**b, for a symbolic a too
MAX_VARIABLE_POWERS = 4  # a**b**c**d with b, c, d not numbers: derivatives double per level
MAX_LITERAL_EXPONENT = 1000  # |e| in a literal 1.5e-e: far outside the doubles at 400 digits
EXPONENT = re.compile(r"[eE]([-+]?\d+)$")
MAX_ROOT = 1000  # q in a**(p/q) for a number a: 2**0.30103 would be a root of degree 100000
MAX_INTEGER_LITERAL = 10**30  # a longer integer is more likely a typo than meant exactly
MAX_NESTING = 50  # levels of parentheses, calls, powers and signs inside one another
INCREMENTAL_FACTORS = 64  # a longer product chain is multiplied out in one Mul (see product)
ALLOWED = "allowed: numbers, declared names, + - * / **, math functions, q[i], sum(body, i, a, b)"
SUM_USAGE = "write sum(body, i, first, last), e.g. sum(k/2*q[i]**2, i, 1, n)"


class Walker(WalkBase):
    """Builds one expression from its syntax tree."""

    # -- the tree ------------------------------------------------------------------------

    def build(self, node: ast.AST, bound: dict[str, sympy.Expr]) -> sympy.Expr:
        self.spend(node)
        self.depth += 1
        if self.depth > MAX_NESTING:
            raise self.fail(
                node,
                f"the expression is too deeply nested (more than {MAX_NESTING} levels)",
                "split it: name parts of it as parameters or outputs",
            )
        try:
            return self.node(node, bound)
        finally:
            self.depth -= 1

    def node(self, node: ast.AST, bound: dict[str, sympy.Expr]) -> sympy.Expr:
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
                node,
                f"attribute access '{self.piece(node)}' is not allowed in expressions",
                "names have no attributes or methods: " + ALLOWED,
            )
        raise self.fail(node, f"'{self.piece(node)}' is not allowed in expressions", ALLOWED)

    def number(self, node: ast.Constant) -> sympy.Expr:
        value = node.value
        if isinstance(value, bool) or not isinstance(value, (int, float)):
            hint = {
                bool: "write 1 or 0",
                complex: "expressions are real: there are no imaginary numbers",
            }.get(type(value), "expressions have no strings")
            raise self.fail(node, f"'{self.piece(node)}' is not a real number", hint)
        if isinstance(value, int):
            written = ast.get_source_segment(self.source, node) or ""
            if written[:2].lower() in ("0x", "0o", "0b"):
                raise self.fail(
                    node,
                    f"'{short(written)}' is not a decimal number",
                    "write numbers in decimal, e.g. 16 for 0x10",
                )
            if abs(value) > MAX_INTEGER_LITERAL:
                raise self.fail(
                    node,
                    f"integer literal '{self.piece(node)}' is too large",
                    "integers are written with at most 31 digits: write 1e31 for 10**31",
                )
            return sympy.Integer(value)
        literal = (ast.get_source_segment(self.source, node) or repr(value)).replace("_", "")
        exponent = EXPONENT.search(literal)
        if exponent and abs(int(exponent.group(1))) > MAX_LITERAL_EXPONENT:  # never build 10**e
            too = "small" if exponent.group(1).startswith("-") else "large"
            raise self.fail(
                node,
                f"number '{short(literal)}' is too {too} for a double",
                "the emitted code computes in doubles (1e-308 to 1e308): rescale the units",
            )
        try:
            exact = Fraction(literal)
        except (ValueError, ZeroDivisionError):
            raise self.fail(
                node, f"cannot read number '{short(literal)}'", "write e.g. 0.5 or 2.0e4"
            ) from None
        number = sympy.Rational(exact.numerator, exact.denominator)
        problem = constant_problem(number)
        if problem:
            what, hint = problem
            raise self.fail(node, f"number '{self.piece(node)}' {what}", hint)
        return number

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
        raise self.fail(node, f"unknown symbol '{short(ident)}'", self.suggest(ident, bound))

    def suggest(self, ident: str, bound: dict[str, sympy.Expr]) -> str:
        if ident in self.scope.hints:
            return self.scope.hints[ident]
        if len(ident) <= MAX_NAME_LENGTH:
            close = difflib.get_close_matches(ident, [*bound, *self.scope.known()], n=1)
            if close:
                return f"did you mean '{close[0]}'?"
        return "declare it under 'parameters', 'coordinates' or 'inputs'"

    def binary(self, node: ast.BinOp, bound: dict[str, sympy.Expr]) -> sympy.Expr:
        op = node.op
        if isinstance(op, (ast.Add, ast.Sub)):
            return self.sum_chain(node, bound)
        if isinstance(op, (ast.Mult, ast.Div)):
            return self.product(node, bound)
        if isinstance(op, ast.Pow):
            return self.power(node, bound)
        if isinstance(op, ast.BitXor):
            start = self.column(node.left.end_col_offset or 0)
            caret = self.source.find("^", start)
            raise SpecError(
                self.at(caret) if caret >= 0 else self.where(node),
                f"'^' in '{self.piece(node)}' is not a power",
                "write powers as a**b",
            )
        raise self.fail(node, f"operator in '{self.piece(node)}' is not allowed", "use + - * / **")

    def chain(self, node: ast.BinOp, ops: tuple[type[ast.operator], ...]) -> list[ast.BinOp]:
        """The left spine of a chain such as a - b + c, outermost first."""
        spine = [node]
        while isinstance(spine[-1].left, ast.BinOp) and isinstance(spine[-1].left.op, ops):
            spine.append(spine[-1].left)
            self.spend(spine[-1])
        return spine

    def sum_chain(self, node: ast.BinOp, bound: dict[str, sympy.Expr]) -> sympy.Expr:
        """a + b - c as one Add (what (a + b) - c gives, in one step); the running sum of the
        like terms is checked term by term, to name the term at which a number overflows."""
        spine = self.chain(node, (ast.Add, ast.Sub))
        operands = [(spine[-1].left, False)]
        operands += [(n.right, isinstance(n.op, ast.Sub)) for n in reversed(spine)]
        totals: dict[sympy.Expr, sympy.Expr] = {}
        terms = []
        for operand, minus in operands:
            value = self.build(operand, bound)
            terms.append(-value if minus else value)
            self.accumulate(totals, terms[-1], operand, node)
        return self.checked(node, self.guard(node, sympy.Add, *terms))

    def product(self, node: ast.BinOp, bound: dict[str, sympy.Expr]) -> sympy.Expr:
        """a * b / c left to right as Python reads it. A chain of more than
        INCREMENTAL_FACTORS factors multiplies the rest in one Mul: the same value, without
        one Mul per factor (which costs the square of the length)."""
        spine = self.chain(node, (ast.Mult, ast.Div))
        result = self.build(spine[-1].left, bound)
        rest: list[sympy.Expr] = []
        coefficient = result.as_coeff_Mul()[0]
        for step, op_node in enumerate(reversed(spine)):
            value = self.build(op_node.right, bound)
            if isinstance(op_node.op, ast.Div):
                if value == 0:
                    raise self.fail(
                        op_node,
                        f"division by zero in '{self.piece(op_node)}'",
                        f"'{self.piece(op_node.right)}' is 0 whatever the values of the names",
                    )
                value = sympy.Pow(value, -1)
            coefficient *= value.as_coeff_Mul()[0]
            self.combined(op_node.right, op_node, coefficient, "multiply to")
            if step < INCREMENTAL_FACTORS:
                result = self.guard(op_node, operator.mul, result, value)
            else:
                rest.append(value)
        if rest:
            result = self.guard(node, sympy.Mul, result, *rest)
        return self.checked(node, result)

    def power(self, node: ast.BinOp, bound: dict[str, sympy.Expr]) -> sympy.Expr:
        base = self.build(node.left, bound)
        exponent = self.build(node.right, bound)
        if exponent.is_Number and abs(exponent) > MAX_EXPONENT:
            raise self.fail(
                node,
                f"exponent in '{self.piece(node)}' is too large",
                f"exponents are at most {MAX_EXPONENT} in magnitude",
            )
        if not exponent.is_number and 1 + variable_power_depth(exponent) > MAX_VARIABLE_POWERS:
            raise self.fail(
                node,
                f"'{self.piece(node)}' nests more than {MAX_VARIABLE_POWERS} powers with "
                "variable exponents",
                "each derivative of x**x**x doubles in size: write such a tower with exp and log "
                "of named parts, or rethink the model",
            )
        if base.is_number and exponent.is_number and base != 0:
            size = power_magnitude(base, exponent)
            if size is not None and not DOUBLE_MIN_LOG10 <= size <= DOUBLE_MAX_LOG10:
                what = "too large" if size > 0 else "too small (it would round to 0)"
                raise self.fail(
                    node,
                    f"'{self.piece(node)}' is {what} a number for a double",
                    "the emitted code computes in doubles: rescale the units",
                )
        if base.is_number and isinstance(exponent, sympy.Rational) and exponent.q > MAX_ROOT:
            raise self.fail(
                node,
                f"'{self.piece(node)}' takes a root of degree above {MAX_ROOT} of a number",
                "SymPy cannot reason about such a root: write the power's value as a decimal",
            )
        fractional = self.scope.real_powers and base.is_number and not exponent.is_Integer
        if fractional and bool(base.evalf(20) < 0):  # numerically: SymPy's sign queries hang
            raise self.fail(
                node,
                f"'{self.piece(node)}' is a negative number to a power that is not an "
                "integer: it is complex",
                "raise a negative number to integer powers only, e.g. cos(pi*x) for (-1)**x",
            )
        return self.checked(node, self.guard(node, sympy.Pow, base, exponent))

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
            raise self.fail(node, f"'{short(fname)}' is not an allowed function", hint)
        if len(node.args) != ARITY[fname]:
            raise self.fail(
                node,
                f"{fname} takes {ARITY[fname]} argument(s), got {len(node.args)}",
                "atan2(y, x) takes two arguments, the other functions one",
            )
        if fname in NOT_SMOOTH and self.smooth is not None:
            raise self.fail(
                node,
                "abs() and sign() cannot appear here: this expression is differentiated",
                self.smooth,
            )
        args = tuple(self.build(a, bound) for a in node.args)
        key = (fname, args)
        if key not in self.calls:
            budget = self.scope.budget
            if budget is not None:
                budget.calls -= 1
            if len(self.calls) >= MAX_EXPRESSION_CALLS or (budget is not None and budget.calls < 0):
                raise self.fail(
                    node,
                    f"this expression calls math functions more than {MAX_EXPRESSION_CALLS} "
                    "times with different arguments"
                    if len(self.calls) >= MAX_EXPRESSION_CALLS
                    else "the expressions of this file call math functions too often together",
                    "see 'Limits' in docs/spec.md",
                )
            value = self.checked(node, self.guard(node, FUNCTIONS[fname], *args))
            problem = atoms_problem(value)
            if problem:
                raise self.fail(
                    node, f"'{self.piece(node)}' holds a number that {problem[0]}", problem[1]
                )
            self.calls[key] = value
        return self.calls[key]

    def sum(self, node: ast.Call, bound: dict[str, sympy.Expr]) -> sympy.Expr:
        if len(node.args) != 4:
            raise self.fail(node, f"sum takes 4 arguments, got {len(node.args)}", SUM_USAGE)
        body, index, first, last = node.args
        if not isinstance(index, ast.Name):
            raise self.fail(
                index, f"sum index '{self.piece(index)}' must be a plain name", SUM_USAGE
            )
        taken = (self.scope.names, self.scope.families, bound, FUNCTIONS, CONSTANTS, ("sum",))
        if any(index.id in names for names in taken):
            raise self.fail(
                index, f"sum index '{index.id}' hides a name already in use", "pick another letter"
            )
        lo, hi = (self.integer(b, bound) for b in (first, last))
        count = max(hi - lo + 1, 0)
        if count > MAX_SUM_TERMS:
            raise self.fail(
                node,
                f"sum over {short(str(count))} terms is too large",
                f"the sums of one expression build at most {MAX_SUM_TERMS} terms together",
            )
        self.terms += count
        if self.terms > MAX_SUM_TERMS:
            raise self.fail(
                node,
                f"the sums in this expression build more than {MAX_SUM_TERMS} terms",
                "nested sums multiply their lengths: see 'Limits' in docs/spec.md",
            )
        totals: dict[sympy.Expr, sympy.Expr] = {}
        terms = []
        for i in range(lo, hi + 1):
            terms.append(self.build(body, {**bound, index.id: sympy.Integer(i)}))
            self.accumulate(totals, terms[-1], node, node)
        return self.checked(node, self.guard(node, sympy.Add, *terms))

    def integer(self, node: ast.AST, bound: dict[str, sympy.Expr]) -> int:
        value = self.build(node, bound)
        if not value.is_Integer:
            raise self.fail(
                node,
                f"'{self.piece(node)}' must be an integer here, got {short(str(value))}",
                "indices and sum bounds are integers: numbers, structural parameters, indices",
            )
        return int(value)

    def subscript(self, node: ast.Subscript, bound: dict[str, sympy.Expr]) -> sympy.Expr:
        if not isinstance(node.value, ast.Name) or node.value.id not in self.scope.families:
            base = self.piece(node.value)
            hint = "index a declared family: q[i] for coordinates q[1..n]"
            if isinstance(node.value, ast.Name):
                plain = (
                    base in bound
                    or base in self.scope.names
                    or base in CONSTANTS
                    or base in FUNCTIONS
                )
                single = f"'{base}' is a single name, not a family such as q[1..n]"
                hint = single if plain else self.suggest(node.value.id, bound)
            raise self.fail(node, f"'{base}' is not an indexed family", hint)
        fam = self.scope.families[node.value.id]
        index = self.integer(node.slice, bound)
        if not fam.first <= index <= fam.last:
            raise self.fail(
                node,
                f"index {short(str(index))} of '{fam.name}' is out of range {fam.first}..{fam.last}",
                f"'{self.piece(node)}' must stay within the family's declared range",
            )
        return fam.element(index)
