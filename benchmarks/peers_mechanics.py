"""The sympy.physics.mechanics peers of the N-link pendulum (``benchmarks/pendulum.py``):
derivations by ``LagrangesMethod`` (:func:`bench_lagrange`) and ``KanesMethod``
(:func:`bench_kane`), each timed from a cold SymPy cache and checked against the closed form.
:func:`derive_kane` is also what PyDy (``peers_pydy.py``) and other sections start from.
"""

from __future__ import annotations

import time
from dataclasses import dataclass
from typing import Any

import numpy as np

from benchmarks.measure import clear_sympy_cache, median_time, peer_failure, peer_skip
from benchmarks.pendulum import PARAMS, FloatArray, pendulum_state, rhs_error

LAGRANGE_MAX_N = 10  # LagrangesMethod above this is too slow for the bench budget
KANE_MAX_N = 20


@dataclass
class MechanicsPendulum:
    """Objects shared by the sympy.physics.mechanics peers."""

    n: int
    q: list[Any]
    u: list[Any]  # generalized speeds (``q'`` themselves for the Lagrange build)
    constants: list[Any]  # [m, l, g]
    frame: Any
    origin: Any
    particles: list[Any]
    loads: list[Any]
    points: list[Any]


def build_mechanics_pendulum(n: int, *, speeds: str = "u") -> MechanicsPendulum:
    """Frames, points, particles and gravity loads of the N-link pendulum.

    ``speeds="u"`` uses generalized speeds ``u_i`` (KanesMethod); ``speeds="qdot"``
    makes angular velocities ``q_i'`` (LagrangesMethod).
    """
    import sympy as sm
    import sympy.physics.mechanics as me

    q = list(me.dynamicsymbols(f"q0:{n}"))
    if speeds == "u":
        u = list(me.dynamicsymbols(f"u0:{n}"))
    elif speeds == "qdot":
        u = [qi.diff(me.dynamicsymbols._t) for qi in q]
    else:
        raise ValueError(speeds)
    m, ln, g = sm.symbols("m l g")
    frame = me.ReferenceFrame("N")
    origin = me.Point("O")
    origin.set_vel(frame, 0)
    prev = origin
    particles, loads, points = [], [], []
    for i in range(n):
        link = frame.orientnew(f"A{i}", "Axis", [q[i], frame.z])
        link.set_ang_vel(frame, u[i] * frame.z)
        # -l*A.y = l sin(q) N.x - l cos(q) N.y : angle from the downward vertical
        bob = prev.locatenew(f"P{i}", -ln * link.y)
        bob.v2pt_theory(prev, frame, link)
        particles.append(me.Particle(f"pa{i}", bob, m))
        loads.append((bob, -m * g * frame.y))
        points.append(bob)
        prev = bob
    return MechanicsPendulum(n, q, u, [m, ln, g], frame, origin, particles, loads, points)


def derive_kane(n: int) -> tuple[MechanicsPendulum, Any, dict[str, float]]:
    """Build the pendulum, run ``KanesMethod.kanes_equations`` and form the full M, F.

    Returns the system, the ``KanesMethod`` object and a timing breakdown (s).
    """
    import sympy.physics.mechanics as me

    t0 = time.perf_counter()
    sysm = build_mechanics_pendulum(n, speeds="u")
    kd = [qi.diff(me.dynamicsymbols._t) - ui for qi, ui in zip(sysm.q, sysm.u, strict=True)]
    km = me.KanesMethod(sysm.frame, q_ind=sysm.q, u_ind=sysm.u, kd_eqs=kd)
    t1 = time.perf_counter()
    km.kanes_equations(sysm.particles, sysm.loads)
    t2 = time.perf_counter()
    _ = km.mass_matrix_full
    _ = km.forcing_full
    t3 = time.perf_counter()
    return sysm, km, {"build_s": t1 - t0, "kanes_equations_s": t2 - t1, "full_mf_s": t3 - t2}


def derive_lagrange(n: int) -> tuple[MechanicsPendulum, Any, dict[str, float]]:
    """Build the Lagrangian, ``form_lagranges_equations``, ``mass_matrix_full``/``forcing_full``.

    Returns the system, the ``LagrangesMethod`` object and a timing breakdown (s).
    """
    import sympy.physics.mechanics as me

    t0 = time.perf_counter()
    sysm = build_mechanics_pendulum(n, speeds="qdot")
    m, _l, g = sysm.constants
    for pa, bob in zip(sysm.particles, sysm.points, strict=True):
        pa.potential_energy = m * g * bob.pos_from(sysm.origin).dot(sysm.frame.y)
    lag = me.Lagrangian(sysm.frame, *sysm.particles)
    lm = me.LagrangesMethod(lag, sysm.q, frame=sysm.frame)
    t1 = time.perf_counter()
    lm.form_lagranges_equations()
    t2 = time.perf_counter()
    _ = lm.mass_matrix_full
    _ = lm.forcing_full
    t3 = time.perf_counter()
    return (
        sysm,
        lm,
        {
            "build_s": t1 - t0,
            "form_lagranges_equations_s": t2 - t1,
            "full_mf_s": t3 - t2,
        },
    )


def _numeric_full_rhs(sysm: MechanicsPendulum, mm_full: Any, f_full: Any) -> FloatArray:
    """Evaluate ``solve(M_full, F_full)`` at the benchmark state (validation only)."""
    import sympy as sm

    n = sysm.n
    x = pendulum_state(n)
    subs = {sysm.q[i]: x[i] for i in range(n)}
    subs.update({sysm.u[i]: x[n + i] for i in range(n)})
    subs.update(dict(zip(sysm.constants, PARAMS, strict=True)))
    # speeds first: for the Lagrange build they are Derivative objects of q
    mm = np.array(sm.Matrix(mm_full).xreplace(subs).evalf(), dtype=float)
    ff = np.array(sm.Matrix(f_full).xreplace(subs).evalf(), dtype=float).ravel()
    sol: FloatArray = np.linalg.solve(mm, ff)
    return sol


def bench_lagrange(n: int, *, repeats: int = 3, budget_s: float = 10.0) -> dict[str, Any]:
    """LagrangesMethod derivation time (build + form_lagranges_equations + full M, F).

    Median over up to ``repeats`` cold-cache runs (fewer once ``budget_s`` is spent).
    ``N > LAGRANGE_MAX_N`` is skipped (``derive_s = None``).
    """
    if n > LAGRANGE_MAX_N:
        return peer_skip(
            f"N > {LAGRANGE_MAX_N}: LagrangesMethod too slow for the bench budget "
            f"(~12 s at N=10 and growing ~N^3)",
            derive_s=None,
        )
    try:
        breakdowns: list[dict[str, float]] = []
        holder: dict[str, Any] = {}

        def run() -> None:
            clear_sympy_cache()
            sysm, lm, bd = derive_lagrange(n)
            breakdowns.append(bd)
            holder["r"] = (sysm, lm)

        med, times = median_time(run, repeats, budget_s)
        sysm, lm = holder["r"]
        err = rhs_error(_numeric_full_rhs(sysm, lm.mass_matrix_full, lm.forcing_full), n)
        return {
            "ok": True,
            "derive_s": med,
            "samples_s": times,
            "breakdown_s": breakdowns[-1],
            "max_abs_err": err,
        }
    except Exception as exc:
        return peer_failure(exc, derive_s=None)


def bench_kane(
    n: int, *, repeats: int = 3, budget_s: float = 10.0, keep: dict[int, Any] | None = None
) -> dict[str, Any]:
    """KanesMethod derivation time (build + kanes_equations + full M, F).

    Median over up to ``repeats`` cold-cache runs. If ``keep`` is a dict, the last
    ``(MechanicsPendulum, KanesMethod)`` is stored in ``keep[n]`` for :func:`bench_pydy`.
    """
    if n > KANE_MAX_N:
        return peer_skip(f"N > {KANE_MAX_N}", derive_s=None)
    try:
        breakdowns: list[dict[str, float]] = []
        holder: dict[str, Any] = {}

        def run() -> None:
            clear_sympy_cache()
            sysm, km, bd = derive_kane(n)
            breakdowns.append(bd)
            holder["r"] = (sysm, km)

        med, times = median_time(run, repeats, budget_s)
        sysm, km = holder["r"]
        if keep is not None:
            keep[n] = holder["r"]
        err = rhs_error(_numeric_full_rhs(sysm, km.mass_matrix_full, km.forcing_full), n)
        return {
            "ok": True,
            "derive_s": med,
            "samples_s": times,
            "breakdown_s": breakdowns[-1],
            "max_abs_err": err,
        }
    except Exception as exc:
        return peer_failure(exc, derive_s=None)


def time_symbol() -> Any:
    import sympy.physics.mechanics as me

    return me.dynamicsymbols._t
