"""Lagrange's equations in quasi-velocities (2.65)–(2.73).

With v = αᵀ(q) q̇ (2.67) and L̄(q, v) = L(q, α⁻ᵀ v):

    d/dt(∂L̄/∂v) + α⁻¹γ ∂L̄/∂v − α⁻¹ ∂L̄/∂q = α⁻¹ k                    (2.72)

    γ_ij = Σ_k q̇_k ∂α_ij/∂q_k − Σ_k q̇_k ∂α_kj/∂q_i                   (2.73)

(using vᵀα⁻¹ = q̇ᵀ). Constraints state that some quasi-velocities are zero: those
are dropped from the states, the remaining rows give M̄_ff v̇_f = F̄_f, and each
constrained row gives its multiplier (with k = −Aᵀλ, A the row of αᵀ):
λ_c = F̄_c − M̄_cf v̇_f. The kinematics q̇ = α⁻ᵀ v close the system.

L̄, α⁻¹γ and the right-hand sides are reduced with sin² + cos² = 1 (eomgen.derive.trig)
as they are formed: for a rigid body in yaw-pitch-roll (Example 2.9) L̄ becomes
m/2 |(u, v, w)|² + ½ ωᵀJω − V, α⁻¹γ becomes the constant-coefficient (2.79), and the
equations come out as short as (2.80)-(2.85) instead of thousands of operations.

This form differentiates Model.lagrangian, the T of bodies on frames included: it does not
use the projection route of lagrange_terms (eomgen.derive.projection).
"""

from __future__ import annotations

import sympy

from eomgen.derive.engine import tidy
from eomgen.derive.inverse import inverse
from eomgen.derive.lagrange import common_fields, model_outputs
from eomgen.derive.minimal import embedded_rates
from eomgen.derive.regularity import check_mass_matrix
from eomgen.derive.trig import reduce_in, trig_reduce
from eomgen.equations import Equations
from eomgen.errors import ModelError
from eomgen.model import Model


def quasi_gamma(
    alpha: sympy.Matrix, coordinates: list[sympy.Symbol], qdot: list[sympy.Expr]
) -> sympy.Matrix:
    """γ of (2.73) for the matrix α of v = αᵀ q̇, with q̇ given (as speeds or as α⁻ᵀ v)."""
    n = alpha.rows
    gamma = sympy.zeros(n, n)
    for i in range(n):
        for j in range(n):
            first = sum(
                (sympy.diff(alpha[i, j], q) * qd for q, qd in zip(coordinates, qdot)),
                sympy.Integer(0),
            )
            second = sum(
                (sympy.diff(alpha[k, j], coordinates[i]) * qdot[k] for k in range(n)),
                sympy.Integer(0),
            )
            gamma[i, j] = first - second
    return gamma


def quasi_velocities(model: Model) -> Equations:
    quasi = model.constraints.quasi
    if not quasi:
        raise ModelError(
            model.spec.location,
            f"{model.name} declares no quasi_velocities",
            "add quasi_velocities: one expression v = αᵀ(q) q̇ per coordinate",
        )
    for con in model.constraints.constraints:
        if con.kind != "quasi":
            raise ModelError(
                con.location,
                f"constraint '{con.name}' is not stated as a zero quasi-velocity",
                "the quasi form needs constraints written as 'quasi: <name>'",
            )
    coords = model.coordinates
    q = [c.q for c in coords]
    speeds = [c.speed for c in coords]
    v = [w.symbol for w in quasi]
    explicit = model.explicit_inputs
    alpha_t = sympy.Matrix([[entry.xreplace(explicit) for entry in w.row] for w in quasi])
    alpha_t_inv = inverse(alpha_t)
    alpha_inv = alpha_t_inv.T
    qdot_v = list(alpha_t_inv * sympy.Matrix(v))
    to_v = dict(zip(speeds, qdot_v))
    lagrangian = reduce_in(model.lagrangian.xreplace(explicit).xreplace(to_v), v)
    momenta = [sympy.diff(lagrangian, w) for w in v]
    constrained = {c.quasi for c in model.constraints.constraints}
    free = [k for k, w in enumerate(quasi) if w.name not in constrained]
    fixed = [k for k, w in enumerate(quasi) if w.name in constrained]
    transfer = (alpha_inv * quasi_gamma(alpha_t.T, q, qdot_v)).applyfunc(trig_reduce)  # α⁻¹γ
    forces = sympy.Matrix([f.xreplace(to_v) for f in model.forces])
    dl_dq = sympy.Matrix([sympy.diff(lagrangian, qi) for qi in q])
    transport = sympy.Matrix(
        [
            sympy.diff(p, model.t)
            + sum((sympy.diff(p, qi) * qd for qi, qd in zip(q, qdot_v)), sympy.Integer(0))
            for p in momenta
        ]
    )
    rhs = -transport - transfer * sympy.Matrix(momenta) + alpha_inv * (dl_dq + forces)
    rhs = rhs.applyfunc(lambda e: reduce_in(e, v))
    zero_v = {v[k]: sympy.Integer(0) for k in fixed}
    free_v = {v[k] for k in free}
    mass_full = sympy.Matrix([[sympy.diff(p, w) for w in v] for p in momenta]).xreplace(zero_v)
    rhs = rhs.xreplace(zero_v)
    accels = [sympy.Symbol(f"{quasi[k].name}_dot") for k in free]
    mass_cells: dict[tuple[int, int], sympy.Expr] = {}
    for a, i in enumerate(free):
        for b, j in enumerate(free):
            entry = tidy(mass_full[i, j], free_v)
            if entry != 0:
                mass_cells[(a, b)] = entry
    check_mass_matrix(model, mass_cells, len(free))
    by_quasi = {c.quasi: c.multiplier for c in model.constraints.constraints}
    lam = {  # λ_c = F̄_c − M̄_cf v̇_f
        by_quasi[quasi[k].name]: rhs[k]
        - sum((mass_full[k, j] * accels[b] for b, j in enumerate(free)), sympy.Integer(0))
        for k in fixed
    }
    qdot_free = [e.xreplace(zero_v) for e in qdot_v]
    energy = reduce_in(sum((w * p for w, p in zip(v, momenta)), sympy.Integer(0)) - lagrangian, v)
    momenta_q = [p.xreplace(zero_v) for p in _generalized_momenta(model, qdot_free, free_v)]
    substitutions: dict[sympy.Symbol, sympy.Expr] = dict(zip(speeds, qdot_free))
    substitutions.update(_accelerations(model, qdot_free, [v[k] for k in free], accels))
    substitutions.update(zero_v)
    substitutions.update(lam)
    outputs = model_outputs(model, momenta_q, energy.xreplace(zero_v), substitutions)
    for con in model.constraints.constraints:
        outputs[con.multiplier.name] = lam[con.multiplier]
        outputs[f"residual_{con.name}"] = sympy.Integer(0)  # the quasi-velocity is not a state
    return Equations(
        **common_fields(model, "quasi"),
        speeds=tuple(v[k] for k in free),
        accelerations=tuple(accels),
        speed_names=tuple(quasi[k].name for k in free),
        state_idents=tuple(c.ident for c in coords) + tuple(quasi[k].name for k in free),
        kinematics=tuple(tidy(e, free_v) for e in qdot_free),
        mass=mass_cells,
        forcing=sympy.Matrix([tidy(rhs[k], free_v) for k in free]),
        outputs=outputs,
        substitutions=substitutions,
        initial_state=tuple(q)
        + tuple(sympy.Add(*(r * s for r, s in zip(quasi[k].row, speeds))) for k in free),
    )


def _accelerations(
    model: Model, qdot: list[sympy.Expr], v: list[sympy.Symbol], v_dot: list[sympy.Symbol]
) -> dict[sympy.Symbol, sympy.Expr]:
    """q̈ = B v̇ + β of q̇ = q̇(q, v, t) (minimal.embedded_rates), for outputs and checks that
    name accelerations."""
    basis, bias = embedded_rates(model, qdot, v)
    qddot = basis * sympy.Matrix(v_dot) + bias
    return {c.accel: tidy(e, set(v) | set(v_dot)) for c, e in zip(model.coordinates, qddot)}


def _generalized_momenta(
    model: Model, qdot: list[sympy.Expr], velocities: set[sympy.Symbol]
) -> list[sympy.Expr]:
    """p = ∂L/∂q̇ (2.91), expressed in the quasi-velocities."""
    speeds = [c.speed for c in model.coordinates]
    lagrangian = model.lagrangian.xreplace(model.explicit_inputs)
    return [
        reduce_in(sympy.diff(lagrangian, s).xreplace(dict(zip(speeds, qdot))), velocities)
        for s in speeds
    ]
