"""Section I of ``make bench``: large pendulums, where emission used to dominate.

The absolute-angle N-link pendulum (systems/n_link_pendulum.yaml) at N = 24 and 32: eomgen's
load + derive and its emission (``generated_files``: the C header and the NumPy module with
their Jacobians, the default, and without them, ``--jacobians none``: the equations alone,
what KanesMethod derives; nothing written), against sympy.physics.mechanics' KanesMethod
deriving the same pendulum (``peers_mechanics.derive_kane``: kanes_equations and the full M,
F) in the same run, each the best of three runs with SymPy's cache cleared before every run.
Run alone::

    python benchmarks/scaling.py [--quick]
"""

from __future__ import annotations

import argparse
import sys
import tempfile
import time
from collections.abc import Callable
from pathlib import Path
from typing import Any

ROOT = Path(__file__).resolve().parents[1]
if str(ROOT) not in sys.path:  # `python benchmarks/scaling.py` puts benchmarks/ first
    sys.path.insert(0, str(ROOT))

from benchmarks.measure import clear_sympy_cache  # noqa: E402
from benchmarks.peers_mechanics import derive_kane  # noqa: E402

Json = dict[str, Any]
NS, QUICK_NS = (24, 32), (16,)
PENDULUM = ROOT / "systems" / "n_link_pendulum.yaml"


REPEATS = 3  # best of: a single run of a large model moved by up to half between bench runs


def measure(n: int, repeats: int = REPEATS) -> Json:
    """eomgen's derive and emit seconds and KanesMethod's derivation seconds at one N, each
    the best of `repeats` runs with SymPy's cache cleared before every run."""
    import eomgen
    from eomgen.api import generated_files

    best: Json = {}
    kane = float("inf")
    for _ in range(repeats):
        clear_sympy_cache()
        start = time.perf_counter()
        eqs = eomgen.load(PENDULUM, {"N": n}).derive()
        derived = time.perf_counter()
        with tempfile.TemporaryDirectory() as out:
            files = generated_files(eqs, out)
            emitted = time.perf_counter()
            alone = generated_files(eqs, out, jacobians=())
            equations = time.perf_counter()
        if not best or emitted - start < best["derive_s"] + best["emit_s"]:
            best = {"derive_s": derived - start, "emit_s": emitted - derived}
            best["bytes"] = sum(len(text) for text in files.values())
        if equations - emitted < best.get("equations_s", float("inf")):
            best["equations_s"] = equations - emitted
            best["equations_bytes"] = sum(len(text) for text in alone.values())
        clear_sympy_cache()
        kane_start = time.perf_counter()
        derive_kane(n)
        kane = min(kane, time.perf_counter() - kane_start)
    return {"n": n, **best, "kane_s": kane, "repeats": repeats}


def section(quick: bool, log: Callable[[str], None] = print) -> Json:
    """Every N of the section, or what went wrong (recorded, and the bench goes on)."""
    try:
        rows = []
        for n in QUICK_NS if quick else NS:
            rows.append(measure(n, 1 if quick else REPEATS))
            r = rows[-1]
            log(
                f"  N = {n}: derive {r['derive_s']:.2f} s, emit {r['emit_s']:.2f} s "
                f"({r['equations_s']:.2f} s without Jacobians), KanesMethod {r['kane_s']:.2f} s"
            )
        return {"ok": True, "rows": rows}
    except Exception as exc:
        log(f"  FAILED {type(exc).__name__}: {exc}")
        return {"ok": False, "error": f"{type(exc).__name__}: {exc}"}


def markdown(rec: Json | None) -> str:
    """Section I of RESULTS.md."""
    if not rec:
        return ""
    head = "## I. Large pendulums: eomgen derive + emit against KanesMethod's derivation\n\n"
    if "rows" not in rec:
        return head + f"FAILED: {rec.get('error')}\n"
    lines = [
        "| N | eomgen derive s | emit s | emit / derive | derive + emit s "
        "| KanesMethod derive s | (derive + emit) / Kane | C + NumPy bytes "
        "| emit s, no Jacobians | (derive + that) / Kane | bytes, no Jacobians |",
        "|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|",
    ]
    for r in rec["rows"]:
        total = r["derive_s"] + r["emit_s"]
        alone = r["derive_s"] + r["equations_s"]
        lines.append(
            f"| {r['n']} | {r['derive_s']:.2f} | {r['emit_s']:.2f} | "
            f"{r['emit_s'] / r['derive_s']:.2f} | {total:.2f} | {r['kane_s']:.2f} | "
            f"{total / r['kane_s']:.3f} | {r['bytes']:,} | {r['equations_s']:.2f} | "
            f"{alone / r['kane_s']:.3f} | {r['equations_bytes']:,} |"
        )
    repeats = rec["rows"][0].get("repeats", 1) if rec["rows"] else 1
    note = (
        f"\nBest of {repeats} runs each, SymPy's cache cleared before every run. *emit* is the "
        "default emission, with the sparse Jacobians d(dx/dt)/dx, /du, /dp in both targets; "
        "*no Jacobians* is `eomgen derive --jacobians none`, the equations alone (rhs, M, F, "
        "outputs), which is what KanesMethod's derivation gives. Issue targets: emission no "
        "more than 3x the derivation, and derive + emit at N = 32 within 1/10 of KanesMethod's "
        "derivation.\n"
    )
    return head + "\n".join(lines) + "\n" + note


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--quick", action="store_true", help=f"N in {QUICK_NS} only")
    args = ap.parse_args(argv)
    print(markdown(section(args.quick)))
    return 0


if __name__ == "__main__":
    sys.exit(main())
