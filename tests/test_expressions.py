"""eomgen's expression parser: what it builds, and what it refuses (message and exact location).

Every expression is parsed as if it started at line 7, column 12 of `expr.yaml`, so
a piece at 0-based character offset k of the text is reported at column 12 + k.
"""

from __future__ import annotations

import pytest
import sympy

from eomgen.errors import Location, SpecError
from eomgen.spec.expressions import (
    ARITY,
    FUNCTIONS,
    MAX_TOTAL_TERMS,
    Family,
    Scope,
    parse_expression,
)

LINE, COL = 7, 12
START = Location("expr.yaml", LINE, COL)

x, y, z, a, k, m, theta = sympy.symbols("x y z a k m theta")
Q = {i: sympy.Symbol(f"q[{i}]") for i in range(1, 4)}
SCOPE = Scope(
    names={"x": x, "y": y, "z": z, "a": a, "k": k, "m": m, "theta": theta, "n": sympy.Integer(3)},
    families={"q": Family("q", 1, 3, Q.__getitem__)},
)


def parse(text: str) -> sympy.Expr:
    return parse_expression(text, START, SCOPE)


def refusal(text: str) -> SpecError:
    with pytest.raises(SpecError) as info:
        parse(text)
    return info.value


# (expression, 0-based offset of the offending character, part of the message, part of the hint)
REFUSED = [
    (
        "x + __import__('os').system('true')",
        4,
        "'__import__('os').system('true')' is not a call",
        "sin",
    ),
    ("x + ().__class__", 4, "attribute access '().__class__'", ""),
    ("x + y.real", 4, "attribute access 'y.real' is not allowed", ""),
    ("x + (lambda: 1)", 5, "'lambda: 1' is not allowed", "allowed:"),
    ("x + [i for i in y]", 4, "'[i for i in y]' is not allowed", "allowed:"),
    ("x + 'abc'", 4, "'abc'' is not a real number", ""),
    ("x + 1j", 4, "'1j' is not a real number", ""),
    ("x + True", 4, "'True' is not a real number", ""),
    ("x + (y < z)", 5, "'y < z' is not allowed", "allowed:"),
    ("x == y", 0, "'x == y' is not allowed", ""),
    ("2*(x if y else z)", 3, "'x if y else z' is not allowed", ""),
    ("a ^ 2", 2, "'^' in 'a ^ 2' is not a power", "a**b"),
    ("x + a^2", 5, "'^' in 'x + a^2' is not a power", "**"),  # ^ binds looser than +
    ("sin(x=1)", 4, "'sin(x=1)': keyword or starred arguments are not allowed", ""),
    ("x + sin(y, z=1)", 11, "keyword or starred arguments are not allowed", ""),
    ("x + cos(*y)", 8, "'cos(*y)': keyword or starred arguments", ""),
    ("x + sn(y)", 4, "'sn' is not an allowed function", "did you mean 'sin'?"),
    ("y*atan2(x)", 2, "atan2 takes 2 argument(s), got 1", ""),
    ("sin(x, y)", 0, "sin takes 1 argument(s), got 2", ""),
    ("sin(thta)", 4, "unknown symbol 'thta'", "did you mean 'theta'?"),
    ("x*zzz", 2, "unknown symbol 'zzz'", "declare it under 'parameters'"),
    ("x + y[1]", 4, "'y' is not an indexed family", "'y' is a single name"),
    ("x + qq[1]", 4, "'qq' is not an indexed family", "did you mean 'q'?"),
    ("q[0]", 0, "index 0 of 'q' is out of range 1..3", "'q[0]' must stay within"),
    ("x + q[4]", 4, "index 4 of 'q' is out of range 1..3", ""),
    ("q[1.5]", 2, "'1.5' must be an integer here, got 3/2", ""),
    ("q[x]", 2, "'x' must be an integer here, got x", ""),
    ("q + 1", 0, "'q' is an indexed family", "q[1]..q[3]"),
    ("sin + 1", 0, "'sin' is a function", "sin(...)"),
    ("x % 2", 0, "operator in 'x % 2' is not allowed", "+ - * / **"),
    ("sum(x, i, 1)", 0, "sum takes 4 arguments, got 3", "sum(body, i, first, last)"),
    ("sum(x, 2, 1, 3)", 7, "sum index '2' must be a plain name", "sum(body, i, first, last)"),
    ("sum(x, m, 1, 3)", 7, "sum index 'm' hides a name already in use", "another letter"),
    ("sum(x, pi, 1, 3)", 7, "sum index 'pi' hides a name already in use", ""),
    ("sum(sum(q[i], i, 1, 3), i, 1, 2)", 14, "sum index 'i' hides a name already in use", ""),
    ("sum(q[i], i, 0, 3)", 4, "index 0 of 'q' is out of range 1..3", "'q[i]'"),
    ("sum(x, i, 1, 1.5)", 13, "'1.5' must be an integer here", ""),
    ("sum(x, i, 1, 200000)", 0, "sum over 200000 terms is too large", ""),
    ("2**100000", 0, "exponent in '2**100000' is too large", ""),
    ("x + x**-2000", 4, "exponent in 'x**-2000' is too large", ""),
    ("(2**1000)**1000", 0, "'(2**1000)**1000' is too large a number", ""),
    ("x + ((sqrt(2)**999)**999)**999", 5, "'(sqrt(2)**999)**999' is too large a number", ""),
    ("10000000000000000000000000000000", 0, "is too large", ""),
    ("x + 1e400", 4, "number '1e400' is too large", ""),
    ("y + x/0", 4, "division by zero in 'x/0'", ""),
    ("1/(x - x)", 0, "division by zero in '1/(x - x)'", ""),
    ("x + 0**-1", 4, "'0**-1' is infinite or undefined", ""),
    ("x*log(0)", 2, "'log(0)' is infinite or undefined", ""),
    ("x + sqrt(-1)", 4, "'sqrt(-1)' is not a real number", ""),
    ("x + acos(2)", 4, "'acos(2)' is not a real number", ""),
    ("x # + y", 2, "'#' is not allowed", "comment"),
    ("", 0, "empty expression", "m*g*l"),
    ("   ", 0, "empty expression", ""),
]


@pytest.mark.parametrize(
    ("text", "offset", "message", "hint"), REFUSED, ids=[r[0] or "empty" for r in REFUSED]
)
def test_refused_with_location(text: str, offset: int, message: str, hint: str) -> None:
    err = refusal(text)
    assert message in err.message
    assert hint in err.hint
    assert err.location is not None
    assert (err.location.path, err.location.line, err.location.column) == (
        "expr.yaml",
        LINE,
        COL + offset,
    )


# syntax errors: (expression, offset of the character Python stops at, part of the message)
SYNTAX = [
    ("x +* y", 3, "invalid syntax"),  # the '*'
    ("x y", 2, "invalid syntax"),  # the 'y'
    ("x + (", 4, "'(' was never closed"),  # the '('
    ("sin(x", 3, "'(' was never closed"),
    ("x )", 2, "unmatched ')'"),
    ("x +", 3, "invalid syntax"),  # just past the end: the text stops too early
    ("  x +", 5, "invalid syntax"),  # leading blanks count: 'x' is at offset 2
    ("x = 1", 2, "invalid syntax"),
]


@pytest.mark.parametrize(("text", "offset", "message"), SYNTAX)
def test_syntax_error_column(text: str, offset: int, message: str) -> None:
    err = refusal(text)
    assert f"cannot parse expression '{text.strip()}'" in err.message
    assert message in err.message
    assert "** for powers" in err.hint
    assert (err.location.line, err.location.column) == (LINE, COL + offset)


def test_non_ascii_text_counts_characters_not_bytes() -> None:
    # ast columns count UTF-8 bytes; 'θ' is two bytes but one column for the user
    err = refusal("θ ^ 2")
    assert (err.location.line, err.location.column) == (LINE, COL + 2)
    err = refusal("sum(θ, i, 1, zz)")  # the bounds are read before the body
    assert "unknown symbol 'zz'" in err.message
    assert err.location.column == COL + 13
    err = refusal("θθ +* 1")
    assert err.location.column == COL + 4


def test_too_deeply_nested() -> None:
    err = refusal("-" * 100_000 + "x")
    assert "too deeply nested" in err.message
    assert (err.location.line, err.location.column) == (LINE, COL)


def test_nested_sums_have_a_total_budget() -> None:
    err = refusal("sum(sum(x, i, 1, 1000), j, 1, 1001)")
    assert f"more than {MAX_TOTAL_TERMS} terms" in err.message
    assert err.location.column == COL + 4  # the inner sum, which went over
    assert parse("sum(sum(x, i, 1, 10), j, 1, 10)") == 100 * x


def test_line_breaks_are_blanks() -> None:
    # YAML block scalars keep their line breaks; to Python the expression is one line
    assert parse("m*x\n  + y") == m * x + y
    err = refusal("x +\n zz")
    assert "unknown symbol 'zz'" in err.message
    assert err.location.column == COL + 5  # offsets still count the break as one character


# -- what it builds -----------------------------------------------------------------------


def test_decimal_literals_are_exact_rationals() -> None:
    tenth = parse("0.1")
    assert tenth == sympy.Rational(1, 10)
    assert isinstance(tenth, sympy.Rational)
    assert parse("1e-3") == sympy.Rational(1, 1000)
    assert parse("2.5e3") == 2500
    assert parse("1_000.5") == sympy.Rational(2001, 2)
    assert parse(".5") == sympy.Rational(1, 2)
    assert parse("1/3") == sympy.Rational(1, 3)
    assert parse("0.1*x") == x / 10


def test_precedence() -> None:
    assert parse("-x**2") == -(x**2)
    assert parse("-x**2") != (-x) ** 2
    assert parse("2**3**2") == 512  # ** is right-associative
    assert parse("x - y - z") == x - y - z
    assert parse("x/y*z") == x * z / y
    assert parse("-2**2") == -4
    assert parse("+x") == x
    assert parse("(x + y)*z") == (x + y) * z


def test_constants_and_families() -> None:
    assert parse("pi") == sympy.pi
    assert parse("2*pi*x") == 2 * sympy.pi * x
    assert parse("q[1] + q[n]") == Q[1] + Q[3]
    assert parse("q[n - 1]") == Q[2]


def test_sum_over_a_family() -> None:
    assert (
        parse("sum(k/2*q[i]**2, i, 1, n)")
        == k / 2 * Q[1] ** 2 + k / 2 * Q[2] ** 2 + k / 2 * Q[3] ** 2
    )
    assert parse("sum(k/2*(q[i + 1] - q[i])**2, i, 1, n - 1)") == (
        k / 2 * (Q[2] - Q[1]) ** 2 + k / 2 * (Q[3] - Q[2]) ** 2
    )
    assert parse("sum(i*x, i, 1, 4)") == 10 * x
    assert parse("sum(x, i, 3, 1)") == 0  # an empty range adds nothing


def test_nested_sums() -> None:
    expected = sum((Q[i] * Q[j] for i in range(1, 4) for j in range(i, 4)), sympy.Integer(0))
    assert parse("sum(sum(q[i]*q[j], j, i, n), i, 1, n)") == expected
    assert parse("sum(sum(i*j, j, 1, 2), i, 1, 3)") == 18


@pytest.mark.parametrize("name", sorted(FUNCTIONS))
def test_every_allowed_function(name: str) -> None:
    args = ", ".join(["y", "x"][: ARITY[name]])
    expected = FUNCTIONS[name](*[y, x][: ARITY[name]])
    assert parse(f"{name}({args})") == expected


def test_functions_of_constants_stay_exact() -> None:
    assert parse("asin(1/2)") == sympy.pi / 6
    assert parse("sqrt(4)") == 2
    assert parse("abs(-3)*x") == 3 * x
    assert parse("x**(1/2)") == sympy.sqrt(x)
