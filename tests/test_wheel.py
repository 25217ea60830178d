"""A non-editable install ships the templates: build the wheel, install it into a
scratch folder, and derive from another directory."""

from __future__ import annotations

import os
import shutil
import subprocess
import sys
import zipfile
from pathlib import Path

from conftest import REPO


def test_wheel_contains_templates_and_derives_elsewhere(tmp_path: Path) -> None:
    source = tmp_path / "src"
    shutil.copytree(
        REPO,
        source,
        ignore=shutil.ignore_patterns(
            ".venv", "build", "*.egg-info", ".git", "__pycache__", "generated"
        ),
    )
    dist = tmp_path / "dist"
    subprocess.run(
        [
            sys.executable,
            "-m",
            "pip",
            "wheel",
            "--no-deps",
            "--no-build-isolation",
            "-q",
            "-w",
            str(dist),
            str(source),
        ],
        check=True,
        capture_output=True,
    )
    (wheel,) = dist.glob("eomgen-*.whl")
    names = zipfile.ZipFile(wheel).namelist()
    assert "eomgen/templates/c/header.h.j2" in names
    assert "eomgen/templates/numpy/module.py.j2" in names
    # every subpackage and template of the source tree is shipped (pyproject lists them)
    for init in (REPO / "eomgen").rglob("__init__.py"):
        assert init.relative_to(REPO).as_posix() in names, init
    for template in (REPO / "templates").rglob("*.j2"):
        assert f"eomgen/{template.relative_to(REPO).as_posix()}" in names, template
    target = tmp_path / "site"
    subprocess.run(
        [
            sys.executable,
            "-m",
            "pip",
            "install",
            "--no-deps",
            "-q",
            "--target",
            str(target),
            str(wheel),
        ],
        check=True,
        capture_output=True,
    )
    elsewhere = tmp_path / "work"
    elsewhere.mkdir()
    shutil.copy(REPO / "systems" / "harmonic_oscillator.yaml", elsewhere / "osc.yaml")
    env = {**os.environ, "PYTHONPATH": str(target)}
    where = subprocess.run(
        [sys.executable, "-c", "import eomgen; print(eomgen.__file__)"],
        cwd=elsewhere,
        env=env,
        capture_output=True,
        text=True,
        check=True,
    ).stdout
    assert where.startswith(str(target))
    result = subprocess.run(
        [sys.executable, "-m", "eomgen.cli", "derive", "osc.yaml", "-o", "out"],
        cwd=elsewhere,
        env=env,
        capture_output=True,
        text=True,
    )
    assert result.returncode == 0, result.stderr
    assert (elsewhere / "out" / "harmonic_oscillator" / "harmonic_oscillator.h").is_file()
    assert (elsewhere / "out" / "harmonic_oscillator" / "harmonic_oscillator.py").is_file()
