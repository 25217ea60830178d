"""The emitted NumPy solve: the written-out LDLᵀ on arrays of states (eomgen.emit.ldl) against
numpy.linalg.solve, batches taken in blocks against one state at a time, the LU paths, and
LinAlgError for a singular M."""

from __future__ import annotations

from pathlib import Path
from types import ModuleType

import numpy as np
import pytest
from conftest import REPO

import eomgen.emit.ldl
from eomgen.api import generated_files, load
from eomgen.check.runner import _import
from eomgen.emit.ldl import ldl_numpy_lines

GOLDEN = REPO / "generated"


def _golden(name: str) -> ModuleType:
    return _import(GOLDEN / name / f"{name}.py", f"{name}_solve_test")


def _emitted(tmp_path: Path, system: str, form: str | None, tag: str) -> ModuleType:
    eqs = load(REPO / "systems" / f"{system}.yaml").derive(form)
    files = generated_files(eqs, tmp_path / tag, ("numpy",))
    ((path, text),) = files.items()
    path.parent.mkdir(parents=True, exist_ok=True)
    path.write_text(text)
    return _import(path, f"{eqs.name}_{tag}")


def _sparse_system(
    rng: np.random.Generator, n: int, m: int, batch: int
) -> tuple[np.ndarray, list[tuple[int, int]]]:
    """A batch of [[M, Aᵀ], [A, 0]] with M sparse SPD (n x n) and A (m x n) of full row rank,
    with the same structure in every state; returns the matrices and their non-zero cells."""
    mask = np.triu(rng.random((n, n)) < 0.4, 1)
    mask = mask | mask.T | np.eye(n, dtype=bool)
    rows = np.zeros((m, n), dtype=bool)
    for i in range(m):
        rows[i, rng.choice(n, size=2, replace=False)] = True
    cells = [(i, j) for i in range(n) for j in range(n) if mask[i, j]]
    cells += [(n + i, j) for i in range(m) for j in range(n) if rows[i, j]]
    cells += [(j, n + i) for i in range(m) for j in range(n) if rows[i, j]]
    matrices = np.zeros((batch, n + m, n + m))
    for s in range(batch):
        g = rng.standard_normal((n, n)) * mask
        matrices[s, :n, :n] = g @ g.T * mask + n * np.eye(n)  # diagonally dominant, masked
        a = rng.standard_normal((m, n)) * rows
        matrices[s, n:, :n], matrices[s, :n, n:] = a, a.T
    return matrices, cells


def _run(lines: list[str], matrices: np.ndarray, b: np.ndarray, module: ModuleType) -> dict:
    """Execute the statements with one array per cell (states along the last axis)."""
    names: dict = {"_inverse_pivot": module._inverse_pivot, "_WrongSign": module._WrongSign}
    size = matrices.shape[-1]
    for i in range(size):
        names[f"_F{i}"] = b[:, i].copy()
        for j in range(i, size):
            names[f"_M{i}_{j}"] = matrices[:, i, j].copy()
    before = {k: v.copy() for k, v in names.items() if k.startswith(("_M", "_F"))}
    exec("\n".join(lines), names)
    assert all(np.array_equal(names[k], v) for k, v in before.items())  # the LU fallback reads them
    return names


@pytest.mark.parametrize("seed", range(6))
def test_numpy_ldl_solves_sparse_saddle_point_batches(seed: int) -> None:
    rng = np.random.default_rng(seed)
    n, m, batch = 3 + seed, seed % 3, 40
    matrices, cells = _sparse_system(rng, n, m, batch)
    b = rng.standard_normal((batch, n + m))
    lines = ldl_numpy_lines(n + m, n, cells, [(0, n + m)])
    assert lines is not None
    factor, (solve,) = lines
    names = _run(factor + solve, matrices, b, _golden("n_link_pendulum"))
    got = np.stack([names[f"_z{i}"] for i in range(n + m)], axis=-1)
    want = np.linalg.solve(matrices, b[..., None])[..., 0]
    assert np.max(np.abs(got - want)) <= 1e-12 * np.max(np.abs(want))


def test_numpy_ldl_refuses_a_pivot_of_the_wrong_sign() -> None:
    rng = np.random.default_rng(11)
    matrices, cells = _sparse_system(rng, 4, 1, 10)
    matrices[3, 0, 0] = -1.0  # one indefinite state in the batch
    lines = ldl_numpy_lines(5, 4, cells, [(0, 5)])
    assert lines is not None
    module = _golden("n_link_pendulum")
    with pytest.raises(module._WrongSign):
        _run(lines[0], matrices, np.ones((10, 5)), module)


@pytest.mark.parametrize(
    "name",
    [
        "n_link_pendulum",
        "rolling_disc",
        "rolling_disc_hamilton",
        "spring_pendulum",
        "two_mass_relative",
    ],
)
def test_a_batch_in_blocks_matches_one_state_at_a_time(name: str) -> None:
    """Leading shape (3, 1500) > CHUNK, per-state t, p and u: each state as if alone."""
    module = _golden(name)
    rng = np.random.default_rng(5)
    shape = (3, 1500)
    x = rng.uniform(0.2, 1.2, (*shape, module.NX))
    t = rng.uniform(0.0, 2.0, shape)
    p = module.DEFAULT_PARAMETERS * rng.uniform(0.9, 1.1, (*shape, module.NP))
    u = rng.uniform(-1.0, 1.0, (*shape, module.NU))
    dxdt, z = module.solve(t, x, p, u)
    assert dxdt.shape == x.shape and z.shape == (*shape, module.NZ)
    for index in [(0, 0), (1, 777), (2, 1499)]:
        one_dx, one_z = module.solve(float(t[index]), x[index], p[index], u[index])
        assert np.allclose(one_dx, dxdt[index], rtol=1e-14, atol=0.0)
        assert np.allclose(one_z, z[index], rtol=1e-14, atol=0.0)
    shared = module.rhs(0.5, x, module.DEFAULT_PARAMETERS)  # p and u shared by the batch
    alone = module.rhs(0.5, x[1, 3], module.DEFAULT_PARAMETERS)
    assert np.allclose(shared[1, 3], alone, rtol=1e-14, atol=0.0)
    assert module.rhs(0.0, x[:0]).shape == (0, 1500, module.NX)


@pytest.mark.parametrize(
    ("system", "form"),
    [("n_link_pendulum", None), ("rolling_disc", None), ("rolling_disc", "hamilton")],
)
def test_the_lu_path_above_the_ldl_limit_agrees(
    system: str, form: str | None, tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    ldl = _emitted(tmp_path, system, form, "ldl")
    monkeypatch.setattr(eomgen.emit.ldl, "LDL_LIMIT", -1)
    lu = _emitted(tmp_path, system, form, "lu")
    assert "_inverse_pivot(_" in Path(ldl.__file__).read_text()
    assert "_inverse_pivot(_" not in Path(lu.__file__).read_text()
    x = np.random.default_rng(2).uniform(0.2, 1.2, (3000, ldl.NX))
    want, got = ldl.solve(0.3, x)[1], lu.solve(0.3, x)[1]
    assert np.max(np.abs(got - want)) <= 1e-12 * np.max(np.abs(want))


def test_singular_mass_matrix_raises_linalgerror() -> None:
    """Dense M (LDLᵀ pivot 0, then LU) and diagonal M, alone and inside a batch."""
    dense = _golden("pendulum_free_pivot")
    p = np.array([1.0, 0.0, 0.8, 9.81])  # no carriage mass: M is singular at theta = 0
    singular = np.array([0.0, 0.0, 0.1, 0.2])
    batch = np.tile([0.0, 0.4, 0.1, 0.2], (5000, 1))
    assert np.all(np.isfinite(dense.rhs(0.0, batch, p)))
    batch[4321] = singular
    for x in (singular, batch):
        with pytest.raises(np.linalg.LinAlgError):
            dense.rhs(0.0, x, p)
    diagonal = _golden("spring_pendulum")
    p = np.array([1.0, 40.0, 1.0, 9.81])  # r0 = 1: at r = -1 the bob sits on the pivot
    with pytest.raises(np.linalg.LinAlgError):
        diagonal.rhs(0.0, np.array([-1.0, 0.3, 0.0, 0.1]), p)
