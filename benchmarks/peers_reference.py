"""The plain SymPy reference C of the N-link pendulum, the C eomgen's is compared with.

M and F from velocity Jacobians (:func:`reference_mf_sympy`), one ``sympy.cse``, ``ccode``
for each expression and a dense LU with partial pivoting (:data:`LU_SOLVE`, also used by the
disc's and the bicycle's reference C), timed by ``ctiming.py`` and checked against the
closed form.
"""

from __future__ import annotations

import time
from typing import Any

from benchmarks.ctiming import time_c_function
from benchmarks.measure import count_ops, peer_failure
from benchmarks.pendulum import PARAMS, pendulum_state, rhs_error


def reference_mf_sympy(n: int) -> tuple[Any, Any, list[Any], list[Any], list[Any]]:
    """Plain-SymPy M (N x N) and F (N x 1) via velocity Jacobians (no simplification).

    Symbols ``q0..q{N-1}``, ``u0..u{N-1}``, ``m, l, g``. ``M = sum m J_i^T J_i``,
    ``F = -sum m J_i^T (Jdot_i u) - dV/dq`` with ``Jdot_i u = d(J_i u)/dq u``.
    Returns ``(M, F, q, u, [m, l, g])``.
    """
    import sympy as sm

    q = list(sm.symbols(f"q0:{n}"))
    u = list(sm.symbols(f"u0:{n}"))
    m, ln, g = sm.symbols("m l g")
    qv, uv = sm.Matrix(q), sm.Matrix(u)
    mm = sm.zeros(n, n)
    ff = sm.zeros(n, 1)
    xs = sm.Integer(0)
    ys = sm.Integer(0)
    pot = sm.Integer(0)
    for i in range(n):
        xs = xs + ln * sm.sin(q[i])
        ys = ys - ln * sm.cos(q[i])
        jac = sm.Matrix([xs, ys]).jacobian(qv)
        jdot_u = (jac * uv).jacobian(qv) * uv
        mm += m * jac.T * jac
        ff -= m * jac.T * jdot_u
        pot = pot + m * g * ys
    ff -= sm.Matrix([pot]).jacobian(qv).T
    return mm, ff, q, u, [m, ln, g]


def reference_c_source(n: int, name: str = "ref_rhs") -> tuple[str, dict[str, Any]]:
    """C source of ``void <name>(double t, const double *x, const double *p, double *dxdt)``.

    ``sympy.cse(list(M) + list(F))`` with default options, ``sympy.ccode`` for each
    expression, then an in-place dense LU with partial pivoting solves ``M qdd = F``.
    Returns the source and timings/sizes (``mf_s``, ``cse_s``, ``ccode_s``,
    ``n_cse_temps``, ``ops`` = eomgen's count after CSE, ``count_ops``).
    """
    import sympy as sm

    t0 = time.perf_counter()
    mm, ff, q, u, consts = reference_mf_sympy(n)
    t1 = time.perf_counter()
    replacements, reduced = sm.cse(list(mm) + list(ff))
    t2 = time.perf_counter()
    lines = [f"#define {name.upper()}_N {n}", "#include <math.h>", ""]
    lines += [LU_SOLVE.format(name=name, N=f"{name.upper()}_N")]
    lines.append(f"void {name}(double t, const double *x, const double *p, double *dxdt) {{")
    lines.append(f"    double M[{n * n}], F[{n}];")
    lines.append("    (void)t;")
    for i, qi in enumerate(q):
        lines.append(f"    const double {qi} = x[{i}];")
    for i, ui in enumerate(u):
        lines.append(f"    const double {ui} = x[{n + i}];")
    for i, c in enumerate(consts):
        lines.append(f"    const double {c} = p[{i}];")
    for sym, expr in replacements:
        lines.append(f"    const double {sym} = {sm.ccode(expr)};")
    for k, expr in enumerate(reduced[: n * n]):
        lines.append(f"    M[{k}] = {sm.ccode(expr)};")
    for k, expr in enumerate(reduced[n * n :]):
        lines.append(f"    F[{k}] = {sm.ccode(expr)};")
    lines.append(f"    {name}_lu_solve(M, F);")
    lines.append(f"    for (int i = 0; i < {n}; ++i) {{")
    lines.append(f"        dxdt[i] = x[{n} + i];")
    lines.append(f"        dxdt[{n} + i] = F[i];")
    lines.append("    }")
    lines.append("}")
    t3 = time.perf_counter()
    ops = sum(count_ops(e) for _, e in replacements) + sum(count_ops(e) for e in reduced)
    info = {
        "mf_s": t1 - t0,
        "cse_s": t2 - t1,
        "ccode_s": t3 - t2,
        "total_s": t3 - t0,
        "n_cse_temps": len(replacements),
        "ops": ops,
    }
    return "\n".join(lines) + "\n", info


LU_SOLVE = r"""
/* In-place dense LU with partial pivoting; solves A z = b, z returned in b. */
static void {name}_lu_solve(double *A, double *b) {{
    const int n = {N};
    for (int k = 0; k < n; ++k) {{
        int piv = k;
        double best = fabs(A[k * n + k]);
        for (int i = k + 1; i < n; ++i) {{
            double v = fabs(A[i * n + k]);
            if (v > best) {{ best = v; piv = i; }}
        }}
        if (piv != k) {{
            for (int j = 0; j < n; ++j) {{
                double tmp = A[k * n + j]; A[k * n + j] = A[piv * n + j]; A[piv * n + j] = tmp;
            }}
            double tb = b[k]; b[k] = b[piv]; b[piv] = tb;
        }}
        const double inv = 1.0 / A[k * n + k];
        for (int i = k + 1; i < n; ++i) {{
            const double f = A[i * n + k] * inv;
            A[i * n + k] = f;
            for (int j = k + 1; j < n; ++j) A[i * n + j] -= f * A[k * n + j];
            b[i] -= f * b[k];
        }}
    }}
    for (int i = n - 1; i >= 0; --i) {{
        double s = b[i];
        for (int j = i + 1; j < n; ++j) s -= A[i * n + j] * b[j];
        b[i] = s / A[i * n + i];
    }}
}}
"""


def bench_reference_c(n: int, *, target_seconds: float = 0.2) -> dict[str, Any]:
    """Plain ``sympy.cse + ccode + LU`` reference: generation time and C ns/call."""
    try:
        src, info = reference_c_source(n)
        timing = time_c_function(
            src,
            "ref_rhs(t, x, p, dxdt);",
            2 * n,
            list(pendulum_state(n)),
            list(PARAMS),
            target_seconds=target_seconds,
        )
        return {
            "ok": True,
            "gen_s": info["total_s"],
            "gen_breakdown_s": {k: info[k] for k in ("mf_s", "cse_s", "ccode_s")},
            "n_cse_temps": info["n_cse_temps"],
            "ops": info["ops"],
            "ns_per_call": timing.ns_per_call,
            "c_timing": timing.to_dict(),
            "c_lines": src.count("\n"),
            "max_abs_err": rhs_error(timing.dxdt0, n),
        }
    except Exception as exc:
        return peer_failure(exc, gen_s=None, ns_per_call=None)
