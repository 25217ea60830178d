"""Eigenvalues of the linearisation against one parameter, and where stability is lost.

The swept name is a parameter of the system, or a new symbol used in the --at expressions of
the operating point (e.g. theta0_dot in `--at theta_dot=theta0_dot`). Every point is checked to
be an equilibrium or steady motion. The stability boundary is where some Re λ becomes
positive; it is located between two steps by bisection, each real part held against its
own rounding error (significantly_unstable).
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass, replace

import numpy as np
import sympy

from eomgen.equations import Equations
from eomgen.errors import SpecError
from eomgen.linear.default import default_point
from eomgen.linear.linearize import Linearization
from eomgen.linear.point import OperatingPoint, linearize_point, operating_point, parameter_values
from eomgen.linear.spectrum import (
    eigenvalues,
    periodic_verdict,
    significantly_unstable,
    tolerance,
)
from eomgen.linear.steady import require_steady
from eomgen.system import System

BISECTIONS = 60


@dataclass(frozen=True)
class Sweep:
    name: str
    values: np.ndarray  # the swept values
    eigenvalues: np.ndarray  # shape (steps, nx), each row sorted
    tolerances: np.ndarray  # per step: real parts below count as zero
    unstable: np.ndarray  # bool per step: some Re λ > tolerance
    boundaries: tuple[float, ...]  # where `unstable` changes, refined by bisection
    points: tuple[OperatingPoint, ...]  # per step
    linearizations: tuple[Linearization, ...]  # per step; eigenvalues[k] are those of its A


class Sweeper:
    """The eigenvalues of one system's linearisation as a function of the swept value."""

    def __init__(
        self,
        system: System,
        eqs: Equations,
        name: str,
        at: Mapping[str, str],
        overrides: Mapping[str, float],
    ) -> None:
        self.system, self.eqs, self.name, self.at = system, eqs, name, dict(at)
        self.overrides = dict(overrides)
        self.is_parameter = name in {p.name for p in system.model.parameters}
        helper = system.spec.checks.let.get(name)
        if not self.is_parameter and helper is not None:  # it would hide the swept symbol
            raise SpecError(
                helper.location,
                f"--param {name}: '{name}' is a checks.let helper of {system.name}, so --at "
                f"expressions would read the helper, not the swept value",
                "sweep a name the file does not use, e.g. --param w --at u=w",
            )
        if not self.is_parameter and not at:
            raise SpecError(
                None,
                f"'{name}' is not a parameter of {system.name}",
                f"sweep a parameter, or use '{name}' in --at expressions, e.g. --at theta_dot={name}",
            )

    def point(self, value: float) -> OperatingPoint:
        settings = dict(self.overrides)
        extra: dict[str, sympy.Symbol] = {}
        if self.is_parameter:
            settings[self.name] = value
        values = parameter_values(self.system, settings)
        if not self.is_parameter:
            symbol = sympy.Symbol(self.name)
            extra[self.name] = symbol
            values = {**values, symbol: value}
        if self.at:
            point = operating_point(self.system, self.eqs, self.at, values, extra)
        else:
            point = default_point(self.system, self.eqs, settings)
            if not point.steady:
                raise SpecError(None, f"{self.system.name}: {point.origin}", "give --at values")
        p = np.array([values[s] for s in self.eqs.parameters], dtype=float)
        point = replace(point, parameters=p)
        require_steady(self.eqs, point)
        return point

    def linearization(self, value: float) -> tuple[OperatingPoint, Linearization]:
        """The operating point at `value` and A, B, C, D there; refused where A changes along
        the steady motion, as its eigenvalues then decide nothing (varying_along)."""
        point = self.point(value)
        lin = linearize_point(self.system, self.eqs, point)
        if lin.varies_with:
            raise SpecError(
                None,
                f"{self.name} = {value:g}: {periodic_verdict(lin.varies_with)}",
                "sweep a system whose states make A constant along the motion",
            )
        return point, lin

    def eigenvalues(self, value: float) -> tuple[np.ndarray, float]:
        """λ at `value` and the tolerance below which a real part counts as zero."""
        a = self.linearization(value)[1].a
        return eigenvalues(a), tolerance(a)

    def unstable(self, value: float) -> bool:
        values, tol = self.eigenvalues(value)
        return bool(np.any(values.real > tol))

    def run(self, start: float, stop: float, steps: int) -> Sweep:
        grid = np.linspace(start, stop, steps)
        found = [self.linearization(v) for v in grid]
        eig = np.array([lin.eigenvalues for _, lin in found])
        tols = np.array([tolerance(lin.a) for _, lin in found])
        unstable = np.array([bool(np.any(row.real > tol)) for row, tol in zip(eig, tols)])
        boundaries = []
        for k in range(steps - 1):
            if unstable[k] != unstable[k + 1]:
                boundaries.append(self.boundary(grid[k], grid[k + 1], bool(unstable[k])))
        points = tuple(point for point, _ in found)
        lins = tuple(lin for _, lin in found)
        return Sweep(self.name, grid, eig, tols, unstable, tuple(boundaries), points, lins)

    def boundary(self, low: float, high: float, low_unstable: bool) -> float:
        """Where stability changes between `low` and `high`, by bisection. Each value is
        judged by significantly_unstable, which holds each real part against its own
        rounding error rather than against the tolerance of `unstable` (about 1e-7 ‖A‖):
        a bicycle's capsize eigenvalue crosses zero at 0.15 s⁻¹ per m/s, so that tolerance
        would move its capsize speed by 1e-5 m/s. Where the two judgements disagree at the
        ends, the bisection uses `unstable` itself."""
        ends = [significantly_unstable(self.linearization(v)[1].a) for v in (low, high)]
        agree = ends == [low_unstable, not low_unstable]
        judge = self.significantly_unstable if agree else self.unstable
        for _ in range(BISECTIONS):
            middle = 0.5 * (low + high)
            if middle in (low, high):
                break
            if judge(middle) == low_unstable:
                low = middle
            else:
                high = middle
        return 0.5 * (low + high)

    def significantly_unstable(self, value: float) -> bool:
        return significantly_unstable(self.linearization(value)[1].a)
