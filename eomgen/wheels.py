"""Wheels rolling without slipping on the ground plane z = 0: the constraints of a thin disc.

A wheel of radius R has its centre C at the origin of its frame F and its axle along F's unit
axis e_k, so the axle is a = R_F e_k in the inertial axes. With n the ground's unit normal
pointing into the ground (±e_z), the contact point P is the point of the rim furthest along n:

    P = C + R (n − (n·a) a) / s,        s = |n × a| = √(1 − (n·a)²)

(the rim's points are C + R u with u ⊥ a, |u| = 1, and n·u is largest for u along the part
of n normal to a). The wheel touches the ground (holonomic, as (2.265) of the rolling disc),

    h = n·C + R s = 0,

and the material point of the wheel at P does not slide (nonholonomic, as (2.266)–(2.267)):

    v_P = v_C + ω × (P − C),        (v_P)_x = 0,  (v_P)_y = 0.

Its normal component is ḣ (the rim point lowest along n moves as the lowest point does), so h
and the two rows are independent and together stop P. v_P is formed in the axes of the
wheel's heading (its first turn, if that is a yaw about z) with the direction cosines between
frames (eomgen.frame_vectors), then turned by the yaw into the inertial axes: the rows stay
short where a product of every rotation of the tree would not. Each constraint's multiplier is a
component of the ground's force f on the wheel: its virtual power f·v_P is −λ·(A q̇) with the
rows A = ∂v_P/∂q̇, so f_x = −λ_x, f_y = −λ_y and f·n = −λ_h.

s is a square root; where s² is a perfect square w² of the coordinates (the disc's
sin²φ, a rear wheel's cos²φ after sin² + cos² = 1), s = w, with the sign w has at a generic
state (angles in (0.2, 0.9) rad), so that the emitted code has no root. A wheel whose centre
the coordinates already hold at its height (h ≡ 0, e.g. coordinates of its contact point)
gets no height constraint, and so no normal-force output.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np
import sympy

from eomgen.bodies import Kinematics, constant, default_value, positive_constant
from eomgen.constraints import DerivedConstraint
from eomgen.derive.engine import pythagoras, to_engine, to_sympy
from eomgen.derive.trig import reduce_in, trig_reduce
from eomgen.errors import SpecError
from eomgen.frame_vectors import Chain, cosines, product
from eomgen.frames import FrameMotion, Tree
from eomgen.kinematics import AXES, rotation
from eomgen.spec.expressions import Scope
from eomgen.spec.schema import Source, WheelDecl

IDENTITY_TOL = 1e-12  # |h| relative to the wheel's size at which h ≡ 0 (generic states)
SAMPLES = 3


@dataclass(frozen=True)
class WheelContact:
    """A wheel's constraints, and its contact-force outputs (inertial axes) by name."""

    constraints: tuple[DerivedConstraint, ...]
    outputs: dict[str, sympy.Expr]


def wheel_contacts(
    wheels: Sequence[WheelDecl],
    tree: Tree,
    gravity: Sequence[Source],
    scope: Scope,
    kin: Kinematics,
) -> list[WheelContact]:
    """The rolling contacts of the file's wheels, in file order."""
    return [_contact(w, tree, _down(w, gravity, scope, kin), scope, kin) for w in wheels]


def _down(wheel: WheelDecl, gravity: Sequence[Source], scope: Scope, kin: Kinematics) -> int:
    """+1 if the ground's normal into the ground is +e_z, −1 if it is −e_z."""
    if wheel.down is not None:
        return 1 if wheel.down == "+z" else -1
    g_z = (
        default_value(constant(gravity[2], scope, kin, "gravity"), gravity[2], kin, "gravity")
        if gravity
        else 0.0
    )
    if g_z == 0.0:
        raise SpecError(
            wheel.location,
            f"wheel '{wheel.name}' cannot tell which side of the ground z = 0 is down",
            "give gravity along z, or 'down: z' (or -z) in the wheel",
        )
    return 1 if g_z > 0 else -1


def _contact(
    wheel: WheelDecl, tree: Tree, down: int, scope: Scope, kin: Kinematics
) -> WheelContact:
    host = tree.frame(wheel.frame, None)
    radius = positive_constant(wheel.radius, scope, kin, "radius", f"wheel '{wheel.name}'")
    hub, hub_omega = _hub(host, wheel.axle)
    heading = hub[:1] if hub and hub[0].matrix is None and hub[0].axis == "z" else ()
    to_heading = cosines(heading, hub)  # hub axes → heading axes, free of the yaw
    k = "xyz".index(wheel.axle)
    normal = to_heading.T * sympy.Matrix([0, 0, down])  # n in the hub's axes; the axle is e_k
    axle = sympy.Matrix(AXES[wheel.axle])
    root = _root(sum((normal[j] ** 2 for j in range(3) if j != k), sympy.Integer(0)), kin)
    offset = (normal - normal[k] * axle) * radius / root  # P − C in the hub's axes
    chains = {frame: motion.chain for frame, motion in tree.motions.items()}
    centre = sum(
        (cosines(heading, chains[f]) * part for f, part in host.velocity.items()),
        sympy.zeros(3, 1),
    )
    slip = centre + to_heading * hub_omega.cross(offset)  # v_P in the heading's axes
    slip = (product(heading) * slip).applyfunc(lambda e: _shorter(e, kin.speeds))
    height = down * host.origin[2] + radius * root
    name = wheel.name
    derived = []
    outputs: dict[str, sympy.Expr] = {}
    for axis, component in (("x", 0), ("y", 1)):
        derived.append(
            DerivedConstraint(
                f"{name}_roll_{axis}", "nonholonomic", slip[component], wheel.location
            )
        )
        outputs[f"{name}_force_{axis}"] = -sympy.Symbol(f"lambda_{name}_roll_{axis}")
    if not _vanishes(height, radius, kin):
        derived.insert(0, DerivedConstraint(f"{name}_contact", "holonomic", height, wheel.location))
        outputs[f"{name}_force_z"] = -down * sympy.Symbol(f"lambda_{name}_contact")
    return WheelContact(tuple(derived), outputs)


def _hub(host: FrameMotion, axle: str) -> tuple[Chain, sympy.Matrix]:
    """The chain of turns (hub axes → inertial) and ω (hub axes) of the wheel without its
    spin: a last turn R_k(a) of the wheel's frame about its axle leaves the axle, the
    contact point and the rim's velocity there unchanged, so they are formed in the axes
    before it, free of the spin angle: R_hub = R_F R_k(a)ᵀ and ω in the hub's axes is
    R_k(a) ω_F, reduced with sin² + cos² = 1 over the single angles (for a spin about the
    parent, ω_P + e_k ȧ)."""
    last = host.chain[-1] if host.chain else None
    if last is None or last.matrix is not None or last.axis != axle:
        return host.chain, host.omega
    turned = rotation(axle, last.angle) * host.omega  # a merged angle such as θ + θ_R is
    omega = turned.applyfunc(lambda e: trig_reduce(sympy.expand_trig(e)))  # split to cancel
    return host.chain[:-1], omega


def _shorter(expr: sympy.Expr, speeds: Sequence[sympy.Symbol]) -> sympy.Expr:
    """expr with sin² + cos² = 1 applied to each speed's coefficient, if that shortens it (a
    disc's rows become the seed's (2.266)–(2.267); with a root in them it can lengthen)."""
    reduced = reduce_in(expr, speeds)
    return reduced if sympy.count_ops(reduced) <= sympy.count_ops(expr) else expr


def _root(square: sympy.Expr, kin: Kinematics) -> sympy.Expr:
    """√square, as an expression w without a root where square = c·w² (c > 0 a constant)
    after sin² + cos² = 1 in each factor; w takes the sign it has at a generic state."""
    constant_part, factors = sympy.factor_list(sympy.factor(square))
    root: sympy.Expr = sympy.sqrt(constant_part)
    for base, power in factors:
        reduced = to_sympy(pythagoras(to_engine(base)))
        if reduced.is_number:
            root *= sympy.sqrt(reduced**power)
        elif power % 2 == 0:
            root *= base ** (power // 2)
        else:
            return sympy.sqrt(square)
    if not (constant_part.is_number and constant_part > 0):
        return sympy.sqrt(square)
    return root if _at_generic(root, kin, 0) > 0 else -root


def _at_generic(expr: sympy.Expr, kin: Kinematics, seed: int) -> float:
    """expr at a generic state: coordinates and t in (0.2, 0.9), the default parameters."""
    rng = np.random.default_rng(seed)
    values = {s: rng.uniform(0.2, 0.9) for s in (*kin.coordinates, kin.t)}
    values.update(kin.defaults)
    return float(expr.xreplace(values).evalf())


def _vanishes(height: sympy.Expr, radius: sympy.Expr, kin: Kinematics) -> bool:
    """Whether h ≡ 0: zero at generic states, to rounding of the wheel's size."""
    size = float(radius.subs(kin.defaults))
    return all(abs(_at_generic(height, kin, k)) <= IDENTITY_TOL * size for k in range(SAMPLES))
