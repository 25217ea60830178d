"""Every complete system file printed in the docs (a YAML block starting with `name:`) passes
`eomgen check` as printed, and every Python example of docs/python-api.md runs, so the
documentation cannot drift from the tool."""

from __future__ import annotations

import re
from pathlib import Path

import pytest
from conftest import REPO

from eomgen.api import load
from eomgen.check.runner import check_system

PAGES = [REPO / "README.md", *sorted((REPO / "docs").glob("*.md"))]
BLOCK = re.compile(r"```yaml\n(.*?)```", re.S)
EXAMPLES = [
    (f"{page.name}#{n}", text)
    for page in PAGES
    for n, text in enumerate(BLOCK.findall(page.read_text(encoding="utf-8")))
    if text.lstrip().startswith("name:")
]


def test_the_docs_have_examples() -> None:
    pages = {name.partition("#")[0] for name, _ in EXAMPLES}
    assert {"README.md", "spec.md", "bodies.md"} <= pages


@pytest.mark.parametrize(("name", "text"), EXAMPLES, ids=[name for name, _ in EXAMPLES])
def test_printed_example_passes_its_checks(tmp_path: Path, name: str, text: str) -> None:
    path = tmp_path / "example.yaml"
    path.write_text(text, encoding="utf-8")
    results = check_system(load(path))
    failed = [f"{r.check}: {r.error:.3g} > {r.tol:.3g} {r.note}" for r in results if not r.passed]
    assert not failed, (name, failed)


EXCERPT = re.compile(r"From\s+`(\w+)\.h`:\s*\n\s*```c\n(.*?)```", re.S)
EXCERPTS = EXCERPT.findall((REPO / "docs" / "emitted-code.md").read_text(encoding="utf-8"))


def test_emitted_code_quotes_excerpts() -> None:
    assert {name for name, _ in EXCERPTS} >= {"spring_pendulum", "two_mass_relative"}


@pytest.mark.parametrize(("name", "excerpt"), EXCERPTS, ids=[n for n, _ in EXCERPTS])
def test_quoted_header_excerpt_is_in_the_golden_header(name: str, excerpt: str) -> None:
    """A C excerpt introduced by "From `NAME.h`:" is a verbatim run of lines of that header."""
    header = (REPO / "generated" / name / f"{name}.h").read_text(encoding="utf-8")
    assert excerpt in header, f"docs/emitted-code.md quotes {name}.h out of date"


API_PAGE = REPO / "docs" / "python-api.md"
SNIPPETS = re.findall(r"```python\n(.*?)```", API_PAGE.read_text(encoding="utf-8"), re.S)


def test_the_api_page_has_examples() -> None:
    assert len(SNIPPETS) >= 8


@pytest.mark.parametrize(
    "n", range(len(SNIPPETS)), ids=[f"python-api.md#{n}" for n in range(len(SNIPPETS))]
)
def test_python_api_example_runs(n: int, monkeypatch: pytest.MonkeyPatch) -> None:
    """Each example runs alone, as printed, from the repository's top folder (it writes only
    into temporary folders); its asserts are the test."""
    monkeypatch.chdir(REPO)
    exec(compile(SNIPPETS[n], f"docs/python-api.md#{n}", "exec"), {"__name__": "example"})
