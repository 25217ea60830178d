"""Section L of ``make bench``: two multibody systems, eomgen against KanesMethod.

* the PUMA 560 in joint coordinates (``systems/serial_arm_6dof.yaml``, six revolute joints on
  a tree of frames), eomgen's default form;
* the four-bar linkage (``systems/four_bar_linkage.yaml``, a closed loop of two holonomic
  constraints), eomgen's multiplier and minimal forms.

eomgen's time is load + derive and ``generated_files`` (the C header and NumPy module with
their Jacobians, nothing written), one run each, as in section A; the rhs operation count is
``plan(eqs).operations()['rhs']``. KanesMethod derives the same model with the same symbolic
parameters (``kanes_equations`` and the full M, F, as ``peers_mechanics.derive_kane``),
SymPy's cache cleared before each. Each result is verified: the arm's emitted M and F against
Kane's at 4 seeded states and torques, the four-bar's minimal-form crank acceleration against
Kane's (the configuration and velocity constraints given to KanesMethod, as in its
documentation) at 4 seeded states on the loop.

The arm's C is timed too (``multibody_c.arm_c``): Kane's M and F printed as reference C by
the printer of section M's bicycle (``kane_c.reference_c``: one ``sympy.cse``, ``ccode``, a
dense LU), against eomgen's emitted header, both in the ``ctiming`` harness back to back
(``multibody_c.PASSES`` passes, the order reversing, the best of each), at one seeded state
and torques; their accelerations q̈ must agree. The issue's target: eomgen's C no slower
than the reference. Run alone::

    python benchmarks/run.py --only multibody
"""

from __future__ import annotations

import time
from collections.abc import Callable
from pathlib import Path
from typing import Any

import numpy as np
import sympy

from benchmarks import multibody_c
from benchmarks.measure import clear_sympy_cache

Json = dict[str, Any]
ROOT = Path(__file__).resolve().parents[1]
ARM = ROOT / "systems" / "serial_arm_6dof.yaml"
FOUR_BAR = ROOT / "systems" / "four_bar_linkage.yaml"
TARGET_S = 10.0  # the target for eomgen's derive + emit of each
HEAD = (
    "system",
    "form",
    "eomgen derive s",
    "eomgen emit s",
    "derive + emit s",
    "KanesMethod s",
    "(derive + emit) / Kane",
    "rhs ops",
    "max err",
)
# (d, a, alpha) of the standard DH table, with the file's parameter names for d and a
ARM_DH = (("0", "0", 1), ("0", "a2", 0), ("d3", "a3", -1), ("d4", "0", 1), ("0", "0", -1))
ARM_DH += (("0", "0", 0),)
ARM_CENTRES = (("0", "0", "0"), ("r2x", "r2y", "r2z"), ("r3x", "r3y", "r3z"), ("0", "r4y", "0"))
ARM_CENTRES += (("0", "0", "0"), ("0", "0", "r6z"))


def _symbol(name: str) -> sympy.Expr:
    return sympy.Integer(0) if name == "0" else sympy.Symbol(name)


def kane_arm() -> tuple[Any, list[Any]]:
    """KanesMethod for the arm, u = q̇, every parameter a symbol; and its arguments
    (q, u, tau, then the parameters by name)."""
    import sympy.physics.mechanics as me

    q, u = me.dynamicsymbols("q1:7"), me.dynamicsymbols("u1:7")
    tau = sympy.symbols("tau1:7")
    g = sympy.Symbol("g")
    inertial, base = me.ReferenceFrame("N"), me.Point("O")
    base.set_vel(inertial, 0)
    parent, origin = inertial, base
    bodies, loads = [], []
    for i, ((d, a, twist), centre) in enumerate(zip(ARM_DH, ARM_CENTRES)):
        k = i + 1
        turned = me.ReferenceFrame(f"J{k}")
        turned.orient_axis(parent, parent.z, q[i])
        turned.set_ang_vel(parent, u[i] * parent.z)
        link = me.ReferenceFrame(f"L{k}")
        link.orient_axis(turned, turned.x, twist * sympy.pi / 2)
        joint = origin.locatenew(f"P{k}", _symbol(d) * parent.z + _symbol(a) * turned.x)
        joint.v2pt_theory(origin, inertial, turned)
        mass_centre = joint.locatenew(f"G{k}", sum(_symbol(c) * e for c, e in zip(centre, link)))
        mass_centre.v2pt_theory(joint, inertial, link)
        names = "I1o I1 I1o" if k == 1 else f"I{k}x I{k}y I{k}z"  # link 1 turns about y1
        moments = sympy.symbols(names)
        mass = sympy.Symbol(f"m{k}")
        dyadic = me.inertia(link, *moments)
        bodies.append(me.RigidBody(f"B{k}", mass_centre, link, mass, (dyadic, mass_centre)))
        loads += [(mass_centre, -mass * g * inertial.z), (turned, tau[i] * parent.z)]
        if parent is not inertial:
            loads.append((parent, -tau[i] * parent.z))
        parent, origin = link, joint
    kd = [qi.diff(me.dynamicsymbols._t) - ui for qi, ui in zip(q, u)]
    km = me.KanesMethod(inertial, q_ind=q, u_ind=u, kd_eqs=kd)
    km.kanes_equations(bodies, loads)
    _ = km.mass_matrix_full
    _ = km.forcing_full
    return km, [q, u, tau]


def kane_four_bar() -> tuple[Any, list[Any]]:
    """KanesMethod for the four-bar: rods turned by q1, q1 + q2, q1 + q2 + q3, the loop
    closure as configuration constraints and its rate as velocity constraints, q1 and u1
    independent; and its arguments (q, u)."""
    import sympy.physics.mechanics as me

    q, u = me.dynamicsymbols("q1:4"), me.dynamicsymbols("u1:4")
    a, b, c, d, g = sympy.symbols("a b c d g")
    masses, lengths = sympy.symbols("m1 m2 m3"), (a, b, c)
    inertial, pivot = me.ReferenceFrame("N"), me.Point("O")
    pivot.set_vel(inertial, 0)
    parent, start = inertial, pivot
    bodies, loads = [], []
    for i in range(3):
        rod = me.ReferenceFrame(f"A{i + 1}")
        rod.orient_axis(parent, parent.z, q[i])
        rod.set_ang_vel(parent, u[i] * parent.z)
        centre = start.locatenew(f"G{i + 1}", lengths[i] / 2 * rod.x)
        centre.v2pt_theory(start, inertial, rod)
        end = start.locatenew(f"E{i + 1}", lengths[i] * rod.x)
        end.v2pt_theory(start, inertial, rod)
        moment = masses[i] * lengths[i] ** 2 / 12
        dyadic = me.inertia(rod, 0, moment, moment)
        bodies.append(me.RigidBody(f"R{i + 1}", centre, rod, masses[i], (dyadic, centre)))
        loads.append((centre, -masses[i] * g * inertial.y))
        parent, start = rod, end
    loop = start.pos_from(pivot) - d * inertial.x
    closure = [loop.dot(inertial.x), loop.dot(inertial.y)]
    rate = start.vel(inertial)
    kd = [qi.diff(me.dynamicsymbols._t) - ui for qi, ui in zip(q, u)]
    km = me.KanesMethod(
        inertial,
        q_ind=q[:1],
        u_ind=u[:1],
        kd_eqs=kd,
        q_dependent=q[1:],
        configuration_constraints=closure,
        u_dependent=u[1:],
        velocity_constraints=[rate.dot(inertial.x), rate.dot(inertial.y)],
    )
    km.kanes_equations(bodies, loads)
    _ = km.mass_matrix_full
    _ = km.forcing_full
    return km, [q, u]


def _timed_kane(build: Callable[[], tuple[Any, list[Any]]]) -> tuple[Any, list[Any], float]:
    clear_sympy_cache()
    start = time.perf_counter()
    km, args = build()
    return km, args, time.perf_counter() - start


def _module(path: str) -> Any:
    from eomgen.check.modules import load_module

    return load_module(path)


def _arm_error(km: Any, args: list[Any], module: Any) -> float:
    """Largest difference of the emitted M, F from Kane's, relative to each one's largest
    entry, at 4 seeded states and torques with the file's default parameters."""
    names = [str(s) for s in sorted(km.mass_matrix.free_symbols | km.forcing.free_symbols, key=str)]
    params = [sympy.Symbol(n) for n in names if n in module.PARAMETER_NAMES]
    f = sympy.lambdify([*args, params], (km.mass_matrix, km.forcing), cse=True)
    defaults = dict(zip(module.PARAMETER_NAMES, module.DEFAULT_PARAMETERS))
    values = [defaults[str(p)] for p in params]
    worst = 0.0
    rng = np.random.default_rng(560)
    for _ in range(4):
        x = np.concatenate([rng.uniform(-np.pi, np.pi, 6), rng.uniform(-2.0, 2.0, 6)])
        tau = rng.uniform(-20.0, 20.0, 6)
        m, fr = (np.asarray(v, dtype=float) for v in f(x[:6], x[6:], tau, values))
        for ours, theirs in (
            (module.mass_matrix(0.0, x, u=tau), m),
            (module.forcing(0.0, x, u=tau), fr.ravel()),
        ):
            worst = max(worst, float(np.abs(ours - theirs).max() / np.abs(theirs).max()))
    return worst


def _four_bar_error(km: Any, args: list[Any], module: Any) -> float:
    """Largest relative difference of the minimal form's crank acceleration from Kane's
    M⁻¹F at 4 seeded states on the loop (q2, q3 and their speeds completed by eomgen)."""
    import eomgen
    from eomgen.check.completion import complete_coordinates, complete_speeds

    model = eomgen.load(FOUR_BAR).model
    values = {p.symbol: p.default for p in model.parameters}
    by_name = {p.name: p.default for p in model.parameters}
    params = sorted(
        (km.mass_matrix.free_symbols | km.forcing.free_symbols) - {sympy.Symbol("t")}, key=str
    )
    params = [p for p in params if str(p) in by_name]
    q, u = args
    f = sympy.lambdify([q, u, params], (km.mass_matrix, km.forcing), cse=True)
    worst = 0.0
    rng = np.random.default_rng(4)
    for _ in range(4):
        q1, q1_dot = rng.uniform(-np.pi, np.pi), rng.uniform(-20.0, 20.0)
        qs = complete_coordinates(model, np.array([q1, 0.0, 0.0]), values, 0.0, None, "bench")
        point = {**values, model.t: 0.0, **{c.q: v for c, v in zip(model.coordinates, qs)}}
        qd = complete_speeds(model, point, np.array([q1_dot, 0.0, 0.0]), {0})
        m, fr = (np.asarray(v, dtype=float) for v in f(qs, qd, [by_name[str(p)] for p in params]))
        expected = float(np.linalg.solve(m, fr.ravel())[0])
        ours = float(module.rhs(0.0, np.concatenate([qs, qd[:1]]))[3])
        worst = max(worst, abs(ours - expected) / max(abs(expected), 1e-300))
    return worst


def _row(system: str, form: str, rec: Json, kane_s: float, err: float) -> Json:
    return {
        "ok": True,
        "system": system,
        "form": form,
        "derive_s": rec["derive_s"],
        "emit_s": rec["emit_s"],
        "kane_s": kane_s,
        "rhs_ops": rec["rhs_ops"],
        "ops": rec["ops"],
        "max_err": err,
    }


def section(
    derive_and_emit: Callable[..., Json],
    out_dir: Path,
    log: Callable[[str], None],
    quick: bool = False,
) -> Json:
    """Rows (arm, four-bar multipliers, four-bar minimal), or the failure of each system;
    the arm's row has its C timing under "c" (or that timing's failure)."""
    rows: Json = {}
    try:
        rec = derive_and_emit(ARM, {}, out_dir / "arm", 1)
        km, args, kane_s = _timed_kane(kane_arm)
        rows["arm"] = _row("serial_arm_6dof", "lagrange", rec, kane_s, 0.0)
        rows["arm"]["max_err"] = _arm_error(km, args, _module(rec["module"]))
        _log(log, rows["arm"])
        try:
            rows["arm"]["c"] = c = multibody_c.arm_c(km, args, rec, quick)
            log(
                f"  arm C: eomgen {c['eomgen_ns']:.0f} ns, Kane reference {c['reference_ns']:.0f}"
                f" ns (ratio {c['ratio']:.2f}, max rel err {c['max_rel_err']:.1e})"
            )
        except Exception as exc:  # the derivation's row stands; the C timing's failure too
            rows["arm"]["c"] = {"ok": False, "error": f"{type(exc).__name__}: {exc}"}
            log(f"  arm C FAILED {exc}")
    except Exception as exc:  # a failed system is reported, the other still runs
        rows["arm"] = {"ok": False, "error": f"{type(exc).__name__}: {exc}"}
        log(f"  arm FAILED {exc}")
    try:
        km, args, kane_s = _timed_kane(kane_four_bar)
        for form in ("multipliers", "minimal"):
            rec = derive_and_emit(FOUR_BAR, {}, out_dir / form, 1, form)
            err = _four_bar_error(km, args, _module(rec["module"])) if form == "minimal" else None
            rows[f"four_bar_{form}"] = _row("four_bar_linkage", form, rec, kane_s, err)
            _log(log, rows[f"four_bar_{form}"])
    except Exception as exc:
        rows["four_bar"] = {"ok": False, "error": f"{type(exc).__name__}: {exc}"}
        log(f"  four-bar FAILED {exc}")
    return rows


def _log(log: Callable[[str], None], r: Json) -> None:
    err = "–" if r["max_err"] is None else f"{r['max_err']:.1e}"
    log(
        f"  {r['system']} ({r['form']}): derive {r['derive_s']:.2f} s + emit {r['emit_s']:.2f} s,"
        f" KanesMethod {r['kane_s']:.2f} s, rhs ops {r['rhs_ops']} (err {err})"
    )


def report_rows(rows: Json, num: Callable[[Any, str], str]) -> list[list[str]]:
    out = []
    for key, r in rows.items():
        if not r.get("ok"):
            out.append([key, f"failed: {r.get('error')}", *["–"] * (len(HEAD) - 2)])
            continue
        total = r["derive_s"] + r["emit_s"]
        out.append(
            [
                f"`{r['system']}`",
                r["form"],
                num(r["derive_s"], ".2f"),
                num(r["emit_s"], ".2f"),
                num(total, ".2f") + ("" if total <= TARGET_S else " (over 10 s)"),
                num(r["kane_s"], ".2f"),
                num(total / r["kane_s"], ".2f"),
                str(r["rhs_ops"]),
                "–" if r["max_err"] is None else num(r["max_err"], ".1e"),
            ]
        )
    return out
