"""Lagrange's equations with multipliers (2.42)–(2.48), (2.134), solved as one linear system:

    [ M   Aᵀ ] [ q̈ ]   [ F                                  ]
    [ A   0  ] [ λ  ] = [ −(Ȧ q̇ + ḃ) − 2α (A q̇ + b) − β² f ]

The second row is the constraint A q̇ + b = 0 differentiated once more in time
(for a holonomic f, A q̇ + b = ḟ), grouped by its monomials in the speeds; α, β are
the optional Baumgarte gains, which pull a drifting constraint back to zero. λ, the generalized reactions
k = −Aᵀλ (2.46) and the constraint residuals are outputs.
"""

from __future__ import annotations

import sympy

from eomgen.derive.engine import EngineExpr, collect_monomials, gradient, to_engine, to_sympy
from eomgen.derive.lagrange import (
    LagrangeTerms,
    common_fields,
    lagrange_terms,
    model_outputs,
    speed_name,
)
from eomgen.equations import Equations
from eomgen.errors import ModelError
from eomgen.model import Model


def velocity_bias(model: Model, g: sympy.Expr) -> EngineExpr:
    """Ȧ q̇ + ḃ for the velocity residual g = A q̇ + b: its time derivative less A q̈,
    ∂g/∂t + Σ_j (∂g/∂q_j) q̇_j, so that d/dt (A q̇ + b) = 0 reads A q̈ = −(Ȧ q̇ + ḃ).

    Differentiated in SymEngine, each ∂/∂q_j over the terms that have q_j (the bicycle's five
    rows took 0.9 s in SymPy, against 0.3 s for the rest of its minimal form): constraints
    are smooth (abs, sign, floor and ceiling, whose derivatives SymEngine leaves unevaluated,
    are refused in them when the file is read)."""
    engine = to_engine(g)
    qs = [to_engine(c.q) for c in model.coordinates]
    bias = engine.diff(to_engine(model.t))
    for d, c in zip(gradient(engine, qs), model.coordinates):
        bias += d * to_engine(c.speed)
    return bias


def multipliers(model: Model, terms: LagrangeTerms | None = None) -> Equations:
    """The multiplier form of a constrained system; states are (q, q̇) as for (2.40).
    `terms` are lagrange_terms(model) when the caller has them already."""
    cons = model.constraints.constraints
    if not cons:
        raise ModelError(
            model.spec.location,
            f"{model.name} has no constraints to attach multipliers to",
            "use the default form (lagrange) for an unconstrained system",
        )
    coords = model.coordinates
    n = len(coords)
    speeds = [c.speed for c in coords]
    speed_set = {to_engine(s) for s in speeds}
    terms = terms or lagrange_terms(model)
    mass = dict(terms.mass)
    forcing = list(terms.forcing)
    residuals: dict[str, sympy.Expr] = {}
    gains = model.baumgarte
    explicit = model.explicit_inputs
    for i, con in enumerate(cons):
        row = [a.xreplace(explicit) for a in con.row]
        for j, a in enumerate(row):
            if a != 0:
                mass[(n + i, j)] = mass[(j, n + i)] = a
        g = con.velocity_residual(speeds).xreplace(explicit)
        rhs = -velocity_bias(model, g)
        if gains is not None:
            alpha, beta = gains
            rhs -= to_engine(2 * alpha * g)
            if con.position is not None:
                rhs -= to_engine(beta**2 * con.position.xreplace(explicit))
        forcing.append(to_sympy(collect_monomials(rhs, speed_set)))
        residuals[f"residual_{con.name}"] = g
        if con.position is not None:
            residuals[f"position_{con.name}"] = con.position.xreplace(explicit)
    quasi = {
        v.symbol: sympy.Add(*(a * s for a, s in zip(v.row, speeds)))
        for v in model.constraints.quasi
    }
    outputs = model_outputs(model, terms.momenta, terms.energy, quasi)
    for con in cons:
        outputs[con.multiplier.name] = con.multiplier
    outputs.update(residuals)
    for j, c in enumerate(coords):  # generalized reactions k = −Aᵀλ (2.46), (2.48)
        k = -sum((con.row[j].xreplace(explicit) * con.multiplier for con in cons), sympy.Integer(0))
        if k != 0:
            outputs[f"k_{c.ident}"] = k
    return Equations(
        **common_fields(model, "multipliers"),
        speeds=tuple(speeds),
        accelerations=tuple(c.accel for c in coords),
        speed_names=tuple(speed_name(c.name) for c in coords),
        state_idents=tuple(c.ident for c in coords) + tuple(f"{c.ident}_dot" for c in coords),
        kinematics=tuple(speeds),
        mass=mass,
        forcing=sympy.Matrix(forcing),
        outputs=outputs,
        initial_state=tuple(c.q for c in coords) + tuple(speeds),
        multipliers=tuple(con.multiplier for con in cons),
        multiplier_names=tuple(con.multiplier.name for con in cons),
    )
