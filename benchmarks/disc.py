"""The rolling disc of Section 2.10 in ``make bench``: the peer side and the common state.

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

Every implementation is compared at one physical state through
:func:`quantities`: the rates ``psi', phi', theta', x_c', y_c'``, the accelerations
``psi'', phi'', theta''`` and, where the state has them, the contact point's
``x_c'', y_c''``. The contact point is ``x_c = x - R cos(phi) sin(psi)``,
``y_c = y + R cos(phi) cos(psi)``; its second derivatives are written out in
:func:`quantities`.

Functions return plain, JSON-ready dicts; the eomgen side and the report are in
``benchmarks/run.py``.
"""

from __future__ import annotations

import contextlib
import io
import math
import os
import shutil
import tempfile
import time
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np
import numpy.typing as npt

from benchmarks import measure
from benchmarks.ctiming import time_c_function
from benchmarks.peers_mechanics import time_symbol
from benchmarks.peers_reference import LU_SOLVE

FloatArray = npt.NDArray[np.float64]

# The benchmark state: a wobbling, non-steady motion (every acceleration is non-zero),
# on the scale of Table 2.1 case 2 (psi_dot 3.7, theta_dot 73 rad/s). sin(phi) > 0: the
# mass centre is above the plane.
STATE: dict[str, float] = {
    "psi": 0.3,
    "phi": 2.0,
    "theta": 0.7,
    "psi_dot": 3.0,
    "phi_dot": -1.5,
    "theta_dot": 40.0,
    "x_c": 0.1,
    "y_c": -0.2,
}
# standard deviations of the seeded noise of the batch, per entry of STATE
NOISE: dict[str, float] = {
    "psi": 0.3,
    "phi": 0.3,
    "theta": 0.3,
    "psi_dot": 1.0,
    "phi_dot": 1.0,
    "theta_dot": 10.0,
    "x_c": 0.1,
    "y_c": 0.1,
}
KANE_PARAMETERS = ("m", "R", "g")
KANE_STATE = ("psi", "phi", "theta", "x_c", "y_c", "u1", "u2", "u3", "u4", "u5")
REFERENCE_DIGITS = 30  # working precision of the Kane reference (kane_numeric)


# --------------------------------------------------------------------------- the physical state


def full_state(s: Mapping[str, Any], r: float) -> dict[str, Any]:
    """Every coordinate and rate of both descriptions at the state ``s`` (see STATE).

    ``s`` holds floats or equally shaped arrays. The mass centre follows from the
    contact point and the constraints: ``z = -R sin(phi)`` (2.265), ``x_dot, y_dot``
    from (2.266)-(2.267), ``z_dot = -R cos(phi) phi_dot``.
    """
    psi, phi, theta = s["psi"], s["phi"], s["theta"]
    psid, phid, thd = s["psi_dot"], s["phi_dot"], s["theta_dot"]
    c, sn, cp, sp = np.cos(phi), np.sin(phi), np.cos(psi), np.sin(psi)
    xd = r * (psid * cp * c - phid * sp * sn + thd * cp)
    yd = r * (psid * sp * c + phid * cp * sn + thd * sp)
    return {
        "x": s["x_c"] + r * c * sp,
        "y": s["y_c"] - r * c * cp,
        "z": -r * sn,
        "psi": psi,
        "phi": phi,
        "theta": theta,
        "x_dot": xd,
        "y_dot": yd,
        "z_dot": -r * c * phid,
        "psi_dot": psid,
        "phi_dot": phid,
        "theta_dot": thd,
        "x_c": s["x_c"],
        "y_c": s["y_c"],
        "u1": phid,
        "u2": psid * sn,
        "u3": thd + psid * c,
        # the contact point moves with d/dt(x - R cos(phi) sin(psi)), d/dt(y + R cos(phi) cos(psi))
        "u4": xd - r * (c * cp * psid - sn * sp * phid),
        "u5": yd - r * (c * sp * psid + sn * cp * phid),
    }


def state_vector(names: Sequence[str], s: Mapping[str, Any], r: float) -> FloatArray:
    """The state ``x`` in the order ``names`` (eomgen's STATE_NAMES or KANE_STATE)."""
    full = full_state(s, r)
    return np.stack([np.asarray(full[n], dtype=float) for n in names], axis=-1)


def batch_states(n: int, seed: int) -> dict[str, FloatArray]:
    """``n`` seeded states: STATE plus normal noise of the NOISE standard deviations."""
    rng = np.random.default_rng(seed)
    return {k: v + NOISE[k] * rng.standard_normal(n) for k, v in STATE.items()}


def quantities(names: Sequence[str], x: FloatArray, dxdt: FloatArray, r: float) -> dict[str, float]:
    """The quantities every description can be compared on, from a state and its derivative.

    ``names`` are the state's names: eomgen's (``..., psi_dot, ...``) or KANE_STATE.
    Kane's speeds give ``phi'' = u1'``, ``psi'' = (u2' - psi' phi' cos(phi)) / sin(phi)``,
    ``theta'' = u3' - psi'' cos(phi) + psi' phi' sin(phi)``, ``x_c'' = u4'``, ``y_c'' = u5'``.
    eomgen's contact point (``c = cos(phi), s = sin(phi)``, ``C = cos(psi), S = sin(psi)``):
    ``x_c'' = x'' + R (c S (phi'^2 + psi'^2) + s S phi'' + 2 s C phi' psi' - c C psi'')``,
    ``y_c'' = y'' - R (c C (phi'^2 + psi'^2) + s C phi'' - 2 s S phi' psi' + c S psi'')``.
    """
    val = dict(zip(names, (float(v) for v in x)))
    der = {f"d_{k}": float(v) for k, v in zip(names, dxdt)}
    c, sn = math.cos(val["phi"]), math.sin(val["phi"])
    cp, sp = math.cos(val["psi"]), math.sin(val["psi"])
    if "u1" in val:
        psid, phid = der["d_psi"], der["d_phi"]
        psidd = (der["d_u2"] - psid * phid * c) / sn
        return {
            "psi_dot": psid,
            "phi_dot": phid,
            "theta_dot": der["d_theta"],
            "x_c_dot": der["d_x_c"],
            "y_c_dot": der["d_y_c"],
            "psi_ddot": psidd,
            "phi_ddot": der["d_u1"],
            "theta_ddot": der["d_u3"] - psidd * c + psid * phid * sn,
            "x_c_ddot": der["d_u4"],
            "y_c_ddot": der["d_u5"],
        }
    psid, phid = der["d_psi"], der["d_phi"]
    psidd, phidd = der["d_psi_dot"], der["d_phi_dot"]
    out = {
        "psi_dot": psid,
        "phi_dot": phid,
        "theta_dot": der["d_theta"],
        "x_c_dot": der["d_x"] - r * (c * cp * psid - sn * sp * phid),
        "y_c_dot": der["d_y"] - r * (c * sp * psid + sn * cp * phid),
        "psi_ddot": psidd,
        "phi_ddot": phidd,
        "theta_ddot": der["d_theta_dot"],
    }
    if "d_x_dot" in der:  # the multiplier form carries the mass centre's speeds
        w2 = phid**2 + psid**2
        out["x_c_ddot"] = der["d_x_dot"] + r * (
            c * sp * w2 + sn * sp * phidd + 2 * sn * cp * phid * psid - c * cp * psidd
        )
        out["y_c_ddot"] = der["d_y_dot"] - r * (
            c * cp * w2 + sn * cp * phidd - 2 * sn * sp * phid * psid + c * sp * psidd
        )
    return out


def disagreement(got: Mapping[str, float], ref: Mapping[str, float]) -> float:
    """Largest absolute difference over the quantities both have (inf if they share none)."""
    common = sorted(set(got) & set(ref))
    if not common:
        return float("inf")
    return max(abs(got[k] - ref[k]) for k in common)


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


def back_to_back(
    runners: Mapping[str, Callable[[], dict[str, Any]]], passes: int
) -> dict[str, list[dict[str, Any]]]:
    """Run every C timing once per pass, one right after the other, the order reversing
    from pass to pass (as the pendulum's C block); returns each one's records in order."""
    names = list(runners)
    runs: dict[str, list[dict[str, Any]]] = {k: [] for k in names}
    for r in range(max(1, passes)):
        for k in names if r % 2 == 0 else names[::-1]:
            runs[k].append(runners[k]())
    return runs
