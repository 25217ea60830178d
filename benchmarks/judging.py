"""Judging a bench run's results: the speed targets (PASS / FAIL, marginal ones flagged),
the notes a reader needs before trusting them, and the problems (failed measurements,
verification errors above the tolerance) that make the run's exit status 1.
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import Any

from benchmarks.config import HAMILTON_TOL, LINE_N, MARGIN, TOL, Json
from benchmarks.tables import num


def lookup(d: Any, *keys: str) -> Any:
    """``d[k1][k2]...``, or None where a level is missing or not a dict."""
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
    """One field of peer ``name``'s result at pendulum size ``n`` (None if absent)."""
    return lookup(doc.get("peers") or {}, "results", name, str(n), field)


def c_row(doc: Json, n: int) -> Json:
    """The paired C block at ``n``: each implementation's ns/call and their ratios."""
    pair = doc["paired_c"].get(str(n), {})
    e = lookup(pair, "eomgen", "ns_per_call")
    r = lookup(pair, "reference", "ns_per_call")
    c = lookup(pair, "casadi", "ns_per_call")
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
    eom8 = lookup(doc, "pendulum", "8", "derive_s")
    rows: list[Json] = []

    lag = peer(doc, "lagrange", 8, "derive_s")
    r1 = _ratio(lag, eom8)
    rows.append(
        {
            "id": 1,
            "target": "N=8 derivation: LagrangesMethod / eomgen >= 10",
            "measured": r1,
            "detail": f"{num(lag, '.3f')} s / {num(eom8, '.4f')} s",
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
            "detail": f"{num(kane, '.3f')} s / {num(eom8, '.4f')} s",
            "result": _judge(None if r2 is None else r2 >= 1),
        }
    )
    ratios = {n: c_row(doc, n)["eomgen_over_reference"] for n in ns}
    judged = [ratios[n] for n in (4, 8) if n in ratios]
    ok3 = None if not judged or any(v is None for v in judged) else all(v <= 1.1 for v in judged)
    rows.append(
        {
            "id": 3,
            "target": "emitted C <= 1.1 x sympy.cse+ccode+LU reference (judged at N=4 and N=8)",
            "measured": max(judged) if ok3 is not None else None,
            "detail": "eomgen/reference: "
            + ", ".join(f"N={n}: {num(ratios[n], '.3f')}" for n in ns),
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
            "detail": "CasADi/eomgen: " + ", ".join(f"N={n}: {num(cas[n], '.3f')}" for n in ns),
            "result": _judge(ok4),
        }
    )
    cy = peer(doc, "pydy_cython", 8, "call_us")
    batch = lookup(doc, "pendulum", "8", "numpy", "batch_ns_per_state")
    r5 = _ratio(1e3 * cy if isinstance(cy, (int, float)) else None, batch)
    rows.append(
        {
            "id": 5,
            "target": "N=8: PyDy-cython ns/call / eomgen NumPy batched ns/state >= 10",
            "measured": r5,
            "detail": f"{num(1e3 * cy if cy is not None else None, '.0f')} ns / "
            f"{num(batch, '.0f')} ns",
            "result": _judge(None if r5 is None else r5 >= 10),
        }
    )
    entry = lookup(doc, "pendulum", "8", "compiled", "single_call_us")
    r7 = _ratio(cy, entry)
    rows.append(
        {
            "id": 7,
            "target": "N=8: one state from Python, PyDy-cython µs/call / eomgen.compile µs/call > 1",
            "measured": r7,
            "detail": f"{num(cy, '.2f')} µs / {num(entry, '.2f')} µs",
            "result": _judge(None if r7 is None else r7 > 1),
        }
    )
    entry_batch = lookup(doc, "pendulum", "8", "compiled", "batch_ns_per_state")
    r8 = _ratio(batch, entry_batch)
    rows.append(
        {
            "id": 8,
            "target": "N=8: batch, NumPy ns/state / eomgen.compile rhs_batch ns/state >= 1",
            "measured": r8,
            "detail": f"{num(batch, '.0f')} ns / {num(entry_batch, '.0f')} ns",
            "result": _judge(None if r8 is None else r8 >= 1),
        }
    )
    line = lookup(doc, "line", "derive_emit_s")
    rows.append(
        {
            "id": 6,
            "target": f"transmission line (n={LINE_N}) derive + emit < 60 s",
            "measured": line,
            "detail": f"{num(line, '.2f')} s",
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
                f"({num(t['measured'], '.4g')} vs {t['threshold']:g}): machine noise can flip it."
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
    if lookup(doc, "disc", "ok"):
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
        check(f"L {key}", row, ("max_err",) if row.get("max_err") is not None else ())
        if row.get("ok") and "c" in row:
            check(f"L {key} C", row["c"], ("max_rel_err",))
    if "bicycle" in ran:
        check("M bicycle", doc.get("bicycle"), ("max_err",))
    return out
