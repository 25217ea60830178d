"""The argument parser of the `eomgen` command line (the commands are in eomgen.cli_commands
and eomgen.cli_linear). It imports only light modules, so that `--help` and `--version`
answer without loading SymPy."""

from __future__ import annotations

import argparse
import re
from pathlib import Path
from typing import Any, NoReturn

from eomgen.choices import DEFAULT_TARGET_NAMES, METHODS
from eomgen.choices import FORM_NAMES as FORMS
from eomgen.choices import TARGET_NAMES as TARGETS
from eomgen.cli_ensemble import add_ensemble_options
from eomgen.cli_export import add_export_parser
from eomgen.version import __version__

DESCRIPTION = """\
eomgen derives equations of motion from a YAML system file and emits a C99
header and a NumPy module for them.

  eomgen derive systems/spring_pendulum.yaml      # -> generated/spring_pendulum/
  eomgen derive --check systems/*.yaml            # exit 1 if generated/ is stale
  eomgen check systems/spring_pendulum.yaml       # integrate and compare with the checks
  eomgen simulate systems/sleigh.yaml -o s.csv    # one run's trajectory, every column named
  eomgen linearize systems/sleigh.yaml --at u=2   # A, B, C, D, eigenvalues, stability
  eomgen sweep systems/rolling_disc.yaml --at phi=pi/2 --at z=-R --at theta_dot=theta0_dot \\
      --param theta0_dot --from 5 --to 20 --steps 31 --plot disc.png
  eomgen analyse systems/sleigh.yaml              # conservation, integrability, reversal
  eomgen export fmu systems/sleigh.yaml -o fmu    # an FMI 2.0 (--fmi 3) FMU, ME and CS
  eomgen derive --target casadi systems/cart_pole.yaml   # casadi.Function objects
  eomgen derive --jacobians x,u systems/cart_pole.yaml  # no d(dx/dt)/dp in the code
  eomgen simulate systems/sleigh.yaml --ensemble T.csv --dask -o runs.csv   # many runs

The file format is described in docs/spec.md, bodies and frames in docs/bodies.md, the
forms in docs/formulations.md and docs/hamilton.md, analyses in docs/analysis.md,
linearisation in docs/linearisation.md, FMUs in docs/fmu.md, CasADi in docs/casadi.md and
ensembles in docs/ensembles.md.
"""


class Parser(argparse.ArgumentParser):
    """argparse with eomgen's error format (one error line and a hint) and negative
    numbers in exponent form (`--from -1e-3`) read as values, not as options."""

    def __init__(self, *args: Any, **kwargs: Any) -> None:
        super().__init__(*args, **kwargs)
        # argparse before Python 3.13 takes `-1e-3` for an option; this is its own hook
        self._negative_number_matcher = NEGATIVE_NUMBER

    def error(self, message: str) -> NoReturn:
        self.exit(
            2,
            f"{self.prog}: error: {message}\n"
            f"  hint: `{self.prog} --help` lists the arguments and options\n",
        )


NEGATIVE_NUMBER = re.compile(r"^-(\d+\.?\d*|\.\d+)([eE][-+]?\d+)?$")


def parser() -> argparse.ArgumentParser:
    """The argument parser of `eomgen` and its commands."""
    parser = Parser(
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
        default=",".join(DEFAULT_TARGET_NAMES),
        metavar="LIST",
        help=f"comma-separated targets among {', '.join(TARGETS)} "
        f"(default: {','.join(DEFAULT_TARGET_NAMES)}; casadi needs pip install eomgen[casadi])",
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
        "--scalar",
        default="double",
        choices=["double", "float"],
        help="floating type the C header computes in (default: double); 'float' emits a "
        "single-precision header for embedded targets (float literals, sinf, sqrtf, ...), "
        "accurate to a few 1e-7 relative times the condition of M; the NumPy module stays double",
    )
    derive.add_argument(
        "--jacobians",
        default="x,u,p",
        metavar="LIST",
        help="the sparse Jacobians of dx/dt the C and NumPy targets hold: comma-separated "
        "among x, u, p, or 'none' for the equations alone (default: x,u,p); a large model "
        "emits faster and smaller without those it does not need (the 32-link pendulum's "
        "d/dx and d/dp are two thirds of its emission)",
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
    _integration_options(check)
    check.add_argument(
        "--plot",
        metavar="DIR",
        type=Path,
        default=None,
        help="also draw each run into DIR/<system>/<k>-<run>.png: its `plot` paths (else its "
        "coordinates) and every check of the run (expectations with their errors, bounds, the "
        "drift of conserved quantities, decreasing ones, agree_forms) beside its tolerance",
    )
    check.add_argument(
        "--degrees",
        action="store_true",
        help="with --plot: draw quantities in rad, rad/s and rad/s^2 in degrees (errors and "
        "tolerances stay in the file's units)",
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
    _simulate_parser(sub)
    _linear_parsers(sub)
    add_export_parser(sub)
    return parser


def _integration_options(command: argparse.ArgumentParser) -> None:
    """--rtol, --atol and --method, shared by check and simulate."""
    command.add_argument(
        "--rtol",
        type=float,
        default=None,
        metavar="R",
        help="relative tolerance of the integrator (default: 1e-10)",
    )
    command.add_argument(
        "--atol",
        type=float,
        default=None,
        metavar="A",
        help="absolute tolerance per state (default: 1e-12; scaled by M_ii for momenta)",
    )
    command.add_argument(
        "--method",
        choices=list(METHODS),
        default=None,
        help="SciPy solve_ivp method (default: the run's `method`, else DOP853); Radau, BDF "
        "or LSODA for stiff systems",
    )


def _simulate_parser(sub: argparse._SubParsersAction) -> None:  # type: ignore[type-arg]
    simulate = sub.add_parser(
        "simulate",
        help="integrate one run and write its trajectory",
        description="Derive a system, compile its C, integrate one run (a run of the file's "
        "checks, by default the first; without runs, 10 s from rest at q = 0) and write the "
        "trajectory: t, the states, input channels, outputs and multipliers, one named column "
        "each. Without -o, print a summary of every column. A progress bar is shown on a "
        "terminal once a run takes more than a second.",
    )
    simulate.add_argument("file", metavar="FILE", help="system YAML file")
    simulate.add_argument("--run", metavar="NAME", default=None, help="which run of the file")
    simulate.add_argument(
        "--form",
        default=None,
        choices=sorted(FORMS),
        help="formulation to integrate (default: as for derive)",
    )
    simulate.add_argument(
        "--set",
        action="append",
        default=[],
        metavar="NAME=VALUE",
        help="override a parameter's value in the whole file (repeatable)",
    )
    simulate.add_argument(
        "--initial",
        action="append",
        default=[],
        metavar="NAME=VALUE",
        help="initial value of a coordinate, speed q_dot or quasi-velocity, a number or an "
        "expression of the parameters, over the run's own (repeatable)",
    )
    simulate.add_argument(
        "--input",
        action="append",
        default=[],
        metavar="NAME=EXPR",
        help="an input channel as an expression of t and the parameters, over the run's own "
        "(repeatable)",
    )
    simulate.add_argument(
        "--t-end", type=float, default=None, metavar="T", help="end time (default: the run's)"
    )
    simulate.add_argument(
        "--samples",
        type=int,
        default=None,
        metavar="N",
        help="equally spaced samples written, from dense output (default: the run's, at least "
        "1001)",
    )
    _integration_options(simulate)
    simulate.add_argument(
        "-o",
        "--output",
        type=Path,
        default=None,
        metavar="OUT.csv|OUT.npz",
        help="write the trajectory: a CSV table (two comment lines, then a header of column "
        "names) or a NumPy archive (data, columns, units)",
    )
    simulate.add_argument(
        "--plot",
        metavar="DIR",
        type=Path,
        default=None,
        help="also draw the trajectory into DIR/<system>/simulate-<run>.png: coordinates, "
        "speeds, inputs, outputs and multipliers against t, with the file's units",
    )
    simulate.add_argument(
        "--degrees",
        action="store_true",
        help="draw quantities in rad, rad/s or rad/s^2 in degrees (with --plot)",
    )
    add_ensemble_options(simulate)


AT_HELP = (
    "operating point value, e.g. --at phi=pi/2 (repeatable): a coordinate, speed q_dot, "
    "quasi-velocity, state of the linearised form or input channel (--at tau=m*g*l*sin(0.5) "
    "holds a pendulum at 0.5), as a number or an expression of the parameters; unnamed states "
    "and channels are 0, dependent speeds follow from the constraints"
)


JSON_HELP = (
    "print a JSON document instead of the Markdown report, for scripts: the operating point "
    "(states and inputs by name), the parameters, A, B, C, D, the eigenvalues {re, im} and the "
    "stability verdict, every number to full double precision (docs/linearisation.md)"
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
    shape = linear.add_mutually_exclusive_group()
    shape.add_argument(
        "--matrices", action="store_true", help="also print A, B, C and D as NumPy arrays"
    )
    shape.add_argument("--json", action="store_true", help=JSON_HELP)
    linear.add_argument(
        "-o",
        "--output",
        type=Path,
        default=None,
        metavar="FILE",
        help="write the report (or with --json the JSON) to FILE instead of printing it",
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
        "--json",
        action="store_true",
        help="print a JSON document instead of the table: each step as in `linearize --json`, "
        "and the boundaries",
    )
    sweep.add_argument(
        "-o",
        "--output",
        type=Path,
        default=None,
        metavar="FILE",
        help="write the table (or with --json the JSON) to FILE instead of printing it",
    )
    sweep.add_argument(
        "--plot",
        type=Path,
        default=None,
        metavar="FILE.png",
        help="also draw Re λ and Im λ against the parameter into FILE.png",
    )
    add_ensemble_options(sweep, replaces=("param", "start", "stop"))
