"""Section M of ``make bench``: the Whipple bicycle, eomgen against KanesMethod + linearize.

The benchmark of Meijaard, Papadopoulos, Ruina and Schwab (2007, Proc. R. Soc. A 463,
"Linearized dynamics equations for the balance and steer of a bicycle: a benchmark and
review"): upright straight running at speed v linearises to

    M q̈ + v C1 q̇ + (g K0 + v² K2) q = f,   q = (φ, δ),  f = (T_φ, T_δ),

and the paper tabulates M, C1, K0, K2 and the eigenvalues at v = 5 m/s. Both sides here
derive the nonlinear model with symbolic parameters and put numbers in only at the
linearisation:

* eomgen: ``systems/whipple_bicycle.yaml``, load + derive minimal + ``linearize`` at v = 5
  (the first call compiles the Jacobians), then ``linearize`` at each further speed;
* KanesMethod: :func:`kane_bicycle` below (the same geometry written with
  sympy.physics.mechanics), ``kanes_equations``, then its own Linearizer
  (``to_linearizer().linearize(op_point, A_and_B=True)``) at v = 5 and again at v = 0, each
  step in a child process stopped after ``CAP_S`` seconds.

From A and B of either: M = B_q̈⁻¹, C(v) = −M A_q̈q̇, K(v) = −M A_q̈q, C1 = C(5)/5,
K0 = K(0)/g, K2 = (K(5) − g K0)/25, each compared with the paper (error relative to the
largest entry of each matrix) with the eigenvalues at v = 5. Run alone::

    python benchmarks/run.py --only bicycle
"""

from __future__ import annotations

import multiprocessing
import queue as queue_module
import statistics
import time
from collections.abc import Callable, Sequence
from pathlib import Path
from typing import Any

import numpy as np

from benchmarks.bicycle_kane import (
    kane_bicycle,
    kane_state_space,
    linearizer,
    reference_c_source,
)

Json = dict[str, Any]
ROOT = Path(__file__).resolve().parents[1]
BICYCLE = ROOT / "systems" / "whipple_bicycle.yaml"
V = 5.0  # m/s, the paper's speed for the eigenvalues
CAP_S = 300.0  # wall-clock cap on each KanesMethod step (600 s did not fit the session)
TARGET = (
    0.1  # the target: eomgen (load + derive + linearise) / Kane (equations + linearise)
)
# Meijaard et al. (2007), Table 2 (eqs (A 19)-(A 21) for M, C1, K0, K2) and the v = 5 eigenvalues
PAPER: dict[str, np.ndarray] = {
    "M": np.array([[80.81722, 2.31941332208709], [2.31941332208709, 0.29784188199686]]),
    "C1": np.array([[0.0, 33.86641391492494], [-0.85035641456978, 1.68540397397560]]),
    "K0": np.array([[-80.95, -2.59951685249872], [-2.59951685249872, -0.80329488458618]]),
    "K2": np.array([[0.0, 76.59734589573222], [0.0, 2.65431523794604]]),
    "eig5": np.array(
        [
            -14.07838969279822,
            -0.77534188219585 - 4.46486771378823j,
            -0.77534188219585 + 4.46486771378823j,
            -0.32286642900409,
        ]
    ),
}
# eomgen's minimal state (x, y, ψ, φ, θ, δ, θR, θF, φ̇, δ̇, θ̇R): rows of φ̈, δ̈, columns of φ, δ, φ̇, δ̇
EOMGEN_ROWS, EOMGEN_Q, EOMGEN_U = [8, 9], [3, 5], [8, 9]
# Kane's linear state (q_ind = x, y, ψ, φ, δ, θR, θF; u_ind = u_φ, u_δ, u_θR)
KANE_ROWS, KANE_Q, KANE_U = [7, 8], [3, 4], [7, 8]


def paper_form(
    a: np.ndarray, b: np.ndarray, rows: Sequence[int], qs: Sequence[int], us: Sequence[int]
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """(M, C, K) of M q̈ + C q̇ + K q = f from ẋ = A x + B f: M = B_rows⁻¹, C = −M A_rows,us,
    K = −M A_rows,qs."""
    m = np.linalg.inv(b[np.ix_(rows, [0, 1])])
    return m, -m @ a[np.ix_(rows, us)], -m @ a[np.ix_(rows, qs)]


def paper_errors(at0: tuple[np.ndarray, ...], at5: tuple[np.ndarray, ...], g: float) -> Json:
    """M, C1, K0, K2 and the v = 5 eigenvalues from (M, C, K) at v = 0 and 5, with each one's
    error from the paper: max |got − paper| / max |paper| for a matrix, the largest
    |λ − λ_paper| / |λ_paper| for the eigenvalues (both sorted by real, then imaginary part)."""
    m, c5, k5 = at5
    k0 = at0[2] / g
    got = {"M": m, "C1": c5 / V, "K0": k0, "K2": (k5 - g * k0) / V**2}
    errors = {n: float(np.abs(got[n] - PAPER[n]).max() / np.abs(PAPER[n]).max()) for n in got}
    minv = np.linalg.inv(m)
    first_order = np.block([[np.zeros((2, 2)), np.eye(2)], [-minv @ k5, -minv @ c5]])
    eig = np.linalg.eigvals(first_order)
    eig = eig[np.lexsort((eig.imag, eig.real))]
    errors["eig5"] = float(np.max(np.abs(eig - PAPER["eig5"]) / np.abs(PAPER["eig5"])))
    out: Json = {n: np.asarray(v).tolist() for n, v in got.items()}
    out["eig5"] = [[z.real, z.imag] for z in eig]
    return {"values": out, "errors": errors, "max_rel_err": max(errors.values())}


def _clear_cache() -> None:
    from sympy.core.cache import clear_cache

    clear_cache()


def time_eomgen(speeds: Sequence[float]) -> tuple[Json, Any]:
    """eomgen's load, derive minimal, first linearise at v = 5 and the median of the further
    speeds; the paper's matrices from v = 0 and 5; and the Equations (for the C timing)."""
    import importlib

    import eomgen

    lin_module = importlib.import_module("eomgen.linear.linearize")
    _clear_cache()
    t0 = time.perf_counter()
    system = eomgen.load(BICYCLE)
    t1 = time.perf_counter()
    eqs = system.derive("minimal")
    t2 = time.perf_counter()
    p = np.array(eqs.parameter_defaults, float)
    values = dict(zip([str(s) for s in eqs.parameters], p))

    def at(v: float) -> tuple[np.ndarray, np.ndarray]:
        x = np.zeros(eqs.nx)
        x[10] = -v / values["rR"]
        lin = lin_module.linearize(eqs, x, p, np.zeros(2))
        return lin.a, lin.b

    first = at(V)
    t3 = time.perf_counter()
    further, by_speed = [], {}
    for v in speeds:
        s = time.perf_counter()
        by_speed[v] = at(v)
        further.append(time.perf_counter() - s)
    check = paper_errors(
        paper_form(*by_speed[0.0], EOMGEN_ROWS, EOMGEN_Q, EOMGEN_U),
        paper_form(*first, EOMGEN_ROWS, EOMGEN_Q, EOMGEN_U),
        values["g"],
    )
    rec = {
        "load_s": t1 - t0,
        "derive_s": t2 - t1,
        "first_linearize_s": t3 - t2,
        "total_s": t3 - t0,
        "further_speeds": len(speeds),
        "further_median_s": statistics.median(further),
        **check,
    }
    return rec, eqs


def _kane_child(out: Any, values: dict[str, float], method: str, with_c: bool) -> None:
    """The KanesMethod steps in order, each result put on `out` as soon as it is done."""
    _clear_cache()
    t0 = time.perf_counter()
    k = kane_bicycle()
    out.put(("equations_s", time.perf_counter() - t0))
    if with_c:
        t0 = time.perf_counter()
        source, info = reference_c_source(k)
        out.put(("reference_c_s", (time.perf_counter() - t0, source, info)))
    t0 = time.perf_counter()
    lz = linearizer(k, method, values)
    out.put(("linearize_s", (time.perf_counter() - t0, kane_state_space(lz, k, values, V))))
    t0 = time.perf_counter()
    out.put(("linearize_v0_s", (time.perf_counter() - t0, kane_state_space(lz, k, values, 0.0))))


def time_kane(values: dict[str, float], cap_s: float, method: str, with_c: bool) -> Json:
    """Kane's steps in a child process (equations, [reference C], linearise at V, again at
    v = 0), each given `cap_s` s; one that runs out is None ("did not finish"), the child
    stopped. Each linearisation's (A, B) goes to "<step>_ab"."""
    ctx = multiprocessing.get_context("fork")
    out = ctx.Queue()
    child = ctx.Process(target=_kane_child, args=(out, values, method, with_c), daemon=True)
    child.start()
    steps = ["equations_s", *(["reference_c_s"] if with_c else []), "linearize_s"]
    rec: Json = {"method": method, **dict.fromkeys([*steps, "linearize_v0_s"])}
    try:
        for _ in rec.keys() - {"method"}:
            try:
                name, value = out.get(timeout=cap_s)
            except queue_module.Empty:
                rec["stopped_at"] = next(k for k in rec if rec[k] is None)
                break
            rec[name] = value
    finally:
        if child.is_alive():
            child.terminate()
        child.join()
    if rec.get("reference_c_s") is not None:
        rec["reference_c_s"], rec["reference_c"], rec["reference_c_info"] = rec["reference_c_s"]
    for key in ("linearize_s", "linearize_v0_s"):
        if rec.get(key) is not None:
            rec[key], ab = rec[key]
            rec[key.replace("_s", "_ab")] = ab
            rec["nan"] = rec.get("nan", False) or bool(np.isnan(ab[0]).any())
    return rec


def kane_check(rec: Json, g: float) -> Json | None:
    """paper_errors of Kane's linearisations, or None if either did not finish or has NaN."""
    if rec.get("linearize_ab") is None or rec.get("linearize_v0_ab") is None or rec["nan"]:
        return None
    forms = [
        paper_form(*ab, KANE_ROWS, KANE_Q, KANE_U)
        for ab in (rec.pop("linearize_v0_ab"), rec.pop("linearize_ab"))
    ]
    return paper_errors(forms[0], forms[1], g)


def c_state(eqs: Any) -> tuple[np.ndarray, np.ndarray]:
    """A state off the upright, on the constraints: φ = 0.1, δ = 0.2, θ solved, ψ = 0.3,
    φ̇ = 0.5, δ̇ = −0.4, θ̇R = −V/rR; eomgen's minimal x (11) and the full (q, q̇) (16)."""
    import eomgen
    from eomgen.check.completion import complete_coordinates, complete_speeds

    model = eomgen.load(BICYCLE).model
    values = {p.symbol: p.default for p in model.parameters}
    r_r = next(p.default for p in model.parameters if p.name == "rR")
    q0 = np.array([0.4, -0.2, 0.3, 0.1, 0.0, 0.2, 0.7, -1.1])
    q = complete_coordinates(model, q0, values, 0.0, None, "bench")
    point = {**values, model.t: 0.0, **{c.q: v for c, v in zip(model.coordinates, q)}}
    qd0 = np.zeros(8)
    qd0[[3, 5, 6]] = 0.5, -0.4, -V / r_r
    qd = complete_speeds(model, point, qd0, {3, 5, 6})
    return np.concatenate([q, qd[[3, 5, 6]]]), np.concatenate([q, qd])


def time_c(eqs: Any, kane: Json, target_seconds: float, passes: int) -> Json:
    """ns/call of eomgen's emitted C rhs in two forms and of Kane's reference C, back to back
    in the ctiming harness (``passes`` passes, order reversing), the best pass of each: the
    multiplier form, whose state (q, q̇) is the reference's (all eight accelerations from the
    full state), and the minimal form ``eqs`` (x = (q, φ̇, δ̇, θ̇R), the dependent speeds
    solved in the rhs); and the largest relative difference of (φ̈, δ̈, θ̈R) between each and
    the reference at the state."""
    import tempfile

    import eomgen
    from benchmarks import ctiming
    from benchmarks.kane_c import back_to_back
    from eomgen.api import generated_files
    from eomgen.emit.files import write_atomically

    x_min, x_full = c_state(eqs)
    values = dict(zip([str(s) for s in eqs.parameters], eqs.parameter_defaults))
    p_ref = [float(values[n]) for n in kane["reference_c_info"]["parameters"]]
    forms = {"minimal": (eqs, x_min), "multipliers": (eomgen.load(BICYCLE).derive(), x_full)}
    with tempfile.TemporaryDirectory(prefix="bicycle_c_") as work:
        headers = {}
        for form, (form_eqs, _) in forms.items():
            write_atomically(generated_files(form_eqs, Path(work)))
            headers[form] = Path(work) / form_eqs.name / f"{form_eqs.name}.h"

        def runner(form: str) -> Callable[[], Any]:
            form_eqs, x = forms[form]
            return lambda: ctiming.time_eomgen_header(
                headers[form], form_eqs.name, x0=list(x), target_seconds=target_seconds
            )

        runners: dict[str, Callable[[], Any]] = {form: runner(form) for form in forms}
        runners["reference"] = lambda: ctiming.time_c_function(
            kane["reference_c"],
            "bicycle_ref_rhs(t, x, p, u, dxdt);",
            16,
            list(x_full),
            p_ref,
            nu=2,
            u0=[0.0, 0.0],
            target_seconds=target_seconds,
        )
        best = back_to_back(runners, passes)
    theirs = np.array(best["reference"].dxdt0)[[11, 13, 14]]
    ours = {
        "minimal": np.array(best["minimal"].dxdt0[8:11]),
        "multipliers": np.array(best["multipliers"].dxdt0)[[11, 13, 14]],
    }
    reference_ns = best["reference"].ns_per_call
    return {
        "forms": {
            form: {
                "ns": best[form].ns_per_call,
                "ratio": best[form].ns_per_call / reference_ns,
                "max_rel_err": float(np.abs(ours[form] - theirs).max() / np.abs(theirs).max()),
                "compile_s": best[form].compile_s,
            }
            for form in forms
        },
        "reference_ns": reference_ns,
        "max_rel_err": max(
            float(np.abs(v - theirs).max() / np.abs(theirs).max()) for v in ours.values()
        ),
        "passes": passes,
        "reference_compile_s": best["reference"].compile_s,
    }


def section(quick: bool, log: Callable[[str], None] = print) -> Json:
    """Section M, or what went wrong (recorded, and the bench goes on): eomgen; KanesMethod's
    Linearizer with symbolic parameters, then (if that did not finish or gave NaN) with the
    numbers put in first; the C of both, back to back."""
    try:
        speeds = [float(v) for v in np.linspace(0.0, 10.0, 21) if v != V]
        ours, eqs = time_eomgen(speeds)
        log(
            f"  eomgen: load {ours['load_s']:.2f} s + derive {ours['derive_s']:.2f} s + first "
            f"linearise {ours['first_linearize_s']:.2f} s; further speeds "
            f"{1e3 * ours['further_median_s']:.2f} ms (max rel err {ours['max_rel_err']:.1e})"
        )
        values = dict(zip([str(s) for s in eqs.parameters], map(float, eqs.parameter_defaults)))
        cap = 120.0 if quick else CAP_S
        rec: Json = {"ok": True, "eomgen": ours, "cap_s": cap, "kane": {}, "c": None}
        for method in ("symbolic", "numeric"):
            kane = time_kane(values, cap, method, with_c=method == "symbolic")
            kane["check"] = kane_check(kane, values["g"])
            rec["kane"][method] = kane
            if kane.get("linearize_s") is not None:
                kane["ratio"] = ours["total_s"] / (kane["equations_s"] + kane["linearize_s"])
            log(f"  KanesMethod, {method} parameters: " + _kane_line(kane))
            if kane["check"] is not None:
                break
        symbolic = rec["kane"]["symbolic"]
        if symbolic.get("reference_c"):
            rec["c"] = time_c(eqs, symbolic, 0.1 if quick else 0.2, 1 if quick else 4)
            symbolic["reference_c_bytes"] = len(symbolic.pop("reference_c"))
            c = rec["c"]
            log(
                "  C: "
                + ", ".join(f"eomgen {k} {v['ns']:.0f} ns" for k, v in c["forms"].items())
                + f", Kane reference {c['reference_ns']:.0f} ns (max rel err {c['max_rel_err']:.1e})"
            )
        checks = [k["check"]["max_rel_err"] for k in rec["kane"].values() if k["check"]]
        rec["kane_verified"] = bool(checks)
        rec["max_err"] = max(
            [ours["max_rel_err"], *checks, rec["c"]["max_rel_err"] if rec["c"] else 0]
        )
        return rec
    except Exception as exc:
        log(f"  FAILED {type(exc).__name__}: {exc}")
        return {"ok": False, "error": f"{type(exc).__name__}: {exc}"}


def _seconds(value: float | None) -> str:
    return "did not finish" if value is None else f"{value:.2f} s"


def _kane_line(kane: Json) -> str:
    check = kane["check"]
    return (
        f"equations {_seconds(kane['equations_s'])}, linearise {_seconds(kane['linearize_s'])}, "
        f"again at v = 0 {_seconds(kane['linearize_v0_s'])}"
        + (" (NaN)" if kane.get("nan") else "")
        + ("" if check is None else f" (max rel err {check['max_rel_err']:.1e})")
    )


def markdown(rec: Json | None) -> str:
    """Section M of RESULTS.md."""
    if not rec:
        return ""
    head = "## M. The Whipple bicycle: eomgen against KanesMethod + its Linearizer\n\n"
    if not rec.get("ok"):
        return head + f"FAILED: {rec.get('error')}\n"
    ours = rec["eomgen"]
    rows = [
        "| | equations s | first linearise (v = 5) s | each further speed | total s "
        "| eomgen total / this |",
        "|:---|---:|---:|---:|---:|---:|",
        f"| eomgen (load {ours['load_s']:.2f} + derive minimal {ours['derive_s']:.2f}) "
        f"| {ours['load_s'] + ours['derive_s']:.2f} | {ours['first_linearize_s']:.2f} "
        f"| {1e3 * ours['further_median_s']:.2f} ms | {ours['total_s']:.2f} | 1 |",
    ]
    errors = [("eomgen", ours)]
    for method, kane in rec["kane"].items():
        lin, again = kane["linearize_s"], kane["linearize_v0_s"]
        total = None if lin is None else kane["equations_s"] + lin
        ratio = "–" if total is None else f"{kane['ratio']:.3f}"
        if total is None and kane["equations_s"] is not None:
            ratio = f"< {ours['total_s'] / (kane['equations_s'] + rec['cap_s']):.3f}"
        rows.append(
            f"| KanesMethod, {method} parameters | {_seconds(kane['equations_s'])[:-2]} "
            f"| {_seconds(lin).removesuffix(' s')} | {_seconds(again)} "
            f"| {'–' if total is None else f'{total:.2f}'} | {ratio} |"
        )
        if kane["check"]:
            errors.append((f"KanesMethod, {method} parameters", kane["check"]))
    table = "\n".join(rows)
    err = ["| | M | C1 | K0 | K2 | eigenvalues v = 5 |", "|:---|---:|---:|---:|---:|---:|"]
    for label, check in errors:
        e = check["errors"]
        err.append(f"| {label} | " + " | ".join(f"{e[k]:.1e}" for k in PAPER) + " |")
    c = rec.get("c")
    c_line = "The C timing was not done (Kane's reference C did not finish).\n"
    if c:
        f = c["forms"]
        c_line = (
            f"Emitted C, one rhs call in the ctiming harness (best of {c['passes']} passes back to "
            f"back): the reference C printed from Kane's M and F (sympy.cse + ccode, dense LU, "
            f"state (q, q̇)) {c['reference_ns']:.0f} ns; eomgen's multiplier form (the same state) "
            f"{f['multipliers']['ns']:.0f} ns, ratio {f['multipliers']['ratio']:.2f}; its minimal "
            f"form (state (q, φ̇, δ̇, θ̇R), the dependent speeds solved in the rhs) "
            f"{f['minimal']['ns']:.0f} ns, ratio {f['minimal']['ratio']:.2f} (target ≤ 1). "
            f"(φ̈, δ̈, θ̈R) of each differ from the reference's by at most "
            f"{c['max_rel_err']:.1e} relative at a state off the upright.\n"
        )
    return (
        head + f"Each Kane step capped at {rec['cap_s']:.0f} s; target: eomgen total / Kane total "
        f"≤ {TARGET:g}.\n\n"
        + table
        + "\n\nError from the paper (Table 2 of Meijaard et al. 2007; relative to each "
        "matrix's largest entry, the eigenvalues each relative to its own modulus):\n\n"
        + "\n".join(err)
        + "\n\n"
        + c_line
    )
