"""Regressions found while writing the user documentation."""

from __future__ import annotations

import textwrap
from pathlib import Path

import numpy as np
import pytest
from conftest import REPO

from eomgen.api import generated_files, load
from eomgen.check.runner import _import, check_system
from eomgen.errors import SpecError


def _write(tmp_path: Path, body: str) -> Path:
    path = tmp_path / "s.yaml"
    path.write_text(textwrap.dedent(body))
    return path


def test_abs_in_the_lagrangian_is_refused_at_its_location(tmp_path: Path) -> None:
    path = _write(
        tmp_path,
        """\
        name: s
        coordinates: [x]
        kinetic: x_dot**2/2
        potential: abs(x)
        """,
    )
    with pytest.raises(SpecError, match="abs\\(\\) and sign\\(\\)") as err:
        load(path)
    assert (err.value.location.line, err.value.location.column) == (4, 12)


def test_coordinate_named_like_a_derived_name_is_refused(tmp_path: Path) -> None:
    path = _write(
        tmp_path,
        """\
        name: s
        coordinates: [x, p_x]
        kinetic: x_dot**2/2 + p_x_dot**2/2
        """,
    )
    with pytest.raises(SpecError, match="clashes with a name eomgen derives from 'x'"):
        load(path)


def test_names_differing_only_in_case_are_refused_with_a_location(tmp_path: Path) -> None:
    path = _write(
        tmp_path,
        """\
        name: s
        parameters: {m: 1.0, M: 2.0}
        coordinates: [x]
        kinetic: (m + M)*x_dot**2/2
        """,
    )
    with pytest.raises(SpecError, match="differ only in letter case") as err:
        load(path)
    assert err.value.location is not None and err.value.location.line == 2


@pytest.mark.parametrize("field,value", [("t_end", "nan"), ("t_end", "inf")])
def test_non_finite_numbers_are_refused(tmp_path: Path, field: str, value: str) -> None:
    path = _write(
        tmp_path,
        f"""\
        name: s
        coordinates: [x]
        kinetic: x_dot**2/2
        checks:
          runs:
            - {{name: r, {field}: {value}}}
        """,
    )
    with pytest.raises(SpecError, match="finite"):
        load(path)


def test_irrational_constants_print_as_c99(tmp_path: Path) -> None:
    path = _write(
        tmp_path,
        """\
        name: s
        coordinates: [x]
        kinetic: x_dot**2/2
        potential: sqrt(2)*x**2 + log(10)*x + 2**x
        checks:
          runs:
            - {name: r, t_end: 1, initial: {x: 0.1}, conserved: {energy: 1e-9}}
        """,
    )
    header = next(
        text
        for p, text in generated_files(load(path).derive(), tmp_path).items()
        if p.suffix == ".h"
    )
    assert "M_SQRT2" not in header and "M_LN" not in header
    assert all(r.passed for r in check_system(load(path)))


def test_constant_dense_mass_matrix_with_batched_parameters() -> None:
    module = _import(REPO / "generated" / "two_mass_relative" / "two_mass_relative.py", "tmr")
    rng = np.random.default_rng(3)
    x = rng.uniform(-1, 1, size=(5, module.NX))
    p = module.DEFAULT_PARAMETERS * rng.uniform(0.5, 1.5, size=(5, module.NP))
    batched = module.rhs(0.0, x, p)
    one_by_one = np.stack([module.rhs(0.0, x[k], p[k]) for k in range(5)])
    np.testing.assert_allclose(batched, one_by_one, rtol=1e-13)


def test_absolute_and_relative_spellings_generate_the_same_bytes(
    monkeypatch: pytest.MonkeyPatch,
) -> None:
    monkeypatch.chdir(REPO)
    relative = load("systems/kepler.yaml").derive()
    absolute = load(REPO / "systems" / "kepler.yaml").derive()
    assert list(generated_files(relative, "g").values()) == list(
        generated_files(absolute, "g").values()
    )
