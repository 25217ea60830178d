"""Malformed frames, joints, points, bodies and wheels that once crashed eomgen: each is now
one located error line with a hint, and nothing is written.

Before the fixes: a constant that is complex or infinite with the default parameters (a
mass sqrt(-m), an inertia, an axis component, a radius, gravity) ended in a TypeError, or
derived silently to NaN; a family of 10**30 frames hung while its names were listed; a
reversed range was silently empty; and a chain declared child first overflowed Python's
stack, which surfaced as a misplaced "expression is too deeply nested".
"""

from __future__ import annotations

from pathlib import Path

import pytest
from conftest import FRAME_PENDULUM, WHEEL_DISC, bounded

import eomgen
from eomgen.cli import main
from eomgen.errors import SpecError

PENDULUM = FRAME_PENDULUM

ABSOLUTE = """\
name: bad
parameters: {m: 1.0, l: 1.0, g: 9.81}
coordinates: [q]
gravity: [0, -g, 0]
bodies:
  rod:
    mass: m
    position: [l*sin(q), -l*cos(q), 0]
    inertia: [1, 1, 1]
    orientation: {matrix: [[cos(q), -sin(q), 0], [sin(q), cos(q), 0], [0, 0, 1]]}
"""

DISC = WHEEL_DISC

# a chain whose links are declared child first, each frame's origin a point on the next one
CHILD_FIRST = """\
name: chain
parameters:
  N: {value: 400, integer: true}
  m: 1.0
  l: 1.0
  g: 9.81
coordinates: [q]
gravity: [0, -g, 0]
frames:
  arm: {parent: world, rotation: {axis: z, angle: q}}
  "f[1..N]": {parent: arm, origin: "p[i+1]"}
  "f[N+1]": {parent: arm}
points:
  "p[1..N+1]": {frame: "f[i]", offset: [0, -l, 0]}
bodies:
  bob: {frame: "f[1]", mass: m}
"""


def _edit(text: str, old: str, new: str) -> str:
    assert old in text
    return text.replace(old, new, 1)


NOT_REAL = "is not a finite real number with the default parameters"

# (id, file text, the text the error points at, part of the message)
BAD = [
    ("mass sqrt(-m)", _edit(PENDULUM, "mass: m", "mass: sqrt(-m)"), "sqrt(-m)", NOT_REAL),
    ("mass at a pole", _edit(PENDULUM, "mass: m", "mass: m/(l - 1)"), "m/(l - 1)", NOT_REAL),
    (
        "principal moment sqrt(-m)",
        _edit(PENDULUM, "centre: tip}", "centre: tip, inertia: [sqrt(-m), 1, 1]}"),
        "sqrt(-m)",
        "the inertia 'sqrt(-m)' " + NOT_REAL,
    ),
    (
        "product of inertia sqrt(-m)",
        _edit(
            PENDULUM,
            "centre: tip}",
            "centre: tip, inertia: [[1, sqrt(-m), 0], [sqrt(-m), 1, 0], [0, 0, 1]]}",
        ),
        "sqrt(-m)",
        NOT_REAL,
    ),
    (
        "rotation axis sqrt(-l)",
        _edit(PENDULUM, "axis: z", "axis: [0, 0, sqrt(-l)]"),
        "sqrt(-l)",
        "an axis 'sqrt(-l)' " + NOT_REAL,
    ),
    (
        "prismatic axis at a pole",
        _edit(
            PENDULUM,
            "frames:\n  arm: {parent: world, rotation: {axis: z, angle: q}}",
            "joints:\n  arm: {prismatic: [0, 1/(l - 1), 0], parent: world, distance: q}",
        ),
        "1/(l - 1)",
        NOT_REAL,
    ),
    (
        "gravity sqrt(-g)",
        _edit(PENDULUM, "[0, -g, 0]", "[0, -sqrt(-g), 0]"),
        "-sqrt(-g)",
        "gravity '-sqrt(-g)' " + NOT_REAL,
    ),
    ("wheel radius sqrt(-R)", _edit(DISC, "radius: R", "radius: sqrt(-R)"), "sqrt(-R)", NOT_REAL),
    (
        "gravity of a wheel at a pole",
        _edit(DISC, "[0, 0, g]", "[0, 0, g/(m - 1)]"),
        "g/(m - 1)",
        NOT_REAL,
    ),
    ("absolute mass sqrt(-m)", _edit(ABSOLUTE, "mass: m", "mass: sqrt(-m)"), "sqrt(-m)", NOT_REAL),
    (
        "orientation matrix complex at a sample state",
        _edit(ABSOLUTE, "[0, 0, 1]]", "[0, 0, sqrt(q - 5)]]"),
        "sqrt(q - 5)",
        "the orientation matrix entry 'sqrt(q - 5)' is not a finite real number",
    ),
    (
        "family of 10**30 frames",
        _edit(PENDULUM, "points:", '  "link[1..10**30]": {parent: arm}\npoints:'),
        "10**30",
        "more than 10000 frames",
    ),
    (
        "reversed range of bodies",
        _edit(PENDULUM, "  bob: {", '  "bob[2..1]": {'),
        '2..1]"',
        "family 'bob' is empty (2..1)",
    ),
    (
        "a frame's name as a point",
        _edit(PENDULUM, "angle: q}}", "angle: q}, origin: world}"),
        "world}",
        "unknown point 'world'",
    ),
]


def at(text: str, needle: str) -> tuple[int, int]:
    """(line, column), 1-based, of the first occurrence of `needle` in `text`."""
    start = text.index(needle)
    before = text[:start]
    return before.count("\n") + 1, start - (before.rfind("\n") + 1) + 1


@pytest.mark.parametrize(
    ("text", "needle", "message"), [c[1:] for c in BAD], ids=[c[0] for c in BAD]
)
def test_a_bad_frame_body_or_wheel_is_one_located_line_and_nothing_is_written(
    tmp_path: Path, capsys: pytest.CaptureFixture[str], text: str, needle: str, message: str
) -> None:
    bad = tmp_path / "bad.yaml"
    bad.write_text(text, encoding="utf-8")
    out = tmp_path / "out"
    with bounded(30):
        assert main(["derive", "-q", str(bad), "-o", str(out)]) == 2
    captured = capsys.readouterr()
    assert "Traceback" not in captured.err and captured.out == ""
    lines = captured.err.splitlines()
    errors = [line for line in lines if ": error: " in line]
    assert len(errors) == 1, captured.err
    line, col = at(text, needle)
    assert errors[0].startswith(f"{bad.as_posix()}:{line}:{col}: error: "), captured.err
    assert message in errors[0], errors[0]
    hint = lines[lines.index(errors[0]) + 1]
    assert hint.startswith("  hint: ") and "did you mean 'world'" not in hint, hint
    assert not out.exists()


def test_a_long_chain_declared_child_first_loads() -> None:
    with bounded(30):
        system = eomgen.loads(CHILD_FIRST)
    assert len(system.model.coordinates) == 1


def test_a_cycle_at_the_end_of_a_long_chain_is_located_at_its_first_frame() -> None:
    text = _edit(CHILD_FIRST, '"f[N+1]": {parent: arm}', '"f[N+1]": {parent: "f[1]"}')
    with bounded(30), pytest.raises(SpecError) as info:
        eomgen.loads(text)
    assert info.value.location is not None
    assert (info.value.location.line, info.value.location.column) == at(text, '"f[1..N]"')
    assert info.value.message.startswith("the frames and points form a cycle: f[1] -> p[2] -> f[2]")
    assert info.value.message.endswith("-> f[401] -> f[1]")


def test_an_axis_that_turns_with_a_coordinate_gets_an_axis_hint() -> None:
    text = _edit(PENDULUM, "coordinates: [q]", "coordinates: [q, r]")
    text = _edit(text, "axis: z", "axis: [0, sin(r), cos(r)]")
    with pytest.raises(SpecError) as info:
        eomgen.loads(text)
    assert info.value.message == "an axis 'sin(r)' depends on 'r'"
    assert "a turning axis is another frame" in info.value.hint
    assert "masses" not in info.value.hint


def test_a_spherical_joint_without_its_sequence_names_the_key_the_file_has() -> None:
    text = _edit(PENDULUM, "coordinates: [q]", "coordinates: [a, b, c]")
    text = _edit(
        text,
        "frames:\n  arm: {parent: world, rotation: {axis: z, angle: q}}",
        "joints:\n  arm: {spherical: , parent: world, angles: [a, b, c]}",
    )
    with pytest.raises(SpecError) as info:
        eomgen.loads(text)
    assert info.value.message == "'joints.arm.spherical' has no value"
    assert "spherical:" in info.value.hint
