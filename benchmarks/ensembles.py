"""Section H of ``make bench``: ensembles (eomgen.ensemble), serially in this process against
a Dask LocalCluster of two single-threaded worker processes on this machine.

Two workloads, each verified: the cluster's result must equal the serial one byte for byte.

* the batched right-hand side of the N-link pendulum (``evaluate_states``, the compiled C):
  states per second, the states shipped to the workers in chunks;
* an ensemble of sleigh integrations (``simulate_ensemble``): members (one run of 351
  samples each, DOP853 at rtol 1e-10) per second.

The cluster's start and each worker's first derivation and compilation are timed apart and
left out of the rates (a warm-up call runs first). Run alone::

    python benchmarks/ensembles.py [--quick] [--output build/bench/ensembles.md]
"""

from __future__ import annotations

import argparse
import os
import sys
import tempfile
import time
from collections.abc import Callable
from pathlib import Path
from typing import Any

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
if str(ROOT) not in sys.path:  # `python benchmarks/ensembles.py` puts benchmarks/ first
    sys.path.insert(0, str(ROOT))

Json = dict[str, Any]
WORKERS = 2
PENDULUM_N, QUICK_PENDULUM_N = 8, 4
STATES, QUICK_STATES = 400_000, 50_000
MEMBERS, QUICK_MEMBERS = 96, 16
SEED = 20261224


def _best(function: Callable[[], Any], repeats: int) -> tuple[float, Any]:
    """The shortest wall time of `repeats` calls, and the last call's result."""
    best, result = float("inf"), None
    for _ in range(repeats):
        start = time.perf_counter()
        result = function()
        best = min(best, time.perf_counter() - start)
    return best, result


def _members_table(folder: Path, count: int) -> Path:
    """`count` sleigh members: u0 across (-1.9, 1.9), the initial yaw across [0, 1]."""
    path = folder / f"sleigh_{count}.csv"
    grid = zip(np.linspace(-1.9, 1.9, count), np.linspace(0.0, 1.0, count))
    rows = [f"{float(u0)!r},{float(psi)!r}" for u0, psi in grid]
    path.write_text("u0,psi\n" + "\n".join(rows) + "\n", encoding="utf-8")
    return path


def run(quick: bool = False, log: Callable[[str], None] = print) -> Json:
    """Measure both workloads serially and on the LocalCluster."""
    import eomgen
    from eomgen.ensemble.cluster import connect
    from eomgen.ensemble.runs import csv_text, simulate_ensemble
    from eomgen.ensemble.states import evaluate_states
    from eomgen.simulation import choose_run

    repeats = 1 if quick else 3
    n = QUICK_PENDULUM_N if quick else PENDULUM_N
    count = QUICK_STATES if quick else STATES
    members = QUICK_MEMBERS if quick else MEMBERS
    model = eomgen.compile(eomgen.load(ROOT / "systems" / "n_link_pendulum.yaml", {"N": n}))
    states = np.random.default_rng(SEED).normal(size=(count, model.shape.nx))
    sleigh = eomgen.load(ROOT / "systems" / "sleigh.yaml")
    run_ = choose_run(sleigh, None)
    rows: list[Json] = []
    with tempfile.TemporaryDirectory(prefix="eomgen_bench_ens_") as folder:
        table = _members_table(Path(folder), members)
        evaluate_states(model, "rhs", 0.0, states[:10])  # warm-up, untimed
        rhs_serial, here = _best(lambda: evaluate_states(model, "rhs", 0.0, states), repeats)
        ens_serial, alone = _best(lambda: simulate_ensemble(sleigh, run_, table), repeats)
        start = time.perf_counter()
        with connect(None, WORKERS) as client:
            started = time.perf_counter() - start
            start = time.perf_counter()
            evaluate_states(model, "rhs", 0.0, states[:100], client=client, chunk=50)
            small = _members_table(Path(folder), 2)
            simulate_ensemble(sleigh, run_, small, client=client, chunk=1)
            warm = time.perf_counter() - start
            chunk = -(-count // (4 * WORKERS))
            rhs_cluster, there = _best(
                lambda: evaluate_states(model, "rhs", 0.0, states, client=client, chunk=chunk),
                repeats,
            )
            ens_cluster, spread = _best(
                lambda: simulate_ensemble(sleigh, run_, table, client=client), repeats
            )
    rows.append(
        {
            "workload": f"pendulum N={n}, batched rhs (C)",
            "unit": "states",
            "count": count,
            "serial_s": rhs_serial,
            "cluster_s": rhs_cluster,
            "identical": here.tobytes() == there.tobytes(),
        }
    )
    rows.append(
        {
            "workload": "sleigh ensemble, one DOP853 run per member",
            "unit": "members",
            "count": members,
            "serial_s": ens_serial,
            "cluster_s": ens_cluster,
            "identical": csv_text(alone) == csv_text(spread),
        }
    )
    for row in rows:
        log(
            f"  {row['workload']}: {row['count'] / row['serial_s']:.4g} {row['unit']}/s serial, "
            f"{row['count'] / row['cluster_s']:.4g} on {WORKERS} workers "
            f"({'identical' if row['identical'] else 'DIFFERENT'})"
        )
    return {
        "ok": all(row["identical"] for row in rows),
        "workers": WORKERS,
        "cores": os.cpu_count(),
        "start_s": started,
        "warm_up_s": warm,
        "loadavg": os.getloadavg(),
        "rows": rows,
    }


def section(quick: bool, log: Callable[[str], None] = print) -> Json:
    """`run`, or what went wrong (section H of benchmarks/run.py records it and goes on)."""
    try:
        return run(quick, log)
    except Exception as exc:
        log(f"  FAILED {type(exc).__name__}: {exc}")
        return {"ok": False, "error": f"{type(exc).__name__}: {exc}"}


def markdown(rec: Json | None) -> str:
    """Section H of RESULTS.md."""
    head = "## H. Ensembles, serial against a Dask LocalCluster\n\n"
    if not rec:
        return ""
    if "rows" not in rec:
        return head + f"FAILED: {rec.get('error')}\n"
    lines = [
        "| workload | size | serial /s | LocalCluster /s | speed-up | same bytes |",
        "|---|---:|---:|---:|---:|---|",
    ]
    for row in rec["rows"]:
        serial, cluster = row["count"] / row["serial_s"], row["count"] / row["cluster_s"]
        lines.append(
            f"| {row['workload']} | {row['count']} {row['unit']} | {serial:.4g} | {cluster:.4g} | "
            f"{cluster / serial:.2f} | {'yes' if row['identical'] else 'NO'} |"
        )
    load = ", ".join(f"{v:.2f}" for v in rec["loadavg"])
    return (
        head + "`benchmarks/ensembles.py`: `eomgen.ensemble` with `client=None` (one chunk, this "
        f"process) and on a LocalCluster of {rec['workers']} single-threaded worker processes "
        f"on this {rec['cores']}-core machine; best of the repeats, wall time. The cluster took "
        f"{rec['start_s']:.2f} s to start and {rec['warm_up_s']:.2f} s for the workers' first "
        "derivation and compilation, both left out of the rates. "
        f"Load average at the end: {load} (the machine was shared while this ran).\n\n"
        + "\n".join(lines)
        + "\n"
    )


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--quick", action="store_true", help="smaller workloads, one repeat")
    parser.add_argument("--output", type=Path, default=Path("build/bench/ensembles.md"))
    args = parser.parse_args()
    rec = run(args.quick)
    args.output.parent.mkdir(parents=True, exist_ok=True)
    args.output.write_text(markdown(rec), encoding="utf-8")
    print(f"wrote {args.output}")
    return 0 if rec["ok"] else 1


if __name__ == "__main__":
    sys.exit(main())
