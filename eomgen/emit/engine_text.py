"""SymEngine trees printed as SymPy's printers print them, without building the SymPy tree.

Emission CSEs in SymEngine; converting every reduced expression back to SymPy
(eomgen.derive.engine.Rebuilder) only to print it took as long as the printing (the N = 32
pendulum: 1 s of 3.5 s). `EngineText.engine_doprint(e, rebuild)` gives exactly the text of
`doprint(rebuild(e))` (tests/test_fast_text.py): sums, products, symbols, exact numbers and
small integer powers are printed from the SymEngine nodes with the rules of FastText (SymPy
1.14's), and any other node is rebuilt in SymPy and printed by FastText, at the depth it would
have had (SymPy's Float printing depends on it). An expression SymPy's doprint would treat
specially goes through `doprint(rebuild(e))` itself.

The C header and the NumPy module print the same trees: only the pieces a target spells its
own way differ (symbols, functions, powers, floats, its literal one). The first printer to
meet a tree records its `Shape` in the function's `TextMemo` (eomgen.emit.plan.FunctionPlan):
the text with those pieces left as numbered leaves, the temporaries written out (their names
are the function's). Every later printer of the function prints only the leaves and joins
them in (the N = 32 pendulum's C and NumPy functions: 0.42 s → 0.27 s, the instructions of
the bicycle's −47 %). A shape is reused only where each leaf begins with a minus sign exactly
when it did for the printer that recorded it (the one thing of a leaf's text the layout
depends on); otherwise the tree is printed afresh.
"""

from __future__ import annotations

import re
from collections.abc import Callable
from dataclasses import dataclass
from typing import Any

import symengine
import sympy

from eomgen.derive.engine import EngineExpr, Rebuilder
from eomgen.emit.fast_text import (
    ADD,
    ATOM,
    MUL,
    POW,
    SMALL_POWER,
    UNARY_MINUS,
    FastText,
    _Special,
    fast_precedence,
)

STRUCTURAL = (sympy.Add, sympy.Mul, sympy.Pow, sympy.Rational)  # what a product looks into
_ADD, _MUL, _POW, _SYMBOL = symengine.Add, symengine.Mul, symengine.Pow, symengine.Symbol
_RATIONAL, _INTEGER, _NUMBER = symengine.Rational, symengine.Integer, symengine.Number


Leaf = tuple[Any, ...]  # how a printer-dependent piece is printed: (kind, *arguments)
_MARK = "\x00"  # a leaf in a recorded text: \x00<number>\x01
_MARKS = re.compile("\x00([0-9]+)\x01")


@dataclass(frozen=True)
class Shape:
    """The text of one tree with its printer-dependent pieces left out: the `literals` with
    the leaf numbered `slots[k]` between literals k and k + 1; `leaves` say how each piece is
    printed (EngineText._leaf_text), `minus` whether its text began with "-" for the printer
    that recorded the shape."""

    literals: tuple[str, ...]
    slots: tuple[int, ...]
    leaves: tuple[Leaf, ...]
    minus: tuple[bool, ...]

    def text(self, texts: list[str]) -> str:
        """The shape with the leaves' `texts` filled in."""
        out = [self.literals[0]]
        for k, literal in zip(self.slots, self.literals[1:]):
            out.append(texts[k])
            out.append(literal)
        return "".join(out)


def _product_precedence(first: EngineExpr) -> int:
    """fast_precedence of a product whose first factor is `first`: a sum's if that is a
    negative number (the product prints with a leading minus), else a product's."""
    return ADD if isinstance(first, _NUMBER) and first.is_negative else MUL


class TextMemo(dict[int, tuple[EngineExpr, Shape | None]]):
    """The shapes of one function's trees printed so far, by the tree's id (the tree is kept
    with its shape, so the id stays its own); None for a tree that SymPy's doprint prints.
    The temporaries are written into the shapes, so a memo serves one naming of them."""


class EngineText(FastText):
    """FastText that also prints SymEngine trees (`engine_doprint`)."""

    _rebuild: Rebuilder
    _atoms: dict[EngineExpr, str]  # the text of each symbol and integer met with _rebuild
    _leaves: list[tuple[Leaf, str]]  # the leaves of the shape being recorded, with their text
    _marks: dict[EngineExpr, str]  # the mark of each symbol and integer in that shape

    def one(self) -> str:
        """The literal 1.0 in the printer's type, for 1.0/(x*x)."""
        return "1.0"

    def engine_doprint(
        self, expr: EngineExpr, rebuild: Rebuilder, memo: TextMemo | None = None
    ) -> str:
        """doprint(rebuild(expr)), from the SymEngine tree; the temporaries renamed by
        `rebuild` are printed by their names. With a `memo` (one for each naming of the
        temporaries), the tree's shape is recorded there, or taken from there if another
        printer recorded it."""
        self._not_supported = set()
        self._number_symbols = set()
        if getattr(self, "_rebuild", None) is not rebuild:
            self._rebuild = rebuild
            self._atoms = {}
        known = memo.get(id(expr)) if memo is not None else None
        if known is not None and known[0] is expr:
            text = None if known[1] is None else self._filled(known[1])
        else:
            shape, text = self._recorded(expr)
            if memo is not None:
                memo[id(expr)] = (expr, shape)
        lines = [] if text is None else text.splitlines()
        if self._not_supported or self._number_symbols or len(lines) != 1:
            return self.doprint(rebuild(expr))
        if not lines[0].startswith((" ", "\t")):
            return lines[0]  # what the C and Python printers' _format_code make of one line
        return "\n".join(self._format_code(lines))  # type: ignore[attr-defined]

    def _recorded(self, expr: EngineExpr) -> tuple[Shape | None, str | None]:
        """The shape of `expr` and its text for this printer (None, None if SymPy's doprint
        must print it)."""
        self._leaves, self._marks = [], {}
        self._fast = True
        try:
            marked = self._engine(expr, 1)
        except _Special:
            return None, None
        finally:
            self._fast = False
        if not self._leaves:
            return Shape((marked,), (), (), ()), marked
        pieces = _MARKS.split(marked)
        texts = [text for _, text in self._leaves]
        shape = Shape(
            tuple(pieces[0::2]),
            tuple(int(k) for k in pieces[1::2]),
            tuple(leaf for leaf, _ in self._leaves),
            tuple(text.startswith("-") for text in texts),
        )
        return shape, shape.text(texts)

    def _filled(self, shape: Shape) -> str | None:
        """The text of a recorded shape for this printer, or None where a leaf's sign differs
        from the recording's (or SymPy's doprint must print it)."""
        self._fast = True
        texts: list[str] = []
        try:
            for leaf, minus in zip(shape.leaves, shape.minus):
                text = texts[leaf[1]][1:] if leaf[0] == "strip" else self._leaf_text(leaf)
                if text.startswith("-") is not minus:
                    return None
                texts.append(text)
        except _Special:
            return None
        finally:
            self._fast = False
        return shape.text(texts)

    def _leaf(self, leaf: Leaf) -> str:
        """The mark of a printer-dependent piece in the text being recorded."""
        text = self._leaf_text(leaf)
        if _MARK in text:
            raise _Special  # cannot be told from a mark
        self._leaves.append((leaf, text))
        return f"\x00{len(self._leaves) - 1}\x01"

    def _leaf_text(self, leaf: Leaf) -> str:
        """This printer's text of one leaf."""
        kind = leaf[0]
        if kind == "atom":
            return self._atom_text(leaf[1], leaf[2])
        if kind == "node":
            return self._at_depth(leaf[2], self._print, self._rebuild(leaf[1]))
        if kind == "paren":
            item, level, depth = leaf[1:]
            rebuilt = self._rebuild(item)
            return self._at_depth(depth, lambda node: self.parenthesize(node, level), rebuilt)
        if kind == "power":
            base, exp, depth = leaf[1:]
            power = sympy.Pow(self._rebuild(base), self._rebuild(exp), evaluate=False)
            return self._at_depth(depth, self._print, power)
        return self.one()  # "one"

    def _atom_text(self, expr: EngineExpr, depth: int) -> str:
        """A symbol's or integer's text, the same at every depth: a temporary's name, or
        the SymPy printer's."""
        text = self._atoms.get(expr)
        if text is None:
            name = self._rebuild.rename.get(expr)
            text = self._at_depth(depth, self._print, self._rebuild(expr)) if name is None else name
            self._atoms[expr] = text
        return text

    def _starts_minus(self, text: str) -> bool:
        """Whether the recorded `text` begins with "-" (itself, or its first leaf)."""
        if text.startswith(_MARK):
            return self._leaves[int(text[1 : text.index("\x01")])][1].startswith("-")
        return text.startswith("-")

    def _without_minus(self, text: str) -> str:
        """The recorded `text` without its leading "-" (_starts_minus), a leaf's through a
        "strip" leaf."""
        if not text.startswith(_MARK):
            return text[1:]
        end = text.index("\x01")
        k = int(text[1:end])
        self._leaves.append((("strip", k), self._leaves[k][1][1:]))
        return f"\x00{len(self._leaves) - 1}\x01{text[end + 1 :]}"

    def _engine(self, expr: EngineExpr, depth: int) -> str:
        """The text of the node at `depth` (the root is at depth 1, as in Printer._print)."""
        kind = type(expr)
        if kind is _SYMBOL or kind is _INTEGER:  # the same text at every depth
            mark = self._marks.get(expr)
            if mark is None:
                name = self._rebuild.rename.get(expr)  # a temporary's, the same in every target
                mark = name if name is not None else self._leaf(("atom", expr, depth))
                self._marks[expr] = mark
            return mark
        if kind is _MUL:
            return self._engine_mul(expr, depth)
        if kind is _ADD:
            return self._engine_add(expr, depth)
        if kind is _POW:
            text = self._engine_small_power(expr, depth)
            if text is not None:
                return text
        return self._sympy_text(expr, depth)

    def _sympy_text(self, expr: EngineExpr, depth: int) -> str:
        """The node rebuilt in SymPy and printed by FastText, at its depth (a leaf)."""
        return self._leaf(("node", expr, depth))

    def _at_depth(self, depth: int, method: Callable[[Any], str], node: sympy.Basic) -> str:
        """method(node) for a SymPy node at `depth` (Printer._print counts the levels)."""
        level = self._print_level
        self._print_level = depth - 1
        try:
            return method(node)
        finally:
            self._print_level = level

    def _native(self, item: EngineExpr) -> bool:
        """Whether the node is printed from SymEngine (its rebuilt SymPy node is of the same
        kind); a function, exp(x) or a float is rebuilt, and the rebuilt node may be of
        another kind (exp(x) is evaluated)."""
        kind = type(item)
        if kind is _ADD or kind is _MUL or kind is _SYMBOL or isinstance(item, _RATIONAL):
            return True
        return kind is _POW and item.args[0] != symengine.E

    def _engine_parenthesize(self, item: EngineExpr, level: float, depth: int) -> str:
        """FastText.parenthesize of the rebuilt item."""
        if type(item) is _SYMBOL:  # an atom binds tighter than any level: never parenthesized
            mark = self._marks.get(item)
            return mark if mark is not None else self._engine(item, depth)
        if type(item) is _MUL:
            args = item.args
            text = self._engine_mul(item, depth, args)
            return f"({text})" if _product_precedence(args[0]) <= level else text
        if not self._native(item):
            return self._leaf(("paren", item, level, depth))
        if isinstance(item, _RATIONAL) and not item.is_negative:
            return self._engine(item, depth)
        prec = self._native_precedence(item)
        text = self._engine(item, depth)
        return f"({text})" if prec <= level else text

    @staticmethod
    def _native_precedence(item: EngineExpr) -> float:
        """fast_precedence of the rebuilt item, for a node printed from SymEngine (_native)."""
        kind = type(item)
        if kind is _ADD:
            return ADD
        if kind is _MUL:
            return _product_precedence(item.args[0])
        if kind is _SYMBOL:
            return ATOM
        if kind is _POW:
            return POW
        if isinstance(item, _INTEGER):
            return ADD if item.is_negative else ATOM
        return ADD if item.is_negative else MUL  # a rational

    def _engine_add(self, expr: EngineExpr, depth: int) -> str:
        """FastText._fast_add of the rebuilt sum (its terms in SymEngine's order)."""
        parts: list[str] = []
        prec: float
        for term in expr.args:
            if type(term) is _MUL:  # _engine and _native_precedence of the term, one .args
                args = term.args
                is_add, prec = False, _product_precedence(args[0])
                text = self._engine_mul(term, depth + 1, args)
            elif self._native(term):
                text = self._engine(term, depth + 1)
                is_add, prec = False, self._native_precedence(term)
            else:  # a term of a SymEngine sum is never a sum; a rebuilt one may be
                text = self._engine(term, depth + 1)
                rebuilt = self._rebuild(term)
                is_add, prec = rebuilt.is_Add, fast_precedence(rebuilt)
            if not is_add and self._starts_minus(text):
                sign, text = "-", self._without_minus(text)
            else:
                sign = "+"
            parts.append(sign)
            parts.append(f"({text})" if prec < ADD or is_add else text)
        sign = parts.pop(0)
        return ("" if sign == "+" else sign) + " ".join(parts)

    def _engine_mul(self, expr: EngineExpr, depth: int, args: Any = None) -> str:
        """FastText._fast_mul of the rebuilt product (`args`: its factors, if at hand)."""
        args = expr.args if args is None else args
        for arg in args:
            kind = type(arg)
            if kind is _SYMBOL or kind is _ADD:
                continue
            if not self._native(arg) and isinstance(self._rebuild(arg), STRUCTURAL):
                return self._sympy_text(expr, depth)  # SymPy sees other factors
        first = args[0]
        prec = _product_precedence(first)  # _native_precedence(expr)
        negative = prec == ADD
        sign = ""
        items: list[EngineExpr] = list(args)
        if negative:
            rest = args[1:]
            if len(rest) == 1 and type(rest[0]) is _POW and isinstance(rest[0].args[0], _NUMBER):
                return self._sympy_text(expr, depth)  # -c * 2**(1/2) may merge in SymPy
            sign = "-"
            minus_one = isinstance(first, _INTEGER) and first == -1  # -1.0 stays: -1.0*x
            items = list(rest) if minus_one else [-first, *rest]
        numerator: list[EngineExpr] = []
        denominator: list[tuple[EngineExpr, EngineExpr]] = []  # (base, -exponent)
        for item in items:
            if type(item) is _POW:
                base, exp = item.args
                if isinstance(exp, _RATIONAL) and exp.is_negative and base != symengine.E:
                    if exp == -1 and type(base) is _MUL:  # SymEngine distributes those
                        return self._sympy_text(expr, depth)
                    denominator.append((base, -exp))
                    continue
            numerator.append(item)
        if not numerator:
            top = ["1"]
        elif len(numerator) == 1 and sign == "-":
            top = [self._engine_parenthesize(numerator[0], UNARY_MINUS, depth + 1)]
        else:
            top = [self._engine_parenthesize(x, prec, depth + 1) for x in numerator]
        bottom = [
            self._engine_parenthesize(base, prec, depth + 1)
            if exp == 1
            else self._engine_power(base, exp, depth + 1)  # Pow(base, -exp): 60 > prec
            for base, exp in denominator
        ]
        if not denominator:
            return sign + "*".join(top)
        if len(denominator) == 1:
            return sign + "*".join(top) + "/" + bottom[0]
        return sign + "*".join(top) + "/(" + "*".join(bottom) + ")"

    def _engine_power(self, base: EngineExpr, exp: EngineExpr, depth: int) -> str:
        """The text of Pow(base, exp, evaluate=False) at `depth`, exp > 0."""
        if isinstance(exp, _INTEGER) and 2 <= int(exp) <= SMALL_POWER:
            return f"({self._factors(base, int(exp), depth)})"
        return self._leaf(("power", base, exp, depth))

    def _engine_small_power(self, expr: EngineExpr, depth: int) -> str | None:
        """small_power (eomgen.emit.printing) of the rebuilt power, or None for SymPy's rule."""
        base, exp = expr.args
        if not isinstance(exp, _INTEGER) or base == symengine.E or isinstance(base, _RATIONAL):
            return None  # exp(x); Pow(1/q, e) reads (q, -e) in SymPy's as_base_exp
        k = int(exp)
        if not 2 <= abs(k) <= SMALL_POWER:
            return None
        text = self._factors(base, abs(k), depth)
        return f"({text})" if k > 0 else f"({self._leaf(('one',))}/({text}))"

    def _factors(self, base: EngineExpr, k: int, depth: int) -> str:
        """base*base*...*base, k times, for the power at `depth` (small_power's product)."""
        return "*".join([self._engine_parenthesize(base, 100, depth + 1)] * k)
