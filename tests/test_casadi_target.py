"""The casadi target against the compiled C: every system file in every applicable form emits a
module whose f, solve, mass_matrix, forcing and outputs agree with the C at random states, and
the printer covers the functions a system file may use."""

from __future__ import annotations

import contextlib
from pathlib import Path
from types import ModuleType

import numpy as np
import pytest
from conftest import FIRST_ORDER, REPO, SYSTEMS

import eomgen
from eomgen.derive.forms import applicable_forms
from eomgen.emit.layout import layout
from eomgen.emit.render import casadi_file
from eomgen.equations import Equations

casadi = pytest.importorskip("casadi")

STATES = 16
EPS = np.finfo(float).eps


def _emit(eqs: Equations, folder: Path) -> ModuleType:
    (path,) = eomgen.generate(eqs, "casadi", folder)
    assert path.name == casadi_file(eqs.name)
    return eomgen.load_module(path, f"{eqs.name}_casadi_test")


def _columns(function: object, count: int, *args: np.ndarray) -> np.ndarray:
    """The casadi function of one column output at `count` states at once (Function.map),
    one state per row."""
    mapped = function.map(count)  # type: ignore[attr-defined]
    return np.array(mapped(*[a.T for a in args])).T.reshape(count, -1)


def _close(got: np.ndarray, want: np.ndarray, rtol: np.ndarray | float, what: str) -> None:
    """Each row of got equals that of want to rtol times the row's largest entry (or 1)."""
    scale = np.maximum(1.0, np.abs(want).max(axis=1, initial=0.0))
    error = np.abs(got - want).max(axis=1, initial=0.0) / scale
    worst = int(np.argmax(error / rtol)) if error.size else 0
    assert np.all(error <= rtol), f"{what}: relative error {error[worst]:.2e} at state {worst}"


def _condition(mass: np.ndarray, first_block: int) -> float:
    """cond(M), or cond(M₁₁) cond(M₂₂) of a form solved block by block (Equations.first_block)."""
    if mass.size == 0:
        return 1.0
    if not first_block:
        return float(np.linalg.cond(mass))
    first, second = mass[:first_block, :first_block], mass[first_block:, first_block:]
    return float(np.linalg.cond(first) * np.linalg.cond(second))


FORMS = [
    (path, form)
    for path in SYSTEMS + FIRST_ORDER
    for form in applicable_forms(eomgen.load(path).model)
]


@pytest.mark.slow
@pytest.mark.parametrize("path,form", FORMS, ids=[f"{p.stem}-{f}" for p, f in FORMS])
def test_the_casadi_module_agrees_with_the_compiled_c(
    path: Path, form: str, tmp_path: Path
) -> None:
    eqs = eomgen.load(path).derive(form)
    module = _emit(eqs, tmp_path)
    model = eomgen.compile(eqs)
    assert (
        eqs.nx,
        eqs.nz,
        len(eqs.outputs),
        len(eqs.channels),
    ) == (module.NX, module.NZ, module.NY, module.NU)
    assert eqs.state_names == module.STATE_NAMES and tuple(eqs.outputs) == module.OUTPUT_NAMES
    p = np.array(module.DEFAULT_PARAMETERS).ravel()
    np.testing.assert_array_equal(p, np.array(model.shape.defaults, dtype=float))
    rng = np.random.default_rng(12)
    t = rng.uniform(0.0, 2.0, (STATES, 1))
    x = rng.uniform(-1.0, 1.0, (STATES, eqs.nx))
    u = rng.uniform(-1.0, 1.0, (STATES, len(eqs.channels)))
    ps = np.tile(p, (STATES, 1))
    values = np.full((STATES, eqs.nx + eqs.nz), np.nan)
    for i in range(STATES):  # a random state may make M singular or leave a function's domain
        with contextlib.suppress(np.linalg.LinAlgError):
            values[i] = model.solve(t[i, 0], x[i], p, u[i])
    keep = np.isfinite(values).all(axis=1)
    assert keep.sum() >= STATES // 2, "too few states where the C has a solution"
    t, x, u, ps, values = t[keep], x[keep], u[keep], ps[keep], values[keep]
    n, nz = len(x), eqs.nz
    args = (t, x, u, ps)
    mass = model.batch("mass_matrix", t[:, 0], x, p, u)
    blocks = np.array(module.mass_matrix.map(n)(*[a.T for a in args]))  # NZ x (n NZ)
    got_mass = blocks.reshape(nz, n, nz).transpose(1, 0, 2).reshape(n, nz * nz)
    _close(got_mass, mass, 1e-12, "M")
    # a solve loses up to cond(M) eps: the tolerance of eomgen's own C-NumPy comparison; a
    # two-stage form solves its second block with a right-hand side from the first (Hamilton's
    # q̇), so the two blocks' condition numbers multiply
    conditions = np.array([_condition(m.reshape(nz, nz), eqs.first_block) for m in mass])
    solved = np.maximum(1e-12, 10 * conditions * EPS)
    _close(_columns(module.f, n, *args), values[:, : eqs.nx], solved, "f")
    solve = module.solve.map(n)(*[a.T for a in args])
    _close(np.array(solve[0]).T, values[:, : eqs.nx], solved, "solve: xdot")
    _close(np.array(solve[1]).T, values[:, eqs.nx :], solved, "solve: z")
    uses_z = layout(eqs)
    forcing = model.batch("forcing", t[:, 0], x, p, u)
    tolerance = solved if uses_z.forcing_uses_unknowns else 1e-12
    _close(_columns(module.forcing, n, *args), forcing, tolerance, "F")
    outputs = model.batch("outputs", t[:, 0], x, p, u)
    tolerance = solved if uses_z.uses_accelerations else 1e-12
    _close(_columns(module.outputs, n, *args), outputs, tolerance, "y")


SOLVES = [("rolling_disc", "multipliers"), ("sleigh", "hamilton"), ("rigid_body", "quasi")]


@pytest.mark.parametrize("name,form", SOLVES, ids=[f"{n}-{f}" for n, f in SOLVES])
def test_other_linear_solvers_and_sx_arguments(name: str, form: str, tmp_path: Path) -> None:
    """functions("qr") (CasADi's numeric sparse QR, MX only) agrees with the default
    symbolicqr; the default takes SX arguments and expands to an SX function."""
    eqs = eomgen.load(REPO / "systems" / f"{name}.yaml").derive(form)
    module = _emit(eqs, tmp_path)
    model = eomgen.compile(eqs)
    rng = np.random.default_rng(4)
    x = rng.uniform(-1.0, 1.0, (8, eqs.nx))
    u = np.zeros((8, len(eqs.channels)))
    p = np.array(module.DEFAULT_PARAMETERS).ravel()
    ps = np.tile(p, (8, 1))
    t = np.full((8, 1), 0.5)
    want = model.rhs_batch(0.5, x, p)
    conditions = np.array([np.linalg.cond(model.mass_matrix(0.5, s, p)) for s in x])
    tolerance = np.maximum(1e-12, 10 * conditions * EPS)
    qr = module.functions("qr").f
    expanded = module.f.expand()
    assert expanded.is_a("SXFunction")
    for f in (qr, expanded):
        _close(_columns(f, 8, t, x, u, ps), want, tolerance, str(f))
    symbols = casadi.SX.sym("x", eqs.nx)
    assert isinstance(module.f(0.5, symbols, u[0], p), casadi.SX)
