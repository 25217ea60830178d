"""Per-run integration method and agree_forms tolerance (docs/spec.md#runs)."""

from __future__ import annotations

from pathlib import Path
from typing import Any

import pytest
import scipy.integrate

import eomgen
from eomgen.check import runner, runs
from eomgen.errors import SpecError

# m x'' + c x' + k x = 0 with m/c = 1e-6 s: started on the slow mode x = exp(r t),
# r = -2k/(c + sqrt(c**2 - 4 m k)) (no cancellation), the fast mode (rate -c/m = -1e6/s)
# is stiff and bounds an explicit step to ~3e-6 s.
STIFF = """\
name: stiff
parameters: {m: 1.0e-6, c: 1.0, k: 1.0}
coordinates: [x]
kinetic: m/2*x_dot**2
potential: k/2*x**2
forces: {x: -c*x_dot}
checks:
  runs:
    - name: slow mode
      t_end: 2
      method: LSODA
      initial: {x: 1, x_dot: -2*k/(c + sqrt(c**2 - 4*m*k))}
      expect:
        x: {value: "exp(-2*k/(c + sqrt(c**2 - 4*m*k))*t)", tol: 3e-9}   # measured 6.6e-10
"""


def test_a_run_is_integrated_with_its_method(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    used: list[str] = []
    solve_ivp = scipy.integrate.solve_ivp  # eomgen.check.runs imports it when it integrates

    def recording(*args: Any, **kwargs: Any) -> Any:
        used.append(kwargs["method"])
        return solve_ivp(*args, **kwargs)

    monkeypatch.setattr(scipy.integrate, "solve_ivp", recording)
    path = tmp_path / "stiff.yaml"
    path.write_text(STIFF, encoding="utf-8")
    results = runner.check_system(eomgen.load(path))
    assert used == ["LSODA"]
    closed_form = [r for r in results if r.check.startswith("slow mode: x =")]
    assert len(closed_form) == 1 and closed_form[0].passed, closed_form


CONSTRAINED = """\
name: diagonal
coordinates: [x, y]
kinetic: (x_dot**2 + y_dot**2)/2
potential: x
constraints:
  along: {nonholonomic: y_dot - x_dot}
checks:
  agree_forms: [multipliers, minimal]
  agree_tol: 1e-9
  runs:
    - {name: default, t_end: 1, initial: {x_dot: 1, y_dot: 1}}
    - {name: own, t_end: 1, initial: {x_dot: 1, y_dot: 1}, agree_tol: 2e-10}
"""


def test_a_run_may_set_its_own_agree_tol(tmp_path: Path) -> None:
    path = tmp_path / "diagonal.yaml"
    path.write_text(CONSTRAINED, encoding="utf-8")
    results = runner.check_system(eomgen.load(path))
    tol = {r.check.split(":")[0]: r.tol for r in results if "q(t) of minimal" in r.check}
    assert tol == {"default": 1e-9, "own": 2e-10}
    assert all(r.passed for r in results)


LONG = """\
name: long
coordinates: [x]
kinetic: x_dot**2/2
potential: x**2/2
checks:
  runs:
    - name: a billion periods
      t_end: 1e10
      initial: {x: 1}
"""


def test_a_run_stops_at_the_call_limit_with_its_location(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    monkeypatch.setattr(runs, "MAX_RHS_CALLS", 5000)
    path = tmp_path / "long.yaml"
    path.write_text(LONG, encoding="utf-8")
    with pytest.raises(SpecError) as caught:
        runner.check_system(eomgen.load(path))
    message = str(caught.value)
    assert message.startswith(f"{path}:7:7: error: run 'a billion periods' stopped at t = ")
    assert "5000 times" in message and "shorten t_end" in message
