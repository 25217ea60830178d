"""Bad constraint input: message and file:line:col."""

from __future__ import annotations

import textwrap
from pathlib import Path

import pytest
import sympy

from eomgen.api import load
from eomgen.errors import SpecError

SLEIGH = """\
name: s
parameters: {{m: 1.0, J: 0.1, l: 0.1}}
coordinates: [x, y, psi]
kinetic: m/2*(x_dot**2 + y_dot**2) + J/2*psi_dot**2
{extra}
"""


def _load(tmp_path: Path, extra: str):  # type: ignore[no-untyped-def]
    path = tmp_path / "s.yaml"
    path.write_text(SLEIGH.format(extra=textwrap.dedent(extra)))
    return load(path)


def _raises(tmp_path: Path, extra: str, message: str, line: int, column: int) -> SpecError:
    with pytest.raises(SpecError, match=message) as err:
        _load(tmp_path, extra)
    assert err.value.location is not None
    assert (err.value.location.line, err.value.location.column) == (line, column), str(err.value)
    return err.value


def test_nonholonomic_constraint_must_be_linear_in_the_speeds(tmp_path: Path) -> None:
    _raises(
        tmp_path,
        """\
        constraints:
          skate: {nonholonomic: l*psi_dot**2 + x_dot*sin(psi) - y_dot*cos(psi)}
        """,
        "not linear in the speeds",
        6,
        25,
    )


def test_holonomic_constraint_must_not_contain_speeds(tmp_path: Path) -> None:
    _raises(
        tmp_path,
        """\
        constraints:
          c: {holonomic: x - l*psi_dot}
        """,
        "contains speeds",
        6,
        18,
    )


def test_nonholonomic_constraint_needs_a_speed(tmp_path: Path) -> None:
    _raises(
        tmp_path,
        """\
        constraints:
          c: {nonholonomic: x - l}
        """,
        "contains no speed",
        6,
        21,
    )


def test_quasi_velocities_must_be_one_per_coordinate(tmp_path: Path) -> None:
    _raises(
        tmp_path,
        """\
        quasi_velocities:
          u: x_dot*cos(psi) + y_dot*sin(psi)
          omega: psi_dot
        """,
        "2 quasi-velocities for 3 coordinates",
        5,
        1,
    )


def test_singular_quasi_velocity_map(tmp_path: Path) -> None:
    _raises(
        tmp_path,
        """\
        quasi_velocities:
          u: x_dot*cos(psi) + y_dot*sin(psi)
          v: 2*x_dot*cos(psi) + 2*y_dot*sin(psi)
          omega: psi_dot
        """,
        "singular",
        5,
        1,
    )


def test_quasi_velocity_must_be_homogeneous(tmp_path: Path) -> None:
    _raises(
        tmp_path,
        """\
        quasi_velocities:
          u: x_dot*cos(psi) + y_dot*sin(psi) + 1
          v: -x_dot*sin(psi) + y_dot*cos(psi)
          omega: psi_dot
        """,
        "term without speeds",
        6,
        6,
    )


def test_dependent_constraints(tmp_path: Path) -> None:
    _raises(
        tmp_path,
        """\
        constraints:
          a: {nonholonomic: l*psi_dot + x_dot*sin(psi) - y_dot*cos(psi)}
          b: {nonholonomic: 2*l*psi_dot + 2*x_dot*sin(psi) - 2*y_dot*cos(psi)}
        """,
        "depends on the constraints before it",
        7,
        3,
    )


def test_constraint_on_an_unknown_quasi_velocity(tmp_path: Path) -> None:
    _raises(
        tmp_path,
        """\
        constraints:
          skate: {quasi: w}
        """,
        "'w' is not a quasi-velocity",
        6,
        3,
    )


def test_constraint_needs_exactly_one_kind(tmp_path: Path) -> None:
    _raises(
        tmp_path,
        """\
        constraints:
          c: {holonomic: x, nonholonomic: x_dot}
        """,
        "needs exactly one of",
        6,
        6,
    )


def test_unknown_constraint_key_has_a_suggestion(tmp_path: Path) -> None:
    err = _raises(
        tmp_path,
        """\
        constraints:
          c: {holonomik: x}
        """,
        "unknown key 'holonomik'",
        6,
        7,
    )
    assert "holonomic" in err.hint


def test_lagrange_form_refuses_a_constrained_system(tmp_path: Path) -> None:
    system = _load(
        tmp_path,
        """\
        constraints:
          skate: {nonholonomic: l*psi_dot + x_dot*sin(psi) - y_dot*cos(psi)}
        """,
    )
    with pytest.raises(SpecError, match="has constraints"):
        system.derive("lagrange")
    assert system.derive().form == "multipliers"


def test_independent_speeds_must_be_speeds_of_the_system(tmp_path: Path) -> None:
    system = _load(
        tmp_path,
        """\
        constraints:
          skate: {nonholonomic: l*psi_dot + x_dot*sin(psi) - y_dot*cos(psi)}
        independent_speeds: [x_dot, z_dot]
        """,
    )
    with pytest.raises(SpecError, match="'z_dot' is not a speed") as err:
        system.derive("minimal")
    assert err.value.location is not None and err.value.location.line == 7


@pytest.mark.parametrize(
    ("gains", "column", "message"),
    [
        ("{alpha: -1, beta: 2}", 20, "must be a non-negative number or parameter"),
        ("{alpha: 1, beta: m*t}", 29, "must be a non-negative number or parameter"),
        ("{alpha: 1, beta: x}", 29, "unknown symbol 'x'"),
    ],
    ids=["negative", "time", "coordinate"],
)
def test_baumgarte_gains_are_non_negative_parameter_expressions(
    tmp_path: Path, gains: str, column: int, message: str
) -> None:
    extra = (
        "constraints:\n  skate: {nonholonomic: l*psi_dot + x_dot*sin(psi) - y_dot*cos(psi)}\n"
        f"baumgarte: {gains}\n"
    )
    err = _raises(tmp_path, extra, message, 7, column)
    assert "Baumgarte" in err.message + err.hint


def test_baumgarte_gain_parameter_reaches_the_emitted_code(tmp_path: Path) -> None:
    system = _load(
        tmp_path,
        """\
        constraints:
          skate: {nonholonomic: l*psi_dot + x_dot*sin(psi) - y_dot*cos(psi)}
        baumgarte: {alpha: 2*m, beta: 0}
        """,
    )
    eqs = system.derive()
    residual = eqs.outputs["residual_skate"]
    m = next(p for p in eqs.parameters if p.name == "m")
    # the constraint row of F is −(Ȧq̇ + ḃ) − 2 alpha (A q̇ + b), alpha = 2 m
    bias = sympy.expand(eqs.forcing[3] + 4 * m * residual)
    assert not bias.has(m)
