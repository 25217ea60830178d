"""Hamilton's canonical equations (2.127)–(2.133) with polygenic forces, without inverting M.

The states are x = (q, p) with the generalized momenta p = ∂L/∂q̇ (2.127). For a
Lagrangian quadratic in the speeds, p = M(q, t) q̇ + b(q, t), where M = ∂²L/∂q̇²
is regular by (2.117) and b = p at q̇ = 0. The emitted code solves

    M q̇ = p − b                         (the Legendre map (2.127) inverted numerically)

and then returns ẋ = (q̇, ṗ) with ṗ = ∂L/∂q + Q evaluated at that q̇: by (2.130)
∂L/∂q = −∂H/∂q, so this is (2.132) with the generalized forces Q added as in (2.50).
H = pᵀq̇ − L (2.128) is the output `hamiltonian`, beside the energy function (2.87)
in q and q̇. The explicit H(q, p) of (2.129) is built by `hamiltonian` for small
systems only (at most SYMBOLIC_LIMIT coordinates).

A constrained system, or one whose outputs need q̈ (an input's reaction (2.102)),
is solved in two stages (Equations.first_block): after M q̇ = p − b, the multiplier
system (2.134) at that q̇,

    [ M   Aᵀ ] [ q̈ ]   [ F(q, q̇)                ]
    [ A   0  ] [ λ  ] = [ −(Ȧ q̇ + ḃ) (+ Baumgarte) ]

gives λ, and ṗ = ∂L/∂q + Q − Aᵀλ is (2.136). With M kept beside this matrix as one
block-diagonal M of z = (q̇, q̈, λ), the emitted code factors it once (eomgen.emit.ldl).
"""

from __future__ import annotations

import sympy

from eomgen.derive.engine import collect_monomials, gradient, to_engine, to_sympy
from eomgen.derive.lagrange import (
    LagrangeTerms,
    common_fields,
    euler_lagrange,
    lagrange_terms,
    model_outputs,
)
from eomgen.derive.multipliers import multipliers
from eomgen.derive.trig import trig_reduce
from eomgen.equations import Equations
from eomgen.errors import Location, ModelError
from eomgen.model import Model

SYMBOLIC_LIMIT = 3  # largest number of coordinates for which H(q, p) is built symbolically
OUTPUT = "hamiltonian"


def hamilton(model: Model) -> Equations:
    """The canonical form: states (q, p); unknowns z = q̇, or z = (q̇, q̈, λ) in two stages
    for a constrained system (2.136) or outputs that use q̈."""
    terms = _regular_terms(model)
    if OUTPUT in model.outputs:
        raise ModelError(
            model.spec.outputs[OUTPUT].location,
            f"output '{OUTPUT}' clashes with the Hamiltonian the hamilton form adds",
            "rename the output",
        )
    coords = model.coordinates
    speeds = [c.speed for c in coords]
    momenta = [c.momentum for c in coords]
    at_rest = dict.fromkeys(speeds, sympy.Integer(0))
    forcing = [p - sympy.expand(pl.xreplace(at_rest)) for p, pl in zip(momenta, terms.momenta)]
    quasi = {
        v.symbol: sympy.Add(*(a * s for a, s in zip(v.row, speeds)))
        for v in model.constraints.quasi
    }
    outputs = model_outputs(model, momenta, terms.energy, quasi)
    h = sympy.Add(*(p * s for p, s in zip(momenta, speeds))) - lagrangian_of_time(model)
    momentum_rates = _momentum_rates(model)
    fields = {
        **common_fields(model, "hamilton"),
        "speeds": tuple(momenta),
        "speed_names": tuple(f"p_{c.name}" for c in coords),
        "state_idents": tuple(c.ident for c in coords) + tuple(f"p_{c.ident}" for c in coords),
        "kinematics": (),
        "initial_state": tuple(c.q for c in coords) + tuple(terms.momenta),
    }
    if not model.constrained and accelerations_needed(model) is None:
        return Equations(
            **fields,
            accelerations=tuple(speeds),
            mass=terms.mass,
            forcing=sympy.Matrix(forcing),
            outputs={**outputs, OUTPUT: h},
            rates=tuple(speeds) + tuple(momentum_rates),
        )
    # two stages: the Lagrange (or multiplier) system at the q̇ of the first solve
    second = multipliers(model, terms) if model.constrained else euler_lagrange(model, terms)
    n = len(coords)
    mass = dict(terms.mass)
    mass.update({(n + i, n + j): entry for (i, j), entry in second.mass.items()})
    explicit = model.explicit_inputs
    for con in model.constraints.constraints:  # −Aᵀλ of (2.136)
        for j, a in enumerate(con.row):
            momentum_rates[j] -= a.xreplace(explicit) * con.multiplier
    return Equations(
        **fields,
        accelerations=tuple(speeds) + second.accelerations,
        multipliers=second.multipliers,
        multiplier_names=second.multiplier_names,
        mass=mass,
        forcing=sympy.Matrix(forcing + list(second.forcing)),
        # the multiplier form's outputs (λ, k = −Aᵀλ, residuals), with p kept as the states
        outputs={**{k: outputs.get(k, v) for k, v in second.outputs.items()}, OUTPUT: h},
        substitutions=second.substitutions,
        rates=tuple(speeds) + tuple(momentum_rates),
        first_block=n,
    )


def hamiltonian(model: Model) -> sympy.Expr:
    """H(q, p, t) of (2.129) (see legendre). Polygenic forces Q and constraints are not part
    of H; with them ṗ = −∂H/∂q + Q − Aᵀλ (2.136)."""
    return legendre(model, _regular_terms(model))[0]


def legendre(
    model: Model, terms: LagrangeTerms
) -> tuple[sympy.Expr, dict[sympy.Symbol, sympy.Expr]]:
    """H = pᵀq̇ − L (2.128) and the map q̇(q, p, t) = M⁻¹(p − b) of (2.127), solved
    symbolically from the M and p of `terms`, for at most SYMBOLIC_LIMIT coordinates.
    Constraints are not applied: this is the Legendre transform of L itself."""
    n = len(model.coordinates)
    if n > SYMBOLIC_LIMIT:
        raise ModelError(
            model.spec.location,
            f"H(q, p) is built symbolically for at most {SYMBOLIC_LIMIT} coordinates; "
            f"{model.name} has {n}",
            "use the emitted hamilton form, which solves M q̇ = p − b numerically",
        )
    speeds = [c.speed for c in model.coordinates]
    momenta = sympy.Matrix([c.momentum for c in model.coordinates])
    mass = sympy.zeros(n, n)
    for (i, j), entry in terms.mass.items():  # factored: M comes expanded from the engine
        mass[i, j] = sympy.factor(entry)
    at_rest = dict.fromkeys(speeds, sympy.Integer(0))
    offset = sympy.Matrix([sympy.factor(p.xreplace(at_rest)) for p in terms.momenta])
    solved = mass.LUsolve(momenta - offset).applyfunc(lambda e: sympy.factor(trig_reduce(e)))
    velocity = dict(zip(speeds, solved))
    h = (momenta.T * solved)[0, 0] - lagrangian_of_time(model).xreplace(velocity)
    return sympy.simplify(h), velocity


def accelerations_needed(model: Model) -> tuple[str, Location | None] | None:
    """The first output (with its location) that uses q̈: a reaction of an explicit input
    (2.102) or a user output naming q_ddot; None if there is none."""
    for inp in model.spec.inputs:
        if inp.reaction:
            return inp.reaction, inp.location
    accels = {c.accel for c in model.coordinates}
    for name, expr in model.outputs.items():
        if expr.free_symbols & accels:
            return name, model.spec.outputs[name].location
    return None


def _regular_terms(model: Model) -> LagrangeTerms:
    """M, p and E, refusing a Lagrangian that violates (2.117)."""
    try:
        return lagrange_terms(model)
    except ModelError as exc:
        raise ModelError(
            exc.location,
            f"{exc.message}: the Lagrangian is degenerate, det ∂²L/∂q̇² = 0 violates the "
            "regularity condition (2.117), so p = ∂L/∂q̇ cannot be solved for q̇",
            exc.hint,
        ) from None


def lagrangian_of_time(model: Model) -> sympy.Expr:
    """L with the explicit inputs u(t), u̇(t) written out as functions of t."""
    return model.lagrangian.xreplace(model.explicit_inputs)


def _momentum_rates(model: Model) -> list[sympy.Expr]:
    """ṗ = ∂L/∂q + Q (2.130), (2.132), (2.50), grouped by monomials in the speeds. ∂L/∂q is
    differentiated from Model.lagrangian, the T of bodies on frames included (the projection
    route gives M, F and p, not ∂T/∂q); M, p and E come from lagrange_terms, by projection."""
    coords = model.coordinates
    lagrangian = to_engine(lagrangian_of_time(model))
    speed_set = {to_engine(c.speed) for c in coords}
    dl_dq = gradient(lagrangian, [to_engine(c.q) for c in coords])
    return [
        to_sympy(collect_monomials(d, speed_set)) + q.xreplace(model.explicit_inputs)
        for d, q in zip(dl_dq, model.forces)
    ]
