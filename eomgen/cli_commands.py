"""The bodies of `eomgen derive`, `eomgen check` and `eomgen analyse`, and the option parsing
they share with eomgen.cli_linear."""

from __future__ import annotations

import argparse
import math
import sys
import time
from pathlib import Path

from eomgen.api import System, generated_files, load
from eomgen.check.runs import ATOL, RTOL, Tolerances
from eomgen.derive.forms import DEFAULT_FORMS, applicable_forms, code_name
from eomgen.emit.files import check_writable, shown, stale_files, write_atomically
from eomgen.emit.jacobian import ARGUMENTS as JACOBIAN_ARGUMENTS
from eomgen.emit.render import TARGETS, banner_form
from eomgen.errors import SpecError


def overrides(settings: list[str], option: str = "--set") -> dict[str, float]:
    """--set NAME=VALUE pairs; the value must be a plain number (build_model refuses NaN and
    inf), each name given once."""
    result: dict[str, float] = {}
    for item in settings:
        name, sep, value = item.partition("=")
        name = name.strip()
        try:
            number = float(value)
        except ValueError:
            sep = ""
        if not sep or not name:
            raise SpecError(
                None, f"{option} expects NAME=NUMBER, got '{item}'", f"e.g. {option} N=8"
            )
        if name in result:
            raise SpecError(None, f"{option} gives '{name}' twice", "give each parameter once")
        result[name] = number
    return result


EPS = 2.220446049250313e-16


def tolerances(args: argparse.Namespace) -> Tolerances:
    """--rtol, --atol and --method, checked: SciPy silently raises an rtol below 100 eps."""
    rtol = RTOL if args.rtol is None else args.rtol
    atol = ATOL if args.atol is None else args.atol
    if not (math.isfinite(rtol) and 100 * EPS <= rtol < 1.0):
        raise SpecError(
            None,
            f"--rtol must lie in [{100 * EPS:.3g}, 1), got {rtol:g}",
            "1e-10 (the default) resolves every closed form of the seed systems",
        )
    if not (math.isfinite(atol) and atol > 0.0):  # 0 makes the error scale of a zero state 0
        raise SpecError(None, f"--atol must be a number > 0, got {atol:g}", "e.g. 1e-12")
    return Tolerances(rtol, atol, args.method)


def progress(quiet: bool, message: str) -> None:
    if not quiet:
        print(shown(message), file=sys.stderr, flush=True)


def claim(owners: dict[str, tuple[System, str]], folder: str, system: System, what: str) -> None:
    """Refuse a second system (or form) whose output folder `folder` one already writes, or
    one that differs only in letter case: the two headers would share their include guard
    and macros, and a case-insensitive file system would give them one folder."""
    key = folder.casefold()
    if key not in owners:
        owners[key] = (system, what)
        return
    first, first_what = owners[key]
    if first.spec.path == system.spec.path and first_what == what:
        return  # the same file given twice: the same output
    raise SpecError(
        system.spec.name_location or system.spec.location,
        f"the {what} of '{system.name}' would be written to {folder}/, as the {first_what} of "
        f"'{first.name}' ({first.spec.name_location or first.spec.location}) is"
        + (
            " (the names differ only in letter case)"
            if first.name != system.name and first.name.casefold() == system.name.casefold()
            else ""
        ),
        "give the systems different `name:` values, or derive them in separate runs",
    )


def refuse_foreign(path: Path, text: str) -> None:
    """Refuse to replace a generated file of another system: `foo_hamilton/` written for the
    system foo_hamilton (lagrange form) by an earlier run, and now the hamilton form of foo.
    A form that is never a default (hamilton, minimal, quasi) names its folder <system>_<form>,
    so a file of another form in that folder is another system's. A change between default
    forms (a constraint added: lagrange becomes multipliers) is the same system's."""
    try:
        with path.open(encoding="utf-8", errors="replace") as handle:
            first = handle.readline(4096)
    except OSError:
        return
    old, new = banner_form(first), banner_form(text)
    if old and new and old != new and not {old, new} <= DEFAULT_FORMS:
        raise SpecError(
            None,
            f"-o: {shown(path)} holds the {old} form of another system; writing the "
            f"{new} form here would replace it",
            f"choose another -o, or remove {shown(path.parent)}/ if it is no longer needed",
        )


def _jacobians(text: str) -> tuple[str, ...]:
    """The arguments of --jacobians: some of x, u, p, or none."""
    chosen = tuple(a.strip() for a in text.split(",") if a.strip())
    if chosen == ("none",):
        return ()
    wrong = [a for a in chosen if a not in JACOBIAN_ARGUMENTS]
    if wrong or not chosen:
        raise SpecError(
            None,
            f"--jacobians: no Jacobian by '{','.join(wrong)}'" if wrong else "--jacobians: empty",
            "give some of x, u, p separated by commas (x,u,p is the default), or none",
        )
    return chosen


def derive_command(args: argparse.Namespace) -> int:
    from eomgen.linear import base_form
    from eomgen.linear.emit import linear_files

    targets = tuple(t.strip() for t in args.target.split(",") if t.strip())
    unknown = [t for t in targets if t not in TARGETS]
    if unknown or not targets:
        raise SpecError(
            None,
            f"--target: unknown target '{','.join(unknown)}'",
            f"targets: {', '.join(TARGETS)}",
        )
    jacobians = _jacobians(args.jacobians)
    if args.form == "linear" and "casadi" in targets:
        raise SpecError(
            None,
            "--target casadi: the linear form is emitted as c and numpy only",
            "drop casadi from --target, or choose another --form",
        )
    output = Path(args.output)
    if not args.check:
        check_writable(output, "-o", folder=True)
    files: dict[Path, str] = {}
    owners: dict[str, tuple[System, str]] = {}
    settings = overrides(args.set)
    for path in args.files:
        start = time.perf_counter()
        system = load(path, settings)
        forms = applicable_forms(system.model) if args.form == "all" else [args.form]
        names = []
        for form in forms:
            if form == "linear":
                eqs = system.derive(base_form(system))
                chosen = linear_files(eqs, output, system.model, args.scalar)
                wanted = {{"c": ".h", "numpy": ".py"}[t] for t in targets}
                chosen = {p: t for p, t in chosen.items() if p.suffix in wanted}
                names.append("linear")
            else:
                eqs = system.derive(form)
                chosen = generated_files(eqs, output, targets, args.scalar, jacobians)
                names.append(eqs.form)
            for folder in sorted({p.parent.name for p in chosen}):
                claim(owners, folder, system, f"{names[-1]} form")
            files.update(chosen)
        derived = time.perf_counter()
        progress(
            args.quiet,
            f"{system.name}: derived ({', '.join(names)}) and emitted "
            f"{', '.join(targets)} in {derived - start:.2f} s",
        )
    if args.check:
        stale = stale_files(files)
        for path in stale:
            print(f"out of date: {shown(path)}")
        if not stale:
            progress(args.quiet, f"{len(files)} generated files are up to date")
        return 1 if stale else 0
    for path, text in files.items():
        refuse_foreign(path, text)
    write_atomically(files, "-o", inputs=args.files)
    for path in sorted(files):
        progress(args.quiet, f"wrote {path}")
    return 0


def check_command(args: argparse.Namespace) -> int:
    from eomgen.check.report import table
    from eomgen.check.runner import check_system

    if args.plot is not None:
        check_writable(args.plot, "--plot", folder=True)
    elif args.degrees:
        raise SpecError(None, "--degrees changes only the pictures", "add --plot DIR")
    settings = tolerances(args)
    systems = [load(path, overrides(args.set)) for path in args.files]
    owners: dict[str, tuple[System, str]] = {}
    if args.plot is not None:
        for system in systems:
            claim(owners, code_name(system.model, args.form), system, "pictures")
    results = []
    pictures: dict[Path, bytes] = {}
    for system in systems:
        progress(False, f"checking {system.name} ...")
        results += check_system(system, args.form, args.plot, pictures, settings, args.degrees)
    if pictures:
        write_atomically(pictures, "--plot", inputs=args.files)
        for system in systems:
            if system.spec.checks.runs:
                folder = args.plot / code_name(system.model, args.form)
                progress(False, f"plots of {system.name} in {folder}")
    print(table(results))
    return 0 if all(r.passed for r in results) else 1


def analyse_command(args: argparse.Namespace) -> int:
    from eomgen.analysis.report import analyse, markdown

    if args.output is not None:
        check_writable(args.output, "-o", inputs=args.files)
    settings = overrides(args.set)
    reports = [markdown(analyse(load(path, settings).model)) for path in args.files]
    text = "\n".join(reports)
    if args.output is None:
        sys.stdout.write(text)
        sys.stdout.flush()
    else:
        write_atomically({args.output: text}, "-o", inputs=args.files)
    return 0
