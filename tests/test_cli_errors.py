"""The command line on bad input: exit 2, one `file:line:col: error:` line and a hint, no
traceback, and nothing written; `derive --check` exit codes; the help texts."""

from __future__ import annotations

import re
import subprocess
import sys
from pathlib import Path

import pytest

from eomgen.cli import main

GOOD = "name: good\nparameters: {m: 1, k: 2}\ncoordinates: [x]\nkinetic: m/2*x_dot**2\npotential: k/2*x**2\n"
GOOD2 = "name: other\nparameters: {m: 2}\ncoordinates: [r]\nkinetic: m/2*r_dot**2\n"
ERROR_LINE = re.compile(r"^(?P<file>.+):(?P<line>\d+):(?P<col>\d+): error: (?P<message>.+)$")

# (id, file text, line, column, part of the message, part of the hint)
BAD = [
    (
        "yaml",
        "name: bad\ncoordinates: [x]\nkinetic: x_dot: 2\n",
        3,
        15,
        "YAML syntax",
        "quote expressions",
    ),
    (
        "unknown key",
        "name: bad\ncoordinates: [x]\nlagrangain: x_dot**2\n",
        3,
        1,
        "unknown key 'lagrangain'",
        "did you mean 'lagrangian'?",
    ),
    (
        "unknown symbol",
        "name: bad\nparameters: {m: 1}\ncoordinates: [x]\nkinetic: m/2*x_dot**2 + zz\n",
        4,
        25,
        "unknown symbol 'zz'",
        "declare it",
    ),
    (
        "not quadratic",
        "name: bad\nparameters: {m: 1}\ncoordinates: [q]\nkinetic: m/2*q_dot**4\n",
        4,
        10,
        "not quadratic in the speeds",
        "powers of the *_dot terms",
    ),
    (
        "singular",
        "name: bad\nparameters: {m: 1}\ncoordinates: [x, y]\nkinetic: m/2*x_dot**2\n",
        4,
        10,
        "coordinate 'y' has no kinetic energy",
        "y_dot",
    ),
    ("empty", "", 1, 1, "the file is empty", "name: mysystem"),
]


def write(folder: Path, name: str, text: str) -> Path:
    path = folder / name
    path.write_text(text, encoding="utf-8")
    return path


def one_error(stderr: str) -> tuple[re.Match[str], str]:
    """The single `error:` line of stderr (as a match) and the line after it."""
    assert "Traceback" not in stderr
    lines = stderr.splitlines()
    errors = [i for i, line in enumerate(lines) if "error:" in line]
    assert len(errors) == 1, stderr
    i = errors[0]
    match = ERROR_LINE.match(lines[i])
    assert match, lines[i]
    assert i + 1 < len(lines) and lines[i + 1].startswith("  hint: "), stderr
    return match, lines[i + 1]


def plain_error(stderr: str) -> tuple[str, str]:
    """An error without a file location: `error: ...` and its hint line."""
    assert "Traceback" not in stderr
    lines = stderr.splitlines()
    errors = [i for i, line in enumerate(lines) if "error:" in line]
    assert len(errors) == 1, stderr
    i = errors[0]
    assert lines[i].startswith("error: "), lines[i]
    assert lines[i + 1].startswith("  hint: "), stderr
    return lines[i], lines[i + 1]


@pytest.mark.parametrize(
    ("text", "line", "col", "message", "hint"), [b[1:] for b in BAD], ids=[b[0] for b in BAD]
)
def test_bad_file(
    tmp_path: Path,
    capsys: pytest.CaptureFixture[str],
    text: str,
    line: int,
    col: int,
    message: str,
    hint: str,
) -> None:
    bad = write(tmp_path, "bad.yaml", text)
    out = tmp_path / "out"
    assert main(["derive", "-q", str(bad), "-o", str(out)]) == 2
    captured = capsys.readouterr()
    match, hint_line = one_error(captured.err)
    assert (match["file"], int(match["line"]), int(match["col"])) == (bad.as_posix(), line, col)
    assert message in match["message"]
    assert hint in hint_line
    assert captured.out == ""
    assert not out.exists()


def test_only_the_last_of_several_files_is_bad(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    first = write(tmp_path, "good.yaml", GOOD)
    second = write(tmp_path, "other.yaml", GOOD2)
    bad = write(tmp_path, "bad.yaml", BAD[2][1])
    out = tmp_path / "out"
    assert main(["derive", str(first), str(second), str(bad), "-o", str(out)]) == 2
    match, _ = one_error(capsys.readouterr().err)  # progress lines for the good files, one error
    assert (match["file"], match["line"], match["col"]) == (bad.as_posix(), "4", "25")
    assert not out.exists()  # the good systems were derived but nothing was written


def test_existing_output_folder_is_left_untouched(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    out = tmp_path / "out"
    out.mkdir()
    bad = write(tmp_path, "bad.yaml", BAD[0][1])
    assert (
        main(["derive", "-q", str(write(tmp_path, "good.yaml", GOOD)), str(bad), "-o", str(out)])
        == 2
    )
    one_error(capsys.readouterr().err)
    assert list(out.iterdir()) == []


def test_check_command_refuses_a_bad_file(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    bad = write(tmp_path, "bad.yaml", BAD[1][1])
    assert main(["check", str(bad)]) == 2
    match, _ = one_error(capsys.readouterr().err)
    assert (match["line"], match["col"]) == ("3", "1")


def test_missing_file(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    assert main(["derive", "-q", str(tmp_path / "nope.yaml"), "-o", str(tmp_path / "out")]) == 2
    err = capsys.readouterr().err
    assert "Traceback" not in err
    assert "error: cannot read" in err and "nope.yaml" in err
    assert not (tmp_path / "out").exists()


def test_unknown_target(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    good = write(tmp_path, "good.yaml", GOOD)
    assert main(["derive", "-q", str(good), "--target", "foo", "-o", str(tmp_path / "out")]) == 2
    error, hint = plain_error(capsys.readouterr().err)
    assert "unknown target 'foo'" in error
    assert "targets: c, numpy" in hint
    assert not (tmp_path / "out").exists()


@pytest.mark.parametrize("setting", ["N", "=3", "m=heavy"])
def test_set_needs_name_equals_number(
    tmp_path: Path, capsys: pytest.CaptureFixture[str], setting: str
) -> None:
    good = write(tmp_path, "good.yaml", GOOD)
    assert main(["derive", "-q", str(good), "--set", setting, "-o", str(tmp_path / "out")]) == 2
    error, hint = plain_error(capsys.readouterr().err)
    assert f"--set expects NAME=NUMBER, got '{setting}'" in error
    assert "--set N=8" in hint
    assert not (tmp_path / "out").exists()


def test_set_unknown_parameter(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    good = write(tmp_path, "good.yaml", GOOD)
    assert main(["derive", "-q", str(good), "--set", "zz=1", "-o", str(tmp_path / "out")]) == 2
    error, hint = plain_error(capsys.readouterr().err)
    assert f"cannot set 'zz': {good.as_posix()} has no such parameter" in error
    assert "parameters: m, k" in hint
    assert not (tmp_path / "out").exists()


def test_set_infinite_value(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    good = write(tmp_path, "good.yaml", GOOD)
    assert main(["derive", "-q", str(good), "--set", "m=inf", "-o", str(tmp_path / "out")]) == 2
    error, _ = plain_error(capsys.readouterr().err)
    assert "cannot set 'm' to inf: not a finite number" in error


def test_derive_check(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    good = write(tmp_path, "good.yaml", GOOD)
    out = tmp_path / "out"
    assert (
        main(["derive", "--check", "-q", str(good), "-o", str(out)]) == 1
    )  # nothing generated yet
    assert capsys.readouterr().out.count("out of date: ") == 2
    assert not out.exists()  # --check writes nothing

    assert main(["derive", "-q", str(good), "-o", str(out)]) == 0
    written = sorted(p.name for p in (out / "good").iterdir())
    assert written == ["good.h", "good.py"]
    capsys.readouterr()

    assert main(["derive", "--check", str(good), "-o", str(out)]) == 0
    captured = capsys.readouterr()
    assert "out of date" not in captured.out
    assert "up to date" in captured.err

    header = out / "good" / "good.h"
    header.write_text(header.read_text() + "/* edited by hand */\n")
    assert main(["derive", "--check", "-q", str(good), "-o", str(out)]) == 1
    assert capsys.readouterr().out.splitlines() == [f"out of date: {header}"]
    assert header.read_text().endswith("/* edited by hand */\n")  # still not rewritten


def test_help(capsys: pytest.CaptureFixture[str]) -> None:
    with pytest.raises(SystemExit) as info:
        main(["--help"])
    assert info.value.code == 0
    text = capsys.readouterr().out
    assert "derive" in text and "check" in text and "--version" in text

    with pytest.raises(SystemExit) as info:
        main(["derive", "--help"])
    assert info.value.code == 0
    text = capsys.readouterr().out
    for option in ("--output", "--target", "--form", "--check", "--quiet", "--set"):
        assert option in text


def test_usage_errors_exit_2(capsys: pytest.CaptureFixture[str]) -> None:
    for argv in ([], ["derive"], ["derive", "x.yaml", "--form", "newton"]):
        with pytest.raises(SystemExit) as info:
            main(argv)
        assert info.value.code == 2
        assert "Traceback" not in capsys.readouterr().err


def test_console_script_prints_no_traceback(tmp_path: Path) -> None:
    bad = write(tmp_path, "bad.yaml", BAD[2][1])
    script = Path(sys.executable).with_name("eomgen")
    command = [str(script)] if script.exists() else [sys.executable, "-m", "eomgen.cli"]
    result = subprocess.run(
        [*command, "derive", str(bad), "-o", str(tmp_path / "out")],
        capture_output=True,
        text=True,
        timeout=60,
        check=False,
    )
    assert result.returncode == 2
    match, _ = one_error(result.stderr)
    assert (match["file"], match["line"], match["col"]) == (bad.as_posix(), "4", "25")
    assert not (tmp_path / "out").exists()
