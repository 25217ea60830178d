"""First-order files ẋ = f(x, t) (`first_order:`, (2.181)) through derive, emit and check:
no speeds and nothing to solve, the emitted rhs is f, and Example 2.18's closed form on
its diagonal holds."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest
from conftest import FIRST_ORDER, REPO

from eomgen.api import load
from eomgen.check.runner import Checker, check_system
from eomgen.errors import SpecError

EXAMPLE = REPO / "systems" / "first_order" / "example_2_18.yaml"


@pytest.mark.parametrize("system", FIRST_ORDER, ids=lambda p: p.stem)
def test_first_order_files_pass_their_checks(system: Path) -> None:
    results = check_system(load(system))
    assert [r.check for r in results if not r.passed] == []
    assert any("C = NumPy: rhs" in r.check for r in results)
    assert any("NumPy = derived expressions: rhs" in r.check for r in results)


def test_the_emitted_rhs_is_f(tmp_path: Path) -> None:
    """(2.181) evaluated by hand against the C and NumPy rhs; the attractor (−π/2, −π/2) is
    a zero of it."""
    system = load(EXAMPLE)
    eqs = system.derive()
    assert (eqs.form, eqs.nq, eqs.ns, eqs.nz, eqs.mass) == ("first_order", 2, 0, 0, {})
    checker = Checker(system, eqs, tmp_path)
    x = np.random.default_rng(2).uniform(-3, 3, size=(10, 2))
    want = np.stack(
        [-2 * np.cos(x[:, 0]) - np.cos(x[:, 1]), -2 * np.cos(x[:, 1]) - np.cos(x[:, 0])], 1
    )
    np.testing.assert_allclose(checker.module.rhs(0.0, x), want, rtol=1e-15, atol=1e-15)
    native, status, _ = checker.native.evaluate(
        "rhs", np.zeros(10), x, np.zeros(0), np.zeros((10, 0))
    )
    assert status == 0
    np.testing.assert_allclose(native, want, rtol=1e-15, atol=1e-15)
    assert np.max(np.abs(checker.module.rhs(0.0, np.array([-np.pi / 2, -np.pi / 2])))) < 1e-15


def test_a_speed_in_initial_is_refused(tmp_path: Path) -> None:
    path = tmp_path / "fo.yaml"
    path.write_text(
        "name: fo\ncoordinates: [x]\nfirst_order:\n  x: -x\n"
        "checks:\n  runs:\n    - name: decay\n      t_end: 1\n      initial: {x: 1, x_dot: 2}\n"
        "      expect:\n        x: {value: exp(-t), tol: 1e-9}\n",
        encoding="utf-8",
    )
    with pytest.raises(SpecError, match="initial state is its coordinates") as info:
        check_system(load(path))
    assert info.value.location is not None and info.value.location.line == 9


def test_inputs_and_outputs_of_a_first_order_file(tmp_path: Path) -> None:
    """ẋ = −k x + u with a channel u and an output: x(t) = x0 e^(−kt) + (u/k)(1 − e^(−kt))."""
    path = tmp_path / "lag.yaml"
    path.write_text(
        "name: lag\nparameters:\n  k: {value: 2.0}\ncoordinates: [x]\n"
        "inputs:\n  u: {channel: true}\nfirst_order:\n  x: -k*x + u\n"
        "outputs:\n  twice: 2*x\n"
        "checks:\n  runs:\n    - name: step\n      t_end: 3\n      initial: {x: 0.5}\n"
        "      inputs: {u: 1.5}\n      expect:\n"
        "        x: {value: 0.5*exp(-k*t) + 1.5/k*(1 - exp(-k*t)), tol: 1e-9}\n"
        "        twice: {value: 2*x, tol: 1e-15}\n",
        encoding="utf-8",
    )
    results = check_system(load(path))
    assert [r.check for r in results if not r.passed] == []
    assert any("C = NumPy: outputs" in r.check for r in results)
