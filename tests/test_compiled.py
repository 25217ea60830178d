"""The compiled Python entry (eomgen.compile): the emitted C in a shared library, one state or
a batch per call, agrees with the NumPy module; its arguments are checked; the header's
<NAME>_IMPLEMENTATION opt-in gives exported definitions any FFI can bind."""

from __future__ import annotations

import ctypes
import shutil
import subprocess
import threading
from pathlib import Path
from types import ModuleType
from typing import Any

import numpy as np
import pytest
from conftest import REPO

import eomgen
from eomgen.check.modules import load_module as _import
from eomgen.check.native import compiler
from eomgen.compiled import CompiledModel
from eomgen.emit.render import generated_files
from eomgen.errors import SpecError

CASES = {  # (file, overrides, form): every way the C solves M z = F, and a channel input
    "sleigh_multipliers": ("sleigh.yaml", None, None),
    "pendulum_8": ("n_link_pendulum.yaml", {"N": 8}, None),
    "disc_minimal": ("rolling_disc.yaml", None, "minimal"),
    "disc_hamilton": ("rolling_disc.yaml", None, "hamilton"),
    "line_channel": ("transmission_line.yaml", {"n": 4}, None),
    "constant_mass": ("two_mass_relative.yaml", None, None),
    "first_order": ("first_order/example_2_18.yaml", None, None),
}


@pytest.fixture(scope="module", params=sorted(CASES))
def pair(request: pytest.FixtureRequest, tmp_path_factory: pytest.TempPathFactory) -> Any:
    """(compiled entry, NumPy module) of one case, emitted from the same Equations."""
    file, overrides, form = CASES[request.param]
    eqs = eomgen.load(REPO / "systems" / file, overrides).derive(form)
    folder = tmp_path_factory.mktemp(request.param)
    for path, text in generated_files(eqs, folder, ("numpy",)).items():
        path.parent.mkdir(parents=True, exist_ok=True)
        path.write_text(text, encoding="utf-8")
    module = _import(folder / eqs.name / f"{eqs.name}.py", f"{eqs.name}_{request.param}")
    return eomgen.compile(eqs), module


def _states(module: ModuleType, count: int, seed: int) -> tuple[np.ndarray, ...]:
    rng = np.random.default_rng(seed)
    x = rng.uniform(0.2, 0.9, size=(count, module.NX))
    t = rng.uniform(0.0, 2.0, size=count)
    p = module.DEFAULT_PARAMETERS * rng.uniform(0.8, 1.2, size=(count, module.NP))
    u = rng.uniform(-1.0, 1.0, size=(count, module.NU))
    return t, x, p, u


def _close(got: np.ndarray, want: np.ndarray) -> None:
    assert got.shape == want.shape
    if want.size == 0:  # a first-order system has no z; a system without outputs no y
        return
    scale = np.maximum(np.max(np.abs(want), axis=-1, keepdims=True), 1e-300)
    assert np.all(np.abs(got - want) <= 1e-12 * scale)


def test_one_state_matches_numpy(pair: tuple[CompiledModel, ModuleType]) -> None:
    model, module = pair
    t, x, p, u = _states(module, 6, 1)
    for k in range(len(x)):
        uk = u[k] if module.NU else None
        _close(model.rhs(t[k], x[k], p[k], uk), module.rhs(t[k], x[k], p[k], uk))
        _close(model.outputs(t[k], x[k], p[k], uk), module.outputs(t[k], x[k], p[k], uk))
        dxdt, z = module.solve(t[k], x[k], p[k], uk)
        _close(model.solve(t[k], x[k], p[k], uk), np.concatenate([dxdt, z]))
        if module.NZ:
            _close(model.forcing(t[k], x[k], p[k], uk), module.forcing(t[k], x[k], p[k], uk))
            mass = module.mass_matrix(t[k], x[k], p[k], uk)
            _close(model.mass_matrix(t[k], x[k], p[k], uk).ravel(), mass.ravel())
    _close(model.rhs(0.5, x[0]), module.rhs(0.5, x[0]))  # default p, zero u


def test_batch_matches_numpy_with_shared_and_per_row_arguments(
    pair: tuple[CompiledModel, ModuleType],
) -> None:
    model, module = pair
    t, x, p, u = _states(module, 40, 2)
    uu = u if module.NU else None
    _close(model.rhs_batch(t, x, p, uu), module.rhs(t, x, p, uu))
    _close(model.outputs_batch(t, x, p, uu), module.outputs(t, x, p, uu))
    dxdt, z = module.solve(t, x, p, uu)
    _close(model.solve_batch(t, x, p, uu), np.concatenate([dxdt, z], axis=1))
    shared_u = u[0] if module.NU else None
    _close(
        model.rhs_batch(0.25, x, p[0], shared_u),
        module.rhs(0.25, x, p[0], shared_u),
    )


def test_jacobians_match_numpy_and_their_pattern(pair: tuple[CompiledModel, ModuleType]) -> None:
    """The compiled entry's Jacobians: the header's pattern is the module's, the entries agree
    with the NumPy module's at one state and in a batch, and jacobian / jacobian_sparse place
    them at that pattern."""
    model, module = pair
    t, x, p, u = _states(module, 5, 4)
    uu = u if module.NU else None
    for wrt, columns in (("x", module.NX), ("u", module.NU), ("p", module.NP)):
        rows, cols = model.pattern(wrt)
        assert np.array_equal(rows, getattr(module, f"JAC_{wrt.upper()}_ROWS"))
        assert np.array_equal(cols, getattr(module, f"JAC_{wrt.upper()}_COLS"))
        want = np.asarray(getattr(module, f"jacobian_{wrt}")(t, x, p, uu))
        _close(model.jacobian_batch(t, x, p, uu, wrt), want)
        uk = u[0] if module.NU else None
        dense = model.jacobian(t[0], x[0], p[0], uk, wrt)
        assert dense.shape == (module.NX, columns)
        _close(dense[rows, cols], want[0])
        mask = np.ones_like(dense, dtype=bool)
        mask[rows, cols] = False
        assert not np.any(dense[mask])
        assert np.array_equal(model.jacobian_sparse(t[0], x[0], p[0], uk, wrt).toarray(), dense)
    with pytest.raises(ValueError, match="wrt must be one of x, u, p"):
        model.jacobian(0.0, x[0], wrt="q")
    with pytest.raises(ValueError, match="wrt must be one of x, u, p"):
        model.jacobian_sparse(0.0, x[0], wrt="t")
    with pytest.raises(ValueError, match="function must be one of rhs, outputs"):
        model.evaluate("nope", 0.0, x)


def test_threads_share_the_library_but_not_the_buffers(
    pair: tuple[CompiledModel, ModuleType],
) -> None:
    model, module = pair
    t, x, p, _ = _states(module, 4, 3)
    want = [module.rhs(t[k], x[k], p[k]) for k in range(4)]
    wrong: list[int] = []

    def work(k: int) -> None:
        for _ in range(300):
            if not np.array_equal(model.rhs(t[k], x[k], p[k]), model.rhs(t[k], x[k], p[k])):
                wrong.append(k)
            if np.max(np.abs(model.rhs(t[k], x[k], p[k]) - want[k])) > 1e-12 * np.max(
                np.abs(want[k])
            ):
                wrong.append(k)

    threads = [threading.Thread(target=work, args=(k,)) for k in range(4)]
    for thread in threads:
        thread.start()
    for thread in threads:
        thread.join()
    assert wrong == []


@pytest.fixture(scope="module")
def spring() -> CompiledModel:
    return eomgen.compile(REPO / "systems" / "spring_pendulum.yaml")


@pytest.mark.parametrize(
    ("x", "error", "words"),
    [
        (np.zeros(3), ValueError, "x must have shape (4,)"),
        (np.zeros((1, 4)), ValueError, "x must have shape (4,)"),
        (0.0, ValueError, "x must have shape (4,)"),
        (np.zeros(4, dtype=complex), ValueError, "real"),
        (["a", "b", "c", "d"], TypeError, "real numbers"),
        ([[1.0], [1.0, 2.0]], ValueError, "array of real numbers"),
    ],
)
def test_bad_arguments_are_refused_by_name(
    spring: CompiledModel, x: Any, error: type[Exception], words: str
) -> None:
    with pytest.raises(error, match=words.replace("(", r"\(").replace(")", r"\)")):
        spring.rhs(0.0, x)


def test_bad_batch_shapes_are_refused(spring: CompiledModel) -> None:
    x = np.zeros((5, 4))
    with pytest.raises(ValueError, match=r"x must have shape \(k, 4\)"):
        spring.rhs_batch(0.0, np.zeros(4))
    with pytest.raises(ValueError, match=r"t must have shape \(\) or \(5,\)"):
        spring.rhs_batch(np.zeros(4), x)
    with pytest.raises(ValueError, match=r"p must have shape \(4,\) or \(5, 4\)"):
        spring.rhs_batch(0.0, x, np.zeros((3, 4)))
    with pytest.raises(ValueError, match=r"p must have shape \(4,\)"):
        spring.rhs(0.0, x[0], np.zeros(3))


def test_singular_mass_matrix_raises_and_names_the_row(spring: CompiledModel) -> None:
    x = np.array([[0.2, 0.3, 0.0, 0.1], [-1.0, 0.3, 0.0, 0.1], [-1.0, 0.1, 0.0, 0.0]])
    with pytest.raises(np.linalg.LinAlgError, match="at 2 of 3 states, the first at row 1"):
        spring.rhs_batch(0.0, x)  # r0 = 1: at r = -1 the bob sits on the pivot
    with pytest.raises(np.linalg.LinAlgError, match="singular"):
        spring.rhs(0.0, x[1])
    values, failed, first = spring.evaluate("rhs", 0.0, x)
    assert (failed, first) == (2, 1) and np.all(np.isfinite(values[0]))


def test_the_library_is_cached_by_the_header_hash(spring: CompiledModel) -> None:
    again = eomgen.compile(REPO / "systems" / "spring_pendulum.yaml")
    assert again.library == spring.library
    changed = eomgen.compile(REPO / "systems" / "spring_pendulum.yaml", overrides={"k": 41.0})
    assert changed.library != spring.library  # a new default value is a new header


def test_every_optimisation_level_gives_the_same_bits(monkeypatch: pytest.MonkeyPatch) -> None:
    """The suite compiles at -O0 (conftest); users get -O2. The libraries are cached apart,
    and the rolling disc's rhs, outputs and Jacobian agree bit for bit at random states."""
    path = REPO / "systems" / "rolling_disc.yaml"
    eqs = eomgen.load(path).derive("minimal")
    monkeypatch.setenv("EOMGEN_OPTIMIZE", "0")
    plain = eomgen.compile(eqs)
    monkeypatch.setenv("EOMGEN_OPTIMIZE", "2")
    optimised = eomgen.compile(eqs)
    assert plain.library != optimised.library
    rng = np.random.default_rng(3)
    for _ in range(8):
        x = rng.uniform(0.2, 0.9, eqs.nx)
        for name in ("rhs", "outputs", "jacobian"):
            a, b = getattr(plain, name)(0.3, x), getattr(optimised, name)(0.3, x)
            assert np.array_equal(a, b), name


def test_a_bad_optimisation_level_is_refused(monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.setenv("EOMGEN_OPTIMIZE", "fast")
    with pytest.raises(SpecError) as info:
        eomgen.compile(REPO / "systems" / "spring_pendulum.yaml", overrides={"k": 43.0})
    assert "EOMGEN_OPTIMIZE='fast'" in info.value.message


def test_system_compile_takes_a_form() -> None:
    system = eomgen.load(REPO / "systems" / "sleigh.yaml")
    model = system.compile("minimal")
    assert model.shape.name == "sleigh_minimal"
    assert model.shape.state_names == ("x", "y", "psi", "u", "omega")


# -- the header's exported definitions ------------------------------------------------------

DRIVER = """#include <stdio.h>
#include "spring_pendulum.h"
int other_unit(void);
int main(void)
{
    double p[SPRING_PENDULUM_NP] = SPRING_PENDULUM_DEFAULT_PARAMETERS, x[4] = {0.1, 0.2, 0.3, 0.4};
    double dxdt[SPRING_PENDULUM_NX];
    if (spring_pendulum_rhs(0.0, x, p, 0, dxdt) != 0) return 1;
    printf("%.17g %d\\n", dxdt[2], other_unit());
    return 0;
}
"""
OTHER = """#include "spring_pendulum.h"
int other_unit(void) { return SPRING_PENDULUM_NX; }
"""


@pytest.mark.parametrize("language", ["c", "c++"])
def test_implementation_opt_in_links_across_units_and_exports(
    tmp_path: Path, language: str
) -> None:
    """One unit defines SPRING_PENDULUM_IMPLEMENTATION (external definitions), another includes
    the header plainly (its own static inline copies): the program links and runs, and a shared
    library built with the opt-in exports the functions to ctypes."""
    header = REPO / "generated" / "spring_pendulum" / "spring_pendulum.h"
    (tmp_path / header.name).write_bytes(header.read_bytes())
    main = tmp_path / "main.c"
    main.write_text("#define SPRING_PENDULUM_IMPLEMENTATION\n" + DRIVER, encoding="utf-8")
    other = tmp_path / "other.c"
    other.write_text(OTHER, encoding="utf-8")
    cc = compiler() if language == "c" else shutil.which("g++") or pytest.skip("no g++")
    flags = ["-std=c99"] if language == "c" else ["-x", "c++", "-std=c++11"]
    warnings = ["-Wall", "-Wextra", "-Wpedantic", "-Werror", "-ffp-contract=off"]
    exe = tmp_path / "main"
    built = subprocess.run(
        [cc, *flags, *warnings, str(main), str(other), "-o", str(exe), "-lm"],
        capture_output=True,
        text=True,
    )
    assert built.returncode == 0, built.stderr
    ran = subprocess.run([str(exe)], capture_output=True, text=True, check=True)
    model = eomgen.compile(REPO / "systems" / "spring_pendulum.yaml")
    want = model.rhs(0.0, [0.1, 0.2, 0.3, 0.4])[2]
    value, size = ran.stdout.split()
    assert float(value) == want and size == "4"
    library = tmp_path / "libspring.so"
    unit = tmp_path / "unit.c"
    unit.write_text(f'#define SPRING_PENDULUM_IMPLEMENTATION\n#include "{header.name}"\n')
    shared = subprocess.run(
        [cc, *flags, *warnings, "-fPIC", "-shared", str(unit), "-o", str(library), "-lm"],
        capture_output=True,
        text=True,
    )
    assert shared.returncode == 0, shared.stderr
    lib = ctypes.CDLL(str(library))
    for function in ("rhs", "outputs", "mass_matrix", "forcing", "solve", "default_parameters"):
        assert hasattr(lib, f"spring_pendulum_{function}")


def test_a_plain_include_exports_nothing(tmp_path: Path) -> None:
    header = REPO / "generated" / "spring_pendulum" / "spring_pendulum.h"
    (tmp_path / header.name).write_bytes(header.read_bytes())
    source = tmp_path / "plain.c"
    source.write_text(OTHER, encoding="utf-8")
    library = tmp_path / "libplain.so"
    subprocess.run(
        [compiler(), "-std=c99", "-fPIC", "-shared", str(source), "-o", str(library), "-lm"],
        check=True,
    )
    assert not hasattr(ctypes.CDLL(str(library)), "spring_pendulum_rhs")


def test_the_documented_example_runs(monkeypatch: pytest.MonkeyPatch) -> None:
    """The Python example of docs/emitted-code.md, run as printed from the repository root."""
    text = (REPO / "docs" / "emitted-code.md").read_text(encoding="utf-8")
    blocks = [b for b in text.split("```python\n")[1:] if "eomgen.compile(" in b]
    assert len(blocks) == 1
    monkeypatch.chdir(REPO)
    scope: dict[str, Any] = {}
    exec(compile(blocks[0].split("```")[0], "emitted-code.md", "exec"), scope)  # our own doc
    assert scope["rates"].shape == (10_000, 4)
    want = scope["model"].rhs(0.0, scope["states"][17])
    assert np.array_equal(scope["rates"][17], want)


def test_nan_in_gives_nan_out_as_in_numpy(spring: CompiledModel) -> None:
    """A state with NaN (or a NaN parameter) gives NaN, as the NumPy module does; a truly
    singular M among them is still reported, at its own row."""
    x = np.array([[0.2, 0.3, 0.0, 0.1], [np.nan, 0.3, 0.0, 0.1], [-1.0, 0.3, 0.0, 0.1]])
    assert np.all(np.isnan(spring.rhs(0.0, x[1])))
    assert np.all(np.isnan(spring.rhs(0.0, x[0], [np.nan, 40.0, 1.0, 9.81])))
    values, failed, first = spring.evaluate("rhs", 0.0, x)
    assert (failed, first) == (1, 2)
    assert np.all(np.isfinite(values[0])) and np.all(np.isnan(values[1]))
    assert np.array_equal(values[0], spring.rhs(0.0, x[0]))
    per_row_p = np.tile([1.0, 40.0, 1.0, 9.81], (3, 1))
    per_row_p[0, 1] = np.inf
    values, failed, first = spring.evaluate("rhs", np.zeros(3), x, per_row_p)
    assert (failed, first) == (1, 2) and np.all(np.isnan(values[:2]))
    with pytest.raises(np.linalg.LinAlgError, match="the first at row 2"):
        spring.rhs_batch(0.0, x)
