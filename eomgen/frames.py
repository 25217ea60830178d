"""Frames, points and bodies on frames: velocities from the tree, never from a position.

Each frame F is given relative to its parent P by a rotation R_rel (P's axes → F's axes)
and an origin at the offset d in P's axes, or at a point. Walking from `world` outwards,

    R_F = R_P R_rel,                 ω_F = R_relᵀ ω_P + ω_rel   (ω in each frame's own axes)
    r_F = r_O + R_P d,               v_F = v_O + R_P (ω_P × d + ḋ)

with r_O, v_O the place the origin is given from (P's origin, or a point), ω_rel the
angular velocity of the relative rotation as for a sequence (2.166) and ḋ the rate of the
offset. Positions are in the inertial axes; a velocity is kept as a sum of parts in the
axes of the frames it comes from (R_P(…) is the part (…) in P's axes), and v·v is formed
with the direction cosines between those frames (eomgen.frame_vectors), which depend only
on the rotations between them. A point c fixed in Q moves with v = v_Q + R_Q (ω_Q × c + ċ),
and a body on F has T = ½ m v_G·v_G + ½ ωᵀ J ω (2.29) with ω = ω_F and J in F's axes.
"""

from __future__ import annotations

import difflib
from collections.abc import Mapping
from dataclasses import dataclass, field
from functools import cached_property

import numpy as np
import sympy

from eomgen.bodies import Kinematics, body_inertia, body_mass, constant, default_value, smooth
from eomgen.declarations import family_bound
from eomgen.errors import Location, SpecError
from eomgen.frame_vectors import Chain, Turn, VectorSum, merged, plus, product, square
from eomgen.kinematics import AXES, rodrigues, sequence_kinematics
from eomgen.spec.expressions import Scope, parse_expression
from eomgen.spec.limits import MAX_TREE_ELEMENTS
from eomgen.spec.schema import BodyDecl, FrameDecl, PlaceDecl, PointDecl, Source, Spec

UNIT_TOL = 1e-9  # |n| − 1 of an axis vector with the default parameters
INDEX = "i"  # the index of a family of frames, points or bodies


@dataclass(frozen=True)
class FrameMotion:
    """A frame's chain of turns from the inertial axes and its orientation R (its axes →
    inertial), ω in its own axes, its origin's position (inertial axes) and velocity."""

    name: str
    chain: Chain
    rotation: sympy.Matrix
    omega: sympy.Matrix
    origin: sympy.Matrix
    velocity: VectorSum
    spin: tuple[str, sympy.Expr, sympy.Matrix] | None = None  # axis, rate, ω of the parent


@dataclass(frozen=True)
class FrameBody:
    """A body on a frame: its mass, mass centre (inertial axes) and the parts of its T (2.29):
    v_G from the tree, ω (None for a particle) in axes that turn with `carrier` (ω in those
    axes; ω itself unless the spin is taken off) and J in them."""

    name: str
    mass: sympy.Expr
    position: sympy.Matrix
    velocity: VectorSum
    chains: Mapping[str, Chain] = field(repr=False)
    omega: sympy.Matrix | None = None
    carrier: sympy.Matrix | None = None
    inertia: sympy.Matrix | None = None

    @cached_property
    def kinetic_energy(self) -> sympy.Expr:
        """T = ½ m v_G·v_G + ½ ωᵀ J ω, kept as the tree gives it (not expanded)."""
        energy = self.mass / 2 * square(self.velocity, self.chains)
        if self.omega is not None and self.inertia is not None:
            energy += (self.omega.T * self.inertia * self.omega)[0, 0] / 2
        return energy


@dataclass(frozen=True)
class _Entry:
    """One frame or point of the tree, with the index it has in its family (None if single)."""

    decl: FrameDecl | PointDecl
    index: int | None


WORLD = FrameMotion("world", (), sympy.eye(3), sympy.zeros(3, 1), sympy.zeros(3, 1), {})
Place = tuple[sympy.Matrix, VectorSum]  # a point's position (inertial axes) and velocity


class Tree:
    """The frames and points of a spec, each resolved after what it hangs from, back to
    `world`, with cycles refused."""

    def __init__(self, spec: Spec, scope: Scope, sizes: Scope, kin: Kinematics) -> None:
        self.scope, self.sizes, self.kin = scope, sizes, kin
        self.frames = _table(spec.frames, "frame", sizes)
        self.points = _table(spec.points, "point", sizes)
        self.motions: dict[str, FrameMotion] = {"world": WORLD}
        self.places: dict[str, Place] = {}
        for kind, table in (("frame", self.frames), ("point", self.points)):
            for name in table:  # in file order: every parent and cycle is checked
                self._form(kind, name)

    def frame(self, ref: Source, index: int | None) -> FrameMotion:
        """The motion of the frame named by `ref` (inside a family with index `index`)."""
        return self.motions[self._resolve(ref, index, self.frames, "frame")]

    def point(self, ref: Source, index: int | None) -> Place:
        """The position and velocity (inertial axes) of the point named by `ref`."""
        return self.places[self._resolve(ref, index, self.points, "point")]

    def _form(self, kind: str, name: str) -> None:
        """Form the frame or point `name` after everything it hangs from, on a stack of its
        own: a chain declared child first would otherwise nest Python calls link by link, past
        Python's recursion limit. A cycle through parents, origins and frames is refused."""
        stack = [(kind, name)]
        waiting = {(kind, name)}
        needs: dict[tuple[str, str], list[tuple[str, str]]] = {}
        while stack:
            top = stack[-1]
            if top not in needs:
                needs[top] = self._needs(*top)
            missing = next((n for n in needs[top] if not self._formed(*n)), None)
            if missing is None:
                if top[0] == "frame":
                    self.motions[top[1]] = self._frame_motion(top[1], self.frames[top[1]])
                else:
                    self.places[top[1]] = self._point_place(self.points[top[1]])
                waiting.discard(stack.pop())
            elif missing in waiting:
                loop = [n for _, n in stack[stack.index(missing) :]]
                table = self.frames if missing[0] == "frame" else self.points
                raise SpecError(
                    table[missing[1]].decl.location,
                    f"the frames and points form a cycle: {' -> '.join([*loop, missing[1]])}",
                    "every frame must lead back to 'world' through its parents and origins",
                )
            else:
                stack.append(missing)
                waiting.add(missing)

    def _formed(self, kind: str, name: str) -> bool:
        """Whether the frame or point `name` has its motion or place already."""
        return name in (self.motions if kind == "frame" else self.places)

    def _needs(self, kind: str, name: str) -> list[tuple[str, str]]:
        """What a frame hangs from (its parent, and the point that is its origin) or a point
        (its frame), as (kind, name) pairs."""
        if kind == "point":
            point = self.points[name]
            assert isinstance(point.decl, PointDecl)
            return [("frame", self._resolve(point.decl.frame, point.index, self.frames, "frame"))]
        entry = self.frames[name]
        decl = entry.decl
        assert isinstance(decl, FrameDecl)
        result = [("frame", self._resolve(decl.parent, entry.index, self.frames, "frame"))]
        if decl.origin is not None and decl.origin.point is not None:
            origin = self._resolve(decl.origin.point, entry.index, self.points, "point")
            result.append(("point", origin))
        return result

    def _point_place(self, entry: _Entry) -> Place:
        """A point's position and velocity, from its frame's (already formed)."""
        decl = entry.decl
        assert isinstance(decl, PointDecl)
        return self._offset(self.frame(decl.frame, entry.index), decl.offset, entry.index)

    def place(self, host: FrameMotion, place: PlaceDecl | None, index: int | None) -> Place:
        """Position and velocity of a point, an offset in `host`'s axes, or host's origin."""
        if place is None:
            return host.origin, host.velocity
        if place.point is not None:
            return self.point(place.point, index)
        return self._offset(host, place.offset, index)

    def expressions(self, srcs: tuple[Source, ...], index: int | None) -> list[sympy.Expr]:
        """Smooth expressions, with the family index bound to its value."""
        scope = self.indexed(index, srcs[0].location if srcs else None)
        return [smooth(s, scope) for s in srcs]

    def indexed(self, index: int | None, where: Location | None) -> Scope:
        """The scope of an entry, with the family index `i` bound to `index`."""
        if index is None:
            return self.scope
        if INDEX in self.scope.names or INDEX in self.scope.families:
            raise SpecError(
                where,
                f"'{INDEX}' is the index of a family of frames, points or bodies, "
                "and is declared as another name too",
                f"rename the declaration called '{INDEX}'",
            )
        return Scope(
            {**self.scope.names, INDEX: sympy.Integer(index)},
            self.scope.families,
            self.scope.hints,
            self.scope.real_powers,
            self.scope.budget,
        )

    def _offset(self, host: FrameMotion, offset: tuple[Source, ...], index: int | None) -> Place:
        d = sympy.Matrix(self.expressions(offset, index))
        rate = sympy.Matrix([self.kin.time_derivative(e, s) for e, s in zip(d, offset)])
        return host.origin + host.rotation * d, plus(
            host.velocity, host.name, host.omega.cross(d) + rate
        )

    def _frame_motion(self, name: str, entry: _Entry) -> FrameMotion:
        decl = entry.decl
        assert isinstance(decl, FrameDecl)
        parent = self.frame(decl.parent, entry.index)
        origin, velocity = self.place(parent, decl.origin, entry.index)
        if decl.slide is not None and decl.slide_axis is not None:
            axis = self._axis(decl.slide_axis, entry.index, decl.location)
            (distance,) = self.expressions((decl.slide,), entry.index)
            rate = self.kin.time_derivative(distance, decl.slide)
            origin = origin + parent.rotation * axis * distance
            part = parent.omega.cross(axis) * distance + axis * rate
            velocity = plus(velocity, parent.name, part)
        if decl.rotation is None:
            return FrameMotion(name, parent.chain, parent.rotation, parent.omega, origin, velocity)
        rot = decl.rotation
        angles = self.expressions(rot.angles, entry.index)
        rates = [self.kin.time_derivative(a, s) for a, s in zip(angles, rot.angles)]
        if rot.axes is None:
            assert rot.vector is not None
            n = self._axis(rot.vector, entry.index, rot.location)
            relative, omega_rel = rodrigues(n, angles[0]), n * rates[0]
            turns: Chain = (Turn("", sympy.Integer(0), relative, name),)
        else:
            relative, omega_rel = sequence_kinematics(rot.axes, angles, rates)
            turns = tuple(Turn(axis, angle) for axis, angle in zip(rot.axes, angles))
        chain = merged((*parent.chain, *turns))
        omega = relative.T * parent.omega + omega_rel
        spin = (rot.axes, rates[0], parent.omega) if rot.axes in AXES else None
        return FrameMotion(name, chain, product(chain), omega, origin, velocity, spin)

    def _axis(
        self, axis: str | tuple[Source, ...], index: int | None, where: Location
    ) -> sympy.Matrix:
        """e_x, e_y, e_z, or a constant unit vector (checked with the default parameters)."""
        if isinstance(axis, str):
            return sympy.Matrix(AXES[axis])
        scope = self.indexed(index, where)
        fixed = "an axis is fixed in the parent frame's axes: use parameters only (a turning axis is another frame)"
        n = sympy.Matrix([constant(s, scope, self.kin, "an axis", fixed) for s in axis])
        norm = float(
            np.linalg.norm([default_value(e, s, self.kin, "an axis") for e, s in zip(n, axis)])
        )
        if abs(norm - 1) > UNIT_TOL:
            raise SpecError(
                axis[0].location,
                f"the axis is not a unit vector (its length is {norm:.6g} with the default "
                "parameters)",
                "divide by the length, e.g. [0, sin(b), cos(b)]",
            )
        return n

    def _resolve(self, ref: Source, index: int | None, table: dict[str, _Entry], what: str) -> str:
        """`name` or `name[k]` with k an integer expression of the index and the sizes."""
        text = ref.text.strip()
        base, bracket, rest = text.partition("[")
        name = base.strip()
        if bracket:
            scope = self.sizes
            if index is not None:
                scope = Scope({**self.sizes.names, INDEX: sympy.Integer(index)})
            k = parse_expression(rest[:-1], ref.location.shifted(len(base) + 1), scope)
            if not k.is_Integer:
                raise SpecError(
                    ref.location,
                    f"the index of '{text}' is not an integer",
                    f"an index is written with '{INDEX}' and integer parameters",
                )
            name = f"{name}[{int(k)}]"
        if name in table or (what == "frame" and name == "world"):
            return name
        family = [n for n in table if n.startswith(name + "[")]
        if family:
            hint = f"'{base}' is a family: name an element such as {family[0]}"
        else:
            known = [*table, "world"] if what == "frame" else list(table)
            close = difflib.get_close_matches(name, known[:1000], n=1)
            hint = f"did you mean '{close[0]}'?" if close else f"declare the {what} in '{what}s'"
        raise SpecError(ref.location, f"unknown {what} '{name}'", hint)


def _table(
    decls: tuple[FrameDecl, ...] | tuple[PointDecl, ...], what: str, sizes: Scope
) -> dict[str, _Entry]:
    """Every frame or point by its name, families expanded; a name given twice is refused."""
    table: dict[str, _Entry] = {}
    for decl in decls:
        for name, index in expand(decl.name, decl.family, sizes, f"{what}s", len(table)):
            if name in table:
                first = table[name].decl.location.brief()
                raise SpecError(
                    decl.location,
                    f"{what} '{name}' is declared twice",
                    f"it was first declared at {first}; each {what} needs a name of its own",
                )
            table[name] = _Entry(decl, index)
    return table


def expand(
    name: str, family: tuple[Source, Source] | None, sizes: Scope, kind: str, count: int
) -> list[tuple[str, int | None]]:
    """The names of a declaration: `name`, or `name[k]` for k in first..last. A family is
    refused if it is empty, or if with the `count` declared before it there would be more
    than MAX_TREE_ELEMENTS `kind` ("frames", "points" or "bodies")."""
    if family is None:
        return [(name, None)]
    first, last = (family_bound(s, sizes) for s in family)
    if last < first:
        raise SpecError(
            family[0].location,
            f"family '{name}' is empty ({first}..{last})",
            "the first index must not exceed the last",
        )
    if count + last - first + 1 > MAX_TREE_ELEMENTS:
        raise SpecError(
            family[1].location,
            f"family '{name}' has {last - first + 1} elements: with the others, more than "
            f"{MAX_TREE_ELEMENTS} {kind}",
            f"a system has at most {MAX_TREE_ELEMENTS} {kind}, every family element counted",
        )
    return [(f"{name}[{k}]", k) for k in range(first, last + 1)]


def _spun_off(host: FrameMotion, inertia: sympy.Matrix) -> sympy.Matrix:
    """ω for ½ ωᵀ J ω, in axes in which J is the same: if F spins about its axis k relative
    to P and J is symmetric about k (R_k J R_kᵀ = J), ωᵀ J ω = ω'ᵀ J ω' with ω' = R_k ω_F =
    ω_P + e_k ȧ, which does not depend on the spin angle (a disc's or wheel's spin)."""
    if host.spin is None:
        return host.omega
    axis, rate, parent_omega = host.spin
    k = "xyz".index(axis)
    i, j = (n for n in range(3) if n != k)
    off = (inertia[i, k], inertia[j, k], inertia[i, j])
    if any(e != 0 for e in off) or sympy.expand(inertia[i, i] - inertia[j, j]) != 0:
        return host.omega
    return parent_omega + sympy.Matrix(AXES[axis]) * rate


def bodies_on_frames(decls: list[BodyDecl], tree: Tree, kin: Kinematics) -> list[FrameBody]:
    """The bodies attached to frames, with the parts of T = ½ m v_G·v_G + ½ ωᵀ J ω (2.29)
    from the tree (T itself is formed when asked for)."""
    chains = {name: motion.chain for name, motion in tree.motions.items()}
    bodies = []
    declared: dict[str, BodyDecl] = {}
    for decl in decls:
        assert decl.frame is not None
        for name, index in expand(decl.name, decl.family, tree.sizes, "bodies", len(declared)):
            if name in declared:
                raise SpecError(
                    decl.location,
                    f"body '{name}' is declared twice",
                    f"it was first declared at {declared[name].location.brief()}; each body "
                    "needs a name of its own",
                )
            declared[name] = decl
            named = BodyDecl(name, decl.mass, (), decl.inertia, None, decl.location)
            scope = tree.indexed(index, decl.location)
            mass = body_mass(named, scope, kin)
            host = tree.frame(decl.frame, index)
            position, velocity = tree.place(host, decl.centre, index)
            omega = carrier = inertia = None
            if decl.inertia is not None:
                inertia = body_inertia(named, scope, kin)
                omega = _spun_off(host, inertia)
                carrier = host.omega if omega is host.omega or host.spin is None else host.spin[2]
            bodies.append(
                FrameBody(name, mass, position, velocity, chains, omega, carrier, inertia)
            )
    return bodies
