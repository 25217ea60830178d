"""The report's sections E to L: the rolling disc, the Hamiltonian and the joint-angle
pendulums, the six-joint arm and the four-bar, and the linearisations, each with how its
numbers were measured and compared. (Sections H, I, K and M are written by their own
modules' ``markdown``.)
"""

from __future__ import annotations

from benchmarks import disc, hamilton, joints, linear, multibody, multibody_c
from benchmarks.config import Json
from benchmarks.judging import lookup
from benchmarks.tables import num, table

DISC_HEAD = (
    "implementation",
    "M z = F",
    "derive s",
    "emit / code gen s",
    "rhs ops",
    "C ns/call",
    "C max err",
    "Python µs/call",
    "NumPy batched ns/state",
    "Python max err",
)


def disc_report(rec: Json | None, meta: Json) -> str:
    """Section E: the rolling disc's table and how its numbers were compared."""
    head = "## E. Rolling disc (Section 2.10), eomgen against KanesMethod\n"
    if not rec or not rec.get("ok"):
        return head + f"FAILED: {(rec or {}).get('error')}\n"
    rows: list[list[str]] = []
    for form, e in rec["eomgen"].items():
        label = f"eomgen `{form}` ({e.get('nx', '?')} states)"
        if not e.get("ok"):
            rows.append([label, "failed", *["–"] * (len(DISC_HEAD) - 2)])
            continue
        c = e.get("c") or {}
        rows.append(
            [
                label,
                f"{e['nz']} x {e['nz']}",
                num(e["derive_s"], ".4f"),
                num(e["emit_s"], ".3f"),
                str(e["rhs_ops"]),
                num(c.get("ns_per_call"), ".1f"),
                num(c.get("max_abs_err"), ".1e"),
                num(e["numpy"]["single_call_us"], ".1f"),
                num(e["numpy"]["batch_ns_per_state"], ".0f"),
                num(max(e["numpy_max_err"], e["numpy_batch_max_err"]), ".1e"),
            ]
        )
    ref = rec.get("reference_c") or {}
    rows.append(
        [
            "KanesMethod; reference C from its M, F (cse + ccode + LU)",
            f"{rec['kane_nz']} x {rec['kane_nz']}",
            num(lookup(rec, "kane", "derive_s"), ".3f"),
            num(ref.get("gen_s"), ".3f"),
            num(ref.get("ops"), "d"),
            num(ref.get("ns_per_call"), ".1f"),
            num(ref.get("max_abs_err"), ".1e"),
            "–",
            "–",
            "–",
        ]
    )
    for backend in ("lambdify", "cython"):
        p = rec.get(f"pydy_{backend}") or {}
        rows.append(
            [
                f"PyDy `generate_ode_function`, {backend}",
                f"{rec['kane_nz']} x {rec['kane_nz']}",
                "–",
                num(p.get("gen_s"), ".3f" if backend == "lambdify" else ".2f"),
                "–",
                "–",
                "–",
                num(p.get("call_us"), ".1f"),
                "–",
                num(p.get("max_abs_err"), ".1e"),
            ]
        )
    s = rec["state"]
    compared = sorted(
        {q for e in rec["eomgen"].values() for q in e.get("compared", ())}
        | set(rec.get("reference_quantities", {}))
    )
    text = (
        "`systems/rolling_disc.yaml` in each form `eomgen.derive.forms.applicable_forms` gives, "
        "and the classic KanesMethod disc written in `benchmarks/disc.py` (yaw, lean, spin "
        "and the contact point as coordinates, the body rates of the disc as independent "
        "speeds, the contact point's velocity as dependent speeds through the rolling "
        "constraint), from which PyDy generates its rhs and the reference C is printed "
        "(Kane's 5 x 5 M and F with the kinematics, one `sympy.cse`). Columns are measured "
        "as in sections A and D; KanesMethod is the median of up to 3 cold-cache runs; the "
        f"C implementations are timed back to back in {meta['c_rounds']} pass(es), best "
        "pass reported. The state is the non-steady rolling motion "
        f"psi = {s['psi']}, phi = {s['phi']}, theta = {s['theta']}, "
        f"psi_dot = {s['psi_dot']}, phi_dot = {s['phi_dot']}, theta_dot = {s['theta_dot']} "
        f"rad(/s), contact point ({s['x_c']}, {s['y_c']}) m, with the file's m, R, g; the "
        "mass centre's z and speeds follow from the constraints (2.265)-(2.267) "
        f"(Kane's rolling-constraint residual there: {num(rec['constraint_residual'], '.1e')}). "
        "*M z = F* is the linear system each rhs call solves (eomgen's headers write out a "
        "sparse LDLᵀ of it for its structural non-zeros; the reference C uses a dense LU). "
        "*max err* is the largest absolute difference from Kane's M_full, F_full evaluated and "
        f"solved by SymPy in {disc.REFERENCE_DIGITS} digits at the same state, over the "
        "quantities both sides have: "
        f"{', '.join(compared)} (the minimal form has no contact-point accelerations); "
        "*Python max err* adds 8 rows of the NumPy batch (seeded noise on every entry of "
        "the state, each row again a rolling state).\n"
    )
    return head + "\n" + text + "\n" + table(DISC_HEAD, rows, left=(0,)) + "\n"


def hamilton_report(rows: Json) -> str:
    """Section F: the Hamiltonian form of the pendulum beside its Euler-Lagrange form."""
    return (
        "## F. N-link pendulum, Hamiltonian form (2.127)-(2.132) against Euler-Lagrange\n\n"
        "Both forms of `systems/n_link_pendulum.yaml`, derived and emitted as in section A, "
        "their C timed back to back (best of the passes) at one physical state: (q, q̇) for "
        "Euler-Lagrange, (q, p = M q̇) for Hamilton. The Hamiltonian rhs is checked against q̇ "
        "and ṗ = Ṁ q̇ + M q̈, with q̈ from the independent closed form and Ṁ q̇ by a central "
        "difference (relative errors; the difference limits them to about 1e-10). The "
        "Hamiltonian code solves M q̇ = p - b and then evaluates ṗ = ∂L/∂q at that q̇: it has "
        "no symbolic inverse of M either. The constrained Hamiltonian form (2.136) of the "
        "rolling disc is timed in section E, beside the disc's other forms.\n\n"
        + table(hamilton.HEAD, hamilton.report_rows(rows, num))
        + "\n"
    )


def joints_report(rows: Json) -> str:
    """Section J: the joint-angle pendulum on frames beside the absolute-angle one."""
    return (
        "## J. N-link pendulum in joint angles, written with frames and joints\n\n"
        "`systems/n_link_pendulum_joints.yaml` (a family of revolute joints, velocities from "
        "the tree of frames) against `systems/n_link_pendulum.yaml` (absolute angles), each "
        "derived and emitted as in section A, the best of five runs with SymPy's cache "
        "cleared before each, the two files taking turns (so that both see the same "
        "machine). *joints max err* is the joint-angle "
        "NumPy rhs, mapped to absolute angles θ_i = a_1 + ... + a_i, against the independent "
        "closed form at 4 seeded states.\n\n"
        + table(joints.HEAD, joints.report_rows(rows, num))
        + "\n"
    )


def multibody_report(rows: Json) -> str:
    """Section L: the six-joint arm and the four-bar against KanesMethod's derivation, and
    the arm's C against the reference C printed from Kane's M and F."""
    c_line = multibody_c.c_line(rows)
    return (
        "## L. Multibody: the six-joint arm and the four-bar, eomgen against KanesMethod\n\n"
        "`systems/serial_arm_6dof.yaml` (the PUMA 560 on a tree of frames, default form) and "
        "`systems/four_bar_linkage.yaml` (multiplier and minimal forms): eomgen's load + derive "
        "and emit (`generated_files`, C and NumPy with their Jacobians), one run each, against "
        "KanesMethod deriving the same model with the same symbolic parameters "
        "(`kanes_equations` and the full M, F; the four-bar with its loop as configuration and "
        "velocity constraints), SymPy's cache cleared before each. *max err* is the arm's "
        "emitted M and F against Kane's at 4 seeded states (relative to the largest entry), "
        "and the minimal form's crank acceleration against Kane's at 4 states on the loop. "
        f"Target: derive + emit under {multibody.TARGET_S:g} s for each; and the arm's emitted "
        "C rhs no slower than a reference C printed from Kane's M and F as section M's for "
        "the bicycle (`benchmarks/multibody_c.py`), the two timed back to back.\n\n"
        + table(multibody.HEAD, multibody.report_rows(rows, num), left=(0, 1))
        + "\n"
        + (f"\n{c_line}" if c_line else "")
    )


def linear_report(rec: Json) -> str:
    """Section G: linearisation of the pendulum at rest against sympy.physics.mechanics."""
    head = "## G. Linearisation, eomgen against KanesMethod.linearize\n\n"
    if not rec.get("ok"):
        return head + f"FAILED: {rec.get('error')}\n"
    return (
        head
        + "`benchmarks/linear.py`: eomgen's `eomgen.linear.linearize` of the Euler-Lagrange form "
        "(the first call differentiates and compiles the sparse Jacobians; *again* is a second "
        "operating point) against `KanesMethod.linearize(A_and_B=True)` at the operating point "
        "plus substitution of the constants, wall time. The modal frequencies of both must agree "
        "to 1e-9 relative.\n\n"
        + linear.table(rec["rows"])
        + "\n\nThe rolling disc running straight and upright (Section 2.10.6): eomgen's minimal "
        "form against section E's KanesMethod disc and its Linearizer at the same steady motion "
        "(every time derivative zero). The coordinates differ (the file has the mass centre, "
        "Kane the contact point), so the non-zero eigenvalues are compared: ±λ real below "
        "sqrt(g/(3R)) = 11.44 rad/s, ±iλ above it (2.300).\n\n"
        + linear.disc_table(rec["disc"])
        + "\n"
    )
