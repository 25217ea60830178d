"""The check table printed by `eomgen check`."""

from __future__ import annotations

from collections.abc import Sequence

from eomgen.check.results import Result


def _number(value: float) -> str:
    return f"{value:.2e}" if value == value else "nan"


def table(results: Sequence[Result]) -> str:
    """Rows of: system, check, max error, tolerance, PASS/FAIL (and a note if any)."""
    head = ("system", "check", "max error", "tolerance", "result")
    rows = [
        (
            r.system,
            r.check,
            _number(r.error),
            _number(r.tol),
            ("pass" if r.passed else "FAIL") + (f"  ({r.note})" if r.note else ""),
        )
        for r in results
    ]
    widths = [max(len(str(row[k])) for row in [head, *rows]) for k in range(4)]

    def line(row: Sequence[str]) -> str:
        cells = [
            str(c).ljust(w) if k < 2 else str(c).rjust(w)
            for k, (c, w) in enumerate(zip(row, widths))
        ]
        return "  ".join([*cells, row[4]])

    rule = "  ".join("-" * w for w in widths) + "  ------"
    failed = sum(not r.passed for r in results)
    summary = f"{len(results) - failed} passed, {failed} failed"
    return "\n".join([line(head), rule, *(line(r) for r in rows), rule, summary])
