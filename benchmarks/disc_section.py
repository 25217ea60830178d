"""Section E of ``make bench``: the rolling disc (``systems/rolling_disc.yaml``) in each
applicable eomgen form (the hamilton form compared through its solved q̇, q̈), against
KanesMethod, PyDy and a reference C from Kane's M and F (``disc.py``).

Every implementation is verified against KanesMethod's M and F evaluated by SymPy at the
same state, through the quantities of ``disc_state.py``.
"""

from __future__ import annotations

from collections.abc import Callable, Mapping
from functools import partial
from pathlib import Path
from types import ModuleType

import numpy as np

from benchmarks import ctiming, disc, disc_state
from benchmarks.config import BATCH, DISC, SEED, Json
from benchmarks.derive_emit import check_ops, derive_and_emit, header_parameter_order
from benchmarks.measure import combine_passes, err_suffix, failure, import_module, numpy_timings
from benchmarks.tables import num


def _back_to_back(runners: Mapping[str, Callable[[], Json]], passes: int) -> dict[str, list[Json]]:
    """Run every C timing once per pass, one right after the other, the order reversing
    from pass to pass (as the pendulum's C block); returns each one's records in order."""
    names = list(runners)
    runs: dict[str, list[Json]] = {k: [] for k in names}
    for r in range(max(1, passes)):
        for k in names if r % 2 == 0 else names[::-1]:
            runs[k].append(runners[k]())
    return runs


def _disc_reference(kane: disc.KaneDisc, p: list[float], r: float, seed: int) -> Json:
    """Kane's ``M_full^-1 F_full`` (``disc.kane_numeric``) at the disc state and at 8 rows of
    the batch, as the quantities of ``disc_state.quantities``; raises if a state does not roll."""
    x = disc_state.state_vector(disc.KANE_STATE, disc_state.STATE, r)
    dx, residual = disc.kane_numeric(kane, x, p)
    states = disc_state.batch_states(BATCH, seed)
    xb = disc_state.state_vector(disc.KANE_STATE, states, r)
    rows: dict[int, Json] = {}
    for i in range(0, BATCH, BATCH // 8):
        dxi, res_i = disc.kane_numeric(kane, xb[i], p)
        residual = max(residual, res_i)
        rows[i] = disc_state.quantities(disc.KANE_STATE, xb[i], dxi, r)
    if residual > 1e-12:
        raise AssertionError(f"the Kane states do not roll: constraint residual {residual:.1e}")
    state = disc_state.quantities(disc.KANE_STATE, x, dx, r)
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
    x = disc_state.state_vector(names, disc_state.STATE, r)
    batch = disc_state.state_vector(names, ref["batch"], r)
    if canonical:
        x, batch = _momentum_state(module, x), _momentum_state(module, batch)
    timing, single, out = numpy_timings(module, x, batch, ncalls)

    def as_lagrange(xs: np.ndarray, dxdt: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """(q, q̇) and (q̇, q̈) of a hamilton state, from its NumPy solve."""
        if not canonical:
            return xs, dxdt
        z = np.asarray(module.solve(0.0, xs)[1])
        return np.concatenate([xs[..., :nq], z[..., :nq]], axis=-1), z[..., : 2 * nq]

    got = disc_state.quantities(names, *as_lagrange(x, single), r)
    rec["numpy"] = timing
    rec["compared"] = sorted(set(got) & set(ref["state"]))
    rec["numpy_max_err"] = disc_state.disagreement(got, ref["state"])
    rec["numpy_batch_max_err"] = max(
        disc_state.disagreement(
            disc_state.quantities(names, *as_lagrange(batch[i], out[i]), r), want
        )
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
                got = disc_state.quantities(names, xl, np.concatenate([dxdt0[:nq], dl[nq:]]), r)
            else:
                got = disc_state.quantities(names, x, dxdt0, r)
            return {
                "ok": True,
                "ns_per_call": t.ns_per_call,
                "max_abs_err": max(err, disc_state.disagreement(got, ref["state"])),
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
        doc: Json = {"ok": True, "forms": forms, "state": disc_state.STATE, "eomgen": {}}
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
                got = disc_state.quantities(disc.KANE_STATE, ref["x"], dx, r)
                prec["max_abs_err"] = disc_state.disagreement(got, ref["state"])
            doc[f"pydy_{backend}"] = prec
            log(
                f"  PyDy {backend:<8}   gen {num(prec.get('gen_s'))} s  call "
                f"{num(prec.get('call_us'))} us" + err_suffix(prec)
            )

        source, info = disc.reference_c_source(kane)

        def time_reference(target_seconds: float) -> Json:
            t = disc.time_reference_c(source, ref["x"], p_kane, target_seconds)
            if t.get("ok"):
                got = disc_state.quantities(
                    disc.KANE_STATE, ref["x"], np.asarray(t.pop("dxdt0")), r
                )
                t["max_abs_err"] = disc_state.disagreement(got, ref["state"])
            return t

        timers["reference"] = time_reference
        runs = _back_to_back({k: partial(f, c_target) for k, f in timers.items()}, passes)
        best = {k: combine_passes(v) for k, v in runs.items()}
        for form in forms:
            if form in best:
                doc["eomgen"][form]["c"] = best[form]
        doc["reference_c"] = {**info, "c_lines": source.count("\n"), **best["reference"]}
        log(
            f"  C ns/call, best of {passes} pass(es): "
            + ", ".join(
                f"{k} {num(v.get('ns_per_call'))} (err {num(v.get('max_abs_err'), '.1e')})"
                for k, v in best.items()
            )
        )
        return doc
    except Exception as exc:
        return failure(exc)
