"""Section L's C timing of the six-joint arm (``benchmarks/multibody.py``): eomgen's emitted
C rhs of ``systems/serial_arm_6dof.yaml`` against the reference C printed from KanesMethod's
M and F of the same model (``multibody.kane_arm``) by the printer of section M's bicycle
(``kane_c.reference_c``), back to back in the ``ctiming`` harness. The issue's target:
eomgen's C no slower than the reference (ratio ≤ 1).
"""

from __future__ import annotations

import time
from typing import Any

import numpy as np
import sympy

Json = dict[str, Any]
TARGET = 1.0  # the target for the arm: eomgen's C ns / the reference C's ns
PASSES, TARGET_SECONDS = 4, 0.2  # passes of the back-to-back block, harness s per run
QUICK_PASSES, QUICK_TARGET_SECONDS = 1, 0.1


def arm_c(km: Any, args: list[Any], rec: Json, quick: bool = False) -> Json:
    """ns/call of eomgen's emitted C rhs of the arm (``rec`` from ``derive_and_emit``) and of
    the reference C printed from Kane's M and F, back to back in the ctiming harness
    (:data:`PASSES` passes of :data:`TARGET_SECONDS` a run, fewer and shorter if ``quick``;
    the order reversing, the best pass of each), at a seeded state (q in
    [-π, π], q̇ in [-2, 2] rad/s) and torques (in [-20, 20] N m) with the file's default
    parameters; and the largest difference of their q̈, each relative to its own size (the
    wrist's light links make |q̈6| some 10⁴ times |q̈1|, so one scale for all would hide
    the small ones)."""
    from benchmarks import ctiming
    from benchmarks.kane_c import back_to_back, reference_c
    from eomgen.check.modules import load_module

    passes = QUICK_PASSES if quick else PASSES
    target_seconds = QUICK_TARGET_SECONDS if quick else TARGET_SECONDS
    module = load_module(rec["module"])
    q, u, tau = args
    symbols = km.mass_matrix.free_symbols | km.forcing.free_symbols
    params = sorted(symbols - set(tau) - {sympy.Symbol("t")}, key=str)
    start = time.perf_counter()
    source, info = reference_c(
        km.mass_matrix, km.forcing, q, u, tau, params, "arm_ref_rhs", kane_speeds=km.u
    )
    print_s = time.perf_counter() - start
    defaults = dict(zip(module.PARAMETER_NAMES, module.DEFAULT_PARAMETERS))
    p_ref = [float(defaults[str(s)]) for s in params]
    rng = np.random.default_rng(6)
    x = [*rng.uniform(-np.pi, np.pi, 6), *rng.uniform(-2.0, 2.0, 6)]
    torques = list(rng.uniform(-20.0, 20.0, 6))
    runners = {
        "eomgen": lambda: ctiming.time_eomgen_header(
            rec["header"], rec["name"], x0=x, u0=torques, target_seconds=target_seconds
        ),
        "reference": lambda: ctiming.time_c_function(
            source,
            "arm_ref_rhs(t, x, p, u, dxdt);",
            12,
            x,
            p_ref,
            nu=6,
            u0=torques,
            target_seconds=target_seconds,
        ),
    }
    best = back_to_back(runners, passes)
    ours, theirs = (np.array(best[key].dxdt0) for key in ("eomgen", "reference"))
    if not np.array_equal(ours[:6], np.array(x[6:])) or not np.array_equal(theirs[:6], ours[:6]):
        raise AssertionError("the C rhs of the arm do not give q' = q_dot")
    return {
        "ok": True,
        "eomgen_ns": best["eomgen"].ns_per_call,
        "reference_ns": best["reference"].ns_per_call,
        "ratio": best["eomgen"].ns_per_call / best["reference"].ns_per_call,
        "target": TARGET,
        "max_rel_err": float((np.abs(ours[6:] - theirs[6:]) / np.abs(theirs[6:])).max()),
        "qdd": list(theirs[6:]),
        "passes": passes,
        "target_seconds": target_seconds,
        "clock": best["eomgen"].clock,
        "state": {"x": x, "u": torques},
        "eomgen_run_medians_ns": best["eomgen"].run_medians_ns,
        "reference_run_medians_ns": best["reference"].run_medians_ns,
        "eomgen_compile_s": best["eomgen"].compile_s,
        "reference_compile_s": best["reference"].compile_s,
        "reference_print_s": print_s,
        "reference_cse_s": info["cse_s"],
        "reference_temps": info["temps"],
        "reference_ops": info["ops"],
        "reference_lines": source.count("\n"),
    }


def c_line(rows: Json) -> str:
    """The arm's C timing for the report, as section M's line for the bicycle."""
    c = (rows.get("arm") or {}).get("c")
    if not c:
        return ""
    if not c.get("ok"):
        return f"The arm's C timing failed: {c.get('error')}.\n"
    met = "met" if c["ratio"] <= c["target"] else "not met"
    return (
        f"Emitted C of the arm, one rhs call in the ctiming harness (best of {c['passes']} "
        f"passes back to back, {c['target_seconds']:g} s a run, {c['clock']}): eomgen's default "
        f"form {c['eomgen_ns']:.0f} ns, the reference C printed from Kane's M and F "
        f"(sympy.cse + ccode, dense LU; {c['reference_temps']} temporaries) "
        f"{c['reference_ns']:.0f} ns, ratio {c['ratio']:.2f} (target ≤ {c['target']:g}: {met}); "
        f"q̈ of the two differ by at most {c['max_rel_err']:.1e} relative (each q̈_i to its own "
        "size) at a seeded state and torques.\n"
    )
