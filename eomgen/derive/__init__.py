"""Formulations: each is a pure function Model → Equations."""

from __future__ import annotations

from collections.abc import Callable

from eomgen.derive.lagrange import euler_lagrange
from eomgen.equations import Equations
from eomgen.model import Model

FORMS: dict[str, Callable[[Model], Equations]] = {"lagrange": euler_lagrange}


def derive(model: Model, form: str = "lagrange") -> Equations:
    """Derive `model` in formulation `form`."""
    if form not in FORMS:
        raise ValueError(f"unknown form '{form}'; available: {', '.join(FORMS)}")
    return FORMS[form](model)
