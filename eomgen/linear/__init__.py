"""Equilibria, steady motions, stability and linearisation (Section 2.6, Theorems 2.1-2.3).

from eomgen.linear import linear_report_of
print(linear_report_of(eomgen.load("systems/rolling_disc.yaml")))
"""

from __future__ import annotations

from collections.abc import Mapping
from typing import Any

import sympy

from eomgen.equations import Equations
from eomgen.errors import SpecError
from eomgen.linear.default import default_point
from eomgen.linear.document import fixed_points_document, linearization_document
from eomgen.linear.equilibria import (
    FixedPoint,
    fixed_points,
    potential,
    potential_equilibria,
    trim_states,
)
from eomgen.linear.linearize import (
    FirstOrder,
    Linearization,
    hamiltonian_defect,
    hamiltonian_matrix,
    linearize,
    quadratic_approximation,
    second_order_matrix,
    state_matrix,
)
from eomgen.linear.point import (
    OperatingPoint,
    base_form,
    linearize_point,
    operating_point,
    parameter_values,
)
from eomgen.linear.report import first_order_report, linear_report
from eomgen.linear.spectrum import eigenvalues, verdict
from eomgen.linear.steady import holding_inputs, require_steady, steadiness, steady_motion
from eomgen.system import System


def linear_result(
    system: System,
    at: Mapping[str, str] | None = None,
    overrides: Mapping[str, float] | None = None,
) -> tuple[Equations, OperatingPoint, Linearization]:
    """The Equations linearised (base_form), the operating point and A, B, C, D there: the
    --at point (state and input channels; checked first, refused if it is not an equilibrium
    or steady motion) or, without `at`, the default point of default_point."""
    eqs = system.derive(base_form(system))
    settings = dict(overrides or {})
    if at:
        point = operating_point(system, eqs, at, parameter_values(system, settings))
        require_steady(eqs, point)
    else:
        point = default_point(system, eqs, settings)
    return eqs, point, linearize_point(system, eqs, point)


def linear_report_of(
    system: System,
    at: Mapping[str, str] | None = None,
    overrides: Mapping[str, float] | None = None,
) -> str:
    """The `eomgen linearize` report about the point of linear_result. A first-order file
    (ẋ = f(x)) reports its fixed points instead."""
    if system.model.first_order:
        return first_order_report(system.model.name, *_fixed_points(system, at or {}))
    eqs, point, lin = linear_result(system, at, overrides)
    at_values = dict(zip(eqs.parameters, point.parameters))
    return linear_report(
        eqs, point, lin, potential_equilibria(system, at_values), potential(system) is not None
    )


def linear_document_of(
    system: System,
    at: Mapping[str, str] | None = None,
    overrides: Mapping[str, float] | None = None,
) -> dict[str, Any]:
    """The `eomgen linearize --json` document (eomgen.linear.document) about the point of
    linear_result, or of the fixed points of a first-order file."""
    if system.model.first_order:
        return fixed_points_document(system.model.name, *_fixed_points(system, at or {}))
    return linearization_document(system, *linear_result(system, at, overrides))


def _fixed_points(system: System, at: Mapping[str, str]) -> tuple[list[str], list[FixedPoint]]:
    model = system.model
    if at:
        raise SpecError(
            None,
            f"{model.name} is a first-order system: --at does not apply",
            "eomgen linearize lists its fixed points and their eigenvalues by itself",
        )
    defaults = {p.symbol: sympy.nsimplify(p.default) for p in model.parameters}
    states = tuple(model.first_order)
    rates = tuple(
        f.xreplace(model.explicit_inputs).xreplace(defaults) for f in model.first_order.values()
    )
    return [c.name for c in model.coordinates], fixed_points(FirstOrder(states, rates))


__all__ = [
    "FirstOrder",
    "Linearization",
    "OperatingPoint",
    "base_form",
    "default_point",
    "eigenvalues",
    "hamiltonian_defect",
    "hamiltonian_matrix",
    "holding_inputs",
    "linear_document_of",
    "linear_report_of",
    "linear_result",
    "linearize",
    "linearize_point",
    "operating_point",
    "parameter_values",
    "potential",
    "potential_equilibria",
    "quadratic_approximation",
    "require_steady",
    "second_order_matrix",
    "state_matrix",
    "steadiness",
    "steady_motion",
    "trim_states",
    "verdict",
]
