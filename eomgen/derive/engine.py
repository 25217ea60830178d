"""Conversion between SymPy (parsing, simplification, printing) and SymEngine (differentiation).

SymEngine differentiates the Lagrangians of eomgen's benchmark systems 30-200×
faster than SymPy (measured in benchmarks/RESULTS.md); the conversion both ways
is cheap. Only SymPy objects built by eomgen's own parser are converted: no text.
"""

from __future__ import annotations

from collections.abc import Iterable, Mapping
from typing import Any

import symengine
import sympy
from symengine.lib.symengine_wrapper import sympy2symengine

from eomgen.errors import ModelError

EngineExpr = Any  # symengine.Basic; SymEngine ships no type information


UNDEFINED_DERIVATIVES = (sympy.Derivative, sympy.Subs, sympy.re, sympy.im)


def to_engine(expr: sympy.Expr) -> EngineExpr:
    """Convert a SymPy expression tree to SymEngine, each distinct subtree once.

    SymPy differentiates abs() and sign() of a symbol it does not know to be real into
    re(), im() and unevaluated Derivative terms; SymEngine's converter crashes the process
    on those, so they are refused here with an error instead.
    """
    if not isinstance(expr, sympy.Basic):
        raise TypeError(f"expected a SymPy expression, got {type(expr).__name__}")
    if len(_CONVERTER.done) > MEMORY:
        _CONVERTER.done.clear()
    return _CONVERTER(expr)


MEMORY = 500_000  # subtrees the converter remembers between calls before it starts afresh


class _Converter:
    """SymPy → SymEngine with a memory of the subtrees done (kept between calls, as both are
    immutable): an expression whose subtrees are shared (a product of sums used in many
    places, the same cosines in many entries of M) costs its number of distinct nodes, where
    SymEngine's own converter walks the whole tree each time. Sums, products, powers and the
    functions of FUNCTIONS are rebuilt through SymEngine's constructors (which give what its
    converter gives); any other node goes to that converter whole.

    The memory is keyed by the object (each entry holds it, so its id is not reused), not by
    equality: a model loaded again after SymPy's cache is cleared or has dropped old objects
    is made of new trees equal to old ones, and finding those by equality compared each
    with SymPy's __eq__, which walks a tree without seeing its shared subtrees (a second
    derivation and emission of the joint-angle pendulum at N = 16: 36 % more instructions
    than the first)."""

    def __init__(self) -> None:
        self.done: dict[int, tuple[sympy.Basic, EngineExpr]] = {}

    def __call__(self, expr: sympy.Basic) -> EngineExpr:
        found = self.done.get(id(expr))
        if found is None:
            found = self.done[id(expr)] = (expr, self._build(expr))
        return found[1]

    def _build(self, expr: sympy.Basic) -> EngineExpr:
        if isinstance(expr, UNDEFINED_DERIVATIVES):
            raise ModelError(
                None,
                "a non-smooth function (abs or sign) is differentiated in deriving these equations",
                "abs() and sign() may appear only where eomgen does not differentiate: see "
                "'Expressions' in docs/spec.md",
            )
        if isinstance(expr, sympy.Add):
            return symengine.Add(*(self(a) for a in expr.args))
        if isinstance(expr, sympy.Mul):
            return symengine.Mul(*(self(a) for a in expr.args))
        if isinstance(expr, sympy.Pow):
            return symengine.Pow(self(expr.base), self(expr.exp))
        engine_function = TO_ENGINE.get(type(expr))
        if engine_function is not None:
            return engine_function(*(self(a) for a in expr.args))
        if expr.args and expr.has(*UNDEFINED_DERIVATIVES):
            return self._build(next(iter(expr.atoms(*UNDEFINED_DERIVATIVES))))  # refused
        return sympy2symengine(expr, True)


_CONVERTER = _Converter()


def to_sympy(expr: EngineExpr) -> sympy.Expr:
    """Convert a SymEngine expression back to SymPy."""
    return expr._sympy_()


class Rebuilder:
    """SymEngine trees rebuilt as SymPy trees of the same shape, with symbols renamed.

    SymEngine's sums and products are already flat and canonical (numeric coefficient
    first), so they are rebuilt without SymPy's flattening, which made up most of the
    cost of `to_sympy` on emitted code; shared subtrees are converted once. Functions are
    rebuilt from their converted arguments without evaluation (SymEngine's are canonical
    already; SymPy's evaluation queries assumptions, a tenth of a joint-angle chain's
    derivation); a node of any other kind (a Piecewise with its
    conditions, say) goes through `to_sympy`, and is then renamed. `rename` gives the new
    names of SymEngine symbols (the temporaries of a CSE); their SymPy symbols are made only
    where a tree is rebuilt around them.
    """

    def __init__(self, rename: Mapping[EngineExpr, str]) -> None:
        self.rename = rename
        self.done: dict[EngineExpr, sympy.Expr] = {}

    def __call__(self, expr: EngineExpr) -> sympy.Expr:
        found = self.done.get(expr)
        if found is None:
            found = self.done[expr] = self._build(expr)
        return found

    def _build(self, expr: EngineExpr) -> sympy.Expr:
        if isinstance(expr, symengine.Symbol):
            name = self.rename.get(expr)
            return expr._sympy_() if name is None else sympy.Symbol(name)
        if isinstance(expr, symengine.Add):
            return sympy.Add._from_args(tuple(self(a) for a in expr.args))
        if isinstance(expr, symengine.Mul):
            return sympy.Mul._from_args(tuple(self(a) for a in expr.args))
        if isinstance(expr, symengine.Pow):
            base, exponent = expr.args
            if base == symengine.E:
                return sympy.exp(self(exponent))
            return sympy.Pow(self(base), self(exponent), evaluate=False)
        if isinstance(expr, symengine.Function) and type(expr) in FUNCTIONS:
            return FUNCTIONS[type(expr)](*(self(a) for a in expr.args), evaluate=False)
        if not expr.args:
            return expr._sympy_()  # numbers and constants
        return to_sympy(expr).xreplace(
            {to_sympy(s): self(s) for s in expr.free_symbols if s in self.rename}
        )


FUNCTIONS = {
    getattr(symengine, name): getattr(sympy, name)
    for name in (
        "sin", "cos", "tan", "asin", "acos", "atan", "atan2", "sinh", "cosh", "tanh",
        "asinh", "acosh", "atanh", "log", "Abs", "sign", "floor", "ceiling",
    )
}  # fmt: skip


TO_ENGINE = {sympy_function: engine for engine, sympy_function in FUNCTIONS.items()}
TO_ENGINE[sympy.exp] = symengine.exp


def free_symbols(expr: EngineExpr) -> set[Any]:
    return set(expr.free_symbols)


GROWTH_LIMIT = 3  # keep an expanded form only if its text is at most this many times longer


def zero() -> EngineExpr:
    return symengine.Integer(0)


def gradient(expr: EngineExpr, symbols: list[EngineExpr]) -> list[EngineExpr]:
    """∂expr/∂s for every s, differentiating only the terms of a sum that contain s.

    For the large sparse Lagrangians of chains and baths this is linear in the
    size of L instead of (number of symbols × size of L).
    """
    terms = expr.args if isinstance(expr, symengine.Add) else (expr,)
    position = {s: k for k, s in enumerate(symbols)}
    buckets: list[list[EngineExpr]] = [[] for _ in symbols]
    for term in terms:
        for s in term.free_symbols:
            k = position.get(s)
            if k is not None:
                buckets[k].append(term)
    return [symengine.Add(*b).diff(s) if b else zero() for b, s in zip(buckets, symbols)]


def collect_monomials(expr: EngineExpr, variables: set[EngineExpr]) -> EngineExpr:
    """Expand `expr` and group its terms by their monomial in `variables`.

    F(q, q̇) of a mechanical system is a polynomial of degree two in the speeds
    (Coriolis and centripetal terms); written as Σ q̇_i q̇_j c_ij(q) it costs
    about a third fewer operations after CSE than the raw total derivative.
    """
    expanded = symengine.expand(expr)
    if len(str(expanded)) > GROWTH_LIMIT * len(str(expr)):
        return expr  # expansion would blow the expression up: keep it factored
    terms = expanded.args if isinstance(expanded, symengine.Add) else (expanded,)
    groups: dict[EngineExpr, list[EngineExpr]] = {}
    for term in terms:
        factors = term.args if isinstance(term, symengine.Mul) else (term,)
        monomial = [f for f in factors if free_symbols(f) & variables]
        rest = [f for f in factors if not free_symbols(f) & variables]
        groups.setdefault(symengine.Mul(*monomial), []).append(symengine.Mul(*rest))
    return symengine.Add(*(key * symengine.Add(*parts) for key, parts in groups.items()))


def pythagoras(expr: EngineExpr) -> EngineExpr:
    """Replace sin(a)**2 by 1 - cos(a)**2 and expand, when that shortens the expression
    (it turns the sin**2 + cos**2 of rotating bodies' mass matrices into 1)."""
    squares = {atom**2: 1 - symengine.cos(atom.args[0]) ** 2 for atom in expr.atoms(symengine.sin)}
    if not squares:
        return expr
    reduced = symengine.expand(expr.subs(squares))
    return reduced if len(str(reduced)) < len(str(expr)) else expr


def tidy(expr: sympy.Expr, speeds: set[sympy.Symbol]) -> sympy.Expr:
    """A SymPy expression expanded and grouped by its monomials in `speeds` (collect_monomials)."""
    return to_sympy(collect_monomials(to_engine(expr), {to_engine(v) for v in speeds}))


def shared_xreplace(
    expr: sympy.Basic,
    mapping: Mapping[sympy.Basic, sympy.Basic],
    seen: dict[sympy.Basic, sympy.Basic | None],
) -> sympy.Basic:
    """expr.xreplace(mapping), each distinct subexpression replaced once (`seen` remembers
    them): the equations share subtrees (a bicycle's wheel rows in every entry), and
    xreplace walks every path through them, exponentially many. A subtree that nothing
    replaces comes back as the very object passed in, never as an equal one seen before: an
    equal object built another way (SymPy's cache keeps those of earlier derivations) has
    other children, and rebuilding a parent around it would re-evaluate it, so the result
    would depend on what the process had derived before."""
    if expr in mapping:
        return mapping[expr]
    if not expr.args:
        return expr
    if expr not in seen:
        args = [shared_xreplace(a, mapping, seen) for a in expr.args]
        changed = any(a is not b for a, b in zip(args, expr.args))
        seen[expr] = expr.func(*args) if changed else None
    done = seen[expr]
    return expr if done is None else done


def contains(expr: Any, kinds: tuple[type, ...]) -> bool:
    """Whether a node of one of `kinds` occurs in expr (SymPy or SymEngine), each distinct
    subexpression visited once: has() and atoms() walk every path through shared subtrees,
    exponentially many in the equations of a bicycle."""
    return contains_any((expr,), kinds)


def contains_any(
    exprs: Iterable[Any], kinds: tuple[type, ...], besides: tuple[type, ...] = ()
) -> bool:
    """Whether a node of one of `kinds`, and of none of `besides`, occurs in any of `exprs`
    (see contains), the subtrees they share visited once."""
    seen: set[Any] = set()
    stack = list(exprs)
    while stack:
        node = stack.pop()
        if isinstance(node, kinds) and not isinstance(node, besides):
            return True
        for arg in node.args:
            if arg not in seen:
                seen.add(arg)
                stack.append(arg)
    return False


def distinct_nodes(exprs: Iterable[Any]) -> int:
    """How many distinct subexpressions `exprs` have together: their size as a graph, where
    count_ops gives their size as trees (each path through a shared subtree counted)."""
    seen: set[Any] = set()
    stack = list(exprs)
    while stack:
        node = stack.pop()
        if node not in seen:
            seen.add(node)
            stack.extend(node.args)
    return len(seen)


def symbols_in(exprs: Iterable[Any]) -> set[Any]:
    """The symbols of all `exprs` (SymPy or SymEngine), each distinct subexpression visited
    once, unlike free_symbols (see contains). A SymPy subtree is known by its object: equal
    subtrees built apart hash alike, and a set of them would compare them node by node (a
    SymEngine node is a new wrapper at each `.args`, known by its value, compared in C++)."""
    seen_engine: set[Any] = set()
    seen_sympy: set[int] = set()
    found: set[Any] = set()
    stack = list(exprs)
    while stack:
        node = stack.pop()
        if not node.args:
            if node.is_Symbol:
                found.add(node)
            continue
        for arg in node.args:
            seen, key = (
                (seen_engine, arg) if isinstance(arg, symengine.Basic) else (seen_sympy, id(arg))
            )
            if key not in seen:
                seen.add(key)
                stack.append(arg)
    return found
