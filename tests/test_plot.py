"""`eomgen check --plot DIR`: one PNG per run, one panel per check, each with labelled axes
(units where the file gives them), labelled tolerance bands and whole-valued ticks."""

from __future__ import annotations

import io
import math
import os
import stat
from pathlib import Path

import numpy as np
import pytest
from matplotlib.axes import Axes

from eomgen.api import load
from eomgen.check import agreement
from eomgen.check.plot import figure, plot_run
from eomgen.check.plot_samples import FINE
from eomgen.check.plot_units import Units, per_second
from eomgen.check.runner import Checker, check_system
from eomgen.cli import main
from eomgen.errors import SpecError

OSCILLATOR = """\
name: oscillator
parameters:
  m: {value: 2.0, units: kg}
  k: {value: 8.0, units: N/m}
  A: {value: 0.5, units: m}
  c: {value: 0.0, units: N s/m}
coordinates:
  - x: {units: m}
kinetic: m/2*x_dot**2
potential: k/2*x**2
forces: {x: -c*x_dot}
checks:
  agree_forms: [lagrange, hamilton]
  runs:
    - name: sine, with a phase portrait
      t_end: 3
      initial: {x: 0, x_dot: A*sqrt(k/m)}
      plot: [[x, x_dot]]
      expect:
        x: A*sin(sqrt(k/m)*t)
        energy: {value: k*A**2/2, tol: 1e-9}
        x_dot: {value: A*sqrt(k/m)*cos(sqrt(k/m)*t), from: 1, to: 2, tol: 1e-8}
      bounded: {abs(x): 1.01*A}
      conserved: {energy: 1e-9}
    - name: sine, with a phase portrait
      t_end: 1
      parameters: {c: 0.5}
      initial: {x: A}
      decreasing: {energy: 1e-9}
"""
SPIN = """\
name: spin
parameters: {w: {value: 0.5, units: rad/s}}
coordinates: [{theta: {units: rad}}]
kinetic: theta_dot**2/2
checks:
  runs:
    - name: uniform
      t_end: 2
      initial: {theta_dot: w}
      expect:
        theta: w*t
        theta_dot: w
"""
PNG = b"\x89PNG\r\n\x1a\n"
MINUS = "\N{MINUS SIGN}"


def write(tmp_path: Path, text: str, name: str = "oscillator") -> Path:
    path = tmp_path / f"{name}.yaml"
    path.write_text(text, encoding="utf-8")
    return path


class Drawn:
    """The oscillator's two runs, checked and drawn once for the module."""

    def __init__(self, folder: Path) -> None:
        self.system = load(write(folder, OSCILLATOR))
        self.checker = Checker(self.system, self.system.derive(), folder / "code")
        runs = self.system.spec.checks.runs
        self.trajectories = [self.checker.integrate(run, dense=True) for run in runs]
        forms = agreement.form_runs(self.system, folder / "forms", dense=True)
        self.results = [r for tr in self.trajectories for r in self.checker.run_results(tr)]
        self.results += agreement.form_agreement(self.system, forms)
        self.figures = []
        for k, traj in enumerate(self.trajectories):
            others = [(f.form, f.trajectories[k]) for f in forms]
            fig, panels = figure(self.checker, traj, others)
            fig.savefig(io.BytesIO(), format="png")  # lays out and labels the ticks
            self.figures.append((fig, panels))

    def panel(self, run: int, title: str) -> list[Axes]:
        parts = [part for name, part in self.figures[run][1] if name == title]
        assert len(parts) == 1, title
        return list(parts[0].axes)

    def result(self, ending: str) -> float:
        """The error of the first run's check whose row ends so (both runs have one name)."""
        return next(r.error for r in self.results if r.check.endswith(ending))


@pytest.fixture(scope="module")
def drawn(tmp_path_factory: pytest.TempPathFactory) -> Drawn:
    return Drawn(tmp_path_factory.mktemp("plot"))


def band(ax: Axes, name: str) -> tuple[float, float]:
    """The y extent of the shaded band labelled `name`, which the legend names too."""
    (patch,) = [p for p in ax.patches if p.get_label() == name]
    legend = ax.get_legend()
    assert legend is not None and name in [t.get_text() for t in legend.get_texts()]
    y0 = patch.get_y()  # type: ignore[attr-defined]
    return y0, y0 + patch.get_height()  # type: ignore[attr-defined]


def test_one_panel_per_check(drawn: Drawn) -> None:
    titles = [[title for title, _ in panels] for _, panels in drawn.figures]
    assert titles == [
        [
            "path",
            "expect: x",
            "expect: energy",
            "expect: x_dot",
            "bounded: abs(x)",
            "conserved: energy",
            "forms agree: q(t)",
        ],
        ["coordinates", "decreasing: energy", "forms agree: q(t)"],
    ]


def test_axes_carry_units_where_the_file_gives_them(drawn: Drawn) -> None:
    (path,) = drawn.panel(0, "path")
    assert (path.get_xlabel(), path.get_ylabel()) == ("x [m]", "x_dot [m/s]")
    assert path.get_aspect() == "auto"  # m against m/s: no equal scales for a phase portrait
    value, error = drawn.panel(0, "expect: x")
    assert value.get_ylabel() == "x [m]"
    assert (error.get_ylabel(), error.get_xlabel(), error.get_yscale()) == (
        "|error| [m]",
        "t [s]",
        "log",
    )
    value, error = drawn.panel(0, "expect: energy")  # an output: no unit rather than a guess
    assert (value.get_ylabel(), error.get_ylabel()) == ("energy", "|error|")
    (drift,) = drawn.panel(0, "conserved: energy")
    assert drift.get_ylabel() == "energy(t) − energy(0)"
    (coordinates,) = drawn.panel(1, "coordinates")
    assert coordinates.get_ylabel() == "coordinates [m]"
    legend = coordinates.get_legend()
    assert legend is not None and [t.get_text() for t in legend.get_texts()] == ["x [m]"]
    value, steps = drawn.panel(1, "decreasing: energy")
    assert (value.get_ylabel(), steps.get_ylabel(), steps.get_xlabel()) == (
        "energy",
        "Δenergy",
        "t [s]",
    )


def test_tolerances_are_labelled_bands(drawn: Drawn) -> None:
    _, error = drawn.panel(0, "expect: x")
    low, high = band(error, f"tolerance 1e{MINUS}8")
    assert low < error.get_ylim()[0] and high == pytest.approx(1e-8)
    (drift,) = drawn.panel(0, "conserved: energy")
    assert band(drift, f"tolerance ±1e{MINUS}9") == pytest.approx((-1e-9, 1e-9))
    _, steps = drawn.panel(1, "decreasing: energy")
    low, high = band(steps, f"excluded: a rise over 1e{MINUS}9")
    assert low == pytest.approx(1e-9) and high >= steps.get_ylim()[1]
    (bounded,) = drawn.panel(0, "bounded: abs(x)")
    assert [c.get_label() for c in bounded.collections] == ["excluded"]


def test_no_axis_has_an_offset_or_a_common_factor(drawn: Drawn) -> None:
    for _, panels in drawn.figures:
        for _, part in panels:
            for ax in part.axes:
                assert ax.xaxis.get_offset_text().get_text() == ""
                assert ax.yaxis.get_offset_text().get_text() == ""
    value, _ = drawn.panel(0, "expect: energy")  # E = 1 to 1e-10: drawn as the constant it is
    low, high = value.get_ylim()
    assert (low, high) == pytest.approx((0.95, 1.05), abs=1e-8)
    (drift,) = drawn.panel(0, "conserved: energy")
    labels = [t.get_text() for t in drift.get_yticklabels()]
    assert f"1e{MINUS}9" in labels and "0" in labels  # each tick its whole value


def test_the_motion_is_drawn_smooth_and_the_errors_where_checked(drawn: Drawn) -> None:
    value, error = drawn.panel(0, "expect: x")
    computed, expected = value.get_lines()
    t, x = computed.get_xydata().T  # type: ignore[union-attr]
    assert len(t) == FINE  # from the continuous solution, not the 201 samples
    assert np.max(np.abs(x - 0.5 * np.sin(2.0 * t))) < 1e-7
    assert expected.get_linestyle() == "--"
    line = error.get_lines()[0]
    assert len(line.get_xdata()) == 201  # type: ignore[arg-type]
    worst = drawn.result("x = A*sin(sqrt(k/m)*t)")
    assert np.max(line.get_ydata()) == worst  # type: ignore[arg-type]
    (drift,) = drawn.panel(0, "conserved: energy")
    (line,) = drift.get_lines()
    assert line.get_ydata()[0] == 0.0  # type: ignore[index]
    assert np.max(np.abs(line.get_ydata())) == drawn.result("energy conserved")  # type: ignore[arg-type]
    (path,) = drawn.panel(0, "path")
    assert [len(ln.get_xdata()) for ln in path.get_lines()] == [FINE, 1, 0]  # type: ignore[arg-type]


def test_windows_bounds_and_the_forms_agreement_are_drawn(drawn: Drawn) -> None:
    value, error = drawn.panel(0, "expect: x_dot")
    t = error.get_lines()[0].get_xdata()
    assert min(t) >= 1.0 - 1e-9 and max(t) <= 2.0 + 1e-9  # type: ignore[type-var]
    assert "checked window" in [p.get_label() for p in value.patches]
    (bounded,) = drawn.panel(0, "bounded: abs(x)")
    labels = [ln.get_label() for ln in bounded.get_lines()]
    assert labels[:2] == ["abs(x)", "bound"] and labels[2].startswith("nearest the bound: ")
    forms, differences = drawn.panel(0, "forms agree: q(t)")
    assert len(forms.get_lines()) == 2  # one coordinate in each of two forms
    assert [ln.get_linestyle() for ln in forms.get_lines()] == ["-", "--"]
    hamilton = differences.get_lines()[0]
    assert str(hamilton.get_label()).startswith("hamilton: max ")
    assert np.max(hamilton.get_ydata()) == pytest.approx(  # type: ignore[arg-type]
        max(drawn.result("q(t) of hamilton = lagrange"), differences.get_ylim()[0])
    )
    band(differences, f"tolerance 1e{MINUS}8")


def test_degrees_on_request(tmp_path: Path) -> None:
    system = load(write(tmp_path, SPIN, "spin"))
    checker = Checker(system, system.derive(), tmp_path / "code")
    traj = checker.integrate(system.spec.checks.runs[0], dense=True)
    radians = dict(figure(checker, traj)[1])
    degrees = dict(figure(checker, traj, degrees=True)[1])
    plain, _ = radians["expect: theta"].axes
    value, error = degrees["expect: theta"].axes
    assert plain.get_ylabel() == "theta [rad]"
    assert (value.get_ylabel(), error.get_ylabel()) == ("theta [deg]", "|error| [rad]")
    assert degrees["expect: theta_dot"].axes[0].get_ylabel() == "theta_dot [deg/s]"
    shown, given = value.get_lines()[0].get_ydata(), plain.get_lines()[0].get_ydata()
    assert np.allclose(shown, np.degrees(given), rtol=1e-15, atol=0)  # type: ignore[arg-type]
    assert degrees["coordinates"].axes[0].get_ylabel() == "coordinates [deg]"


UNITS = """\
name: units
parameters: {k: {value: 2, units: N/m}, c: {value: 1, units: N s/m}, A: 1}
coordinates:
  - x: {units: m}
  - "q[1..2]": {units: rad}
  - s
kinetic: x_dot**2 + q_dot[1]**2 + q_dot[2]**2 + s_dot**2
"""


def test_units_are_known_only_where_stated(tmp_path: Path) -> None:
    units = Units(load(write(tmp_path, UNITS, "units")))
    stated = ["t", "x", "x_dot", "x_ddot", " - x ", "abs(-x)", "(x_dot)", "q[1]", "q_dot[2]"]
    assert [units.of(q) for q in stated] == [
        "s",
        "m",
        "m/s",
        "m/s^2",
        "m",
        "m",
        "m/s",
        "rad",
        "rad/s",
    ]
    assert [units.of(q) for q in ["q_ddot[1]", "k", "c"]] == ["rad/s^2", "N/m", "N s/m"]
    unknown = ["s", "s_dot", "A", "energy", "x + A", "2*x", "abs(x) - abs(x)", "(x)*(x)"]
    assert [units.of(q) for q in unknown] == [""] * len(unknown)
    shown = Units(load(write(tmp_path, UNITS, "units")), degrees=True)
    assert shown.shown("q_dot[1]").units == "deg/s"
    assert shown.shown("q_dot[1]").factor == pytest.approx(180 / math.pi, rel=1e-15)
    assert (shown.shown("x").units, shown.shown("x").factor) == ("m", 1.0)
    assert [per_second(u) for u in ["m", "m/s", "rad/s^2", "kg m", "kg/m", "1"]] == [
        "m/s",
        "m/s^2",
        "rad/s^3",
        "kg m/s",
        "(kg/m)/s",
        "1/s",
    ]


def test_pictures_are_written_one_per_run(drawn: Drawn, tmp_path: Path) -> None:
    first, second = drawn.trajectories
    path, titles = plot_run(drawn.checker, first, tmp_path / "plots")
    assert path.read_bytes()[:8] == PNG and titles[0] == "path"
    other, _ = plot_run(drawn.checker, second, tmp_path / "plots")  # equal names do not collide
    assert other.parent == path.parent
    assert sorted(p.name for p in path.parent.iterdir()) == [
        "1-sine-with-a-phase-portrait.png",
        "2-sine-with-a-phase-portrait.png",
    ]


def test_cli_writes_the_pictures(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    source = write(tmp_path, SPIN, "spin")
    assert main(["check", str(source), "--plot", str(tmp_path / "pics"), "--degrees"]) == 0
    files = sorted((tmp_path / "pics" / "spin").glob("*.png"))
    assert [f.name for f in files] == ["1-uniform.png"] and files[0].read_bytes()[:8] == PNG
    assert not list((tmp_path / "pics").rglob("*.tmp"))
    assert "plots of spin in" in capsys.readouterr().err


def test_degrees_without_plot_is_refused(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    assert main(["check", str(write(tmp_path, SPIN, "spin")), "--degrees"]) == 2
    assert "--degrees changes only the pictures" in capsys.readouterr().err


@pytest.mark.parametrize(
    ("plot", "where", "message"),
    [
        ("plot: x", (18, 13), "'plot' must be a list of [horizontal, vertical] pairs"),
        ("plot: [[x, x_dot, t]]", (18, 14), "each entry of 'plot' is a pair"),
    ],
)
def test_bad_plot_key_is_located(
    tmp_path: Path, plot: str, where: tuple[int, int], message: str
) -> None:
    path = write(tmp_path, OSCILLATOR.replace("plot: [[x, x_dot]]", plot))
    with pytest.raises(SpecError) as info:
        load(path)
    assert message in info.value.message
    assert info.value.location is not None
    assert (info.value.location.line, info.value.location.column) == where


def test_written_files_get_the_usual_mode(tmp_path: Path) -> None:
    """Atomic writes go through mkstemp (mode 0600); the result must be 0666 less the umask."""
    old = os.umask(0o022)
    try:
        source = write(tmp_path, SPIN, "spin")
        assert main(["derive", str(source), "-o", str(tmp_path / "gen"), "-q"]) == 0
        assert main(["check", str(source), "--plot", str(tmp_path / "pics")]) == 0
    finally:
        os.umask(old)
    written = [*(tmp_path / "gen").rglob("*.*"), *(tmp_path / "pics").rglob("*.png")]
    assert len(written) == 3
    assert {stat.S_IMODE(f.stat().st_mode) for f in written} == {0o644}


def test_unknown_plot_quantity_is_an_error_without_plot_too(tmp_path: Path) -> None:
    path = write(tmp_path, OSCILLATOR.replace("plot: [[x, x_dot]]", "plot: [[x, zz]]"))
    with pytest.raises(SpecError) as info:
        check_system(load(path))
    assert "unknown symbol 'zz'" in info.value.message
    assert info.value.location is not None
    assert (info.value.location.line, info.value.location.column) == (18, 18)
