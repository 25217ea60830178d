"""Input checking of the emitted NumPy modules (issue 9, item 11).

Every public function takes lists and real arrays whose batch shapes broadcast, gives the numbers
of one state at a time, returns empty arrays for an empty batch, and refuses everything else with
a ValueError or TypeError that names the argument and its size constant (NX, NP, NU): never an
IndexError, never a silently wrong shape. NaN and Inf give NaN state by state, never an
exception; a singular M still raises numpy.linalg.LinAlgError."""

from __future__ import annotations

from collections.abc import Callable, Iterator
from types import ModuleType
from typing import Any

import numpy as np
import pytest
from conftest import REPO

import eomgen
from eomgen.api import generated_files
from eomgen.check.runner import _import
from eomgen.linear import base_form
from eomgen.linear.emit import linear_files

GOLDEN = [
    "rolling_disc_hamilton",  # Hamiltonian in two stages, with multipliers
    "sleigh",  # multiplier form, sparse LDLᵀ
    "pendulum_free_pivot",  # dense M, singular for a massless carriage
    "spring_pendulum",  # diagonal M
    "two_mass_relative",  # constant M
    "well_potential",  # no parameters
    "example_2_18",  # first_order: no parameters, NZ = 0
]
WITH_INPUTS = "transmission_line"  # emitted with n = 3: NU = 1
LINEAR = ["transmission_line_linear", "spring_pendulum_linear"]
FUNCTIONS = ["mass_matrix", "forcing", "solve", "rhs", "outputs"]
CONSTANT = {"x": "NX", "p": "NP", "u": "NU"}
Case = tuple[str, Any, Any, Any, Any]  # label, t, x, p, u


@pytest.fixture(scope="module")
def modules(tmp_path_factory: pytest.TempPathFactory) -> dict[str, ModuleType]:
    """The golden modules, transmission_line with n = 3 and two linear modules."""
    found = {
        name: _import(REPO / "generated" / name / f"{name}.py", f"{name}_inputs") for name in GOLDEN
    }
    folder = tmp_path_factory.mktemp("emitted")
    line = eomgen.load(REPO / "systems" / "transmission_line.yaml", {"n": 3}).derive()
    files = dict(generated_files(line, folder, ("numpy",)))
    files.update(linear_files(line, folder))
    spring = eomgen.load(REPO / "systems" / "spring_pendulum.yaml")
    files.update(linear_files(spring.derive(base_form(spring)), folder))
    for path, text in files.items():
        if path.suffix == ".py":
            path.parent.mkdir(parents=True, exist_ok=True)
            path.write_text(text, encoding="utf-8")
            found[path.stem] = _import(path, f"{path.stem}_inputs")
    assert found[WITH_INPUTS].NU == 1 and set(LINEAR) <= set(found)
    return found


CASES = [(m, f) for m in [*GOLDEN, WITH_INPUTS] for f in FUNCTIONS] + [
    (m, "matrices") for m in LINEAR
]


def _tuple(value: Any) -> tuple[np.ndarray, ...]:
    return tuple(value) if isinstance(value, tuple) else (value,)


def _reference(f: Callable[..., Any], t: Any, x: Any, p: Any, u: Any) -> tuple[np.ndarray, ...]:
    """f on each state of the broadcast batch alone (t a float, x, p and u float vectors)."""
    t, x, p, u = (np.asarray(a, dtype=float) for a in (t, x, p, u))
    shape = np.broadcast_shapes(t.shape, x.shape[:-1], p.shape[:-1], u.shape[:-1])
    t = np.broadcast_to(t, shape)
    x, p, u = (np.broadcast_to(a, shape + a.shape[-1:]) for a in (x, p, u))
    rows = [_tuple(f(float(t[i]), x[i], p[i], u[i])) for i in np.ndindex(shape)]
    if not rows:  # an empty batch: the shapes of one state's results
        one = _tuple(f(0.0, np.full(x.shape[-1], 0.5), np.ones(p.shape[-1]), np.zeros(u.shape[-1])))
        return tuple(np.empty(shape + r.shape) for r in one)
    return tuple(
        np.stack([r[k] for r in rows]).reshape(shape + rows[0][k].shape)
        for k in range(len(rows[0]))
    )


def _same(got: Any, want: tuple[np.ndarray, ...]) -> bool:
    """Equal shapes and dtype, equal values to rounding (a batch takes other code paths)."""
    got = _tuple(got)
    return len(got) == len(want) and all(
        isinstance(g, np.ndarray)
        and g.dtype == np.float64
        and g.shape == w.shape
        and np.allclose(g, w, rtol=1e-12, atol=1e-12 * float(np.max(np.abs(w), initial=1.0)))
        for g, w in zip(got, want)
    )


def _valid(module: ModuleType) -> Iterator[Case]:
    """Inputs that must be accepted."""
    rng = np.random.default_rng(3)
    x, p = rng.uniform(0.2, 1.2, module.NX), module.DEFAULT_PARAMETERS
    u = rng.uniform(-1.0, 1.0, module.NU)
    xs = rng.uniform(0.2, 1.2, (4, module.NX))
    ps = module.DEFAULT_PARAMETERS * rng.uniform(0.9, 1.1, (4, module.NP))
    us = rng.uniform(-1.0, 1.0, (4, module.NU))
    ts = rng.uniform(0.0, 2.0, 4)
    yield "one state", 0.3, x, p, u
    yield "lists", 0.3, list(x), list(p), list(u)
    yield "tuples, numpy.float64 t", np.float64(0.3), tuple(x), tuple(p), tuple(u)
    yield "int t", 1, x, p, u
    yield "0-d array t", np.array(0.5), x, p, u
    yield "int states", 0.3, np.arange(module.NX), p, u
    yield "float32", np.float32(0.5), x.astype(np.float32), p.astype(np.float32), u
    yield "non-contiguous", 0.3, np.repeat(x, 2)[::2], p, u
    yield "batch", 0.3, xs, p, u
    yield "batch of lists", 0.3, xs.tolist(), ps.tolist(), us.tolist()
    yield "per-state t, p and u", ts, xs, ps, us
    yield "one state at four times", ts, x, p, u
    yield "one state, four parameter sets", 0.3, x, ps, u
    yield "one state, four inputs", 0.3, x, p, us
    yield "outer product", 0.3, xs[:, None], ps[None, :3], u
    yield "2-d batch", ts.reshape(2, 2), xs.reshape(2, 2, -1), p, us.reshape(2, 2, -1)
    yield "t of shape (1,)", ts[:1], xs, p, u
    yield "empty batch", 0.3, xs[:0], p, u
    yield "empty batch inside a 2-d one", 0.3, np.empty((3, 0, module.NX)), p, u
    yield "empty parameter batch", 0.3, x, ps[:0], u
    yield "empty t", ts[:0], x, p, u
    yield "p and u None", 0.3, x, None, None


def _accepted(value: Any, size: int) -> bool:
    """Whether value happens to be a valid argument of last axis `size` (skipped as invalid)."""
    try:
        a = np.asarray(value)
    except ValueError:
        return False
    return a.dtype.kind in "fiu" and a.ndim > 0 and a.shape[-1] == size


def _wrong(n: int) -> Iterator[tuple[str, Any]]:
    """Values of the wrong shape or dtype for an argument of last axis n."""
    yield "one too many", np.ones(n + 1)
    yield "one too many in a batch", np.ones((3, n + 1))
    yield "one too few", np.ones(max(n - 1, 0))
    yield "one too few in a batch", np.ones((2, max(n - 1, 0)))
    yield "a number", 0.5
    yield "a 0-d array", np.array(1.0)
    yield "the batch axis last", np.ones((n + 2, 1))
    yield "complex", np.ones(n, dtype=complex)
    yield "complex list", [1j] * max(n, 1)
    yield "strings", ["1.0"] * max(n, 1)
    yield "a string", "abc"
    yield "bytes", np.ones(n, dtype="S3")
    yield "bool", np.ones(n, dtype=bool)
    yield "object", np.array([1.0] * n, dtype=object)
    yield "None inside", [None] * max(n, 1)
    yield "a ragged list", [[1.0] * n, [1.0] * (n + 1)]
    yield "a dict", {"a": 1.0}
    yield "datetime", np.zeros(n, dtype="datetime64[s]")


def _invalid(module: ModuleType) -> Iterator[tuple[Case, tuple[str, ...]]]:
    """Inputs that must be refused, and the words their message must hold."""
    good = {"x": np.full(module.NX, 0.5), "p": module.DEFAULT_PARAMETERS, "u": np.zeros(module.NU)}
    for name, n in {"x": module.NX, "p": module.NP, "u": module.NU}.items():
        wrong = [*_wrong(n), *([("None", None)] if name == "x" else [])]
        for label, value in wrong:
            if not _accepted(value, n):
                args = {**good, name: value}
                case = (f"{name}: {label}", 0.3, args["x"], args["p"], args["u"])
                yield case, (f"{name} ", CONSTANT[name], f"(..., {n})")
    xs = np.full((3, module.NX), 0.5)
    p2, u2 = np.ones((2, module.NP)), np.ones((2, module.NU))
    yield ("x and p batches differ", 0.3, xs, p2, good["u"]), ("NX", "NP", "(3, ", "(2, ")
    yield ("x and u batches differ", 0.3, xs, good["p"], u2), ("NX", "NU", "(3, ", "(2, ")
    yield ("x and t batches differ", np.zeros(2), xs, good["p"], good["u"]), ("NX", "t (2,)")
    for label, t in [
        ("complex t", 1j),
        ("string t", "0.1"),
        ("bool t", True),
        ("None t", None),
        ("ragged t", [[0.0], [0.0, 1.0]]),
    ]:
        yield (label, t, good["x"], good["p"], good["u"]), ("t ",)


@pytest.mark.parametrize(("name", "function"), CASES)
def test_valid_inputs_give_the_numbers_of_one_state_at_a_time(
    name: str, function: str, modules: dict[str, ModuleType]
) -> None:
    module = modules[name]
    f = getattr(module, function)
    wrong = []
    for label, t, x, p, u in _valid(module):
        p_ref = module.DEFAULT_PARAMETERS if p is None else p
        u_ref = np.zeros(module.NU) if u is None else u
        if not _same(f(t, x, p, u), _reference(f, t, x, p_ref, u_ref)):
            wrong.append(label)
    assert not wrong, f"{name}.{function}: {wrong}"


@pytest.mark.parametrize(("name", "function"), CASES)
def test_invalid_inputs_raise_a_clear_error(
    name: str, function: str, modules: dict[str, ModuleType]
) -> None:
    module = modules[name]
    f = getattr(module, function)
    wrong = []
    count = 0
    for (label, t, x, p, u), words in _invalid(module):
        count += 1
        try:
            result = f(t, x, p, u)
        except (ValueError, TypeError) as error:
            message = str(error)
            if isinstance(error, np.linalg.LinAlgError) or not all(w in message for w in words):
                wrong.append(f"{label}: {type(error).__name__}: {message}")
        except Exception as error:  # IndexError, say
            wrong.append(f"{label}: {type(error).__name__}: {error}")
        else:
            wrong.append(
                f"{label}: accepted, returned shapes {[np.shape(r) for r in _tuple(result)]}"
            )
    assert count > 40
    assert not wrong, f"{name}.{function}:\n" + "\n".join(wrong)


@pytest.mark.parametrize(("name", "function"), CASES)
def test_nan_and_inf_give_nan_state_by_state(
    name: str, function: str, modules: dict[str, ModuleType]
) -> None:
    """NaN or Inf in x, t, p or u: no exception, alone or in a batch, and the other states of
    the batch are as if alone (NumPy may warn, as for any NaN)."""
    module = modules[name]
    f = getattr(module, function)
    rng = np.random.default_rng(8)
    t = np.full(6, 0.3)
    x = rng.uniform(0.2, 1.2, (6, module.NX))
    p = np.tile(module.DEFAULT_PARAMETERS, (6, 1))
    u = np.zeros((6, module.NU))
    x[1] = np.nan
    x[2, 0] = np.inf
    t[3] = np.nan
    p[4, :1] = np.nan
    u[5, :1] = -np.inf
    with np.errstate(all="ignore"):
        got = _tuple(f(t, x, p, u))
        for i in range(1, 6):
            _tuple(f(float(t[i]), x[i], p[i], u[i]))
        alone = _tuple(f(float(t[0]), x[0], p[0], u[0]))
    assert all(g.shape[:1] == (6,) for g in got)
    assert _same(tuple(g[0] for g in got), alone)
    if function in ("rhs", "solve"):
        assert np.isnan(got[0][1]).any()


@pytest.mark.parametrize(
    ("name", "p", "x"),
    [
        ("pendulum_free_pivot", [1.0, np.nan, 0.8, 9.81], [0.0, 0.0, 0.0, 0.0]),  # LDLᵀ, then LU
        ("two_mass_relative", [np.nan, 1.0, 1.0, 1.0], [0.5, 0.5, 0.5, 0.5]),  # constant M
        ("sleigh", [np.inf, 0.1, 0.1, 2.0, 1.99], [0.1, 0.2, 0.3, 0.4, 0.5, 0.6]),  # LDLᵀ, Inf
        ("two_mass_relative", [1.0, np.inf, 1.0, 1.0], [0.5, 0.5, 0.5, 0.5]),
    ],
)
def test_a_state_whose_m_is_not_finite_gets_nan(
    name: str, p: list[float], x: list[float], modules: dict[str, ModuleType]
) -> None:
    """Where M holds NaN or Inf the state gets NaN, as the C header returns 1 there: before,
    numpy.linalg.solve raised LinAlgError for some such M (NaN parameters) and an infinite
    mass gave finite accelerations."""
    module = modules[name]
    regular = [0.3] * module.NX
    with np.errstate(all="ignore"):
        assert not np.isfinite(module.mass_matrix(0.0, x, p)).all()
        one = module.rhs(0.0, x, p)
        batch = module.rhs(0.0, [x, regular], [p, module.DEFAULT_PARAMETERS])
    assert np.isnan(one[module.NQ :]).all() and np.isnan(batch[0, module.NQ :]).all()
    assert _same(batch[1], (module.rhs(0.0, regular),))  # the LU path for both, not the LDLᵀ


def test_a_singular_m_raises_linalgerror_beside_nan_states(modules: dict[str, ModuleType]) -> None:
    """The NaN states of a batch do not hide a singular M at a finite state, nor cause one."""
    module = modules["pendulum_free_pivot"]
    p = np.array([1.0, 0.0, 0.8, 9.81])  # no carriage mass: M is singular at theta = 0
    x = np.tile([0.0, 0.4, 0.1, 0.2], (5, 1))
    x[1] = np.nan
    with np.errstate(all="ignore"):
        assert np.isnan(module.rhs(0.0, x, p)[1]).all()
        assert np.isfinite(module.rhs(0.0, x[[0, 2, 3, 4]], p)).all()
        x[3, 0] = 0.0
        x[3, 1] = 0.0
        with pytest.raises(np.linalg.LinAlgError):
            module.rhs(0.0, x, p)
