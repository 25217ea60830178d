"""The picture of `eomgen sweep --plot FILE.png`: Re λ and Im λ against the swept value, with
the stability boundary marked (matplotlib's Figure, no pyplot)."""

from __future__ import annotations

import io
from pathlib import Path

from matplotlib.figure import Figure

from eomgen.emit.files import write_atomically
from eomgen.linear.sweep import Sweep


def plot_sweep(sweep: Sweep, target: Path, title: str) -> Path:
    """Draw the sweep into `target` (written atomically); returns the path."""
    fig = Figure(figsize=(9.2, 3.6), layout="constrained")
    fig.suptitle(title)
    parts = (("Re λ", sweep.eigenvalues.real), ("Im λ", sweep.eigenvalues.imag))
    for k, (label, part) in enumerate(parts):
        ax = fig.add_subplot(1, 2, k + 1)
        ax.plot(sweep.values, part, ".", color="C0", markersize=3)
        for b in sweep.boundaries:
            ax.axvline(b, color="C3", linestyle="--", label=f"boundary {sweep.name} = {b:.6g}")
        ax.axhline(0.0, color="0.6", linewidth=0.8)
        ax.set_xlabel(sweep.name)
        ax.set_ylabel(label)
        if sweep.boundaries and k == 0:
            ax.legend(fontsize="small")
    image = io.BytesIO()
    fig.savefig(image, format="png", dpi=110)
    write_atomically({target: image.getvalue()}, "--plot")
    return target
