"""Shared paths and a hang guard for the test suite."""

from __future__ import annotations

import signal
from collections.abc import Iterator
from contextlib import contextmanager
from pathlib import Path

import pytest

REPO = Path(__file__).resolve().parents[1]
SYSTEMS = sorted((REPO / "systems").glob("*.yaml"))
FIRST_ORDER = sorted((REPO / "systems" / "first_order").glob("*.yaml"))  # ẋ = f(x) files


@pytest.fixture(scope="session")
def repo() -> Path:
    return REPO


@contextmanager
def bounded(seconds: int = 30) -> Iterator[None]:
    """Turn a hang into a failure (SIGALRM after `seconds`): a hang detector around work that
    takes well under a second, not a timing test."""

    def stop(signum: int, frame: object) -> None:
        raise TimeoutError(f"no answer after {seconds} s")

    previous = signal.signal(signal.SIGALRM, stop)
    signal.alarm(seconds)
    try:
        yield
    finally:
        signal.alarm(0)
        signal.signal(signal.SIGALRM, previous)
