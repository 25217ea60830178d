"""The minimal form with the dependent speeds solved in the emitted code (`elimination:
numeric`, eomgen.derive.minimal_numeric) against the symbolic minimal form of the same files:
the emitted C's state derivative and outputs at random states, and the linearisation
(A, B, C, D through both solves) at the default operating point and at generic states; and
the file's `elimination` key, refused where it cannot apply."""

from __future__ import annotations

import dataclasses
from pathlib import Path

import numpy as np
import pytest
from conftest import REPO

from eomgen.api import load, loads
from eomgen.compiled import compile_equations
from eomgen.derive.minimal import minimal
from eomgen.derive.minimal_numeric import numeric_minimal
from eomgen.emit.render import render
from eomgen.errors import SpecError
from eomgen.linear import default_point, linearize
from eomgen.linear.emit import linear_files

# constrained files whose independent speeds are coordinate speeds (the sleigh's are
# quasi-velocities, which numeric elimination refuses)
FILES = ["rolling_disc", "rolling_disc_frames", "four_bar_linkage", "ball_turntable"]
CART = """
name: cart_on_track
parameters:
  m: {value: 2.0}
  k: {value: 3.0}
coordinates: [x, y]
inputs:
  F: {channel: true}
kinetic: m/2*(x_dot**2 + y_dot**2)
potential: k/2*(x**2 + y**2)
forces: {x: F}
constraints:
  track: {nonholonomic: y_dot - sin(x)*x_dot}
elimination: numeric
checks:
  runs:
    - {name: swing, t_end: 1, initial: {x: 0.3}}
"""


@pytest.fixture(scope="module", params=FILES)
def pair(request: pytest.FixtureRequest) -> tuple:
    system = load(REPO / "systems" / f"{request.param}.yaml")
    symbolic = minimal(system.model)
    numeric = numeric_minimal(system.model)
    numeric = dataclasses.replace(numeric, name=f"{numeric.name}_numeric")
    return system, symbolic, numeric


def _relative(a: np.ndarray, b: np.ndarray) -> float:
    return float(np.max(np.abs(a - b)) / max(1.0, float(np.max(np.abs(a)))))


def test_same_states_and_a_two_stage_solve(pair: tuple) -> None:
    _, symbolic, numeric = pair
    assert numeric.state_names == symbolic.state_names
    m = len(numeric.multipliers)
    assert numeric.first_block == m and numeric.nz == m + numeric.nq + m
    assert not numeric.kinematics and len(numeric.rates) == numeric.nx


def test_the_emitted_comments_say_what_z_holds(pair: tuple) -> None:
    """z = (q_dot_d, q_ddot, multipliers), and the multiplier macros count from there: the
    header does not describe the Hamiltonian form's momenta, the other two-stage solve."""
    _, _, numeric = pair
    m = len(numeric.multipliers)
    assert numeric.unknown_blocks == (("q_dot_d", m), ("q_ddot", numeric.nq), ("multipliers", m))
    header = render(numeric, ("c",))[f"{numeric.name}.h"]
    first_multiplier = int(header.split(f"{numeric.name.upper()}_Z_")[1].split()[1])
    assert first_multiplier == m + numeric.nq
    assert "z = (q_dot_d, q_ddot, multipliers)" in header and "momenta" not in header
    assert "normal matrix A_d' A_d" in header and "two copies of the mass matrix" not in header


def test_emitted_rhs_and_outputs_equal_the_symbolic_minimal_form(pair: tuple) -> None:
    _, symbolic, numeric = pair
    sym, num = compile_equations(symbolic), compile_equations(numeric)
    rng = np.random.default_rng(11)
    p = np.array(symbolic.parameter_defaults, dtype=float)
    names = list(numeric.outputs)
    common = [(k, names.index(n)) for k, n in enumerate(symbolic.outputs) if n in names]
    assert len(common) == len(symbolic.outputs)  # the numeric form reports every output too
    for _ in range(12):
        x = rng.uniform(0.2, 0.9, symbolic.nx)
        u = rng.uniform(-0.5, 0.5, len(symbolic.channels))
        assert _relative(sym.rhs(0.3, x, p, u), num.rhs(0.3, x, p, u)) < 1e-12
        ys, yn = sym.outputs(0.3, x, p, u), num.outputs(0.3, x, p, u)
        for k, j in common:
            assert abs(ys[k] - yn[j]) < 1e-11 * max(1.0, abs(ys[k]))


def test_linearisation_through_both_solves(pair: tuple) -> None:
    system, symbolic, numeric = pair
    point = default_point(system, symbolic, {})
    rng = np.random.default_rng(5)
    states = [(point.state, point.inputs, point.t)] + [
        (rng.uniform(0.2, 0.8, symbolic.nx), rng.uniform(-0.5, 0.5, len(symbolic.channels)), 0.4)
        for _ in range(3)
    ]
    for x, u, t in states:
        want = linearize(symbolic, x, point.parameters, u, t)
        got = linearize(numeric, x, point.parameters, u, t)
        for name in "abcd":
            a, b = getattr(want, name), getattr(got, name)
            if a.size:
                assert _relative(a, b) < 1e-10, name


def test_a_file_with_inputs_agrees_with_the_symbolic_form() -> None:
    """B and D through both solves: a cart on a sine-shaped track pushed along x."""
    system = loads(CART)
    numeric = system.derive("minimal")
    assert numeric.first_block == 1
    symbolic = minimal(system.model)
    x, p, u = np.array([0.4, 0.1, 0.7]), np.array([2.0, 3.0]), np.array([0.25])
    want, got = linearize(symbolic, x, p, u), linearize(numeric, x, p, u)
    assert want.b.shape == (3, 1)
    for name in "abcd":
        assert _relative(getattr(want, name), getattr(got, name)) < 1e-12, name


def test_the_linear_form_is_refused_with_a_reason(tmp_path: Path) -> None:
    numeric = loads(CART).derive("minimal")
    with pytest.raises(SpecError) as info:
        linear_files(numeric, tmp_path)
    assert "solved in one stage" in info.value.message
    assert "eomgen linearize" in (info.value.hint or "")
    assert not list(tmp_path.iterdir())


@pytest.mark.parametrize(
    ("value", "message"),
    [("closed", "must be one of symbolic, numeric"), ("[numeric]", "single value")],
)
def test_a_bad_elimination_is_a_located_error(value: str, message: str) -> None:
    text = CART.replace("elimination: numeric", f"elimination: {value}")
    line = text.splitlines().index(f"elimination: {value}") + 1
    with pytest.raises(SpecError) as info:
        loads(text)
    assert info.value.location is not None
    assert (info.value.location.line, info.value.location.column) == (line, 14)
    assert message in info.value.message


def test_numeric_elimination_of_quasi_velocities_is_refused() -> None:
    text = (REPO / "systems" / "sleigh.yaml").read_text() + "\nelimination: numeric\n"
    system = loads(text)
    with pytest.raises(SpecError) as info:
        system.derive("minimal")
    assert "coordinate speeds" in info.value.message
    assert info.value.location is not None and info.value.location.line == len(text.splitlines())


def test_an_unconstrained_file_has_nothing_to_eliminate() -> None:
    text = CART.replace("constraints:\n  track: {nonholonomic: y_dot - sin(x)*x_dot}\n", "")
    with pytest.raises(SpecError) as info:
        loads(text).derive("minimal")
    assert "no constraints to eliminate" in info.value.message
