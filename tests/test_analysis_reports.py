"""generated/analysis/<name>.md regenerates byte for byte from every system file."""

from __future__ import annotations

from pathlib import Path

import pytest
from conftest import REPO, SYSTEMS

from eomgen.analysis.report import analyse, markdown
from eomgen.api import load
from eomgen.cli import main

ANALYSED = [*SYSTEMS, *sorted((REPO / "systems" / "first_order").glob("*.yaml"))]


def test_every_system_has_a_report() -> None:
    reports = {p.stem for p in (REPO / "generated" / "analysis").glob("*.md")}
    assert reports == {p.stem for p in ANALYSED}


@pytest.mark.parametrize("system", ANALYSED, ids=lambda p: p.stem)
def test_report_regenerates_identically(system: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.chdir(REPO)
    text = markdown(analyse(load(system.relative_to(REPO)).model))
    committed = REPO / "generated" / "analysis" / f"{system.stem}.md"
    assert committed.read_text(encoding="utf-8") == text, (
        f"{committed} is stale: run eomgen analyse {system.relative_to(REPO)} -o {committed}"
    )


def test_cli_writes_the_report(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.chdir(REPO)
    out = tmp_path / "kepler.md"
    assert main(["analyse", "systems/kepler.yaml", "-o", str(out)]) == 0
    assert out.read_text() == (REPO / "generated" / "analysis" / "kepler.md").read_text()


def test_cli_error_is_one_located_line(capsys: pytest.CaptureFixture[str], tmp_path: Path) -> None:
    bad = tmp_path / "bad.yaml"
    bad.write_text(
        "name: s\ncoordinates: [x]\nkinetic: x_dot**2/2\nanalysis: {integrals: {F: y}}\n"
    )
    assert main(["analyse", str(bad)]) == 2
    err = capsys.readouterr().err
    assert err.startswith(f"{bad}:4:") and "unknown symbol 'y'" in err
