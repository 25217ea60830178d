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
