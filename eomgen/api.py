"""The Python API the CLI is a thin layer over: load → derive → emit."""

from __future__ import annotations

from collections.abc import Mapping
from pathlib import Path

from eomgen.analysis.conservation import parse_integrals
from eomgen.compiled import CompiledModel, compile_equations
from eomgen.derive import FORMS
from eomgen.derive.hamilton import hamiltonian
from eomgen.emit.files import write_atomically
from eomgen.emit.render import generated_files
from eomgen.equations import Equations
from eomgen.model import build_model
from eomgen.spec.loader import load_spec
from eomgen.system import System


def load(path: str | Path, overrides: Mapping[str, float] | None = None) -> System:
    """Read, validate and build the system in `path`; raises SpecError on bad input.

    `overrides` replaces parameter values, e.g. load("systems/n_link_pendulum.yaml", {"N": 8}).
    """
    spec = load_spec(path)
    model = build_model(spec, overrides)
    if spec.analysis.integrals:  # checked on load, so `derive` reports a bad one too
        parse_integrals(model, None)
    return System(spec, model)


def generate(eqs: Equations, target: str, out_dir: str | Path) -> list[Path]:
    """Render one target ("c" or "numpy") into out_dir/<name>/ and write it atomically;
    returns the paths written."""
    files = generated_files(eqs, out_dir, (target,))
    write_atomically(files)
    return sorted(files)


def compile(
    source: str | Path | System | Equations,
    form: str | None = None,
    overrides: Mapping[str, float] | None = None,
) -> CompiledModel:
    """The compiled Python entry of a system file, a loaded System or derived Equations:
    the emitted C built into a shared library (cached by the header's hash, so a second call
    costs the derivation only). `form` and `overrides` apply to a file or a System."""
    if isinstance(source, Equations):
        return compile_equations(source)
    system = source if isinstance(source, System) else load(source, overrides)
    return system.compile(form)


__all__ = [
    "FORMS",
    "CompiledModel",
    "System",
    "compile",
    "generate",
    "generated_files",
    "hamiltonian",
    "load",
]
