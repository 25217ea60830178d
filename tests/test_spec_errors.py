"""Mistakes in system files, through eomgen.load: each is a SpecError naming file:line:col.

Every snippet is written to tmp_path; the expected (line, column) were counted by hand
on the snippet (1-based), so that they are what a user reading the file would expect.
"""

from __future__ import annotations

from pathlib import Path

import pytest

import eomgen
from eomgen.errors import Location, ModelError, SpecError

GOOD = "name: good\nparameters: {m: 1, k: 2}\ncoordinates: [x]\nkinetic: m/2*x_dot**2\npotential: k/2*x**2\n"


def write(tmp_path: Path, text: str, name: str = "system.yaml") -> Path:
    path = tmp_path / name
    path.write_text(text, encoding="utf-8")
    return path


def load_error(tmp_path: Path, text: str) -> SpecError:
    path = write(tmp_path, text)
    with pytest.raises(SpecError) as info:
        eomgen.load(path)
    err = info.value
    assert err.location is not None
    assert err.location.path == path.as_posix()
    return err


def at(err: SpecError) -> tuple[int, int]:
    assert err.location is not None
    return err.location.line, err.location.column


# (id, file text, (line, column), part of the message, part of the hint)
CASES = [
    # -- YAML itself: the location is the YAML parser's
    (
        "yaml unclosed flow list",
        "name: a\ncoordinates: [x\nkinetic: x_dot**2\n",
        (3, 8),
        "YAML syntax: while parsing a flow sequence (line 2), expected ',' or ']'",
        "indentation",
    ),
    (
        "yaml colon in a plain value",
        "name: a\ncoordinates: [x]\nkinetic: x_dot: 2\n",
        (3, 15),
        "YAML syntax: mapping values are not allowed here",
        "quote expressions",
    ),
    ("yaml tab", "name: a\n\tcoordinates: [x]\n", (2, 1), "cannot start any token", ""),
    (
        "yaml bad indentation",
        "name: a\ncoordinates: [x]\n  kinetic: x_dot**2\n",
        (3, 3),
        "YAML syntax",
        "",
    ),
    ("empty file", "", (1, 1), "the file is empty", "name: mysystem"),
    ("only a comment", "# nothing yet\n", (1, 1), "the file is empty", ""),
    ("top level is a list", "- name: a\n- coordinates: [x]\n", (1, 1), "must be a mapping", ""),
    ("top level is a scalar", "hello\n", (1, 1), "must be a mapping", ""),
    ("mapping as a key", "name: a\n? [x]\n: 1\n", (2, 3), "mapping keys must be plain names", ""),
    (
        "duplicate key",
        "name: a\ncoordinates: [x]\nkinetic: x_dot**2\nkinetic: x_dot**2\n",
        (4, 1),
        "duplicate key 'kinetic'",
        "already given at line 3",
    ),
    # -- the keys of the file
    ("missing name", "coordinates: [x]\nkinetic: x_dot**2\n", (1, 1), "missing key 'name'", ""),
    (
        "missing name after a comment",
        "# a system\ncoordinates: [x]\nkinetic: x_dot**2\n",
        (2, 1),
        "missing key 'name'",
        "",
    ),
    (
        "missing coordinates",
        "name: a\nkinetic: x_dot**2\n",
        (1, 1),
        "missing key 'coordinates'",
        "",
    ),
    # -- coordinate units: `- name: {units: TEXT}` items
    (
        "coordinate units without the mapping",
        "name: a\ncoordinates:\n  - x: m\nkinetic: x_dot**2\n",
        (3, 8),
        "'coordinates.x' must be a mapping {units: ...}",
        "x: {units: rad}",
    ),
    (
        "two coordinates in one item",
        "name: a\ncoordinates: [{x: {units: m}, y: {units: m}}]\nkinetic: x_dot**2\n",
        (2, 15),
        "an item of 'coordinates' with units names one coordinate",
        "one item per coordinate",
    ),
    (
        "misspelt units key",
        "name: a\ncoordinates:\n  - x: {unit: m}\nkinetic: x_dot**2\n",
        (3, 9),
        "unknown key 'unit' in coordinates.x",
        "did you mean 'units'?",
    ),
    (
        "empty coordinate units",
        "name: a\ncoordinates:\n  - x: {units: ''}\nkinetic: x_dot**2\n",
        (3, 16),
        "the units of coordinate 'x' must be one line of text",
        "units: rad",
    ),
    (
        "coordinate units over two lines",
        "name: a\ncoordinates:\n  - x:\n      units: |\n        m\n        s\nkinetic: x_dot**2\n",
        (4, 14),
        "the units of coordinate 'x' must be one line of text",
        "",
    ),
    # -- output units: `name: {value: EXPRESSION, units: TEXT}`
    (
        "misspelt output units key",
        "name: a\ncoordinates: [x]\nkinetic: x_dot**2\noutputs:\n  v: {value: x_dot, unit: m/s}\n",
        (5, 21),
        "unknown key 'unit' in outputs.v",
        "did you mean 'units'?",
    ),
    (
        "output units without a value",
        "name: a\ncoordinates: [x]\nkinetic: x_dot**2\noutputs:\n  v: {units: m/s}\n",
        (5, 6),
        "missing key 'value'",
        "",
    ),
    (
        "empty output units",
        "name: a\ncoordinates: [x]\nkinetic: x_dot**2\noutputs:\n  v: {value: x_dot, units: ''}\n",
        (5, 28),
        "'outputs.v.units' must be one line of text",
        "units: m",
    ),
    (
        "bad name of a coordinate with units",
        'name: a\ncoordinates:\n  - "2x": {units: m}\nkinetic: x_dot**2\n',
        (3, 6),
        "not a valid name",
        "",
    ),
    (
        "bad family bound of a coordinate with units",
        'name: a\ncoordinates:\n  - "q[1..n]": {units: rad}\nkinetic: q_dot[1]**2\n',
        (3, 11),
        "unknown symbol 'n'",
        "",
    ),
    (
        "unknown top-level key",
        "name: a\ncoordinates: [x]\nlagrangain: x_dot**2\n",
        (3, 1),
        "unknown key 'lagrangain' in a system file",
        "did you mean 'lagrangian'?",
    ),
    (
        "unknown key without a close match",
        "name: a\ncoordinates: [x]\nkinetic: x_dot**2\nzebra: 1\n",
        (4, 1),
        "unknown key 'zebra'",
        "allowed keys: name, description",
    ),
    (
        "unknown key in a parameter",
        "name: a\nparameters:\n  m: {value: 1, unit: kg}\ncoordinates: [x]\nkinetic: m*x_dot**2\n",
        (3, 17),
        "unknown key 'unit' in parameters.m",
        "did you mean 'units'?",
    ),
    (
        "parameter without value",
        "name: a\nparameters:\n  m: {units: kg}\ncoordinates: [x]\nkinetic: m*x_dot**2\n",
        (3, 6),
        "missing key 'value' in parameters.m",
        "",
    ),
    (
        "both lagrangian and kinetic",
        "name: a\ncoordinates: [x]\nlagrangian: x_dot**2\nkinetic: x_dot**2\n",
        (4, 1),
        "give either 'lagrangian' or 'kinetic'",
        "kinetic: m/2*q_dot**2",
    ),
    (
        "both, kinetic first",
        "name: a\ncoordinates: [x]\nkinetic: x_dot**2\npotential: x**2\nlagrangian: x_dot**2\n",
        (5, 1),
        "give either 'lagrangian' or 'kinetic'",
        "",
    ),
    (
        "both, potential first",
        "name: a\ncoordinates: [x]\npotential: x**2\nlagrangian: x_dot**2\nkinetic: x_dot**2\n",
        (4, 1),
        "give either 'lagrangian' or 'potential'",
        "",
    ),
    (
        "neither lagrangian nor kinetic",
        "name: a\ncoordinates: [x]\n",
        (1, 1),
        "give 'lagrangian', 'kinetic' (and optionally 'potential') or 'bodies'",
        "",
    ),
    (
        "potential without kinetic",
        "name: a\ncoordinates: [x]\npotential: x**2\n",
        (3, 1),
        "'potential' needs a 'kinetic' beside it",
        "",
    ),
    # -- wrong types
    (
        "coordinates as a string",
        "name: a\ncoordinates: x\nkinetic: x_dot**2\n",
        (2, 14),
        "'coordinates' must be a non-empty list",
        "coordinates: [r, theta]",
    ),
    (
        "coordinates empty",
        "name: a\ncoordinates: []\nkinetic: x_dot**2\n",
        (2, 14),
        "'coordinates' must be a non-empty list",
        "",
    ),
    (
        "parameter value a list",
        "name: a\nparameters:\n  m: [1, 2]\ncoordinates: [x]\nkinetic: m*x_dot**2\n",
        (3, 6),
        "'parameters.m' must be a single value, not a list or mapping",
        "",
    ),
    (
        "name is a mapping",
        "name: {a: 1}\ncoordinates: [x]\nkinetic: x_dot**2\n",
        (1, 7),
        "'name' must be a single value",
        "",
    ),
    (
        "kinetic left empty",
        "name: a\ncoordinates: [x]\nkinetic:\n",
        (3, 9),
        "'kinetic' has no value",
        "after 'kinetic:'",
    ),
    (
        "kinetic is a boolean",
        "name: a\ncoordinates: [x]\nkinetic: yes\n",
        (3, 10),
        "'kinetic' must be an expression, got 'yes'",
        "",
    ),
    (
        "integer flag not a boolean",
        "name: a\nparameters:\n  n: {value: 2, integer: 1}\ncoordinates: [x]\nkinetic: x_dot**2\n",
        (3, 26),
        "'parameters.n.integer' must be true or false, got '1'",
        "",
    ),
    # -- names
    (
        "bad system name",
        "name: 2a\ncoordinates: [x]\nkinetic: x_dot**2\n",
        (1, 7),
        "'2a' is not a valid name",
        "start with a letter",
    ),
    (
        "bad quoted name",
        'name: "2a"\ncoordinates: [x]\nkinetic: x_dot**2\n',
        (1, 8),
        "'2a' is not a valid name",
        "",
    ),
    (
        "bad coordinate name",
        "name: a\ncoordinates: [x, 1y]\nkinetic: x_dot**2\n",
        (2, 18),
        "'1y' is not a valid name",
        "",
    ),
    (
        "bad parameter name",
        "name: a\nparameters:\n  m-1: 2\ncoordinates: [x]\nkinetic: x_dot**2\n",
        (3, 3),
        "'m-1' is not a valid name",
        "",
    ),
    (
        "bad output name",
        "name: a\ncoordinates: [x]\nkinetic: x_dot**2\noutputs:\n  x y: x\n",
        (5, 3),
        "'x y' is not a valid name",
        "",
    ),
    (
        "reserved coordinate t",
        "name: a\ncoordinates: [t]\nkinetic: t_dot**2\n",
        (2, 15),
        "'t' is reserved",
        "reserved names: abs",
    ),
    (
        "reserved parameter sin",
        "name: a\nparameters:\n  sin: 2\ncoordinates: [x]\nkinetic: x_dot**2\n",
        (3, 3),
        "'sin' is reserved",
        "",
    ),
    (
        "reserved input energy",
        "name: a\ncoordinates: [x]\ninputs:\n  energy: {channel: true}\nkinetic: x_dot**2\n",
        (4, 3),
        "'energy' is reserved",
        "",
    ),
    (
        "parameter named like a coordinate",
        "name: a\nparameters: {x: 1}\ncoordinates: [x]\nkinetic: x_dot**2\n",
        (3, 15),
        "name 'x' is declared twice",
        "also a parameter (line 2)",
    ),
    (
        "parameter named like a speed",
        "name: a\nparameters: {x_dot: 1}\ncoordinates: [y, x]\nkinetic: y_dot**2\n",
        (3, 18),
        "name 'x_dot' is declared twice",
        "",
    ),
    (
        "coordinate declared twice",
        "name: a\ncoordinates: [x, x]\nkinetic: x_dot**2\n",
        (2, 18),
        "coordinate 'x' is declared twice",
        "",
    ),
    (
        "family declared twice",
        'name: a\ncoordinates: ["q[1..2]", "q[5..6]"]\nkinetic: q_dot[1]**2\n',
        (2, 27),
        "coordinate 'q' is declared twice",
        "whole range",
    ),
    (
        "family element clashes with a scalar",
        'name: a\ncoordinates: [q_1, "q[1..2]"]\nkinetic: q_1_dot**2\n',
        (2, 21),
        "coordinate 'q[1]' is declared twice",
        "",
    ),
    (
        "input clashes with a parameter",
        "name: a\nparameters: {m: 1}\ncoordinates: [x]\ninputs:\n  m: sin(t)\nkinetic: x_dot**2\n",
        (5, 3),
        "input 'm' clashes with another name",
        "",
    ),
    # -- structural parameters and families
    (
        "structural parameter not an integer",
        "name: a\nparameters:\n  n: {value: 2.5, integer: true}\n"
        'coordinates: ["q[1..n]"]\nkinetic: sum(q_dot[i]**2, i, 1, n)\n',
        (3, 14),
        "structural parameter 'n' must be an integer",
        "",
    ),
    (
        "family bound not an integer",
        'name: a\ncoordinates: ["q[1..2.5]"]\nkinetic: q_dot[1]**2\n',
        (2, 21),
        "family bound '2.5' must be an integer",
        "integer: true",
    ),
    (
        "family bound not structural",
        'name: a\nparameters: {m: 2}\ncoordinates: ["q[1..m]"]\nkinetic: q_dot[1]**2\n',
        (3, 21),
        "unknown symbol 'm'",
        "'m' is not structural",
    ),
    (
        "family bound unknown, with blanks",
        'name: a\ncoordinates: ["q[1 .. zz]"]\nkinetic: q_dot[1]**2\n',
        (2, 23),
        "unknown symbol 'zz'",
        "",
    ),
    (
        "empty family",
        'name: a\ncoordinates: ["q[3..1]"]\nkinetic: q_dot[1]**2\n',
        (2, 16),
        "family 'q' is empty (3..1)",
        "first index",
    ),
    (
        "family used without index",
        'name: a\ncoordinates: ["q[1..2]"]\nkinetic: q_dot**2\n',
        (3, 10),
        "'q_dot' is an indexed family",
        "q_dot[1]..q_dot[2]",
    ),
    # -- forces and outputs
    (
        "forces keyed by a non-coordinate",
        "name: a\ncoordinates: [x]\nkinetic: x_dot**2\nforces:\n  xx: 1\n",
        (5, 3),
        "'xx' in forces is not a coordinate",
        "did you mean 'x'?",
    ),
    (
        "forces keyed by a bare family",
        'name: a\ncoordinates: ["q[1..2]"]\nkinetic: q_dot[1]**2 + q_dot[2]**2\nforces:\n  q: 1\n',
        (5, 3),
        "'q' in forces is an indexed family",
        "q[1]: ...",
    ),
    (
        "forces keyed by an indexed scalar",
        "name: a\ncoordinates: [x]\nkinetic: x_dot**2\nforces:\n  x[1]: 1\n",
        (5, 3),
        "'x' is not an indexed family",
        "",
    ),
    (
        "output clashes with a parameter",
        "name: a\nparameters: {m: 1}\ncoordinates: [x]\nkinetic: m*x_dot**2\noutputs:\n  m: x\n",
        (6, 3),
        "output 'm' clashes with a declared name",
        "a parameter",
    ),
    (
        "output clashes with a speed",
        "name: a\ncoordinates: [x]\nkinetic: x_dot**2\noutputs:\n  x_dot: x\n",
        (5, 3),
        "output 'x_dot' clashes with a declared name",
        "coordinate 'x'",
    ),
    (
        "output clashes with the energy",
        "name: a\ncoordinates: [x]\nkinetic: x_dot**2\noutputs:\n  energy: x\n",
        (5, 3),
        "output 'energy' clashes",
        "",
    ),
    (
        "output clashes with an input's derivative",
        "name: a\ncoordinates: [x]\ninputs:\n  u: {expression: sin(t)}\n"
        "kinetic: x_dot**2\noutputs:\n  u_dot: x\n",
        (7, 3),
        "output 'u_dot' clashes",
        "derived from input 'u'",
    ),
    (
        "force given twice",
        'name: a\ncoordinates: [x]\nkinetic: x_dot**2\nforces:\n  x: 1\n  " x": 2\n',
        (6, 9),
        "the force on 'x' is given twice",
        "",
    ),
    (
        "reaction clashes with a coordinate",
        "name: a\ncoordinates: [x]\ninputs:\n"
        "  u: {expression: sin(t), reaction: x}\nlagrangian: x_dot**2/2 + u_dot*x\n",
        (4, 3),
        "reaction output 'x' clashes",
        "",
    ),
    # -- expressions inside the file: the location points into the expression
    (
        "unknown symbol in the lagrangian",
        "name: a\nparameters: {m: 1}\ncoordinates: [x]\nlagrangian: m/2*x_dot**2 - k*x**2\n",
        (4, 28),
        "unknown symbol 'k'",
        "",
    ),
    (
        "unknown symbol, did you mean",
        "name: a\nparameters: {mass: 1}\ncoordinates: [x]\nkinetic: mas/2*x_dot**2\n",
        (4, 10),
        "unknown symbol 'mas'",
        "did you mean 'mass'?",
    ),
    (
        "unknown symbol in a quoted kinetic",
        'name: a\nparameters: {m: 1}\ncoordinates: [x]\nkinetic: "m/2*x_dot**2 + zz"\n',
        (4, 26),
        "unknown symbol 'zz'",
        "",
    ),
    (
        "unknown symbol in a parameter value",
        "name: a\nparameters: {m: x}\ncoordinates: [x]\nkinetic: x_dot**2\n",
        (2, 17),
        "unknown symbol 'x'",
        "",
    ),
    (
        "sum index out of range in the potential",
        "name: a\nparameters:\n  n: {value: 3, integer: true}\n  k: 1\n"
        'coordinates: ["q[1..n]"]\nkinetic: sum(q_dot[i]**2, i, 1, n)\n'
        "potential: sum(k/2*(q[i] - q[i-1])**2, i, 1, n)\n",
        (7, 28),
        "index 0 of 'q' is out of range 1..3",
        "'q[i-1]'",
    ),
    (
        "syntax error in the potential",
        "name: a\ncoordinates: [x]\nkinetic: x_dot**2\npotential: x +* 2\n",
        (4, 15),
        "cannot parse expression 'x +* 2'",
        "** for powers",
    ),
    (
        "power written with ^",
        "name: a\ncoordinates: [x]\nkinetic: x_dot^2\n",
        (3, 15),
        "'^' in 'x_dot^2' is not a power",
        "a**b",
    ),
    (
        "force expression unknown",
        "name: a\ncoordinates: [x]\nkinetic: x_dot**2\nforces:\n  x: -c*x_dot\n",
        (5, 7),
        "unknown symbol 'c'",
        "",
    ),
    (
        "output expression unknown",
        "name: a\ncoordinates: [x]\nkinetic: x_dot**2\noutputs:\n  v: x_dott\n",
        (5, 6),
        "unknown symbol 'x_dott'",
        "did you mean 'x_dot'?",
    ),
    # -- inputs
    (
        "derivative of an input channel",
        "name: a\ncoordinates: [x]\ninputs:\n  u: {channel: true}\n"
        "lagrangian: x_dot**2/2 + u_dot*x\n",
        (5, 26),
        "unknown symbol 'u_dot'",
        "'u' is an input channel",
    ),
    (
        "input with expression and channel",
        "name: a\ncoordinates: [x]\ninputs:\n"
        "  u: {channel: true, expression: sin(t)}\nlagrangian: x_dot**2/2 + u*x\n",
        (4, 6),
        "input 'u' needs exactly one of 'expression' or 'channel: true'",
        "a channel is passed at run time",
    ),
    (
        "input with neither",
        "name: a\ncoordinates: [x]\ninputs:\n  u: {}\nlagrangian: x_dot**2/2 + u*x\n",
        (4, 6),
        "input 'u' needs exactly one of",
        "",
    ),
    (
        "reaction of a channel",
        "name: a\ncoordinates: [x]\ninputs:\n  u: {channel: true, reaction: f}\n"
        "lagrangian: x_dot**2/2 + u*x\n",
        (4, 22),
        "only explicit inputs have a reaction",
        "",
    ),
    (
        "input expression uses a coordinate",
        "name: a\ncoordinates: [x]\ninputs:\n  u: x*sin(t)\nlagrangian: x_dot**2/2 + u*x\n",
        (4, 6),
        "unknown symbol 'x'",
        "",
    ),
    (
        "unknown integration method",
        "name: a\ncoordinates: [x]\nkinetic: x_dot**2/2\nchecks:\n  runs:\n"
        "    - {name: r, t_end: 1, method: RK4}\n",
        (6, 35),
        "unknown integration method 'RK4'",
        "DOP853, LSODA, Radau, BDF",
    ),
]


@pytest.mark.parametrize(
    ("text", "where", "message", "hint"), [c[1:] for c in CASES], ids=[c[0] for c in CASES]
)
def test_spec_error(
    tmp_path: Path, text: str, where: tuple[int, int], message: str, hint: str
) -> None:
    err = load_error(tmp_path, text)
    assert message in err.message
    assert hint in err.hint
    assert at(err) == where
    assert not isinstance(err, ModelError)


def test_force_keyed_outside_the_family(tmp_path: Path) -> None:
    err = load_error(
        tmp_path,
        'name: a\ncoordinates: ["q[1..2]"]\nkinetic: q_dot[1]**2 + q_dot[2]**2\n'
        "forces:\n  q[3]: 1\n",
    )
    assert "'q[3]' in forces is not a coordinate" in err.message
    assert "did you mean 'q[2]'?" in err.hint
    # The right line; the column is the value's (5:9), not the key's (5:3): the family's
    # range is known only to the model, and Spec.forces keeps no key locations.
    assert at(err)[0] == 5


def test_error_text_is_file_line_col(tmp_path: Path) -> None:
    err = load_error(tmp_path, "name: a\ncoordinates: [x]\nlagrangain: x_dot**2\n")
    path = (tmp_path / "system.yaml").as_posix()
    assert str(err) == (
        f"{path}:3:1: error: unknown key 'lagrangain' in a system file\n"
        "  hint: did you mean 'lagrangian'?"
    )


def test_good_file_loads(tmp_path: Path) -> None:
    system = eomgen.load(write(tmp_path, GOOD))
    assert system.name == "good"
    assert [c.name for c in system.model.coordinates] == ["x"]


def test_unreadable_and_non_utf8_files(tmp_path: Path) -> None:
    with pytest.raises(SpecError) as info:
        eomgen.load(tmp_path / "missing.yaml")
    assert "cannot read" in info.value.message
    assert info.value.location is None
    path = tmp_path / "latin1.yaml"
    path.write_bytes("name: \xe9\n".encode("latin-1"))
    with pytest.raises(SpecError) as info:
        eomgen.load(path)
    assert "not UTF-8" in info.value.message
    assert at(info.value) == (1, 1)


# -- expressions written over several lines: the location is the character's own line and column


MULTILINE = [
    ("folded block", "kinetic: >\n  m/2*x_dot**2\n  + zz\n", (6, 5)),
    ("folded, strip chomping", "kinetic: >-\n  m/2*x_dot**2 +\n    zz\n", (6, 5)),
    ("literal block", "kinetic: |\n  m/2*x_dot**2 +\n    zz\n", (6, 5)),
    (
        "literal with indicators and comment",
        "kinetic: |2-  # the kinetic energy\n    m/2*x_dot**2 +\n     zz\n",
        (6, 6),
    ),
    ("plain, continued", "kinetic: m/2*x_dot**2\n  + zz\n", (5, 5)),
    ("double quoted, continued", 'kinetic: "m/2*x_dot**2\n  + zz"\n', (5, 5)),
    ("double quoted with an escape", 'kinetic: "m/2*\\x78_dot**2 + zz"\n', (4, 29)),
    ("single quoted", "kinetic: 'm/2*x_dot**2 + zz'\n", (4, 26)),
]
HEAD = "name: a\nparameters: {m: 1}\ncoordinates: [x]\n"


@pytest.mark.parametrize(
    ("body", "where"), [c[1:] for c in MULTILINE], ids=[c[0] for c in MULTILINE]
)
def test_multiline_expression_location(tmp_path: Path, body: str, where: tuple[int, int]) -> None:
    err = load_error(tmp_path, HEAD + body)
    assert "unknown symbol 'zz'" in err.message
    assert at(err) == where


def test_multiline_expressions_load(tmp_path: Path) -> None:
    literal = eomgen.load(
        write(tmp_path, HEAD + "kinetic: |\n  m/2*x_dot**2 +\n    m*x_dot**2\n", "a.yaml")
    )
    folded = eomgen.load(
        write(tmp_path, HEAD + "kinetic: >\n  m/2*x_dot**2\n  + m*x_dot**2\n", "b.yaml")
    )
    assert literal.model.lagrangian == folded.model.lagrangian


def test_multiline_syntax_error_location(tmp_path: Path) -> None:
    err = load_error(tmp_path, HEAD + "kinetic: >\n  m/2*x_dot**2 +\n  + * m\n")
    assert "cannot parse expression 'm/2*x_dot**2 + + * m'" in err.message
    assert at(err) == (6, 5)  # the '*'
    err = load_error(tmp_path, HEAD + "kinetic: >-\n  m/2*x_dot**2 +\n")
    assert at(err) == (5, 17)  # just past the '+' that ends the text


def test_comment_inside_block_scalar_is_refused(tmp_path: Path) -> None:
    # Python would drop '+ m*x**2' with the comment; refuse instead of losing a term
    err = load_error(
        tmp_path, HEAD + "kinetic: >\n  m/2*x_dot**2   # translation\n  + m*x_dot**2\n"
    )
    assert "'#' is not allowed" in err.message
    assert at(err) == (5, 18)


def test_text_location_compares_as_a_location(tmp_path: Path) -> None:
    system = eomgen.load(write(tmp_path, HEAD + "kinetic: >\n  m/2*x_dot**2\n"))
    where = system.spec.kinetic.location
    plain = Location(where.path, 5, 3)
    assert where == plain and plain == where
    assert hash(where) == hash(plain)
    assert str(where) == f"{where.path}:5:3"


# -- mechanics: well-formed files whose equations cannot be derived


def test_kinetic_energy_not_quadratic(tmp_path: Path) -> None:
    system = eomgen.load(
        write(tmp_path, "name: a\nparameters: {m: 1}\ncoordinates: [q]\nkinetic: m/2*q_dot**4\n")
    )
    with pytest.raises(ModelError) as info:
        system.derive()
    assert "not quadratic in the speeds" in info.value.message
    assert at(info.value) == (4, 10)


def test_singular_mass_matrix_names_the_coordinate(tmp_path: Path) -> None:
    system = eomgen.load(
        write(tmp_path, "name: a\nparameters: {m: 1}\ncoordinates: [x, y]\nkinetic: m/2*x_dot**2\n")
    )
    with pytest.raises(ModelError) as info:
        system.derive()
    assert "the mass matrix is singular: coordinate 'y' has no kinetic energy" in info.value.message
    assert "y_dot" in info.value.hint
    assert at(info.value) == (4, 10)


# -- overrides (the API behind --set)


def test_set_unknown_parameter(tmp_path: Path) -> None:
    path = write(tmp_path, GOOD)
    with pytest.raises(SpecError) as info:
        eomgen.load(path, {"zz": 1})
    assert f"cannot set 'zz': {path.as_posix()} has no such parameter" in info.value.message
    assert info.value.hint == "parameters: m, k"
    assert info.value.location is None  # the mistake is on the command line, not in the file


def test_set_without_parameters(tmp_path: Path) -> None:
    path = write(tmp_path, "name: a\ncoordinates: [x]\nkinetic: x_dot**2\n")
    with pytest.raises(SpecError) as info:
        eomgen.load(path, {"m": 1})
    assert "declares no parameters" in info.value.hint


def test_set_structural_parameter_to_a_fraction(tmp_path: Path) -> None:
    path = write(
        tmp_path,
        'name: a\nparameters:\n  n: {value: 2, integer: true}\ncoordinates: ["q[1..n]"]\n'
        "kinetic: sum(q_dot[i]**2, i, 1, n)\n",
    )
    assert len(eomgen.load(path, {"n": 4}).model.coordinates) == 4
    with pytest.raises(SpecError) as info:
        eomgen.load(path, {"n": 2.5})
    assert (
        "cannot set 'n' to 2.5: structural parameter 'n' must be an integer" in info.value.message
    )
    assert info.value.location is None


@pytest.mark.parametrize("value", [float("inf"), float("nan")])
def test_set_non_finite(tmp_path: Path, value: float) -> None:
    with pytest.raises(SpecError) as info:
        eomgen.load(write(tmp_path, GOOD), {"m": value})
    assert "not a finite number" in info.value.message
