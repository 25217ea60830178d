"""The body of `eomgen simulate`: options, progress bar and output file."""

from __future__ import annotations

import argparse
import sys
import time

from eomgen.api import load
from eomgen.cli_commands import overrides, tolerances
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
    if args.output is None:
        sys.stdout.write(summary(result))
        return 0
    content = npz_bytes(result) if args.output.suffix.lower() == ".npz" else csv_text(result)
    write_atomically({args.output: content}, "-o", inputs=[args.file])
    print(
        shown(
            f"wrote {len(result.data)} samples of {len(result.columns)} columns to {args.output}"
        ),
        file=sys.stderr,
    )
    return 0
