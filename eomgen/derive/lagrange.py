"""Euler–Lagrange equations (2.40) with reactions and polygenic forces (2.45), (2.49)–(2.50).

    d/dt(∂L/∂q̇) − ∂L/∂q = Q    ⇒    M(q,t) q̈ = F(q,q̇,t,u)

with M = ∂²L/∂q̇∂q̇ (the Hessian of L in the speeds) and
F = ∂L/∂q − (∂p/∂q) q̇ − ∂p/∂t + Q, where p = ∂L/∂q̇ (2.91) and the total time
derivative is written out over plain symbols. F is then expanded and grouped by
its monomials in the speeds, which lets the velocity terms of ∂L/∂q and of
(∂p/∂q) q̇ cancel before CSE. The energy function
E = q̇·∂L/∂q̇ − L (2.87) is always an output.
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from dataclasses import dataclass
from typing import Any, overload

import symengine
import sympy

from eomgen.derive.engine import (
    EngineExpr,
    Rebuilder,
    collect_monomials,
    free_symbols,
    gradient,
    pythagoras,
    shared_xreplace,
    to_engine,
    to_sympy,
    zero,
)
from eomgen.derive.projection import BodyTerms, body_terms
from eomgen.derive.regularity import check_mass_matrix
from eomgen.equations import Equations
from eomgen.errors import ModelError
from eomgen.model import Model


class Converted(Sequence[sympy.Expr]):
    """SymEngine expressions converted to SymPy on first use, each once: the momenta, which
    most forms and outputs never read (converting those of the N = 32 pendulum took a tenth
    of its derivation)."""

    def __init__(self, exprs: Sequence[EngineExpr], convert: Callable[[EngineExpr], sympy.Expr]):
        self._exprs = list(exprs)
        self._convert = convert
        self._done: dict[int, sympy.Expr] = {}

    @overload
    def __getitem__(self, index: int) -> sympy.Expr: ...
    @overload
    def __getitem__(self, index: slice) -> list[sympy.Expr]: ...
    def __getitem__(self, index: int | slice) -> sympy.Expr | list[sympy.Expr]:
        if isinstance(index, slice):
            return [self[i] for i in range(len(self))[index]]
        i = range(len(self._exprs))[index]  # IndexError past the end, as a list
        if i not in self._done:
            self._done[i] = self._convert(self._exprs[i])
        return self._done[i]

    def __len__(self) -> int:
        return len(self._exprs)


@dataclass(frozen=True)
class LagrangeTerms:
    """M, F, p and E of d/dt(∂L/∂q̇) − ∂L/∂q = Q, shared by every formulation."""

    mass: dict[tuple[int, int], sympy.Expr]
    forcing: list[sympy.Expr]
    momenta: Sequence[sympy.Expr]  # converted from SymEngine when read (Converted)
    energy: sympy.Expr
    # (M q̈)_i written out by the projection route (Equations.mass_times_unknowns), or None
    inertia: list[sympy.Expr] | None = None


def lagrange_terms(model: Model, projection: bool = True) -> LagrangeTerms:
    """M q̈ = F of (2.40), (2.50), with explicit inputs substituted; M is checked regular.

    The kinetic energy of bodies on frames (Model.frame_bodies) is not differentiated: its
    M, F and p come from the Newton–Euler projection (eomgen.derive.projection), and only the
    rest of L (hand-written terms, bodies in absolute form, the potential) goes through
    d/dt(∂L/∂q̇) − ∂L/∂q; the two add, M = M_bodies + M_rest, F = F_bodies + F_rest.
    `projection=False` differentiates the whole L instead (the reference the route is tested
    against)."""
    bodies = body_terms(model) if projection else None
    terms = _differentiated(model, model.lagrangian if bodies is None else model.base_lagrangian)
    if bodies is not None:
        speeds = [to_engine(c.speed) for c in model.coordinates]
        terms = _plus(terms, bodies, speeds, [to_engine(c.accel) for c in model.coordinates])
    # M and F are tidied already (expanded and grouped, collect_monomials): rebuilt as they are,
    # shared subtrees once, without SymPy's flattening; p and E, which the outputs use, are
    # not, and SymPy's flattening shortens them (q̇·p − L cancels) unless the projection built
    # them
    convert = Rebuilder({})
    outputs_convert: Callable[[EngineExpr], sympy.Expr] = to_sympy if bodies is None else convert
    accelerations = [to_engine(c.accel) for c in model.coordinates]
    inertia_rows = None if terms.inertia is None else (terms.inertia, accelerations)
    check_mass_matrix(model, terms.mass, mass_times=inertia_rows)
    mass = {cell: convert(e) for cell, e in terms.mass.items()}
    f = [
        (convert(fi) + q).xreplace(model.explicit_inputs)
        for fi, q in zip(terms.forcing, model.forces)
    ]
    inertia = None
    if terms.inertia is not None:
        inertia = [convert(a).xreplace(model.explicit_inputs) for a in terms.inertia]
    momenta = Converted(terms.momenta, outputs_convert)
    return LagrangeTerms(mass, f, momenta, outputs_convert(terms.energy), inertia)


def _plus(
    terms: _EngineTerms, bodies: BodyTerms, us: list[EngineExpr], zs: list[EngineExpr]
) -> _EngineTerms:
    """The terms of the rest of L plus the bodies' (p_b and E_b = q̇·p_b − T_b). A sum small
    enough (TIDY_LIMIT operations) is expanded and grouped by its monomials in the speeds,
    as the differentiated terms are; a larger one is kept as the projection builds it."""
    speed_set = set(us)
    mass = dict(terms.mass)
    for cell, entry in bodies.mass.items():
        total = mass[cell] + entry if cell in mass else entry
        mass[cell] = pythagoras(collect_monomials(total, speed_set)) if _small(total) else total
    forcing = []
    for f, b in zip(terms.forcing, bodies.forcing):
        total = f + b
        forcing.append(collect_monomials(total, speed_set) if _small(total) else total)
    energy = symengine.Add(terms.energy, *(u * p for u, p in zip(us, bodies.momenta)))
    inertia = list(bodies.inertia)
    for (i, k), entry in terms.mass.items():  # the rest's M q̈, entry by entry
        inertia[i] = inertia[i] + entry * zs[k]
    return _EngineTerms(
        {cell: e for cell, e in mass.items() if e != 0},
        forcing,
        [p + b for p, b in zip(terms.momenta, bodies.momenta)],
        energy - bodies.kinetic,
        inertia,
    )


TIDY_LIMIT = 300  # operations (as a tree) of a sum of the projection that is still tidied


def _small(expr: EngineExpr) -> bool:
    return int(symengine.count_ops(expr)) <= TIDY_LIMIT


@dataclass(frozen=True)
class _EngineTerms:
    mass: dict[tuple[int, int], EngineExpr]  # tidied: expanded, grouped, sin² reduced
    forcing: list[EngineExpr]  # without Q
    momenta: list[EngineExpr]
    energy: EngineExpr
    inertia: list[EngineExpr] | None = None  # M q̈ (the projection route only)


def _differentiated(model: Model, lagrangian_in: sympy.Expr) -> _EngineTerms:
    """M, F − Q, p and E of d/dt(∂L/∂q̇) − ∂L/∂q for one Lagrangian, in SymEngine."""
    coords = model.coordinates
    qs = [to_engine(c.q) for c in coords]
    us = [to_engine(c.speed) for c in coords]
    t = to_engine(model.t)
    explicit = {to_engine(k): to_engine(v) for k, v in model.explicit_inputs.items()}
    lagrangian = to_engine(lagrangian_in)
    lagrangian = lagrangian.xreplace(explicit) if explicit else lagrangian
    momenta = gradient(lagrangian, us)
    dl_dq = gradient(lagrangian, qs)
    position = {s: k for k, s in enumerate(us)}
    position.update({s: k for k, s in enumerate(qs)})
    speed_set = set(us)
    mass: dict[tuple[int, int], EngineExpr] = {}
    forcing: list[EngineExpr] = []
    for i, p_i in enumerate(momenta):
        present = free_symbols(p_i)
        speeds = sorted(j for j in (position[s] for s in present & speed_set) if j >= i)
        config = sorted(position[s] for s in present if s in position and s not in speed_set)
        for j, entry in zip(speeds, gradient(p_i, [us[j] for j in speeds])):
            if free_symbols(entry) & speed_set:
                raise ModelError(
                    model.spec.energy_location,
                    "the kinetic energy is not quadratic in the speeds: ∂²L/∂q̇² depends on a speed",
                    "eomgen needs M(q, t) independent of the speeds; check the powers of the *_dot terms",
                )
            if entry != 0:
                value = pythagoras(collect_monomials(entry, speed_set))
                mass[(i, j)] = mass[(j, i)] = value  # M is symmetric
        f_i = dl_dq[i] - p_i.diff(t)
        for j, d in zip(config, gradient(p_i, [qs[j] for j in config])):
            f_i = f_i - d * us[j]
        forcing.append(collect_monomials(f_i, speed_set))
    energy = sum((u * p for u, p in zip(us, momenta)), zero()) - lagrangian
    return _EngineTerms(mass, forcing, momenta, energy)


def euler_lagrange(model: Model, terms: LagrangeTerms | None = None) -> Equations:
    """Derive M q̈ = F for an unconstrained system (2.40) with generalized forces Q (2.50);
    `terms` are lagrange_terms(model) when the caller has them already."""
    if model.constrained:
        raise ModelError(
            model.spec.constraints[0].location,
            f"{model.name} has constraints: the plain Euler–Lagrange form would ignore them",
            "derive it with --form multipliers, minimal or quasi",
        )
    terms = terms or lagrange_terms(model)
    coords = model.coordinates
    quasi = {
        v.symbol: sympy.Add(*(a * c.speed for a, c in zip(v.row, coords)))
        for v in model.constraints.quasi
    }
    return Equations(
        **common_fields(model, "lagrange"),
        speeds=tuple(c.speed for c in coords),
        accelerations=tuple(c.accel for c in coords),
        speed_names=tuple(speed_name(c.name) for c in coords),
        state_idents=tuple(c.ident for c in coords) + tuple(f"{c.ident}_dot" for c in coords),
        kinematics=tuple(c.speed for c in coords),
        mass=terms.mass,
        forcing=sympy.Matrix(terms.forcing),
        outputs=model_outputs(model, terms.momenta, terms.energy, quasi),
        initial_state=tuple(c.q for c in coords) + tuple(c.speed for c in coords),
        mass_times_unknowns=tuple(terms.inertia or ()),
    )


def speed_name(coordinate: str) -> str:
    """`theta` → `theta_dot`, `q[3]` → `q_dot[3]`."""
    base, bracket, index = coordinate.partition("[")
    return f"{base}_dot{bracket}{index}"


def common_fields(model: Model, form: str) -> dict[str, Any]:
    """The Equations fields every formulation fills the same way."""
    return {
        "name": model.name,
        "form": form,
        "source_path": model.spec.path,
        "source_hash": model.spec.text_hash,
        "settings": tuple(sorted(model.overrides.items())),
        "t": model.t,
        "coordinates": tuple(c.q for c in model.coordinates),
        "coordinate_names": tuple(c.name for c in model.coordinates),
        "parameters": tuple(p.symbol for p in model.parameters),
        "parameter_defaults": tuple(p.default for p in model.parameters),
        "parameter_notes": tuple((p.units, p.description) for p in model.parameters),
        "channels": model.channels,
    }


def model_outputs(
    model: Model,
    momenta: Sequence[sympy.Expr],
    energy: sympy.Expr,
    substitutions: dict[sympy.Symbol, sympy.Expr],
) -> dict[str, sympy.Expr]:
    """Energy (2.87), the user's outputs and the driving force of each explicit input (2.102),
    after replacing momenta, energy and `substitutions` (e.g. dependent speeds) in them; only
    the momenta the outputs name are read."""
    named = set().union(*(e.free_symbols for e in model.outputs.values()))
    derived: dict[sympy.Symbol, sympy.Expr] = {
        c.momentum: momenta[i] for i, c in enumerate(model.coordinates) if c.momentum in named
    }
    derived[model.energy] = energy
    seen: dict[sympy.Basic, sympy.Basic | None] = {}  # shared subtrees are replaced once
    derived = {k: shared_xreplace(v, substitutions, seen) for k, v in derived.items()}
    derived.update(substitutions)
    outputs: dict[str, sympy.Expr] = {"energy": shared_xreplace(energy, substitutions, seen)}
    for name, expr in model.outputs.items():
        outputs[name] = shared_xreplace(
            expr.xreplace(derived).xreplace(model.explicit_inputs), substitutions, seen
        )
    for name, input_name in model.reactions.items():
        outputs[name] = _input_reaction(model, sympy.Symbol(input_name)).xreplace(substitutions)
    return outputs


def _input_reaction(model: Model, u: sympy.Symbol) -> sympy.Expr:
    """k_u = d/dt(∂L/∂u̇) − ∂L/∂u: the force that must act to drive input u(t), as in (2.102)."""
    u_dot = sympy.Symbol(f"{u.name}_dot")
    lagrangian = model.lagrangian
    momentum = sympy.diff(lagrangian, u_dot).xreplace(model.explicit_inputs)
    total = sympy.diff(momentum, model.t)
    for c in model.coordinates:
        total += sympy.diff(momentum, c.q) * c.speed + sympy.diff(momentum, c.speed) * c.accel
    return sympy.expand(total - sympy.diff(lagrangian, u).xreplace(model.explicit_inputs))
