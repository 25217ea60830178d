"""Exact simplification of rational functions of sines and cosines.

Write s_a = sin(a), c_a = cos(a) (and tan(a) = s_a/c_a) for every angle a that
occurs. An expression becomes a ratio of polynomials in the s_a, c_a and the
other symbols; reducing each polynomial modulo s_a² + c_a² − 1 (replacing
s_a² by 1 − c_a²) leaves it of degree at most one in every s_a. That normal
form is unique for independent angles, so it is zero exactly when the
expression is, and a factor c_a of the denominator cancels whenever the
numerator vanishes with it. The arithmetic is SymPy's sparse polynomials, so
the rotation products of a yaw-pitch-roll quasi-velocity map (α⁻¹γ of (2.79))
reduce in milliseconds per entry, where trigsimp takes seconds.
"""

from __future__ import annotations

from collections.abc import Iterable
from typing import Any

import sympy
from sympy.polys.fields import sfield
from sympy.polys.polyerrors import PolynomialError

MAX_DEGREE = 32  # a power above it is not expanded: mechanics has squares, cubes, quartics


def trig_reduce(expr: sympy.Expr) -> sympy.Expr:
    """expr with sin(a)² = 1 − cos(a)² applied throughout, over one cancelled denominator
    (unchanged if it is not a rational function of its sines, cosines and other terms)."""
    return reduce_in(expr, ())


def reduce_in(expr: sympy.Expr, variables: Iterable[sympy.Symbol]) -> sympy.Expr:
    """trig_reduce applied to the coefficient of each monomial in `variables` (the speeds)
    separately, each over its own cancelled denominator."""
    powers = expr.atoms(sympy.Pow)
    if any(p.exp.is_Integer and abs(p.exp) > MAX_DEGREE for p in powers):
        return expr  # expanding (x + 1)**1000 into polynomials would take hours: left as is
    if any(not p.exp.is_Integer and p.base.has(sympy.sin, sympy.cos) for p in powers):
        return expr  # a root of sines (a wheel's |n × a|) would be a generator of the field
        # beside them: the cancellations' greatest common divisors then grow without bound
    atoms = expr.atoms(sympy.sin, sympy.cos, sympy.tan)
    angles = sorted({atom.args[0] for atom in atoms}, key=sympy.default_sort_key)
    forward: dict[sympy.Expr, sympy.Expr] = {}
    back: dict[sympy.Expr, sympy.Expr] = {}
    pairs = []
    for k, a in enumerate(angles):
        s, c = sympy.Dummy(f"s{k}"), sympy.Dummy(f"c{k}")
        forward.update({sympy.sin(a): s, sympy.cos(a): c, sympy.tan(a): s / c})
        back.update({s: sympy.sin(a), c: sympy.cos(a)})
        pairs.append((s, c))
    try:
        field, element = sfield(expr.xreplace(forward))
    except PolynomialError:
        return expr
    index = {g: k for k, g in enumerate(field.symbols)}
    slots = [(index[s], index[c]) for s, c in pairs if s in index and c in index]
    split = [index[v] for v in variables if v in index]
    denominator = _reduce(element.denom, slots)
    if any(denominator.degree(k) > 0 for k in split):
        return expr  # the variables occur in a denominator: no monomials to split by
    groups: dict[tuple[int, ...], Any] = {}
    for monom, coeff in _reduce(element.numer, slots).terms():
        key = tuple(monom[k] for k in split)
        rest = tuple(0 if k in split else e for k, e in enumerate(monom))
        groups[key] = groups.get(key, field.ring.zero) + field.ring.term_new(rest, coeff)
    terms = []
    for key, numerator in groups.items():
        numerator, den = numerator.cancel(denominator)
        coefficient = _reduce(numerator, slots).as_expr() / den.as_expr()
        monomial = sympy.Mul(*(field.symbols[k] ** e for k, e in zip(split, key)))
        terms.append(coefficient.xreplace(back) * monomial)
    return sympy.Add(*terms)


def _reduce(poly: Any, slots: list[tuple[int, int]]) -> Any:
    """The ring element with every s² replaced by 1 − c² (degree ≤ 1 in each s)."""
    ring = poly.ring
    result = ring.zero
    for monom, coeff in poly.terms():
        exponents = list(monom)
        factor = ring.one
        for i_s, i_c in slots:
            if exponents[i_s] >= 2:
                factor *= (1 - ring.gens[i_c] ** 2) ** (exponents[i_s] // 2)
                exponents[i_s] %= 2
        result += ring.term_new(tuple(exponents), coeff) * factor
    return result
