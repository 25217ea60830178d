"""A first-order system ẋ = f(x, t) written directly (`first_order:`, like (2.181)).

Its states are its coordinates and there is nothing to solve: the Equations have
no speeds and no unknowns (M is empty), and ẋ is the kinematics K = f. The emitted
rhs evaluates f; outputs are the file's own (there is no energy function (2.87)
without a Lagrangian).
"""

from __future__ import annotations

import sympy

from eomgen.derive.lagrange import common_fields
from eomgen.equations import Equations
from eomgen.errors import ModelError
from eomgen.model import Model


def first_order(model: Model) -> Equations:
    """ẋ = f(x, t) with the explicit inputs written out; states x = q."""
    if not model.first_order:
        raise ModelError(
            model.spec.location,
            f"{model.name} is a mechanical system, not a first-order one",
            "the first_order form is for files that give `first_order:` rates",
        )
    explicit = model.explicit_inputs
    coords = model.coordinates
    return Equations(
        **common_fields(model, "first_order"),
        speeds=(),
        accelerations=(),
        speed_names=(),
        state_idents=tuple(c.ident for c in coords),
        kinematics=tuple(model.first_order[c.q].xreplace(explicit) for c in coords),
        mass={},
        forcing=sympy.zeros(0, 1),
        outputs={name: expr.xreplace(explicit) for name, expr in model.outputs.items()},
        initial_state=tuple(c.q for c in coords),
    )
