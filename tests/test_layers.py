"""The package's layers import one way: spec -> model -> derive -> emit -> check, linear and
analysis -> api -> cli. A module may import from its own layer and the ones below it, never
from above, not even inside a function."""

from __future__ import annotations

import ast
import subprocess
import sys

import pytest
from conftest import REPO

PACKAGE = REPO / "eomgen"
# lowest first; the Equations IR sits below the formulations that produce it
LAYERS = [
    ("eomgen.errors", "eomgen.version", "eomgen.names", "eomgen.choices", "eomgen.archives"),
    ("eomgen.collector",),  # the garbage-collector pause, used by every layer that builds trees
    ("eomgen.spec",),
    ("eomgen.emitted_names", "eomgen.declarations"),  # a spec's declared and emitted names
    # engine: SymPy <-> SymEngine
    (
        "eomgen.kinematics",
        "eomgen.frame_vectors",
        "eomgen.inertia",
        "eomgen.derive.engine",
        "eomgen.derive.trig",  # exact sin² + cos² = 1, also for the wheels' contact rows
    ),
    ("eomgen.bodies", "eomgen.frames", "eomgen.constraints", "eomgen.wheels", "eomgen.model"),
    ("eomgen.equations",),
    ("eomgen.derive",),
    ("eomgen.emit",),
    ("eomgen.compiled_args",),
    ("eomgen.check", "eomgen.compiled", "eomgen.linear", "eomgen.analysis", "eomgen.system"),
    ("eomgen.fmu",),  # above the check layer, whose runs give its start values
    ("eomgen.simulation", "eomgen.simulation_plot"),
    ("eomgen.ensemble",),  # many runs or states of one system, here or on Dask
    ("eomgen.api",),
    (
        "eomgen.cli",
        "eomgen.cli_parser",
        "eomgen.cli_commands",
        "eomgen.cli_linear",
        "eomgen.cli_simulate",
        "eomgen.cli_export",
        "eomgen.cli_ensemble",
        "eomgen",
    ),
]
PACKAGE_ROOT = "eomgen"  # the package's __init__ only: a new module must be placed in a layer


def rank(module: str) -> int:
    """The layer of a module: that of the longest listed prefix."""
    best, depth = -1, -1
    for level, names in enumerate(LAYERS):
        for name in names:
            below = name != PACKAGE_ROOT and module.startswith(name + ".")
            if (module == name or below) and len(name) > depth:
                best, depth = level, len(name)
    assert best >= 0, f"{module} is in no layer: add it to LAYERS"
    return best


def module_name(path: str) -> str:
    parts = list((PACKAGE.parent / path).relative_to(PACKAGE.parent).with_suffix("").parts)
    return ".".join(parts[:-1] if parts[-1] == "__init__" else parts)


SOURCES = sorted(p.relative_to(PACKAGE.parent).as_posix() for p in PACKAGE.rglob("*.py"))


@pytest.mark.parametrize("path", SOURCES)
def test_no_import_runs_up_the_layers(path: str) -> None:
    here = module_name(path)
    tree = ast.parse((PACKAGE.parent / path).read_text(encoding="utf-8"))
    for node in ast.walk(tree):
        if isinstance(node, ast.ImportFrom) and node.module and node.level == 0:
            targets = [node.module]
        elif isinstance(node, ast.Import):
            targets = [alias.name for alias in node.names]
        else:
            continue
        for target in targets:
            if target == "eomgen" or target.startswith("eomgen."):
                assert rank(target) <= rank(here), (
                    f"{path}:{node.lineno} imports {target} from a higher layer"
                )


@pytest.mark.parametrize(
    "module", ["eomgen.derive.engine", "eomgen.wheels", "eomgen.bodies", "eomgen.model"]
)
def test_a_lower_module_imports_first(module: str) -> None:
    """A package's __init__ runs before any of its modules: eomgen.derive's must load nothing,
    or importing the engine (below the model) first would import the formulations (above it)
    and come back round to a half-made eomgen.model."""
    done = subprocess.run(
        [sys.executable, "-c", f"import {module}"], capture_output=True, text=True, cwd=REPO
    )
    assert done.returncode == 0, done.stderr.splitlines()[-1:]
