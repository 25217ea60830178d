"""Refuse a singular mass matrix at derive time, with the coordinate that lacks inertia."""

from __future__ import annotations

from collections.abc import Mapping, Sequence

import numpy as np
import symengine
import sympy

from eomgen.derive.engine import EngineExpr, symbols_in, to_engine
from eomgen.errors import ModelError
from eomgen.model import Model

SAMPLE_SEEDS = (1, 2)


def check_mass_matrix(
    model: Model,
    mass: Mapping[tuple[int, int], sympy.Expr | EngineExpr],
    size: int | None = None,
    mass_times: tuple[Sequence[EngineExpr], Sequence[EngineExpr]] | None = None,
) -> None:
    """Evaluate M (size × size, default: one row per coordinate; entries in SymPy or SymEngine)
    at two generic states with the default parameters; raise if it is singular at both.

    `mass_times` = (rows, z): M z written out with the unknowns z as symbols, when a form has it
    more compactly than M (eomgen.derive.projection: a chain in joint angles shares its
    cosines there, and its M entries hold O(N) products each); M's columns are then the rows
    at z = e_j, all evaluated in one call (the 32-link chain: 0.2 s against 0.8 s for M)."""
    n = len(model.coordinates) if size is None else size
    cells = sorted(mass)
    rows = {i for i, _ in cells}
    zero_rows = [i for i in range(n) if i not in rows]
    where = model.spec.energy_location
    if zero_rows:
        name = model.coordinates[zero_rows[0]].name if size is None else f"row {zero_rows[0]}"
        raise ModelError(
            where,
            f"the mass matrix is singular: coordinate '{name}' has no kinetic energy",
            f"add a term in {name.partition('[')[0]}_dot to the kinetic energy, or drop '{name}'",
        )
    parameters = [to_engine(p.symbol) for p in model.parameters]
    if mass_times is None:
        exprs = [
            e if isinstance(e, symengine.Basic) else to_engine(e) for e in map(mass.get, cells)
        ]
        unknowns: list[EngineExpr] = []
    else:
        exprs, unknowns = list(mass_times[0]), list(mass_times[1])
    given = set(parameters) | set(unknowns)
    moving = sorted(symbols_in(exprs) - given, key=str) or [to_engine(model.t)]
    # evaluated twice at most: SymEngine's interpreter, not its LLVM compiler (0.7 s for the
    # 1024 entries of the N = 32 pendulum, against 0.05 s)
    evaluate = symengine.Lambdify(
        [*moving, *parameters, *unknowns], exprs, cse=True, backend="lambda"
    )
    defaults = [p.default for p in model.parameters]
    singular = True
    for seed in SAMPLE_SEEDS:
        rng = np.random.default_rng(seed)
        state = rng.uniform(0.2, 0.9, size=len(moving)).tolist() + defaults
        if mass_times is None:
            values = np.asarray(evaluate(state), dtype=float).ravel()
            dense = np.zeros((n, n))
            for (i, j), v in zip(cells, values):
                dense[i, j] = v
        else:  # column j of M is M e_j
            inputs = np.hstack([np.tile(state, (n, 1)), np.eye(n)])
            dense = np.asarray(evaluate(inputs), dtype=float).reshape(n, n).T
        diagonal = all(i == j for i, j in cells)
        regular = np.all(np.diag(dense) != 0) if diagonal else full_rank(dense)
        if np.all(np.isfinite(dense)) and regular:
            singular = False
            break
    if singular:
        raise ModelError(
            where,
            "the mass matrix ∂²L/∂q̇² is singular at generic states (with default parameters)",
            "some coordinates have no independent inertia; check the kinetic energy",
        )


def full_rank(mass: np.ndarray) -> bool:
    """Rank n, judged on D⁻¹ M D⁻¹ with D = sqrt|diag M|: a regular M of masses 1e9 and 1e-8
    (units, not physics) is not taken for singular, as the unscaled rank test would."""
    scale = np.sqrt(np.abs(np.diag(mass)))
    scale = np.where(scale > 0.0, scale, 1.0)
    scaled = mass / np.outer(scale, scale)
    return bool(np.linalg.matrix_rank(scaled) == len(mass))
