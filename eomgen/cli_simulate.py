"""The body of `eomgen simulate`: options, progress bar and output file."""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

from eomgen.api import load
from eomgen.check.progress import Progress
from eomgen.cli_commands import overrides, tolerances
from eomgen.cli_ensemble import ensemble_asked, simulate_ensemble_command
from eomgen.derive.forms import code_name
from eomgen.emit.files import check_writable, shown, write_atomically
from eomgen.errors import SpecError
from eomgen.simulation import adjusted_run, choose_run, csv_text, npz_bytes, simulate, summary

SUFFIXES = (".csv", ".npz")


def simulate_command(args: argparse.Namespace) -> int:
    if ensemble_asked(args):
        return simulate_ensemble_command(args)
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
        choose_run(system, args.run), args.initial, args.input, args.t_end, args.samples, system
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
        from eomgen.check.plot import slug  # matplotlib loads only when asked for
        from eomgen.simulation_plot import render

        folder = code_name(system.model, args.form)
        picture = args.plot / folder / f"simulate-{slug(run.name)}.png"
        files[picture] = render(result, args.degrees)[0]
    write_atomically(files, "-o" if args.output else "--plot", inputs=[args.file])
    if args.output is None:
        sys.stdout.write(summary(result))
    for path in files:
        print(shown(f"wrote {path}"), file=sys.stderr)
    return 0
