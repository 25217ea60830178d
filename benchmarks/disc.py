"""The rolling disc of Section 2.10 in ``make bench``: the peer side.

eomgen derives ``systems/rolling_disc.yaml`` (mass centre ``x, y, z`` with z down,
z-x-z Euler angles ``psi`` (yaw), ``phi`` (lean), ``theta`` (spin), the holonomic
contact (2.265) and the rolling constraints (2.266)-(2.267)). The peer is the
classic KanesMethod disc, written here:

* frames ``A = N.orientnew(psi about N.z)``, ``B = A.orientnew(phi about A.x)``,
  ``C = B.orientnew(theta about B.z)``, N.z pointing down as in the YAML;
* coordinates ``q = (psi, phi, theta, x_c, y_c)``, ``(x_c, y_c)`` the contact point
  on the plane, the mass centre ``G = P - R B.y`` (so ``z_G = -R sin(phi)``);
* speeds ``u1, u2, u3``, the disc's angular velocity in B (``u1 = phi'``,
  ``u2 = psi' sin(phi)``, ``u3 = theta' + psi' cos(phi)``), independent, and
  ``u4 = x_c'``, ``u5 = y_c'``, dependent through the rolling constraint
  ``v_G + omega x (R B.y) = 0`` (horizontal components);
* inertia ``m R^2/4, m R^2/4, m R^2/2`` about G in C, gravity ``m g N.z``.

From it: its derivation time and its ``M_full^-1 F_full`` in REFERENCE_DIGITS digits,
the reference every implementation is checked against (:func:`kane_numeric`); PyDy's
ODE function of it (:func:`bench_pydy_disc`); and a reference C printed from its M and F
(:func:`reference_c_source`, timed by :func:`time_reference_c`).

The common state and the quantities compared are in ``disc_state.py``. Functions return
plain, JSON-ready dicts; the eomgen side is in ``disc_section.py``, the report in
``report_sections.py``.
"""

from __future__ import annotations

import contextlib
import io
import os
import shutil
import tempfile
import time
from collections.abc import Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np

from benchmarks import measure
from benchmarks.ctiming import time_c_function
from benchmarks.disc_state import FloatArray
from benchmarks.peers_mechanics import time_symbol
from benchmarks.peers_reference import LU_SOLVE

KANE_PARAMETERS = ("m", "R", "g")
KANE_STATE = ("psi", "phi", "theta", "x_c", "y_c", "u1", "u2", "u3", "u4", "u5")
REFERENCE_DIGITS = 30  # working precision of the Kane reference (kane_numeric)


# --------------------------------------------------------------------------- KanesMethod


@dataclass
class KaneDisc:
    """The KanesMethod disc: the method object and the symbols of its numeric interface."""

    km: Any
    q: list[Any]
    u: list[Any]  # independent, then dependent speeds: the state order of PyDy
    constants: list[Any]  # m, R, g
    velocity_constraints: list[Any]

    def kinematics(self) -> Any:
        """``q'`` as functions of ``q, u`` (a column Matrix)."""
        import sympy as sm

        kdd = self.km.kindiffdict()
        return sm.Matrix([kdd[qi.diff(time_symbol())] for qi in self.q])


def derive_kane_disc() -> tuple[KaneDisc, dict[str, float]]:
    """Build the disc (module docstring), ``kanes_equations``, the full M and F.

    Returns the disc and a timing breakdown (s).
    """
    import sympy as sm
    import sympy.physics.mechanics as me

    t0 = time.perf_counter()
    t = me.dynamicsymbols._t
    q = list(me.dynamicsymbols("psi phi theta x_c y_c"))
    psi, phi, theta, xc, yc = q
    u = list(me.dynamicsymbols("u1:6"))
    m, r, g = sm.symbols("m R g")
    frame = me.ReferenceFrame("N")
    yaw = frame.orientnew("A", "Axis", [psi, frame.z])
    lean = yaw.orientnew("B", "Axis", [phi, yaw.x])
    disc = lean.orientnew("C", "Axis", [theta, lean.z])
    lean.set_ang_vel(frame, u[1] / sm.sin(phi) * yaw.z + u[0] * lean.x)
    disc.set_ang_vel(frame, u[0] * lean.x + u[1] * lean.y + u[2] * lean.z)
    origin = me.Point("O")
    origin.set_vel(frame, 0)
    contact = origin.locatenew("P", xc * frame.x + yc * frame.y)
    contact.set_vel(frame, u[3] * frame.x + u[4] * frame.y)
    centre = contact.locatenew("G", -r * lean.y)
    centre.set_vel(frame, contact.vel(frame) + lean.ang_vel_in(frame).cross(-r * lean.y))
    slip = centre.vel(frame) + disc.ang_vel_in(frame).cross(r * lean.y)
    vc = [slip.dot(frame.x), slip.dot(frame.y)]
    kd = [
        u[0] - phi.diff(t),
        u[1] - psi.diff(t) * sm.sin(phi),
        u[2] - theta.diff(t) - psi.diff(t) * sm.cos(phi),
        u[3] - xc.diff(t),
        u[4] - yc.diff(t),
    ]
    inertia = me.inertia(disc, m * r**2 / 4, m * r**2 / 4, m * r**2 / 2)
    body = me.RigidBody("disc", centre, disc, m, (inertia, centre))
    km = me.KanesMethod(
        frame, q_ind=q, u_ind=u[:3], u_dependent=u[3:], kd_eqs=kd, velocity_constraints=vc
    )
    t1 = time.perf_counter()
    km.kanes_equations([body], [(centre, m * g * frame.z)])
    t2 = time.perf_counter()
    _ = km.mass_matrix_full
    _ = km.forcing_full
    t3 = time.perf_counter()
    out = KaneDisc(km, q, [*u[:3], *u[3:]], [m, r, g], vc)
    return out, {"build_s": t1 - t0, "kanes_equations_s": t2 - t1, "full_mf_s": t3 - t2}


def kane_numeric(disc: KaneDisc, x: FloatArray, p: Sequence[float]) -> tuple[FloatArray, float]:
    """``M_full^-1 F_full`` by SymPy: substitution, ``evalf`` and an LU solve, all in
    REFERENCE_DIGITS digits, so that the reference adds no rounding of its own.

    Also returns the largest residual of the rolling constraint at ``x``, which must
    vanish for the state to be a rolling one.
    """
    import sympy as sm

    digits = REFERENCE_DIGITS
    values = [*(float(v) for v in x), *(float(v) for v in p)]
    subs = {s: sm.Float(v, digits) for s, v in zip([*disc.q, *disc.u, *disc.constants], values)}
    mm = sm.Matrix(disc.km.mass_matrix_full).xreplace(subs).evalf(digits)
    ff = sm.Matrix(disc.km.forcing_full).xreplace(subs).evalf(digits)
    sol = np.array([float(v) for v in mm.LUsolve(ff)], dtype=float)
    residual = max(
        abs(float(sm.sympify(e).xreplace(subs).evalf(digits))) for e in disc.velocity_constraints
    )
    return sol, residual


def bench_kane_disc(
    *, repeats: int = 3, budget_s: float = 10.0, keep: dict[str, Any] | None = None
) -> dict[str, Any]:
    """KanesMethod derivation time: median of up to ``repeats`` cold-SymPy-cache runs.

    The last :class:`KaneDisc` is stored in ``keep["disc"]`` if ``keep`` is given.
    """
    try:
        breakdowns: list[dict[str, float]] = []
        holder: dict[str, Any] = {}

        def run() -> None:
            measure.clear_sympy_cache()
            holder["disc"], bd = derive_kane_disc()
            breakdowns.append(bd)

        med, times = measure.median_time(run, repeats, budget_s)
        if keep is not None:
            keep["disc"] = holder["disc"]
        return {"ok": True, "derive_s": med, "samples_s": times, "breakdown_s": breakdowns[-1]}
    except Exception as exc:
        return measure.peer_failure(exc, derive_s=None)


# --------------------------------------------------------------------------- PyDy


def bench_pydy_disc(
    disc: KaneDisc,
    backend: str,
    x: FloatArray,
    p: Sequence[float],
    *,
    repeats: int = 3,
    ncalls: int = measure.PYDY_CALLS,
    budget_s: float = 10.0,
) -> tuple[dict[str, Any], FloatArray | None]:
    """PyDy ``generate_ode_function`` of the disc, as ``pydy.system.System`` would call it.

    The state is ``(q, u)`` with all five speeds; ``km.mass_matrix`` (5 x 5: the dynamic
    rows and the differentiated rolling constraints) and ``km.forcing``. Generation time
    (median of ``repeats``, 1 for cython) and µs per ``rhs(x, t, p)`` call from Python,
    exactly as ``peers_pydy.bench_pydy``. Returns the record and ``rhs(x)`` (None on failure).
    """
    out: dict[str, Any] = {"backend": backend}
    try:
        from pydy.codegen.ode_function_generators import generate_ode_function

        kin = disc.kinematics()
        tmp_root = tempfile.mkdtemp(prefix=f"disc_pydy_{backend}_")
        counter = [0]
        holder: dict[str, Any] = {}

        def gen() -> None:
            kwargs: dict[str, Any] = {
                "generator": backend,
                "mass_matrix": disc.km.mass_matrix,
                "coordinate_derivatives": kin,
                "constants_arg_type": "array",
            }
            if backend == "cython":
                counter[0] += 1
                kwargs["prefix"] = f"pydy_disc_{os.getpid()}_{counter[0]}"
                kwargs["tmp_dir"] = os.path.join(tmp_root, f"build{counter[0]}")
            with contextlib.redirect_stdout(io.StringIO()):
                holder["rhs"] = generate_ode_function(
                    disc.km.forcing, disc.q, disc.u, disc.constants, **kwargs
                )

        try:
            reps = 1 if backend == "cython" else repeats
            gen_s, gen_samples = measure.median_time(gen, reps, budget_s)
        finally:
            shutil.rmtree(tmp_root, ignore_errors=True)
        rhs = holder["rhs"]
        xc = np.ascontiguousarray(x, dtype=float)
        pa = np.array(p, dtype=float)
        dx = np.asarray(rhs(xc, 0.0, pa), dtype=float)
        call_us, ncalled, rounds = measure.time_python_calls(
            lambda: rhs(xc, 0.0, pa), ncalls, measure.PYDY_CALL_BUDGET_S
        )
        out.update(
            ok=True,
            gen_s=gen_s,
            gen_samples_s=gen_samples,
            call_us=call_us,
            call_round_medians_us=rounds,
            calls_timed=ncalled,
        )
        return out, dx
    except Exception as exc:
        out.update(measure.peer_failure(exc, gen_s=None, call_us=None))
        return out, None


# --------------------------------------------------------------------------- reference C


def reference_c_source(disc: KaneDisc, name: str = "disc_ref_rhs") -> tuple[str, dict[str, Any]]:
    """C of ``void <name>(double t, const double *x, const double *p, double *dxdt)``.

    Kane's ``km.mass_matrix`` (5 x 5), ``km.forcing`` and the kinematics ``q'(q, u)``
    through one ``sympy.cse`` and ``sympy.ccode``, then the dense LU of
    ``peers_reference.reference_c_source`` solves ``M u' = F``. Returns the source and its
    generation time and size (``ops`` = eomgen's count after CSE, ``count_ops``, as the peers
    count).
    """
    import sympy as sm

    t0 = time.perf_counter()
    n = len(disc.u)
    xs = sm.symbols(f"x_0:{2 * n}")
    ps = sm.symbols(f"p_0:{len(disc.constants)}")
    plain = dict(zip([*disc.q, *disc.u], xs))
    plain.update(dict(zip(disc.constants, ps)))
    mm = sm.Matrix(disc.km.mass_matrix).xreplace(plain)
    ff = sm.Matrix(disc.km.forcing).xreplace(plain)
    kin = disc.kinematics().xreplace(plain)
    replacements, reduced = sm.cse([*mm, *ff, *kin], symbols=sm.numbered_symbols("w"))
    t1 = time.perf_counter()
    upper = name.upper()
    lines = [f"#define {upper}_N {n}", "#include <math.h>", ""]
    lines.append(LU_SOLVE.format(name=name, N=f"{upper}_N"))
    lines.append(f"void {name}(double t, const double *x, const double *p, double *dxdt) {{")
    lines.append(f"    double M[{n * n}], F[{n}];")
    lines.append("    (void)t;")
    lines += [f"    const double {s} = x[{i}];" for i, s in enumerate(xs)]
    lines += [f"    const double {s} = p[{i}];" for i, s in enumerate(ps)]
    lines += [f"    const double {s} = {sm.ccode(e)};" for s, e in replacements]
    lines += [f"    M[{k}] = {sm.ccode(e)};" for k, e in enumerate(reduced[: n * n])]
    lines += [f"    F[{k}] = {sm.ccode(e)};" for k, e in enumerate(reduced[n * n : n * n + n])]
    lines += [f"    dxdt[{k}] = {sm.ccode(e)};" for k, e in enumerate(reduced[n * n + n :])]
    lines.append(f"    {name}_lu_solve(M, F);")
    lines.append(f"    for (int i = 0; i < {n}; ++i) dxdt[{n} + i] = F[i];")
    lines.append("}")
    t2 = time.perf_counter()
    ops = sum(measure.count_ops(e) for _, e in replacements) + sum(
        measure.count_ops(e) for e in reduced
    )
    info = {
        "cse_s": t1 - t0,
        "ccode_s": t2 - t1,
        "gen_s": t2 - t0,
        "n_cse_temps": len(replacements),
        "ops": ops,
    }
    return "\n".join(lines) + "\n", info


def time_reference_c(
    source: str, x: FloatArray, p: Sequence[float], target_seconds: float
) -> dict[str, Any]:
    """ns/call of :func:`reference_c_source`'s function in the ``ctiming`` harness."""
    try:
        timing = time_c_function(
            source,
            "disc_ref_rhs(t, x, p, dxdt);",
            len(x),
            list(x),
            list(p),
            target_seconds=target_seconds,
        )
        return {
            "ok": True,
            "ns_per_call": timing.ns_per_call,
            "dxdt0": timing.dxdt0,
            "c_timing": timing.to_dict(),
        }
    except Exception as exc:
        return measure.peer_failure(exc, ns_per_call=None)
