"""Issue 9, found by the second review of hostile input files: a short literal with a huge
exponent, control characters in the file, YAML anchors and tags before a value, power towers
and high powers in a constraint, non-decimal integers, lone surrogates and a mode index named
after a state each end in one located error or in equations, quickly."""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

import pytest
import sympy
from conftest import bounded

from eomgen.cli import main
from eomgen.derive.trig import trig_reduce

OSCILLATOR = "name: osc\nparameters: {m: 1.0, k: 4.0}\ncoordinates: [x]\n"


def write(folder: Path, text: str, name: str = "system.yaml") -> Path:
    path = folder / name
    path.write_text(text, encoding="utf-8")
    return path


def single_error(capsys: pytest.CaptureFixture[str]) -> str:
    lines = capsys.readouterr().err.strip().splitlines()
    assert len(lines) == 2 and lines[1].startswith("  hint: "), lines
    return lines[0]


@pytest.mark.parametrize(
    ("body", "where", "too"),
    [
        ("kinetic: x_dot**2/2 + 1e999999999*x\n", "4:23", "large"),
        ("kinetic: x_dot**2/2 + 1.5e-999999999*x\n", "4:23", "small"),
        ("kinetic: x_dot**2/2\npotential: 1e9_999_999*x\n", "5:12", "large"),
    ],
)
def test_a_literal_with_a_huge_exponent_is_refused_at_once(
    tmp_path: Path, body: str, where: str, too: str
) -> None:
    """Fraction('1e999999999') would build 10**999999999 (minutes, uninterruptible): the
    exponent is read first. A new process, so that a regression times out instead of hanging."""
    path = write(tmp_path, OSCILLATOR + body)
    done = subprocess.run(
        [sys.executable, "-m", "eomgen.cli", "derive", str(path), "-o", str(tmp_path / "out")],
        capture_output=True,
        text=True,
        timeout=60,
        check=False,
    )
    assert done.returncode == 2, done.stderr
    assert done.stderr.startswith(f"{path}:{where}: error: number ")
    assert f"is too {too} for a double" in done.stderr


@pytest.mark.parametrize(
    ("raw", "where", "code"),
    [
        (b"name: a\ncoordinates: [x]\nkinetic: x_dot**2\x0c\n", "3:18", "000C"),
        (b"name: a\ncoordinates: [x]\nkinetic: x_dot\x00**2\n", "3:15", "0000"),
        (b"name: a\ncoordinates: [x]\x7f\n", "2:17", "007F"),
        ("name: a\ncoordinates: [x\x9b]\n".encode(), "2:16", "009B"),
        ("name: a\n".encode("utf-16-le"), "1:2", "0000"),
    ],
)
def test_a_control_character_in_the_file_is_located(
    tmp_path: Path, capsys: pytest.CaptureFixture[str], raw: bytes, where: str, code: str
) -> None:
    path = tmp_path / "control.yaml"
    path.write_bytes(raw)
    assert main(["derive", str(path), "-o", str(tmp_path / "out")]) == 2
    assert single_error(capsys) == f"{path}:{where}: error: the file contains the control " + (
        f"character U+{code}"
    )


@pytest.mark.parametrize(
    ("line", "column"),
    [
        ("kinetic: &k m*x_dot**2 + xx", 26),
        ("kinetic: &k\n  m*x_dot**2 + xx", 16),
        ('kinetic: &k "m*x_dot**2 + xx"', 27),
    ],
)
def test_an_anchor_before_a_value_does_not_shift_its_locations(
    tmp_path: Path, capsys: pytest.CaptureFixture[str], line: str, column: int
) -> None:
    path = write(tmp_path, OSCILLATOR + line + "\n")
    assert main(["derive", str(path), "-o", str(tmp_path / "out")]) == 2
    row = 4 + line.count("\n")
    assert single_error(capsys) == f"{path}:{row}:{column}: error: unknown symbol 'xx'"


@pytest.mark.parametrize(
    ("text", "where", "tag"),
    [
        ("name: osc\ncoordinates: [x]\nkinetic: !!str m*x_dot**2\n", "3:10", "!!str"),
        ("name: osc\ncoordinates: !custom [x]\nkinetic: x_dot**2\n", "2:14", "!custom"),
    ],
)
def test_a_yaml_tag_is_refused_where_it_is(
    tmp_path: Path, capsys: pytest.CaptureFixture[str], text: str, where: str, tag: str
) -> None:
    path = write(tmp_path, text)
    assert main(["derive", str(path), "-o", str(tmp_path / "out")]) == 2
    assert single_error(capsys).startswith(f"{path}:{where}: error: YAML tag '{tag}'")


def test_a_duplicate_anchor_names_both_places(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    path = write(tmp_path, OSCILLATOR + "kinetic: &v m*x_dot**2/2\npotential: &v k*x**2/2\n")
    assert main(["derive", str(path), "-o", str(tmp_path / "out")]) == 2
    message = single_error(capsys)
    assert message.startswith(f"{path}:5:")
    assert message.endswith("YAML syntax: the anchor 'v' is defined twice (first at line 4)")


def test_a_second_byte_order_mark_is_named(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    """Two concatenated files: the second mark would be read into the key '\ufeffname',
    which prints exactly like 'name'."""
    path = tmp_path / "twice.yaml"
    path.write_bytes(b"\xef\xbb\xbf\xef\xbb\xbfname: osc\ncoordinates: [x]\nkinetic: x_dot**2\n")
    assert main(["derive", str(path), "-o", str(tmp_path / "out")]) == 2
    assert single_error(capsys) == (
        f"{path}:1:2: error: the file contains a byte-order mark (U+FEFF) after its start"
    )
    path.write_bytes(b"\xef\xbb\xbfname: osc\ncoordinates: [x]\nkinetic: x_dot**2\n")
    assert main(["derive", str(path), "-o", str(tmp_path / "out"), "-q"]) == 0


def test_a_tower_of_variable_powers_is_refused(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    """Each derivative of x**f repeats f: a tower of 40 grows as 2**40."""
    tower = "**".join(["x"] * 40) + "**2"
    path = write(tmp_path, OSCILLATOR + f"kinetic: m/2*x_dot**2\npotential: {tower}\n")
    assert main(["derive", str(path), "-o", str(tmp_path / "out")]) == 2
    assert "nests more than 4 powers with variable exponents" in single_error(capsys)
    fine = write(tmp_path, OSCILLATOR + "kinetic: m/2*x_dot**2\npotential: x**x**x**x\n", "ok.yaml")
    assert main(["derive", str(fine), "-o", str(tmp_path / "out"), "-q"]) == 0


def test_trig_reduction_leaves_a_high_power_alone() -> None:
    """(x + 1)**999 would be expanded into a polynomial of 1000 terms per product: the reduction
    (a simplification only) gives the expression back instead of taking minutes."""
    x, a = sympy.symbols("x a")
    expr = (x + 1) ** 999 * sympy.sin(a) ** 2 + sympy.cos(a) ** 2
    with bounded(20):
        assert trig_reduce(expr) is expr
    assert trig_reduce(sympy.sin(a) ** 2 + sympy.cos(a) ** 2) == 1


@pytest.mark.parametrize("number", ["0x10", "0o17", "0b101"])
def test_integers_are_decimal(
    tmp_path: Path, capsys: pytest.CaptureFixture[str], number: str
) -> None:
    path = write(tmp_path, OSCILLATOR + f"kinetic: {number}*x_dot**2\n")
    assert main(["derive", str(path), "-o", str(tmp_path / "out")]) == 2
    assert single_error(capsys) == f"{path}:4:10: error: '{number}' is not a decimal number"


def test_a_lone_surrogate_escape_is_named(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    path = write(tmp_path, OSCILLATOR + 'kinetic: m/2*x_dot**2\noutputs: {y: "x + \\ud800"}\n')
    assert main(["derive", str(path), "-o", str(tmp_path / "out")]) == 2
    message = single_error(capsys)
    assert message.startswith(f"{path}:5:19: error: U+D800 LONE SURROGATE is not allowed")


def test_a_mode_index_named_after_a_coordinate_is_refused(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    text = OSCILLATOR + (
        "kinetic: m/2*x_dot**2\npotential: k/2*x**2\n"
        "checks:\n  modes: {index: x, frequency: sqrt(k/m)}\n"
    )
    assert main(["check", str(write(tmp_path, text))]) == 2
    lines = capsys.readouterr().err.strip().splitlines()
    assert "the mode index 'x' is already a name of the system" in lines[-2]
    assert (
        main(["check", str(write(tmp_path, text.replace("index: x", "index: j"), "j.yaml"))]) == 0
    )
