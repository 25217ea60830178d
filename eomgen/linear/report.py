"""Text of `eomgen linearize` (Markdown) and `eomgen sweep` (a plain table).

Numbers are printed to 6 significant digits, and real or imaginary parts below the stability
tolerance as 0, so that a report regenerates identically.
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np

from eomgen.equations import Equations
from eomgen.linear.equilibria import Equilibrium, FixedPoint
from eomgen.linear.linearize import Linearization
from eomgen.linear.point import OperatingPoint
from eomgen.linear.spectrum import modes, periodic_verdict, tolerance, verdict
from eomgen.linear.sweep import Sweep

MAX_ROWS = 24  # eigenvalues listed; the others are counted


def number(value: float, tol: float = 0.0) -> str:
    return "0" if abs(value) <= tol else f"{value:.6g}"


def complex_text(value: complex, tol: float) -> str:
    re, im = number(value.real, tol), number(abs(value.imag), tol)
    if im == "0":
        return re
    sign = "-" if value.imag < 0 else "+"
    return f"{sign}{im}i" if re == "0" else f"{re} {sign} {im}i"


def _ordered(values: np.ndarray, tol: float) -> list[complex]:
    """By |λ|, then real and imaginary part, after rounding away the noise below `tol`."""
    clean = [
        complex(0.0 if abs(v.real) <= tol else v.real, 0.0 if abs(v.imag) <= tol else v.imag)
        for v in values
    ]
    return sorted(clean, key=lambda v: (round(abs(v), 9), round(v.real, 9), round(v.imag, 9)))


def linear_report(
    eqs: Equations,
    point: OperatingPoint,
    lin: Linearization,
    equilibria: Sequence[Equilibrium],
    applies: bool,
) -> str:
    """The Markdown report of one linearisation (docs/linearisation.md explains the parts)."""
    values = lin.eigenvalues
    tol = tolerance(lin.a)
    lines = [f"# Linearisation of {eqs.name} ({eqs.form} form)", ""]
    lines += [f"Operating point: {point.origin}.", ""]
    lines += ["| state | value |", "|---|---|"]
    lines += [f"| {n} | {number(v, 1e-15)} |" for n, v in zip(eqs.state_names, point.state)]
    if eqs.parameters:
        params = ", ".join(
            f"{s.name} = {number(v)}" for s, v in zip(eqs.parameters, point.parameters)
        )
        lines += ["", f"Parameters: {params}."]
    if np.any(point.inputs):  # a held point; a report about zero inputs does not list them
        inputs = ", ".join(f"{s.name} = {number(v)}" for s, v in zip(eqs.channels, point.inputs))
        lines += ["", f"Inputs: {inputs}."]
    lines += [""]
    if point.steady:
        lines += [
            "The point is an equilibrium or a steady motion: every speed derivative vanishes."
        ]
    else:
        lines += [
            "No candidate of the default rule is an equilibrium or a steady motion, so A below is "
            "the Jacobian at a point of a trajectory: its eigenvalues are no stability verdict."
        ]
    lines += ["", "## Equilibria (Theorems 2.1 and 2.2)", ""]
    if not applies:
        lines += [
            "Theorem 2.1 does not apply: the system has constraints, inputs, forces, explicit "
            "time or gyroscopic terms."
        ]
    elif not equilibria:
        lines += ["V has no stationary point that eomgen found: no equilibrium."]
    else:
        lines += ["| q₀ | eigenvalues of ∂²V/∂q² | V has | Theorem 2.2 |", "|---|---|---|---|"]
        for eq in equilibria:
            q0 = ", ".join(
                f"{n} = {number(v, 1e-15)}" for n, v in zip(eqs.coordinate_names, eq.coordinates)
            )
            hess = ", ".join(number(v, 1e-12) for v in eq.hessian_eigenvalues[:6])
            if len(eq.hessian_eigenvalues) > 6:
                hess += f", … ({len(eq.hessian_eigenvalues)})"
            stable = {True: "Lyapunov stable", False: "unstable", None: "undecided"}[eq.stable]
            lines.append(f"| {q0[:120]} | {hess} | {eq.kind} | {stable} |")
    lines += ["", f"## Eigenvalues of A ({eqs.nx} states)", ""]
    lines += ["| λ | natural frequency (rad/s) | damping ratio | damped frequency (Hz) |"]
    lines += ["|---|---|---|---|"]
    ordered = _ordered(values, tol)
    for mode in modes(np.array(ordered[:MAX_ROWS])):
        damping = "–" if mode.damping is None else number(mode.damping, 1e-9)
        lines.append(
            f"| {complex_text(mode.value, tol)} | {number(mode.natural, tol)} | {damping} "
            f"| {number(mode.frequency_hz, tol / (2 * np.pi))} |"
        )
    if len(ordered) > MAX_ROWS:
        lines += [
            "",
            f"… and {len(ordered) - MAX_ROWS} more, up to |λ| = {number(abs(ordered[-1]))}.",
        ]
    decoupled = lin.decoupled
    if decoupled:
        cyclic = [name for name, kind in decoupled if kind == "cyclic"]
        unchanged = [name for name, kind in decoupled if kind == "unchanged"]
        parts = [f"{', '.join(cyclic)} (nothing depends on them to first order)"] if cyclic else []
        parts += [f"{', '.join(unchanged)} (nothing changes them to first order)"] * bool(unchanged)
        lines += [
            "",
            f"λ = 0 exactly for {len(decoupled)} decoupled states, split off before the "
            f"others were computed: {' and '.join(parts)}.",
        ]
    judged = (
        verdict(values, tol, len(decoupled)) if point.steady else "none (not an operating point)"
    )
    if point.steady and lin.varies_with:
        judged = periodic_verdict(lin.varies_with)
    lines += ["", f"Verdict: {judged}."]
    at_rest = not np.any(point.state[eqs.nq :])
    for eq in equilibria:
        if at_rest and eq.stable and np.allclose(eq.coordinates, point.state[: eqs.nq], atol=1e-12):
            lines += ["", "Theorem 2.2: the point is a strict minimum of V: Lyapunov stable."]
    lines += [""]
    return "\n".join(lines)


def first_order_report(name: str, states: Sequence[str], points: Sequence[FixedPoint]) -> str:
    """The report of a first-order file: its fixed points f(x₀) = 0 with the eigenvalues of
    ∂f/∂x there (exact where SymPy finds them) and Lyapunov's indirect verdict."""
    lines = [f"# Fixed points of {name} (first-order system ẋ = f(x))", ""]
    if not points:
        return "\n".join([*lines, "eomgen found no fixed point f(x₀) = 0.", ""])
    lines += [f"| {' | '.join(states)} | eigenvalues of ∂f/∂x | verdict |"]
    lines += ["|" + "---|" * (len(states) + 2)]
    for point in points:
        coords = " | ".join(str(v) for v in point.exact)
        eigen = ", ".join(point.eigenvalue_text)
        tol = 1e-9 * max(1.0, float(np.max(np.abs(point.eigenvalues))))
        judged = verdict(point.eigenvalues, tol).split(" (")[0].split(":")[0]
        lines.append(f"| {coords} | {eigen} | {judged} |")
    lines += [""]
    return "\n".join(lines)


def sweep_table(sweep: Sweep) -> str:
    """One line per step: the value, max Re λ, the non-zero eigenvalues; then the boundaries."""
    lines = [f"{sweep.name:>14}  {'max Re λ':>12}  Re λ > 0  eigenvalues (non-zero)"]
    for value, row, tol, unstable in zip(
        sweep.values, sweep.eigenvalues, sweep.tolerances, sweep.unstable
    ):
        shown = [complex_text(v, tol) for v in _ordered(row, tol) if abs(v) > tol]
        lines.append(
            f"{value:14.6g}  {number(float(np.max(row.real)), tol):>12}  "
            f"{'yes' if unstable else 'no '}       {', '.join(shown[:6])}"
        )
    for b in sweep.boundaries:
        lines.append(f"stability boundary: {sweep.name} = {b:.10g}")
    if not sweep.boundaries:
        lines.append("no stability boundary in this range")
    return "\n".join(lines)
