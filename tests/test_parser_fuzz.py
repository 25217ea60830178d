"""Property-based fuzzing of the expression parser and of whole system files (Hypothesis).

For any text, `parse_expression` either returns a SymPy expression whose free symbols are
in scope and whose numbers are finite real doubles, or raises SpecError located inside the
text: never another exception, never a hang. For any mutation of a file in systems/,
`eomgen.load` raises nothing but SpecError.

The default run is bounded to a few seconds. For a long run, set the number of examples
per property, e.g.

    EOMGEN_FUZZ_EXAMPLES=100000 .venv/bin/python -m pytest tests/test_parser_fuzz.py
"""

from __future__ import annotations

import math
import os

import pytest
import sympy
from conftest import FIRST_ORDER, SYSTEMS, bounded
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

import eomgen
from eomgen.errors import Location, SpecError
from eomgen.spec.expressions import Family, Scope, parse_expression

EXAMPLES = int(os.environ.get("EOMGEN_FUZZ_EXAMPLES", "0"))
FUZZ = settings(
    max_examples=EXAMPLES or 150,
    deadline=None,  # a slow shared machine; hangs are caught by `bounded` instead
    suppress_health_check=[HealthCheck.too_slow, HealthCheck.filter_too_much],
    database=None,
)
WHOLE_FILES = settings(FUZZ, max_examples=EXAMPLES or 25)

LINE, COL = 3, 7
START = Location("fuzz.yaml", LINE, COL)
NAMES = {name: sympy.Symbol(name) for name in ("x", "y", "m", "k", "theta", "x_dot")}
Q = {i: sympy.Symbol(f"q[{i}]") for i in range(1, 4)}
SCOPE = Scope(
    {**NAMES, "n": sympy.Integer(3)},
    {"q": Family("q", 1, 3, Q.__getitem__)},
    real_powers=True,
)
IN_SCOPE = set(NAMES.values()) | set(Q.values())


def check_parse(text: str) -> None:
    try:
        with bounded():
            result = parse_expression(text, START, SCOPE)
    except SpecError as err:
        assert err.hint, err
        assert err.location is not None and err.location.path == "fuzz.yaml"
        assert err.location.line == LINE, (text, err)
        assert COL <= err.location.column <= COL + len(text), (text, err)
        return
    assert isinstance(result, sympy.Expr), text
    assert result.free_symbols <= IN_SCOPE, (text, result)
    for number in result.atoms(sympy.Number):
        value = float(number)
        assert math.isfinite(value), (text, number)
        assert value != 0 or number == 0, (text, number)
    if result.is_number:
        value = complex(sympy.N(result, 20))
        assert value.imag == 0 and math.isfinite(value.real), (text, result)


# -- random texts --------------------------------------------------------------------------

CHARACTERS = st.sampled_from(
    [
        *"xymkn q[]()+-*/^%.,_ 0123456789eEij#'\"\\\t\n:=<>!&|~@",
        "**",
        "sin(",
        "sum(",
        "pi",
        "abs(",
        "1e308",
        "1e-400",
        "ｍ",
        "ſ",
        "θ",
        "\u00a0",
        "\x00",
        "lambda",
        "x_dot",
    ]
)


@FUZZ
@given(st.lists(CHARACTERS, max_size=40).map("".join))
def test_random_text(text: str) -> None:
    check_parse(text)


# -- random trees from the grammar ---------------------------------------------------------

LEAVES = st.one_of(
    st.sampled_from(["x", "y", "m", "k", "theta", "x_dot", "pi", "n", "zz", "t"]),
    st.integers(-(10**35), 10**35).map(str),
    st.floats(allow_nan=False, allow_infinity=False).map(repr),
    st.sampled_from(["1e308", "1e-320", "1e-400", "2.5e3", ".5", "1_000", "0", "0.0"]),
    st.integers(-1, 5).map(lambda i: f"q[{i}]"),
)
FUNCTIONS = ["sin", "cos", "tan", "exp", "log", "sqrt", "atan", "asin", "acos", "abs", "sign"]


def grow(children: st.SearchStrategy[str]) -> st.SearchStrategy[str]:
    return st.one_of(
        st.tuples(children, st.sampled_from(["+", "-", "*", "/", "**", "%", "^"]), children).map(
            lambda t: f"({t[0]}{t[1]}{t[2]})"
        ),
        children.map(lambda c: f"-{c}"),
        st.tuples(st.sampled_from(FUNCTIONS), children).map(lambda t: f"{t[0]}({t[1]})"),
        st.tuples(children, children).map(lambda t: f"atan2({t[0]}, {t[1]})"),
        st.tuples(children, st.integers(-2, 4), st.integers(-2, 6)).map(
            lambda t: f"sum({t[0]}*q[i], i, {t[1]}, {t[2]})"
        ),
    )


@FUZZ
@given(st.recursive(LEAVES, grow, max_leaves=12))
def test_random_tree(text: str) -> None:
    check_parse(text)


# -- whole files: mutations of the systems in systems/ -------------------------------------

SMALL = [p for p in [*SYSTEMS, *FIRST_ORDER] if p.stat().st_size < 3000]
HOSTILE = [
    "",
    " ",
    ":",
    "- ",
    "[",
    "]",
    "{",
    "}",
    "&a ",
    "*a",
    "!!str ",
    "'",
    '"',
    "#",
    "\t",
    "1e400",
    "-1",
    "0",
    "nan",
    "yes",
    "null",
    "x_ddot",
    "p_x",
    "abs(x)",
    "(-1)**x",
    "ｍ",
    "lambda",
    "Energy",
    "10**400",
    "q[1..1000000]",
    "1000000000",
    "\n",
    "\n  ",
    "sum(",
]


@st.composite
def mutated(draw: st.DrawFn) -> str:
    lines = draw(st.sampled_from(SMALL)).read_text(encoding="utf-8").splitlines(keepends=True)
    for _ in range(draw(st.integers(1, 3))):
        where = draw(st.integers(0, len(lines) - 1))
        kind = draw(st.sampled_from(["delete", "repeat", "insert", "replace"]))
        line = lines[where]
        if kind == "delete" and len(lines) > 1:
            del lines[where]
        elif kind == "repeat":
            lines.insert(where, line)
        else:
            cut = draw(st.integers(0, len(line)))
            end = cut if kind == "insert" else draw(st.integers(cut, len(line)))
            lines[where] = line[:cut] + draw(st.sampled_from(HOSTILE)) + line[end:]
    return "".join(lines)


@WHOLE_FILES
@given(mutated())
def test_mutated_system_files_give_only_spec_errors(
    tmp_path_factory: pytest.TempPathFactory, text: str
) -> None:
    path = tmp_path_factory.getbasetemp() / "mutant.yaml"
    path.write_text(text, encoding="utf-8")
    try:
        with bounded(120):
            eomgen.load(path)
    except SpecError as err:
        assert str(err)
