"""The Python API the CLI is a thin layer over: load → derive → emit, and the emitted NumPy
module loaded back.

A system is read from a file (`load`), from YAML text (`loads`) or from a Python mapping
(`load_mapping`), as json.load/json.loads and tomllib.load/tomllib.loads tell a file from
text: by the function, never by guessing from the argument. Each validates alike and raises
SpecError naming where the mistake is: `path:line:col`, `<string>:line:col`, or a key path
such as `<mapping>:parameters.m` (docs/python-api.md).
"""

from __future__ import annotations

import os
from collections.abc import Mapping
from pathlib import Path

from eomgen.analysis.conservation import parse_integrals
from eomgen.check.modules import load_module
from eomgen.compiled import CompiledModel, compile_equations
from eomgen.derive.forms import FORMS
from eomgen.derive.hamilton import hamiltonian
from eomgen.emit.files import check_writable, write_atomically
from eomgen.emit.jacobian import ARGUMENTS
from eomgen.emit.render import generated_files
from eomgen.equations import Equations
from eomgen.errors import SpecError
from eomgen.fmu.build import check_fmi_version, fmu_bytes
from eomgen.fmu.description import check_identifier
from eomgen.model import build_model
from eomgen.spec.loader import load_spec, mapping_spec, text_spec
from eomgen.spec.schema import Spec
from eomgen.system import System


def load(path: str | os.PathLike[str], overrides: Mapping[str, float] | None = None) -> System:
    """Read, validate and build the system file at `path`; raises SpecError on bad input.

    `overrides` replaces parameter values, e.g. load("systems/n_link_pendulum.yaml", {"N": 8}).
    """
    if not isinstance(path, (str, os.PathLike)):
        raise TypeError(
            f"eomgen.load takes a path, not {type(path).__name__}: use eomgen.loads for YAML "
            "text and eomgen.load_mapping for a dict"
        )
    return _system(load_spec(Path(path)), overrides)


def loads(text: str, overrides: Mapping[str, float] | None = None) -> System:
    """The system whose YAML is `text`, as `load` reads a file; errors name `<string>:line:col`."""
    if not isinstance(text, str):
        raise TypeError(f"eomgen.loads takes YAML text (a str), not {type(text).__name__}")
    return _system(text_spec(text), overrides)


def load_mapping(
    mapping: Mapping[str, object], overrides: Mapping[str, float] | None = None
) -> System:
    """The system a dict describes, e.g. yaml.safe_load's result or one written in Python: the
    same keys and values as a system file, validated alike. Errors name a key path such as
    `<mapping>:parameters.m` (`<mapping>:kinetic:7` for a character of a string)."""
    return _system(mapping_spec(mapping), overrides)


def _system(spec: Spec, overrides: Mapping[str, float] | None) -> System:
    model = build_model(spec, overrides)
    if spec.analysis.integrals:  # checked on load, so `derive` reports a bad one too
        parse_integrals(model, None)
    return System(spec, model)


def generate(
    eqs: Equations,
    target: str,
    out_dir: str | Path,
    scalar: str = "double",
    jacobians: tuple[str, ...] = ARGUMENTS,
) -> list[Path]:
    """Render one target ("c", "numpy" or "casadi") into out_dir/<name>/ and write it
    atomically; returns the paths written. `scalar` "float" makes a single-precision C header;
    `jacobians` are the arguments of the sparse Jacobians of dx/dt the C and NumPy targets
    hold (() for none). The CasADi module (<name>_casadi.py) imports casadi, which eomgen
    itself never does."""
    files = generated_files(eqs, out_dir, (target,), scalar, jacobians)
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


def export_fmu(
    source: str | Path | System,
    out_dir: str | Path,
    form: str | None = None,
    fmi: int = 2,
    name: str | None = None,
    overrides: Mapping[str, float] | None = None,
) -> Path:
    """Write an FMI `fmi`.0 FMU (Model Exchange and Co-Simulation) of a system file or loaded
    System in formulation `form` to out_dir/<name>.fmu and return its path. `name` is the
    modelIdentifier (default: the emitted code's name, e.g. sleigh or sleigh_minimal); it must
    be a C identifier. Bad input raises SpecError before anything is written (docs/fmu.md)."""
    check_fmi_version(fmi)
    if form is not None and form not in FORMS:
        raise SpecError(None, f"unknown form '{form}'", f"forms: {', '.join(FORMS)}")
    if name is not None:
        check_identifier(name, None)
    folder = Path(out_dir)
    check_writable(folder, "-o", folder=True)
    system = source if isinstance(source, System) else load(source, overrides)
    eqs = system.derive(form)
    identifier = name or eqs.name
    path = folder / f"{identifier}.fmu"
    inputs = [] if isinstance(source, System) else [source]
    where = None if name else system.spec.name_location  # of the identifier, to refuse it
    archive = fmu_bytes(system, eqs, identifier, where, fmi)
    write_atomically({path: archive}, "-o", inputs)
    return path


__all__ = [
    "FORMS",
    "CompiledModel",
    "System",
    "compile",
    "export_fmu",
    "generate",
    "generated_files",
    "hamiltonian",
    "load",
    "load_mapping",
    "load_module",
    "loads",
]
