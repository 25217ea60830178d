"""An emitted NumPy module imported from its path, without putting its folder on sys.path."""

from __future__ import annotations

import importlib.machinery
import importlib.util
from pathlib import Path
from types import ModuleType


def load_module(path: str | Path, name: str | None = None) -> ModuleType:
    """The module in the file `path` (e.g. generated/sleigh/sleigh.py), executed afresh on
    every call and not entered in sys.modules, so that two systems of the same name, or a
    module and its regenerated version, never share one. `name` is its __name__ (default
    eomgen_generated_<file stem>). OSError if the file cannot be read."""
    path = Path(path)
    name = name or f"eomgen_generated_{path.stem}"
    loader = importlib.machinery.SourceFileLoader(name, str(path))
    spec = importlib.util.spec_from_loader(name, loader)
    assert spec is not None  # spec_from_loader gives None only without a loader
    module = importlib.util.module_from_spec(spec)
    loader.exec_module(module)
    return module
