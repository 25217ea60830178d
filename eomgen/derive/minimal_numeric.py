"""The minimal form with the dependent speeds solved numerically (`elimination: numeric`).

The states are those of the minimal form, x = (q, s) with s the independent speeds; but
A_d⁻¹ is never formed. The emitted code solves two linear systems per call
(Equations.first_block): first the constraints A_d q̇_d = −(A_i s + b) for the dependent
speeds, as the normal equations

    (A_dᵀ A_d) q̇_d = −A_dᵀ (A_i s + b),

whose matrix is symmetric positive definite wherever A_d is regular (so the emitted LDLᵀ
needs no pivoting; it squares the condition number of A_d, which the checks compare
against the multiplier form); then, at that q̇, the multiplier system (2.134)

    [ M   Aᵀ ] [ q̈ ]   [ F(q, q̇)      ]
    [ A   0  ] [ λ  ] = [ −(Ȧ q̇ + ḃ) ]

of which the independent rows of q̈ are ṡ. So ẋ = (q̇, q̈_i) (Equations.rates) with
z = (q̇_d, q̈, λ). This is the same motion as the symbolic minimal form, (Bᵀ M B) ṡ =
Bᵀ (F − M β) with B and β of eomgen.derive.minimal, because both are the multiplier
system's motion restricted to A q̇ + b = 0; only the algebra moves from the derivation
into each call. It is the form for systems whose A_d⁻¹ is large in closed form (a bicycle:
its five constraints couple both wheels through the steering head).
"""

from __future__ import annotations

import sympy

from eomgen.derive.engine import collect_monomials, to_engine, to_sympy
from eomgen.derive.lagrange import common_fields, lagrange_terms, model_outputs, speed_name
from eomgen.derive.minimal import dependent_speeds, minimal, quasi_independent
from eomgen.derive.multipliers import velocity_bias
from eomgen.equations import Equations
from eomgen.errors import ModelError, SpecError
from eomgen.model import Model


def embedded(model: Model) -> Equations:
    """The minimal form, eliminating the dependent speeds as the file's `elimination` says
    (symbolic unless it says numeric)."""
    choice = model.spec.elimination
    return numeric_minimal(model) if choice and choice.text == "numeric" else minimal(model)


def numeric_minimal(model: Model) -> Equations:
    """The minimal form of the module docstring: states (q, s), unknowns (q̇_d, q̈, λ)."""
    cons = model.constraints.constraints
    where = model.spec.elimination.location if model.spec.elimination else model.spec.location
    if not cons:
        raise ModelError(
            where,
            f"{model.name} has no constraints to eliminate",
            "use the default form (lagrange) for an unconstrained system",
        )
    if quasi_independent(model):
        raise SpecError(
            where,
            "numeric elimination needs independent speeds that are coordinate speeds",
            "name coordinate speeds in independent_speeds, or drop 'elimination: numeric'",
        )
    coords = model.coordinates
    n, m = len(coords), len(cons)
    speeds = [c.speed for c in coords]
    dependent = dependent_speeds(model)
    independent = [j for j in range(n) if j not in dependent]
    explicit = model.explicit_inputs
    a = sympy.Matrix([[entry.xreplace(explicit) for entry in con.row] for con in cons])
    b = sympy.Matrix([con.offset.xreplace(explicit) for con in cons])
    a_d = a[:, dependent]
    rest = a[:, independent] * sympy.Matrix([speeds[j] for j in independent]) + b
    mass: dict[tuple[int, int], sympy.Expr] = {}
    for j in range(m):  # the first block: A_dᵀ A_d
        for k in range(j, m):
            entry = sympy.Add(*(a_d[i, j] * a_d[i, k] for i in range(m)))
            if entry != 0:
                mass[(j, k)] = mass[(k, j)] = entry
    forcing = [-sympy.Add(*(a_d[i, j] * rest[i] for i in range(m))) for j in range(m)]
    terms = lagrange_terms(model)
    mass.update({(m + i, m + j): entry for (i, j), entry in terms.mass.items()})
    for i in range(m):  # the second block: [[M, Aᵀ], [A, 0]]
        for j in range(n):
            if a[i, j] != 0:
                mass[(m + n + i, m + j)] = mass[(m + j, m + n + i)] = a[i, j]
    speed_set = {to_engine(s) for s in speeds}
    forcing += terms.forcing
    for con in cons:
        bias = velocity_bias(model, con.velocity_residual(speeds).xreplace(explicit))
        forcing.append(to_sympy(collect_monomials(-bias, speed_set)))
    quasi = {
        v.symbol: sympy.Add(*(r * q for r, q in zip(v.row, speeds)))
        for v in model.constraints.quasi
    }
    outputs = model_outputs(model, terms.momenta, terms.energy, quasi)
    for i, con in enumerate(cons):
        outputs[con.multiplier.name] = con.multiplier
        outputs[f"residual_{con.name}"] = (a[i, :] * sympy.Matrix(speeds))[0, 0] + b[i, 0]
        if con.position is not None:
            outputs[f"position_{con.name}"] = con.position.xreplace(explicit)
    speed_names = [speed_name(coords[j].name) for j in independent]
    return Equations(
        **common_fields(model, "minimal"),
        speeds=tuple(speeds[j] for j in independent),
        accelerations=tuple(speeds[j] for j in dependent) + tuple(c.accel for c in coords),
        multipliers=tuple(con.multiplier for con in cons),
        multiplier_names=tuple(con.multiplier.name for con in cons),
        speed_names=tuple(speed_names),
        state_idents=tuple(c.ident for c in coords)
        + tuple(name.replace("[", "_").rstrip("]") for name in speed_names),
        kinematics=(),
        mass=mass,
        forcing=sympy.Matrix(forcing),
        outputs=outputs,
        initial_state=tuple(c.q for c in coords) + tuple(speeds[j] for j in independent),
        substitutions=quasi,
        rates=tuple(speeds) + tuple(coords[j].accel for j in independent),
        first_block=m,
    )
