"""The minimal (embedded) form: dependent speeds eliminated through the constraints.

Partition q̇ into independent speeds s and dependent speeds q̇_d. The constraints
A q̇ + b = 0 give q̇_d = −A_d⁻¹(A_i s + b), so q̇ = B(q) s + c(q, t) and
q̈ = B ṡ + β with β = Σ_j ∂(Bs + c)/∂q_j q̇_j + ∂(Bs + c)/∂t. Projecting
M q̈ − F = −Aᵀλ onto the null space B of A (Aᵀλ has no component there) gives

    (Bᵀ M B) ṡ = Bᵀ (F − M β)

with no multipliers and no drift of the velocity constraints. The reactions are
recovered from the dependent rows: λ = −A_d⁻ᵀ (M q̈ − F)_d.

A_d⁻¹ is formed from the block lower triangular form P A_d Q of its pattern
(eomgen.derive.inverse): only the diagonal blocks A_kk are inverted, the rest by forward
substitution. Where det A_kk varies with q or t (a closed loop, a rolling contact),
A_kk⁻¹ = adj(A_kk)·w_k with a symbol w_k for 1/det A_kk: B and β stay polynomial in the w's
(a later block's w_k multiplies an earlier one's), ∂w_k/∂x = −w_k² ∂det A_kk/∂x since no
det A_kk contains a w, and each det A_kk is put back at the end.

Dependent speeds, unless the file names the independent ones, are chosen by a
stated rule: the earliest set (in declaration order) of m speeds whose
constraint columns have a non-zero constant determinant; if there is none, the
set whose determinant is largest in magnitude at generic states.
"""

from __future__ import annotations

from collections.abc import Mapping
from itertools import combinations

import numpy as np
import sympy

from eomgen.derive.cost import operations_after_cse
from eomgen.derive.engine import shared_xreplace, tidy
from eomgen.derive.inverse import inverse, inverse_over_determinants
from eomgen.derive.lagrange import common_fields, lagrange_terms, model_outputs, speed_name
from eomgen.derive.trig import reduce_in, trig_reduce
from eomgen.equations import Equations
from eomgen.errors import ModelError, SpecError
from eomgen.model import Model

MAX_SUBSETS = 500


def minimal(model: Model) -> Equations:
    cons = model.constraints.constraints
    if not cons:
        raise ModelError(
            model.spec.location,
            f"{model.name} has no constraints to eliminate",
            "use the default form (lagrange) for an unconstrained system",
        )
    coords = model.coordinates
    n = len(coords)
    speeds = [c.speed for c in coords]
    explicit = model.explicit_inputs
    a = sympy.Matrix([[entry.xreplace(explicit) for entry in con.row] for con in cons])
    b = sympy.Matrix([con.offset.xreplace(explicit) for con in cons])
    if quasi_independent(model):
        s, qdot, speed_names, accels = _quasi_speeds(model)
        dependent = list(range(n))  # every q̇ is a combination of the independent quasi-velocities
        a_d_inv = None
        reciprocals: dict[sympy.Symbol, sympy.Expr] = {}
    else:
        dependent = _dependent_columns(model, a)
        independent = [j for j in range(n) if j not in dependent]
        varying = {c.q for c in coords} | {model.t}
        a_d_inv, reciprocals = inverse_over_determinants(a[:, dependent], varying)
        s = sympy.Matrix([speeds[j] for j in independent])
        solved = (-a_d_inv * (a[:, independent] * s + b)).applyfunc(lambda e: reduce_in(e, s))
        qdot = list(speeds)
        for k, j in enumerate(dependent):
            qdot[j] = solved[k]
        speed_names = [speed_name(coords[j].name) for j in independent]
        accels = [coords[j].accel for j in independent]
    basis, bias = embedded_rates(model, qdot, list(s), reciprocals)
    back = {w: 1 / det for w, det in reciprocals.items()}  # w stood for 1/D: D goes back in
    seen: dict[sympy.Basic, sympy.Basic] = {}

    def put_back(expr: sympy.Expr) -> sympy.Expr:
        return shared_xreplace(expr, back, seen) if back else expr

    terms = lagrange_terms(model)
    mass = sympy.zeros(n, n)
    for cell, entry in terms.mass.items():
        mass[cell] = entry
    speed_sub = {speeds[j]: qdot[j] for j in dependent if speeds[j] != qdot[j]}
    forcing = sympy.Matrix(terms.forcing).xreplace(speed_sub)
    reduced_mass = basis.T * mass * basis
    reduced_forcing = basis.T * (forcing - mass * bias)
    free = set(s)
    cells = [(i, j) for i in range(len(s)) for j in range(len(s))]
    raw = [reduced_mass[cell] for cell in cells] + list(reduced_forcing)
    # With w for 1/D the reduction cannot use w·D = 1: on the four-bar it made M, F and the
    # outputs about ten times costlier after CSE (docs/formulations.md), so they stay as formed.
    reduced = raw if reciprocals else [reduce_in(tidy(e, free), free) for e in raw]
    mass_cells = {cell: e for cell, e in zip(cells, reduced) if e != 0}
    forcing_cells = reduced[len(cells) :]
    qddot = basis * sympy.Matrix(accels) + bias
    residual = mass * qddot - forcing
    lam = _reactions(a, residual, a_d_inv, dependent)
    substitutions: dict[sympy.Symbol, sympy.Expr] = dict(speed_sub)
    substitutions.update(
        {coords[j].accel: qddot[j] for j in dependent if coords[j].accel not in accels}
    )
    substitutions.update(
        {
            v.symbol: sympy.Add(*(r * q for r, q in zip(v.row, qdot)))
            for v in model.constraints.quasi
        }
    )
    substitutions.update({con.multiplier: lam[i] for i, con in enumerate(cons)})
    outputs = model_outputs(model, terms.momenta, terms.energy, substitutions)
    for i, con in enumerate(cons):
        outputs[con.multiplier.name] = lam[i]
        # A q̇ + b with q̇ = B s + c: zero by construction, kept so every form has the outputs
        residual = sum((a[i, j] * qdot[j] for j in range(n)), b[i, 0])
        outputs[f"residual_{con.name}"] = reduce_in(put_back(residual), s)
        if con.position is not None:
            outputs[f"position_{con.name}"] = con.position.xreplace(explicit)
    if not reciprocals:
        outputs = shorter_outputs(outputs, free | set(accels))
    return Equations(
        **common_fields(model, "minimal"),
        speeds=tuple(s),
        accelerations=tuple(accels),
        speed_names=tuple(speed_names),
        state_idents=tuple(c.ident for c in coords)
        + tuple(name.replace("[", "_").rstrip("]") for name in speed_names),
        kinematics=tuple(put_back(tidy(e, free)) for e in qdot),
        mass={cell: put_back(entry) for cell, entry in mass_cells.items()},
        forcing=sympy.Matrix([put_back(e) for e in forcing_cells]),
        outputs={name: put_back(expr) for name, expr in outputs.items()},
        initial_state=tuple(c.q for c in coords) + tuple(_speed_values(model, s)),
        substitutions={sym: put_back(expr) for sym, expr in substitutions.items()},
    )


def shorter_outputs(
    outputs: dict[str, sympy.Expr], variables: set[sympy.Symbol]
) -> dict[str, sympy.Expr]:
    """The outputs with sin² + cos² = 1 applied per monomial in `variables` (reduce_in), if
    that makes them cheaper to evaluate after one CSE. The dependent speeds substituted
    into an output leave sin²θ + cos²θ factors (the sleigh's energy becomes
    m u²/2 + (J + m l²) ω²/2, as in (2.215)); but the reduction can also break up
    subexpressions that CSE would share (the ball on the turntable), so both are counted."""
    reduced = {name: reduce_in(expr, variables) for name, expr in outputs.items()}

    cheaper = operations_after_cse(list(reduced.values())) < operations_after_cse(
        list(outputs.values())
    )  # the emitters' own count (eomgen.derive.cost)
    return reduced if cheaper else outputs


def embedded_rates(
    model: Model,
    qdot: list[sympy.Expr],
    s: list[sympy.Symbol],
    reciprocals: Mapping[sympy.Symbol, sympy.Expr] | None = None,
) -> tuple[sympy.Matrix, sympy.Matrix]:
    """B and β of q̈ = B ṡ + β for q̇ = q̇(q, s, t): B = ∂q̇/∂s and β = ∂q̇/∂t + (∂q̇/∂q) q̇.
    Each symbol w of `reciprocals` {w: D} in q̇ stands for 1/D(q, t), with D free of every
    w, and is differentiated by the chain rule: d/dx = ∂/∂x + Σ_w (∂/∂w)(−w² ∂D/∂x)."""
    qdot_m = sympy.Matrix(qdot)
    through = dict(reciprocals or {})

    def partial(x: sympy.Symbol) -> sympy.Matrix:
        result = qdot_m.diff(x)
        for w, det in through.items():
            rate = det.diff(x)
            if rate != 0:
                result += qdot_m.diff(w) * (-(w**2) * rate)
        return result

    bias = partial(model.t) + sum(
        (partial(c.q) * qd for c, qd in zip(model.coordinates, qdot)),
        sympy.zeros(len(qdot), 1),
    )
    return qdot_m.jacobian(s), bias


def _quasi_speeds(
    model: Model,
) -> tuple[sympy.Matrix, list[sympy.Expr], list[str], list[sympy.Symbol]]:
    """Independent speeds that are the free quasi-velocities: q̇ = α⁻ᵀ v with v_constrained = 0."""
    quasi = model.constraints.quasi
    constrained = {c.quasi for c in model.constraints.constraints}
    chosen = [src.text for src in model.spec.independent_speeds]
    free = [w.name for w in quasi if w.name not in constrained]
    if sorted(chosen) != sorted(free) or any(
        c.kind != "quasi" for c in model.constraints.constraints
    ):
        raise SpecError(
            model.spec.independent_speeds[0].location,
            "independent quasi-velocities must be exactly the unconstrained ones",
            f"here: {', '.join(free)}, with every constraint a zero quasi-velocity",
        )
    alpha_t = sympy.Matrix([[e.xreplace(model.explicit_inputs) for e in w.row] for w in quasi])
    alpha_t_inv = inverse(alpha_t)
    order = [next(k for k, w in enumerate(quasi) if w.name == name) for name in chosen]
    s = sympy.Matrix([quasi[k].symbol for k in order])
    qdot = list(alpha_t_inv[:, order] * s)
    return s, qdot, chosen, [sympy.Symbol(f"{name}_dot") for name in chosen]


def _speed_values(model: Model, s: sympy.Matrix) -> list[sympy.Expr]:
    """The independent speeds as expressions of q and q̇ (for initial conditions)."""
    rows = {
        w.symbol: sympy.Add(*(r * c.speed for r, c in zip(w.row, model.coordinates)))
        for w in model.constraints.quasi
    }
    return [rows.get(sym, sym) for sym in s]


def _reactions(
    a: sympy.Matrix, residual: sympy.Matrix, a_d_inv: sympy.Matrix | None, dependent: list[int]
) -> sympy.Matrix:
    """λ from M q̈ − F = −Aᵀλ: from the dependent rows, λ = −A_d⁻ᵀ (M q̈ − F)_d; when every
    speed is dependent (quasi-velocity speeds), the least-squares λ = −(A Aᵀ)⁻¹ A (M q̈ − F),
    exact because the residual lies in the range of Aᵀ."""
    if a_d_inv is not None:
        return -(a_d_inv.T * sympy.Matrix([residual[j] for j in dependent]))
    gram = (a * a.T).applyfunc(trig_reduce)
    return -(inverse(gram) * a * residual)


def dependent_speeds(model: Model) -> list[int]:
    """The indices of the speeds the minimal form eliminates (the rule of the module
    docstring); none for an unconstrained system, or one whose independent speeds are
    quasi-velocities (every q̇ is then a combination of them)."""
    cons = model.constraints.constraints
    if not cons or quasi_independent(model):
        return []
    explicit = model.explicit_inputs
    a = sympy.Matrix([[entry.xreplace(explicit) for entry in con.row] for con in cons])
    return _dependent_columns(model, a)


def quasi_independent(model: Model) -> bool:
    """Whether the file names quasi-velocities as the independent speeds."""
    quasi_names = {v.name for v in model.constraints.quasi}
    chosen = model.spec.independent_speeds
    return bool(chosen) and all(src.text in quasi_names for src in chosen)


def _dependent_columns(model: Model, a: sympy.Matrix) -> list[int]:
    """Which speeds the constraints determine (the rule in the module docstring)."""
    coords = model.coordinates
    names = [speed_name(c.name) for c in coords]
    m, n = a.shape
    if model.spec.independent_speeds:
        chosen = []
        for src in model.spec.independent_speeds:
            if src.text not in names:
                raise SpecError(
                    src.location,
                    f"'{src.text}' is not a speed of this system",
                    f"speeds: {', '.join(names)}",
                )
            chosen.append(names.index(src.text))
        if len(set(chosen)) != n - m:
            raise SpecError(
                model.spec.independent_speeds[0].location,
                f"give {n - m} independent speeds ({n} speeds less {m} constraints)",
            )
        dependent = [j for j in range(n) if j not in chosen]
        if _smallest_det(model, a[:, dependent]) == 0.0:
            raise SpecError(
                model.spec.independent_speeds[0].location,
                "the constraints cannot be solved for the remaining speeds",
                "choose independent speeds whose complement the constraints determine",
            )
        return dependent
    subsets = list(combinations(range(n), m))[:MAX_SUBSETS]
    for subset in subsets:
        samples = _det_samples(model, a[:, list(subset)])
        if abs(samples[0]) > 1e-12 and np.allclose(samples, samples[0], rtol=1e-12, atol=0.0):
            return list(subset)  # numerically constant and non-zero at every sample
    best = max(subsets, key=lambda sub: _smallest_det(model, a[:, list(sub)]))
    if _smallest_det(model, a[:, list(best)]) == 0.0:
        raise ModelError(
            model.spec.constraints[0].location, "no set of dependent speeds can be solved for"
        )
    return list(best)


def _det_samples(model: Model, block: sympy.Matrix) -> np.ndarray:
    """det(block) at four generic states (default parameters)."""
    rng = np.random.default_rng(5)
    values = {p.symbol: p.default for p in model.parameters}
    result = []
    for _ in range(4):
        state = {c.q: rng.uniform(0.2, 1.4) for c in model.coordinates}
        state[model.t] = rng.uniform(0.2, 0.9)
        numeric = np.array(block.xreplace({**state, **values}).evalf(), dtype=float)
        result.append(float(np.linalg.det(numeric)))
    return np.array(result)


def _smallest_det(model: Model, block: sympy.Matrix) -> float:
    """min |det| over a few generic states (default parameters)."""
    return float(np.min(np.abs(_det_samples(model, block))))
