"""Every system in systems/ passes all of its checks (closed forms, invariants, C = NumPy)."""

from __future__ import annotations

from pathlib import Path

import pytest
from conftest import SYSTEMS

from eomgen.api import load
from eomgen.check.runner import check_system


@pytest.mark.parametrize("system", SYSTEMS, ids=lambda p: p.stem)
def test_system_checks_pass(system: Path) -> None:
    results = check_system(load(system))
    failed = [f"{r.check}: {r.error:.3g} > {r.tol:.3g} {r.note}" for r in results if not r.passed]
    assert not failed, failed
    kinds = {r.check.split(":")[0] for r in results}
    assert any(k.startswith("C = NumPy") for k in kinds)
    assert any(k.startswith("NumPy = derived") for k in kinds)
    # every system checks something beyond code agreement
    assert len(results) > 7


def _other_forms() -> list[tuple[Path, str]]:
    """Every non-default form of each constrained system (the hamilton form has its own tests)."""
    from eomgen.derive.forms import applicable_forms, default_form

    pairs = []
    for system in SYSTEMS:
        model = load(system).model
        if model.constrained:
            pairs += [(system, f) for f in applicable_forms(model) if f != default_form(model)]
    return pairs


@pytest.mark.parametrize(("system", "form"), _other_forms(), ids=lambda v: getattr(v, "stem", v))
def test_other_forms_pass_the_same_checks(system: Path, form: str) -> None:
    """The closed forms, invariants and C = NumPy rows hold in the minimal and quasi forms too."""
    results = check_system(load(system), form)
    failed = [f"{r.check}: {r.error:.3g} > {r.tol:.3g} {r.note}" for r in results if not r.passed]
    assert not failed, failed
