"""``make bench``: eomgen's derivation, emission and evaluation speed, against peers.

Run from the repository root::

    python benchmarks/run.py --output benchmarks/RESULTS.md [--quick] [--json PATH]
    python benchmarks/run.py --only disc     # one section; report in build/bench/

One run measures, in one process, the sections of ``config.SECTIONS``:

* A-C -- eomgen on the N-link pendulum, the mass chain and the transmission line
  (``pendulum_chain_line.py``);
* D -- the pendulum's peers (``peers.run_all``: LagrangesMethod, KanesMethod, PyDy) and, per
  N and back to back with eomgen's C, the reference C and CasADi's C
  (``pendulum_chain_line.paired_c``);
* E -- the rolling disc in each applicable eomgen form (``disc_section.py``);
* F to M -- the Hamiltonian form (``hamilton.py``), linearisation (``linear.py``), ensembles
  (``ensembles.py``), large pendulums (``scaling.py``), joint angles (``joints.py``), a
  block-triangular inverse (``inverse.py``), the arm and the four-bar (``multibody.py``; the
  arm's C against Kane's reference C, ``multibody_c.py``) and the Whipple bicycle
  (``bicycle.py``); the reference C of the arm and the bicycle is printed from Kane's M and F
  by ``kane_c.py``.

It writes a Markdown report (``--output``; ``report.py``) with the machine
(``environment.py``), the versions, the tables and a Targets table judged on this run's
numbers (``judging.py``), and the raw numbers as JSON (``--json``, default ``results.json``
next to the report). Every result is verified numerically. The exit status is 1 if a
measurement failed or a verification exceeded 1e-10 (the report is written either way), 0
otherwise; a target that is missed is a result, not an error.
"""

from __future__ import annotations

import argparse
import json
import os
import shutil
import sys
import tempfile
import time
from collections.abc import Callable, Sequence
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
if str(ROOT) not in sys.path:  # `python benchmarks/run.py` puts benchmarks/ first, not the root
    sys.path.insert(0, str(ROOT))

from benchmarks import (  # noqa: E402
    bicycle,
    ctiming,
    ensembles,
    hamilton,
    inverse,
    joints,
    linear,
    multibody,
    peers,
    scaling,
)
from benchmarks.config import (  # noqa: E402
    BATCH,
    C_CLOCK,
    C_PASS_TARGET_S,
    C_PASSES,
    CHAIN_NS,
    CHAIN_REPEAT_MAX_N,
    JOINT_PENDULUM,
    LINE_N,
    PENDULUM,
    QUICK_CHAIN_NS,
    REPEAT_MAX_N,
    SECTIONS,
    SEED,
    TOL,
    Json,
)
from benchmarks.derive_emit import derive_and_emit  # noqa: E402
from benchmarks.disc_section import bench_disc  # noqa: E402
from benchmarks.environment import environment  # noqa: E402
from benchmarks.judging import notes, problems, targets  # noqa: E402
from benchmarks.measure import PYDY_CALLS, failure, json_safe  # noqa: E402
from benchmarks.pendulum_chain_line import (  # noqa: E402
    bench_chain,
    bench_line,
    bench_pendulum,
    paired_c,
)
from benchmarks.report import report  # noqa: E402
from benchmarks.tables import num  # noqa: E402

PARTIAL_OUTPUT = "build/bench/RESULTS.md"


def say(text: str) -> None:
    print(text, flush=True)


def run(
    quick: bool,
    c_clock: str = C_CLOCK,
    log: Callable[[str], None] = say,
    sections: Sequence[str] = SECTIONS,
) -> Json:
    """Measure the ``sections`` (all by default; "peers" includes the paired C block)."""
    start = time.perf_counter()
    ns = list(peers.QUICK_NS if quick else peers.FULL_NS)
    chain_ns = list(QUICK_CHAIN_NS if quick else CHAIN_NS)
    ncalls = 500 if quick else PYDY_CALLS
    c_target = 0.1 if quick else 0.2
    c_rounds = 1 if quick else C_PASSES
    c_target_pair = 0.1 if quick else C_PASS_TARGET_S
    ctiming.CLOCK = c_clock  # read by every ctiming call, the peers' included
    env = environment()
    log(f"eomgen bench ({'quick' if quick else 'full'}): {env['cpu']}, {env['cores']} cores")
    work = Path(tempfile.mkdtemp(prefix="eomgen_bench_"))
    doc: Json = {
        "meta": {
            **env,
            "quick": quick,
            "pendulum_ns": ns,
            "chain_ns": chain_ns,
            "batch": BATCH,
            "python_calls": ncalls,
            "c_target_seconds": c_target,
            "c_runs": 3,
            "c_rounds": c_rounds,
            "c_pass_target_seconds": c_target_pair,
            "c_clock": c_clock,
            "tolerance": TOL,
            "seed": SEED,
            "sections": list(sections),
        },
        "pendulum": {},
        "chain": {},
        "line": None,
        "peers": None,
        "paired_c": {},
        "disc": None,
        "hamilton": {},
        "linear": None,
        "ensembles": None,
        "scaling": None,
        "joints": {},
        "inverse": None,
        "multibody": {},
        "bicycle": None,
    }
    try:
        import eomgen

        eomgen.load(PENDULUM, {"N": 1}).derive()  # imports and parser warm-up, untimed

        if "pendulum" in sections:
            log("A. eomgen, N-link pendulum")
            for n in ns:
                reps = 1 if quick or n > REPEAT_MAX_N else 3
                rec = bench_pendulum(n, work / f"pendulum{n}", reps, ncalls)
                doc["pendulum"][str(n)] = rec
                if rec["ok"]:
                    npy = rec["numpy"]
                    log(
                        f"  N={n:<3} derive {rec['derive_s']:.3f} s  emit {rec['emit_s']:.3f} s  "
                        f"ops {rec['rhs_ops']}  numpy {npy['single_call_us']:.1f} us/call, "
                        f"{npy['batch_ns_per_state']:.0f} ns/state (err {rec['numpy_max_err']:.1e})"
                    )
                else:
                    log(f"  N={n:<3} FAILED {rec['error']}")

        if "chain" in sections:
            log("B. eomgen, mass chain")
            for n in chain_ns:
                reps = 1 if quick or n > CHAIN_REPEAT_MAX_N else 3
                rec = bench_chain(n, work / f"chain{n}", reps, ncalls, c_target)
                doc["chain"][str(n)] = rec
                if rec["ok"]:
                    log(
                        f"  n={n:<4} derive {rec['derive_s']:.3f} s  emit {rec['emit_s']:.3f} s  "
                        f"ops {rec['rhs_ops']}  C {rec['c']['ns_per_call']:.1f} ns "
                        f"(err {rec['c']['max_abs_err']:.1e})  numpy "
                        f"{rec['numpy']['single_call_us']:.1f} us/call, "
                        f"{rec['numpy']['batch_ns_per_state']:.0f} ns/state"
                    )
                else:
                    log(f"  n={n:<4} FAILED {rec['error']}")

        if "line" in sections:
            log(f"C. eomgen, transmission line n={LINE_N}")
            doc["line"] = bench_line(work / "line", with_cli=not quick)
            line = doc["line"]
            if line["ok"]:
                log(
                    f"  derive {line['derive_s']:.2f} s + emit {line['emit_s']:.2f} s = "
                    f"{line['derive_emit_s']:.2f} s"
                    + (f"; CLI {line['cli_s']:.2f} s" if line.get("cli_s") else "")
                )
            else:
                log(f"  FAILED {line['error']}")

        if "peers" in sections:
            log("D. peers (peers.run_all: LagrangesMethod, KanesMethod, PyDy)")
            try:
                doc["peers"] = peers.run_all(
                    ns,
                    quick=quick,
                    peers=("lagrange", "kane", "pydy_lambdify", "pydy_cython"),
                    log=lambda s: log("  " + s),
                )
            except Exception as exc:
                doc["peers"] = failure(exc)
                log(f"  run_all FAILED {exc}")

            log(
                f"D. C back to back per N, {c_rounds} pass(es) over all N: eomgen header, "
                "sympy.cse+ccode+LU reference, CasADi"
            )
            doc["paired_c"] = paired_c(ns, doc["pendulum"], c_rounds, c_target_pair, quick, log)
            for n in ns:
                pair = doc["paired_c"][str(n)]
                rec = doc["pendulum"].get(str(n), {})
                if rec.get("ok"):
                    rec["c"] = pair["eomgen"]
                log(
                    f"  N={n:<3} best C ns/call: eomgen {num(pair['eomgen'].get('ns_per_call'))} "
                    f"(err {num(pair['eomgen'].get('max_abs_err'), '.1e')})  reference "
                    f"{num(pair['reference'].get('ns_per_call'))}  casadi "
                    f"{num(pair['casadi'].get('ns_per_call'))}"
                )
        if "disc" in sections:
            log("E. rolling disc: eomgen's forms, KanesMethod, PyDy, Kane's M, F as reference C")
            doc["disc"] = bench_disc(
                work / "disc", 1 if quick else 3, ncalls, c_rounds, c_target_pair, log
            )
            if not doc["disc"]["ok"]:
                log(f"  FAILED {doc['disc']['error']}")
        if "hamilton" in sections:
            log("F. N-link pendulum: Hamiltonian form against Euler-Lagrange, C back to back")
            doc["hamilton"] = hamilton.bench_hamilton(
                derive_and_emit,
                PENDULUM,
                work / "hamilton",
                hamilton.QUICK_NS if quick else hamilton.NS,
                1 if quick else 3,
                c_rounds,
                c_target_pair,
                log,
            )
        if "linear" in sections:
            log("G. N-link pendulum linearised at rest: eomgen against KanesMethod.linearize")
            try:
                doc["linear"] = {
                    "ok": True,
                    "rows": linear.run(linear.QUICK_NS if quick else linear.NS),
                    "disc": linear.run_disc(linear.DISC_SPEEDS),
                }
                log(linear.table(doc["linear"]["rows"]))
                log(linear.disc_table(doc["linear"]["disc"]))
            except Exception as exc:
                doc["linear"] = failure(exc)
                log(f"  FAILED {exc}")
        if "ensembles" in sections:  # section H: benchmarks/ensembles.py
            log("H. ensembles, serial against a LocalCluster of two workers")
            doc["ensembles"] = ensembles.section(quick, log)
        if "scaling" in sections:  # section I: benchmarks/scaling.py
            log("I. large pendulums: eomgen derive + emit against KanesMethod's derivation")
            doc["scaling"] = scaling.section(quick, log)
        if "joints" in sections:
            log("J. N-link pendulum in joint angles (frames and joints) against absolute angles")
            doc["joints"] = joints.section(
                derive_and_emit,
                PENDULUM,
                JOINT_PENDULUM,
                work / "joints",
                joints.QUICK_NS if quick else joints.NS,
                log,
                1 if quick else joints.REPEATS,
            )
        if "inverse" in sections:  # section K: benchmarks/inverse.py
            log("K. a 5 x 5 bicycle-like A_d: block-triangular inverse against a whole adjugate")
            doc["inverse"] = inverse.section(quick, log)
        if "multibody" in sections:  # section L: benchmarks/multibody.py
            log("L. the six-joint arm and the four-bar: eomgen against KanesMethod, and its C")
            doc["multibody"] = multibody.section(derive_and_emit, work / "multibody", log, quick)
        if "bicycle" in sections:  # section M: benchmarks/bicycle.py
            log("M. the Whipple bicycle: eomgen against KanesMethod + its Linearizer")
            doc["bicycle"] = bicycle.section(quick, log)
    finally:
        shutil.rmtree(work, ignore_errors=True)
    doc["meta"]["loadavg_end"] = os.getloadavg()
    doc["meta"]["wall_s"] = time.perf_counter() - start
    doc["targets"] = targets(doc) if {"pendulum", "line", "peers"} <= set(sections) else []
    doc["problems"] = problems(doc)
    doc["notes"] = notes(doc)
    safe: Json = json_safe(doc)
    return safe


def main(argv: Sequence[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument(
        "--output",
        help="Markdown report path (default benchmarks/RESULTS.md; with --only "
        f"{PARTIAL_OUTPUT}, so that a partial run leaves the full report alone)",
    )
    ap.add_argument("--json", help="raw results path (default: results.json next to --output)")
    ap.add_argument(
        "--quick",
        action="store_true",
        help=f"pendulum N in {peers.QUICK_NS}, chain n in {QUICK_CHAIN_NS}, 1 repeat, "
        "shorter timings",
    )
    ap.add_argument(
        "--c-clock",
        choices=ctiming.CLOCKS,
        default=C_CLOCK,
        help=f"clock of the C timing harness (default {C_CLOCK}; CLOCK_MONOTONIC is wall time)",
    )
    ap.add_argument(
        "--only",
        help=f"comma-separated sections to run, of {','.join(SECTIONS)} (default all); "
        "`--only disc` measures the rolling disc alone",
    )
    args = ap.parse_args(argv)
    sections = SECTIONS
    if args.only:
        sections = tuple(v.strip() for v in args.only.split(",") if v.strip())
        unknown = sorted(set(sections) - set(SECTIONS))
        if unknown or not sections:
            ap.error(f"--only: unknown section(s) {', '.join(unknown)}; choose from {SECTIONS}")
    default_output = "benchmarks/RESULTS.md" if sections == SECTIONS else PARTIAL_OUTPUT
    output = Path(args.output or default_output)
    json_path = Path(args.json) if args.json else output.with_name("results.json")
    doc = run(args.quick, args.c_clock, sections=sections)
    output.parent.mkdir(parents=True, exist_ok=True)
    output.write_text(report(doc), encoding="utf-8")
    json_path.parent.mkdir(parents=True, exist_ok=True)
    json_path.write_text(json.dumps(doc, indent=1) + "\n", encoding="utf-8")
    say("Targets:")
    for t in doc["targets"]:
        say(f"  ({t['id']}) {t['result']:<4} {t['target']}: {t['detail']}")
    for n in doc["notes"]:
        say(f"  NOTE {n}")
    for p in doc["problems"]:
        say(f"  PROBLEM {p}")
    say(f"wrote {output} and {json_path} ({doc['meta']['wall_s']:.0f} s)")
    return 1 if doc["problems"] else 0


if __name__ == "__main__":
    sys.exit(main())
