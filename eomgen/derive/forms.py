"""Formulations: each is a pure function Model → Equations, and how a form is chosen."""

from __future__ import annotations

import dataclasses
from collections.abc import Callable

from eomgen.collector import cycles_collected_after
from eomgen.derive.first_order import first_order
from eomgen.derive.hamilton import hamilton
from eomgen.derive.lagrange import euler_lagrange
from eomgen.derive.minimal_numeric import embedded
from eomgen.derive.multipliers import multipliers
from eomgen.derive.quasi import quasi_velocities
from eomgen.equations import Equations
from eomgen.errors import ModelError
from eomgen.model import Model

FORMS: dict[str, Callable[[Model], Equations]] = {
    "lagrange": euler_lagrange,
    "multipliers": multipliers,
    "minimal": embedded,
    "quasi": quasi_velocities,
    "hamilton": hamilton,
    "first_order": first_order,
}


DEFAULT_FORMS = frozenset({"lagrange", "multipliers", "first_order"})  # what default_form gives


def default_form(model: Model) -> str:
    """Euler–Lagrange for an unconstrained system, multipliers for a constrained one, and
    first_order for a file that gives ẋ = f(x, t) directly."""
    if model.first_order:
        return "first_order"
    return "multipliers" if model.constrained else "lagrange"


def applicable_forms(model: Model) -> list[str]:
    """The formulations that apply: lagrange without constraints, multipliers and minimal with
    them, hamilton always; and quasi when the file names quasi-velocities and every
    constraint (if any) is a zero quasi-velocity; first_order alone for a first-order file."""
    if model.first_order:
        return ["first_order"]
    forms = ["multipliers", "minimal"] if model.constrained else ["lagrange"]
    forms.append("hamilton")
    if model.constraints.quasi and all(c.kind == "quasi" for c in model.constraints.constraints):
        forms.append("quasi")
    return forms


def code_name(model: Model, form: str | None = None) -> str:
    """The name of the emitted code: <system>, or <system>_<form> for a non-default form."""
    chosen = form or default_form(model)
    return model.name if chosen == default_form(model) else f"{model.name}_{chosen}"


@cycles_collected_after
def derive(model: Model, form: str | None = None) -> Equations:
    """Derive `model` in formulation `form` (default: see default_form). Code for a form other
    than the default is named <system>_<form>, so several forms can be included together."""
    chosen = form or default_form(model)
    if chosen not in FORMS:
        raise ValueError(f"unknown form '{chosen}'; available: {', '.join(FORMS)}")
    if model.first_order and chosen != "first_order":
        raise ModelError(
            model.spec.first_order_location,
            f"a first-order system (first_order) has no {chosen} form",
            "it has no Lagrangian: derive it without --form (the first_order form)",
        )
    eqs = FORMS[chosen](model)
    return dataclasses.replace(eqs, name=code_name(model, chosen))
