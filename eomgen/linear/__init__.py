"""Equilibria, steady motions, stability and linearisation (Section 2.6, Theorems 2.1-2.3).

from eomgen.linear import linear_report_of
print(linear_report_of(eomgen.load("systems/rolling_disc.yaml")))
"""

from __future__ import annotations

from collections.abc import Mapping

import sympy

from eomgen.errors import SpecError
from eomgen.linear.default import default_point
from eomgen.linear.equilibria import fixed_points, potential, potential_equilibria, trim_states
from eomgen.linear.linearize import (
    FirstOrder,
    Linearization,
    eigenvalues,
    hamiltonian_defect,
    hamiltonian_matrix,
    linearize,
    quadratic_approximation,
    second_order_matrix,
    state_matrix,
    verdict,
)
from eomgen.linear.point import (
    OperatingPoint,
    base_form,
    linearize_point,
    operating_point,
    parameter_values,
)
from eomgen.linear.report import first_order_report, linear_report
from eomgen.linear.steady import holding_inputs, require_steady, steadiness, steady_motion
from eomgen.system import System


def linear_report_of(
    system: System,
    at: Mapping[str, str] | None = None,
    overrides: Mapping[str, float] | None = None,
) -> str:
    """The `eomgen linearize` report: about the --at point (checked first; refused if it is not
    an equilibrium or steady motion) or, without `at`, the default point of default_point. A
    first-order file (ẋ = f(x)) reports its fixed points instead."""
    if system.model.first_order:
        return _first_order_report(system, at or {})
    eqs = system.derive(base_form(system))
    settings = dict(overrides or {})
    values = parameter_values(system, settings)
    if at:
        point = operating_point(system, eqs, at, values)
        require_steady(eqs, point)
    else:
        point = default_point(system, eqs, settings)
    lin = linearize_point(system, eqs, point)
    at_values = dict(zip(eqs.parameters, point.parameters))
    return linear_report(
        eqs, point, lin, potential_equilibria(system, at_values), potential(system) is not None
    )


def _first_order_report(system: System, at: Mapping[str, str]) -> str:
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
    names = [c.name for c in model.coordinates]
    return first_order_report(model.name, names, fixed_points(FirstOrder(states, rates)))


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
    "linear_report_of",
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
