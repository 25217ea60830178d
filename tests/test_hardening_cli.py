"""Issue 9, items 7 and 9: the commands on hostile or odd input end with one located error
(exit 2, a hint, nothing written), never an internal error (exit 3) or a traceback; one
invocation writes all of its files or none; abs() in a force linearises correctly."""

from __future__ import annotations

import ast
import importlib.util
import os
import re
import subprocess
import sys
from pathlib import Path
from types import ModuleType

import numpy as np
import pytest

import eomgen
from eomgen import cli
from eomgen.api import generated_files
from eomgen.cli import main
from eomgen.emit.files import write_atomically
from eomgen.errors import SpecError
from eomgen.linear import base_form, linearize
from eomgen.linear.emit import linear_files

REPO = Path(__file__).resolve().parents[1]
OSCILLATOR = (
    "name: {name}\nparameters: {{m: 1, k: 4}}\ncoordinates: [x]\n"
    "kinetic: m/2*x_dot**2\npotential: k/2*x**2\n"
)
CAR = """name: car
parameters:
  m: {value: 1500.0}
  cd: {value: 0.4}
  c: {value: 30.0}
coordinates: [s]
inputs:
  Fx: {channel: true}
kinetic: m/2*s_dot**2
forces:
  s: Fx - cd*s_dot*abs(s_dot)
outputs:
  drag: cd*s_dot*abs(s_dot) + c*sign(s_dot)
"""
SPHERICAL = """name: spherical_pendulum
description: a bob on a rod; theta from the downward vertical, phi the azimuth
parameters: {m: 1.0, l: 1.0, g: 9.81}
coordinates: [theta, phi]
kinetic: m*l**2/2*(theta_dot**2 + sin(theta)**2*phi_dot**2)
potential: -m*g*l*cos(theta)
"""


def write(folder: Path, name: str, text: str) -> Path:
    path = folder / name
    path.write_text(text, encoding="utf-8")
    return path


def located(err: str, path: Path | None = None, line: int | None = None) -> str:
    """The message of the single error of stderr, checked: no traceback, one `error:` line
    (at `path`:`line` when given) followed by a hint."""
    assert "Traceback" not in err and "internal error" not in err, err
    lines = err.splitlines()
    errors = [i for i, text in enumerate(lines) if "error:" in text]
    assert len(errors) == 1, err
    i = errors[0]
    assert i + 1 < len(lines) and lines[i + 1].startswith("  hint: "), err
    if path is not None:
        where = f"{path}:{line}:" if line is not None else f"{path}:"
        assert lines[i].startswith(where), (where, err)
    return lines[i]


def files_under(folder: Path) -> list[Path]:
    return sorted(p for p in folder.rglob("*") if p.is_file())


def _import(path: Path) -> ModuleType:
    spec = importlib.util.spec_from_file_location(path.stem + "_under_test", path)
    assert spec is not None and spec.loader is not None
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


# -- abs() in a force: linearisation (item 7) ----------------------------------------------------


@pytest.fixture(scope="module")
def car(tmp_path_factory: pytest.TempPathFactory) -> tuple[eomgen.System, Path]:
    folder = tmp_path_factory.mktemp("car")
    return eomgen.load(write(folder, "car.yaml", CAR)), folder


def _finite_differences(
    module: ModuleType, x: np.ndarray, p: np.ndarray, u: np.ndarray
) -> np.ndarray:
    """∂rhs/∂x by central differences with steps h_j = 1e-6 max(1, |x_j|)."""
    columns = []
    for j in range(len(x)):
        h = 1e-6 * max(1.0, abs(x[j]))
        step = np.zeros(len(x))
        step[j] = h
        ahead = module.rhs(0.0, x + step, p, u)
        behind = module.rhs(0.0, x - step, p, u)
        columns.append((np.asarray(ahead) - np.asarray(behind)) / (2 * h))
    return np.array(columns).T


def test_abs_in_a_force_linearises_like_finite_differences(
    car: tuple[eomgen.System, Path],
) -> None:
    system, folder = car
    eqs = system.derive("lagrange")
    files = generated_files(eqs, folder / "code")
    write_atomically(files)
    module = _import(folder / "code" / "car" / "car.py")
    p = np.array(eqs.parameter_defaults)
    for speed in (12.5, -7.0):  # both sides of the kink
        x, u = np.array([3.0, speed]), np.array([500.0])
        lin = linearize(eqs, x, p, u)
        # s_ddot = (Fx - cd v|v|)/m is quadratic in v on each side, so the central difference
        # has no truncation error; rounding leaves ~eps |rhs| / h ~ 1e-16 * 0.3 / 1e-5: 1e-11
        assert np.allclose(lin.a, _finite_differences(module, x, p, u), rtol=0, atol=1e-9)
        assert lin.a[1, 1] == pytest.approx(-2 * 0.4 * abs(speed) / 1500.0, rel=1e-14)
        # d drag/dx: 2 cd |v| (the sign term has no derivative off its kink)
        drag = lin.output_names.index("drag")
        assert lin.c[drag, 1] == pytest.approx(2 * 0.4 * abs(speed), rel=1e-14)
        # the emitted linear form gives the same matrices
        linear = linear_files(system.derive(base_form(system)), folder / "linear")
        write_atomically(linear)
        emitted = _import(folder / "linear" / "car_linear" / "car_linear.py")
        a, _, c, _ = emitted.matrices(0.0, x, p, u)
        assert np.allclose(a, lin.a, rtol=1e-14, atol=0) and np.allclose(c, lin.c, rtol=1e-14)


def test_a_point_on_a_kink_is_a_located_error(
    car: tuple[eomgen.System, Path], capsys: pytest.CaptureFixture[str]
) -> None:
    _, folder = car
    source = folder / "car.yaml"
    # the force cd v|v| is differentiable at v = 0, but the output's c sign(v) jumps there
    assert main(["linearize", str(source), "--at", "s_dot=0"]) == 2
    message = located(capsys.readouterr().err, source, 13)
    assert "output drag has no derivative" in message and "sign(s_dot)" in message


def test_a_force_differentiable_at_its_kink_is_linearised(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    source = write(
        tmp_path,
        "car.yaml",
        CAR.replace("  drag: cd*s_dot*abs(s_dot) + c*sign(s_dot)\n", "  drag: s_dot*abs(s_dot)\n"),
    )
    assert main(["linearize", str(source), "--at", "s_dot=0", "--matrices"]) == 0
    out = capsys.readouterr().out
    # d(v|v|)/dv = 2|v| = 0 (NumPy pads "0." to " 0." when some entry prints as "-0.")
    assert re.search(r"A = \[\[ ?0\., +1\.\],", out) and "C = [[0., 0.]" in out


def test_derive_linear_with_abs_writes_no_derivative_terms(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    source = write(tmp_path, "car.yaml", CAR)
    assert main(["derive", "--form", "linear", str(source), "-o", str(tmp_path / "out")]) == 0
    code = (tmp_path / "out" / "car_linear" / "car_linear.py").read_text(encoding="utf-8")
    tree = ast.parse(code)
    called = {
        node.func.attr if isinstance(node.func, ast.Attribute) else getattr(node.func, "id", "")
        for node in ast.walk(tree)
        if isinstance(node, ast.Call)
    }
    names = {node.id for node in ast.walk(tree) if isinstance(node, ast.Name)}
    assert not {"Derivative", "Subs", "re", "im"} & (called | names)
    assert "sign" in called


# -- operating points ---------------------------------------------------------------------------


def test_spherical_pendulum_default_point_meets_a_singular_mass_matrix(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    source = write(tmp_path, "spherical.yaml", SPHERICAL)
    assert main(["linearize", str(source)]) == 2
    message = located(capsys.readouterr().err)
    assert "tried rest: the mass matrix is singular there" in message
    # a steady conical motion: phi_dot² = g/(l cos theta)
    steady = ["--at", "theta=1", "--at", "phi_dot=sqrt(g/(l*cos(1)))"]
    assert main(["linearize", str(source), *steady]) == 0
    assert "steady motion" in capsys.readouterr().out
    assert main(["linearize", str(source), "--at", "theta=0"]) == 2
    assert "singular" in located(capsys.readouterr().err)


def test_a_first_run_with_imaginary_initial_values_is_skipped(
    capsys: pytest.CaptureFixture[str], monkeypatch: pytest.MonkeyPatch
) -> None:
    """sleigh's w0 = sqrt(...) is imaginary at m = 1: the sweep uses the other candidates."""
    monkeypatch.chdir(REPO)
    args = ["sweep", "systems/sleigh.yaml", "--param", "m", "--from", "1", "--to", "2"]
    assert main([*args, "--steps", "3"]) == 0
    assert "no stability boundary" in capsys.readouterr().out


@pytest.mark.parametrize(
    ("args", "message"),
    [
        (["--at", "x=sqrt(-k)"], "x = sqrt(-k) is"),
        (["--at", "x=1", "--at", "x=2"], "--at gives 'x' twice"),
        (["--set", "k=1", "--set", "k=2"], "--set gives 'k' twice"),
    ],
)
def test_bad_operating_points(
    tmp_path: Path, capsys: pytest.CaptureFixture[str], args: list[str], message: str
) -> None:
    source = write(tmp_path, "osc.yaml", OSCILLATOR.format(name="osc"))
    assert main(["linearize", str(source), *args]) == 2
    assert message in located(capsys.readouterr().err)


@pytest.mark.parametrize(
    ("args", "message"),
    [
        (["--from", "nan", "--to", "1"], "--from must be a finite number"),
        (["--from", "0", "--to", "inf"], "--to must be a finite number"),
        (["--from", "0", "--to", "1", "--steps", "100000000"], "--steps must be at most"),
    ],
)
def test_bad_sweeps(
    tmp_path: Path, capsys: pytest.CaptureFixture[str], args: list[str], message: str
) -> None:
    source = write(tmp_path, "osc.yaml", OSCILLATOR.format(name="osc"))
    assert main(["sweep", str(source), "--param", "k", *args]) == 2
    assert message in located(capsys.readouterr().err)


# -- checks (items 7.3, 7.4) --------------------------------------------------------------------


def test_modes_frequency_with_t_is_located(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    text = (
        OSCILLATOR.format(name="modes")
        + "checks:\n  modes: {index: n, frequency: sqrt(k/m) + t, tol: 1e-6}\n"
    )
    source = write(tmp_path, "modes.yaml", text)
    assert main(["check", str(source)]) == 2
    assert "unknown symbol 't'" in located(capsys.readouterr().err, source, 7)


def test_nan_initial_value_names_the_run_and_the_value(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    text = (
        OSCILLATOR.format(name="nan_start").replace("k: 4}", "k: 4, a: 1}")
        + "checks:\n  runs:\n    - name: bad start\n      t_end: 1\n"
        + "      parameters: {a: -1}\n      initial: {x: sqrt(a)}\n"
    )
    source = write(tmp_path, "nan.yaml", text)
    assert main(["check", str(source)]) == 2
    message = located(capsys.readouterr().err, source, 11)
    assert "initial value x = sqrt(a) of run 'bad start' is nan" in message


# -- output paths (item 7.2) --------------------------------------------------------------------


@pytest.fixture
def osc(tmp_path: Path) -> Path:
    return write(tmp_path, "osc.yaml", OSCILLATOR.format(name="osc"))


def _blocked(tmp_path: Path) -> Path:
    blocker = tmp_path / "blocker"
    blocker.write_text("a file, not a folder\n", encoding="utf-8")
    return blocker


@pytest.mark.parametrize(
    ("command", "option", "target"),
    [
        (["derive"], "-o", "blocker"),  # -o is an existing file
        (["derive"], "-o", "blocker/sub"),  # below a file: root cannot write there either
        (["derive"], "-o", "x" * 300),  # a name over the file system's 255 bytes
        (["derive"], "-o", "/proc/eomgen-out"),  # a folder nobody can create
        (["linearize"], "-o", "."),  # a folder where a file is wanted
        (["linearize"], "-o", "blocker/report.md"),
        (["analyse"], "-o", "blocker/report.md"),
        (["analyse"], "-o", "."),
        (["sweep"], "--plot", "."),
        (["sweep"], "--plot", "blocker/sweep.png"),
        (["check"], "--plot", "blocker/pictures"),
    ],
)
def test_unwritable_outputs(
    tmp_path: Path,
    osc: Path,
    capsys: pytest.CaptureFixture[str],
    monkeypatch: pytest.MonkeyPatch,
    command: list[str],
    option: str,
    target: str,
) -> None:
    monkeypatch.chdir(tmp_path)
    _blocked(tmp_path)
    before = files_under(tmp_path)
    sweep = ["--param", "k", "--from", "1", "--to", "2", "--steps", "3"]
    extra = sweep if command == ["sweep"] else []
    assert main([*command, str(osc), *extra, option, target]) == 2
    message = located(capsys.readouterr().err)
    assert f"{option}: cannot write" in message, message
    assert files_under(tmp_path) == before  # nothing written, no temporaries left


def test_over_long_system_name_is_an_output_error(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    name = "a" * 254  # the folder fits in 255 bytes, <name>.py and <name>.h do not
    source = write(tmp_path, "long.yaml", OSCILLATOR.format(name=name))
    status = main(["derive", str(source), "-o", str(tmp_path / "out")])
    message = located(capsys.readouterr().err)
    assert status == 2
    assert "name" in message
    assert not (tmp_path / "out").exists()


def test_non_utf8_file_names_are_printed_escaped(tmp_path: Path) -> None:
    """A file name with a byte that is not UTF-8 (\\xff): derived, and its error messages
    printed with the byte escaped, in a real process whose stdout is ASCII."""
    folder = os.fsencode(tmp_path)
    good = os.path.join(folder, b"osc\xff.yaml")
    bad = os.path.join(folder, b"bad\xff.yaml")
    with open(good, "wb") as handle:
        handle.write(OSCILLATOR.format(name="osc").encode())
    with open(bad, "wb") as handle:
        handle.write(b"name: bad\ncoordinates: [x]\nkinetic: x_dot: 2\n")
    env = {**os.environ, "PYTHONIOENCODING": "ascii", "LC_ALL": "C"}
    run = subprocess.run(
        [sys.executable, "-m", "eomgen.cli", "derive", good, "-o", os.path.join(folder, b"out")],
        capture_output=True,
        env=env,
        check=False,
    )
    assert run.returncode == 0, run.stderr
    assert b"Traceback" not in run.stderr
    run = subprocess.run(
        [sys.executable, "-m", "eomgen.cli", "derive", bad, "-o", os.path.join(folder, b"out")],
        capture_output=True,
        env=env,
        check=False,
    )
    assert run.returncode == 2 and b"bad\\xff.yaml:3:" in run.stderr, run.stderr


# -- output integrity (item 9) ------------------------------------------------------------------


def test_one_invocation_writes_all_systems_or_none(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    first = write(tmp_path, "a.yaml", OSCILLATOR.format(name="first"))
    second = write(tmp_path, "b.yaml", OSCILLATOR.format(name="second"))
    out = tmp_path / "out"
    out.mkdir()
    (out / "second").write_text("blocks the second system's folder\n", encoding="utf-8")
    assert main(["derive", str(first), str(second), "-o", str(out)]) == 2
    message = located(capsys.readouterr().err)
    assert "-o: cannot write" in message and "second" in message
    assert sorted(p.name for p in out.iterdir()) == ["second"]  # first/ was not written


def test_write_atomically_cleans_up_after_a_failure(tmp_path: Path) -> None:
    (tmp_path / "blocker").write_text("x", encoding="utf-8")
    files: dict[Path, str | bytes] = {
        tmp_path / "new" / "deep" / "a.txt": "a",
        tmp_path / "b.txt": b"b",
        tmp_path / "blocker" / "c.txt": "c",
    }
    with pytest.raises(SpecError, match="cannot write"):
        write_atomically(files, "-o")
    assert sorted(p.name for p in tmp_path.iterdir()) == ["blocker"]


def test_two_systems_with_one_name_are_refused(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    first = write(tmp_path, "a.yaml", OSCILLATOR.format(name="same"))
    second = write(tmp_path, "b.yaml", OSCILLATOR.format(name="same"))
    out = tmp_path / "out"
    assert main(["derive", str(first), str(second), "-o", str(out)]) == 2
    message = located(capsys.readouterr().err, second, 1)  # at the value of `name:`
    assert f"{first}:1:7" in message
    assert main(["check", str(first), str(second), "--plot", str(tmp_path / "pics")]) == 2
    assert f"{first}:1:7" in located(capsys.readouterr().err, second, 1)
    assert not out.exists() and not (tmp_path / "pics").exists()


def test_a_form_folder_beside_a_system_of_that_name_is_refused(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    plain = write(tmp_path, "a.yaml", OSCILLATOR.format(name="foo"))
    other = write(tmp_path, "b.yaml", OSCILLATOR.format(name="foo_hamilton"))
    out = tmp_path / "out"
    assert main(["derive", "--form", "all", str(plain), str(other), "-o", str(out)]) == 2
    message = located(capsys.readouterr().err, other, 1)
    assert "foo_hamilton/" in message and "hamilton form of 'foo'" in message
    assert not out.exists()


# -- interrupts and pipes (item 8) --------------------------------------------------------------


def test_interrupt_exits_130_without_a_traceback(
    osc: Path, capsys: pytest.CaptureFixture[str], monkeypatch: pytest.MonkeyPatch
) -> None:
    def interrupted(args: object) -> int:
        raise KeyboardInterrupt

    monkeypatch.setitem(cli.COMMANDS, "analyse", interrupted)
    assert main(["analyse", str(osc)]) == 130
    err = capsys.readouterr().err
    assert "Traceback" not in err and "interrupted" in err


def test_a_closed_pipe_is_quiet(tmp_path: Path) -> None:
    """`eomgen analyse ... | head -1`: the reader is gone before eomgen writes."""
    source = write(tmp_path, "osc.yaml", OSCILLATOR.format(name="osc"))
    command = [sys.executable, "-m", "eomgen.cli", "analyse", str(source)]
    proc = subprocess.Popen(command, stdout=subprocess.PIPE, stderr=subprocess.PIPE, cwd=tmp_path)
    assert proc.stdout is not None and proc.stderr is not None
    proc.stdout.close()  # no reader: the first write fails with EPIPE
    err = proc.stderr.read()
    assert proc.wait() == 141
    assert b"Traceback" not in err and b"Error" not in err, err


def test_at_of_an_input_channel_that_holds_no_equilibrium_is_a_clear_error(
    car: tuple[eomgen.System, Path], capsys: pytest.CaptureFixture[str]
) -> None:
    """At rest only Fx = 0 balances the car: Fx = 100 accelerates it at 100/m."""
    _, folder = car
    assert main(["linearize", str(folder / "car.yaml"), "--at", "Fx=100"]) == 2
    err = capsys.readouterr().err
    assert "with Fx = 100: s_dot' = 0.0666667 at the operating point" in located(err)
    assert "hint: these inputs hold the state: --at Fx=0.0" in err


def test_a_large_speed_is_not_on_the_kink(car: tuple[eomgen.System, Path]) -> None:
    system, _ = car
    eqs = system.derive("lagrange")
    p = np.array(eqs.parameter_defaults)
    lin = linearize(eqs, np.array([0.0, 1e150]), p, np.array([0.0]))
    assert lin.a[1, 1] == pytest.approx(-2 * 0.4 * 1e150 / 1500.0, rel=1e-14)


def test_a_billion_samples_is_refused(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    text = (
        OSCILLATOR.format(name="many")
        + "checks:\n  runs:\n    - name: dense\n      t_end: 1\n      samples: 1000000000\n"
        + "      initial: {x: 1}\n"
    )
    source = write(tmp_path, "many.yaml", text)
    assert main(["check", str(source)]) == 2
    assert "samples" in located(capsys.readouterr().err, source)


@pytest.mark.parametrize("command", [["analyse"], ["linearize"]])
def test_an_output_over_the_system_file_is_refused(
    osc: Path, capsys: pytest.CaptureFixture[str], command: list[str]
) -> None:
    before = osc.read_bytes()
    assert main([*command, str(osc), "-o", str(osc)]) == 2
    assert "is the system file itself" in located(capsys.readouterr().err)
    assert osc.read_bytes() == before
