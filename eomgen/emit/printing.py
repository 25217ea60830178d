"""Printers: a FunctionPlan becomes plain strings for a template (print first, render second)."""

from __future__ import annotations

import math
import struct
from collections.abc import Callable, Mapping
from dataclasses import dataclass
from fractions import Fraction
from typing import Any, Protocol, TypeAlias

import sympy
from sympy.codegen.ast import float32, real
from sympy.printing.c import C99CodePrinter
from sympy.printing.numpy import NumPyPrinter

from eomgen.emit.engine_text import EngineText
from eomgen.emit.fast_text import SMALL_POWER
from eomgen.emit.plan import FunctionPlan, Slot
from eomgen.errors import ModelError

PI = "3.14159265358979323846"
E = "2.71828182845904523536"


@dataclass(frozen=True)
class Block:
    """Printed code for one function: `temps` then `assignments`, as (target, text) pairs."""

    temps: tuple[tuple[str, str], ...]
    assignments: tuple[tuple[str, str], ...]
    operations: int


# Terms and factors print in SymPy's own (deterministic) argument order: sorting them for
# display took about half of the emission time of large systems (N = 24 pendulum: 19 s -> 10 s).
ORDER = "none"
EXACT_INTEGERS = 2**53  # every integer up to this size is a double: printed as written


def double_literal(value: float | int | sympy.Rational) -> str:
    """`value` as the shortest literal that reads back as the correctly rounded double, the same
    text in C and Python (`0.5`, `0.3333333333333333`, `1e+20`, `1e-320`).

    Exact numbers are rounded once, by Python's correctly rounded integer division, so a
    30-digit integer or p/q with 400-digit p and q print right where `p.0/q.0` would
    overflow or round twice. A value beyond the range of a double is refused.
    """
    try:
        number = value.p / value.q if isinstance(value, sympy.Rational) else float(value)
    except OverflowError:
        number = math.inf
    if not math.isfinite(number):
        raise ModelError(
            None,
            f"the derived equations contain the constant {_short(value)}, which is not a "
            "finite double",
            "rescale the parameters or units so that every constant stays below 1.8e308",
        )
    return repr(number)


Exact: TypeAlias = float | int | sympy.Rational | Fraction
FLOAT_LIMIT = Fraction(2**128 - 2**103)  # halfway from FLT_MAX to 2**128: rounds to infinity
FLOAT_DIGITS = 9  # significant digits that always read back as the same float


def _float_bits(value: float) -> int:
    """The IEEE single-precision bit pattern nearest to the double `value` (>= 0)."""
    return int(struct.unpack("<I", struct.pack("<f", value))[0])


def _from_float_bits(bits: int) -> float:
    return float(struct.unpack("<f", struct.pack("<I", bits))[0])


def nearest_float(value: Fraction) -> float:
    """`value` correctly rounded to single precision (to nearest, ties to even), as a double.

    Rounding to double first and then to float can round twice; the one float that the
    double lands on and its two neighbours are compared with `value` exactly instead.
    """
    magnitude = abs(value)
    if magnitude >= FLOAT_LIMIT:
        raise OverflowError(value)
    bits = _float_bits(magnitude.numerator / magnitude.denominator)
    near = [b for b in (bits - 1, bits, bits + 1) if 0 <= b < 0x7F800000]  # finite, >= 0
    best = min(near, key=lambda b: (abs(Fraction(_from_float_bits(b)) - magnitude), b & 1))
    return math.copysign(_from_float_bits(best), value)


def float_literal(value: Exact) -> str:
    """`value` as the shortest C literal of type float (`0.5f`, `0.333333343f`, `1e+20f`)
    that a compiler reads back as the correctly rounded float of the exact value; a value
    beyond the range of a float (3.4e38) is refused."""
    exact = Fraction(value.p, value.q) if isinstance(value, sympy.Rational) else Fraction(value)
    try:
        number = nearest_float(exact)
    except OverflowError:
        raise ModelError(
            None,
            f"the derived equations contain the constant {_short(value)}, which is not a "
            "finite float",
            "rescale the parameters or units so that every constant stays below 3.4e38, or "
            "emit the header with --scalar double",
        ) from None
    for digits in range(1, FLOAT_DIGITS + 1):
        text = f"{number:.{digits}g}"
        if abs(Fraction(text)) < FLOAT_LIMIT and nearest_float(Fraction(text)) == number:
            break
    return (text if "." in text or "e" in text else text + ".0") + "f"


@dataclass(frozen=True)
class Scalar:
    """The C floating type of a header and how its numbers are written: `suffix` ends its
    literals and names its <math.h> functions (sinf), `huge` bounds a finite pivot."""

    name: str
    suffix: str
    huge: str
    exact_integers: int  # every integer up to this size is exact in the type

    def literal(self, value: Exact) -> str:
        """`value` as a literal of this type, correctly rounded."""
        return float_literal(value) if self.suffix else double_literal(value)

    def number(self, text: str) -> str:
        """A decimal literal such as "1.0" written in this type ("1.0f")."""
        return text + self.suffix

    def template_variables(self) -> dict[str, str]:
        """What the C templates write for the type (`real`), after a literal and a <math.h>
        function's name (`sfx`: 0.0f, fabsf), and as the bound of a finite pivot (`huge`)."""
        return {"real": self.name, "sfx": self.suffix, "huge": self.huge}


DOUBLE = Scalar("double", "", "1.0e308", EXACT_INTEGERS)
FLOAT = Scalar("float", "f", "3.0e38f", 2**24)  # FLT_MAX is 3.40e38
SCALARS = {s.name: s for s in (DOUBLE, FLOAT)}


def _short(value: object) -> str:
    text = str(value)
    return text if len(text) <= 40 else f"{text[:20]}...({len(text)} digits)"


def refuse_constant(printer: Any, expr: sympy.Expr) -> str:
    """Infinite, undefined and complex constants have no place in real-valued code."""
    raise ModelError(
        None,
        f"the derived equations contain '{expr}', which is not a finite real number",
        "a function is taken outside its real domain (e.g. a negative number to a "
        "fractional power) or at a pole",
    )


def print_integer(printer: Any, expr: sympy.Integer) -> str:
    """Integers that are doubles exactly as themselves; larger ones as rounded doubles."""
    if abs(int(expr)) <= EXACT_INTEGERS:
        return str(int(expr))
    return double_literal(expr)


def print_rational(printer: Any, expr: sympy.Rational) -> str:
    return double_literal(expr)


def small_power(printer: Any, expr: sympy.Pow, one: str = "1.0") -> str | None:
    base, exp = expr.as_base_exp()
    if exp.is_Integer and 2 <= abs(int(exp)) <= SMALL_POWER:
        text = "*".join([printer.parenthesize(base, 100)] * abs(int(exp)))
        return f"({text})" if exp > 0 else f"({one}/({text}))"  # a power binds tighter than * and /
    return None


class CPrinter(EngineText, C99CodePrinter):  # type: ignore[misc]
    """C99 printer that maps symbols to array elements and avoids non-C99 macros (M_PI).

    With the float `scalar` every literal is a float (`0.5f`) and every <math.h> function
    its float variant (SymPy's own suffixes: sinf, sqrtf, powf, fabsf, fmaxf, atan2f, ...).
    """

    def __init__(self, names: Mapping[sympy.Symbol, str], scalar: Scalar = DOUBLE) -> None:
        settings: dict[str, Any] = {"strict": False, "order": ORDER}
        if scalar.suffix:
            settings["type_aliases"] = {real: float32}
        super().__init__(settings)
        self.names = dict(names)
        self.scalar = scalar
        self.math_macros: dict[
            sympy.Expr, str
        ] = {}  # M_SQRT2, M_LN10, M_PI_2 ... are POSIX, not C99: print numbers

    def _print_Symbol(self, expr: sympy.Symbol) -> str:
        return str(self.names.get(expr) or super()._print_Symbol(expr))

    def one(self) -> str:
        return self.scalar.number("1.0")

    def _print_Pow(self, expr: sympy.Pow) -> str:
        return (
            small_power(self, expr, self.one())
            or self._root_power(expr)
            or super()._print_Pow(expr)
        )

    def _root_power(self, expr: sympy.Pow) -> str | None:
        """x**(k/2) for odd k other than 1 (sqrt), |k| <= 2 SMALL_POWER + 1, as sqrt(x) times
        x**((|k| - 1)/2), or one over that: pow() with a fractional exponent costs some fifty
        times a square root, and the bicycle's front contact has two."""
        base, exp = expr.as_base_exp()
        if not (exp.is_Rational and exp.q == 2 and exp != sympy.S.Half):
            return None
        if abs(exp.p) > 2 * SMALL_POWER + 1:
            return None
        root = super()._print_Pow(sympy.Pow(base, sympy.S.Half, evaluate=False))
        text = "*".join([root] + [self.parenthesize(base, 100)] * ((abs(int(exp.p)) - 1) // 2))
        return f"({text})" if exp > 0 else f"({self.one()}/({text}))"

    def _print_Pi(self, expr: sympy.Expr) -> str:
        return self.scalar.literal(Fraction(PI)) if self.scalar.suffix else PI

    def _print_Exp1(self, expr: sympy.Expr) -> str:
        return self.scalar.literal(Fraction(E)) if self.scalar.suffix else E

    def _print_Integer(self, expr: sympy.Integer) -> str:
        """Integers exact in the scalar type as themselves; larger ones as rounded literals."""
        if abs(int(expr)) <= self.scalar.exact_integers:
            return str(int(expr))
        return self.scalar.literal(expr)

    def _print_Rational(self, expr: sympy.Rational) -> str:
        return self.scalar.literal(expr)

    def _print_Float(self, expr: sympy.Float) -> str:
        """A float literal is the exact binary value of the Float, rounded once."""
        if self.scalar.suffix:
            return self.scalar.literal(sympy.Rational(expr))
        return str(super()._print_Float(expr))

    _print_Infinity = _print_NegativeInfinity = _print_ComplexInfinity = refuse_constant
    _print_NaN = _print_ImaginaryUnit = refuse_constant


class DoubleLiterals:
    """What the Python-text printers (NumPy, casadi) share: symbols by their emitted names, π,
    e and exact numbers as double literals, and no infinite, undefined or complex constants.
    Listed before the SymPy printer it extends, whose _print_Symbol it falls back on."""

    names: dict[sympy.Symbol, str]

    def _print_Symbol(self, expr: sympy.Symbol) -> str:
        return str(self.names.get(expr) or super()._print_Symbol(expr))  # type: ignore[misc]

    def _print_Pi(self, expr: sympy.Expr) -> str:
        return PI

    def _print_Exp1(self, expr: sympy.Expr) -> str:
        return E

    _print_Integer = print_integer
    _print_Rational = print_rational
    _print_Infinity = _print_NegativeInfinity = _print_ComplexInfinity = refuse_constant
    _print_NaN = _print_ImaginaryUnit = refuse_constant


class PyPrinter(EngineText, DoubleLiterals, NumPyPrinter):  # type: ignore[misc]
    """NumPy printer that maps symbols to local names."""

    def __init__(self, names: Mapping[sympy.Symbol, str]) -> None:
        super().__init__({"fully_qualified_modules": True, "order": ORDER})
        self.names = dict(names)

    def _print_Pow(self, expr: sympy.Pow, rational: bool = False) -> str:
        return small_power(self, expr) or super()._print_Pow(expr, rational)


class NamedPrinter(Protocol):
    """What print_function needs of a printer: its symbol names and doprint."""

    names: dict[sympy.Symbol, str]

    def doprint(self, expr: Any) -> str: ...


def print_function(fp: FunctionPlan, printer: NamedPrinter, slot: Callable[[Slot], str]) -> Block:
    """Print one planned function; `slot` names the target of each assignment. The C and
    NumPy printers print the plan's SymEngine trees directly, each tree's shape recorded in
    the plan's memo by the first of them and reused by the others; any other printer prints
    its SymPy trees."""
    if isinstance(printer, EngineText):
        engine, names = printer, fp.rebuild.rename

        def text(expr: Any) -> str:
            return engine.engine_doprint(expr, fp.rebuild, fp.memo)

        temps = tuple((names[old], text(value)) for old, value in fp.pairs)
        assignments = tuple((slot(s), text(v)) for s, v in zip(fp.slots, fp.exprs))
    else:
        for old, _ in fp.pairs:
            symbol = fp.rebuild(old)
            printer.names[symbol] = symbol.name
        temps = tuple((sym.name, printer.doprint(value)) for sym, value in fp.temps)
        assignments = tuple((slot(s), printer.doprint(v)) for s, v in zip(fp.slots, fp.values))
    return Block(temps, assignments, fp.operations)
