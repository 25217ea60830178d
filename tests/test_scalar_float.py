"""The single-precision header of `eomgen derive --scalar float`: it compiles without one stray
double, and it computes in float what the (double) NumPy module computes, to float accuracy.

Tolerance. The states, parameters and inputs are float numbers, given exactly to both sides,
so the difference is the float arithmetic alone. Each emitted value is a straight-line
evaluation (after CSE) of at most a few hundred operations, each rounding with relative error
u = 2⁻²⁴ ≈ 6e-8 (sinf, cosf, ... within about 1 ulp), so its error is bounded by about
depth·u ≈ 300 u ≈ 2e-5 times the magnitudes of its terms; at states in [-0.5, 0.5], away
from the singular configurations of these systems (the spring pendulum's r = r0 + x0 -> 0),
those stay within a small factor of the result. A solve M z = F amplifies the errors by the
condition of M; Skeel's ‖ |M⁻¹| |M| ‖∞ is the one that bounds elimination, and unlike the
2-norm condition it is blind to the scaling of M's rows (the rolling disc's M has entries
1 and 1.6e-4: cond₂ 4e4, Skeel 8e2). Hence the norm-wise bound
max|c - numpy| / max|numpy| ≤ 300 u · max(1, Skeel(M)) for every result at every state.
Measured: at most 4.6 u · max(1, Skeel(M)), so the bound holds with a margin of about 65.
The same harness run on the double header must agree to 1e-12 · max(1, Skeel(M)) (measured:
2.4e-16), so a mistake in the harness or the comparison cannot hide behind the float
tolerance; and the float results must differ from the double header's rounded to float,
which they would equal if the header computed in double and only stored floats.
"""

from __future__ import annotations

import ctypes
import re
import shutil
import subprocess
from dataclasses import dataclass
from fractions import Fraction
from pathlib import Path
from types import ModuleType
from typing import Any

import numpy as np
import pytest
import sympy
from conftest import REPO

import eomgen
from eomgen.check.modules import load_module
from eomgen.cli import main
from eomgen.emit.printing import FLOAT, CPrinter, float_literal, nearest_float
from eomgen.emit.render import render
from eomgen.errors import ModelError
from eomgen.linear.emit import linear_files

WARNINGS = ["-Wall", "-Wextra", "-Wpedantic", "-Werror", "-Wdouble-promotion", "-Wfloat-conversion"]
U = 2.0**-24  # unit roundoff of float
FLOAT_TOL = 300 * U  # ≈ 1.8e-5, per unit of Skeel's condition of M: see the module docstring
DOUBLE_TOL = 1e-12
STATES = 12

CASES = {  # id: (system file, form, overrides)
    "sleigh": ("sleigh.yaml", None, {}),  # multipliers: a KKT solve by LDL'
    "sleigh_minimal": ("sleigh.yaml", "minimal", {}),
    "sleigh_hamilton": ("sleigh.yaml", "hamilton", {}),
    "rolling_disc": ("rolling_disc.yaml", None, {}),
    "n_link_pendulum_4": ("n_link_pendulum.yaml", None, {"N": 4}),
    "transmission_line_3": ("transmission_line.yaml", None, {"n": 3}),  # an input channel
    "example_2_18": ("first_order/example_2_18.yaml", None, {}),  # nothing solved
}
LINEAR_CASES = {
    "spring_pendulum_linear": ("spring_pendulum.yaml", {}),
    "transmission_line_3_linear": ("transmission_line.yaml", {"n": 3}),
}
CTYPES = {"float": (np.float32, ctypes.c_float), "double": (np.float64, ctypes.c_double)}


def _compile(header: Path, upper: str, scalar: str) -> ctypes.CDLL:
    """The header built with every function exported, under the strict warnings."""
    source = header.with_name(f"{header.stem}_{scalar}.c")
    source.write_text(f'#define {upper}_IMPLEMENTATION\n#include "{header.name}"\n')
    library = source.with_suffix(".so")
    subprocess.run(
        [
            "gcc",
            "-std=c99",
            *WARNINGS,
            "-O1",
            "-shared",
            "-fPIC",
            str(source),
            "-o",
            str(library),
            "-lm",
        ],
        check=True,
        capture_output=True,
    )
    return ctypes.CDLL(str(library))


@dataclass
class Built:
    """One case: the NumPy module (double), and the header compiled in float and in double."""

    name: str
    module: ModuleType
    base: ModuleType  # the module whose mass_matrix gives the condition of M
    libraries: dict[str, ctypes.CDLL]
    headers: dict[str, Path]

    def call(self, function: str, scalar: str, args: list[np.ndarray], sizes: list[int]) -> Any:
        """`function`(t, x, p, u, out...) of the header in `scalar`; the outputs as doubles."""
        dtype, ctype = CTYPES[scalar]
        pointer = ctypes.POINTER(ctype)
        t, *arrays = args
        inputs = [np.ascontiguousarray(np.append(a, 0.0), dtype) for a in arrays]  # never empty
        outputs = [np.zeros(max(n, 1), dtype) for n in sizes]
        c_function = getattr(self.libraries[scalar], f"{self.name}_{function}".rstrip("_"))
        c_function.restype = ctypes.c_int
        c_function.argtypes = [ctype] + [pointer] * (len(inputs) + len(outputs))
        status = c_function(
            ctype(float(t[0])), *[a.ctypes.data_as(pointer) for a in inputs + outputs]
        )
        assert status == 0, f"{self.name}_{function} ({scalar}) returned {status}"
        return [o[:n].astype(np.float64) for o, n in zip(outputs, sizes)]

    def condition(self, x: np.ndarray, p: np.ndarray, u: np.ndarray) -> float:
        """max(1, Skeel's condition number ‖ |M⁻¹| |M| ‖∞ of M at the state): the factor by
        which the solve can amplify relative errors, blind to how M's rows are scaled."""
        mass = np.asarray(self.base.mass_matrix(0.25, x, p, u if u.size else None))
        if not mass.size:
            return 1.0
        skeel = np.abs(np.linalg.inv(mass)) @ np.abs(mass)
        return max(1.0, float(np.linalg.norm(skeel, np.inf)))


def _build(folder: Path, eqs: eomgen.Equations, files: dict[str, dict[Path, str]]) -> Built:
    """Write the float and double files of one case and compile both headers."""
    headers, module_path = {}, None
    for scalar, texts in files.items():
        (folder / scalar).mkdir()
        for path, text in texts.items():
            target = folder / scalar / path.name
            target.write_text(text)
            if target.suffix == ".h":
                headers[scalar] = target
            else:
                module_path = target
    assert module_path is not None
    name = headers["float"].stem
    module = load_module(module_path, f"{name}_scalar_test")
    base = module
    if name.endswith("_linear"):  # M of the form the linearisation is built on
        base_text = render(eqs, ("numpy",))[f"{eqs.name}.py"]
        (folder / f"{eqs.name}.py").write_text(base_text)
        base = load_module(folder / f"{eqs.name}.py", f"{eqs.name}_scalar_base")
    libraries = {s: _compile(h, name.upper(), s) for s, h in headers.items()}
    return Built(name, module, base, libraries, headers)


@pytest.fixture(scope="module", params=sorted(CASES))
def built(request: pytest.FixtureRequest, tmp_path_factory: pytest.TempPathFactory) -> Built:
    file, form, overrides = CASES[request.param]
    eqs = eomgen.load(REPO / "systems" / file, overrides).derive(form)
    folder = tmp_path_factory.mktemp(request.param)
    files = {
        scalar: {Path(n): t for n, t in render(eqs, ("c", "numpy"), scalar).items()}
        for scalar in ("float", "double")
    }
    return _build(folder, eqs, files)


@pytest.fixture(scope="module", params=sorted(LINEAR_CASES))
def linear(request: pytest.FixtureRequest, tmp_path_factory: pytest.TempPathFactory) -> Built:
    file, overrides = LINEAR_CASES[request.param]
    system = eomgen.load(REPO / "systems" / file, overrides)
    eqs = system.derive(eomgen.linear.base_form(system))
    folder = tmp_path_factory.mktemp(request.param)
    files = {s: linear_files(eqs, folder, system.model, s) for s in ("float", "double")}
    return _build(folder, eqs, files)


def _points(built: Built) -> list[list[np.ndarray]]:
    """Random (t, x, p, u), every number a float (so both sides read the same values)."""
    m = built.module
    rng = np.random.default_rng(11)
    points = []
    for _ in range(STATES):
        x = rng.uniform(-0.5, 0.5, m.NX)
        p = np.asarray(m.DEFAULT_PARAMETERS) * rng.uniform(0.9, 1.1, m.NP)
        u = rng.uniform(-1.0, 1.0, m.NU)
        points.append(
            [np.array([0.25])] + [a.astype(np.float32).astype(np.float64) for a in (x, p, u)]
        )
    return points


def _full_results(built: Built, scalar: str | None, point: list[np.ndarray]) -> list[np.ndarray]:
    """rhs, outputs and the three Jacobians at `point`: from the header in `scalar`, or from
    the NumPy module when `scalar` is None."""
    m = built.module
    t, x, p, u = point
    if scalar is None:
        uu = u if m.NU else None
        return [
            np.asarray(m.rhs(t[0], x, p, uu)),
            np.asarray(m.outputs(t[0], x, p, uu)),
            *[np.asarray(getattr(m, f"jacobian_{w}")(t[0], x, p, uu)) for w in "xup"],
        ]
    results = []
    for function, size in [("rhs", m.NX), ("outputs", m.NY)] + [
        (f"jacobian_{w}", getattr(m, f"JAC_{w.upper()}_NNZ")) for w in "xup"
    ]:
        results += built.call(function, scalar, point, [size])
    return results


def _linear_results(built: Built, scalar: str | None, point: list[np.ndarray]) -> list[np.ndarray]:
    """A, B, C and D (flattened, row-major) at `point`, as _full_results."""
    m = built.module
    t, x, p, u = point
    if scalar is None:
        return [np.asarray(a).ravel() for a in m.matrices(t[0], x, p, u if m.NU else None)]
    sizes = [m.NX * m.NX, m.NX * m.NU, m.NY * m.NX, m.NY * m.NU]
    return built.call("", scalar, point, sizes)  # the function is named <name>_linear


def _errors(built: Built, results: Any, scalar: str) -> tuple[float, list[np.ndarray]]:
    """The worst norm-wise error of the header in `scalar` against NumPy, in units of
    max(1, Skeel(M)), over all points and results; and the header's results."""
    worst, produced = 0.0, []
    for point in _points(built):
        reference = results(built, None, point)
        header = results(built, scalar, point)
        cond = built.condition(*point[1:])
        for ref, got in zip(reference, header):
            assert got.shape == ref.shape
            if ref.size and np.max(np.abs(ref)) > 0.0:
                error = np.max(np.abs(got - ref)) / np.max(np.abs(ref))
                worst = max(worst, error / cond)
        produced += header
    return worst, produced


def _check(built: Built, results: Any) -> None:
    float_worst, in_float = _errors(built, results, "float")
    double_worst, in_double = _errors(built, results, "double")
    assert double_worst <= DOUBLE_TOL, f"double header: {double_worst:.3g} x Skeel(M)"
    assert float_worst <= FLOAT_TOL, f"float header: {float_worst:.3g} x Skeel(M)"
    assert float_worst > 10 * DOUBLE_TOL  # it is not the double arithmetic
    rounded = [d.astype(np.float32) for d in in_double]
    assert any(np.any(f.astype(np.float32) != r) for f, r in zip(in_float, rounded)), (
        "the float header gives the double header's results rounded to float"
    )


def test_float_header_matches_numpy(built: Built) -> None:
    _check(built, _full_results)


def test_float_linear_header_matches_numpy(linear: Built) -> None:
    _check(linear, _linear_results)


def test_float_header_compiles_as_cpp(built: Built) -> None:
    """g++ with the same warnings: no double promotion or narrowing in C++ either."""
    compiler = shutil.which("g++")
    if compiler is None:
        pytest.skip("no g++")
    header = built.headers["float"]
    source = header.with_name(f"{header.stem}_cpp.cpp")
    source.write_text(f'#define {built.name.upper()}_IMPLEMENTATION\n#include "{header.name}"\n')
    subprocess.run(
        [compiler, "-std=c++11", *WARNINGS, "-c", str(source), "-o", str(source.with_suffix(".o"))],
        check=True,
    )


def _code(text: str) -> str:
    """`text` without its comments."""
    return re.sub(r"/\*.*?\*/", "", text, flags=re.S)


def test_float_header_names_its_scalar(built: Built) -> None:
    upper = built.name.upper()
    text = built.headers["float"].read_text()
    assert f"#define {upper}_SCALAR float\n" in text
    assert text.index(f"{upper}_SCALAR") < text.index(f"{upper}_EOMGEN_VERSION")  # at the top
    assert not re.search(r"\bdouble\b", _code(text))
    assert re.search(r"\bfloat\b", _code(text))
    double = built.headers["double"].read_text()
    assert f"{upper}_SCALAR" not in double
    assert not re.search(r"\b(sinf|cosf|fabsf)\(|[0-9]f\b", _code(double))


def test_float_math_functions() -> None:
    """Each <math.h> function the C printer emits has its float name, constants float literals."""
    x, y = sympy.symbols("x y")
    printer = CPrinter({x: "x", y: "y"}, FLOAT)
    cases = {
        sympy.sin(x): "sinf(x)",
        sympy.cos(x): "cosf(x)",
        sympy.tan(x): "tanf(x)",
        sympy.tanh(x): "tanhf(x)",
        sympy.sinh(x): "sinhf(x)",
        sympy.exp(x): "expf(x)",
        sympy.log(x): "logf(x)",
        sympy.sqrt(x): "sqrtf(x)",
        x ** sympy.Rational(3, 2): "(sqrtf(x)*x)",  # a half-integer power: sqrt, not pow
        x ** sympy.Rational(11, 2): "powf(x, 5.5f)",
        x**7: "powf(x, 7)",
        1 / x: "1.0f/x",
        x**-2: "(1.0f/(x*x))",
        sympy.Abs(x): "fabsf(x)",
        sympy.atan2(y, x): "atan2f(y, x)",
        sympy.asin(x): "asinf(x)",
        sympy.acos(x): "acosf(x)",
        sympy.atan(x): "atanf(x)",
        sympy.Max(x, y): "fmaxf(x, y)",
        sympy.pi * x: "3.1415927f*x",
        sympy.E * x: "2.7182817f*x",
        sympy.Float(0.1) * x: "0.1f*x",
        3 * x: "3*x",  # an integer stays one
        2**30 * y: "1.0737418e+09f*y",  # above 2**24 a float literal
    }
    for expr, text in cases.items():
        assert printer.doprint(expr) == text


def test_float_literals_round_once() -> None:
    """A constant is rounded to float from its exact value: 1 + 2⁻²⁴ + 2⁻⁶⁰ is just above the
    midpoint of 1 and the next float, which rounding to double first would erase (and then
    round to even, down to 1)."""
    above = Fraction(1) + Fraction(1, 2**24) + Fraction(1, 2**60)
    assert float_literal(above) == "1.0000001f"
    assert np.float32(float(above)) == np.float32(1.0)  # what rounding twice gives
    assert float_literal(Fraction(1) + Fraction(1, 2**24)) == "1.0f"  # a tie: to even
    rng = np.random.default_rng(5)
    for value in rng.standard_normal(2000) * 10.0 ** rng.integers(-40, 38, 2000):
        text = float_literal(float(value))
        assert np.float32(text[:-1]) == nearest_float(Fraction(float(value))) == np.float32(value)
        significant = text[:-1].split("e")[0].replace("-", "").replace(".", "").lstrip("0")
        assert len(significant) <= 9  # the shortest text: at most FLT_DECIMAL_DIG digits
    with pytest.raises(ModelError, match="not a finite float"):
        float_literal(3.5e38)


def test_derive_scalar_option(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    """--scalar float writes a float header and the same (double) NumPy module."""
    system = REPO / "systems" / "spring_pendulum.yaml"
    assert main(["derive", "-q", "--scalar", "float", str(system), "-o", str(tmp_path)]) == 0
    folder = tmp_path / "spring_pendulum"
    assert "#define SPRING_PENDULUM_SCALAR float" in (folder / "spring_pendulum.h").read_text()
    golden = REPO / "generated" / "spring_pendulum" / "spring_pendulum.py"
    assert (folder / "spring_pendulum.py").read_text() == golden.read_text()
    with pytest.raises(SystemExit) as info:
        main(["derive", "-q", "--scalar", "half", str(system), "-o", str(tmp_path)])
    assert info.value.code == 2
    assert "--scalar: invalid choice: 'half'" in capsys.readouterr().err


def test_render_refuses_an_unknown_scalar() -> None:
    eqs = eomgen.load(REPO / "systems" / "spring_pendulum.yaml").derive()
    with pytest.raises(ValueError, match="unknown scalar 'half'"):
        render(eqs, ("c",), "half")
    assert (
        render(eqs, ("c",))["spring_pendulum.h"]
        == (REPO / "generated" / "spring_pendulum" / "spring_pendulum.h").read_text()
    )
