"""The cyclic garbage collector is paused while eomgen derives, emits and linearises, and left
as the caller had it afterwards (eomgen.collector)."""

from __future__ import annotations

import gc
from collections.abc import Iterator

import pytest
from conftest import REPO

import eomgen
from eomgen.collector import cycles_collected_after
from eomgen.emit.render import render

SLEIGH = REPO / "systems" / "sleigh.yaml"


@pytest.fixture
def collector_state() -> Iterator[None]:
    enabled = gc.isenabled()
    yield
    if enabled:
        gc.enable()
    else:
        gc.disable()


def test_the_collector_is_off_inside_and_on_again_after(collector_state: None) -> None:
    seen: list[bool] = []

    @cycles_collected_after
    def work() -> int:
        seen.append(gc.isenabled())
        return 3

    gc.enable()
    assert work() == 3
    assert seen == [False] and gc.isenabled()


def test_a_caller_who_disabled_the_collector_keeps_it_disabled(collector_state: None) -> None:
    gc.disable()
    eqs = eomgen.load(SLEIGH).derive()
    render(eqs)
    assert not gc.isenabled()


def test_an_error_inside_enables_the_collector_again(collector_state: None) -> None:
    @cycles_collected_after
    def failing() -> None:
        raise RuntimeError("inside")

    gc.enable()
    with pytest.raises(RuntimeError, match="inside"):
        failing()
    assert gc.isenabled()


def test_no_collection_runs_while_render_works_and_the_collector_is_on_after(
    collector_state: None,
) -> None:
    gc.enable()
    calls: list[bool] = []

    def watch(phase: str, info: dict[str, int]) -> None:
        calls.append(phase == "start")

    eqs = eomgen.load(REPO / "systems" / "n_link_pendulum.yaml", {"N": 6}).derive()
    gc.callbacks.append(watch)
    try:
        render(eqs)  # allocates well past the collector's thresholds
    finally:
        gc.callbacks.remove(watch)
    assert not calls  # no collection ran inside
    assert gc.isenabled()
