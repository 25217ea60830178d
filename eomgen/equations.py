"""The one intermediate representation every formulation produces and every emitter consumes.

A first-order system with states x = (q, s) of coordinates q and speeds s:

    q̇ = K(x, t, p)                      (kinematics; K = s for Euler–Lagrange)
    M(x, t, p) z = F(x, t, p, u)        (dynamics, solved numerically in emitted code)

where the unknowns z = (ṡ, λ) are the speed derivatives followed by any
Lagrange multipliers (2.45)–(2.48). The speeds are q̇ itself (Euler–Lagrange,
multipliers), the independent speeds (minimal form) or the free
quasi-velocities (2.67). Named outputs may use z (the emitted code then solves
for it first). M and F are kept apart: M is never inverted symbolically.

A form may instead give `rates`: ẋ as expressions of x, t and the solved z,
evaluated after the solve (the kinematics are then empty). The Hamiltonian form
(2.127)–(2.133) uses this: x = (q, p), M q̇ = p − b gives z = q̇, and
ẋ = (q̇, ∂L/∂q + Q) at that q̇.

A form may also solve in two stages (`first_block` > 0): M is then block diagonal,
z[:first_block] is solved first from the leading block (whose forcing uses x only),
and the rest of F may use those unknowns. The Hamiltonian form of a constrained
system (2.136) solves M q̇ = p − b, then the multiplier system (2.134) at that q̇
for (q̈, λ): z = (q̇, q̈, λ) and ṗ = ∂L/∂q + Q − Aᵀλ. The minimal form with its dependent
speeds solved numerically (eomgen.derive.minimal_numeric) solves them first, then the same
multiplier system: z = (q̇_d, q̈, λ), x = (q, s) with s the independent speeds.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from enum import Enum

import sympy

from eomgen.derive.engine import symbols_in


class MassStructure(Enum):
    """How the emitted code solves M ṡ = F."""

    DIAGONAL = "diagonal"  # ṡ_i = F_i / M_ii
    DENSE = "dense"  # in-code LU with partial pivoting


@dataclass(frozen=True)
class Equations:
    name: str
    form: str
    source_path: str
    source_hash: str
    settings: tuple[tuple[str, float], ...]  # parameter overrides the code was derived with
    t: sympy.Symbol
    coordinates: tuple[sympy.Symbol, ...]
    speeds: tuple[sympy.Symbol, ...]
    accelerations: tuple[sympy.Symbol, ...]  # ṡ (q̇, or q̇ then q̈, with rates): first in z
    coordinate_names: tuple[str, ...]
    speed_names: tuple[str, ...]
    state_idents: tuple[str, ...]  # C-safe names of the states, in x order
    parameters: tuple[sympy.Symbol, ...]
    parameter_defaults: tuple[float, ...]
    parameter_notes: tuple[tuple[str, str], ...]  # each parameter's (units, description)
    channels: tuple[sympy.Symbol, ...]
    kinematics: tuple[sympy.Expr, ...]
    mass: dict[tuple[int, int], sympy.Expr]  # the non-zero entries M[i, j]; M is symmetric
    forcing: sympy.Matrix
    outputs: dict[str, sympy.Expr]
    initial_state: tuple[sympy.Expr, ...]  # x as expressions of the model's q and q̇
    multipliers: tuple[sympy.Symbol, ...] = ()  # λ, the last unknowns of M z = F
    multiplier_names: tuple[str, ...] = ()
    # model symbols that are not states or unknowns here (dependent speeds and accelerations,
    # quasi-velocities, multipliers of embedded forms), as expressions of those that are
    substitutions: dict[sympy.Symbol, sympy.Expr] = field(default_factory=dict)
    # ẋ in terms of x, t and z, after the solve; empty: ẋ = (kinematics, first ns unknowns)
    rates: tuple[sympy.Expr, ...] = ()
    # unknowns z[:first_block] solved first from M's leading block; 0: one solve of M z = F
    first_block: int = 0
    # (M z)_i as expressions of the unknowns z, when the form writes them more compactly than
    # Σ_k M_ik z_k (eomgen.derive.projection); the Jacobians differentiate these; empty: M
    mass_times_unknowns: tuple[sympy.Expr, ...] = ()

    @property
    def nq(self) -> int:
        return len(self.coordinates)

    @property
    def ns(self) -> int:
        return len(self.speeds)

    @property
    def nz(self) -> int:
        return len(self.accelerations) + len(self.multipliers)

    @property
    def nx(self) -> int:
        return len(self.coordinates) + len(self.speeds)

    @property
    def unknowns(self) -> tuple[sympy.Symbol, ...]:
        return self.accelerations + self.multipliers

    @property
    def solves_dependent_speeds(self) -> bool:
        """Whether the first of two stages solves for dependent speeds (the minimal form of
        eomgen.derive.minimal_numeric), not for q̇ (the constrained Hamiltonian form)."""
        return bool(self.first_block) and self.form != "hamilton"

    @property
    def unknown_blocks(self) -> tuple[tuple[str, int], ...]:
        """z block by block, as (name, size), for the comments of the emitted code: (s_dot, λ);
        q_dot in the Hamiltonian form, (q_dot, q_ddot, λ) in its two-stage form (2.136); and
        (q_dot_d, q_ddot, λ) in the minimal form that solves for its dependent speeds q_dot_d
        first (eomgen.derive.minimal_numeric)."""
        blocks: list[tuple[str, int]]
        if self.solves_dependent_speeds:
            blocks = [("q_dot_d", self.first_block), ("q_ddot", self.nq)]
        elif self.form == "hamilton":
            blocks = [("q_dot", self.nq)] + ([("q_ddot", self.nq)] if self.first_block else [])
        else:
            blocks = [("s_dot", self.ns)]
        if self.multipliers:
            blocks.append(("multipliers", len(self.multipliers)))
        return tuple(blocks)

    @property
    def states(self) -> tuple[sympy.Symbol, ...]:
        return self.coordinates + self.speeds

    @property
    def state_names(self) -> tuple[str, ...]:
        return self.coordinate_names + self.speed_names

    @property
    def mass_matrix(self) -> sympy.Matrix:
        """M as a dense SymPy matrix (for analysis of small systems)."""
        m = sympy.zeros(self.nz, self.nz)
        for (i, j), entry in self.mass.items():
            m[i, j] = entry
        return m

    @property
    def mass_upper(self) -> list[tuple[int, int]]:
        """The non-zero cells on and above the diagonal, row by row."""
        return sorted(cell for cell in self.mass if cell[0] <= cell[1])

    @property
    def mass_structure(self) -> MassStructure:
        diagonal = all(i == j for i, j in self.mass)
        return MassStructure.DIAGONAL if diagonal else MassStructure.DENSE

    @property
    def mass_is_constant(self) -> bool:
        """True when M depends on parameters only (not on states or time)."""
        moving = set(self.states) | {self.t}
        return not symbols_in(self.mass.values()) & moving  # each shared subtree once

    def explicit_accelerations(self) -> sympy.Matrix:
        """ṡ of z = M⁻¹F solved symbolically: for analysis and tests of small systems only."""
        if self.rates:
            raise ValueError(f"the unknowns of the {self.form} form are speeds, not accelerations")
        solved = self.mass_matrix.LUsolve(self.forcing).applyfunc(sympy.simplify)
        return solved[: self.ns, :]

    def _repr_latex_(self) -> str:
        """M z = F for notebooks, with q_dot shown as q̇ and q_ddot as q̈."""
        names: dict[sympy.Symbol, str] = {}
        for sym in (*self.speeds, *self.accelerations, *self.multipliers):
            for suffix, accent in (("_ddot", "\\ddot"), ("_dot", "\\dot")):
                if sym.name.endswith(suffix):
                    names[sym] = (
                        f"{accent}{{{sympy.latex(sympy.Symbol(sym.name[: -len(suffix)]))}}}"
                    )
                    break
            if sym.name.startswith("lambda_"):
                names[sym] = f"\\lambda_{{\\mathrm{{{sym.name[7:]}}}}}"

        def tex(expr: sympy.Basic) -> str:
            return str(sympy.latex(expr, symbol_names=names))

        body = tex(self.mass_matrix) + tex(sympy.Matrix(self.unknowns)) + " = " + tex(self.forcing)
        return f"$\\displaystyle {body}$"
