"""The symbolic inverse of a 5 × 5 dependent-constraint block A_d with the Whipple bicycle's
structure, against a full adjugate: `python benchmarks/inverse.py [--adjugate-limit S]`.

The matrix has sin/cos entries of four angles and, after permuting its rows and columns, the
1-2-2 block lower triangular pattern of the bicycle's constraints (a contact-height row in the
pitch rate alone; two rear rows in two further speeds and the pitch rate; two front rows in
the last two speeds and all the earlier ones). It is returned with its rows and columns
scrambled. Timed: eomgen.derive.inverse.inverse_over_determinants (diagonal blocks and forward
substitution), and the whole matrix's adjugate and determinant as eomgen formed them before,
in a child process stopped after --adjugate-limit seconds; A⁻¹A = I is checked at random values.
"""

from __future__ import annotations

import argparse
import multiprocessing
import time
from collections.abc import Callable
from typing import Any

import numpy as np
import sympy
from sympy import cos, sin

q1, q2, q3, q4 = sympy.symbols("q1:5")
a, b, c, d, e = sympy.symbols("a b c d e", positive=True)
ANGLES = (q1, q2, q3, q4)
PARAMETERS = (a, b, c, d, e)
Json = dict[str, Any]
ROWS, COLS = [3, 0, 4, 1, 2], [2, 4, 0, 3, 1]  # the scrambling: A[ROWS[i], COLS[j]] = L[i, j]


def bicycle_like() -> sympy.Matrix:
    """A 5 × 5 matrix whose permuted form L is block lower triangular, blocks 1, 2, 2."""
    lower = sympy.Matrix(
        [
            [a * cos(q2) * sin(q3) + b * sin(q2) * cos(q4) * cos(q3) + c, 0, 0, 0, 0],
            [d * sin(q1) * cos(q3), 1 + b * sin(q2) * sin(q4), a * cos(q1), 0, 0],
            [e * cos(q1) * sin(q2) * sin(q3), c * sin(q4), 1 - d * cos(q2) * cos(q4), 0, 0],
            [
                a * sin(q3) * cos(q4) + b * cos(q1) * sin(q2),
                cos(q1),
                sin(q1),
                c * cos(q2) * sin(q4) + d * sin(q3) * cos(q1),
                e * cos(q1 + q4) * sin(q2),
            ],
            [
                b * cos(q3) * sin(q4) - a * sin(q1) * cos(q2),
                -sin(q1),
                cos(q1),
                a * sin(q2) * sin(q3) - e * cos(q4),
                b * sin(q1 + q4) * cos(q2) + c,
            ],
        ]
    )
    scrambled = sympy.zeros(5, 5)
    for i in range(5):
        for j in range(5):
            scrambled[ROWS[i], COLS[j]] = lower[i, j]
    return scrambled


def identity_error(inv: sympy.Matrix, reciprocals: dict, matrix: sympy.Matrix) -> float:
    """max |A⁻¹A − I| at three random points (w put back as 1/D)."""
    rng = np.random.default_rng(3)
    worst = 0.0
    back = {w: 1 / det for w, det in reciprocals.items()}
    symbols = [*ANGLES, *PARAMETERS]
    inv_f = sympy.lambdify(symbols, inv.xreplace(back))
    mat_f = sympy.lambdify(symbols, matrix)
    for _ in range(3):
        point = [*rng.uniform(-1.5, 1.5, 4), *rng.uniform(0.3, 1.2, 5)]
        product = np.asarray(inv_f(*point), float) @ np.asarray(mat_f(*point), float)
        worst = max(worst, float(np.max(np.abs(product - np.eye(5)))))
    return worst


def _adjugate(queue: multiprocessing.Queue) -> None:
    """The whole-matrix inverse as eomgen formed it before (one block): adj(A) and det A,
    then each reduced by trig_reduce; the time of the bare adjugate, then of the whole."""
    from eomgen.derive.trig import trig_reduce

    matrix = bicycle_like()
    start = time.perf_counter()
    adjugate = matrix.adjugate()
    queue.put(time.perf_counter() - start)
    trig_reduce(matrix.det())
    adjugate.applyfunc(trig_reduce)
    queue.put(time.perf_counter() - start)


def measure(limit: float) -> Json:
    """The block-triangular inverse's time, its A⁻¹A − I, and the whole-matrix baseline's
    times (bare adjugate, then with det and reduction; None where `limit` s ran out)."""
    from eomgen.derive.inverse import inverse_over_determinants

    matrix = bicycle_like()
    start = time.perf_counter()
    inv, reciprocals = inverse_over_determinants(matrix, set(ANGLES))
    elapsed = time.perf_counter() - start
    queue: multiprocessing.Queue = multiprocessing.Queue()
    child = multiprocessing.Process(target=_adjugate, args=(queue,))
    child.start()
    child.join(limit)
    if child.is_alive():
        child.terminate()
        child.join()
    times: list[float | None] = []
    while not queue.empty() and len(times) < 2:
        times.append(queue.get())
    times += [None] * (2 - len(times))
    return {
        "blocks_s": elapsed,
        "reciprocals": len(reciprocals),
        "identity_error": identity_error(inv, reciprocals, matrix),
        "adjugate_s": times[0],
        "adjugate_reduced_s": times[1],
        "limit_s": limit,
    }


def section(quick: bool, log: Callable[[str], None] = print) -> Json:
    """Section K, or what went wrong (recorded, and the bench goes on)."""
    try:
        rec = measure(120.0 if quick else 600.0)
        log(
            f"  blocks {rec['blocks_s']:.2f} s; whole adjugate {_seconds(rec['adjugate_s'])}, "
            f"with det and reduction {_seconds(rec['adjugate_reduced_s'])}"
        )
        return {"ok": True, **rec}
    except Exception as exc:
        log(f"  FAILED {type(exc).__name__}: {exc}")
        return {"ok": False, "error": f"{type(exc).__name__}: {exc}"}


def _seconds(value: float | None) -> str:
    return "not done" if value is None else f"{value:.2f} s"


def markdown(rec: Json | None) -> str:
    """Section K of RESULTS.md."""
    if not rec:
        return ""
    head = "## K. A 5 × 5 bicycle-like A_d: block-triangular inverse against a whole adjugate\n\n"
    if not rec.get("ok"):
        return head + f"FAILED: {rec.get('error')}\n"
    limit = f"(stopped after {rec['limit_s']:.0f} s)"
    return head + (
        "| inverse | time |\n|---|---:|\n"
        f"| diagonal blocks 1, 2, 2 and forward substitution ({rec['reciprocals']} w's) "
        f"| {rec['blocks_s']:.2f} s |\n"
        f"| sympy adjugate of the whole matrix | {_seconds(rec['adjugate_s'])} |\n"
        f"| ... with det A and every entry reduced, as before {limit} "
        f"| {_seconds(rec['adjugate_reduced_s'])} |\n"
        f"\nmax |A⁻¹A − I| at three random points: {rec['identity_error']:.1e}.\n"
    )


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--adjugate-limit", type=float, default=600.0)
    args = parser.parse_args()
    print(markdown({"ok": True, **measure(args.adjugate_limit)}))


if __name__ == "__main__":
    main()
