"""The Python API the CLI is a thin layer over: load → derive → emit."""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass
from pathlib import Path
from typing import TYPE_CHECKING

import sympy

from eomgen.derive import FORMS, derive
from eomgen.derive.hamilton import hamiltonian
from eomgen.emit.files import write_atomically
from eomgen.emit.render import TARGETS, render
from eomgen.equations import Equations
from eomgen.model import Model, build_model
from eomgen.spec.loader import load_spec
from eomgen.spec.schema import Spec

if TYPE_CHECKING:
    from eomgen.analysis.report import Analysis


@dataclass(frozen=True)
class System:
    """A loaded, validated system file and its symbolic model."""

    spec: Spec
    model: Model

    @property
    def name(self) -> str:
        return self.spec.name

    def derive(self, form: str | None = None) -> Equations:
        """Derive the equations of motion in one formulation (see eomgen.derive.FORMS); the
        default is Euler–Lagrange, or multipliers for a constrained system."""
        return derive(self.model, form)

    def hamiltonian(self) -> sympy.Expr:
        """H(q, p, t) of (2.129) in the momenta p_q, for unconstrained systems of at most
        eomgen.derive.hamilton.SYMBOLIC_LIMIT coordinates (ModelError otherwise)."""
        return hamiltonian(self.model)

    def analyse(self) -> Analysis:
        """Conservation, constraint integrability and time reversal (docs/analysis.md);
        `eomgen.analysis.report.markdown` prints the result as `eomgen analyse` does."""
        from eomgen.analysis.report import analyse  # it imports the derivations, as this does

        return analyse(self.model)


def load(path: str | Path, overrides: Mapping[str, float] | None = None) -> System:
    """Read, validate and build the system in `path`; raises SpecError on bad input.

    `overrides` replaces parameter values, e.g. load("systems/n_link_pendulum.yaml", {"N": 8}).
    """
    spec = load_spec(path)
    model = build_model(spec, overrides)
    if spec.analysis.integrals:  # checked on load, so `derive` reports a bad one too
        from eomgen.analysis.conservation import parse_integrals

        parse_integrals(model, None)
    return System(spec, model)


def generated_files(
    eqs: Equations, out_dir: str | Path, targets: tuple[str, ...] = TARGETS
) -> dict[Path, str]:
    """Render `targets` for `eqs` into {path under out_dir/<name>/: text}, writing nothing."""
    folder = Path(out_dir) / eqs.name
    files: dict[Path, str] = {}
    for name, text in render(eqs, targets).items():
        files[folder / name] = text
    return files


def emit(eqs: Equations, target: str, out_dir: str | Path) -> list[Path]:
    """Render one target and write it atomically; returns the paths written."""
    files = generated_files(eqs, out_dir, (target,))
    write_atomically(files)
    return sorted(files)


__all__ = ["FORMS", "System", "emit", "generated_files", "hamiltonian", "load"]
