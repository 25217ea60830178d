"""The `frames`, `joints` and `points` sections: a tree of frames, each given relative to its
parent, as located sources. Names, parents and cycles are resolved by eomgen.frames, once
the sizes of families are known."""

from __future__ import annotations

import re

from eomgen.errors import Location, SpecError
from eomgen.names import short
from eomgen.spec.places import declared_name, place, read_vector, reference, rotation_axes
from eomgen.spec.readers import as_mapping, as_scalar, check_keys, source
from eomgen.spec.schema import FrameDecl, PointDecl, RotationDecl, Source, WheelDecl
from eomgen.spec.yamlnodes import Node, Scalar, Sequence

JOINT_KINDS = ("revolute", "prismatic", "spherical", "free")
AXIS_HINT = "an axis is x, y or z, or a unit vector of 3 expressions such as [0, sin(b), cos(b)]"


def read_frames(frames: Node | None, joints: Node | None) -> tuple[FrameDecl, ...]:
    """The frames of `frames` and those the shorthand `joints` spell out, in file order."""
    result: list[FrameDecl] = []
    if frames is not None:
        for key_node, value in _entries(frames, "frames"):
            result.append(_frame(key_node, value))
    if joints is not None:
        for key_node, value in _entries(joints, "joints"):
            result.append(_joint(key_node, value))
    return tuple(result)


def read_points(node: Node | None) -> tuple[PointDecl, ...]:
    """Points fixed in a frame: `name: {frame: F, offset: [a, b, c]}` in F's axes."""
    if node is None:
        return ()
    result = []
    for key_node, value in _entries(node, "points"):
        name, family = declared_name(key_node)
        where = f"points.{name}"
        pm = as_mapping(value, f"'{where}'")
        check_keys(pm, {"frame": True, "offset": True}, f"point '{name}'")
        result.append(
            PointDecl(
                name,
                family,
                reference(pm.get("frame"), f"{where}.frame"),
                read_vector(pm.get("offset"), f"{where}.offset"),
                key_node.location,
            )
        )
    return tuple(result)


def read_wheels(node: Node | None) -> tuple[WheelDecl, ...]:
    """Wheels rolling on the ground: `name: {frame: F, axle: y, radius: R}` (and `down`)."""
    if node is None:
        return ()
    result = []
    for key_node, value in _entries(node, "wheels"):
        name, family = declared_name(key_node)
        if family is not None:
            raise SpecError(
                key_node.text_location,
                f"wheel '{key_node.text.strip()}' cannot be a family",
                "declare each wheel by its own name",
            )
        where = f"wheels.{name}"
        wm = as_mapping(value, f"'{where}'")
        allowed = {"frame": True, "axle": True, "radius": True, "down": False}
        check_keys(wm, allowed, f"wheel '{name}'")
        axle_node = wm.get("axle")
        if isinstance(axle_node, Sequence):  # a vector: refused like any other non-axis
            axle_where, axle_text = axle_node.location, ""
        else:
            axle_scalar = as_scalar(axle_node, f"{where}.axle")
            axle_where, axle_text = axle_scalar.text_location, axle_scalar.text.strip()
        if axle_text not in ("x", "y", "z"):
            shown = f": '{short(axle_text)}'" if axle_text else ""
            raise SpecError(
                axle_where,
                f"the axle of wheel '{name}' is not a unit axis of its frame{shown}",
                "give x, y or z: turn the wheel's frame so that one of its axes is the axle",
            )
        down = None
        if wm.get("down") is not None:
            side = as_scalar(wm.get("down"), f"{where}.down")
            down = {"z": "+z", "+z": "+z", "-z": "-z"}.get(side.text.strip())
            if down is None:
                raise SpecError(
                    side.text_location,
                    f"'down' of wheel '{name}' must be z or -z, got '{short(side.text)}'",
                    "the ground is the plane z = 0; down is its normal into the ground",
                )
        result.append(
            WheelDecl(
                name,
                reference(wm.get("frame"), f"{where}.frame"),
                axle_text,
                source(wm.get("radius"), f"{where}.radius"),
                down,
                key_node.location,
            )
        )
    return tuple(result)


def _entries(node: Node, section: str) -> list[tuple[Scalar, Node]]:
    mapping = as_mapping(node, f"'{section}'")
    if not mapping.entries:
        raise SpecError(mapping.location, f"'{section}' is empty", "remove it, or list an entry")
    return list(mapping.entries.values())


def _frame(key_node: Scalar, value: Node) -> FrameDecl:
    name, family = _frame_name(key_node)
    where = f"frames.{name}"
    fm = as_mapping(value, f"'{where}'")
    check_keys(fm, {"parent": True, "rotation": False, "origin": False}, f"frame '{name}'")
    rotation = None
    if fm.get("rotation") is not None:
        rotation = _rotation(fm.get("rotation"), f"{where}.rotation")
    return FrameDecl(
        name,
        family,
        reference(fm.get("parent"), f"{where}.parent"),
        rotation,
        place(fm.get("origin"), f"{where}.origin"),
        key_node.location,
    )


def _joint(key_node: Scalar, value: Node) -> FrameDecl:
    """A shorthand for a frame: revolute (axis, angle), prismatic (axis, distance), spherical
    (sequence, angles) or free (sequence, angles and an origin of 3 expressions)."""
    name, family = _frame_name(key_node)
    where = f"joints.{name}"
    jm = as_mapping(value, f"'{where}'")
    kinds = [k for k in JOINT_KINDS if k in jm.entries]
    if len(kinds) != 1:
        raise SpecError(
            jm.location,
            f"joint '{name}' needs exactly one of {', '.join(JOINT_KINDS)}",
            "e.g. {revolute: z, parent: world, angle: q} or {prismatic: x, parent: world, "
            "distance: s}",
        )
    kind = kinds[0]
    extra = {"revolute": "angle", "prismatic": "distance", "spherical": "angles", "free": "angles"}
    allowed = {kind: True, "parent": True, extra[kind]: True, "origin": kind == "free"}
    check_keys(jm, allowed, f"{kind} joint '{name}'")
    parent = reference(jm.get("parent"), f"{where}.parent")
    origin = place(jm.get("origin"), f"{where}.origin")
    if kind == "free" and (origin is None or origin.point is not None):
        raise SpecError(
            jm.key_location("origin"),
            f"the origin of free joint '{name}' must be 3 expressions in the parent's axes",
            "e.g. origin: [x, y, z], the coordinates of the origin",
        )
    kind_node = jm.get(kind)
    rotation: RotationDecl | None = None
    slide_axis = None
    slide = None
    if kind == "revolute":
        axes, vector = _axis(kind_node, f"{where}.revolute")
        angle = source(jm.get("angle"), f"{where}.angle")
        rotation = RotationDecl(axes, vector, (angle,), jm.location)
    elif kind == "prismatic":
        axes, vector = _axis(kind_node, f"{where}.prismatic")
        slide_axis = axes if axes is not None else vector
        slide = source(jm.get("distance"), f"{where}.distance")
    else:
        as_scalar(kind_node, f"{where}.{kind}")  # its sequence: named by the key the file has
        rotation = _sequence(kind_node, jm.get("angles"), f"{where}", jm.location)
    return FrameDecl(name, family, parent, rotation, origin, key_node.location, slide_axis, slide)


def _frame_name(key_node: Scalar) -> tuple[str, tuple[Source, Source] | None]:
    name, family = declared_name(key_node)
    if name == "world":
        raise SpecError(
            key_node.text_location,
            "'world' is the inertial frame and cannot be declared",
            "give the frame another name; 'parent: world' attaches it to the inertial frame",
        )
    return name, family


def _rotation(node: Node | None, what: str) -> RotationDecl:
    """{sequence: zx, angles: [psi, phi]} or {axis: y, angle: theta} (axis x/y/z or a unit
    vector); the angles are any smooth expressions, constant for a fixed rotation."""
    rm = as_mapping(node, f"'{what}'")
    check_keys(rm, {"sequence": False, "angles": False, "axis": False, "angle": False}, what)
    by_sequence = "sequence" in rm.entries or "angles" in rm.entries
    by_axis = "axis" in rm.entries or "angle" in rm.entries
    if by_sequence == by_axis:
        raise SpecError(
            rm.location,
            f"'{what}' needs either 'sequence' and 'angles', or 'axis' and 'angle'",
            "e.g. {sequence: zx, angles: [psi, phi]} or {axis: y, angle: theta}",
        )
    if by_sequence:
        return _sequence(rm.get("sequence"), rm.get("angles"), what, rm.location)
    if rm.get("axis") is None or rm.get("angle") is None:
        missing = "axis" if rm.get("axis") is None else "angle"
        raise SpecError(rm.location, f"'{what}' has no '{missing}'", "e.g. {axis: y, angle: theta}")
    axes, vector = _axis(rm.get("axis"), f"{what}.axis")
    return RotationDecl(axes, vector, (source(rm.get("angle"), f"{what}.angle"),), rm.location)


def _sequence(
    seq_node: Node | None, angles_node: Node | None, what: str, where: Location
) -> RotationDecl:
    """A 1–3 axis sequence with one angle per axis."""
    if seq_node is None or angles_node is None:
        raise SpecError(
            where,
            f"'{what}' needs 'sequence' and 'angles'",
            "e.g. {sequence: zx, angles: [psi, phi]}",
        )
    axes, angles = rotation_axes(seq_node, angles_node, what)
    return RotationDecl(axes, None, angles, seq_node.location)


def _axis(node: Node | None, what: str) -> tuple[str | None, tuple[Source, ...] | None]:
    """x, y or z (a letter), or a unit vector of 3 expressions (checked by eomgen.frames)."""
    if isinstance(node, Sequence):
        if len(node.items) != 3:
            raise SpecError(node.location, f"'{what}' must be x, y, z or 3 components", AXIS_HINT)
        return None, tuple(source(item, what) for item in node.items)
    scalar = as_scalar(node, what)
    if not re.fullmatch(r"[xyz]", scalar.text.strip()):
        raise SpecError(scalar.text_location, f"'{short(scalar.text)}' is not an axis", AXIS_HINT)
    return scalar.text.strip(), None
