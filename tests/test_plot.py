"""`eomgen check --plot DIR`: one PNG per run, with the panels the run asks for."""

from __future__ import annotations

import os
import stat
from pathlib import Path

import pytest

from eomgen.api import load
from eomgen.check.plot import plot_run
from eomgen.check.runner import Checker, check_system
from eomgen.cli import main
from eomgen.errors import SpecError

OSCILLATOR = """\
name: oscillator
parameters: {m: 2.0, k: 8.0, A: 0.5}
coordinates: [x]
kinetic: m/2*x_dot**2
potential: k/2*x**2
checks:
  runs:
    - name: sine, with a phase portrait
      t_end: 3
      initial: {x: 0, x_dot: A*sqrt(k/m)}
      plot: [[x, x_dot]]
      expect:
        x: A*sin(sqrt(k/m)*t)
        energy: {value: k*A**2/2, tol: 1e-9}
        x_dot: {value: A*sqrt(k/m)*cos(sqrt(k/m)*t), from: 1, to: 2, tol: 1e-8}
    - name: sine, with a phase portrait
      t_end: 1
      initial: {x: A}
"""
PNG = b"\x89PNG\r\n\x1a\n"


def write(tmp_path: Path, text: str) -> Path:
    path = tmp_path / "oscillator.yaml"
    path.write_text(text, encoding="utf-8")
    return path


def test_panels_follow_the_run(tmp_path: Path) -> None:
    system = load(write(tmp_path, OSCILLATOR))
    checker = Checker(system, system.derive(), tmp_path / "code")
    first, second = (checker.integrate(run) for run in system.spec.checks.runs)
    path, titles = plot_run(checker, first, tmp_path / "plots")
    assert titles[0].startswith("path")
    assert [t.split(" = ")[0] for t in titles[1:4]] == ["x", "energy", "x_dot"]
    assert titles[4].startswith("|computed − expected|")
    assert path.read_bytes()[:8] == PNG
    # a run without expectations shows the coordinates; equal run names do not collide
    other, titles = plot_run(checker, second, tmp_path / "plots")
    assert titles == ["x"]
    assert other != path and other.parent == path.parent
    assert sorted(p.name for p in path.parent.iterdir()) == [
        "1-sine-with-a-phase-portrait.png",
        "2-sine-with-a-phase-portrait.png",
    ]


def test_cli_writes_the_pictures(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    source = write(tmp_path, OSCILLATOR)
    assert main(["check", str(source), "--plot", str(tmp_path / "pics")]) == 0
    files = sorted((tmp_path / "pics" / "oscillator").glob("*.png"))
    assert len(files) == 2 and all(f.read_bytes()[:8] == PNG for f in files)
    assert not list((tmp_path / "pics").rglob("*.tmp"))
    assert "plots of oscillator in" in capsys.readouterr().err


@pytest.mark.parametrize(
    ("plot", "where", "message"),
    [
        ("plot: x", (11, 13), "'plot' must be a list of [horizontal, vertical] pairs"),
        ("plot: [[x, x_dot, t]]", (11, 14), "each entry of 'plot' is a pair"),
    ],
)
def test_bad_plot_key_is_located(
    tmp_path: Path, plot: str, where: tuple[int, int], message: str
) -> None:
    path = write(tmp_path, OSCILLATOR.replace("plot: [[x, x_dot]]", plot))
    with pytest.raises(SpecError) as info:
        load(path)
    assert message in info.value.message
    assert info.value.location is not None
    assert (info.value.location.line, info.value.location.column) == where


def test_written_files_get_the_usual_mode(tmp_path: Path) -> None:
    """Atomic writes go through mkstemp (mode 0600); the result must be 0666 less the umask."""
    old = os.umask(0o022)
    try:
        source = write(tmp_path, OSCILLATOR)
        assert main(["derive", str(source), "-o", str(tmp_path / "gen"), "-q"]) == 0
        assert main(["check", str(source), "--plot", str(tmp_path / "pics")]) == 0
    finally:
        os.umask(old)
    written = [*(tmp_path / "gen").rglob("*.*"), *(tmp_path / "pics").rglob("*.png")]
    assert len(written) == 4
    assert {stat.S_IMODE(f.stat().st_mode) for f in written} == {0o644}


def test_unknown_plot_quantity_is_an_error_without_plot_too(tmp_path: Path) -> None:
    path = write(tmp_path, OSCILLATOR.replace("plot: [[x, x_dot]]", "plot: [[x, zz]]"))
    with pytest.raises(SpecError) as info:
        check_system(load(path))
    assert "unknown symbol 'zz'" in info.value.message
    assert info.value.location is not None
    assert (info.value.location.line, info.value.location.column) == (11, 18)
