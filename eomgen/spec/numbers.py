"""Which numbers an expression may hold: every constant is real and a finite double.

Numbers stay exact SymPy numbers (0.1 is 1/10); the emitters print each as the nearest
double. So a constant whose value is infinite, undefined, complex, beyond the double range
(10**400, pi**1000) or so small that it rounds to zero (1e-400) would silently change the
meaning of the emitted code, and is refused where it appears. Subnormal doubles such as
1e-320 are finite and kept.
"""

from __future__ import annotations

import math
import sys

import sympy

DOUBLE_MAX_LOG10 = math.log10(sys.float_info.max)  # 308.25...
DOUBLE_MIN_LOG10 = math.log10(5e-324)  # the smallest subnormal double, -323.3...
MAX_EXACT_BITS = 3322  # numerator and denominator of an exact number: 1000 decimal digits


def constant_problem(value: sympy.Expr) -> tuple[str, str] | None:
    """(what is wrong, hint) if the constant `value` is not a real finite double, else None."""
    if isinstance(value, sympy.Rational):  # the common case first: integers and fractions
        if max(abs(value.p).bit_length(), value.q.bit_length()) > MAX_EXACT_BITS:
            return (
                "is an exact number of more than 1000 digits",
                "exact arithmetic on it would be slow: write the number as a decimal",
            )
        number = float(value)  # correctly rounded, inf past the double range
    elif any(value is s for s in (sympy.zoo, sympy.oo, sympy.nan)) or value == -sympy.oo:
        return "is infinite or undefined", "it divides by zero or takes a function at a pole"
    elif value.has(sympy.I):  # no assumption queries: on 1 - 2**(p/q) they can take hours
        return "is not a real number", "a function is taken outside its real domain"
    else:
        try:
            real, imag = value.evalf(20).as_real_imag()
        except (TypeError, ValueError, ArithmeticError, AttributeError, RecursionError):
            return "cannot be evaluated", "write its value as a number"
        if not (real.is_Number and imag.is_Number):
            return "is infinite or undefined", "it divides by zero or takes a function at a pole"
        if imag != 0:
            return "is not a real number", "a function is taken outside its real domain"
        number = float(real)
    if not math.isfinite(number):
        return (
            "is too large for a double (above 1.8e308)",
            "the emitted code computes in doubles: rescale the units",
        )
    if number == 0 and value != 0:
        return (
            "is too small for a double: it would round to 0",
            "the emitted code computes in doubles (down to 5e-324): rescale the units",
        )
    return None


def coefficient_problem(value: sympy.Expr) -> tuple[str, str] | None:
    """As constant_problem, for the numbers SymPy folds into a result that is not constant:
    the constant factors of each term (1e308*x*10 is 1e309*x, 10**300*pi**300*x is 1e449*x)."""
    for term in sympy.Add.make_args(value):
        if term.is_number:
            problem = constant_problem(term)
        else:
            constants = [f for f in sympy.Mul.make_args(term) if f.is_number]
            problem = constant_problem(sympy.Mul(*constants)) if constants else None
        if problem:
            return problem
    return None


def atoms_problem(value: sympy.Expr) -> tuple[str, str] | None:
    """As constant_problem, for every number inside `value`: SymPy rewrites some calls with
    numbers of its own (atan2(1, 1e-320) is atan(1e320), whose argument is no double)."""
    for number in value.atoms(sympy.Number):
        problem = constant_problem(number)
        if problem:
            return problem
    return None


def power_magnitude(base: sympy.Expr, exponent: sympy.Expr) -> float | None:
    """log10 |base**exponent| for numbers base and exponent, without computing the power;
    None if it cannot be estimated (a zero or undefined base)."""
    try:
        size = float(sympy.log(abs(base), 10).evalf(15))
        return size * float(exponent)
    except (TypeError, ValueError):
        return None
