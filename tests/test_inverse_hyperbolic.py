"""asinh, acosh and atanh in a system file: parsed, differentiated (Euler-Lagrange needs
d/dq), emitted to C and NumPy, and evaluated as NumPy's arcsinh, arccosh and arctanh."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

import eomgen
from eomgen.emit.render import generated_files
from eomgen.errors import SpecError

SYSTEM = """\
name: hyperbolic
parameters: {k: 2.0}
coordinates: [x]
kinetic: x_dot**2/2
potential: k*x*atanh(x/2) + asinh(x)
outputs:
  a: acosh(1 + x**2)
  s: asinh(x_dot)
"""


@pytest.fixture(scope="module")
def system(tmp_path_factory: pytest.TempPathFactory) -> eomgen.System:
    path = tmp_path_factory.mktemp("hyp") / "hyperbolic.yaml"
    path.write_text(SYSTEM, encoding="utf-8")
    return eomgen.load(path)


def _force(x: np.ndarray, k: float = 2.0) -> np.ndarray:
    """-dV/dx of V = k x atanh(x/2) + asinh(x), by hand."""
    return -(k * np.arctanh(x / 2) + k * x / 2 / (1 - x**2 / 4) + 1 / np.sqrt(1 + x**2))


def test_c_and_numpy_follow_the_closed_forms(system: eomgen.System, tmp_path: Path) -> None:
    eqs = system.derive()
    files = generated_files(eqs, tmp_path, ("numpy",))
    for path, text in files.items():
        path.parent.mkdir(parents=True, exist_ok=True)
        path.write_text(text, encoding="utf-8")
    module = eomgen.load_module(next(iter(files)))
    model = eomgen.compile(eqs)
    rng = np.random.default_rng(5)
    states = np.column_stack([rng.uniform(-1.5, 1.5, 20), rng.uniform(-2, 2, 20)])
    x, v = states[:, 0], states[:, 1]
    for rhs in (module.rhs(0.0, states), model.rhs_batch(0.0, states)):
        np.testing.assert_allclose(rhs[:, 1], _force(x), rtol=1e-13, atol=1e-13)
    names = list(eqs.outputs)
    for y in (module.outputs(0.0, states), model.outputs_batch(0.0, states)):
        np.testing.assert_allclose(y[:, names.index("a")], np.arccosh(1 + x**2), rtol=1e-13)
        np.testing.assert_allclose(y[:, names.index("s")], np.arcsinh(v), rtol=1e-13)


def test_a_constant_outside_the_domain_is_refused(tmp_path: Path) -> None:
    path = tmp_path / "bad.yaml"
    path.write_text(SYSTEM.replace("acosh(1 + x**2)", "x*acosh(1/2)"), encoding="utf-8")
    with pytest.raises(SpecError, match=r"'acosh\(1/2\)' is not a real number"):
        eomgen.load(path)
