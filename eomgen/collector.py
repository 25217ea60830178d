"""Python's cyclic garbage collector paused while eomgen builds expression trees.

A derivation or an emission allocates millions of short-lived SymPy and SymEngine objects.
Their allocation counts trigger the cyclic collector again and again, and each of its full
collections walks every tracked object of the process, those of the caller's other work
included: measured with gc.callbacks, the collector took 0.2 s of the 32-link pendulum's
2.7 s of derive and emit in a process of its own, and 0.4 s of 3.6 s in one that holds four
other derived models (as a notebook or `make bench` does). The
trees hold no reference cycles, so reference counting frees them as before; a cycle left
behind waits for the collector's next run once it is enabled again.
"""

from __future__ import annotations

import gc
from collections.abc import Callable
from functools import wraps
from typing import ParamSpec, TypeVar

P = ParamSpec("P")
R = TypeVar("R")


def cycles_collected_after(function: Callable[P, R]) -> Callable[P, R]:
    """`function` with the cyclic collector disabled while it runs, and enabled again after it
    if it was enabled before (a nested call leaves it to the outer one)."""

    @wraps(function)
    def paused(*args: P.args, **kwargs: P.kwargs) -> R:
        if not gc.isenabled():
            return function(*args, **kwargs)
        gc.disable()
        try:
            return function(*args, **kwargs)
        finally:
            gc.enable()

    return paused
