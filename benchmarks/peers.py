"""Peer benchmarks for the planar N-link pendulum (the other side of ``make bench``).

The pendulum, its benchmark state and the closed form every peer is checked against are in
``pendulum.py``. Peers measured (each function returns a plain, JSON-ready dict):

* :func:`~benchmarks.peers_mechanics.bench_lagrange` -- ``sympy.physics.mechanics.LagrangesMethod``
  derivation (``peers_mechanics.py``).
* :func:`~benchmarks.peers_mechanics.bench_kane` -- ``sympy.physics.mechanics.KanesMethod``
  derivation (``peers_mechanics.py``).
* :func:`~benchmarks.peers_pydy.bench_pydy` -- PyDy ``generate_ode_function`` ('lambdify' /
  'cython'): generation time and Python per-call time of ``rhs(x, t, p)`` (``peers_pydy.py``).
* :func:`~benchmarks.peers_casadi.bench_casadi` -- CasADi SX derivation, C code generation,
  C ns/call (``peers_casadi.py``).
* :func:`~benchmarks.peers_reference.bench_reference_c` -- plain SymPy M, F -> ``sympy.cse``
  -> ``ccode`` -> dense LU, timed in C (the reference eomgen's C is compared with;
  ``peers_reference.py``).

All C code is timed by :mod:`ctiming` with the same harness. This module runs them for
every N (:func:`run_all`).

CLI: ``python benchmarks/peers.py --json out.json [--quick] [--ns 1,2,3]``.
"""

from __future__ import annotations

import argparse
import contextlib
import json
import os
import platform
import sys
import time
from collections.abc import Callable, Sequence
from pathlib import Path
from typing import Any

ROOT = Path(__file__).resolve().parents[1]
if str(ROOT) not in sys.path:  # `python benchmarks/peers.py` puts benchmarks/ first, not the root
    sys.path.insert(0, str(ROOT))

from benchmarks.measure import PYDY_CALLS, err_suffix, json_safe, peer_skip  # noqa: E402
from benchmarks.peers_casadi import bench_casadi  # noqa: E402
from benchmarks.peers_mechanics import bench_kane, bench_lagrange, derive_kane  # noqa: E402
from benchmarks.peers_pydy import bench_pydy  # noqa: E402
from benchmarks.peers_reference import bench_reference_c  # noqa: E402
from benchmarks.pendulum import PARAMS  # noqa: E402

FULL_NS: tuple[int, ...] = (1, 2, 3, 4, 5, 6, 7, 8, 10, 15, 20)
QUICK_NS: tuple[int, ...] = (1, 2, 4, 8)
KANE_SKIP_AFTER_S = 30.0  # skip larger N once one KanesMethod derivation took this long

PEERS: tuple[str, ...] = (
    "lagrange",
    "kane",
    "pydy_lambdify",
    "pydy_cython",
    "casadi",
    "reference_c",
)


def _versions() -> dict[str, Any]:
    import subprocess
    from importlib import metadata

    out: dict[str, Any] = {"python": platform.python_version()}
    for dist in ("sympy", "numpy", "pydy", "Cython", "casadi", "setuptools", "symengine"):
        try:
            out[dist] = metadata.version(dist)
        except metadata.PackageNotFoundError:
            out[dist] = None
    try:
        cc = subprocess.run(["cc", "--version"], capture_output=True, text=True, check=False)
        out["cc"] = cc.stdout.splitlines()[0] if cc.stdout else None
    except OSError:
        out["cc"] = None
    return out


def _cpu_model() -> str | None:
    try:
        for line in Path("/proc/cpuinfo").read_text().splitlines():
            if line.startswith("model name"):
                return line.split(":", 1)[1].strip()
    except OSError:
        pass
    return platform.processor() or None


def run_all(
    ns: Sequence[int] = FULL_NS,
    *,
    quick: bool = False,
    peers: Sequence[str] = PEERS,
    log: Callable[[str], None] | None = None,
) -> dict[str, Any]:
    """Run the selected peers for every N; returns the JSON-ready result document.

    ``quick`` uses 1 repeat for derivations, 500 Python calls and 0.1 s C timing.
    Layout: ``{"meta": ..., "results": {peer: {str(N): dict}}, "table": [row, ...]}``.
    """
    unknown = set(peers) - set(PEERS)
    if unknown:
        raise ValueError(f"unknown peers: {sorted(unknown)}")
    say = log or (lambda s: None)
    repeats = 1 if quick else 3
    ncalls = 500 if quick else PYDY_CALLS
    c_target = 0.1 if quick else 0.2
    t_start = time.perf_counter()
    results: dict[str, dict[str, Any]] = {p: {} for p in peers}
    kane_keep: dict[int, Any] = {}
    kane_too_slow: float | None = None
    # warm imports so the first timed derivation does not pay for them
    with contextlib.suppress(Exception):
        derive_kane(1)
    for n in ns:
        key = str(n)
        if "lagrange" in peers:
            r = bench_lagrange(n, repeats=repeats)
            results["lagrange"][key] = r
            say(f"N={n:<3} lagrange      {_fmt(r.get('derive_s'), 's')}")
        need_kane = any(p in peers for p in ("kane", "pydy_lambdify", "pydy_cython"))
        if need_kane:
            if kane_too_slow is not None:
                r = peer_skip(
                    f"a smaller N already took {kane_too_slow:.1f} s > "
                    f"{KANE_SKIP_AFTER_S} s cut-off",
                    derive_s=None,
                )
            else:
                r = bench_kane(n, repeats=repeats, keep=kane_keep)
                if r.get("ok") and r["derive_s"] > KANE_SKIP_AFTER_S:
                    kane_too_slow = r["derive_s"]
            if "kane" in peers:
                results["kane"][key] = r
                say(f"N={n:<3} kane          {_fmt(r.get('derive_s'), 's')}")
        for backend in ("lambdify", "cython"):
            peer = f"pydy_{backend}"
            if peer not in peers:
                continue
            if n not in kane_keep:
                r = peer_skip("no KanesMethod result for this N", gen_s=None, call_us=None)
            else:
                r = bench_pydy(
                    n,
                    backend,
                    kane=kane_keep[n],
                    ncalls=ncalls,
                    repeats=1 if backend == "cython" else repeats,
                )
            results[peer][key] = r
            say(
                f"N={n:<3} {peer:<13} gen {_fmt(r.get('gen_s'), 's')}  "
                f"call {_fmt(r.get('call_us'), 'us')}" + err_suffix(r)
            )
        kane_keep.pop(n, None)
        if "casadi" in peers:
            r = bench_casadi(n, repeats=repeats, target_seconds=c_target)
            results["casadi"][key] = r
            say(
                f"N={n:<3} casadi        derive {_fmt(r.get('derive_s'), 's')}  "
                f"C {_fmt(r.get('ns_per_call'), 'ns')}" + err_suffix(r)
            )
        if "reference_c" in peers:
            r = bench_reference_c(n, target_seconds=c_target)
            results["reference_c"][key] = r
            say(
                f"N={n:<3} reference_c   gen {_fmt(r.get('gen_s'), 's')}  "
                f"C {_fmt(r.get('ns_per_call'), 'ns')}" + err_suffix(r)
            )
    doc = {
        "meta": {
            "benchmark": "planar N-link pendulum, peers",
            "ns": list(ns),
            "quick": quick,
            "peers": list(peers),
            "params": {"m": PARAMS[0], "l": PARAMS[1], "g": PARAMS[2]},
            "state": "theta_i = 0.1*i, u_i = 0.05*(i+1)",
            "repeats": repeats,
            "pydy_calls": ncalls,
            "c_target_seconds": c_target,
            "c_flags": ["-O2", "-std=c99"],
            "versions": _versions(),
            "cpu": _cpu_model(),
            "nproc": os.cpu_count(),
            "openblas_env": {
                k: os.environ.get(k) for k in ("OPENBLAS_CORETYPE", "OPENBLAS_L2_SIZE")
            },
            "timestamp": time.strftime("%Y-%m-%dT%H:%M:%S%z"),
            "wall_s": time.perf_counter() - t_start,
        },
        "results": results,
        "table": summary_rows(results, ns),
    }
    safe: dict[str, Any] = json_safe(doc)
    return safe


def summary_rows(results: dict[str, dict[str, Any]], ns: Sequence[int]) -> list[dict[str, Any]]:
    """One flat row per N with the headline numbers (None where skipped/failed)."""
    cols = {
        "lagrange_derive_s": ("lagrange", "derive_s"),
        "kane_derive_s": ("kane", "derive_s"),
        "pydy_lambdify_gen_s": ("pydy_lambdify", "gen_s"),
        "pydy_lambdify_call_us": ("pydy_lambdify", "call_us"),
        "pydy_cython_gen_s": ("pydy_cython", "gen_s"),
        "pydy_cython_call_us": ("pydy_cython", "call_us"),
        "casadi_derive_s": ("casadi", "derive_s"),
        "casadi_c_ns": ("casadi", "ns_per_call"),
        "reference_gen_s": ("reference_c", "gen_s"),
        "reference_c_ns": ("reference_c", "ns_per_call"),
    }
    rows = []
    for n in ns:
        row: dict[str, Any] = {"N": n}
        for col, (peer, field) in cols.items():
            r = results.get(peer, {}).get(str(n))
            row[col] = r.get(field) if r else None
        rows.append(row)
    return rows


def format_table(rows: Sequence[dict[str, Any]]) -> str:
    """Markdown table of :func:`summary_rows` output."""
    if not rows:
        return ""
    cols = list(rows[0].keys())
    lines = ["| " + " | ".join(cols) + " |", "|" + "---|" * len(cols)]
    for row in rows:
        cells = []
        for c in cols:
            v = row[c]
            if v is None:
                cells.append("-")
            elif isinstance(v, float):
                cells.append(f"{v:.4g}")
            else:
                cells.append(str(v))
        lines.append("| " + " | ".join(cells) + " |")
    return "\n".join(lines)


def _fmt(v: Any, unit: str) -> str:
    return "skipped/failed" if v is None else f"{v:.4g} {unit}"


def main(argv: Sequence[str] | None = None) -> int:
    """CLI: ``python benchmarks/peers.py --json out.json [--quick] [--ns 1,2] [--peers a,b]``."""
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--json", required=True, help="output JSON path")
    ap.add_argument("--quick", action="store_true", help=f"N in {QUICK_NS}, fewer repeats")
    ap.add_argument("--ns", help="comma-separated N list (overrides the default list)")
    ap.add_argument("--peers", help=f"comma-separated subset of {','.join(PEERS)}")
    args = ap.parse_args(argv)
    ns = list(QUICK_NS if args.quick else FULL_NS)
    if args.ns:
        ns = [int(v) for v in args.ns.split(",") if v.strip()]
    peers = [p.strip() for p in args.peers.split(",")] if args.peers else list(PEERS)

    def log(s: str) -> None:
        print(s, file=sys.stderr, flush=True)

    doc = run_all(ns, quick=args.quick, peers=peers, log=log)
    out = Path(args.json)
    out.parent.mkdir(parents=True, exist_ok=True)
    out.write_text(json.dumps(doc, indent=2) + "\n")
    print(format_table(doc["table"]))
    print(f"wrote {out} ({doc['meta']['wall_s']:.1f} s)")
    return 0


if __name__ == "__main__":
    sys.exit(main())
