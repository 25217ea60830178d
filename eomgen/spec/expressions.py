"""eomgen's own expression parser: Python `ast` with an allow-list, built into SymPy directly.

User text is never evaluated: `ast.parse` only builds a syntax tree, and the walker
(eomgen.spec.walker) accepts numbers, declared names, + - * / **, unary signs, calls
to a fixed list of math functions, indexing of declared families (`q[i+1]`)
and the sum form `sum(body, i, first, last)` (both bounds included).
Anything else is refused with a message that quotes the offending piece.

Before Python sees the text, characters it would read differently from what the user
sees are refused at their place: anything outside ASCII (Python folds the fullwidth `ｍ`
into `m` and the long s of `ſin` into `sin`), control characters, `#` (a comment to
Python) and number literals too long to be meant.
"""

from __future__ import annotations

import ast
import re
import unicodedata
import warnings

import sympy

from eomgen.errors import Location, SpecError
from eomgen.names import describe_character, short
from eomgen.spec.limits import MAX_NUMBER_DIGITS, MAX_SUM_TERMS
from eomgen.spec.scope import ARITY, CONSTANTS, FUNCTIONS, NOT_SMOOTH, Budget, Family, Scope
from eomgen.spec.walker import Walker

__all__ = [
    "ARITY",
    "CONSTANTS",
    "FUNCTIONS",
    "MAX_TOTAL_TERMS",
    "NOT_SMOOTH",
    "Budget",
    "Family",
    "Scope",
    "parse_expression",
    "parse_smooth",
]

MAX_TOTAL_TERMS = MAX_SUM_TERMS  # the sums of one expression together
# a Python number literal, not part of a name: 12, 1_000, .5, 2.0e-4, 3j
NUMBER = re.compile(r"(?<![\w.])(?:\d[\d_]*\.?[\d_]*|\.\d[\d_]*)(?:[eE][+-]?[\d_]+)?[jJ]?")


def parse_expression(text: str, location: Location, scope: Scope) -> sympy.Expr:
    """Parse `text` (found at `location`) into a SymPy expression over `scope`."""
    return _parse(text, location, scope, None)


def parse_smooth(text: str, location: Location, scope: Scope, hint: str) -> sympy.Expr:
    """parse_expression for an expression that will be differentiated: abs() and sign() are
    refused where they are called, with `hint` saying what to write instead."""
    expr = _parse(text, location, scope, hint)
    if expr.has(sympy.Abs, sympy.sign):  # not written by the user, but made by SymPy
        raise SpecError(
            location, "abs() and sign() cannot appear here: this expression is differentiated", hint
        )
    return expr


def _parse(text: str, location: Location, scope: Scope, smooth: str | None) -> sympy.Expr:
    # Line breaks (block or continued YAML scalars) become spaces: the expression is
    # one line to Python, and character offsets still match `text` for locations.
    source = text.strip().replace("\r", " ").replace("\n", " ")
    lead = len(text) - len(text.lstrip())
    if not source:
        raise SpecError(location, "empty expression", "write an expression such as 'm*g*l'")
    _check_characters(source, location, lead)
    try:
        with warnings.catch_warnings():  # "\d" or `1 is 1`: refused below, not warned about
            warnings.simplefilter("ignore")
            tree = ast.parse(source, mode="eval")
    except SyntaxError as exc:
        # offset is 1-based in characters; 0 (or past the end) means the text ended too early
        col = exc.offset - 1 if exc.offset and exc.offset <= len(source) else len(source)
        raise SpecError(
            location.shifted(lead + col),
            f"cannot parse expression '{short(source)}': {exc.msg}",
            "expressions use Python syntax: ** for powers, * for products",
        ) from None
    except (RecursionError, MemoryError, ValueError):
        raise SpecError(
            location,
            "the expression is too long or too deeply nested for Python to read",
            "Python reads about 2000 terms in a row: split it, or write it with sum(...)",
        ) from None
    walker = Walker(source, location, lead, scope, smooth)
    try:
        return walker.build(tree.body, {})
    except RecursionError:
        raise SpecError(
            location,
            "the expression is too deeply nested",
            "split it: name parts of it as parameters or outputs",
        ) from None


def _check_characters(source: str, location: Location, lead: int) -> None:
    """Refuse what Python would read differently from what the user sees: a character
    that Python's NFKC normalisation of names changes (fullwidth ｍ is m to Python, the long
    s of ſin is s), control characters and lone surrogates (a "\\ud800" escape). Other
    characters outside ASCII reach Python, which refuses them or reads a name that no
    declaration can match (names are ASCII)."""
    for index, ch in enumerate(source):
        if (ord(ch) < 32 and ch != "\t") or ord(ch) == 127 or 0xD800 <= ord(ch) <= 0xDFFF:
            raise SpecError(
                location.shifted(lead + index),
                f"{describe_character(ch)} is not allowed in an expression",
                "expressions are plain text: names, numbers and + - * / ** ( ) [ ] ,",
            )
        if ord(ch) > 127 and unicodedata.normalize("NFKC", ch) != ch:
            plain = unicodedata.normalize("NFKC", ch)
            raise SpecError(
                location.shifted(lead + index),
                f"{describe_character(ch)} is not allowed in an expression: "
                f"Python would read it as '{plain}'",
                f"write '{plain}' itself; names are ASCII"
                if plain.isascii()
                else "names are ASCII",
            )
    if "#" in source:  # Python would drop the rest of the line as a comment, silently
        raise SpecError(
            location.shifted(lead + source.index("#")),
            f"'#' is not allowed in expression '{short(source)}'",
            "a YAML comment needs a space before '#' and cannot sit inside quotes or a block scalar",
        )
    for match in NUMBER.finditer(source):
        if len(match.group()) > MAX_NUMBER_DIGITS:
            raise SpecError(
                location.shifted(lead + match.start()),
                f"number '{short(match.group())}' has more than {MAX_NUMBER_DIGITS} characters",
                "a double holds 17 significant digits: write it with an exponent, e.g. 1.5e300",
            )
