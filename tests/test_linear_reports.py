"""generated/linear/<system>.md: `eomgen linearize` runs on every system at its default
operating point, and the committed reports regenerate identically; the CLI's errors."""

from __future__ import annotations

from pathlib import Path

import pytest
from conftest import REPO, SYSTEMS

import eomgen
from eomgen.cli import main
from eomgen.linear import linear_report_of

SLOW = {"caldeira_leggett", "transmission_line"}
FIRST_ORDER = sorted((REPO / "systems" / "first_order").glob("*.yaml"))  # fixed-point reports


def test_every_system_has_a_report() -> None:
    reports = {p.stem for p in (REPO / "generated" / "linear").glob("*.md")}
    assert reports == {p.stem for p in [*SYSTEMS, *FIRST_ORDER]}


@pytest.mark.parametrize(
    "system",
    [pytest.param(p, marks=pytest.mark.slow) if p.stem in SLOW else p for p in SYSTEMS]
    + FIRST_ORDER,
    ids=lambda p: p.stem,
)
def test_report_regenerates_identically(system: Path) -> None:
    text = linear_report_of(eomgen.load(system))
    golden = REPO / "generated" / "linear" / f"{system.stem}.md"
    assert golden.read_text(encoding="utf-8") == text, f"{golden} is stale: rerun eomgen linearize"


def test_linearize_refuses_a_point_that_is_not_steady(capsys: pytest.CaptureFixture[str]) -> None:
    assert main(["linearize", str(REPO / "systems/spring_pendulum.yaml"), "--at", "theta=0.3"]) == 2
    err = capsys.readouterr().err
    assert "cannot linearise spring_pendulum about this operating point" in err
    assert "not an equilibrium" in err and "Traceback" not in err


@pytest.mark.parametrize(
    "argv,message",
    [
        (["linearize", "systems/sleigh.yaml", "--at", "u"], "--at expects NAME=VALUE"),
        (["linearize", "systems/sleigh.yaml", "--at", "w=1"], "'w' is not a coordinate"),
        (["linearize", "systems/sleigh.yaml", "--param", "q=1"], "cannot set 'q'"),
        (
            [
                "sweep",
                "systems/sleigh.yaml",
                "--param",
                "m",
                "--from",
                "1",
                "--to",
                "2",
                "--steps",
                "1",
            ],
            "--steps must be at least 2",
        ),
        (
            ["sweep", "systems/sleigh.yaml", "--param", "speed", "--from", "1", "--to", "2"],
            "'speed' is not a parameter of sleigh",
        ),
    ],
)
def test_linear_command_errors(
    argv: list[str],
    message: str,
    capsys: pytest.CaptureFixture[str],
    monkeypatch: pytest.MonkeyPatch,
) -> None:
    monkeypatch.chdir(REPO)
    assert main(argv) == 2
    err = capsys.readouterr().err
    assert message in err and "Traceback" not in err


def test_sweep_prints_the_boundary_and_plots(
    tmp_path: Path, capsys: pytest.CaptureFixture[str], monkeypatch: pytest.MonkeyPatch
) -> None:
    monkeypatch.chdir(REPO)
    picture = tmp_path / "disc.png"
    argv = [
        "sweep",
        "systems/rolling_disc.yaml",
        "--param",
        "theta0_dot",
        "--from",
        "10",
        "--to",
        "13",
        "--steps",
        "4",
        "--plot",
        str(picture),
    ]
    argv += ["--at", "phi=pi/2", "--at", "z=-R", "--at", "theta_dot=theta0_dot"]
    assert main(argv) == 0
    out = capsys.readouterr().out
    boundary = float(out.split("stability boundary: theta0_dot = ")[1].split()[0])
    assert boundary == pytest.approx((9.81 / (3 * 0.025)) ** 0.5, rel=1e-9)
    assert picture.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"


def test_param_reaches_structural_sizes(capsys: pytest.CaptureFixture[str]) -> None:
    """--param N=2 rebuilds the double pendulum: ω² = (g/l)(2 ± √2) at the hanging rest."""
    assert main(["linearize", str(REPO / "systems/n_link_pendulum.yaml"), "--param", "N=2"]) == 0
    out = capsys.readouterr().out
    for omega in ((9.81 * (2 - 2**0.5)) ** 0.5, (9.81 * (2 + 2**0.5)) ** 0.5):
        assert f"| +{omega:.6g}i |" in out


def test_help_explains_the_linear_commands(capsys: pytest.CaptureFixture[str]) -> None:
    for command in ("linearize", "sweep"):
        with pytest.raises(SystemExit):
            main([command, "--help"])
        out = capsys.readouterr().out
        assert "--at" in out and "steady" in out
