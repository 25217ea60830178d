"""The names of the formulations, targets and integration methods, for the command line's parser: importing this
costs nothing, so `eomgen --help` answers without loading SymPy. eomgen.derive.forms.FORMS and
eomgen.emit.render.TARGETS are the implementations (the methods are SciPy's); tests/test_api_library.py checks that
the names here are theirs."""

from __future__ import annotations

FORM_NAMES: tuple[str, ...] = (
    "lagrange",
    "multipliers",
    "minimal",
    "quasi",
    "hamilton",
    "first_order",
)
TARGET_NAMES: tuple[str, ...] = ("c", "numpy", "casadi")
DEFAULT_TARGET_NAMES: tuple[str, ...] = ("c", "numpy")  # what `derive` writes without --target
METHODS: tuple[str, ...] = ("DOP853", "LSODA", "Radau", "BDF")  # solve_ivp methods a run may use
