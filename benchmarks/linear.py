"""Linearisation timings: eomgen against sympy.physics.mechanics' Linearizer, N-link pendulum.

    .venv/bin/python -m benchmarks.linear            # N = 1, 2, 4, 8
    .venv/bin/python -m benchmarks.linear 2 4 16     # other sizes

For each N, the hanging rest state is linearised both ways and timed from the derived
equations on (eomgen: `eomgen.linear.linearize` of the Euler–Lagrange form, which compiles
the sparse Jacobians with SymEngine; SymPy: `KanesMethod.linearize(A_and_B=True)` at the
operating point, then substitution of the constants). The eigenvalues must agree to 1e-9
relative: both must be ±i ω with the same ω. Derivation is timed separately. Section G of
`make bench` (benchmarks/run.py) runs it for NS.
"""

from __future__ import annotations

import sys
import time
from collections.abc import Sequence
from pathlib import Path
from typing import Any

import numpy as np

import eomgen
from benchmarks.peers_mechanics import derive_kane
from eomgen.linear import linearize

REPO = Path(__file__).resolve().parents[1]
PENDULUM = REPO / "systems" / "n_link_pendulum.yaml"
PARAMS = {"m": 1.0, "l": 1.0, "g": 9.81}
NS: tuple[int, ...] = (1, 2, 4, 8)
QUICK_NS: tuple[int, ...] = (1, 4)


def eomgen_pendulum(n: int) -> tuple[np.ndarray, dict[str, float]]:
    t0 = time.perf_counter()
    system = eomgen.load(PENDULUM, {"N": n})
    eqs = system.derive("lagrange")
    t1 = time.perf_counter()
    p = np.array([PARAMS[s.name] for s in eqs.parameters])
    lin = linearize(eqs, np.zeros(eqs.nx), p)  # the first call differentiates and compiles
    t2 = time.perf_counter()
    start = time.perf_counter()
    again = linearize(eqs, np.full(eqs.nx, 0.0), p)
    t3 = time.perf_counter() - start
    assert np.array_equal(again.a, lin.a)
    return lin.eigenvalues, {"derive_s": t1 - t0, "linearize_s": t2 - t1, "again_s": t3}


def sympy_pendulum(n: int) -> tuple[np.ndarray, dict[str, float]]:
    import sympy as sm

    t0 = time.perf_counter()
    sysm, km, _ = derive_kane(n)
    t1 = time.perf_counter()
    op = {**dict.fromkeys(sysm.q, 0), **dict.fromkeys(sysm.u, 0)}
    a, _b, _r = km.linearize(A_and_B=True, op_point=op, linear_solver="LU")
    values = dict(zip(sysm.constants, (PARAMS["m"], PARAMS["l"], PARAMS["g"])))
    numeric = np.array(sm.Matrix(a).xreplace(values).evalf(), dtype=float)
    t2 = time.perf_counter()
    return np.linalg.eigvals(numeric), {"derive_s": t1 - t0, "linearize_s": t2 - t1}


DISC = REPO / "systems" / "rolling_disc.yaml"
DISC_SPEEDS: tuple[float, ...] = (5.0, 20.0)  # theta_dot: below and above sqrt(g/(3R)) = 11.44


def eomgen_disc(spin: float) -> tuple[np.ndarray, dict[str, float]]:
    """The straight-running disc (upright, rolling at theta_dot = spin) on its minimal form."""
    from eomgen.linear import base_form, operating_point, parameter_values

    t0 = time.perf_counter()
    system = eomgen.load(DISC)
    eqs = system.derive(base_form(system))
    t1 = time.perf_counter()
    at = {"phi": "pi/2", "z": "-R", "theta_dot": repr(spin)}
    point = operating_point(system, eqs, at, parameter_values(system, {}))
    lin = linearize(eqs, point.state, point.parameters, t=point.t)
    t2 = time.perf_counter()
    return lin.eigenvalues, {"derive_s": t1 - t0, "linearize_s": t2 - t1}


def sympy_disc(spin: float) -> tuple[np.ndarray, dict[str, float]]:
    """benchmarks.disc's KanesMethod disc linearised by its Linearizer at the same motion:
    phi = pi/2, u3 = theta_dot = spin, the contact speeds from the rolling constraints, and
    every time derivative zero (a steady motion)."""
    import sympy as sm

    from benchmarks import disc

    t0 = time.perf_counter()
    kane, _ = disc.derive_kane_disc()
    t1 = time.perf_counter()
    q, u = kane.q, kane.u
    m, r, g = kane.constants
    values = {m: 1.0, r: 0.025, g: 9.81}
    op: dict[Any, Any] = {**dict.fromkeys(q, 0), **dict.fromkeys(u[:2], 0), q[1]: sm.pi / 2}
    op[u[2]] = spin
    rolling = [c.xreplace(op).xreplace(values) for c in kane.velocity_constraints]
    op.update(sm.solve(rolling, u[3:], dict=True)[0])
    op.update({v.diff(): 0 for v in (*q, *u)})
    a, _b, _r = kane.km.linearize(A_and_B=True, op_point=op, linear_solver="LU")
    numeric = np.array(sm.Matrix(a).xreplace(values).evalf(), dtype=float)
    t2 = time.perf_counter()
    return np.linalg.eigvals(numeric), {"derive_s": t1 - t0, "linearize_s": t2 - t1}


def leading(values: np.ndarray) -> np.ndarray:
    """The eigenvalues away from zero, sorted (the disc's cyclic states give only zeros)."""
    scale = max(1.0, float(np.max(np.abs(values))))
    return np.sort_complex(values[np.abs(values) > 1e-8 * scale])


def run_disc(speeds: Sequence[float]) -> list[dict[str, Any]]:
    rows = []
    for spin in speeds:
        ours, ours_t = eomgen_disc(spin)
        theirs, theirs_t = sympy_disc(spin)
        a, b = leading(ours), leading(theirs)
        assert len(a) == len(b) == 2, (spin, a, b)
        error = float(np.max(np.abs(a - b)) / np.max(np.abs(b)))
        assert error < 1e-9, (spin, error)
        pair = [[float(v.real), float(v.imag)] for v in a]
        rows.append(
            {"spin": spin, "eomgen": ours_t, "sympy": theirs_t, "pair": pair, "error": error}
        )
    return rows


def disc_table(rows: Sequence[dict[str, Any]]) -> str:
    lines = [
        "| theta_dot (rad/s) | eomgen derive (minimal) | eomgen linearize | Kane derive "
        "| Linearizer + subs | non-zero eigenvalues | max rel. difference |",
        "|---|---|---|---|---|---|---|",
    ]
    for r in rows:
        e, s = r["eomgen"], r["sympy"]
        re, im = max(r["pair"], key=lambda v: v[1])  # the pair is ±λ (real) or ±iλ
        pair = f"±{abs(re):.6g}" if abs(im) < 1e-9 * abs(re) else f"±{abs(im):.6g}i"
        lines.append(
            f"| {r['spin']:g} | {e['derive_s']:.3f} s | {e['linearize_s']:.3f} s "
            f"| {s['derive_s']:.3f} s | {s['linearize_s']:.3f} s | {pair} | {r['error']:.1e} |"
        )
    return "\n".join(lines)


def frequencies(values: np.ndarray) -> np.ndarray:
    return np.sort(values.imag[values.imag > 0])


def run(ns: Sequence[int]) -> list[dict[str, Any]]:
    rows = []
    for n in ns:
        ours, ours_t = eomgen_pendulum(n)
        theirs, theirs_t = sympy_pendulum(n)
        error = float(np.max(np.abs(frequencies(ours) - frequencies(theirs)) / frequencies(theirs)))
        assert error < 1e-9, (n, error)
        rows.append({"n": n, "eomgen": ours_t, "sympy": theirs_t, "error": error})
    return rows


def table(rows: Sequence[dict[str, Any]]) -> str:
    lines = [
        "| N | eomgen derive | eomgen linearize (first / again) | Kane derive | Linearizer + subs "
        "| max rel. error of ω |",
        "|---|---|---|---|---|---|",
    ]
    for r in rows:
        e, s = r["eomgen"], r["sympy"]
        lines.append(
            f"| {r['n']} | {e['derive_s']:.3f} s | {e['linearize_s']:.3f} s / "
            f"{e['again_s'] * 1e3:.2f} ms | {s['derive_s']:.3f} s | {s['linearize_s']:.3f} s "
            f"| {r['error']:.1e} |"
        )
    return "\n".join(lines)


def main(argv: Sequence[str] | None = None) -> int:
    ns = [int(a) for a in (sys.argv[1:] if argv is None else argv)] or [1, 2, 4, 8]
    print(table(run(ns)))
    print(disc_table(run_disc(DISC_SPEEDS)))
    return 0


if __name__ == "__main__":
    sys.exit(main())
