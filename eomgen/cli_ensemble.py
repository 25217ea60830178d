"""`--ensemble TABLE.csv` and `--dask [ADDRESS]` of `eomgen simulate` and `eomgen sweep`: their
options and the bodies of the two commands with them (docs/ensembles.md). The parser imports
this module, so it imports only light modules at its top."""

from __future__ import annotations

import argparse
import contextlib
import sys
from collections.abc import Iterator
from pathlib import Path
from typing import Any

from eomgen.errors import SpecError

LOCAL = "local"  # --dask without an address: a LocalCluster on this machine
SUFFIXES = (".csv", ".npz", ".parquet")
MEMBERS_FAILED = 1  # exit status when the table was written but some members failed


def add_ensemble_options(parser: argparse.ArgumentParser, replaces: tuple[str, ...] = ()) -> None:
    """--ensemble, --dask, --workers, --dask-timeout and --chunk. The options whose dest is in
    `replaces` become optional: a command checks them with require_without_ensemble."""
    for action in parser._actions:
        if action.dest in replaces:
            action.required = False
    group = parser.add_argument_group("ensembles (docs/ensembles.md)")
    group.add_argument(
        "--ensemble",
        type=Path,
        default=None,
        metavar="TABLE.csv",
        help="one member per line of a CSV table whose header names parameters and/or initial "
        "values; the result is one table of every member, in the table's order",
    )
    group.add_argument(
        "--dask",
        nargs="?",
        const=LOCAL,
        default=None,
        type=dask_address,
        metavar="ADDRESS",
        help="run the members on Dask: a LocalCluster on this machine, or the scheduler at "
        "ADDRESS (tcp://host:8786); give it after FILE or as --dask=ADDRESS",
    )
    group.add_argument(
        "--workers",
        type=int,
        default=None,
        metavar="N",
        help="LocalCluster workers (default: cores)",
    )
    group.add_argument(
        "--dask-timeout",
        type=float,
        default=10.0,
        metavar="S",
        help="seconds to wait for the scheduler at ADDRESS (default: 10)",
    )
    group.add_argument(
        "--chunk",
        type=int,
        default=None,
        metavar="K",
        help="members per Dask task (default: about four tasks per worker)",
    )


def dask_address(text: str) -> str:
    """The ADDRESS of --dask; a system file there (`--dask sleigh.yaml`, the file taken as
    the address because --dask's address is optional) is refused with where to put it."""
    if text.lower().endswith((".yaml", ".yml")):
        raise argparse.ArgumentTypeError(
            f"'{text}' is a system file, not a scheduler address: give FILE before --dask, "
            "or the address as --dask=ADDRESS"
        )
    return text


def ensemble_asked(args: argparse.Namespace) -> bool:
    """True if any of the ensemble options is given (each but --ensemble needs it)."""
    return any(getattr(args, k) is not None for k in ("ensemble", "dask", "workers", "chunk"))


def check_ensemble_options(args: argparse.Namespace) -> None:
    """--dask, --workers and --chunk only with --ensemble; --workers only for a LocalCluster."""
    if args.ensemble is None:
        for given, option in (
            (args.dask, "--dask"),
            (args.workers, "--workers"),
            (args.chunk, "--chunk"),
        ):
            if given is not None:
                raise SpecError(None, f"{option} runs an ensemble", "add --ensemble TABLE.csv")
    if args.workers is not None and args.dask != LOCAL:
        where = "the cluster at --dask ADDRESS" if args.dask else "a serial run"
        raise SpecError(None, f"--workers sizes the LocalCluster of --dask, not {where}", "drop it")
    for value, option in ((args.workers, "--workers"), (args.chunk, "--chunk")):
        if value is not None and value < 1:
            raise SpecError(None, f"{option} must be at least 1, got {value}", f"e.g. {option} 4")
    if not args.dask_timeout > 0:
        raise SpecError(
            None, f"--dask-timeout must be > 0 seconds, got {args.dask_timeout:g}", "e.g. 10"
        )


def require_without_ensemble(args: argparse.Namespace, options: dict[str, str]) -> None:
    """Without --ensemble, the options (dest: flag) it replaces are required; with it, refused."""
    given = [flag for dest, flag in options.items() if getattr(args, dest) is not None]
    if args.ensemble is None and len(given) < len(options):
        missing = [flag for dest, flag in options.items() if getattr(args, dest) is None]
        raise SpecError(
            None,
            f"the following arguments are required: {', '.join(missing)}",
            "or give --ensemble TABLE.csv, one member per line",
        )
    if args.ensemble is not None and given:
        raise SpecError(
            None,
            f"--ensemble replaces {', '.join(options.values())}",
            f"drop {' and '.join(given)}: each member of the table is one point",
        )


@contextlib.contextmanager
def client_of(args: argparse.Namespace) -> Iterator[Any]:
    """None without --dask, else a dask.distributed Client (imported only now)."""
    if args.dask is None:
        yield None
        return
    from eomgen.ensemble.cluster import connect

    address = None if args.dask == LOCAL else args.dask
    with connect(address, args.workers, args.dask_timeout) as client:
        yield client


def simulate_ensemble_command(args: argparse.Namespace) -> int:
    """`eomgen simulate FILE --ensemble TABLE.csv [--dask [ADDRESS]]`."""
    from eomgen.api import load
    from eomgen.cli_commands import overrides, tolerances
    from eomgen.ensemble.runs import (
        csv_text,
        ensemble,
        ensemble_npz_bytes,
        ensemble_parquet_bytes,
        run_ensemble,
        summary,
    )
    from eomgen.simulation import adjusted_run, choose_run

    check_ensemble_options(args)
    if args.plot is not None:
        raise SpecError(None, "--plot draws one run, not an ensemble", "drop --plot")
    _check_output(args)
    settings = tolerances(args)
    system = load(args.file, overrides(args.set))
    run = adjusted_run(
        choose_run(system, args.run), args.initial, args.input, args.t_end, args.samples, system
    )
    prepared = ensemble(system, run, args.ensemble, args.form)  # a bad table: before Dask
    with client_of(args) as client:
        result = run_ensemble(prepared, settings, client, args.chunk)
    writers = {".csv": csv_text, ".npz": ensemble_npz_bytes, ".parquet": ensemble_parquet_bytes}
    _write(args, writers, result, summary)
    return _failures(result.failures)


def _check_output(args: argparse.Namespace) -> None:
    """-o ends in a suffix of SUFFIXES (.parquet only with pyarrow) and can be written."""
    from eomgen.emit.files import check_writable, shown
    from eomgen.ensemble.table import parquet_modules

    if args.output is None:
        return
    suffix = args.output.suffix.lower()
    if suffix not in SUFFIXES:
        raise SpecError(
            None,
            f"-o: '{shown(args.output)}' must end in .csv, .npz or .parquet",
            "a .csv table, a NumPy .npz archive or a Parquet file (with pyarrow)",
        )
    if suffix == ".parquet":
        parquet_modules()
    check_writable(args.output, "-o", inputs=[args.file, args.ensemble])


def _write(args: argparse.Namespace, writers: Any, result: Any, summary: Any) -> None:
    """The result into -o, by its suffix, atomically; without -o its summary on stdout."""
    from eomgen.emit.files import shown, write_atomically

    if args.output is None:
        sys.stdout.write(summary(result))
        return
    data = writers[args.output.suffix.lower()](result)
    write_atomically({args.output: data}, "-o", inputs=[args.file, args.ensemble])
    print(shown(f"wrote {args.output}"), file=sys.stderr)


def _failures(failures: Any) -> int:
    """Each failed member on one line of stderr; MEMBERS_FAILED if there was any."""
    from eomgen.emit.files import shown

    for failure in failures:
        print(shown(str(failure)), file=sys.stderr)
        if failure.hint:
            print(shown(f"  hint: {failure.hint}"), file=sys.stderr)
    return MEMBERS_FAILED if failures else 0


def sweep_ensemble_command(args: argparse.Namespace) -> int:
    """`eomgen sweep FILE --ensemble TABLE.csv [--at ...] [--dask [ADDRESS]]`."""
    from eomgen.api import load
    from eomgen.cli_commands import overrides
    from eomgen.cli_linear import points
    from eomgen.ensemble.sweeps import (
        sweep_column_kinds,
        sweep_csv_text,
        sweep_ensemble,
        sweep_members,
        sweep_npz_bytes,
        sweep_parquet_bytes,
        sweep_summary,
    )
    from eomgen.ensemble.table import read_table

    check_ensemble_options(args)
    for given, option in ((args.json, "--json"), (args.plot, "--plot")):
        if given:
            raise SpecError(None, f"{option} is not written for an ensemble", f"drop {option}")
    _check_output(args)
    system = load(args.file, overrides(args.set))
    at = points(args.at)
    table = read_table(args.ensemble, sweep_column_kinds(system, at))
    sweep_members(table, system, at)  # a bad table: before Dask
    with client_of(args) as client:
        result = sweep_ensemble(system, table, at, client, args.chunk)
    writers = {".csv": sweep_csv_text, ".npz": sweep_npz_bytes, ".parquet": sweep_parquet_bytes}
    _write(args, writers, result, sweep_summary)
    return _failures(result.failures)
