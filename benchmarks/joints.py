"""Section J of ``make bench``: the N-link pendulum in joint angles, written with frames and a
family of revolute joints (``systems/n_link_pendulum_joints.yaml``), against the same
pendulum in absolute angles (``systems/n_link_pendulum.yaml``).

Both files are derived and emitted as in section A (the best of five runs each, the two files
taking turns). The joint-angle NumPy rhs is verified against ``pendulum.pendulum_rhs_numpy``,
the independent closed form in absolute angles: at the state (a, ȧ) its (ȧ, ä), summed as
θ_i = a_1 + ⋯ + a_i, must be the closed form's (θ̇, θ̈) at (θ, θ̇).
"""

from __future__ import annotations

import importlib.util
from collections.abc import Callable, Sequence
from pathlib import Path
from typing import Any

import numpy as np

from benchmarks.measure import clear_sympy_cache
from benchmarks.pendulum import pendulum_rhs_numpy

Json = dict[str, Any]
# N = 24 in joint angles took minutes (112 s + 694 s under load) before bodies on frames were
# derived by projection (eomgen.derive.projection); now about 2 s + 25 s
NS: tuple[int, ...] = (8, 12, 16, 24)
QUICK_NS: tuple[int, ...] = (4, 8)
REPEATS = 5  # best of, each after clearing SymPy's cache, the two files in turn
HEAD = (
    "N",
    "derive s (absolute)",
    "emit s (absolute)",
    "rhs ops (absolute)",
    "derive s (joints)",
    "emit s (joints)",
    "rhs ops (joints)",
    "joints max err",
)


def _summing(n: int) -> np.ndarray:
    """(a, ȧ) -> (θ, θ̇) with θ_i = a_1 + ⋯ + a_i."""
    return np.kron(np.eye(2), np.tril(np.ones((n, n))))


def _max_err(module_path: str, n: int) -> float:
    spec = importlib.util.spec_from_file_location(f"bench_joints_{n}", module_path)
    assert spec is not None and spec.loader is not None
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    summing = _summing(n)
    worst = 0.0
    for x in np.random.default_rng(n).uniform(-1.0, 1.0, size=(4, 2 * n)):
        got = summing @ np.asarray(module.rhs(0.0, x), dtype=float)
        worst = max(worst, float(np.max(np.abs(got - pendulum_rhs_numpy(summing @ x)))))
    return worst


def section(
    derive_and_emit: Callable[..., Json],
    absolute: Path,
    joints: Path,
    out_dir: Path,
    ns: Sequence[int],
    log: Callable[[str], None],
    repeats: int = REPEATS,
) -> Json:
    """Rows by N: derive and emit times (the best of `repeats` runs) and rhs ops of both files,
    and the joint file's error."""
    rows: Json = {}
    for n in ns:
        try:
            a, j = _best_of_both(
                derive_and_emit,
                (absolute, joints),
                n,
                (out_dir / f"absolute{n}", out_dir / f"joints{n}"),
                repeats,
            )
            rows[str(n)] = {
                "ok": True,
                "absolute": {k: a[k] for k in ("derive_s", "emit_s", "rhs_ops")},
                "joints": {k: j[k] for k in ("derive_s", "emit_s", "rhs_ops")},
                "joints_max_err": _max_err(j["module"], n),
            }
            log(
                f"  N={n:<3} absolute {a['derive_s']:.2f} + {a['emit_s']:.2f} s, "
                f"joints {j['derive_s']:.2f} + {j['emit_s']:.2f} s "
                f"(err {rows[str(n)]['joints_max_err']:.1e})"
            )
        except Exception as exc:  # a failed size is reported, the others still run
            rows[str(n)] = {"ok": False, "error": f"{type(exc).__name__}: {exc}"}
            log(f"  N={n} FAILED {exc}")
    return rows


def _best_of_both(
    derive_and_emit: Callable[..., Json],
    paths: tuple[Path, Path],
    n: int,
    outs: tuple[Path, Path],
    repeats: int,
) -> tuple[Json, Json]:
    """For each of the two files, the run of `repeats` with the least derive + emit time,
    SymPy's cache cleared before each. The two files take turns, so that both see the same
    machine: a single run of a large model moved by up to half between bench runs, and the
    ratio of the two is the target."""
    runs: tuple[list[Json], list[Json]] = ([], [])
    for _ in range(repeats):
        for path, out, done in zip(paths, outs, runs):
            clear_sympy_cache()
            done.append(derive_and_emit(path, {"N": n}, out, 1))
    a, j = (min(done, key=lambda r: r["derive_s"] + r["emit_s"]) for done in runs)
    return a, j


def report_rows(rows: Json, num: Callable[[Any, str], str]) -> list[list[str]]:
    out = []
    for n, r in rows.items():
        if not r.get("ok"):
            out.append([n, f"failed: {r.get('error')}", *["–"] * (len(HEAD) - 2)])
            continue
        a, j = r["absolute"], r["joints"]
        out.append(
            [
                n,
                num(a["derive_s"], ".4g"),
                num(a["emit_s"], ".4g"),
                str(a["rhs_ops"]),
                num(j["derive_s"], ".4g"),
                num(j["emit_s"], ".4g"),
                str(j["rhs_ops"]),
                num(r["joints_max_err"], ".1e"),
            ]
        )
    return out
