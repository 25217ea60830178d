"""Issue 9, found by the second review: derive never overwrites its own system file, a pipe is
not read as a system file, overflowing or badly scaled parameters give numbers or a located
error (never exit 3, never an eigenvalue rounded to 0), a damaged cached library is rebuilt,
and the command line's own errors carry a hint."""

from __future__ import annotations

import os
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from eomgen.check import native
from eomgen.check.runner import _import
from eomgen.cli import main

OSCILLATOR = (
    "name: {name}\nparameters: {{m: 1.0, k: 4.0}}\ncoordinates: [x]\n"
    "kinetic: m/2*x_dot**2\npotential: k/2*x**2\n"
)


def oscillator(folder: Path, name: str = "osc", file: str | None = None) -> Path:
    path = folder / (file or f"{name}.yaml")
    path.parent.mkdir(parents=True, exist_ok=True)
    path.write_text(OSCILLATOR.format(name=name), encoding="utf-8")
    return path


def error_lines(capsys: pytest.CaptureFixture[str]) -> list[str]:
    return capsys.readouterr().err.strip().splitlines()


@pytest.mark.parametrize("target", ["c", "numpy"])
def test_derive_refuses_to_overwrite_its_own_system_file(
    tmp_path: Path, capsys: pytest.CaptureFixture[str], target: str
) -> None:
    suffix = {"c": ".h", "numpy": ".py"}[target]
    system = oscillator(tmp_path, file=f"out/osc/osc{suffix}")
    before = system.read_bytes()
    code = main(["derive", str(system), "-o", str(tmp_path / "out"), "--target", target])
    lines = error_lines(capsys)
    assert code == 2
    assert "would overwrite the system file" in lines[-2] and lines[-1].startswith("  hint: ")
    assert system.read_bytes() == before
    assert sorted(p.name for p in (tmp_path / "out" / "osc").iterdir()) == [system.name]


def test_a_pipe_is_not_read_as_a_system_file(tmp_path: Path) -> None:
    fifo = tmp_path / "pipe.yaml"
    os.mkfifo(fifo)
    done = subprocess.run(
        [sys.executable, "-m", "eomgen.cli", "derive", str(fifo), "-o", str(tmp_path / "out")],
        capture_output=True,
        text=True,
        timeout=120,
        check=False,
    )
    assert done.returncode == 2, done.stderr
    assert "not a regular file" in done.stderr and "hint:" in done.stderr
    assert not (tmp_path / "out").exists()


def test_names_that_differ_only_in_case_are_refused_together(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    upper, lower = oscillator(tmp_path, "FOO"), oscillator(tmp_path, "foo")
    assert main(["derive", str(upper), str(lower), "-o", str(tmp_path / "out"), "-q"]) == 2
    lines = error_lines(capsys)
    assert lines[0].startswith(f"{lower}:1:7: error: ")
    assert f"'FOO' ({upper}:1:7)" in lines[0] and "only in letter case" in lines[0]
    assert not (tmp_path / "out").exists()


@pytest.mark.parametrize(
    "params", [["--param", "m=1e-308"], ["--param", "k=1.7e308", "--param", "m=0.5"]]
)
def test_an_overflowing_linearisation_is_a_located_error(
    tmp_path: Path, capsys: pytest.CaptureFixture[str], params: list[str]
) -> None:
    assert main(["linearize", str(oscillator(tmp_path)), *params]) == 2
    lines = error_lines(capsys)
    assert len(lines) == 2, lines  # no RuntimeWarning before eomgen's own line
    assert "is not finite" in lines[0] and lines[1].startswith("  hint: ")


@pytest.mark.parametrize("m", ["1e-20", "1e-300"])
def test_a_badly_scaled_oscillator_keeps_its_eigenvalues(
    tmp_path: Path, capsys: pytest.CaptureFixture[str], m: str
) -> None:
    """A = [[0, 1], [-k/m, 0]]: λ = ±i sqrt(k/m) however far ‖A‖ is from 1 (the zero
    tolerance scales with the balanced A, not with ‖A‖ = k/m)."""
    assert main(["linearize", str(oscillator(tmp_path)), "--param", f"m={m}"]) == 0
    omega = np.sqrt(4.0 / float(m))
    report = capsys.readouterr().out
    assert f"| -{omega:.6g}i | {omega:.6g} | 0 |" in report
    assert f"| +{omega:.6g}i | {omega:.6g} | 0 |" in report


def test_a_regular_mass_matrix_of_very_different_masses_derives(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    """M = [[1e9, 1e-9], [1e-9, 1e-8]] has determinant 10 > 0: it is regular."""
    path = tmp_path / "scaled.yaml"
    path.write_text(
        "name: scaled\nparameters: {m1: 1.0e9, m2: 1.0e-8}\ncoordinates: [x, y]\n"
        "kinetic: m1/2*x_dot**2 + m2/2*y_dot**2 + m2/10*x_dot*y_dot\n"
        "potential: x**2/2 + y**2/2\n",
        encoding="utf-8",
    )
    assert main(["derive", str(path), "-o", str(tmp_path / "out"), "-q"]) == 0, capsys.readouterr()
    module = _import(tmp_path / "out" / "scaled" / "scaled.py", "scaled_mass")
    x = np.array([0.3, -0.2, 0.0, 0.0])
    mass = np.array([[1e9, 1e-9], [1e-9, 1e-8]])  # ∂²T/∂q̇²
    want = np.linalg.solve(mass, -x[:2])  # F = -∂V/∂q at rest
    np.testing.assert_allclose(module.rhs(0.0, x)[2:], want, rtol=1e-12)


def test_a_sweep_refuses_to_set_the_swept_parameter(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    args = ["sweep", str(oscillator(tmp_path)), "--param", "k", "--from", "1", "--to", "2"]
    assert main([*args, "--set", "k=3"]) == 2
    assert "the parameter the sweep varies" in error_lines(capsys)[0]


def test_a_negative_number_in_exponent_form_is_a_value(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    args = ["sweep", str(oscillator(tmp_path)), "--param", "k", "--from", "-1e-3", "--to", "2"]
    assert main([*args, "--steps", "3"]) == 0
    first = capsys.readouterr().out.splitlines()[1].split()
    assert float(first[0]) == -1e-3


@pytest.mark.parametrize(
    "args",
    [["derive", "--form", "bogus", "x.yaml"], ["bogus"], ["derive"], ["sweep", "--steps", "2.5"]],
)
def test_command_line_errors_have_a_hint(
    capsys: pytest.CaptureFixture[str], args: list[str]
) -> None:
    with pytest.raises(SystemExit) as stopped:
        main(args)
    assert stopped.value.code == 2
    lines = error_lines(capsys)
    assert len(lines) == 2, lines  # no usage block before the error
    assert "error: " in lines[0] and lines[1].startswith("  hint: `eomgen")


def test_a_later_run_does_not_replace_another_systems_folder(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    """foo_hamilton/ of the system foo_hamilton is not the hamilton form of foo; a change of
    a system's own default form (lagrange to multipliers) is still written."""
    out = tmp_path / "out"
    other = oscillator(tmp_path, "foo_hamilton")
    assert main(["derive", str(other), "-o", str(out), "-q"]) == 0
    before = (out / "foo_hamilton" / "foo_hamilton.h").read_bytes()
    assert main(["derive", str(oscillator(tmp_path, "foo")), "--form", "all", "-o", str(out)]) == 2
    lines = error_lines(capsys)
    assert "holds the lagrange form of another system" in lines[-2]
    assert (out / "foo_hamilton" / "foo_hamilton.h").read_bytes() == before
    assert not (out / "foo").exists()
    constrained = (
        other.read_text(encoding="utf-8")
        .replace("[x]", "[x, y]")
        .replace("x_dot**2", "(x_dot**2 + y_dot**2)")
    )
    other.write_text(constrained + "constraints:\n  c: {holonomic: y - x}\n", encoding="utf-8")
    assert main(["derive", str(other), "-o", str(out), "-q"]) == 0
    assert "form multipliers" in (out / "foo_hamilton" / "foo_hamilton.h").read_text()


def test_a_sweep_plot_is_a_png_file(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    args = ["sweep", str(oscillator(tmp_path)), "--param", "k", "--from", "1", "--to", "2"]
    assert main([*args, "--steps", "3", "--plot", str(tmp_path / "s.pdf")]) == 2
    assert "is not a .png file" in error_lines(capsys)[-2]
    assert not (tmp_path / "s.pdf").exists()


def test_a_newline_in_an_output_path_is_printed_escaped(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    out = tmp_path / "a\nb"
    assert main(["derive", str(oscillator(tmp_path)), "-o", str(out)]) == 0
    err = capsys.readouterr().err
    assert "a\\x0ab" in err and all("osc" in ln or "wrote" in ln for ln in err.splitlines())
    assert (out / "osc" / "osc.h").is_file()


def test_a_relative_xdg_cache_home_is_ignored(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    monkeypatch.delenv("EOMGEN_CACHE_DIR", raising=False)
    monkeypatch.setenv("XDG_CACHE_HOME", "relative")
    monkeypatch.setenv("HOME", str(tmp_path))
    monkeypatch.chdir(tmp_path)
    found = native.build_folder.__wrapped__()  # not the folder this process has cached
    assert found == tmp_path / ".cache" / "eomgen" / "native"
    assert not (tmp_path / "relative").exists()


@pytest.mark.parametrize("damage", ["empty", "folder"])
def test_a_damaged_cached_library(tmp_path: Path, damage: str) -> None:
    """An empty library in the user's own cache is rebuilt; a folder in its place is a clear
    error (exit 2). Each check runs in a new process: dlopen remembers a loaded path."""
    system = oscillator(tmp_path)
    cache = tmp_path / "cache"
    env = {**os.environ, "EOMGEN_CACHE_DIR": str(cache)}

    def check() -> subprocess.CompletedProcess[str]:
        command = [sys.executable, "-m", "eomgen.cli", "check", str(system)]
        return subprocess.run(command, capture_output=True, text=True, env=env, check=False)

    assert check().returncode == 0
    (library,) = cache.glob("*.so")
    library.unlink()
    if damage == "empty":
        library.write_bytes(b"")
        assert check().returncode == 0
        assert library.stat().st_size > 0
    else:
        library.mkdir()
        done = check()
        assert done.returncode == 2, done.stderr
        assert "cannot store the compiled library" in done.stderr and "hint:" in done.stderr
