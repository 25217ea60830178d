"""``make bench``: eomgen's derivation, emission and evaluation speed, against peers.

Run from the repository root::

    python benchmarks/run.py --output benchmarks/RESULTS.md [--quick] [--json PATH]
    python benchmarks/run.py --only disc     # one section; report in build/bench/

One run measures, in one process:

* A -- eomgen on the planar N-link pendulum (``systems/n_link_pendulum.yaml``):
  derivation (load + derive), emission (``generated_files``: CSE, printing,
  rendering), the rhs operation count, C ns/call (``ctiming``), NumPy µs per
  single-state call and batched throughput (10 000 states per call);
* B -- the same columns for the mass chain (``systems/mass_chain.yaml``);
* C -- the 500-mass transmission line: derive + emit wall time;
* D -- the peers (``peers.run_all``: LagrangesMethod, KanesMethod, PyDy), and,
  per N and back to back with eomgen's C, the plain SymPy reference C
  (``peers.bench_reference_c``) and CasADi's generated C (``peers.bench_casadi``);
* E -- the rolling disc (``systems/rolling_disc.yaml``) in each applicable eomgen form
  (the hamilton form compared through its solved q̇, q̈), against KanesMethod, PyDy and a
  reference C from Kane's M and F (``disc.py``).

It writes a Markdown report (``--output``) with the machine, the versions, the
tables and a Targets table judged on this run's numbers, and the raw numbers as
JSON (``--json``, default ``results.json`` next to the report). Every result is
verified numerically: the pendulum against ``peers.pendulum_rhs_numpy``, the
mass chain against its closed form ``q_ddot = -(k/m) (2 q_i - q_{i-1} - q_{i+1})``,
the disc against KanesMethod's M and F evaluated by SymPy at the same state.
The exit status is 1 if a measurement failed or a verification exceeded 1e-10
(the report is written either way), 0 otherwise; a target that is missed is a
result, not an error.
"""

from __future__ import annotations

import argparse
import importlib.util
import json
import os
import platform
import re
import shutil
import statistics
import subprocess
import sys
import tempfile
import time
import traceback
from collections.abc import Callable, Sequence
from functools import partial
from pathlib import Path
from types import ModuleType
from typing import Any

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
if str(ROOT) not in sys.path:  # `python benchmarks/run.py` puts benchmarks/ first, not the root
    sys.path.insert(0, str(ROOT))

from benchmarks import (  # noqa: E402
    bicycle,
    compiled,
    ctiming,
    disc,
    ensembles,
    hamilton,
    inverse,
    joints,
    linear,
    multibody,
    peers,
    scaling,
)

PENDULUM = ROOT / "systems" / "n_link_pendulum.yaml"
JOINT_PENDULUM = ROOT / "systems" / "n_link_pendulum_joints.yaml"
MASS_CHAIN = ROOT / "systems" / "mass_chain.yaml"
TRANSMISSION_LINE = ROOT / "systems" / "transmission_line.yaml"
DISC = ROOT / "systems" / "rolling_disc.yaml"

CHAIN_NS: tuple[int, ...] = (10, 50, 100, 500)
QUICK_CHAIN_NS: tuple[int, ...] = (10, 100)
LINE_N = 500
BATCH = 10_000
TOL = 1e-10
HAMILTON_TOL = (
    1e-9  # relative: the reference ṗ uses a central difference of M (benchmarks/hamilton.py)
)
REPEAT_MAX_N = 10  # median of 3 derivations/emissions up to this size, 1 run above
CHAIN_REPEAT_MAX_N = 100
MARGIN = 0.03  # a target result this close to its threshold is flagged as marginal
BATCH_BUDGET_S = 0.25  # per round; 3 rounds
SEED = 20240611
C_CLOCK = "CLOCK_THREAD_CPUTIME_ID"  # C harness clock: on-CPU time, immune to time-sharing
C_PASSES = 4  # passes of the back-to-back pendulum C block; the min over passes is reported
C_PASS_TARGET_S = 0.15  # harness seconds per execution in that block (3 executions per timing)

Json = dict[str, Any]


def say(text: str) -> None:
    print(text, flush=True)


# --------------------------------------------------------------------------- timing helpers


def timed(fn: Callable[[], Any]) -> tuple[Any, float]:
    t0 = time.perf_counter()
    value = fn()
    return value, time.perf_counter() - t0


def repeated(fn: Callable[[], Any], repeats: int) -> tuple[Any, float, list[float], list[float]]:
    """Run ``fn`` ``repeats`` times, nothing cleared in between.

    Returns the last value, the median wall time and the wall and process-CPU
    samples (CPU well below wall means other processes took the cores).
    """
    samples: list[float] = []
    cpu: list[float] = []
    value = None
    for _ in range(max(1, repeats)):
        c0 = time.process_time()
        value, dt = timed(fn)
        cpu.append(time.process_time() - c0)
        samples.append(dt)
    return value, statistics.median(samples), samples, cpu


def import_module(path: Path, name: str) -> ModuleType:
    spec = importlib.util.spec_from_file_location(name, path)
    if spec is None or spec.loader is None:
        raise ImportError(f"cannot import {path}")
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


def numpy_timings(
    module: ModuleType, x: np.ndarray, batch: np.ndarray, ncalls: int
) -> tuple[Json, np.ndarray, np.ndarray]:
    """Single-state µs/call (as PyDy's per-call timing) and batched ns/state of ``module.rhs``."""
    single = np.asarray(module.rhs(0.0, x), dtype=float)
    call_us, ncalled, rounds = peers._time_python_calls(
        lambda: module.rhs(0.0, x), ncalls, peers.PYDY_CALL_BUDGET_S
    )
    out = np.asarray(module.rhs(0.0, batch), dtype=float)  # warm-up, and kept for validation
    # CPU time of this (single-threaded) process: one batched call takes milliseconds,
    # long enough to be preempted when other processes share the cores
    round_medians: list[float] = []
    times: list[float] = []
    walls: list[float] = []
    for _ in range(3):
        samples: list[float] = []
        start = time.perf_counter()
        while len(samples) < 3 or (
            time.perf_counter() - start < BATCH_BUDGET_S and len(samples) < 25
        ):
            w0, c0 = time.perf_counter(), time.process_time()
            module.rhs(0.0, batch)
            samples.append(time.process_time() - c0)
            walls.append(time.perf_counter() - w0)
        round_medians.append(statistics.median(samples))
        times += samples
    med = min(round_medians)
    result = {
        "single_call_us": call_us,
        "single_round_medians_us": rounds,
        "single_calls_timed": ncalled,
        "batch_size": int(batch.shape[0]),
        "batch_call_s": med,
        "batch_round_medians_s": round_medians,
        "batch_call_samples_s": times,
        "batch_call_wall_samples_s": walls,
        "batch_clock": "process CPU time",
        "batch_ns_per_state": 1e9 * med / batch.shape[0],
        "batch_states_per_s": batch.shape[0] / med,
    }
    return result, single, out


def max_err(got: Sequence[float] | np.ndarray, ref: np.ndarray) -> float:
    a = np.asarray(got, dtype=float)
    if a.shape != ref.shape:
        return float("inf")
    return float(np.max(np.abs(a - ref)))


def failure(exc: BaseException) -> Json:
    return {
        "ok": False,
        "error": f"{type(exc).__name__}: {exc}",
        "traceback_tail": traceback.format_exc().strip().splitlines()[-6:],
    }


# --------------------------------------------------------------------------- eomgen stages


def derive_and_emit(
    path: Path, overrides: dict[str, int], out_dir: Path, repeats: int, form: str | None = None
) -> Json:
    """Time load + derive (in ``form``, default the system's) and ``generated_files``
    (median of ``repeats``), write, count ops."""
    import eomgen
    from eomgen.api import generated_files
    from eomgen.emit.files import write_atomically
    from eomgen.emit.plan import plan

    eqs, derive_s, derive_samples, derive_cpu = repeated(
        lambda: eomgen.load(path, overrides).derive(form), repeats
    )
    files, emit_s, emit_samples, emit_cpu = repeated(lambda: generated_files(eqs, out_dir), repeats)
    _, write_s = timed(lambda: write_atomically(files))
    ops, plan_s = timed(lambda: plan(eqs).operations())
    folder = out_dir / eqs.name
    return {
        "ok": True,
        "name": eqs.name,
        "nq": eqs.nq,
        "nx": eqs.nx,
        "derive_s": derive_s,
        "derive_samples_s": derive_samples,
        "derive_cpu_samples_s": derive_cpu,
        "emit_s": emit_s,
        "emit_samples_s": emit_samples,
        "emit_cpu_samples_s": emit_cpu,
        "write_s": write_s,
        "plan_s": plan_s,
        "ops": ops,
        "rhs_ops": ops["rhs"],
        "header": str(folder / f"{eqs.name}.h"),
        "module": str(folder / f"{eqs.name}.py"),
        "header_lines": files[folder / f"{eqs.name}.h"].count("\n"),
    }


def header_parameter_order(header: Path, prefix: str) -> list[str]:
    """Parameter names of an eomgen header in index order, from its ``<PREFIX>_P_<NAME>`` macros."""
    pattern = rf"^#define {prefix.upper()}_P_(\w+) (\d+)"
    found = sorted((int(i), name) for name, i in re.findall(pattern, header.read_text(), re.M))
    return [name.lower() for _, name in found]


def check_ops(record: Json, module: ModuleType) -> None:
    emitted = getattr(module, "OPERATIONS", {}).get("rhs")
    if emitted is not None and emitted != record["rhs_ops"]:
        raise AssertionError(f"plan() counts {record['rhs_ops']} rhs ops, module says {emitted}")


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
        p = np.array(peers.PARAMS)
        if not np.allclose(module.DEFAULT_PARAMETERS, p):
            raise AssertionError(f"DEFAULT_PARAMETERS {module.DEFAULT_PARAMETERS} != {p}")
        x = peers.pendulum_state(n)
        rng = np.random.default_rng(SEED + n)
        batch = x + 0.3 * rng.standard_normal((BATCH, 2 * n))
        timing, single, out = numpy_timings(module, x, batch, ncalls)
        rec["numpy"] = timing
        rec["numpy_max_err"] = max_err(single, peers.pendulum_rhs_numpy(x))
        rows = range(0, BATCH, BATCH // 8)
        rec["numpy_batch_max_err"] = max(
            max_err(out[i], peers.pendulum_rhs_numpy(batch[i])) for i in rows
        )
        entry, single, out = compiled.compiled_timings(
            Path(rec["header"]), module, x, batch, ncalls
        )
        rec["compiled"] = entry
        rec["compiled_max_err"] = max_err(single, peers.pendulum_rhs_numpy(x))
        rec["compiled_batch_max_err"] = max(
            max_err(out[i], peers.pendulum_rhs_numpy(batch[i])) for i in rows
        )
        return rec
    except Exception as exc:
        return failure(exc)


def eomgen_c_pendulum(rec: Json, n: int, target_seconds: float) -> Json:
    try:
        timing = ctiming.time_eomgen_header(
            rec["header"],
            rec["name"],
            x0=list(peers.pendulum_state(n)),
            p=list(peers.PARAMS),
            target_seconds=target_seconds,
        )
        ref = peers.pendulum_rhs_numpy(peers.pendulum_state(n))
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
        return peers.bench_reference_c(n, target_seconds=target_seconds)
    reps = 3 if first and not quick else 1
    return peers.bench_casadi(n, repeats=reps, target_seconds=target_seconds)


def _combine(results: list[Json]) -> Json:
    """One implementation's passes: fields of the first, ns_per_call = min over passes."""
    out = dict(results[0])
    values = [x.get("ns_per_call") for x in results]
    if all(isinstance(v, (int, float)) for v in values):
        out["ns_per_call"] = min(values)
    out["ns_per_call_passes"] = values
    errors = [x.get("max_abs_err") for x in results]
    if all(isinstance(v, (int, float)) for v in errors):
        out["max_abs_err"] = max(errors)
    if not all(x.get("ok") for x in results):
        out["ok"] = False
        out.setdefault("error", next(x.get("error") for x in results if not x.get("ok")))
    return out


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
                f"  pass {r + 1}/{passes} N={n:<3} C ns/call: eomgen {_num(got['eomgen'])}  "
                f"reference {_num(got['reference'])}  casadi {_num(got['casadi'])}"
            )
    out: dict[str, Json] = {}
    for n in ns:
        out[str(n)] = {"passes": passes, **{k: _combine(v) for k, v in runs[n].items()}}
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


# --------------------------------------------------------------------------- E: rolling disc


def _disc_reference(kane: disc.KaneDisc, p: list[float], r: float, seed: int) -> Json:
    """Kane's ``M_full^-1 F_full`` (``disc.kane_numeric``) at the disc state and at 8 rows of
    the batch, as the quantities of ``disc.quantities``; raises if a state does not roll."""
    x = disc.state_vector(disc.KANE_STATE, disc.STATE, r)
    dx, residual = disc.kane_numeric(kane, x, p)
    states = disc.batch_states(BATCH, seed)
    xb = disc.state_vector(disc.KANE_STATE, states, r)
    rows: dict[int, Json] = {}
    for i in range(0, BATCH, BATCH // 8):
        dxi, res_i = disc.kane_numeric(kane, xb[i], p)
        residual = max(residual, res_i)
        rows[i] = disc.quantities(disc.KANE_STATE, xb[i], dxi, r)
    if residual > 1e-12:
        raise AssertionError(f"the Kane states do not roll: constraint residual {residual:.1e}")
    state = disc.quantities(disc.KANE_STATE, x, dx, r)
    return {"x": x, "state": state, "residual": residual, "batch": states, "rows": rows}


def _disc_form(
    rec: Json, module: ModuleType, ref: Json, p_values: dict[str, float], ncalls: int
) -> Callable[[float], Json]:
    """NumPy timings and errors of one eomgen form into ``rec``; returns its C timing
    (a function of the harness seconds per execution)."""
    check_ops(rec, module)
    rec["nz"] = int(module.NZ)
    names = list(module.STATE_NAMES)
    r = p_values["r"]
    canonical = module.FORM == "hamilton"
    if canonical:  # compared through z = (q̇, q̈, λ), as the multiplier form's (q̇, q̈)
        nq = int(module.NQ)
        names = names[:nq] + [f"{n}_dot" for n in names[:nq]]
    x = disc.state_vector(names, disc.STATE, r)
    batch = disc.state_vector(names, ref["batch"], r)
    if canonical:
        x, batch = _momentum_state(module, x), _momentum_state(module, batch)
    timing, single, out = numpy_timings(module, x, batch, ncalls)

    def as_lagrange(xs: np.ndarray, dxdt: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """(q, q̇) and (q̇, q̈) of a hamilton state, from its NumPy solve."""
        if not canonical:
            return xs, dxdt
        z = np.asarray(module.solve(0.0, xs)[1])
        return np.concatenate([xs[..., :nq], z[..., :nq]], axis=-1), z[..., : 2 * nq]

    got = disc.quantities(names, *as_lagrange(x, single), r)
    rec["numpy"] = timing
    rec["compared"] = sorted(set(got) & set(ref["state"]))
    rec["numpy_max_err"] = disc.disagreement(got, ref["state"])
    rec["numpy_batch_max_err"] = max(
        disc.disagreement(disc.quantities(names, *as_lagrange(batch[i], out[i]), r), want)
        for i, want in ref["rows"].items()
    )
    order = header_parameter_order(Path(rec["header"]), rec["name"])
    if order != [n.lower() for n in module.PARAMETER_NAMES]:
        raise AssertionError(f"header parameters {order}, module {module.PARAMETER_NAMES}")
    p = [p_values[k] for k in order]

    def time_c(target_seconds: float) -> Json:
        try:
            t = ctiming.time_eomgen_header(
                rec["header"], rec["name"], x0=list(x), p=p, target_seconds=target_seconds
            )
            dxdt0 = np.asarray(t.dxdt0)
            err = 0.0
            if canonical:  # q̇ of the C rhs against Kane; its ṗ against the checked NumPy rhs
                err = float(np.max(np.abs(dxdt0 - single)))
                xl, dl = as_lagrange(x, single)
                got = disc.quantities(names, xl, np.concatenate([dxdt0[:nq], dl[nq:]]), r)
            else:
                got = disc.quantities(names, x, dxdt0, r)
            return {
                "ok": True,
                "ns_per_call": t.ns_per_call,
                "max_abs_err": max(err, disc.disagreement(got, ref["state"])),
                "c_timing": t.to_dict(),
            }
        except Exception as exc:
            return failure(exc)

    return time_c


def _momentum_state(module: ModuleType, x: np.ndarray) -> np.ndarray:
    """(q, p) from (q, q̇) for a hamilton module: p = M q̇ + b (2.127), with M the first block
    of its mass matrix and b = −F₁ at p = 0 (its first forcing block is p − b)."""
    nq = int(module.NQ)
    at_rest = np.concatenate([x[..., :nq], np.zeros_like(x[..., nq:])], axis=-1)
    mass = np.asarray(module.mass_matrix(0.0, at_rest))[..., :nq, :nq]
    offset = -np.asarray(module.forcing(0.0, at_rest))[..., :nq]
    momenta = np.einsum("...ij,...j->...i", mass, x[..., nq:]) + offset
    return np.concatenate([x[..., :nq], momenta], axis=-1)


def bench_disc(
    work: Path,
    repeats: int,
    ncalls: int,
    passes: int,
    c_target: float,
    log: Callable[[str], None],
) -> Json:
    """The rolling disc (Section 2.10) in every applicable eomgen form, against KanesMethod,
    PyDy and a sympy.cse + ccode reference C from Kane's M and F (``benchmarks/disc.py``).

    Every implementation is compared with Kane's M_full, F_full evaluated by SymPy at the
    same physical state; the C implementations are timed back to back in ``passes``."""
    try:
        import eomgen
        from eomgen.derive.forms import applicable_forms

        forms = applicable_forms(eomgen.load(DISC).model)
        doc: Json = {"ok": True, "forms": forms, "state": disc.STATE, "eomgen": {}}
        keep: Json = {}
        doc["kane"] = disc.bench_kane_disc(repeats=repeats, keep=keep)
        if "disc" not in keep:
            raise RuntimeError(f"KanesMethod failed: {doc['kane'].get('error')}")
        kane: disc.KaneDisc = keep["disc"]
        doc["kane_nz"] = int(kane.km.mass_matrix.shape[0])  # what PyDy and the reference solve
        log(f"  KanesMethod derive {doc['kane']['derive_s']:.3f} s")

        recs = {form: derive_and_emit(DISC, {}, work / form, repeats, form) for form in forms}
        for form, rec in recs.items():
            if not rec["ok"]:
                raise RuntimeError(f"eomgen {form}: {rec['error']}")
        modules = {
            form: import_module(Path(rec["module"]), f"bench_{rec['name']}")
            for form, rec in recs.items()
        }
        first = modules[forms[0]]
        p_values = {
            n.lower(): float(v) for n, v in zip(first.PARAMETER_NAMES, first.DEFAULT_PARAMETERS)
        }
        r = p_values["r"]
        p_kane = [p_values[k.lower()] for k in disc.KANE_PARAMETERS]
        ref = _disc_reference(kane, p_kane, r, SEED + 2000)
        doc["constraint_residual"] = ref["residual"]
        doc["reference_quantities"] = ref["state"]

        timers: dict[str, Callable[[float], Json]] = {}
        for form in forms:
            rec = recs[form]
            try:
                timers[form] = _disc_form(rec, modules[form], ref, p_values, ncalls)
            except Exception as exc:
                rec = failure(exc)
            doc["eomgen"][form] = rec
            if rec.get("ok"):
                log(
                    f"  eomgen {form:<11} derive {rec['derive_s']:.4f} s  emit "
                    f"{rec['emit_s']:.3f} s  ops {rec['rhs_ops']}  numpy "
                    f"{rec['numpy']['single_call_us']:.1f} us/call (err "
                    f"{max(rec['numpy_max_err'], rec['numpy_batch_max_err']):.1e})"
                )
            else:
                log(f"  eomgen {form:<11} FAILED {rec['error']}")

        for backend in ("lambdify", "cython"):
            prec, dx = disc.bench_pydy_disc(
                kane, backend, ref["x"], p_kane, ncalls=ncalls, repeats=repeats
            )
            if dx is not None:
                got = disc.quantities(disc.KANE_STATE, ref["x"], dx, r)
                prec["max_abs_err"] = disc.disagreement(got, ref["state"])
            doc[f"pydy_{backend}"] = prec
            log(
                f"  PyDy {backend:<8}   gen {_num(prec.get('gen_s'))} s  call "
                f"{_num(prec.get('call_us'))} us" + peers._err_suffix(prec)
            )

        source, info = disc.reference_c_source(kane)

        def time_reference(target_seconds: float) -> Json:
            t = disc.time_reference_c(source, ref["x"], p_kane, target_seconds)
            if t.get("ok"):
                got = disc.quantities(disc.KANE_STATE, ref["x"], np.asarray(t.pop("dxdt0")), r)
                t["max_abs_err"] = disc.disagreement(got, ref["state"])
            return t

        timers["reference"] = time_reference
        runs = disc.back_to_back({k: partial(f, c_target) for k, f in timers.items()}, passes)
        best = {k: _combine(v) for k, v in runs.items()}
        for form in forms:
            if form in best:
                doc["eomgen"][form]["c"] = best[form]
        doc["reference_c"] = {**info, "c_lines": source.count("\n"), **best["reference"]}
        log(
            f"  C ns/call, best of {passes} pass(es): "
            + ", ".join(
                f"{k} {_num(v.get('ns_per_call'))} (err {_num(v.get('max_abs_err'), '.1e')})"
                for k, v in best.items()
            )
        )
        return doc
    except Exception as exc:
        return failure(exc)


# --------------------------------------------------------------------------- environment


def _read(path: str) -> str:
    try:
        return Path(path).read_text()
    except OSError:
        return ""


def environment() -> Json:
    from importlib import metadata

    cpu = None
    for line in _read("/proc/cpuinfo").splitlines():
        if line.startswith("model name"):
            cpu = line.split(":", 1)[1].strip()
            break
    mem = re.search(r"^MemTotal:\s+(\d+) kB", _read("/proc/meminfo"), re.M)
    os_name = re.search(r'^PRETTY_NAME="?([^"\n]*)"?', _read("/etc/os-release"), re.M)
    versions: Json = {"python": platform.python_version()}
    for dist in ("sympy", "symengine", "numpy", "scipy", "pydy", "casadi", "Cython", "jinja2"):
        try:
            versions[dist] = metadata.version(dist)
        except metadata.PackageNotFoundError:
            versions[dist] = None
    try:
        import eomgen

        versions["eomgen"] = eomgen.__version__
    except Exception:
        versions["eomgen"] = None
    cc = ctiming.DEFAULT_CC
    try:
        first = subprocess.run([cc, "--version"], capture_output=True, text=True, check=False)
        cc_version = first.stdout.splitlines()[0] if first.stdout else None
    except OSError:
        cc_version = None
    try:
        commit = subprocess.run(
            ["git", "rev-parse", "--short", "HEAD"], capture_output=True, text=True, cwd=ROOT
        ).stdout.strip()
        dirty = bool(
            subprocess.run(
                ["git", "status", "--porcelain", "--", "eomgen", "templates"],
                capture_output=True,
                text=True,
                cwd=ROOT,
            ).stdout.strip()
        )
    except OSError:
        commit, dirty = "", False
    return {
        "date": time.strftime("%Y-%m-%d %H:%M:%S %z"),
        "cpu": cpu or platform.processor() or None,
        "cores": os.cpu_count(),
        "memory_gib": int(mem.group(1)) / 2**20 if mem else None,
        "os": os_name.group(1) if os_name else platform.system(),
        "kernel": platform.release(),
        "machine": platform.machine(),
        "versions": versions,
        "cc": cc,
        "cc_version": cc_version,
        "cflags": [*ctiming.DEFAULT_CFLAGS, "-lm"],
        "git_commit": commit,
        "git_dirty_sources": dirty,
        "loadavg_start": os.getloadavg(),
    }


# --------------------------------------------------------------------------- driver


SECTIONS: tuple[str, ...] = (
    "pendulum",
    "chain",
    "line",
    "peers",
    "disc",
    "hamilton",
    "linear",
    "ensembles",
    "scaling",
    "joints",
    "inverse",
    "multibody",
    "bicycle",
)
PARTIAL_OUTPUT = "build/bench/RESULTS.md"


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
    ncalls = 500 if quick else peers.PYDY_CALLS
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
                    f"  N={n:<3} best C ns/call: eomgen {_num(pair['eomgen'].get('ns_per_call'))} "
                    f"(err {_num(pair['eomgen'].get('max_abs_err'), '.1e')})  reference "
                    f"{_num(pair['reference'].get('ns_per_call'))}  casadi "
                    f"{_num(pair['casadi'].get('ns_per_call'))}"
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
            )
        if "inverse" in sections:  # section K: benchmarks/inverse.py
            log("K. a 5 x 5 bicycle-like A_d: block-triangular inverse against a whole adjugate")
            doc["inverse"] = inverse.section(quick, log)
        if "multibody" in sections:  # section L: benchmarks/multibody.py
            log("L. the six-joint arm and the four-bar: eomgen derive + emit against KanesMethod")
            doc["multibody"] = multibody.section(derive_and_emit, work / "multibody", log)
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
    safe: Json = peers._json_safe(doc)
    return safe


# --------------------------------------------------------------------------- analysis


def _get(d: Any, *keys: str) -> Any:
    for k in keys:
        if not isinstance(d, dict):
            return None
        d = d.get(k)
    return d


def _ratio(a: Any, b: Any) -> float | None:
    if isinstance(a, (int, float)) and isinstance(b, (int, float)) and b:
        return float(a) / float(b)
    return None


def peer(doc: Json, name: str, n: int, field: str) -> Any:
    return _get(doc.get("peers") or {}, "results", name, str(n), field)


def c_row(doc: Json, n: int) -> Json:
    pair = doc["paired_c"].get(str(n), {})
    e = _get(pair, "eomgen", "ns_per_call")
    r = _get(pair, "reference", "ns_per_call")
    c = _get(pair, "casadi", "ns_per_call")
    return {
        "eomgen": e,
        "reference": r,
        "casadi": c,
        "eomgen_over_reference": _ratio(e, r),
        "casadi_over_eomgen": _ratio(c, e),
    }


def _judge(ok: bool | None) -> str:
    return "n/a" if ok is None else ("PASS" if ok else "FAIL")


def targets(doc: Json) -> list[Json]:
    ns = doc["meta"]["pendulum_ns"]
    eom8 = _get(doc, "pendulum", "8", "derive_s")
    rows: list[Json] = []

    lag = peer(doc, "lagrange", 8, "derive_s")
    r1 = _ratio(lag, eom8)
    rows.append(
        {
            "id": 1,
            "target": "N=8 derivation: LagrangesMethod / eomgen >= 10",
            "measured": r1,
            "detail": f"{_num(lag, '.3f')} s / {_num(eom8, '.4f')} s",
            "result": _judge(None if r1 is None else r1 >= 10),
        }
    )
    kane = peer(doc, "kane", 8, "derive_s")
    r2 = _ratio(kane, eom8)
    rows.append(
        {
            "id": 2,
            "target": "N=8 derivation: eomgen <= KanesMethod (KanesMethod / eomgen >= 1)",
            "measured": r2,
            "detail": f"{_num(kane, '.3f')} s / {_num(eom8, '.4f')} s",
            "result": _judge(None if r2 is None else r2 >= 1),
        }
    )
    ratios = {n: c_row(doc, n)["eomgen_over_reference"] for n in ns}
    judged = [ratios.get(n) for n in (4, 8) if n in ratios]
    ok3 = None if not judged or any(v is None for v in judged) else all(v <= 1.1 for v in judged)
    rows.append(
        {
            "id": 3,
            "target": "emitted C <= 1.1 x sympy.cse+ccode+LU reference (judged at N=4 and N=8)",
            "measured": max(judged) if ok3 is not None else None,
            "detail": "eomgen/reference: "
            + ", ".join(f"N={n}: {_num(ratios[n], '.3f')}" for n in ns),
            "result": _judge(ok3),
        }
    )
    cas = {n: c_row(doc, n)["casadi_over_eomgen"] for n in ns}
    ok4 = None if any(v is None for v in cas.values()) else all(v > 1 for v in cas.values())
    rows.append(
        {
            "id": 4,
            "target": "eomgen C faster than CasADi's generated C, every N (CasADi / eomgen > 1)",
            "measured": min(cas.values()) if ok4 is not None else None,
            "detail": "CasADi/eomgen: " + ", ".join(f"N={n}: {_num(cas[n], '.3f')}" for n in ns),
            "result": _judge(ok4),
        }
    )
    cy = peer(doc, "pydy_cython", 8, "call_us")
    batch = _get(doc, "pendulum", "8", "numpy", "batch_ns_per_state")
    r5 = _ratio(1e3 * cy if isinstance(cy, (int, float)) else None, batch)
    rows.append(
        {
            "id": 5,
            "target": "N=8: PyDy-cython ns/call / eomgen NumPy batched ns/state >= 10",
            "measured": r5,
            "detail": f"{_num(1e3 * cy if cy is not None else None, '.0f')} ns / "
            f"{_num(batch, '.0f')} ns",
            "result": _judge(None if r5 is None else r5 >= 10),
        }
    )
    entry = _get(doc, "pendulum", "8", "compiled", "single_call_us")
    r7 = _ratio(cy, entry)
    rows.append(
        {
            "id": 7,
            "target": "N=8: one state from Python, PyDy-cython µs/call / eomgen.compile µs/call > 1",
            "measured": r7,
            "detail": f"{_num(cy, '.2f')} µs / {_num(entry, '.2f')} µs",
            "result": _judge(None if r7 is None else r7 > 1),
        }
    )
    entry_batch = _get(doc, "pendulum", "8", "compiled", "batch_ns_per_state")
    r8 = _ratio(batch, entry_batch)
    rows.append(
        {
            "id": 8,
            "target": "N=8: batch, NumPy ns/state / eomgen.compile rhs_batch ns/state >= 1",
            "measured": r8,
            "detail": f"{_num(batch, '.0f')} ns / {_num(entry_batch, '.0f')} ns",
            "result": _judge(None if r8 is None else r8 >= 1),
        }
    )
    line = _get(doc, "line", "derive_emit_s")
    rows.append(
        {
            "id": 6,
            "target": f"transmission line (n={LINE_N}) derive + emit < 60 s",
            "measured": line,
            "detail": f"{_num(line, '.2f')} s",
            "result": _judge(None if line is None else line < 60),
        }
    )
    thresholds = {1: 10.0, 2: 1.0, 3: 1.1, 4: 1.0, 5: 10.0, 6: 60.0, 7: 1.0, 8: 1.0}
    for row in rows:
        row["threshold"] = thresholds[row["id"]]
        m = row["measured"]
        row["marginal"] = isinstance(m, (int, float)) and abs(m / row["threshold"] - 1) < MARGIN
    return rows


def notes(doc: Json) -> list[str]:
    """Things a reader should know before trusting a PASS/FAIL: marginal results, outliers."""
    out: list[str] = []
    for t in doc["targets"]:
        if t.get("marginal"):
            out.append(
                f"Target {t['id']} is within {MARGIN:.0%} of its threshold "
                f"({_num(t['measured'], '.4g')} vs {t['threshold']:g}): machine noise can flip it."
            )
    ns = doc["meta"]["pendulum_ns"]
    for name in ("pydy_cython", "pydy_lambdify"):
        if 8 not in ns or 7 not in ns or 10 not in ns:
            break
        v7, v8, v10 = (peer(doc, name, n, "call_us") for n in (7, 8, 10))
        if all(isinstance(v, (int, float)) for v in (v7, v8, v10)):
            expected = v7 + (v10 - v7) / 3
            if abs(v8 / expected - 1) > 0.2:
                out.append(
                    f"{name} per-call time at N=8 ({v8:.1f} µs) is off its neighbours "
                    f"(N=7: {v7:.1f}, N=10: {v10:.1f} µs; {expected:.1f} interpolated), "
                    "probably machine noise; target 5 uses the N=8 value as measured."
                )
    return out


def problems(doc: Json) -> list[str]:
    """Failed measurements and verification errors above the tolerance."""
    out: list[str] = []

    def check(label: str, rec: Any, err_keys: Sequence[str] = ()) -> None:
        if not isinstance(rec, dict):
            out.append(f"{label}: missing")
            return
        if rec.get("skipped"):
            return
        if not rec.get("ok", False):
            out.append(f"{label}: {rec.get('error', 'failed')}")
            return
        for key in err_keys:
            v = rec.get(key)
            if v is None or not v <= TOL:
                out.append(f"{label}: {key} = {v} > {TOL}")

    ran = doc["meta"]["sections"]
    for n, rec in doc["pendulum"].items():
        errors = (
            "numpy_max_err",
            "numpy_batch_max_err",
            "compiled_max_err",
            "compiled_batch_max_err",
        )
        check(f"A pendulum N={n}", rec, errors)
        if rec.get("ok"):
            check(f"A pendulum N={n} C", rec.get("c"), ("max_abs_err",))
    for n, rec in doc["chain"].items():
        check(f"B mass chain n={n}", rec, ("numpy_max_err", "numpy_batch_max_err"))
        if rec.get("ok"):
            check(f"B mass chain n={n} C", rec.get("c"), ("max_abs_err",))
    if "line" in ran:
        check("C transmission line", doc["line"])
    if isinstance(doc["line"], dict) and doc["line"].get("cli_rc"):
        out.append(f"C transmission line CLI: exit status {doc['line']['cli_rc']}")
    peers_doc = doc.get("peers") or {}
    if "peers" in ran and "results" not in peers_doc:
        check("D peers.run_all", doc.get("peers"))
    for name, per_n in peers_doc.get("results", {}).items():
        for n, rec in per_n.items():
            check(f"D {name} N={n}", rec, ("max_abs_err",))
    for n, pair in doc["paired_c"].items():
        check(f"D reference C N={n}", pair.get("reference"), ("max_abs_err",))
        check(f"D CasADi N={n}", pair.get("casadi"), ("max_abs_err",))
    if "disc" in ran:
        check("E rolling disc", doc["disc"])
    if _get(doc, "disc", "ok"):
        for form, rec in doc["disc"]["eomgen"].items():
            check(f"E disc eomgen {form}", rec, ("numpy_max_err", "numpy_batch_max_err"))
            if rec.get("ok"):
                check(f"E disc eomgen {form} C", rec.get("c"), ("max_abs_err",))
        check("E disc KanesMethod", doc["disc"]["kane"])
        for name in ("pydy_lambdify", "pydy_cython", "reference_c"):
            check(f"E disc {name}", doc["disc"][name], ("max_abs_err",))
    if "linear" in ran:
        check("G linearisation", doc.get("linear"))
    for n, row in (doc.get("hamilton") or {}).items():
        check(f"F hamilton N={n}", row)
        for key in ("hamilton_c_rel_err", "lagrange_c_rel_err", "hamilton_numpy_rel_err"):
            if row.get("ok") and not row[key] <= HAMILTON_TOL:
                out.append(f"F hamilton N={n}: {key} = {row[key]} > {HAMILTON_TOL}")
    for n, row in (doc.get("joints") or {}).items():
        check(f"J joints N={n}", row, ("joints_max_err",))
    for key, row in (doc.get("multibody") or {}).items():
        check(f"K {key}", row, ("max_err",) if row.get("max_err") is not None else ())
    if "bicycle" in ran:
        check("M bicycle", doc.get("bicycle"), ("max_err",))
    return out


# --------------------------------------------------------------------------- report


def _num(v: Any, fmt: str = ".4g") -> str:
    if v is None or (isinstance(v, float) and not np.isfinite(v)):
        return "–"
    return format(v, fmt)


def _table(head: Sequence[str], rows: Sequence[Sequence[str]], left: Sequence[int] = ()) -> str:
    """Markdown table; columns are right-aligned except those whose index is in ``left``."""
    rule = "|" + "|".join(":---" if k in left else "---:" for k in range(len(head))) + "|"
    lines = ["| " + " | ".join(head) + " |", rule]
    lines += ["| " + " | ".join(r) + " |" for r in rows]
    return "\n".join(lines)


def _eval_row(key: str, rec: Json) -> list[str]:
    if not rec.get("ok"):
        return [key, "failed", *["–"] * (len(EVAL_HEAD) - 2)]
    c = rec.get("c") or {}
    npy = rec["numpy"]
    return [
        key,
        _num(rec["derive_s"], ".4f"),
        _num(rec["emit_s"], ".3f"),
        str(rec["rhs_ops"]),
        _num(c.get("ns_per_call"), ".1f"),
        _num(c.get("max_abs_err"), ".1e"),
        _num(npy["single_call_us"], ".1f"),
        _num(npy["batch_ns_per_state"], ".1f"),
        _num(npy["batch_states_per_s"], ".3g"),
        _num(max(rec["numpy_max_err"], rec["numpy_batch_max_err"]), ".1e"),
    ]


EVAL_HEAD = (
    "size",
    "derive s",
    "emit s",
    "rhs ops",
    "C ns/call",
    "C max err",
    "NumPy µs/call",
    "NumPy batched ns/state",
    "states/s",
    "NumPy max err",
)


DISC_HEAD = (
    "implementation",
    "M z = F",
    "derive s",
    "emit / code gen s",
    "rhs ops",
    "C ns/call",
    "C max err",
    "Python µs/call",
    "NumPy batched ns/state",
    "Python max err",
)


def disc_report(rec: Json | None, meta: Json) -> str:
    """Section E: the rolling disc's table and how its numbers were compared."""
    head = "## E. Rolling disc (Section 2.10), eomgen against KanesMethod\n"
    if not rec or not rec.get("ok"):
        return head + f"FAILED: {(rec or {}).get('error')}\n"
    rows: list[list[str]] = []
    for form, e in rec["eomgen"].items():
        label = f"eomgen `{form}` ({e.get('nx', '?')} states)"
        if not e.get("ok"):
            rows.append([label, "failed", *["–"] * (len(DISC_HEAD) - 2)])
            continue
        c = e.get("c") or {}
        rows.append(
            [
                label,
                f"{e['nz']} x {e['nz']}",
                _num(e["derive_s"], ".4f"),
                _num(e["emit_s"], ".3f"),
                str(e["rhs_ops"]),
                _num(c.get("ns_per_call"), ".1f"),
                _num(c.get("max_abs_err"), ".1e"),
                _num(e["numpy"]["single_call_us"], ".1f"),
                _num(e["numpy"]["batch_ns_per_state"], ".0f"),
                _num(max(e["numpy_max_err"], e["numpy_batch_max_err"]), ".1e"),
            ]
        )
    ref = rec.get("reference_c") or {}
    rows.append(
        [
            "KanesMethod; reference C from its M, F (cse + ccode + LU)",
            f"{rec['kane_nz']} x {rec['kane_nz']}",
            _num(_get(rec, "kane", "derive_s"), ".3f"),
            _num(ref.get("gen_s"), ".3f"),
            _num(ref.get("ops"), "d"),
            _num(ref.get("ns_per_call"), ".1f"),
            _num(ref.get("max_abs_err"), ".1e"),
            "–",
            "–",
            "–",
        ]
    )
    for backend in ("lambdify", "cython"):
        p = rec.get(f"pydy_{backend}") or {}
        rows.append(
            [
                f"PyDy `generate_ode_function`, {backend}",
                f"{rec['kane_nz']} x {rec['kane_nz']}",
                "–",
                _num(p.get("gen_s"), ".3f" if backend == "lambdify" else ".2f"),
                "–",
                "–",
                "–",
                _num(p.get("call_us"), ".1f"),
                "–",
                _num(p.get("max_abs_err"), ".1e"),
            ]
        )
    s = rec["state"]
    compared = sorted(
        {q for e in rec["eomgen"].values() for q in e.get("compared", ())}
        | set(rec.get("reference_quantities", {}))
    )
    text = (
        "`systems/rolling_disc.yaml` in each form `eomgen.derive.forms.applicable_forms` gives, "
        "and the classic KanesMethod disc written in `benchmarks/disc.py` (yaw, lean, spin "
        "and the contact point as coordinates, the body rates of the disc as independent "
        "speeds, the contact point's velocity as dependent speeds through the rolling "
        "constraint), from which PyDy generates its rhs and the reference C is printed "
        "(Kane's 5 x 5 M and F with the kinematics, one `sympy.cse`). Columns are measured "
        "as in sections A and D; KanesMethod is the median of up to 3 cold-cache runs; the "
        f"C implementations are timed back to back in {meta['c_rounds']} pass(es), best "
        "pass reported. The state is the non-steady rolling motion "
        f"psi = {s['psi']}, phi = {s['phi']}, theta = {s['theta']}, "
        f"psi_dot = {s['psi_dot']}, phi_dot = {s['phi_dot']}, theta_dot = {s['theta_dot']} "
        f"rad(/s), contact point ({s['x_c']}, {s['y_c']}) m, with the file's m, R, g; the "
        "mass centre's z and speeds follow from the constraints (2.265)-(2.267) "
        f"(Kane's rolling-constraint residual there: {_num(rec['constraint_residual'], '.1e')}). "
        "*M z = F* is the linear system each rhs call solves (eomgen's headers write out a "
        "sparse LDLᵀ of it for its structural non-zeros; the reference C uses a dense LU). "
        "*max err* is the largest absolute difference from Kane's M_full, F_full evaluated and "
        f"solved by SymPy in {disc.REFERENCE_DIGITS} digits at the same state, over the "
        "quantities both sides have: "
        f"{', '.join(compared)} (the minimal form has no contact-point accelerations); "
        "*Python max err* adds 8 rows of the NumPy batch (seeded noise on every entry of "
        "the state, each row again a rolling state).\n"
    )
    return head + "\n" + text + "\n" + _table(DISC_HEAD, rows, left=(0,)) + "\n"


def hamilton_report(rows: Json) -> str:
    """Section F: the Hamiltonian form of the pendulum beside its Euler-Lagrange form."""
    return (
        "## F. N-link pendulum, Hamiltonian form (2.127)-(2.132) against Euler-Lagrange\n\n"
        "Both forms of `systems/n_link_pendulum.yaml`, derived and emitted as in section A, "
        "their C timed back to back (best of the passes) at one physical state: (q, q̇) for "
        "Euler-Lagrange, (q, p = M q̇) for Hamilton. The Hamiltonian rhs is checked against q̇ "
        "and ṗ = Ṁ q̇ + M q̈, with q̈ from the independent closed form and Ṁ q̇ by a central "
        "difference (relative errors; the difference limits them to about 1e-10). The "
        "Hamiltonian code solves M q̇ = p - b and then evaluates ṗ = ∂L/∂q at that q̇: it has "
        "no symbolic inverse of M either. The constrained Hamiltonian form (2.136) of the "
        "rolling disc is timed in section E, beside the disc's other forms.\n\n"
        + _table(hamilton.HEAD, hamilton.report_rows(rows, _num))
        + "\n"
    )


def joints_report(rows: Json) -> str:
    """Section J: the joint-angle pendulum on frames beside the absolute-angle one."""
    return (
        "## J. N-link pendulum in joint angles, written with frames and joints\n\n"
        "`systems/n_link_pendulum_joints.yaml` (a family of revolute joints, velocities from "
        "the tree of frames) against `systems/n_link_pendulum.yaml` (absolute angles), each "
        "derived and emitted as in section A, one run. *joints max err* is the joint-angle "
        "NumPy rhs, mapped to absolute angles θ_i = a_1 + ... + a_i, against the independent "
        "closed form at 4 seeded states.\n\n"
        + _table(joints.HEAD, joints.report_rows(rows, _num))
        + "\n"
    )


def multibody_report(rows: Json) -> str:
    """Section L: the six-joint arm and the four-bar against KanesMethod's derivation."""
    return (
        "## L. Multibody: the six-joint arm and the four-bar, eomgen against KanesMethod\n\n"
        "`systems/serial_arm_6dof.yaml` (the PUMA 560 on a tree of frames, default form) and "
        "`systems/four_bar_linkage.yaml` (multiplier and minimal forms): eomgen's load + derive "
        "and emit (`generated_files`, C and NumPy with their Jacobians), one run each, against "
        "KanesMethod deriving the same model with the same symbolic parameters "
        "(`kanes_equations` and the full M, F; the four-bar with its loop as configuration and "
        "velocity constraints), SymPy's cache cleared before each. *max err* is the arm's "
        "emitted M and F against Kane's at 4 seeded states (relative to the largest entry), "
        "and the minimal form's crank acceleration against Kane's at 4 states on the loop. "
        f"Target: derive + emit under {multibody.TARGET_S:g} s for each.\n\n"
        + _table(multibody.HEAD, multibody.report_rows(rows, _num), left=(0, 1))
        + "\n"
    )


def linear_report(rec: Json) -> str:
    """Section G: linearisation of the pendulum at rest against sympy.physics.mechanics."""
    head = "## G. Linearisation, eomgen against KanesMethod.linearize\n\n"
    if not rec.get("ok"):
        return head + f"FAILED: {rec.get('error')}\n"
    return (
        head
        + "`benchmarks/linear.py`: eomgen's `eomgen.linear.linearize` of the Euler-Lagrange form "
        "(the first call differentiates and compiles the sparse Jacobians; *again* is a second "
        "operating point) against `KanesMethod.linearize(A_and_B=True)` at the operating point "
        "plus substitution of the constants, wall time. The modal frequencies of both must agree "
        "to 1e-9 relative.\n\n"
        + linear.table(rec["rows"])
        + "\n\nThe rolling disc running straight and upright (Section 2.10.6): eomgen's minimal "
        "form against section E's KanesMethod disc and its Linearizer at the same steady motion "
        "(every time derivative zero). The coordinates differ (the file has the mass centre, "
        "Kane the contact point), so the non-zero eigenvalues are compared: ±λ real below "
        "sqrt(g/(3R)) = 11.44 rad/s, ±iλ above it (2.300).\n\n"
        + linear.disc_table(rec["disc"])
        + "\n"
    )


def report(doc: Json) -> str:
    meta = doc["meta"]
    v = meta["versions"]
    ns = meta["pendulum_ns"]
    out: list[str] = []
    out.append("# eomgen benchmark results\n")
    out.append(
        f"Generated by `python benchmarks/run.py{' --quick' if meta['quick'] else ''}"
        + ("" if tuple(meta["sections"]) == SECTIONS else f" --only {','.join(meta['sections'])}")
        + "` "
        f"(`make bench`) in {meta['wall_s']:.0f} s. Raw numbers: `results.json`.\n"
    )
    mem = meta["memory_gib"]
    out.append(
        "\n".join(
            [
                f"- Date: {meta['date']}",
                f"- Machine: {meta['cpu']}, {meta['cores']} cores, "
                f"{_num(mem, '.1f')} GiB memory ({meta['machine']})",
                f"- OS: {meta['os']}, Linux {meta['kernel']}",
                f"- Python {v['python']}; SymPy {v['sympy']}, SymEngine {v['symengine']}, "
                f"NumPy {v['numpy']}, SciPy {v['scipy']}, PyDy {v['pydy']}, "
                f"CasADi {v['casadi']}, Cython {v['Cython']}, Jinja2 {v['jinja2']}",
                f"- Compiler: `{meta['cc_version']}` (`{meta['cc']}`), flags "
                f"`{' '.join(meta['cflags'])}` (no -ffast-math), for every C implementation",
                f"- eomgen {v.get('eomgen')} at git {meta['git_commit']}"
                + (
                    " with uncommitted changes in eomgen/ or templates/"
                    if meta["git_dirty_sources"]
                    else ""
                ),
                f"- Load average (1, 5, 15 min) at start "
                f"{', '.join(f'{x:.2f}' for x in meta['loadavg_start'])}, at end "
                f"{', '.join(f'{x:.2f}' for x in meta['loadavg_end'])} "
                "(anything above ~0 means other processes shared the 2 cores)",
            ]
        )
        + "\n"
    )
    out.append("## How measured\n")
    out.append(
        "Everything runs in one process, one system size at a time. *Derive* is "
        "`eomgen.load(yaml, {size}) + .derive()` wall time, *emit* is "
        "`eomgen.api.generated_files` (CSE, printing and rendering of the C header and "
        "NumPy module, nothing written); both are the median of 3 runs for pendulum "
        f"N <= {REPEAT_MAX_N} and chain n <= {CHAIN_REPEAT_MAX_N} (1 run above, 1 run with "
        "--quick), with nothing cleared between runs, after one untimed N=1 derivation that "
        "pays for imports. *rhs ops* is `plan(eqs).operations()['rhs']` (SymEngine's "
        "`count_ops` after CSE, the measure the peers' operations are counted by too). "
        "C is timed by `benchmarks/ctiming.py`, the same harness for eomgen, the "
        "reference and CasADi: the code is compiled into the timing loop's translation unit, "
        "every call sees a perturbed state, all outputs are summed into a volatile sink, and "
        f"the reported ns/call is the minimum over 3 executions of the median of 5 batches "
        f"(~{meta['c_target_seconds']} s per execution), timed with "
        f"`clock_gettime({meta['c_clock']})`"
        + (
            " -- on-CPU time, because on this shared 2-core VM other processes time-share the "
            "cores and wall-clock batches came out up to 2x slow in bursts of seconds"
            if "CPUTIME" in meta["c_clock"]
            else ""
        )
        + f". For each N the three pendulum C "
        "implementations (eomgen, the plain `sympy.cse` + `ccode` + dense-LU reference, "
        "CasADi) are timed back to back, in "
        f"{meta['c_rounds']} pass(es) over all N (~{meta['c_pass_target_seconds']} s per "
        "execution), the order reversing between N and between passes, and each one's best "
        "pass is reported; this way all three see the same machine state and a burst of "
        "noise cannot hit all passes of one N. *NumPy µs/call* is `rhs(t, x)` on one state, median "
        f"of up to {meta['python_calls']} individually timed calls, best of 3 rounds "
        "(exactly PyDy's per-call method); *batched* is one `rhs` call on "
        f"{meta['batch']:,} states (best of 3 rounds of the median of repeated calls, in "
        "process CPU time: the process is single-threaded and a call takes milliseconds, so "
        "wall time would count preemptions) divided by the batch size. Derivation, emission "
        "and the per-call Python timings (eomgen's and PyDy's) are wall time, as in peers.py. "
        "The pendulum state is `theta_i = 0.1 i, theta_dot_i = 0.05 (i+1)` with "
        "m = l = 1, g = 9.81 (the batch adds seeded N(0, 0.3) noise); the mass chain state is "
        "seeded uniform(-0.1, 0.1) with the file's default m, k. Every C and NumPy output is "
        "checked: pendulum against `peers.pendulum_rhs_numpy` (an independent closed form), "
        "mass chain against `q_ddot_i = -(k/m)(2 q_i - q_{i-1} - q_{i+1})`; *max err* is "
        f"the largest absolute difference (tolerance {TOL:g}). Peers: "
        "`peers.run_all` for LagrangesMethod and KanesMethod (median of up to 3 cold-SymPy-"
        "cache runs, within a 10 s budget) and PyDy `generate_ode_function` (µs per "
        "`rhs(x, t, p)` call from Python), `peers.bench_reference_c` and "
        "`peers.bench_casadi` in the back-to-back C block.\n"
    )

    ran = meta["sections"]
    if "pendulum" in ran:
        out.append("## A. eomgen, planar N-link pendulum\n")
        out.append(
            _table(
                ("N", *EVAL_HEAD[1:]),
                [_eval_row(n, rec) for n, rec in doc["pendulum"].items()],
            )
            + "\n"
        )

    if "chain" in ran:
        out.append("## B. eomgen, mass chain\n")
        out.append(
            _table(("n", *EVAL_HEAD[1:]), [_eval_row(n, rec) for n, rec in doc["chain"].items()])
            + "\n"
        )

    if "line" in ran:
        out.append(f"## C. Transmission line, n = {LINE_N}\n")
        line = doc["line"] or {}
        if line.get("ok"):
            rows = [
                ["load + derive", _num(line["derive_s"], ".2f")],
                ["emit (generated_files)", _num(line["emit_s"], ".2f")],
                ["**derive + emit**", f"**{_num(line['derive_emit_s'], '.2f')}**"],
                ["write_atomically", _num(line["write_s"], ".3f")],
            ]
            if "cli_rc" in line:
                rows.append(
                    [
                        "`eomgen derive` CLI end to end (new process, imports included)",
                        _num(line.get("cli_s"), ".2f")
                        if line["cli_rc"] == 0
                        else f"failed (exit {line['cli_rc']})",
                    ]
                )
            out.append(
                f"{line['nq']} coordinates, {line['bytes'] / 1e6:.1f} MB of C + NumPy.\n\n"
                + _table(("stage", "seconds"), rows, left=(0,))
                + "\n"
            )
        else:
            out.append(f"FAILED: {line.get('error')}\n")

    if "peers" in ran:
        out.append("## D. Peers, planar N-link pendulum\n")
        pdoc = doc.get("peers") or {}
        if "results" not in pdoc:
            out.append(f"peers.run_all FAILED: {pdoc.get('error')}\n")
        out.append("### Derivation and code generation (seconds)\n")
        rows = []
        for n in ns:
            pair = doc["paired_c"].get(str(n), {})
            rows.append(
                [
                    str(n),
                    _num(_get(doc, "pendulum", str(n), "derive_s"), ".4f"),
                    _num(peer(doc, "lagrange", n, "derive_s"), ".3f"),
                    _num(peer(doc, "kane", n, "derive_s"), ".3f"),
                    _num(_get(pair, "casadi", "derive_s"), ".4f"),
                    _num(_get(doc, "pendulum", str(n), "emit_s"), ".3f"),
                    _num(_get(pair, "reference", "gen_s"), ".3f"),
                    _num(_get(pair, "casadi", "codegen_s"), ".4f"),
                    _num(peer(doc, "pydy_lambdify", n, "gen_s"), ".3f"),
                    _num(peer(doc, "pydy_cython", n, "gen_s"), ".2f"),
                ]
            )
        out.append(
            _table(
                (
                    "N",
                    "eomgen derive",
                    "LagrangesMethod",
                    "KanesMethod",
                    "CasADi SX build",
                    "eomgen emit",
                    "reference M,F + cse + ccode",
                    "CasADi C codegen",
                    "PyDy lambdify gen",
                    "PyDy cython gen",
                ),
                rows,
            )
            + '\n\n("–": skipped by peers.py, e.g. LagrangesMethod above N = '
            f"{peers.LAGRANGE_MAX_N}, or failed; see results.json.)\n"
        )
        out.append("### Evaluation\n")
        rows = []
        for n in ns:
            c = c_row(doc, n)
            rows.append(
                [
                    str(n),
                    _num(c["eomgen"], ".1f"),
                    _num(c["reference"], ".1f"),
                    _num(c["eomgen_over_reference"], ".2f"),
                    _num(c["casadi"], ".1f"),
                    _num(c["casadi_over_eomgen"], ".2f"),
                    _num(_get(doc, "pendulum", str(n), "numpy", "single_call_us"), ".1f"),
                    _num(_get(doc, "pendulum", str(n), "numpy", "batch_ns_per_state"), ".0f"),
                    _num(_get(doc, "pendulum", str(n), "compiled", "single_call_us"), ".2f"),
                    _num(_get(doc, "pendulum", str(n), "compiled", "batch_ns_per_state"), ".0f"),
                    _num(peer(doc, "pydy_lambdify", n, "call_us"), ".1f"),
                    _num(peer(doc, "pydy_cython", n, "call_us"), ".1f"),
                ]
            )
        out.append(
            _table(
                (
                    "N",
                    "eomgen C ns",
                    "reference C ns",
                    "eomgen / ref",
                    "CasADi C ns",
                    "CasADi / eomgen",
                    "eomgen NumPy µs/call",
                    "eomgen NumPy batched ns/state",
                    "eomgen.compile µs/call",
                    "eomgen.compile batch ns/state",
                    "PyDy lambdify µs/call",
                    "PyDy cython µs/call",
                ),
                rows,
            )
            + "\n"
        )

    if "disc" in ran:
        out.append(disc_report(doc["disc"], meta))
    if doc.get("hamilton"):
        out.append(hamilton_report(doc["hamilton"]))
    if doc.get("linear"):
        out.append(linear_report(doc["linear"]))
    out.append(ensembles.markdown(doc.get("ensembles")))
    out.append(scaling.markdown(doc.get("scaling")))
    if doc.get("joints"):
        out.append(joints_report(doc["joints"]))
    out.append(inverse.markdown(doc.get("inverse")))
    if doc.get("multibody"):
        out.append(multibody_report(doc["multibody"]))
    out.append(bicycle.markdown(doc.get("bicycle")))
    if doc["targets"]:
        out.append("## Targets\n")
        out.append(
            _table(
                ("#", "target", "measured ratio / value", "numbers", "result"),
                [
                    [
                        str(t["id"]),
                        t["target"],
                        _num(t["measured"], ".4g"),
                        t["detail"],
                        t["result"] + (" (marginal)" if t.get("marginal") else ""),
                    ]
                    for t in doc["targets"]
                ],
                left=(1, 3),
            )
            + "\n"
        )
    if doc["notes"]:
        out.append("Notes:\n")
        out.append("\n".join(f"- {n}" for n in doc["notes"]) + "\n")
    if doc["problems"]:
        out.append("## Problems in this run\n")
        out.append("\n".join(f"- {p}" for p in doc["problems"]) + "\n")
    return "\n".join(out)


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
