"""The Whipple bicycle of Meijaard, Papadopoulos, Ruina and Schwab (2007) written with
sympy.physics.mechanics' KanesMethod, the peer of section M (benchmarks/bicycle.py): the
model, its operating point and state space, its Linearizer, and a reference C printed from
its M and F."""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np
import sympy

Json = dict[str, Any]

NAMES = "w c lam g rR mR IRxx IRyy xB zB mB IBxx IByy IBzz IBxz xH zH mH IHxx IHyy IHzz IHxz"
NAMES += " rF mF IFxx IFyy"


@dataclass
class KaneBicycle:
    """KanesMethod of the Whipple bicycle after ``kanes_equations``: q and u in eomgen's order
    (x, y, ψ, φ, θ, δ, θR, θF; u = q̇), the parameters by name, the torques (T_φ, T_δ)."""

    km: Any
    q: list[Any]
    u: list[Any]
    parameters: dict[str, sympy.Symbol]
    torques: list[Any]


def kane_bicycle(solver: Any = "LU") -> KaneBicycle:
    """The Whipple bicycle with sympy.physics.mechanics, x forward, y right, z down.

    Yaw ψ about N.z, roll φ about the yaw frame's x (frame L), pitch θ about L.y (rear frame
    B, hub at P − rR L.z from the rear contact P = (x, y, 0)); the head frame is B turned by
    λ about y, its origin the steer axis' foot (w + c, 0, rR) from the hub; the fork turns by
    δ about the head's z, the front frame is the fork turned back by −λ, the front hub is at
    (−c, 0, −rF) in it. Front contact: hub + rF ĝ, ĝ = y_F × (z_N × y_F)/|y_F × z_N| (the
    steepest descent in the wheel plane). Configuration constraint: its height z_N · r = 0;
    velocity constraints: the material velocity of each wheel at its contact vanishes
    (rear: along the yaw frame's x and y; front: x, y and z_N, the last being the height's
    rate), with u_φ, u_δ, u_θR independent. Gravity m g z_N on every mass centre; T_φ on B
    about the roll axis, T_δ between B and the fork about the steer axis."""
    import sympy.physics.mechanics as me

    q = me.dynamicsymbols("x y psi phi theta delta thR thF")
    u = me.dynamicsymbols("u_x u_y u_psi u_phi u_theta u_delta u_thR u_thF")
    x, y, psi, phi, theta, delta, th_r, th_f = q
    p = {n: sympy.Symbol(n) for n in NAMES.split()}
    torques = me.dynamicsymbols("T_phi T_delta")
    n_frame = me.ReferenceFrame("N")
    yaw = n_frame.orientnew("A", "Axis", (psi, n_frame.z))
    lean = yaw.orientnew("L", "Axis", (phi, yaw.x))
    rear = lean.orientnew("B", "Axis", (theta, lean.y))
    wheel_r = rear.orientnew("R", "Axis", (th_r, rear.y))
    head = rear.orientnew("Hd", "Axis", (p["lam"], rear.y))
    fork = head.orientnew("Fk", "Axis", (delta, head.z))
    front = fork.orientnew("Fr", "Axis", (-p["lam"], fork.y))
    wheel_f = front.orientnew("Fw", "Axis", (th_f, front.y))
    for frame, parent, rate in (
        (yaw, n_frame, u[2] * n_frame.z),
        (lean, yaw, u[3] * yaw.x),
        (rear, lean, u[4] * lean.y),
        (wheel_r, rear, u[6] * rear.y),
        (head, rear, 0 * rear.y),
        (fork, head, u[5] * head.z),
        (front, fork, 0 * fork.y),
        (wheel_f, front, u[7] * front.y),
    ):
        frame.set_ang_vel(parent, rate)
    origin = me.Point("O")
    origin.set_vel(n_frame, 0)
    contact_r = origin.locatenew("P", x * n_frame.x + y * n_frame.y)
    contact_r.set_vel(n_frame, u[0] * n_frame.x + u[1] * n_frame.y)
    hub_r = contact_r.locatenew("hub_R", -p["rR"] * lean.z)
    hub_r.v2pt_theory(contact_r, n_frame, lean)
    centre_b = hub_r.locatenew("G_B", p["xB"] * rear.x + (p["zB"] + p["rR"]) * rear.z)
    foot = hub_r.locatenew("foot", (p["w"] + p["c"]) * rear.x + p["rR"] * rear.z)
    centre_h = foot.locatenew("G_H", (p["xH"] - p["w"] - p["c"]) * front.x + p["zH"] * front.z)
    hub_f = foot.locatenew("hub_F", -p["c"] * front.x - p["rF"] * front.z)
    for point, base, frame in ((centre_b, hub_r, rear), (foot, hub_r, rear)):
        point.v2pt_theory(base, n_frame, frame)
    for point in (centre_h, hub_f):
        point.v2pt_theory(foot, n_frame, front)
    descent = front.y.cross(n_frame.z.cross(front.y))
    to_ground = p["rF"] * descent / descent.magnitude()
    height = (hub_f.pos_from(origin) + to_ground).dot(n_frame.z)
    slip_r = hub_r.vel(n_frame) + wheel_r.ang_vel_in(n_frame).cross(p["rR"] * lean.z)
    slip_f = hub_f.vel(n_frame) + wheel_f.ang_vel_in(n_frame).cross(to_ground)
    bodies = []
    for name, centre, frame, mass, moments in (
        ("R", hub_r, wheel_r, "mR", ("IRxx", "IRyy", "IRxx", None)),
        ("B", centre_b, rear, "mB", ("IBxx", "IByy", "IBzz", "IBxz")),
        ("H", centre_h, front, "mH", ("IHxx", "IHyy", "IHzz", "IHxz")),
        ("F", hub_f, wheel_f, "mF", ("IFxx", "IFyy", "IFxx", None)),
    ):
        ixx, iyy, izz, ixz = (0 if m is None else p[m] for m in moments)
        dyadic = me.inertia(frame, ixx, iyy, izz, 0, 0, ixz)
        bodies.append(me.RigidBody(name, centre, frame, p[mass], (dyadic, centre)))
    loads: list[Any] = [(b.masscenter, b.mass * p["g"] * n_frame.z) for b in bodies]
    loads += [(rear, torques[0] * yaw.x - torques[1] * head.z), (front, torques[1] * head.z)]
    t = me.dynamicsymbols._t
    km = me.KanesMethod(
        n_frame,
        q_ind=[x, y, psi, phi, delta, th_r, th_f],
        u_ind=[u[3], u[5], u[6]],
        kd_eqs=[qi.diff(t) - ui for qi, ui in zip(q, u)],
        q_dependent=[theta],
        configuration_constraints=[height],
        u_dependent=[u[4], u[0], u[1], u[2], u[7]],
        velocity_constraints=[
            slip_f.dot(n_frame.z),
            slip_r.dot(yaw.x),
            slip_r.dot(yaw.y),
            slip_f.dot(yaw.x),
            slip_f.dot(yaw.y),
        ],
        constraint_solver=solver,
    )
    km.kanes_equations(bodies, loads)
    return KaneBicycle(km, list(q), list(u), p, list(torques))


def operating_point(k: KaneBicycle, values: dict[str, float], v: float) -> dict[Any, Any]:
    """Upright straight running at v: q = 0, u_x = v, u_θR = −v/rR, u_θF = −v/rF, the other
    speeds, every u̇ and the torques 0; q̇ = u; the parameters' numbers."""
    import sympy.physics.mechanics as me

    t = me.dynamicsymbols._t
    speeds = [v, 0.0, 0.0, 0.0, 0.0, 0.0, -v / values["rR"], -v / values["rF"]]
    point: dict[Any, Any] = {qi: 0.0 for qi in k.q}
    for qi, ui, s in zip(k.q, k.u, speeds):
        point[ui] = point[qi.diff(t)] = s
        point[ui.diff(t)] = 0.0
    point.update(dict.fromkeys(k.torques, 0.0))
    point.update({sym: values[name] for name, sym in k.parameters.items()})
    return point


def kane_state_space(
    linearizer: Any, k: KaneBicycle, values: dict[str, float], v: float
) -> tuple[np.ndarray, np.ndarray]:
    """Kane's A (10 × 10, state q_ind, u_ind) and B with columns (T_φ, T_δ) at speed v."""
    a, b = linearizer.linearize(op_point=operating_point(k, values, v), A_and_B=True)
    order = [list(linearizer.r).index(tq) for tq in k.torques]
    return np.array(a, dtype=float), np.array(b, dtype=float)[:, order]


def linearizer(k: KaneBicycle, method: str, values: dict[str, float]) -> Any:
    """KanesMethod's Linearizer; with method "numeric" the parameters' numbers are put into
    its equations (f_0 … f_a) before it forms any Jacobian or solve, with "symbolic" they
    stay symbols until the operating point."""
    from sympy.physics.mechanics import msubs

    lz = k.km.to_linearizer()
    if method == "numeric":
        numbers = {sym: values[name] for name, sym in k.parameters.items()}
        for name in ("f_0", "f_1", "f_2", "f_3", "f_4", "f_c", "f_v", "f_a"):
            setattr(lz, name, msubs(getattr(lz, name), numbers))
    return lz


def reference_c_source(k: KaneBicycle, name: str = "bicycle_ref_rhs") -> tuple[str, Json]:
    """C of ``void <name>(double t, const double *x, const double *p, const double *u,
    double *dxdt)``: x = (q, q̇) in eomgen's order (16), p in NAMES order, u = (T_φ, T_δ);
    Kane's 8 × 8 mass matrix and forcing (three dynamic rows, five constraint-rate rows)
    through one ``sympy.cse`` and ``sympy.ccode``, then the dense LU of peers_reference.py for u̇
    (``kane_c.reference_c``); dxdt = (u, u̇) in eomgen's order."""
    from benchmarks.kane_c import reference_c

    return reference_c(
        k.km.mass_matrix,
        k.km.forcing,
        k.q,
        k.u,
        k.torques,
        list(k.parameters.values()),
        name,
        kane_speeds=k.km.u,
    )
