"""Number formatting and Markdown tables, as the report and the log print them."""

from __future__ import annotations

from collections.abc import Sequence
from typing import Any

import numpy as np


def num(v: Any, fmt: str = ".4g") -> str:
    if v is None or (isinstance(v, float) and not np.isfinite(v)):
        return "–"
    return format(v, fmt)


def table(head: Sequence[str], rows: Sequence[Sequence[str]], left: Sequence[int] = ()) -> str:
    """Markdown table; columns are right-aligned except those whose index is in ``left``."""
    rule = "|" + "|".join(":---" if k in left else "---:" for k in range(len(head))) + "|"
    lines = ["| " + " | ".join(head) + " |", rule]
    lines += ["| " + " | ".join(r) + " |" for r in rows]
    return "\n".join(lines)
