"""Hostile and odd system files (issue 9): each is a SpecError at the offending token, with a
hint, and none crashes, hangs or silently changes what a name or a number means.

Expected (line, column) pairs were counted by hand on the snippets (1-based); the scalar
style generator at the end computes them from where it placed the bad token instead.
"""

from __future__ import annotations

import ast
import math
import warnings
from collections.abc import Iterator
from pathlib import Path

import numpy as np
import pytest
import sympy
from conftest import FIRST_ORDER, REPO, SYSTEMS, bounded

import eomgen
from eomgen.errors import SpecError
from eomgen.spec.loader import load_spec

HEAD = "name: s\nparameters: {m: 1}\ncoordinates: [x]\n"
MODEL_LAYER = ("model", "declarations", "emitted_names", "constraints", "bodies", "names")
TWO = "name: s\nparameters: {m: 1, k: 2}\ncoordinates: [x, y]\nkinetic: m/2*(x_dot**2 + y_dot**2)\n"


def write(tmp_path: Path, text: str, name: str = "s.yaml") -> Path:
    path = tmp_path / name
    path.write_bytes(text.encode("utf-8"))
    return path


def refused(tmp_path: Path, text: str) -> SpecError:
    with pytest.raises(SpecError) as info:
        eomgen.load(write(tmp_path, text))
    assert info.value.hint, f"no hint for: {info.value}"
    return info.value


def at(err: SpecError) -> tuple[int, int]:
    assert err.location is not None
    return err.location.line, err.location.column


# -- numbers: every constant is a finite real double, refused at its token ------------------

NUMBERS = [
    ("10**400*x", (4, 25), "'10**400' is too large"),
    ("pi**1000*x", (4, 25), "'pi**1000' is too large"),
    ("exp(710)*x", (4, 25), "'exp(710)' is too large for a double"),
    ("1e308*10*x", (4, 31), "multiply to a value that is too large"),  # at the 10
    ("x*1e308*10", (4, 33), "multiply to a value that is too large"),
    ("2**1000*x*2**1000", (4, 35), "multiply to a value that is too large"),
    ("1e308*x + 1e308*x", (4, 35), "add up to a value that is too large"),  # the second term
    ("1e-400*x", (4, 25), "too small for a double"),
    ("0.1**400*x", (4, 25), "too small"),
    ("cosh(1000)*x", (4, 25), "too large for a double"),
    ("sum(x/i, i, 1, 5000)", (4, 25), "more than 1000 digits"),
]


@pytest.mark.parametrize(("expr", "where", "message"), NUMBERS, ids=[n[0] for n in NUMBERS])
def test_constants_outside_the_doubles_are_refused_at_their_token(
    tmp_path: Path, expr: str, where: tuple[int, int], message: str
) -> None:
    err = refused(tmp_path, HEAD + f"kinetic: m/2*x_dot**2 + {expr}\n")
    assert message in err.message
    assert at(err) == where


@pytest.mark.parametrize("value", ["1e308*10", "exp(710)", "10**400/10**399", "1e-400"])
def test_a_parameter_default_outside_the_doubles_is_refused(tmp_path: Path, value: str) -> None:
    err = refused(
        tmp_path, f"name: s\nparameters: {{m: {value}}}\ncoordinates: [x]\nkinetic: m/2*x_dot**2\n"
    )
    assert at(err)[0] == 2 and ("too large" in err.message or "too small" in err.message)


def test_exact_numbers_inside_the_double_range_are_kept(tmp_path: Path) -> None:
    text = (
        "name: s\nparameters: {a: 1e20, b: 6.02214076e23, c: 123456789012345678901234567890,"
        " d: 1e-320}\ncoordinates: [x]\nkinetic: x_dot**2*(1 + a*b*c*d)/2 + 1e20*x + 1e-320*x\n"
    )
    system = eomgen.load(write(tmp_path, text))
    defaults = {p.name: p.default for p in system.model.parameters}
    assert defaults == {"a": 1e20, "b": 6.02214076e23, "c": 1.2345678901234568e29, "d": 1e-320}
    terms = system.model.lagrangian.as_coefficients_dict()
    x = sympy.Symbol("x")
    assert terms[x] == sympy.Integer(10) ** 20 + sympy.Rational(1, 10**320)  # exact


@pytest.mark.parametrize(
    ("body", "where"),
    [
        ("kinetic: m/2*x_dot**2 + (-1)**x\n", (4, 25)),
        ("kinetic: m/2*x_dot**2 + (-2)**m*x\n", (4, 25)),
        ("kinetic: m/2*x_dot**2 + (1 - 2)**x\n", (4, 25)),
        ("kinetic: m/2*x_dot**2\noutputs: {o: (-1)**x}\n", (5, 14)),
    ],
)
def test_a_negative_base_to_a_symbolic_power_is_refused(
    tmp_path: Path, body: str, where: tuple[int, int]
) -> None:
    err = refused(tmp_path, HEAD + body)
    assert "negative number to a power that is not an integer" in err.message
    assert at(err) == where


def test_integer_powers_of_negative_numbers_stay_allowed(tmp_path: Path) -> None:
    text = (
        "name: s\nparameters: {n: {value: 3, integer: true}}\ncoordinates: ['q[1..3]']\n"
        "kinetic: sum((2 + (-1)**i)*q_dot[i]**2, i, 1, n)*(-1)**(n + 1)\n"
    )
    eomgen.load(write(tmp_path, text))


# -- abs() and sign() where the expression is differentiated -------------------------------

NOT_SMOOTH = [
    ("explicit input", HEAD + "kinetic: m/2*x_dot**2\ninputs: {u: abs(t)}\n", (5, 13)),
    (
        "explicit input, long form",
        HEAD + "kinetic: m/2*x_dot**2\ninputs:\n  u: {expression: 1 + sign(sin(t))}\n",
        (6, 23),
    ),
    ("holonomic", TWO + "constraints: {c: {holonomic: x - abs(y)}}\n", (5, 34)),
    ("nonholonomic", TWO + "constraints: {c: {nonholonomic: abs(x)*x_dot - y_dot}}\n", (5, 33)),
    ("quasi-velocity", TWO + "quasi_velocities: {u: abs(x)*x_dot, v: y_dot}\n", (5, 23)),
    (
        "mass",
        "name: s\ncoordinates: [x]\nbodies:\n  b: {mass: abs(-2), position: [x, 0, 0]}\n",
        (4, 13),
    ),
    (
        "gravity",
        "name: s\ncoordinates: [x]\nbodies:\n  b: {mass: 1, position: [0, x, 0]}\n"
        "gravity: [0, -abs(-9.81), 0]\n",
        (5, 15),
    ),
]


@pytest.mark.parametrize(("what", "text", "where"), NOT_SMOOTH, ids=[n[0] for n in NOT_SMOOTH])
def test_abs_and_sign_are_refused_where_differentiated(
    tmp_path: Path, what: str, text: str, where: tuple[int, int]
) -> None:
    err = refused(tmp_path, text)
    assert "abs() and sign() cannot appear here" in err.message
    assert at(err) == where


def test_abs_stays_allowed_in_forces_and_outputs(tmp_path: Path) -> None:
    text = TWO + "forces: {x: -abs(x_dot)*x_dot}\noutputs: {o: sign(y)}\n"
    eomgen.load(write(tmp_path, text)).derive()


# -- names that would silently change meaning ----------------------------------------------

NAMES = [
    (
        "input x_ddot",
        HEAD + "kinetic: m/2*x_dot**2\ninputs: {x_ddot: sin(t)}\n",
        (5, 10),
        "the acceleration of coordinate 'x'",
    ),
    (
        "input p_x",
        HEAD + "kinetic: m/2*x_dot**2\ninputs: {p_x: sin(t)}\n",
        (5, 10),
        "the momentum of coordinate 'x'",
    ),
    (
        "channel x_ddot",
        HEAD + "kinetic: m/2*x_dot**2\ninputs: {x_ddot: {channel: true}}\n",
        (5, 10),
        "acceleration",
    ),
    (
        "channel p_x",
        HEAD + "kinetic: m/2*x_dot**2\ninputs: {p_x: {channel: true}}\n",
        (5, 10),
        "momentum",
    ),
    (
        "derivative of an input",
        HEAD + "kinetic: m/2*x_dot**2\ninputs: {u: sin(t), u_dot: {channel: true}}\n",
        (5, 21),
        "u_dot",
    ),
    (
        "rate given twice",
        "name: s\ncoordinates: [x]\nfirst_order:\n  x: 1\n  'x ': 2\n",
        (5, 9),
        "line 4",
    ),
    (
        "initial value given twice",
        HEAD + "kinetic: m/2*x_dot**2\nchecks:\n  runs:\n"
        "    - {name: r, t_end: 1, initial: {x: 1, ' x': 2}}\n",
        (7, 49),
        "line 7",
    ),
    (
        "acceleration given twice",
        HEAD + "kinetic: m/2*x_dot**2\nchecks:\n  accelerations:\n    x: 0\n    'x ': 0\n",
        (8, 11),
        "line 7",
    ),
    ("fullwidth m", HEAD + "kinetic: ｍ/2*x_dot**2\n", (4, 10), "U+FF4D FULLWIDTH LATIN SMALL"),
    ("long s", HEAD + "kinetic: m/2*x_dot**2 + ſin(x)\n", (4, 25), "U+017F LATIN SMALL LETTER"),
    (
        "fullwidth parameter",
        "name: s\nparameters: {ｍ: 1}\ncoordinates: [x]\nkinetic: x_dot**2\n",
        (2, 14),
        "U+FF4D",
    ),
    (
        "keyword parameter",
        "name: s\nparameters: {lambda: 1}\ncoordinates: [x]\nkinetic: x_dot**2\n",
        (2, 14),
        "Python keyword",
    ),
    (
        "None as coordinate",
        "name: s\ncoordinates: [x, None]\nkinetic: x_dot**2\n",
        (2, 18),
        "Python keyword",
    ),
    (
        "keyword family",
        "name: s\ncoordinates: ['if[1..2]']\nkinetic: 1\n",
        (2, 16),
        "Python keyword",
    ),
    (
        "keyword system name",
        "name: True\ncoordinates: [x]\nkinetic: x_dot**2\n",
        (1, 7),
        "Python keyword",
    ),
    (
        "an output named pi",
        HEAD + "kinetic: m/2*x_dot**2\noutputs: {pi: x}\n",
        (5, 11),
        "'pi' is reserved",
    ),
    (
        "a check's let named pi",
        HEAD + "kinetic: m/2*x_dot**2\nchecks:\n  let: {pi: 3}\n",
        (6, 9),
        "'pi' is reserved",
    ),
    (
        "a modes index named pi",
        HEAD + "kinetic: m/2*x_dot**2\nchecks:\n  modes: {index: pi, frequency: 1}\n",
        (6, 18),
        "'pi' is reserved",
    ),
    (
        "65 characters",
        "name: s\nparameters: {" + "a" * 65 + ": 1}\ncoordinates: [x]\nkinetic: x_dot**2\n",
        (2, 78),
        "65 characters long",
    ),
    (
        "long system name",
        "name: " + "s" * 300 + "\ncoordinates: [x]\nkinetic: x_dot**2\n",
        (1, 71),
        "300 characters long",
    ),
]


@pytest.mark.parametrize(("what", "text", "where", "part"), NAMES, ids=[n[0] for n in NAMES])
def test_names_that_would_change_meaning_are_refused(
    tmp_path: Path, what: str, text: str, where: tuple[int, int], part: str
) -> None:
    err = refused(tmp_path, text)
    assert part in err.message + err.hint
    assert at(err) == where


MACROS = [
    ("Energy", HEAD + "kinetic: m/2*x_dot**2\noutputs: {Energy: x}\n", (5, 11), "S_Y_ENERGY"),
    (
        "a_b and a__b",
        HEAD + "kinetic: m/2*x_dot**2\noutputs: {a_b: x, a__b: x}\n",
        (5, 19),
        "S_Y_A_B",
    ),
    (
        "trailing underscore",
        "name: s\ncoordinates: [x, x_]\nkinetic: x_dot**2 + x__dot**2\n",
        (2, 18),
        "S_X_X",
    ),
    (
        "q_dot_1 beside q[1..2]",
        "name: s\ncoordinates: ['q[1..2]', q_dot_1]\n"
        "kinetic: q_dot[1]**2 + q_dot[2]**2 + q_dot_1_dot**2\n",
        (2, 26),
        "S_X_Q_DOT_1",
    ),
    (
        "P_X beside the momentum p_x",
        "name: s\ncoordinates: [x, P_X]\nkinetic: x_dot**2 + P_X_dot**2\n",
        (2, 18),
        "S_X_P_X",
    ),
    (
        "parameters",
        "name: s\nparameters: {a_b: 1, a__b: 2}\ncoordinates: [x]\nkinetic: x_dot**2\n",
        (2, 22),
        "S_P_A_B",
    ),
    (
        "channels",
        HEAD + "kinetic: m/2*x_dot**2\ninputs: {u_1: {channel: true}, u__1: {channel: true}}\n",
        (5, 32),
        "S_U_U_1",
    ),
    (
        "multipliers",
        TWO + "constraints: {a_b: {holonomic: x - y}, a__b: {nonholonomic: x_dot + x*y_dot}}\n",
        (5, 40),
        "S_Z_LAMBDA_A_B",
    ),
    (
        "quasi-velocity X beside x",
        "name: s\ncoordinates: [x, y]\nkinetic: x_dot**2 + y_dot**2\n"
        "quasi_velocities: {X: x_dot, v: y_dot}\n",
        (4, 20),
        "S_X_X",
    ),
    (
        "an output named like a reaction k_x",
        TWO + "constraints: {c: {holonomic: x - y}}\noutputs: {k_x: x}\n",
        (6, 11),
        "S_Y_K_X",
    ),
    (
        "an output named like a residual",
        TWO + "constraints: {c: {holonomic: x - y}}\noutputs: {Residual_c: x}\n",
        (6, 11),
        "S_Y_RESIDUAL_C",
    ),
    (
        "a parameter named like a residual",
        "name: s\nparameters: {residual_c: 1}\n"
        "coordinates: [x, y]\nkinetic: x_dot**2 + y_dot**2\nconstraints: {c: {holonomic: x - y}}\n",
        (5, 15),
        "the same name 'residual_c'",
    ),
]


@pytest.mark.parametrize(("what", "text", "where", "macro"), MACROS, ids=[m[0] for m in MACROS])
def test_names_that_fold_to_one_c_macro_are_refused_at_the_later_one(
    tmp_path: Path, what: str, text: str, where: tuple[int, int], macro: str
) -> None:
    err = refused(tmp_path, text)
    assert macro in err.message
    assert at(err) == where


# -- bounds on numeric fields and resource limits ------------------------------------------

RUN = HEAD + "kinetic: m/2*x_dot**2\nchecks:\n  runs:\n    - {name: r, t_end: 1, "


@pytest.mark.parametrize(
    ("text", "where", "message"),
    [
        (RUN + "samples: 1000000000}\n", (7, 36), "between 2 and 100000"),
        (RUN + "samples: 1" + "0" * 5000 + "}\n", (7, 36), "between 2 and 100000"),
        (RUN + "conserved: {energy: -1e-9}}\n", (7, 47), "at least 0"),
        (RUN + "expect: {x: {value: 0, tol: -1}}}\n", (7, 55), "at least 0"),
        (
            "name: s\ncoordinates: ['q[1..1000]']\nkinetic: sum(q_dot[i]**2, i, 1, 1000)\n"
            "checks:\n  runs:\n    - {name: r, t_end: 1, samples: 100000}\n",
            (6, 7),
            "more than 20000000 values",
        ),
        (
            HEAD + "kinetic: x_dot**2\nchecks:\n  agreement: {states: 1000000000}\n",
            (6, 23),
            "between 1 and 10000",
        ),
    ],
)
def test_numeric_fields_are_bounded(
    tmp_path: Path, text: str, where: tuple[int, int], message: str
) -> None:
    err = refused(tmp_path, text)
    assert message in err.message
    assert at(err) == where


ALIAS_BOMB = (
    "name: s\ncoordinates: [x]\nkinetic: x_dot**2\ndescription: &a0 [x, x, x, x, x, x, x, x, x]\n"
    + "".join(f"a{k}: &a{k} [" + ", ".join([f"*a{k - 1}"] * 9) + "]\n" for k in range(1, 9))
)


@pytest.mark.parametrize(
    ("text", "where", "message"),
    [
        (ALIAS_BOMB, (8, 10), "more than 10000 YAML values, aliases expanded"),
        (
            "name: s\ncoordinates: [x]\nkinetic: x_dot**2\nchecks: &c {runs: [*c]}\n",
            (4, 20),
            "inside the node it names",
        ),
        (
            "name: s\ncoordinates: [x]\nkinetic: x_dot**2\nchecks: "
            + "{a: " * 500
            + "1"
            + "}" * 500
            + "\n",
            (4, 85),
            "nested more than 20 levels",
        ),
        (
            "name: s\ncoordinates: ['q[1..10000000]']\nkinetic: q_dot[1]**2\n",
            (2, 16),
            "more than 2000 coordinates",
        ),
        (
            "name: s\ncoordinates: [" + ", ".join(f"x{i}" for i in range(2001)) + "]\n"
            "kinetic: x0_dot**2\n",
            (2, 12905),
            "more than 2000 coordinates",
        ),
        (
            HEAD + "kinetic: m/2*x_dot**2 + sum(sin(i*x), i, 1, 100000)\n",
            (4, 25),
            "sum over 100000 terms is too large",
        ),
        (
            HEAD + "kinetic: m/2*x_dot**2 + sum(sum(x, i, 1, 200), j, 1, 200)\n",
            (4, 29),
            "more than 10000 terms",
        ),
        (
            HEAD + "kinetic: m/2*x_dot**2 + sum(sin(x + i), i, 1, 400)\n",
            (4, 29),
            "more than 300 times",
        ),
        (HEAD + "kinetic: m/2*x_dot**2 + x*1" + "0" * 500 + "\n", (4, 27), "more than 400"),
        (
            "name: s\ncoordinates: ['q[" + ".." * 40000 + "]x']\nkinetic: 1\n",
            (2, 16),
            "is not a valid name",
        ),
    ],
    ids=[
        "alias bomb",
        "recursive alias",
        "flow nested 500 deep",
        "family of 10^7",
        "2001 coordinates",
        "sum of 10^5 terms",
        "nested sums",
        "distinct calls",
        "long literal",
        "family syntax",
    ],
)
def test_resource_limits_are_refused_before_symbolic_work(
    tmp_path: Path, text: str, where: tuple[int, int], message: str
) -> None:
    with bounded():
        err = refused(tmp_path, text)
    assert message in err.message
    assert at(err) == where


def test_a_file_over_256_kib_is_refused(tmp_path: Path) -> None:
    err = refused(tmp_path, HEAD + "kinetic: x_dot**2\n" + "# padding\n" * 30000)
    assert "larger than 256 KiB" in err.message and at(err) == (1, 1)


def test_the_expressions_of_one_file_share_a_budget(tmp_path: Path) -> None:
    outputs = "".join(f"  o{k}: sum(sin(x + {k}*i), i, 1, 250)\n" for k in range(1, 6))
    with bounded():
        err = refused(tmp_path, HEAD + "kinetic: m/2*x_dot**2\noutputs:\n" + outputs)
    assert "call math functions too often together" in err.message
    assert at(err)[0] == 10  # the fifth output: four have made 1000 distinct calls


def test_aliases_inside_the_limits_still_work(tmp_path: Path) -> None:
    text = RUN.replace("{name: r, t_end: 1, ", "") + "{name: a, t_end: 1, initial: &i {x: 1}}\n"
    text += "    - {name: b, t_end: 1, initial: *i}\n"
    spec = load_spec(write(tmp_path, text))
    assert [run.initial["x"].text for run in spec.checks.runs] == ["1", "1"]


# -- locations: the bad token, as the file shows it, in every scalar style ------------------

TOKENS = {  # token -> what is written before and after it in the kinetic energy
    "zz": ("m/2*x_dot**2 + ", "*x"),
    "^": ("m/2*x_dot**2 + x ", " 2"),
    "abs": ("m/2*x_dot**2 + ", "(x)"),
    "1e400": ("m/2*x_dot**2 + x*", ""),
    "ｍ": ("m/2*x_dot**2 + ", "*x"),
}


def styles(head: str, token: str, after: str) -> Iterator[tuple[str, str]]:
    """The kinetic energy `head + token + after` written in every YAML scalar style;
    `head` ends with '+ ', where the styles break the line."""
    first = head[: -len("+ ")]
    whole = head + token + after
    rest = token + after
    yield "plain", f"kinetic: {whole}\n"
    yield "plain continued", f"kinetic: {first}\n  + {rest}\n"
    yield "plain continued twice", f"kinetic: {first}\n    +\n    {rest}\n"
    yield "plain after a blank line", f"kinetic: {first}\n\n  + {rest}\n"
    yield "single quoted", f"kinetic: '{whole}'\n"
    yield "single quoted continued", f"kinetic: '{first}\n   + {rest}'\n"
    yield "double quoted", f'kinetic: "{whole}"\n'
    yield "double quoted, tab escape", f'kinetic: "{first}\\t+ {rest}"\n'
    yield "double quoted, hex escape", f'kinetic: "{first}\\x2b 0 + {rest}"\n'
    yield "double quoted, unicode escape", f'kinetic: "\\u006d{head[1:]}{rest}"\n'
    yield "double quoted, escaped line break", f'kinetic: "{first}\\\n   + {rest}"\n'
    yield "double quoted continued", f'kinetic: "{first}\n   + {rest}"\n'
    yield "double quoted after a blank line", f'kinetic: "{first}\n\n   + {rest}"\n'
    yield "folded", f"kinetic: >\n  {first}\n  + {rest}\n"
    yield "folded, strip", f"kinetic: >-\n  {first}\n  + {rest}\n"
    yield "folded, keep", f"kinetic: >+\n  {first}\n  + {rest}\n\n"
    yield "folded, comment", f"kinetic: > # T\n  {first}\n  + {rest}\n"
    yield "folded, indentation indicator", f"kinetic: >3\n   {first}\n   + {rest}\n"
    yield "folded, more indented line", f"kinetic: >\n  {first}\n    + 0\n  + {rest}\n"
    yield "folded, blank line", f"kinetic: >\n  {first}\n\n  + {rest}\n"
    yield "literal", f"kinetic: |\n  {first}\n  + {rest}\n"
    yield "literal, strip", f"kinetic: |-\n    {first}\n    + {rest}\n"
    yield (
        "flow sequence",
        f"kinetic: m/2*x_dot**2\nbodies:\n  b: {{mass: m, position: [x, 0, {whole}]}}\n",
    )
    yield (
        "flow sequence continued",
        (
            f"kinetic: m/2*x_dot**2\nbodies:\n  b:\n    mass: m\n    position: [x,\n      0,\n"
            f"      {first}\n      + {rest}]\n"
        ),
    )
    yield (
        "block sequence, folded item",
        (
            f"kinetic: m/2*x_dot**2\nbodies:\n  b:\n    mass: m\n    position:\n      - x\n"
            f"      - 0\n      - >\n        {first}\n        + {rest}\n"
        ),
    )
    yield "CRLF, continued", f"kinetic: {first}\r\n  + {rest}\r\n"
    yield "CRLF, folded", f"kinetic: >\r\n  {first}\r\n  + {rest}\r\n"
    yield "CRLF, double quoted", f'kinetic: "{first}\r\n   + {rest}"\r\n'


PLACED = [
    (f"{token} in {style}", body, token)
    for token, (head, after) in TOKENS.items()
    for style, body in styles(head, token, after)
]


def placed_at(text: str, token: str) -> tuple[int, int]:
    """(line, column) of the token after the file's head, lines as an editor counts them."""
    flat = text.replace("\r\n", "\n")
    index = flat.index(token, len(HEAD))
    return flat.count("\n", 0, index) + 1, index - flat.rfind("\n", 0, index)


@pytest.mark.parametrize(("case", "body", "token"), PLACED, ids=[p[0] for p in PLACED])
def test_the_error_names_the_token_in_every_scalar_style(
    tmp_path: Path, case: str, body: str, token: str
) -> None:
    text = HEAD.replace("\n", "\r\n") + body if "CRLF" in case else HEAD + body
    err = refused(tmp_path, text)
    assert at(err) == placed_at(text, token), err


def test_a_quoted_expectation_key_is_located_inside_its_quotes(tmp_path: Path) -> None:
    text = RUN + 'expect: {"x + zz": 0}}\n'
    spec = load_spec(write(tmp_path, text))
    location = spec.checks.runs[0].expect[0].location
    assert (location.line, location.column) == (7, 37)  # the x, after the quote


# -- every error has a hint, and Python's warnings stay inside ------------------------------

CORPUS = [
    *(HEAD + f"kinetic: m/2*x_dot**2 + {expr}\n" for expr, _, _ in NUMBERS),
    *(text for _, text, _ in NOT_SMOOTH),
    *(text for _, text, _, _ in NAMES),
    *(text for _, text, _, _ in MACROS),
    HEAD + "kinetic: m/2*x_dot**2\nforces: {x: 1, ' x': 2}\n",
    HEAD + "potential: x\n",
    HEAD + "kinetic: m/2*x_dot**2\nforces: {zz: 1}\n",
    HEAD + "kinetic: m/2*x_dot**2\noutputs: {m: x}\n",
    HEAD + "kinetic: m/2*x_dot**2\ninputs: {u: {channel: true, reaction: F}}\n",
    HEAD + "kinetic: m/2*x_dot**2\ninputs: {m: sin(t)}\n",
    HEAD + "kinetic: m/2*x_dot**2\nchecks: {runs: 3}\n",
    HEAD + "kinetic: m/2*x_dot**2\nchecks: {agreement: {states: x}}\n",
    HEAD + "kinetic: m/2*x_dot**2\nchecks: {runs: [{name: r}]}\n",
    HEAD + "kinetic: m/2*x_dot**2\nchecks: {runs: [{name: r, t_end: 0}]}\n",
    HEAD + "kinetic: m/2*x_dot**2\nchecks: {runs: [{name: r, t_end: 1, samples: x}]}\n",
    HEAD + "kinetic: [m]\n",
    HEAD + "kinetic: yes\n",
    "name: s\ncoordinates: ['q[1..x]']\nkinetic: 1\n",
    "name: s\nparameters: {n: {value: 1.5, integer: true}}\ncoordinates: [x]\nkinetic: 1\n",
    "name: s\nparameters: {m: x}\ncoordinates: [x]\nkinetic: 1\n",
    "name: s\ncoordinates: [x, y]\nkinetic: x_dot**2\nbodies: {b: {mass: 1, position: [x, 0, 0],"
    " orientation: {matrix: [[1, 0], [0, 1], [0, 0, 1]]}, inertia: [1, 1, 1]}}\n",
    "name: s\ncoordinates: [x, y]\nkinetic: x_dot**2 + y_dot**2\n"
    "constraints: {a: {holonomic: x - y}, b: {holonomic: 2*x - 2*y}}\n",
    "name: s\ncoordinates: [x, x]\nkinetic: x_dot**2\n",
    "name: s\n",
    "",
    "- x\n",
    "name: s\ncoordinates: [x]\nkinetic: x_dot**2\nzz: 1\n",
]


def test_every_spec_and_model_error_has_a_hint(tmp_path: Path) -> None:
    for text in CORPUS:
        with pytest.raises(SpecError) as info:
            eomgen.load(write(tmp_path, text))
        assert info.value.hint, f"{info.value}\n  for: {text!r}"


def test_python_syntax_warnings_do_not_leak(tmp_path: Path) -> None:
    for expr in ('x + ("\\d" == 1)', "x + (1 is 1)", 'x + ("a" is "a")'):
        text = HEAD + f"kinetic: '{expr}'\n"
        with warnings.catch_warnings(record=True) as caught:
            warnings.simplefilter("always")
            with pytest.raises(SpecError):
                eomgen.load(write(tmp_path, text))
        assert not caught, [str(w.message) for w in caught]


@pytest.mark.parametrize("path", [*SYSTEMS, *FIRST_ORDER], ids=lambda p: p.name)
def test_every_system_file_stays_inside_the_limits(path: Path) -> None:
    load_spec(path)


def test_every_spec_error_raised_in_the_spec_and_model_layers_passes_a_hint() -> None:
    """Source check behind the corpus above: each SpecError(...) of these modules is built
    with a third argument, the hint, that is not an empty string."""
    modules = [
        *sorted((REPO / "eomgen" / "spec").glob("*.py")),
        *(REPO / "eomgen" / f"{name}.py" for name in MODEL_LAYER),
    ]
    bare = []
    for module in modules:
        for node in ast.walk(ast.parse(module.read_text(encoding="utf-8"))):
            if isinstance(node, ast.Call) and getattr(node.func, "id", "") == "SpecError":
                hint = node.args[2] if len(node.args) > 2 else None
                if hint is None or (isinstance(hint, ast.Constant) and not hint.value):
                    bare.append(f"{module.name}:{node.lineno}")
    assert not bare


def test_sympy_failing_on_an_odd_constant_is_a_located_error(tmp_path: Path) -> None:
    # found by tests/test_parser_fuzz.py: SymPy's asin(sin(c)) cannot decide c - k*pi > pi
    err = refused(tmp_path, HEAD + "kinetic: m/2*x_dot**2 + x*asin(sin(1e308))\n")
    assert "SymPy cannot evaluate 'asin(sin(1e308))'" in err.message
    assert at(err) == (4, 27)


def test_a_root_of_huge_degree_of_a_number_is_refused_without_hanging(tmp_path: Path) -> None:
    # found by tests/test_parser_fuzz.py: deciding whether acos(2**(p/10**301)) is real asked
    # SymPy for the minimal polynomial of a number of degree 10**301
    with bounded():
        err = refused(tmp_path, HEAD + "kinetic: m/2*x_dot**2 + x*acos(524288**1.05e-285)\n")
    assert "root of degree above 1000" in err.message
    assert at(err) == (4, 32)


def test_constraints_not_real_at_the_sample_states_do_not_crash(tmp_path: Path) -> None:
    # the rank test samples q in [0.2, 0.9], where sqrt(x - 1) is not real
    text = TWO + "constraints: {c: {holonomic: sqrt(x - 1) - y}}\n"
    system = eomgen.load(write(tmp_path, text))
    assert [c.name for c in system.model.constraints.constraints] == ["c"]


def test_many_constraints_are_ranked_a_few_times_not_once_each(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    """The independence test ranked every prefix of the constraint rows at each sample
    state (150 constraints: minutes); it now bisects, so the ranks taken grow with log n."""
    ranks = []
    rank = np.linalg.matrix_rank
    monkeypatch.setattr(np.linalg, "matrix_rank", lambda m: ranks.append(m.shape) or rank(m))
    n = 60
    coords = ", ".join(f"x{i}" for i in range(n + 1))
    kinetic = " + ".join(f"x{i}_dot**2" for i in range(n + 1))
    constraints = "".join(f"  c{i}: {{holonomic: x{i} - x{i + 1}}}\n" for i in range(n))
    text = f"name: s\ncoordinates: [{coords}]\nkinetic: {kinetic}\nconstraints:\n{constraints}"
    system = eomgen.load(write(tmp_path, text))
    assert len(system.model.constraints.constraints) == n
    assert len(ranks) <= 3 * (2 + math.ceil(math.log2(n)))  # 3 sample states
    err = refused(tmp_path, text + "  again: {holonomic: x0 - x2}\n")
    assert "depends on the constraints before it" in err.message
    assert at(err)[0] == n + 5


def test_more_than_200_constraints_are_refused(tmp_path: Path) -> None:
    coords = ", ".join(f"x{i}" for i in range(202))
    constraints = "".join(f"  c{i}: {{holonomic: x{i}}}\n" for i in range(201))
    text = f"name: s\ncoordinates: [{coords}]\nkinetic: x0_dot**2\nconstraints:\n{constraints}"
    err = refused(tmp_path, text)
    assert "more than 200 constraints" in err.message and at(err) == (205, 3)
