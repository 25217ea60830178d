"""A loaded system file and its symbolic model, with the derivations and analyses of it.

It sits beside the checker, the linearisation and the analyses, which all take a System,
and above the formulations it calls.
"""

from __future__ import annotations

from dataclasses import dataclass

import sympy

from eomgen.analysis.report import Analysis, analyse
from eomgen.compiled import CompiledModel, compile_equations
from eomgen.derive.forms import derive
from eomgen.derive.hamilton import hamiltonian
from eomgen.equations import Equations
from eomgen.model import Model
from eomgen.spec.schema import Spec


@dataclass(frozen=True)
class System:
    """A loaded, validated system file and its symbolic model."""

    spec: Spec
    model: Model

    @property
    def name(self) -> str:
        return self.spec.name

    def derive(self, form: str | None = None) -> Equations:
        """Derive the equations of motion in one formulation (see eomgen.derive.forms.FORMS); the
        default is Euler–Lagrange, or multipliers for a constrained system."""
        return derive(self.model, form)

    def hamiltonian(self) -> sympy.Expr:
        """H(q, p, t) of (2.129) in the momenta p_q, for unconstrained systems of at most
        eomgen.derive.hamilton.SYMBOLIC_LIMIT coordinates (ModelError otherwise)."""
        return hamiltonian(self.model)

    def analyse(self) -> Analysis:
        """Conservation, constraint integrability and time reversal (docs/analysis.md);
        `eomgen.analysis.report.markdown` prints the result as `eomgen analyse` does."""
        return analyse(self.model)

    def compile(self, form: str | None = None) -> CompiledModel:
        """Derive one form, emit its C header and build it into a shared library (cached by
        the header's hash): rhs, outputs, their *_batch variants and more, called from
        Python through eomgen.compiled.CompiledModel."""
        return compile_equations(self.derive(form))
