"""Shared paths for the test suite."""

from __future__ import annotations

from pathlib import Path

import pytest

REPO = Path(__file__).resolve().parents[1]
SYSTEMS = sorted((REPO / "systems").glob("*.yaml"))
FIRST_ORDER = sorted((REPO / "systems" / "first_order").glob("*.yaml"))  # ẋ = f(x) files


@pytest.fixture(scope="session")
def repo() -> Path:
    return REPO
