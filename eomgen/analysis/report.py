"""One system's analysis (conservation, constraint integrability, time reversal) and its
markdown report, as `eomgen analyse` prints it."""

from __future__ import annotations

from dataclasses import dataclass

import sympy

from eomgen.analysis.brackets import MAX_MASS_OPS
from eomgen.analysis.conservation import Conservation, conservation
from eomgen.analysis.integrability import Integrability, integrability
from eomgen.analysis.reversibility import (
    SAMPLES,
    FixedPoint,
    Reversibility,
    fixed_points,
    reversibility,
)
from eomgen.derive.hamilton import SYMBOLIC_LIMIT
from eomgen.model import Model

LONGEST = 240  # characters of an expression printed in full


@dataclass(frozen=True)
class Analysis:
    name: str
    source: str
    conservation: Conservation | None  # None for a first-order file
    integrability: tuple[Integrability, ...]
    reversal: Reversibility  # under the standard involution
    involution: Reversibility | None  # under the file's analysis.involution
    fixed_points: tuple[FixedPoint, ...] = ()  # of a first-order file


def analyse(model: Model) -> Analysis:
    """Every analysis of `model`."""
    user = reversibility(model, standard=False) if model.spec.analysis.involution else None
    first = model.first_order
    return Analysis(
        model.name,
        model.spec.path,
        None if first else conservation(model),
        integrability(model),
        reversibility(model),
        user,
        fixed_points(list(first), list(first.values())) if first else (),
    )


def _expr(expr: sympy.Expr | None) -> str:
    if expr is None:
        return "—"
    text = sympy.sstr(expr)
    if len(text) > LONGEST:
        return f"({sympy.count_ops(expr)} operations, not shown)"
    return f"`{text}`"


def markdown(a: Analysis) -> str:
    """The report: text that regenerates byte for byte from the same system file."""
    lines = [
        f"# Analysis of `{a.name}`",
        "",
        f"Source: `{a.source}`. Written by `eomgen analyse`.",
        "",
    ]
    if a.conservation is None:
        lines += ["A first-order system ẋ = f(x, t): no Lagrangian, energy or momenta.", ""]
    else:
        lines += _conservation(a.conservation)
    lines += _integrability(a.integrability) + _reversal(a)
    return "\n".join(lines) + "\n"


def _conservation(c: Conservation) -> list[str]:
    lines = ["## Conservation (2.3)", ""]
    e = c.energy
    lines += [
        f"- Energy function (2.87): E = {_expr(e.function)}",
        f"- Along the motion dE/dt = −∂L/∂t + Q·q̇ + λᵀb = {_expr(e.rate)}",
        f"- Energy is **{'conserved' if e.conserved else 'not conserved'}**"
        + (f": {'; '.join(e.reasons)}" if e.reasons else "")
        + (f"; it is conserved when {_alternatives(e.conserved_when)}" if e.conserved_when else "")
        + ".",
    ]
    if c.canonical is not None:
        lines.append(f"- Hamiltonian (2.128): H(q, p) = {_expr(c.canonical.hamiltonian)}")
    else:
        lines.append(
            f"- H(q, p) is not formed: more than {SYMBOLIC_LIMIT} coordinates, a mass "
            f"matrix of more than {MAX_MASS_OPS} operations, or L not regular quadratic in "
            "the speeds."
        )
    lines += ["", "### Cyclic coordinates (2.90)–(2.92)", ""]
    if c.cyclic:
        lines += ["| coordinate | momentum p (2.91) | ṗ | verdict |", "|---|---|---|---|"]
        for cy in c.cyclic:
            lines.append(
                f"| {cy.coordinate} | {_expr(cy.momentum)} | {_expr(cy.rate)} | "
                f"{cy.verdict}: {cy.reason} |"
            )
    else:
        lines.append("None.")
    if c.integrals:
        lines += [
            "",
            "### Proposed integrals (2.139)",
            "",
            "| name | F(q, p, t) | dF/dt = {F, H} + ∂F/∂t + ∂F/∂p·Q | verdict |",
            "|---|---|---|---|",
        ]
        for i in c.integrals:
            lines.append(
                f"| {i.name} | {_expr(i.expression)} | {_expr(i.rate)} | {i.verdict}: {i.reason} |"
            )
    return [*lines, ""]


def _alternatives(factors: tuple[sympy.Expr, ...]) -> str:
    """`c = 0`, or `a = 0 or b = 0`: any one of the factors vanishing suffices."""
    return " or ".join(f"{_expr(g)} = 0" for g in factors)


def _integrability(results: tuple[Integrability, ...]) -> list[str]:
    lines = ["## Constraint integrability (2.16)–(2.19)", ""]
    if not results:
        lines.append("No constraints.")
    for r in results:
        joined = ", ".join(r.names)
        if r.declared_holonomic:
            lines.append(f"- {joined}: holonomic as declared, f = {_expr(r.holonomic)} = 0.")
            continue
        test = "ω ∧ dω" if len(r.names) == 1 else "dω_k ∧ ω_1 ∧ … ∧ ω_m (involutivity)"
        line = f"- {joined}: **{r.verdict}** ({test}"
        line += " = 0)" if not r.condition else f" has {len(r.condition)} non-zero components)"
        if r.verdict == "integrable":
            line += (
                f"; holonomic equivalent h = {_expr(r.holonomic)} = const"
                if r.holonomic is not None
                else "; SymPy finds no closed-form h"
            )
        if r.integrable_when:
            line += "; integrable everywhere when " + _alternatives(r.integrable_when)
        if not r.factored:
            line += "; too large to factor, so the surfaces where it vanishes were not sought"
        lines.append(line + ".")
        for s in r.surfaces:
            where = ", ".join(f"{s.variable} = {sympy.sstr(v)}" for v in s.solutions)
            lines.append(f"  - the condition vanishes on {_expr(s.factor)} = 0 ({where})")
            if s.satisfies_constraint:
                lines.append("    and this surface satisfies the constraint: it is its integral.")
            for v, h in zip(s.solutions, s.holonomic, strict=True):
                if h is not None and not s.satisfies_constraint:
                    lines.append(f"    - at {s.variable} = {sympy.sstr(v)}: {_expr(h)} = const")
    return [*lines, ""]


INPUT_WORDS = {
    "even": "{u}(−t) = {u}(t)",
    "odd": "{u}(−t) = −{u}(t)",
    "even or odd": "{u}(−t) = ±{u}(t)",
    "zero": "{u} ≡ 0",
}


def _inputs(rev: Reversibility) -> str:
    """The input condition of the verdict: for inputs with u(−t) = u(t), …"""
    if not rev.reversible:
        return f" whatever the parity of {', '.join(rev.channels)}" if rev.channels else ""
    if not rev.inputs:
        return ""
    words = [INPUT_WORDS[c].format(u=u) for u, c in rev.inputs.items()]
    return " for inputs with " + " and ".join(words)


def _reversal(a: Analysis) -> list[str]:
    lines = ["## Time reversal (2.178)–(2.180)", ""]
    for rev in [a.reversal, *([a.involution] if a.involution else [])]:
        how = (
            "decided symbolically"
            if rev.exact
            else f"largest relative mismatch {rev.mismatch:.1e} at {SAMPLES} random states "
            "and parameter values"
        )
        if rev.held:
            how += f"; {', '.join(rev.held)} held at the value set"
        verdict = "reversible" if rev.reversible else "not reversible"
        when = (
            f"; it is reversible when {_alternatives(rev.reversible_when)}"
            if rev.reversible_when
            else ""
        )
        lines.append(f"- Under {rev.involution}: **{verdict}**{_inputs(rev)}{when} ({how}).")
        if rev.explicit_time:
            lines.append(
                "  - f depends on t explicitly: tested as f(R(x), −t) = −DR f(x, t), "
                "a reversal about t = 0"
            )
        even = [n for n, p in rev.outputs.items() if p == "even"]
        odd = [n for n, p in rev.outputs.items() if p == "odd"]
        neither = [n for n, p in rev.outputs.items() if p == "neither"]
        for word, listed in (("invariant (even)", even), ("odd", odd), ("neither", neither)):
            if listed:
                lines.append(f"  - outputs {word}: {', '.join(listed)}")
    if a.fixed_points:
        lines += [
            "",
            "### Fixed points f(x) = 0",
            "",
            "| point | eigenvalues of ∂f/∂x | kind |",
            "|---|---|---|",
        ]
        for fp in a.fixed_points:
            point = ", ".join(sympy.sstr(v) for v in fp.point)
            values = ", ".join(sympy.sstr(v) for v in fp.eigenvalues)
            lines.append(f"| ({point}) | {values} | {fp.kind} |")
        if any(fp.kind == "attractor" for fp in a.fixed_points) and a.reversal.reversible:
            lines += [
                "",
                "Time-reversible and yet with an attractor: not conservative (Example 2.18).",
            ]
        elif (
            a.involution
            and a.involution.reversible
            and any(fp.kind == "attractor" for fp in a.fixed_points)
        ):
            lines += [
                "",
                "Time-reversible under the involution and yet with an attractor: "
                "not conservative (Example 2.18).",
            ]
    return lines
