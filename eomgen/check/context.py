"""The emitted modules of one system and the names its checks may use: the shared state of
every check (eomgen.check.runner.Checker builds on it)."""

from __future__ import annotations

import math
from pathlib import Path
from types import ModuleType
from typing import Any

import numpy as np
import sympy

from eomgen.check.evaluate import constant, evaluate
from eomgen.check.modules import load_module
from eomgen.compiled import CompiledModel, Shape
from eomgen.emit.files import write_atomically
from eomgen.emit.render import DEFAULT_TARGETS, generated_files
from eomgen.equations import Equations
from eomgen.errors import InternalError, Location, SpecError
from eomgen.spec.expressions import Scope, parse_expression
from eomgen.spec.schema import Source
from eomgen.system import System


class Context:
    """The emitted C and NumPy code of one Equations, and the scopes of its check expressions:
    `scope` for quantities along a run, `parameter_scope` for values fixed before a run."""

    def __init__(self, system: System, eqs: Equations, folder: Path, numpy: bool = True) -> None:
        """Emit into `folder` and load the code: the C always, the NumPy module unless
        `numpy` is False (a simulation needs only the C)."""
        self.system, self.eqs = system, eqs
        write_atomically(generated_files(eqs, folder, DEFAULT_TARGETS if numpy else ("c",)))
        emitted = folder / eqs.name / f"{eqs.name}.py"
        self._module = load_module(emitted) if numpy else None
        self.native = CompiledModel(folder / eqs.name / f"{eqs.name}.h", Shape.of(eqs))
        self.output_symbols = {name: sympy.Symbol(name) for name in eqs.outputs}
        base = system.model.output_scope()
        names = {**base.names, **self.output_symbols}
        if "energy" in self.output_symbols:  # every form but first_order has E (2.87)
            names["energy"] = self.output_symbols["energy"]
        self.scope = Scope(names, base.families)
        self.parameter_scope = Scope(
            {p.name: p for p in eqs.parameters}
            | {"t": eqs.t}
            | {k: sympy.Integer(v) for k, v in system.model.sizes.items()}
        )
        fixed = set(eqs.parameters) | {eqs.t}
        for name, src in system.spec.checks.let.items():  # named helpers, each may use the earlier
            if name in names:
                raise SpecError(
                    src.location,
                    f"'{name}' in checks.let clashes with another name",
                    "give the helper a name that is not a coordinate, parameter or output",
                )
            names[name] = parse_expression(src.text, src.location, self.scope)
            self.scope = Scope(names, base.families)
            if names[name].free_symbols <= fixed:  # also usable in initial values
                self.parameter_scope = Scope({**self.parameter_scope.names, name: names[name]})

    @property
    def module(self) -> ModuleType:
        """The emitted NumPy module (the checks compare the C with it)."""
        if self._module is None:
            raise InternalError(f"{self.eqs.name}: this context emitted no NumPy module")
        return self._module

    def name(self) -> str:
        return self.eqs.name

    def parse(self, src: Source) -> sympy.Expr:
        """A quantity along a run, in this form's states, unknowns, channels and outputs."""
        expr = parse_expression(src.text, src.location, self.scope)
        return expr.xreplace(self.system.model.explicit_inputs).xreplace(self.eqs.substitutions)

    def sample_values(self, traj: Any) -> dict[sympy.Symbol, Any]:
        """Every symbol a quantity may use, as arrays over the samples of `traj`."""
        eqs = self.eqs
        values: dict[sympy.Symbol, Any] = {eqs.t: traj.t}
        values.update(zip(eqs.parameters, traj.parameters))
        values.update((s, traj.x[:, i]) for i, s in enumerate(eqs.states))
        values.update((s, traj.z[:, i]) for i, s in enumerate(eqs.unknowns))
        values.update((s, traj.u[:, i]) for i, s in enumerate(eqs.channels))
        values.update((self.output_symbols[n], traj.y[:, i]) for i, n in enumerate(eqs.outputs))
        return values

    def values(
        self, location: Any, exprs: list[sympy.Expr], arrays: dict[sympy.Symbol, Any], samples: int
    ) -> np.ndarray:
        try:
            return evaluate(exprs, arrays, samples)
        except KeyError as exc:
            raise SpecError(
                location,
                f"check uses {exc.args[0]}, which has no value in a run",
                "add an output for it (momenta p_q, for example, are not sampled)",
            ) from None


def fixed_value(
    expr: sympy.Expr, values: dict[sympy.Symbol, float], location: Location | None, what: str
) -> float:
    """A value fixed before a run (a run parameter, an initial value, a constant input): only
    numbers and parameters, and finite once the run's parameters are put in."""
    if expr.free_symbols - set(values):
        raise SpecError(
            location,
            f"{what} may use only numbers and parameters",
            "states and t have no value before the run starts",
        )
    try:
        value = constant(expr, values)
    except TypeError:  # a complex number
        value = math.nan
    if not math.isfinite(value):
        raise SpecError(
            location,
            f"{what} is {value} with the run's parameters",
            "a function is taken outside its domain (sqrt or log of a negative number, a "
            "division by zero): change the value or the run's parameters",
        )
    return value
