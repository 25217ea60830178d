"""The emitted sparse Jacobians ∂ẋ/∂x, ∂ẋ/∂u and ∂ẋ/∂p (eomgen.emit.jacobian) of every system
in systems/ and every form it has: the NumPy values against central differences of the emitted
NumPy rhs, Richardson-extrapolated, and the C values and pattern against the NumPy ones.

Differences: D(h) = (f(w + h) − f(w − h))/2h and R = (4 D(h/2) − D(h))/3 with h = 1e-3 s, s = |w|
(1 where w = 0), have a truncation error of order h⁴ f⁽⁵⁾, about 1e-12 of f's own size, and a
rounding error of about 3 ε |f| / h ~ 1e-12 |f| / s, so R matches the Jacobian to about 1e-11 of
the row's size |f_i| + Σ_j |J_ij| s_j (the change of f_i over relative changes of the w_j); the
tolerance, 1e-8 of that size, leaves a margin for large higher derivatives, and grows with
cond(M) where the rhs's own rounding in its solve dominates (difference_tol). C and NumPy run
the same arithmetic but for the solve of M (LDLᵀ or LU in C, LAPACK in NumPy): 1e-12 of the row's
largest entry, or 10 cond(M) ε of the larger of the row's and the column's largest entry (the
solve of M Y = G mixes the rows of a column: an entry near zero in a row of small entries is
rounded as the column's large ones; the ball on the turntable's ∂ṗ/∂a, Hamiltonian form: 2e-12
on a row of 1.5 in a column of 1.5e3). A row's size is at least FLOOR of the largest row's
(floored).
Measured: errors up to 4e-9 against the differences (the ball on the turntable, Hamiltonian
form, cond(M) ≈ 2e3: tolerance 2.2e-8) and up to 1.4e-12 between C and NumPy (the rolling disc,
cond(M) ≈ 1.4e4: tolerance 3e-11).
"""

from __future__ import annotations

import ctypes
import hashlib
import importlib.util
from collections.abc import Iterator
from dataclasses import dataclass
from pathlib import Path
from types import ModuleType

import numpy as np
import pytest
from conftest import FIRST_ORDER, REPO, SYSTEMS

import eomgen.emit.jacobian
import eomgen.emit.ldl
from eomgen.api import generated_files, load
from eomgen.check import native
from eomgen.derive.forms import applicable_forms
from eomgen.emit.jacobian import jacobian_plan
from eomgen.equations import Equations

SLOW = {"transmission_line", "caldeira_leggett"}  # 500-state systems: render and compile > 10 s
ARGUMENTS = ("x", "u", "p")
STATES = 3  # random states per system and form
DIFFERENCE_TOL = 1e-8  # plus the rounding of the solve, see difference_tol
AGREEMENT_TOL = 1e-12  # or 10 cond(M) ε, the checker's rule for C against NumPy
EPS = float(np.finfo(float).eps)
FLOOR = 1e-3
COLUMNS = 64  # columns differenced per call of rhs (bounds the memory of a 1000-state system)

WRAPPER = """#include "{name}.h"
#define EXPORT __attribute__((visibility("default")))
EXPORT int jacobian(int which, int count, const double *t, const double *x, const double *p,
                    const double *u, double *out)
{{
    int k, status = 0;
    const int nnz[3] = {{ {upper}_JAC_X_NNZ, {upper}_JAC_U_NNZ, {upper}_JAC_P_NNZ }};
    for (k = 0; k < count; ++k) {{
        const double *xk = x + k * {upper}_NX, *uk = u + k * ({upper}_NU > 0 ? {upper}_NU : 1);
        double *values = out + k * (nnz[which] > 0 ? nnz[which] : 1);
        int s = which == 0 ? {name}_jacobian_x(t[k], xk, p, uk, values)
              : which == 1 ? {name}_jacobian_u(t[k], xk, p, uk, values)
              : {name}_jacobian_p(t[k], xk, p, uk, values);
        if (s != 0) status = s;
    }}
    return status;
}}
EXPORT void pattern(int which, int *rows, int *cols, int *row_start)
{{
    const int nnz[3] = {{ {upper}_JAC_X_NNZ, {upper}_JAC_U_NNZ, {upper}_JAC_P_NNZ }};
    const int *r = which == 0 ? {name}_jac_x_rows : which == 1 ? {name}_jac_u_rows : {name}_jac_p_rows;
    const int *c = which == 0 ? {name}_jac_x_cols : which == 1 ? {name}_jac_u_cols : {name}_jac_p_cols;
    const int *s = which == 0 ? {name}_jac_x_row_start : which == 1 ? {name}_jac_u_row_start
                 : {name}_jac_p_row_start;
    int k;
    for (k = 0; k < nnz[which]; ++k) {{ rows[k] = r[k]; cols[k] = c[k]; }}
    for (k = 0; k <= {upper}_NX; ++k) row_start[k] = s[k];
}}
"""


@dataclass(frozen=True)
class Emitted:
    """One system in one form: its Equations, NumPy module and compiled C Jacobians."""

    eqs: Equations
    module: ModuleType
    library: ctypes.CDLL

    def c_values(self, which: str, t: float, x: np.ndarray, p: np.ndarray, u: np.ndarray) -> tuple:
        """The C Jacobian `which` at the states x (k, NX): (values (k, nnz), status)."""
        nnz = getattr(self.module, f"JAC_{which.upper()}_NNZ")
        count = len(x)
        out = np.zeros((count, max(nnz, 1)))
        arrays = [
            np.full(count, t),
            np.ascontiguousarray(x, dtype=float),
            np.ascontiguousarray(p if p.size else np.zeros(1), dtype=float),
            np.ascontiguousarray(u if u.shape[-1] else np.zeros((count, 1)), dtype=float),
            out,
        ]
        pointers = [ctypes.c_void_p(a.ctypes.data) for a in arrays]
        status = self.library.jacobian(ARGUMENTS.index(which), count, *pointers)
        return out[:, :nnz], status

    def c_pattern(self, which: str) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        nnz = getattr(self.module, f"JAC_{which.upper()}_NNZ")
        rows, cols = np.zeros(max(nnz, 1), np.intc), np.zeros(max(nnz, 1), np.intc)
        start = np.zeros(self.module.NX + 1, np.intc)
        self.library.pattern(
            ARGUMENTS.index(which), *(ctypes.c_void_p(a.ctypes.data) for a in (rows, cols, start))
        )
        return rows[:nnz], cols[:nnz], start


def _import(path: Path, name: str) -> ModuleType:
    spec = importlib.util.spec_from_file_location(f"jacobians_{name}", path)
    assert spec is not None and spec.loader is not None
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


def emit(eqs: Equations, folder: Path) -> Emitted:
    """Write both targets of `eqs` into `folder`, import the module and compile the header once
    (kept in eomgen's private build folder under the digest of header and wrapper)."""
    files = generated_files(eqs, folder)
    for path, text in files.items():
        path.parent.mkdir(parents=True, exist_ok=True)
        path.write_text(text, encoding="utf-8")
    header = folder / eqs.name / f"{eqs.name}.h"
    source = WRAPPER.format(name=eqs.name, upper=eqs.name.upper())
    digest = hashlib.sha256(header.read_bytes() + source.encode()).hexdigest()[:16]
    library = native.build_folder() / f"{eqs.name}-jacobians-{digest}.so"
    if not library.exists():
        native.compile_library(header, source, library)
    lib = ctypes.CDLL(str(library))
    lib.jacobian.restype = ctypes.c_int
    module = _import(folder / eqs.name / f"{eqs.name}.py", eqs.name)
    return Emitted(eqs, module, lib)


def _cases() -> Iterator[object]:
    for path in [*SYSTEMS, *FIRST_ORDER]:
        for form in applicable_forms(load(path).model):
            marks = [pytest.mark.slow] if path.stem in SLOW else []
            yield pytest.param((path, form), id=f"{path.stem}-{form}", marks=marks)


@pytest.fixture(scope="module", params=list(_cases()))
def emitted(request: pytest.FixtureRequest, tmp_path_factory: pytest.TempPathFactory) -> Emitted:
    path, form = request.param
    return emit(load(path).derive(form), tmp_path_factory.mktemp("jacobians"))


def states(module: ModuleType, seed: int = 0) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Random states away from the coordinate singularities of systems/ (coordinates in
    [0.5, 1.5], speeds and momenta in [-0.5, 0.5]), random inputs, the default parameters."""
    rng = np.random.default_rng(seed)
    x = rng.uniform(0.5, 1.5, (STATES, module.NX))
    x[:, module.NQ :] -= 1.0
    return x, rng.normal(size=(STATES, module.NU)), module.DEFAULT_PARAMETERS.copy()


def differences(
    module: ModuleType, which: str, t: float, x: np.ndarray, u: np.ndarray, p: np.ndarray
) -> tuple[np.ndarray, np.ndarray]:
    """(R, size): the Richardson-extrapolated central differences of module.rhs by the
    argument `which`, shape (k, NX, n), and the size of each row that their error is measured
    against, shape (k, NX, 1) (module docstring)."""
    args = {"x": x, "u": u, "p": np.broadcast_to(p, (len(x), len(p)))}
    base = args[which]
    n = base.shape[-1]
    scale = np.where(base == 0.0, 1.0, np.abs(base))  # (k, n): w's own size, or 1 for w = 0
    h = 1e-3 * scale
    steps = np.array([h, -h, h / 2, -h / 2])  # (4, k, n)
    columns = []
    for chunk in np.array_split(np.arange(n), max(1, n // COLUMNS)):
        shifted = np.broadcast_to(base, (4, len(chunk), *base.shape)).copy()  # (4, c, k, n)
        for c, j in enumerate(chunk):
            shifted[:, c, :, j] += steps[:, :, j]
        call = {key: np.broadcast_to(a, shifted.shape[:2] + a.shape) for key, a in args.items()}
        call[which] = shifted
        f = module.rhs(t, call["x"], call["p"], call["u"])  # (4, c, k, NX)
        step = h.T[chunk][:, :, None]  # (c, k, 1)
        wide, narrow = (f[0] - f[1]) / (2 * step), (f[2] - f[3]) / step
        columns.append((4 * narrow - wide) / 3)
    richardson = np.moveaxis(np.concatenate(columns), 0, -1)  # (k, NX, n)
    rates = np.abs(module.rhs(t, x, args["p"], u))[:, :, None]
    spread = np.abs(richardson) * scale[:, None, :]
    return richardson, floored(rates + spread.sum(axis=-1, keepdims=True))


def floored(size: np.ndarray) -> np.ndarray:
    """Row sizes (k, rows, 1), none below FLOOR of the largest row's at that state: a row that
    cancels to zero (the sideways acceleration of a ball rolling straight down an incline) is
    computed to rounding of the sizes of the rows around it."""
    largest = size.max(axis=(1, 2), keepdims=True)
    return np.maximum(size, FLOOR * largest) + np.finfo(float).tiny


def condition(module: ModuleType, x: np.ndarray, u: np.ndarray, p: np.ndarray) -> float:
    """The largest condition number of M at the states (1 where nothing is solved)."""
    if not module.NZ:
        return 1.0
    return float(np.linalg.cond(module.mass_matrix(0.3, x, p, u)).max())


def difference_tol(cond: float) -> float:
    """DIFFERENCE_TOL, plus the rhs's rounding in the solve of M, cond(M) ε of the row's
    size, which the differences divide by their relative step 1e-3 and Richardson's
    combination triples: 10 times that."""
    return DIFFERENCE_TOL + 10 * 3 * cond * EPS / 1e-3


def check_differences(module: ModuleType, x: np.ndarray, u: np.ndarray, p: np.ndarray) -> None:
    """Every Jacobian of `module` against the differences of its rhs at the states x."""
    tol = difference_tol(condition(module, x, u, p))
    for which, width in zip(ARGUMENTS, (module.NX, module.NU, module.NP)):
        values = getattr(module, f"jacobian_{which}")(0.3, x, p, u)
        rows, cols = (
            getattr(module, f"JAC_{which.upper()}_ROWS"),
            getattr(module, f"JAC_{which.upper()}_COLS"),
        )
        assert values.shape == (len(x), len(rows))
        dense = module.to_dense(values, rows, cols, width)
        if not width:
            continue
        reference, size = differences(module, which, 0.3, x, u, p)
        error = np.abs(dense - reference) / size
        assert error.max() <= tol, (which, float(error.max()), tol)


def check_agreement(emitted: Emitted, x: np.ndarray, u: np.ndarray, p: np.ndarray) -> None:
    """The C Jacobians and patterns of `emitted` against the NumPy ones at the states x."""
    module = emitted.module
    rounding = 10 * condition(module, x, u, p) * EPS  # of the solve, per unit of a column
    for which in ARGUMENTS:
        rows, cols, start = emitted.c_pattern(which)
        expected_rows = getattr(module, f"JAC_{which.upper()}_ROWS")
        assert rows.tolist() == expected_rows.tolist()
        assert cols.tolist() == getattr(module, f"JAC_{which.upper()}_COLS").tolist()
        assert start.tolist() == np.searchsorted(expected_rows, np.arange(module.NX + 1)).tolist()
        c, status = emitted.c_values(which, 0.3, x, p, u)
        assert status == 0
        numpy_values = getattr(module, f"jacobian_{which}")(0.3, x, p, u)
        if not len(rows):
            continue
        width = {"x": module.NX, "u": module.NU, "p": module.NP}[which]
        dense = np.abs(module.to_dense(numpy_values, rows, cols, width))
        scale = floored(dense.max(axis=-1, keepdims=True))[:, rows, 0]  # the entry's row's size
        column = dense.max(axis=-2)[:, cols]  # the entry's column's size
        tol = np.maximum(AGREEMENT_TOL, rounding * np.maximum(1.0, column / scale))
        error = np.abs(c - numpy_values) / scale
        worst = np.unravel_index(np.argmax(error / tol), error.shape)
        assert (error <= tol).all(), (which, float(error[worst]), float(tol[worst]))


def test_numpy_jacobians_match_differences_of_the_rhs(emitted: Emitted) -> None:
    check_differences(emitted.module, *states(emitted.module))


def test_c_jacobians_and_patterns_equal_numpy(emitted: Emitted) -> None:
    check_agreement(emitted, *states(emitted.module, seed=1))


def _system(name: str, form: str | None, folder: Path) -> Emitted:
    return emit(load(REPO / "systems" / f"{name}.yaml").derive(form), folder)


CART = """\
name: cart_friction
parameters: {m: 1.0, mc: 2.0, l: 0.7, g: 9.81, mu: 0.3, c: 0.5}
coordinates: [s, theta]
inputs:
  F: {channel: true}
lagrangian: (mc + m)/2*s_dot**2 + m*l*s_dot*theta_dot*cos(theta) + m*l**2/2*theta_dot**2 + m*g*l*cos(theta)
forces:
  s: F**2*sin(theta) - mu*sign(s_dot) - c*s_dot*abs(s_dot)
  theta: -c*abs(theta_dot - F)*theta_dot
"""


@pytest.mark.parametrize("chained", [False, True], ids=["direct", "chained"])
@pytest.mark.parametrize("form", ["lagrange", "hamilton"])
def test_forces_with_abs_sign_and_an_input(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch, form: str, chained: bool
) -> None:
    """abs(g) is differentiated as sign(g) g' and sign(g) as 0, away from their kinks; the
    input enters F nonlinearly (and ṗ directly in the Hamiltonian form). Both routes to G:
    the direct one of small models and the chain rule through the CSE of F − M z."""
    if chained:
        monkeypatch.setattr(eomgen.emit.jacobian, "DIRECT_LIMIT", -1)
    path = tmp_path / "cart.yaml"
    path.write_text(CART, encoding="utf-8")
    emitted = emit(load(path).derive(form), tmp_path)
    x, u, p = states(emitted.module)
    assert emitted.module.JAC_U_NNZ > 0
    check_differences(emitted.module, x, u, p)
    check_agreement(emitted, x, u, p)


def test_a_chain_has_the_tridiagonal_pattern(tmp_path: Path) -> None:
    """mass_chain: q̇ = s gives the identity on the speeds, M is diagonal and each q̈_i is
    coupled by its springs to q_{i-1}, q_i, q_{i+1}; both parameters enter every q̈_i."""
    module = _system("mass_chain", None, tmp_path).module
    n = module.NQ
    expected = [(i, n + i) for i in range(n)]
    expected += [(n + i, j) for i in range(n) for j in range(max(i - 1, 0), min(i + 2, n))]
    assert list(zip(module.JAC_X_ROWS.tolist(), module.JAC_X_COLS.tolist())) == expected
    assert module.JAC_P_ROWS.tolist() == [n + i for i in range(n) for _ in range(2)]
    assert module.JAC_U_NNZ == 0


@pytest.mark.slow
def test_the_transmission_line_pattern_is_sparse() -> None:
    """500 masses: 2002 entries of the 1002² of ∂ẋ/∂x, one of ∂ẋ/∂u (the force on q[0])."""
    eqs = load(REPO / "systems" / "transmission_line.yaml").derive()
    by_x, by_u, _ = jacobian_plan(eqs).jacobians
    n = eqs.nq
    assert len(by_x.cells) == n + 3 * n - 2
    assert by_u.cells == ((n, 0),)


def test_numpy_batches_and_argument_checks(tmp_path: Path) -> None:
    """One state gives (nnz,), a batch (..., nnz), the same numbers as one state at a time,
    p and t broadcast as in rhs, a wrong last axis is refused as rhs refuses it, an empty batch
    gives no values and a NaN state NaN in its own values only."""
    module = _system("pendulum_free_pivot", None, tmp_path).module
    x = states(module)[0]
    one = module.jacobian_x(0.3, x[0])
    assert one.shape == (module.JAC_X_NNZ,)
    batch = module.jacobian_x(0.3, x.reshape(1, 3, module.NX))
    assert batch.shape == (1, 3, module.JAC_X_NNZ)
    for k in range(3):
        assert np.array_equal(batch[0, k], module.jacobian_x(0.3, x[k]))
    grid = module.jacobian_p(0.3, x[:, None], np.stack([module.DEFAULT_PARAMETERS] * 2))
    assert grid.shape == (3, 2, module.JAC_P_NNZ)
    assert np.array_equal(grid[:, 0], grid[:, 1])
    dense = module.to_dense(batch, module.JAC_X_ROWS, module.JAC_X_COLS, module.NX)
    assert dense.shape == (1, 3, module.NX, module.NX)
    assert np.count_nonzero(dense) <= batch.size
    with pytest.raises(ValueError, match="x must have shape"):
        module.jacobian_x(0.3, x[:, :-1])
    assert module.jacobian_u(0.3, x).shape == (3, 0)
    assert module.jacobian_x(0.3, x[:0]).shape == (0, module.JAC_X_NNZ)
    bad = x.copy()
    bad[1, 1] = np.nan  # theta: NaN in that state's values only
    with np.errstate(invalid="ignore"):
        mixed = module.jacobian_x(0.3, bad)
    assert np.isnan(mixed[1]).any() and not np.isnan(mixed[[0, 2]]).any()
    scale = np.abs(batch).max()  # the NaN may send its block of states from LDLᵀ to LU
    assert np.allclose(mixed[[0, 2]], batch[0, [0, 2]], rtol=1e-12, atol=1e-12 * scale)


def test_a_singular_mass_matrix(tmp_path: Path) -> None:
    """C returns 1 and NumPy raises where M is singular: a diagonal M (the spring pendulum's
    bob on its pivot) and a dense one (a massless carriage with the rod upright)."""
    for name, p, x in [
        ("spring_pendulum", [1.0, 40.0, 1.0, 9.81], [-1.0, 0.3, 0.0, 0.1]),
        ("pendulum_free_pivot", [1.0, 0.0, 0.8, 9.81], [0.0, 0.0, 0.1, 0.2]),
    ]:
        emitted = _system(name, None, tmp_path)
        state, params = np.array([x]), np.array(p)
        for which in ARGUMENTS:
            if getattr(emitted.module, f"JAC_{which.upper()}_NNZ"):
                assert emitted.c_values(which, 0.0, state, params, np.zeros((1, 0)))[1] == 1
                with pytest.raises(np.linalg.LinAlgError):
                    getattr(emitted.module, f"jacobian_{which}")(0.0, state, params)


def test_the_lu_paths_of_the_c_solve(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    """The C Jacobians solve with LU where the rhs does: a pivot of the wrong sign (a negative
    carriage mass makes M indefinite) and an elimination too large to write out (LDL_LIMIT
    0 here), in one solve and in the two stages of a constrained Hamiltonian form."""
    emitted = _system("pendulum_free_pivot", None, tmp_path / "indefinite")
    x, u, p = states(emitted.module)
    p[emitted.module.PARAMETER_NAMES.index("mP")] = -3.0
    check_agreement(emitted, x, u, p)
    check_differences(emitted.module, x, u, p)
    monkeypatch.setattr(eomgen.emit.ldl, "LDL_LIMIT", 0)
    for name, form in [("rolling_disc", None), ("sleigh", "hamilton")]:
        emitted = _system(name, form, tmp_path / name)
        header = tmp_path / name / emitted.eqs.name / f"{emitted.eqs.name}.h"
        assert "(void)ldl;" in header.read_text()  # the column solve is LU alone
        check_agreement(emitted, *states(emitted.module, seed=2))


CHAINED_CASES = [
    ("n_link_pendulum_joints", None),  # frames: M z written out (Equations.mass_times_unknowns)
    ("rolling_disc", None),  # multipliers: M with the constraint rows
    ("sleigh", "hamilton"),  # two stages: the second block's G gains dF/dz Y of the first
    ("four_bar_linkage", None),
    ("pendulum_free_pivot", "hamilton"),
    ("ball_turntable", None),
]


@pytest.mark.parametrize(("name", "form"), CHAINED_CASES)
def test_the_chained_route_alone(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch, name: str, form: str | None
) -> None:
    """With G formed only by the chain rule through the CSE of F − M z (the route of large
    models, eomgen.emit.partials.chained_matrix), the Jacobians still match the differences
    and C still matches NumPy; these small files take the direct route otherwise."""
    monkeypatch.setattr(eomgen.emit.jacobian, "DIRECT_LIMIT", -1)
    emitted = _system(name, form, tmp_path)
    check_differences(emitted.module, *states(emitted.module))
    check_agreement(emitted, *states(emitted.module, seed=1))
