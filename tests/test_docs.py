"""Every complete system file printed in the docs (a YAML block starting with `name:`) passes
`eomgen check` as printed, so the documentation cannot drift from the tool."""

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
