"""Command line: `eomgen derive`, `eomgen check` and `eomgen analyse`, a thin layer over
eomgen.api."""

from __future__ import annotations

import argparse
import os
import sys
import time
import traceback
from collections.abc import Sequence
from pathlib import Path

from eomgen.api import generated_files, load
from eomgen.derive import FORMS, applicable_forms, code_name
from eomgen.emit.files import stale_files, write_atomically
from eomgen.emit.render import TARGETS
from eomgen.errors import SpecError
from eomgen.version import __version__

DESCRIPTION = """\
eomgen derives equations of motion from a YAML system file and emits a C99
header and a NumPy module for them.

  eomgen derive systems/spring_pendulum.yaml      # -> generated/spring_pendulum/
  eomgen derive --check systems/*.yaml            # exit 1 if generated/ is stale
  eomgen check systems/spring_pendulum.yaml       # integrate and compare with the checks
  eomgen analyse systems/sleigh.yaml              # conservation, integrability, reversal

The file format is described in docs/spec.md.
"""


def _parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(
        prog="eomgen", description=DESCRIPTION, formatter_class=argparse.RawDescriptionHelpFormatter
    )
    parser.add_argument("--version", action="version", version=f"eomgen {__version__}")
    sub = parser.add_subparsers(dest="command", required=True)
    derive = sub.add_parser(
        "derive",
        help="derive and emit code for system files",
        description="Derive the equations of motion and write one folder per system.",
    )
    derive.add_argument("files", nargs="+", metavar="FILE", help="system YAML files")
    derive.add_argument(
        "-o",
        "--output",
        default="generated",
        metavar="DIR",
        help="output folder; each system goes to DIR/<name>/ (default: generated)",
    )
    derive.add_argument(
        "--target",
        default=",".join(TARGETS),
        metavar="LIST",
        help=f"comma-separated targets among {', '.join(TARGETS)} (default: all)",
    )
    derive.add_argument(
        "--form",
        default=None,
        choices=[*sorted(FORMS), "all"],
        help="formulation (default: lagrange, or multipliers for a constrained system); "
        "'all' derives every applicable one, the non-default ones as <name>_<form>",
    )
    derive.add_argument(
        "--check",
        action="store_true",
        help="write nothing; exit 1 if regenerating would change any file",
    )
    derive.add_argument("-q", "--quiet", action="store_true", help="no progress messages")
    derive.add_argument(
        "--set",
        action="append",
        default=[],
        metavar="NAME=VALUE",
        help="override a parameter's value, e.g. --set N=8 (repeatable)",
    )
    check = sub.add_parser(
        "check",
        help="integrate emitted code and compare with the file's checks",
        description="Emit C and NumPy into a scratch folder, compile the C, integrate "
        "with DOP853 (rtol 1e-10, atol 1e-12) and print a table of checks.",
    )
    check.add_argument("files", nargs="+", metavar="FILE", help="system YAML files")
    check.add_argument(
        "--form",
        default=None,
        choices=sorted(FORMS),
        help="formulation to check (default: lagrange, or multipliers for a constrained system)",
    )
    check.add_argument(
        "--set",
        action="append",
        default=[],
        metavar="NAME=VALUE",
        help="override a parameter's value, e.g. --set n=100 (repeatable)",
    )
    check.add_argument(
        "--plot",
        metavar="DIR",
        type=Path,
        default=None,
        help="also draw each run into DIR/<system>/<k>-<run>.png: the run's `plot` paths, each "
        "expected quantity against its closed form, and the errors against their tolerances",
    )
    analyse = sub.add_parser(
        "analyse",
        help="report conserved quantities, constraint integrability and time reversal",
        description="For each system: the energy function (2.87) and whether it is conserved, "
        "cyclic coordinates and their momenta (2.90)-(2.92), the file's proposed integrals "
        "tested by Poisson brackets (2.139), the Frobenius test of each Pfaffian constraint "
        "(2.16)-(2.19), and time-reversal symmetry (2.178)-(2.180) under (q, q_dot, t) -> "
        "(q, -q_dot, -t) and the file's analysis.involution. See docs/analysis.md.",
    )
    analyse.add_argument("files", nargs="+", metavar="FILE", help="system YAML files")
    analyse.add_argument(
        "-o",
        "--output",
        metavar="FILE",
        type=Path,
        default=None,
        help="write the markdown report to FILE (default: standard output); with several "
        "systems the reports follow one another",
    )
    analyse.add_argument(
        "--set",
        action="append",
        default=[],
        metavar="NAME=VALUE",
        help="override a parameter's value, e.g. --set n=4 (repeatable)",
    )
    return parser


def _analyse(args: argparse.Namespace) -> int:
    from eomgen.analysis.report import analyse, markdown

    overrides = _overrides(args.set)
    reports = [markdown(analyse(load(path, overrides).model)) for path in args.files]
    text = "\n".join(reports)
    if args.output is None:
        sys.stdout.write(text)
    else:
        try:
            write_atomically({args.output: text})
        except OSError as exc:
            raise SpecError(None, f"cannot write '{args.output}': {exc.strerror}") from None
    return 0


def _overrides(settings: list[str]) -> dict[str, float]:
    """--set NAME=VALUE pairs; the value must be a plain number."""
    result = {}
    for item in settings:
        name, sep, value = item.partition("=")
        try:
            result[name.strip()] = float(value)
        except ValueError:
            sep = ""
        if not sep or not name.strip():
            raise SpecError(None, f"--set expects NAME=NUMBER, got '{item}'", "e.g. --set N=8")
    return result


def _progress(quiet: bool, message: str) -> None:
    if not quiet:
        print(message, file=sys.stderr, flush=True)


def _derive(args: argparse.Namespace) -> int:
    targets = tuple(t.strip() for t in args.target.split(",") if t.strip())
    unknown = [t for t in targets if t not in TARGETS]
    if unknown or not targets:
        raise SpecError(
            None, f"unknown target '{','.join(unknown)}'", f"targets: {', '.join(TARGETS)}"
        )
    files: dict[Path, str] = {}
    overrides = _overrides(args.set)
    for path in args.files:
        start = time.perf_counter()
        system = load(path, overrides)
        forms = applicable_forms(system.model) if args.form == "all" else [args.form]
        for form in forms:
            eqs = system.derive(form)
            files.update(generated_files(eqs, args.output, targets))
        derived = time.perf_counter()
        _progress(
            args.quiet,
            f"{system.name}: derived ({', '.join(f or eqs.form for f in forms)}) and emitted "
            f"{', '.join(targets)} in {derived - start:.2f} s",
        )
    if args.check:
        stale = stale_files(files)
        for path in stale:
            print(f"out of date: {path}")
        if not stale:
            _progress(args.quiet, f"{len(files)} generated files are up to date")
        return 1 if stale else 0
    write_atomically(files)
    for path in sorted(files):
        _progress(args.quiet, f"wrote {path}")
    return 0


def _check(args: argparse.Namespace) -> int:
    from eomgen.check.report import table
    from eomgen.check.runner import check_system

    overrides = _overrides(args.set)
    systems = [load(path, overrides) for path in args.files]
    results = []
    for system in systems:
        _progress(False, f"checking {system.name} ...")
        results += check_system(system, args.form, args.plot)
        if args.plot is not None and system.spec.checks.runs:
            folder = args.plot / code_name(system.model, args.form)
            _progress(False, f"plots of {system.name} in {folder}")
    print(table(results))
    return 0 if all(r.passed for r in results) else 1


def main(argv: Sequence[str] | None = None) -> int:
    """Entry point of the `eomgen` console script."""
    args = _parser().parse_args(argv)
    try:
        commands = {"derive": _derive, "check": _check, "analyse": _analyse}
        return commands[args.command](args)
    except SpecError as exc:
        print(exc, file=sys.stderr)
        return 2
    except KeyboardInterrupt:
        return 130
    except Exception as exc:  # an eomgen bug: say so briefly, show details on request
        if os.environ.get("EOMGEN_DEBUG"):
            traceback.print_exc()
        print(
            f"eomgen: internal error: {type(exc).__name__}: {exc}\n"
            "  hint: this is a bug in eomgen; rerun with EOMGEN_DEBUG=1 for details",
            file=sys.stderr,
        )
        return 3


if __name__ == "__main__":
    sys.exit(main())
