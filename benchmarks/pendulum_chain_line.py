"""Sections A to D of ``make bench``: eomgen on the systems that scale, and the pendulum's C
back to back with its peers' C.

* A -- eomgen on the planar N-link pendulum (``systems/n_link_pendulum.yaml``):
  derivation (load + derive), emission (``generated_files``: CSE, printing,
  rendering), the rhs operation count, C ns/call (``ctiming``), NumPy µs per
  single-state call and batched throughput (10 000 states per call), and the same
  calls through ``eomgen.compile`` (``compiled.py``);
* B -- the same columns for the mass chain (``systems/mass_chain.yaml``);
* C -- the 500-mass transmission line: derive + emit wall time (and the CLI end to end);
* D -- per N and back to back with eomgen's C, the plain SymPy reference C
  (``peers_reference.bench_reference_c``) and CasADi's generated C
  (``peers_casadi.bench_casadi``): :func:`paired_c`. The derivation peers of section D
  are ``peers.run_all``.

Every result is verified numerically: the pendulum against ``pendulum.pendulum_rhs_numpy``,
the mass chain against its closed form ``q_ddot = -(k/m) (2 q_i - q_{i-1} - q_{i+1})``.
"""

from __future__ import annotations

import subprocess
import sys
import time
from collections.abc import Callable, Sequence
from pathlib import Path

import numpy as np

from benchmarks import compiled, ctiming
from benchmarks.config import (
    BATCH,
    LINE_N,
    MASS_CHAIN,
    PENDULUM,
    ROOT,
    SEED,
    TRANSMISSION_LINE,
    Json,
)
from benchmarks.derive_emit import check_ops, derive_and_emit, header_parameter_order
from benchmarks.measure import combine_passes, failure, import_module, max_err, numpy_timings, timed
from benchmarks.peers_casadi import bench_casadi
from benchmarks.peers_reference import bench_reference_c
from benchmarks.pendulum import PARAMS, pendulum_rhs_numpy, pendulum_state
from benchmarks.tables import num

# --------------------------------------------------------------------------- A: pendulum


def bench_pendulum(n: int, out_dir: Path, repeats: int, ncalls: int) -> Json:
    try:
        rec = derive_and_emit(PENDULUM, {"N": n}, out_dir, repeats)
        order = header_parameter_order(Path(rec["header"]), rec["name"])
        if order != ["m", "l", "g"]:
            raise AssertionError(f"header parameter order {order}, expected m, l, g")
        rec["parameter_order"] = order
        module = import_module(Path(rec["module"]), f"bench_pendulum_{n}")
        check_ops(rec, module)
        p = np.array(PARAMS)
        if not np.allclose(module.DEFAULT_PARAMETERS, p):
            raise AssertionError(f"DEFAULT_PARAMETERS {module.DEFAULT_PARAMETERS} != {p}")
        x = pendulum_state(n)
        rng = np.random.default_rng(SEED + n)
        batch = x + 0.3 * rng.standard_normal((BATCH, 2 * n))
        timing, single, out = numpy_timings(module, x, batch, ncalls)
        rec["numpy"] = timing
        rec["numpy_max_err"] = max_err(single, pendulum_rhs_numpy(x))
        rows = range(0, BATCH, BATCH // 8)
        rec["numpy_batch_max_err"] = max(
            max_err(out[i], pendulum_rhs_numpy(batch[i])) for i in rows
        )
        entry, single, out = compiled.compiled_timings(
            Path(rec["header"]), module, x, batch, ncalls
        )
        rec["compiled"] = entry
        rec["compiled_max_err"] = max_err(single, pendulum_rhs_numpy(x))
        rec["compiled_batch_max_err"] = max(
            max_err(out[i], pendulum_rhs_numpy(batch[i])) for i in rows
        )
        return rec
    except Exception as exc:
        return failure(exc)


def eomgen_c_pendulum(rec: Json, n: int, target_seconds: float) -> Json:
    try:
        timing = ctiming.time_eomgen_header(
            rec["header"],
            rec["name"],
            x0=list(pendulum_state(n)),
            p=list(PARAMS),
            target_seconds=target_seconds,
        )
        ref = pendulum_rhs_numpy(pendulum_state(n))
        return {
            "ok": True,
            "ns_per_call": timing.ns_per_call,
            "max_abs_err": max_err(timing.dxdt0, ref),
            "c_timing": timing.to_dict(),
        }
    except Exception as exc:
        return failure(exc)


def _c_once(which: str, n: int, rec: Json, target_seconds: float, first: bool, quick: bool) -> Json:
    if which == "eomgen":
        if not rec.get("ok"):
            return {"ok": False, "error": "eomgen stage A failed"}
        return eomgen_c_pendulum(rec, n, target_seconds)
    if which == "reference":
        return bench_reference_c(n, target_seconds=target_seconds)
    reps = 3 if first and not quick else 1
    return bench_casadi(n, repeats=reps, target_seconds=target_seconds)


def paired_c(
    ns: Sequence[int],
    recs: dict[str, Json],
    passes: int,
    target_seconds: float,
    quick: bool,
    log: Callable[[str], None],
) -> dict[str, Json]:
    """eomgen's, the reference's and CasADi's pendulum C, back to back per N, in ``passes``.

    Each pass goes over every N and times the three implementations one right after
    the other (the order reverses from one N to the next and from one pass to the
    next), so repeated timings of one N are spread over the whole block rather than
    bunched in one noisy burst. Each implementation's ``ns_per_call`` is its minimum
    over passes (each pass already the minimum of 3 harness executions).
    """
    base = ["eomgen", "reference", "casadi"]
    runs: dict[int, dict[str, list[Json]]] = {n: {k: [] for k in base} for n in ns}
    for r in range(max(1, passes)):
        for i, n in enumerate(ns):
            order = base if (i + r) % 2 == 0 else base[::-1]
            for which in order:
                rec = recs.get(str(n), {})
                runs[n][which].append(_c_once(which, n, rec, target_seconds, r == 0, quick))
            got = {k: runs[n][k][-1].get("ns_per_call") for k in base}
            log(
                f"  pass {r + 1}/{passes} N={n:<3} C ns/call: eomgen {num(got['eomgen'])}  "
                f"reference {num(got['reference'])}  casadi {num(got['casadi'])}"
            )
    out: dict[str, Json] = {}
    for n in ns:
        out[str(n)] = {"passes": passes, **{k: combine_passes(v) for k, v in runs[n].items()}}
    return out


# --------------------------------------------------------------------------- B: mass chain


def mass_chain_rhs(x: np.ndarray, m: float, k: float) -> np.ndarray:
    """Closed form: walls at both ends, ``q_ddot_i = -(k/m) (2 q_i - q_{i-1} - q_{i+1})``."""
    n = x.shape[-1] // 2
    q, qd = x[..., :n], x[..., n:]
    padded = np.concatenate([np.zeros((*q.shape[:-1], 1)), q, np.zeros((*q.shape[:-1], 1))], -1)
    acc = -(k / m) * (2.0 * q - padded[..., :-2] - padded[..., 2:])
    return np.concatenate([qd, acc], axis=-1)


def bench_chain(n: int, out_dir: Path, repeats: int, ncalls: int, target_seconds: float) -> Json:
    try:
        rec = derive_and_emit(MASS_CHAIN, {"n": n}, out_dir, repeats)
        module = import_module(Path(rec["module"]), f"bench_mass_chain_{n}")
        check_ops(rec, module)
        values = dict(zip(module.PARAMETER_NAMES, module.DEFAULT_PARAMETERS))
        m, k = float(values["m"]), float(values["k"])
        rng = np.random.default_rng(SEED + 1000 + n)
        x = rng.uniform(-0.1, 0.1, 2 * n)
        batch = rng.uniform(-0.1, 0.1, (BATCH, 2 * n))
        timing, single, out = numpy_timings(module, x, batch, ncalls)
        rec["numpy"] = timing
        rec["numpy_max_err"] = max_err(single, mass_chain_rhs(x, m, k))
        rec["numpy_batch_max_err"] = max_err(out, mass_chain_rhs(batch, m, k))
        # p explicitly, in the header's order: ctiming's p=None path memcpy()s from
        # <name>_default_parameters, which the header defines as a function, not an array
        order = header_parameter_order(Path(rec["header"]), rec["name"])
        if sorted(order) != sorted(values):
            raise AssertionError(f"header parameters {order}, module {sorted(values)}")
        c = ctiming.time_eomgen_header(
            rec["header"],
            rec["name"],
            x0=list(x),
            p=[float(values[k]) for k in order],
            target_seconds=target_seconds,
        )
        rec["c"] = {
            "ok": True,
            "ns_per_call": c.ns_per_call,
            "max_abs_err": max_err(c.dxdt0, mass_chain_rhs(x, m, k)),
            "c_timing": c.to_dict(),
        }
        rec["state"] = f"uniform(-0.1, 0.1), numpy seed {SEED + 1000 + n}"
        return rec
    except Exception as exc:
        return failure(exc)


# --------------------------------------------------------------------------- C: transmission line


def bench_line(out_dir: Path, with_cli: bool) -> Json:
    try:
        import eomgen
        from eomgen.api import generated_files
        from eomgen.emit.files import write_atomically

        t0 = time.perf_counter()
        eqs = eomgen.load(TRANSMISSION_LINE, {"n": LINE_N}).derive()
        t1 = time.perf_counter()
        files = generated_files(eqs, out_dir)
        t2 = time.perf_counter()
        write_atomically(files)
        t3 = time.perf_counter()
        rec: Json = {
            "ok": True,
            "n": LINE_N,
            "nq": eqs.nq,
            "derive_s": t1 - t0,
            "emit_s": t2 - t1,
            "write_s": t3 - t2,
            "derive_emit_s": t2 - t0,
            "bytes": sum(len(text) for text in files.values()),
        }
        exe = Path(sys.executable).parent / "eomgen"
        if with_cli and exe.exists():
            cli_dir = out_dir / "cli"
            cmd = [str(exe), "derive", str(TRANSMISSION_LINE), "-o", str(cli_dir), "-q"]
            proc, cli_s = timed(
                lambda: subprocess.run(cmd, capture_output=True, text=True, cwd=ROOT, check=False)
            )
            rec["cli_s"] = cli_s if proc.returncode == 0 else None
            rec["cli_rc"] = proc.returncode
            if proc.returncode != 0:
                rec["cli_stderr_tail"] = proc.stderr[-2000:]
        return rec
    except Exception as exc:
        return failure(exc)
