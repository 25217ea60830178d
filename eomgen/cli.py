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
  eomgen linearize systems/sleigh.yaml --at u=2   # A, B, C, D, eigenvalues, stability
  eomgen sweep systems/rolling_disc.yaml --at phi=pi/2 --at z=-R --at theta_dot=theta0_dot \\
      --param theta0_dot --from 5 --to 20 --steps 31 --plot disc.png
  eomgen analyse systems/sleigh.yaml              # conservation, integrability, reversal

The file format is described in docs/spec.md, bodies in docs/bodies.md, the forms in
docs/formulations.md and docs/hamilton.md, analyses in docs/analysis.md, linearisation in
docs/linearisation.md.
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
        choices=[*sorted(FORMS), "linear", "all"],
        help="formulation (default: lagrange, or multipliers for a constrained system, "
        "first_order for a first_order file); hamilton applies to every mechanical file; "
        "'all' derives every applicable one, the non-default ones as <name>_<form>; 'linear' "
        "emits A, B, C, D as functions of the operating point into <name>_linear/ "
        "(built on the lagrange or minimal form; not part of 'all')",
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
        help="formulation to check (default: lagrange, or multipliers for a constrained system, "
        "first_order for a first_order file)",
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
    _linear_parsers(sub)
    return parser


AT_HELP = (
    "operating point value, e.g. --at phi=pi/2 (repeatable): a coordinate, speed q_dot, "
    "quasi-velocity or state of the linearised form, as a number or an expression of the "
    "parameters; unnamed states are 0, dependent speeds follow from the constraints"
)


def _linear_parsers(sub: argparse._SubParsersAction) -> None:  # type: ignore[type-arg]
    linear = sub.add_parser(
        "linearize",
        help="equilibria, linearisation A, B, C, D, eigenvalues and stability",
        description="Linearise a system (constrained ones on their minimal form) about an "
        "operating point, first checked to be an equilibrium or steady motion, and print a "
        "Markdown report: the point, the equilibria of Theorem 2.1 with Theorem 2.2's verdict, "
        "the eigenvalues with damping ratio and frequency, and a stability verdict. Without "
        "--at the default point is chosen by the rule of docs/linearisation.md.",
    )
    linear.add_argument("file", metavar="FILE", help="system YAML file")
    linear.add_argument("--at", action="append", default=[], metavar="NAME=VALUE", help=AT_HELP)
    linear.add_argument(
        "--param",
        "--set",
        dest="set",
        action="append",
        default=[],
        metavar="NAME=VALUE",
        help="override a parameter's value, e.g. --param g=9.81 (repeatable)",
    )
    linear.add_argument(
        "--matrices", action="store_true", help="also print A, B, C and D as NumPy arrays"
    )
    linear.add_argument(
        "-o",
        "--output",
        type=Path,
        default=None,
        metavar="FILE.md",
        help="write the report to FILE.md instead of printing it",
    )
    sweep = sub.add_parser(
        "sweep",
        help="eigenvalues against one parameter, with the stability boundary",
        description="Linearise at --steps values of --param between --from and --to, print "
        "the largest real part and the eigenvalues at each, and locate by bisection where "
        "stability is lost. Every point is first checked to be an equilibrium or steady motion. "
        "--param names a parameter, or a new symbol used in --at "
        "expressions (the straight-running disc: --at theta_dot=theta0_dot --param theta0_dot).",
    )
    sweep.add_argument("file", metavar="FILE", help="system YAML file")
    sweep.add_argument("--param", required=True, metavar="NAME", help="the swept quantity")
    sweep.add_argument("--from", dest="start", type=float, required=True, metavar="A")
    sweep.add_argument("--to", dest="stop", type=float, required=True, metavar="B")
    sweep.add_argument("--steps", type=int, default=41, metavar="N", help="(default: 41)")
    sweep.add_argument("--at", action="append", default=[], metavar="NAME=VALUE", help=AT_HELP)
    sweep.add_argument(
        "--set",
        action="append",
        default=[],
        metavar="NAME=VALUE",
        help="override another parameter's value (repeatable)",
    )
    sweep.add_argument(
        "--plot",
        type=Path,
        default=None,
        metavar="FILE.png",
        help="also draw Re λ and Im λ against the parameter into FILE.png",
    )


def _points(items: list[str]) -> dict[str, str]:
    """--at NAME=EXPR pairs (the expression is parsed by eomgen's own parser later)."""
    result = {}
    for item in items:
        name, sep, value = item.partition("=")
        if not sep or not name.strip() or not value.strip():
            raise SpecError(None, f"--at expects NAME=VALUE, got '{item}'", "e.g. --at phi=pi/2")
        result[name.strip()] = value.strip()
    return result


def _linearize(args: argparse.Namespace) -> int:
    from eomgen.linear import (
        base_form,
        default_point,
        linear_report_of,
        linearize,
        operating_point,
        parameter_values,
    )

    system = load(args.file, _overrides(args.set))  # overrides become the defaults (also N)
    overrides: dict[str, float] = {}
    at = _points(args.at)
    text = linear_report_of(system, at, overrides)
    if args.matrices:
        import numpy as np

        eqs = system.derive(base_form(system))
        values = parameter_values(system, overrides)
        point = (
            operating_point(system, eqs, at, values)
            if at
            else default_point(system, eqs, overrides)
        )
        lin = linearize(eqs, point.state, point.parameters, t=point.t)
        with np.printoptions(precision=6, linewidth=100, suppress=True):
            for name in ("a", "b", "c", "d"):
                text += (
                    f"\n{name.upper()} = {np.array2string(getattr(lin, name), separator=', ')}\n"
                )
    if args.output is None:
        print(text, end="" if text.endswith("\n") else "\n")
    else:
        write_atomically({args.output: text})
        _progress(False, f"wrote {args.output}")
    return 0


def _sweep(args: argparse.Namespace) -> int:
    from eomgen.linear import base_form
    from eomgen.linear.report import sweep_table
    from eomgen.linear.sweep import Sweeper

    if args.steps < 2:
        raise SpecError(None, f"--steps must be at least 2, got {args.steps}")
    system = load(args.file, _overrides(args.set))  # overrides become the defaults
    eqs = system.derive(base_form(system))
    sweeper = Sweeper(system, eqs, args.param, _points(args.at), {})
    result = sweeper.run(args.start, args.stop, args.steps)
    print(sweep_table(result))
    if args.plot is not None:
        from eomgen.linear.plot import plot_sweep

        plot_sweep(result, args.plot, f"{eqs.name}: eigenvalues against {args.param}")
        _progress(False, f"wrote {args.plot}")
    return 0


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
            if form == "linear":
                from eomgen.linear import base_form
                from eomgen.linear.emit import linear_files

                eqs = system.derive(base_form(system))
                chosen = linear_files(eqs, args.output)
                wanted = {{"c": ".h", "numpy": ".py"}[t] for t in targets}
                files.update({p: t for p, t in chosen.items() if p.suffix in wanted})
                continue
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
        commands = {
            "derive": _derive,
            "check": _check,
            "analyse": _analyse,
            "linearize": _linearize,
            "sweep": _sweep,
        }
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
