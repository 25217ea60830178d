"""Reference C printed from KanesMethod's M and F, and the back-to-back C timing that sets
it against eomgen's emitted header: shared by section L (the six-joint arm,
``benchmarks/multibody.py``) and section M (the Whipple bicycle, ``benchmarks/bicycle.py``).

The printer is the plain one of ``peers_reference.py``: one ``sympy.cse`` of M's entries and
F's, ``sympy.ccode`` for each expression, then the dense LU with partial pivoting
(:data:`~benchmarks.peers_reference.LU_SOLVE`) solves M u̇ = F on every call.
"""

from __future__ import annotations

import time
from collections.abc import Callable, Mapping, Sequence
from typing import Any

import sympy

from benchmarks.ctiming import CTiming

Json = dict[str, Any]


def reference_c(
    mass_matrix: Any,
    forcing: Any,
    coordinates: Sequence[Any],
    speeds: Sequence[Any],
    inputs: Sequence[Any],
    parameters: Sequence[Any],
    name: str,
    kane_speeds: Sequence[Any] | None = None,
) -> tuple[str, Json]:
    """C of ``void <name>(double t, const double *x, const double *p, const double *u,
    double *dxdt)`` from Kane's n × n ``mass_matrix`` and ``forcing``: x = (coordinates,
    speeds), the speeds being u = q̇ in the caller's order; p = ``parameters`` in order; u =
    ``inputs`` in order. ``kane_speeds`` is the order of M's columns (KanesMethod's ``u``,
    default ``speeds``); the solution is put back in the caller's order, dxdt = (u, u̇).
    Returns the source and what printing it took (``cse_s``, ``ccode_s``, ``temps``,
    ``ops`` after CSE, the ``parameters``' names); a symbol of M or F that is none of these
    is an error (the C would not compile, or would read ``t`` unnoticed)."""
    from benchmarks.measure import count_ops
    from benchmarks.peers_reference import LU_SOLVE

    n = len(speeds)
    xs = sympy.symbols(f"x_0:{2 * n}")
    plain = dict(zip([*coordinates, *speeds], xs))
    plain.update({s: sympy.Symbol(f"u[{i}]") for i, s in enumerate(inputs)})
    plain.update({s: sympy.Symbol(f"p[{i}]") for i, s in enumerate(parameters)})
    exprs = [e.xreplace(plain) for e in [*mass_matrix, *forcing]]
    known = set(plain.values())
    stray = set().union(*(e.free_symbols for e in exprs)) - known
    if stray:
        raise ValueError(f"M, F of {name} have symbols not in x, p or u: {sorted(map(str, stray))}")
    t0 = time.perf_counter()
    replacements, reduced = sympy.cse(exprs, symbols=sympy.numbered_symbols("w"))
    t1 = time.perf_counter()
    order = list(speeds)
    mine = [order.index(ui) for ui in (kane_speeds if kane_speeds is not None else speeds)]
    lines = ["#include <math.h>", f"#define {name.upper()}_N {n}"]
    lines.append(LU_SOLVE.format(name=name, N=f"{name.upper()}_N"))
    lines.append(
        f"void {name}(double t, const double *x, const double *p, const double *u, double *dxdt) {{"
    )
    lines += [f"    double M[{n * n}], F[{n}];", "    (void)t;"]
    lines += [f"    const double {s} = x[{i}];" for i, s in enumerate(xs)]
    lines += [f"    const double {s} = {sympy.ccode(e)};" for s, e in replacements]
    lines += [f"    M[{i}] = {sympy.ccode(e)};" for i, e in enumerate(reduced[: n * n])]
    lines += [f"    F[{i}] = {sympy.ccode(e)};" for i, e in enumerate(reduced[n * n :])]
    lines.append(f"    {name}_lu_solve(M, F);")
    lines += [f"    dxdt[{i}] = x[{n + i}];" for i in range(n)]
    lines += [f"    dxdt[{n + j}] = F[{i}];" for i, j in enumerate(mine)]
    lines.append("}")
    ops = sum(count_ops(e) for _, e in replacements) + sum(map(count_ops, reduced))
    info = {"cse_s": t1 - t0, "ccode_s": time.perf_counter() - t1, "temps": len(replacements)}
    return "\n".join(lines) + "\n", {**info, "ops": ops, "parameters": [str(s) for s in parameters]}


def back_to_back(runners: Mapping[str, Callable[[], CTiming]], passes: int) -> dict[str, CTiming]:
    """Each runner's timing, ``passes`` passes one after the other, the order reversing at
    each pass (so neither side always runs first); the best pass of each."""
    out: dict[str, list[CTiming]] = {key: [] for key in runners}
    for r in range(passes):
        for key in list(runners) if r % 2 == 0 else list(runners)[::-1]:
            out[key].append(runners[key]())
    return {key: min(timings, key=float) for key, timings in out.items()}
