"""The SymPy → SymEngine converter (eomgen.derive.engine.to_engine) and its memory."""

from __future__ import annotations

from typing import Any

import pytest
import sympy

from eomgen.derive.engine import distinct_nodes, to_engine


def _shared(depth: int) -> sympy.Expr:
    """A tree of `depth` levels that uses the level below three times: depth + 1 distinct
    nodes of each kind, 3**depth leaves when the sharing is not seen."""
    x = sympy.Symbol("x", real=True)
    e: sympy.Expr = x
    for _ in range(depth):
        e = sympy.cos(e) * e + e
    return e


def test_an_equal_tree_of_an_earlier_model_is_not_compared_node_by_node(
    monkeypatch: pytest.MonkeyPatch,
) -> None:
    """A model loaded again after SymPy's cache is cleared (or its LRU has dropped the old
    objects) is made of new objects equal to those converted before. Finding the old
    conversion by equality compared the two trees with SymPy's __eq__, which does not see
    their shared subtrees: a tree's worth of comparisons per lookup (a second derivation of
    the joint-angle pendulum at N = 16 ran 36 % more instructions, 500 000 comparisons)."""
    before = to_engine(_shared(12))
    sympy.core.cache.clear_cache()
    again = _shared(12)
    calls = 0
    equal = sympy.Basic.__eq__

    def counted(self: Any, other: Any) -> bool:
        nonlocal calls
        calls += 1
        return bool(equal(self, other))

    monkeypatch.setattr(sympy.Basic, "__eq__", counted)
    converted = to_engine(again)
    monkeypatch.undo()
    assert converted == before
    assert calls < 100, f"{calls} comparisons of SymPy nodes"


def test_distinct_nodes_counts_a_shared_subtree_once() -> None:
    """x, then cos(e), cos(e)·e and cos(e)·e + e at each level: 1 + 3·depth nodes, where
    the tree has 3**depth leaves (it is counted in microseconds, not walked)."""
    assert distinct_nodes([to_engine(_shared(40))]) == 1 + 3 * 40
    assert distinct_nodes([to_engine(_shared(40)), to_engine(_shared(2))]) == 1 + 3 * 40
