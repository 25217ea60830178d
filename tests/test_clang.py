"""The emitted C is clean under clang and clang++ too (-Wall -Wextra -Wpedantic -Werror), beside
gcc and g++ in test_generated.py: every golden header and two `--form linear` headers, in one
translation unit. Skipped where clang is not installed (Debian: apt-get install clang).

Clang issues all of these warnings from its front end, so -fsyntax-only finds every one of them
in about a second, where -O1 takes some 12 s of the CPU per language."""

from __future__ import annotations

import shutil
import subprocess
from pathlib import Path

import pytest
from conftest import REPO

import eomgen
from eomgen.linear import base_form
from eomgen.linear.emit import linear_files

# -Wreserved-identifier: no name of the form _X or __x, which belong to the implementation
WARNINGS = ["-Wall", "-Wextra", "-Wpedantic", "-Wreserved-identifier", "-Werror"]


@pytest.fixture(scope="module")
def headers(tmp_path_factory: pytest.TempPathFactory) -> list[Path]:
    folder = tmp_path_factory.mktemp("linear")
    found = sorted((REPO / "generated").glob("**/*.h"))
    for system, overrides in [("spring_pendulum", {}), ("transmission_line", {"n": 3})]:
        loaded = eomgen.load(REPO / "systems" / f"{system}.yaml", overrides)
        for path, text in linear_files(loaded.derive(base_form(loaded)), folder).items():
            path.parent.mkdir(parents=True, exist_ok=True)
            path.write_text(text, encoding="utf-8")
            if path.suffix == ".h":
                found.append(path)
    return found


@pytest.mark.parametrize(
    ("compiler", "standard", "suffix"),
    [("clang", "-std=c99", ".c"), ("clang++", "-std=c++17", ".cpp")],
)
def test_headers_have_no_clang_warnings(
    compiler: str, standard: str, suffix: str, headers: list[Path], tmp_path: Path
) -> None:
    if shutil.which(compiler) is None:
        pytest.skip(f"{compiler} not installed")
    source = tmp_path / f"all{suffix}"
    source.write_text(
        "".join(f'#include "{h}"\n' for h in headers) + "int main(void) { return 0; }\n",
        encoding="utf-8",
    )
    command = [compiler, standard, *WARNINGS, "-fsyntax-only", str(source)]
    result = subprocess.run(command, capture_output=True, text=True)
    assert result.returncode == 0 and not result.stderr, result.stderr
