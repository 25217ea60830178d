"""The symbolic and modal checks: `checks.accelerations` and `checks.modes`."""

from __future__ import annotations

from typing import Any

import numpy as np
import sympy

from eomgen.check.context import Context
from eomgen.check.evaluate import evaluate
from eomgen.check.results import Result, short
from eomgen.equations import Equations
from eomgen.errors import SpecError
from eomgen.spec.expressions import Scope, parse_expression


def accelerations(ctx: Context) -> list[Result]:
    """`checks.accelerations`: each q̈ against its expected expression, symbolically."""
    expected = ctx.system.spec.checks.accelerations
    if not expected or ctx.eqs.rates:  # with rates, z is not ṡ (hamilton: z = q̇)
        return []
    eqs, model = ctx.eqs, ctx.system.model
    solved = eqs.explicit_accelerations()
    results = []
    for key, src in expected.items():
        if key not in eqs.coordinate_names:
            raise SpecError(src.location, f"'{key}' in accelerations is not a coordinate")
        i = eqs.coordinate_names.index(key)
        want = parse_expression(src.text, src.location, model.output_scope())
        want = want.xreplace(model.explicit_inputs).xreplace(dict(zip(eqs.accelerations, solved)))
        difference = sympy.simplify(solved[i] - want)
        error = 0.0 if difference == 0 else _sampled_size(difference, eqs)
        note = "symbolically equal" if difference == 0 else f"differs by {difference}"
        results.append(Result(ctx.name(), f"{key}_ddot equals {src.text}", error, 0.0, note))
    return results


def modes(ctx: Context) -> list[Result]:
    """`checks.modes`: the oscillation frequencies of the rhs linearised at x = 0 (central
    differences) against the file's expression of the mode index."""
    modes = ctx.system.spec.checks.modes
    if modes is None:
        return []
    eqs = ctx.eqs
    p = np.asarray(eqs.parameter_defaults)
    h = 1e-5  # central differences: truncation ~h**2 relative, rounding ~1e-16/h
    x = np.vstack([np.eye(eqs.nx) * h, -np.eye(eqs.nx) * h])
    f = np.asarray(
        ctx.module.rhs(
            0.0, x, p, np.zeros((2 * eqs.nx, len(eqs.channels))) if eqs.channels else None
        )
    )
    jacobian = ((f[: eqs.nx] - f[eqs.nx :]) / (2 * h)).T
    eig = np.linalg.eigvals(jacobian)
    found = np.sort(np.abs(eig.imag[eig.imag > 0]))
    index = sympy.Symbol(modes.index)
    names = {k: v for k, v in ctx.parameter_scope.names.items() if k != "t"}
    states = {name.partition("[")[0] for name in eqs.state_names}
    if modes.index in {*ctx.parameter_scope.names, *ctx.parameter_scope.families, *states}:
        raise SpecError(
            modes.location,
            f"the mode index '{modes.index}' is already a name of the system",
            "name the index after nothing else, e.g. j",
        )
    where = modes.frequency.location
    expr = parse_expression(modes.frequency.text, where, Scope({**names, modes.index: index}))
    if eqs.t in expr.free_symbols:  # a name of checks.let that uses t
        raise SpecError(
            where,
            "modes.frequency uses t: the modal frequencies are constants",
            f"write them with the parameters and the mode index '{modes.index}' only",
        )
    values: dict[sympy.Symbol, Any] = dict(zip(eqs.parameters, p))
    values[index] = np.arange(1, eqs.nq + 1, dtype=float)
    want = np.sort(evaluate([expr], values, eqs.nq)[:, 0])
    if len(found) != len(want):
        return [
            Result(
                ctx.name(),
                "modal frequencies",
                np.inf,
                modes.tol,
                f"found {len(found)} oscillatory modes, expected {len(want)}",
            )
        ]
    error = float(np.max(np.abs(found - want) / want))
    return [
        Result(
            ctx.name(),
            f"{eqs.nq} modal frequencies = {short(modes.frequency.text)} (relative)",
            error,
            modes.tol,
        )
    ]


def _sampled_size(expr: sympy.Expr, eqs: Equations) -> float:
    rng = np.random.default_rng(1)
    symbols = sorted(expr.free_symbols, key=lambda s: s.name)
    values: dict[sympy.Symbol, Any] = {s: rng.uniform(0.2, 0.9, size=8) for s in symbols}
    values.update(zip(eqs.parameters, eqs.parameter_defaults))
    return float(np.max(np.abs(evaluate([expr], values, 8))))
