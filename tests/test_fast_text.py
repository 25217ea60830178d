"""The fast printing paths give SymPy's printers' text, byte for byte: FastText
(eomgen.emit.fast_text) on SymPy trees, and EngineText (eomgen.emit.engine_text) on SymEngine
trees, which must print what SymPy prints for their rebuilt SymPy trees.

The reference printers below are eomgen's printers with SymPy's own doprint, dispatch and
parenthesize put back; both print random expressions (canonical SymPy trees and the
SymEngine-shaped trees emission prints, eomgen.derive.engine.Rebuilder) and every function
of a derived system's plan.
"""

from __future__ import annotations

import random
from typing import Any

import pytest
import sympy
from conftest import REPO
from sympy.printing.c import C99CodePrinter
from sympy.printing.numpy import NumPyPrinter
from sympy.printing.str import StrPrinter

import eomgen
from eomgen.derive.engine import Rebuilder, to_engine
from eomgen.emit.engine_text import TextMemo
from eomgen.emit.plan import plan
from eomgen.emit.printing import DOUBLE, FLOAT, CPrinter, PyPrinter, print_function
from eomgen.errors import ModelError


def _reference_parenthesize(self: Any, item: Any, level: float, strict: bool = False) -> str:
    if isinstance(item, sympy.Rational) and item >= 0:
        return str(self._print(item))
    return str(StrPrinter.parenthesize(self, item, level, strict))


class ReferenceC(CPrinter):
    doprint = C99CodePrinter.doprint
    _print = C99CodePrinter._print
    parenthesize = _reference_parenthesize


class ReferencePy(PyPrinter):
    doprint = NumPyPrinter.doprint
    _print = NumPyPrinter._print
    parenthesize = _reference_parenthesize


X = sympy.symbols("x0:5")
NAMES = {s: f"s[{k}]" for k, s in enumerate(X[:4])}  # x4 prints by SymPy's own rule
FUNCTIONS = (sympy.sin, sympy.cos, sympy.exp, sympy.log, sympy.Abs, sympy.sqrt, sympy.tanh)
NUMBERS = (
    sympy.Integer(-3), sympy.Integer(-1), sympy.Integer(2), sympy.Rational(1, 2),
    sympy.Rational(-2, 3), sympy.Float(0.25), sympy.Float(-1.5), sympy.pi, sympy.Integer(2**30),
)  # fmt: skip
EXPONENTS = (
    -4, -3, -2, -1, 2, 3, 4, 5, -5, sympy.Rational(1, 2), sympy.Rational(-1, 2),
    sympy.Rational(1, 3), sympy.Rational(-3, 2), sympy.Float(1.5),
)  # fmt: skip


def random_expr(rng: random.Random, depth: int) -> sympy.Expr:
    """A random expression over X: sums, products, powers, functions and numbers."""
    if depth == 0 or rng.random() < 0.2:
        return rng.choice(X) if rng.random() < 0.75 else rng.choice(NUMBERS)
    kind = rng.randrange(6)
    if kind <= 1:
        return sympy.Add(*(random_expr(rng, depth - 1) for _ in range(rng.randint(2, 4))))
    if kind <= 3:
        return sympy.Mul(*(random_expr(rng, depth - 1) for _ in range(rng.randint(2, 4))))
    if kind == 4:
        return sympy.Pow(random_expr(rng, depth - 1), rng.choice(EXPONENTS))
    # a function's argument has a symbol: exp(exp(2**30)) would be a Float too large to print
    arg = random_expr(rng, depth - 1) + X[0]
    if rng.random() < 0.1:
        return sympy.atan2(arg, random_expr(rng, depth - 1))
    if rng.random() < 0.1:
        return sympy.Piecewise((arg, X[0] > 0), (X[1], True))
    return rng.choice(FUNCTIONS)(arg)


def expressions() -> list[sympy.Expr]:
    """Canonical SymPy trees and the same trees rebuilt from SymEngine, 300 each."""
    rng = random.Random(7)
    canonical = [random_expr(rng, 4) for _ in range(300)]
    smooth = [e for e in canonical if not e.has(sympy.re, sympy.im)]  # to_engine refuses those
    rebuilt = [Rebuilder({})(to_engine(e)) for e in smooth]
    return [e for e in canonical + rebuilt if not e.has(*UNPRINTABLE)]


UNPRINTABLE = (sympy.zoo, sympy.nan, sympy.oo, -sympy.oo, sympy.I)  # refused by both


PRINTERS = [
    ("c double", lambda: CPrinter(NAMES, DOUBLE), lambda: ReferenceC(NAMES, DOUBLE)),
    ("c float", lambda: CPrinter(NAMES, FLOAT), lambda: ReferenceC(NAMES, FLOAT)),
    ("numpy", lambda: PyPrinter(NAMES), lambda: ReferencePy(NAMES)),
]


@pytest.mark.parametrize("name,fast,slow", PRINTERS, ids=[p[0] for p in PRINTERS])
def test_random_expressions_print_as_sympy_prints_them(name: str, fast: Any, slow: Any) -> None:
    exprs = expressions()
    assert len(exprs) > 400
    fast_printer, slow_printer = fast(), slow()
    printed = 0
    for expr in exprs:
        text = outcome(fast_printer, expr)
        assert text == outcome(slow_printer, expr), expr
        printed += not text.startswith("refused")
    assert printed > 400


def outcome(printer: Any, expr: sympy.Expr) -> str:
    """The text, or the message of the error that refuses a constant (2**180 in a float)."""
    try:
        return str(printer.doprint(expr))
    except ModelError as exc:
        return f"refused: {exc}"


@pytest.mark.parametrize("name,fast,slow", PRINTERS, ids=[p[0] for p in PRINTERS])
def test_engine_trees_print_as_their_sympy_trees(name: str, fast: Any, slow: Any) -> None:
    """engine_doprint(e) is doprint(rebuild(e)), with two symbols renamed as temporaries are."""
    canonical = [e for e in expressions() if not e.has(sympy.re, sympy.im)]
    engine = [to_engine(e) for e in canonical]
    rename = {to_engine(X[1]): "_w0", to_engine(X[2]): "_w1"}
    fast_printer, slow_printer = fast(), slow()
    for printer in (fast_printer, slow_printer):
        printer.names.update({sympy.Symbol("_w0"): "_w0", sympy.Symbol("_w1"): "_w1"})
    printed = 0
    for expr in engine:
        # one Rebuilder per tree: it remembers subtrees, and SymEngine's equal sums from two
        # trees may list their terms in different orders
        rebuild = Rebuilder(rename)
        try:
            text = fast_printer.engine_doprint(expr, rebuild)
        except ModelError as exc:
            text = f"refused: {exc}"
        assert text == outcome(slow_printer, rebuild(expr)), expr
        printed += not text.startswith("refused")
    assert printed > 400


@pytest.mark.parametrize("first", range(len(PRINTERS)), ids=[p[0] for p in PRINTERS])
def test_a_shape_recorded_by_one_printer_prints_as_the_next_printer_prints(first: int) -> None:
    """A tree printed from the shape another printer recorded (TextMemo) reads as the
    reference prints its rebuilt tree: C double, C float and NumPy after each other."""
    canonical = [e for e in expressions() if not e.has(sympy.re, sympy.im)]
    engine = [to_engine(e) for e in canonical]
    rename = {to_engine(X[1]): "_w0"}
    fasts = [fast() for _, fast, _ in PRINTERS]
    slows = [slow() for _, _, slow in PRINTERS]
    for printer in (*fasts, *slows):
        printer.names[sympy.Symbol("_w0")] = "_w0"
    order = [first, *(k for k in range(len(PRINTERS)) if k != first)]
    reused = 0
    for expr in engine:
        rebuild, memo = Rebuilder(rename), TextMemo()
        for k in order:
            known = id(expr) in memo
            try:
                text = fasts[k].engine_doprint(expr, rebuild, memo)
            except ModelError as exc:
                text = f"refused: {exc}"
            assert text == outcome(slows[k], rebuild(expr)), (PRINTERS[k][0], expr)
            reused += known and memo[id(expr)][1] is not None
    assert reused > 500


def test_a_leaf_whose_sign_differs_is_printed_afresh() -> None:
    """The layout of a sum depends on whether a term's text begins with a minus: where a
    printer spells a symbol with a leading minus and the recording printer did not, the
    tree is printed afresh, not filled in, and still reads as the reference prints it."""
    x, y = X[0], X[1]
    names = {x: "-s0", y: "s1"}  # absurd as a name, but the minus is what matters
    memo, rebuild = TextMemo(), Rebuilder({})
    for expr in (to_engine(x + y), to_engine(y - x), to_engine(2 * y + sympy.sin(y) * x)):
        plain = CPrinter(NAMES).engine_doprint(expr, rebuild, memo)
        assert plain == ReferenceC(NAMES).doprint(rebuild(expr))
        minus = CPrinter(names).engine_doprint(expr, rebuild, memo)
        assert minus == ReferenceC(names).doprint(rebuild(expr)), expr
    assert CPrinter(names).engine_doprint(to_engine(x + y), rebuild, memo) == "s1 - s0"


def test_a_derived_plan_prints_as_sympy_prints_it() -> None:
    """Every function of the rolling disc's multiplier form (trig, squares, divisions), printed
    from SymEngine by print_function and from SymPy by the reference printers; the NumPy
    printer fills in the shapes the C printer recorded in the plan's memo."""
    eqs = eomgen.load(REPO / "systems" / "rolling_disc.yaml").derive("multipliers")
    functions = plan(eqs)
    planned = [functions.rhs, functions.mass_matrix, functions.forcing, functions.outputs]
    exprs = [e for fp in planned for e in (*(v for _, v in fp.temps), *fp.values)]
    assert len(exprs) > 50
    temporaries = {t: t.name for fp in planned for t, _ in fp.temps}
    symbols = set().union(*(e.free_symbols for e in exprs)) - set(temporaries)
    names = {s: f"v[{k}]" for k, s in enumerate(sorted(symbols, key=str))}
    pairs = ((CPrinter(names), ReferenceC(names)), (PyPrinter(names), ReferencePy(names)))
    for fast, slow in pairs:
        slow.names.update(temporaries)
        for fp in planned:
            block = print_function(fp, fast, str)
            assert block.temps == tuple((t.name, slow.doprint(v)) for t, v in fp.temps)
            values = tuple((str(s), slow.doprint(v)) for s, v in zip(fp.slots, fp.values))
            assert block.assignments == values
        for expr in exprs:
            assert fast.doprint(expr) == slow.doprint(expr)


def test_special_nodes_take_sympys_doprint() -> None:
    """re() and Piecewise (several lines in C) print exactly as SymPy's doprint prints them."""
    x = X[0]
    piecewise = sympy.Piecewise((x, x > 1), (2 * x, True)) * X[1]
    assert "\n" in ReferenceC(NAMES).doprint(piecewise)
    for expr in (sympy.re(x) + 1, sympy.re(sympy.UnevaluatedExpr(x)) * x, piecewise):
        for fast, slow in (
            (CPrinter(NAMES), ReferenceC(NAMES)),
            (PyPrinter(NAMES), ReferencePy(NAMES)),
        ):
            assert outcome(fast, expr) == outcome(slow, expr)
