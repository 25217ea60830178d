"""Section F of ``make bench``: the N-link pendulum in the Hamiltonian form against the
Euler–Lagrange form of the same file, measured back to back.

Both forms are derived and emitted as in section A. Their C right-hand sides are timed at
the same physical state: the Lagrange header at x = (q, q̇), the Hamiltonian one at (q, p)
with p = M(q) q̇ (2.127). The Hamiltonian rhs is verified there, independently of its own
derivation: its q̇ must be the state's q̇, and its ṗ must be d/dt(M q̇) = Ṁ q̇ + M q̈ with q̈
from ``pendulum.pendulum_rhs_numpy`` (a closed form written without eomgen) and Ṁ q̇ by a
central difference of M along q̇ (step H, truncation error ~ H² |M'''| ≈ 1e-12 here).
"""

from __future__ import annotations

import importlib.util
from collections.abc import Callable, Sequence
from pathlib import Path
from types import ModuleType
from typing import Any

import numpy as np

from benchmarks import ctiming
from benchmarks.pendulum import PARAMS, pendulum_rhs_numpy, pendulum_state

Json = dict[str, Any]
NS: tuple[int, ...] = (1, 2, 4, 8, 15)
QUICK_NS: tuple[int, ...] = (1, 4)
H = 1e-6


def _module(path: str, name: str) -> ModuleType:
    spec = importlib.util.spec_from_file_location(name, path)
    assert spec is not None and spec.loader is not None
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


def canonical_state(lagrange: ModuleType, x: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """(q, p) with p = M(q) q̇, and the reference (q̇, ṗ) for that state."""
    n = len(x) // 2
    q, qd = x[:n], x[n:]

    def mass(at: np.ndarray) -> np.ndarray:
        return np.asarray(lagrange.mass_matrix(0.0, np.concatenate([at, qd]))).reshape(n, n)

    m = mass(q)
    m_dot = (mass(q + H * qd) - mass(q - H * qd)) / (2 * H)
    qdd = pendulum_rhs_numpy(x)[n:]
    return np.concatenate([q, m @ qd]), np.concatenate([qd, m_dot @ qd + m @ qdd])


def bench_hamilton(
    derive_and_emit: Callable[..., Json],
    pendulum: Path,
    out_dir: Path,
    ns: Sequence[int],
    repeats: int,
    passes: int,
    target_seconds: float,
    log: Callable[[str], None],
) -> Json:
    """Derivation, emission, rhs ops and C ns/call of both forms for each N."""
    rows: Json = {}
    for n in ns:
        try:
            forms = {
                form: derive_and_emit(pendulum, {"N": n}, out_dir / f"{form}{n}", repeats, form)
                for form in ("lagrange", "hamilton")
            }
            lagrange = _module(forms["lagrange"]["module"], f"bench_lagrange_{n}")
            canonical = _module(forms["hamilton"]["module"], f"bench_hamilton_{n}")
            x = pendulum_state(n)
            xh, expected = canonical_state(lagrange, x)
            got = np.asarray(canonical.rhs(0.0, xh), dtype=float)
            scale = float(np.max(np.abs(expected)))
            err = float(np.max(np.abs(got - expected))) / scale
            starts = {"lagrange": x, "hamilton": xh}
            best: dict[str, float] = {}
            c_err: dict[str, float] = {}
            for k in range(passes):
                order = ("lagrange", "hamilton") if k % 2 == 0 else ("hamilton", "lagrange")
                for form in order:
                    rec = forms[form]
                    timing = ctiming.time_eomgen_header(
                        rec["header"],
                        rec["name"],
                        x0=list(starts[form]),
                        p=list(PARAMS),
                        target_seconds=target_seconds,
                    )
                    best[form] = min(best.get(form, np.inf), timing.ns_per_call)
                    reference = expected if form == "hamilton" else pendulum_rhs_numpy(x)
                    c_err[form] = float(np.max(np.abs(np.asarray(timing.dxdt0) - reference)))
                    c_err[form] /= float(np.max(np.abs(reference)))
            rows[str(n)] = {
                "ok": True,
                **{
                    f"{form}_{key}": forms[form][key]
                    for form in forms
                    for key in ("derive_s", "emit_s", "rhs_ops")
                },
                **{f"{form}_c_ns": best[form] for form in forms},
                **{f"{form}_c_rel_err": c_err[form] for form in forms},
                "hamilton_numpy_rel_err": err,
            }
            r = rows[str(n)]
            log(
                f"  N={n:<3} derive lagrange {r['lagrange_derive_s']:.3f} s, hamilton "
                f"{r['hamilton_derive_s']:.3f} s; ops {r['lagrange_rhs_ops']} / "
                f"{r['hamilton_rhs_ops']}; C {best['lagrange']:.1f} / {best['hamilton']:.1f} ns "
                f"(rel err {c_err['hamilton']:.1e}, NumPy {err:.1e})"
            )
        except Exception as exc:  # a failed size is reported, the others still run
            rows[str(n)] = {"ok": False, "error": f"{type(exc).__name__}: {exc}"}
            log(f"  N={n:<3} FAILED {exc}")
    return rows


HEAD = (
    "N",
    "derive s (lagrange)",
    "derive s (hamilton)",
    "emit s (lagrange)",
    "emit s (hamilton)",
    "rhs ops (lagrange)",
    "rhs ops (hamilton)",
    "C ns/call (lagrange)",
    "C ns/call (hamilton)",
    "hamilton C rel err",
    "hamilton NumPy rel err",
)


def report_rows(rows: Json, num: Callable[[Any, str], str]) -> list[list[str]]:
    out = []
    for n, r in rows.items():
        if not r.get("ok"):
            out.append([n, f"failed: {r.get('error')}", *["–"] * (len(HEAD) - 2)])
            continue
        out.append(
            [
                n,
                num(r["lagrange_derive_s"], ".4f"),
                num(r["hamilton_derive_s"], ".4f"),
                num(r["lagrange_emit_s"], ".3f"),
                num(r["hamilton_emit_s"], ".3f"),
                str(r["lagrange_rhs_ops"]),
                str(r["hamilton_rhs_ops"]),
                num(r["lagrange_c_ns"], ".1f"),
                num(r["hamilton_c_ns"], ".1f"),
                num(r["hamilton_c_rel_err"], ".1e"),
                num(r["hamilton_numpy_rel_err"], ".1e"),
            ]
        )
    return out
