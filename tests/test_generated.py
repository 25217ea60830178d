"""Golden files: generated/ regenerates byte for byte, compiles under gcc and g++ with
-Werror, and the committed C agrees with the committed NumPy at random states."""

from __future__ import annotations

import os
import shutil
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
from conftest import FIRST_ORDER, REPO, SYSTEMS

from eomgen.api import generated_files, load
from eomgen.check.runner import _import
from eomgen.compiled import CompiledModel, Shape
from eomgen.derive.forms import applicable_forms

WARNINGS = ["-Wall", "-Wextra", "-Wpedantic", "-Werror"]
HEADERS = sorted((REPO / "generated").glob("*/*.h"))


def _golden_names() -> set[str]:
    """One folder per system and applicable form (non-default forms as <name>_<form>)."""
    names = set()
    for system in SYSTEMS + FIRST_ORDER:
        loaded = load(system)
        names |= {loaded.derive(form).name for form in applicable_forms(loaded.model)}
    return names


def test_every_system_has_golden_files() -> None:
    names = _golden_names()
    assert names == {p.parent.name for p in HEADERS}
    assert names == {p.stem for p in (REPO / "generated").glob("*/*.py")}


@pytest.mark.parametrize("system", SYSTEMS + FIRST_ORDER, ids=lambda p: p.stem)
def test_golden_files_regenerate_identically(system: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.chdir(REPO)
    loaded = load(system.relative_to(REPO))
    for form in applicable_forms(loaded.model):
        for path, text in generated_files(loaded.derive(form), "generated").items():
            assert path.read_text(encoding="utf-8") == text, f"{path} is stale: run `make generate`"


@pytest.mark.parametrize(
    "compiler,flags,suffix",
    [
        ("gcc", ["-std=c99"], ".c"),
        ("g++", ["-std=c++17"], ".cpp"),
    ],
)
def test_headers_compile_cleanly(
    compiler: str, flags: list[str], suffix: str, tmp_path: Path
) -> None:
    if shutil.which(compiler) is None:
        pytest.skip(f"{compiler} not installed")
    lines = []
    calls = []
    for header in HEADERS:
        name = header.stem
        up = name.upper()
        lines.append(f'#include "{header}"')
        calls.append(
            f"  {{ double x[{up}_NX] = {{0}}, p[{up}_NP + 1] = {up}_DEFAULT_PARAMETERS, dx[{up}_NX];\n"
            f"    double y[{up}_NY + 1], u[{up}_NU + 1] = {{0}};\n"
            f"    double M[{up}_NZ * {up}_NZ + 1], F[{up}_NZ + 1]; int i;\n"
            f"    for (i = 0; i < {up}_NX; ++i) x[i] = 0.3 + 0.01 * i;\n"
            f"    {name}_default_parameters(p);\n"
            f"    status |= {name}_rhs(0.1, x, p, u, dx) | {name}_outputs(0.1, x, p, u, y)\n"
            f"            | {name}_mass_matrix(0.1, x, p, u, M) | {name}_forcing(0.1, x, p, u, F); }}"
        )
    source = tmp_path / f"all{suffix}"
    source.write_text(
        "\n".join(lines)
        + "\nint main(void)\n{\n  int status = 0;\n"
        + "\n".join(calls)
        + "\n  return status;\n}\n"
    )
    exe = tmp_path / "all"
    result = subprocess.run(
        [compiler, *flags, *WARNINGS, "-O1", str(source), "-o", str(exe), "-lm"],
        capture_output=True,
        text=True,
    )
    assert result.returncode == 0, result.stderr
    assert subprocess.run([str(exe)]).returncode == 0


@pytest.mark.parametrize("header", HEADERS, ids=lambda p: p.stem)
def test_golden_c_matches_golden_numpy(header: Path) -> None:
    module = _import(header.with_suffix(".py"), header.stem + "_golden")
    native = CompiledModel(header, Shape.of_module(module))
    rng = np.random.default_rng(7)
    x = rng.uniform(0.2, 1.2, size=(25, module.NX))
    t = rng.uniform(0.0, 2.0, size=25)
    u = rng.uniform(-1, 1, size=(25, module.NU))
    p = module.DEFAULT_PARAMETERS
    for function in ("rhs", "outputs", "mass_matrix", "forcing"):
        want = np.asarray(getattr(module, function)(t, x, p, u if module.NU else None)).reshape(
            25, -1
        )
        got, status, _ = native.evaluate(function, t, x, p, u)
        assert status == 0
        if want.size == 0:  # a first-order system has no M, F; one without outputs no y
            assert got.size == 0
            continue
        scale = np.max(np.abs(want), axis=1, keepdims=True)
        assert np.all(np.abs(got - want) <= 1e-12 * scale), function


def test_derivation_is_deterministic_across_hash_seeds(tmp_path: Path) -> None:
    """Derive twice in fresh interpreters with different hash seeds: same bytes."""
    outputs = []
    for seed in ("1", "2"):
        out = tmp_path / seed
        env = {**os.environ, "PYTHONHASHSEED": seed}
        subprocess.run(
            [
                sys.executable,
                "-m",
                "eomgen.cli",
                "derive",
                "-q",
                "-o",
                str(out),
                "systems/n_link_pendulum.yaml",
                "systems/pendulum_driven_pivot.yaml",
                "systems/kepler.yaml",
            ],
            cwd=REPO,
            env=env,
            check=True,
        )
        outputs.append({p.relative_to(out): p.read_bytes() for p in out.rglob("*") if p.is_file()})
    assert outputs[0] == outputs[1]
    assert len(outputs[0]) == 6


@pytest.mark.parametrize("name", ["n_link_pendulum_joints", "rolling_disc_frames"])
def test_derivation_does_not_depend_on_what_was_derived_before(name: str) -> None:
    """The same file derived and emitted twice in one process gives the same bytes: SymPy's
    cache keeps equal expressions of the first derivation, and the energy output once came
    out regrouped the second time (eomgen.derive.engine.shared_xreplace)."""
    path = REPO / "systems" / f"{name}.yaml"
    first = generated_files(load(path).derive(), "out")
    second = generated_files(load(path).derive(), "out")
    assert first == second


def test_banner_names_source_hash_and_version() -> None:
    import hashlib

    from eomgen import __version__

    header = REPO / "generated" / "kepler" / "kepler.h"
    first = header.read_text().splitlines()[0]
    digest = hashlib.sha256((REPO / "systems" / "kepler.yaml").read_bytes()).hexdigest()[:16]
    assert "systems/kepler.yaml" in first and digest in first and __version__ in first
    assert "DO NOT EDIT" in first
    assert "Operation counts" in header.read_text().splitlines()[1]
