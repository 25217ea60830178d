"""The body of `eomgen simulate`: options, progress bar and output file."""

from __future__ import annotations

import argparse
import sys
import time
from pathlib import Path

from eomgen.api import load
from eomgen.check.plot import slug
from eomgen.cli_commands import overrides, tolerances
from eomgen.derive import code_name
from eomgen.emit.files import check_writable, shown, write_atomically
from eomgen.errors import SpecError
from eomgen.simulation import adjusted_run, choose_run, csv_text, npz_bytes, simulate, summary

SUFFIXES = (".csv", ".npz")


class Progress:
    """A one-line progress bar on a terminal's stderr, shown once a run has taken more than
    DELAY seconds and redrawn at most every STEP seconds; nothing when stderr is not a terminal."""

    DELAY, STEP, WIDTH = 1.0, 0.1, 30

    def __init__(self, label: str, t_end: float) -> None:
        self.label, self.t_end = label, t_end
        self.start = self.last = time.monotonic()
        self.drawn = False
        self.enabled = sys.stderr.isatty()

    def __call__(self, t: float) -> None:
        now = time.monotonic()
        if not self.enabled or now - self.start < self.DELAY or now - self.last < self.STEP:
            return
        self.last = now
        done = min(max(t / self.t_end, 0.0), 1.0)
        bar = "#" * round(done * self.WIDTH)
        sys.stderr.write(
            f"\r{self.label}: t = {t:.4g} of {self.t_end:g} s [{bar:<{self.WIDTH}}] {done:4.0%}"
        )
        sys.stderr.flush()
        self.drawn = True

    def close(self) -> None:
        if self.drawn:
            sys.stderr.write("\r\033[K")
            sys.stderr.flush()


def simulate_command(args: argparse.Namespace) -> int:
    if args.output is not None:
        if args.output.suffix.lower() not in SUFFIXES:
            raise SpecError(
                None,
                f"-o: '{args.output}' must end in .csv or .npz",
                "a .csv table for spreadsheets and pandas, an .npz archive for NumPy",
            )
        check_writable(args.output, "-o", inputs=[args.file])
    if args.plot is not None:
        check_writable(args.plot, "--plot", folder=True)
    elif args.degrees:
        raise SpecError(None, "--degrees changes only the picture", "add --plot DIR")
    settings = tolerances(args)
    system = load(args.file, overrides(args.set))
    run = adjusted_run(
        choose_run(system, args.run), args.initial, args.input, args.t_end, args.samples
    )
    bar = Progress(f"simulating {system.name}", run.t_end)
    try:
        result = simulate(system, run, args.form, settings, bar)
    finally:
        bar.close()
    files: dict[Path, str | bytes] = {}
    if args.output is not None:
        npz = args.output.suffix.lower() == ".npz"
        files[args.output] = npz_bytes(result) if npz else csv_text(result)
    if args.plot is not None:
        from eomgen.simulation_plot import render  # matplotlib loads only when asked for

        folder = code_name(system.model, args.form)
        picture = args.plot / folder / f"simulate-{slug(run.name)}.png"
        files[picture] = render(result, args.degrees)[0]
    write_atomically(files, "-o" if args.output else "--plot", inputs=[args.file])
    if args.output is None:
        sys.stdout.write(summary(result))
    for path in files:
        print(shown(f"wrote {path}"), file=sys.stderr)
    return 0
