"""The Python API as a library: a system loaded from a path, YAML text or a mapping is the
same system, errors are located in each, an emitted module loads in one call, and neither
`import eomgen` nor `eomgen --help`/`--version` loads SymPy."""

from __future__ import annotations

import dataclasses
import math
import subprocess
import sys
import textwrap
from pathlib import Path
from typing import Any

import numpy as np
import pytest
import sympy
import yaml
from conftest import REPO

import eomgen
from eomgen.choices import DEFAULT_TARGET_NAMES, FORM_NAMES, TARGET_NAMES
from eomgen.derive.forms import FORMS
from eomgen.emit.render import DEFAULT_TARGETS, TARGETS
from eomgen.equations import Equations
from eomgen.errors import SpecError

# (file, overrides, form): unconstrained, constrained with multipliers, a family with a
# structural size, bodies, and a first-order file
SAME = [
    ("spring_pendulum.yaml", None, None),
    ("sleigh.yaml", None, "minimal"),
    ("n_link_pendulum.yaml", {"N": 3}, None),
    ("rolling_disc.yaml", None, None),
    ("first_order/example_2_18.yaml", None, None),
]


def _unsourced(eqs: Equations) -> Equations:
    """Equations without the record of where they were read from."""
    return dataclasses.replace(eqs, source_path="", source_hash="")


@pytest.mark.parametrize(("name", "overrides", "form"), SAME, ids=[s[0] for s in SAME])
def test_path_text_and_mapping_derive_identical_equations(
    name: str, overrides: dict[str, float] | None, form: str | None
) -> None:
    path = REPO / "systems" / name
    text = path.read_text(encoding="utf-8")
    from_path = eomgen.load(path, overrides)
    from_text = eomgen.loads(text, overrides)
    from_mapping = eomgen.load_mapping(yaml.safe_load(text), overrides)
    assert from_text.spec.path == "<string>" and from_mapping.spec.path == "<mapping>"
    assert from_text.spec.text_hash == from_path.spec.text_hash  # sha256 of the same bytes
    reference = _unsourced(from_path.derive(form))
    assert _unsourced(from_text.derive(form)) == reference
    assert _unsourced(from_mapping.derive(form)) == reference
    assert reference.nx > 0  # the comparison compared something


def test_the_mapping_records_its_content_in_the_hash() -> None:
    text = (REPO / "systems" / "spring_pendulum.yaml").read_text(encoding="utf-8")
    one, two = yaml.safe_load(text), yaml.safe_load(text)
    two["parameters"]["k"]["value"] = 41.0
    hashes = {eomgen.load_mapping(d).spec.text_hash for d in (one, yaml.safe_load(text), two)}
    assert len(hashes) == 2


OSCILLATOR = """\
name: osc
parameters:
  m: 1.0
  k: {value: 4.0}
coordinates: [x]
kinetic: m/2*x_dot**2
potential: k/2*x**2
"""


def _error(load: Any, value: Any) -> SpecError:
    with pytest.raises(SpecError) as info:
        load(value)
    return info.value


# (what replaces what in OSCILLATOR, the location, a word of the message)
TEXT_ERRORS = [
    ("potential: k/2*x**2", "potential: k/2*x**2 + y", "<string>:7:23", "'y'"),
    ("parameters:", "paramters:", "<string>:2:1", "unknown key"),
    ("coordinates: [x]", "coordinates: [x", "<string>:6:8", "flow sequence (line 5)"),
    ("  m: 1.0", "  m: 1.0\n  m: 2.0", "<string>:4:3", "duplicate key"),
    ("kinetic: m/2*x_dot**2", "kinetic: >\n  m/2*x_dot**2\n  + z", "<string>:8:5", "'z'"),
    ("m: 1.0", "m: 1.0\x07", "<string>:3:9", "U+0007"),
    ("m: 1.0", "m: '\ud800'", "<string>:3:7", "U+D800"),
    ("k: {value: 4.0}", "k: {value: 4.0, unit: N/m}", "<string>:4:19", "unknown key 'unit'"),
]


@pytest.mark.parametrize(("old", "new", "where", "said"), TEXT_ERRORS)
def test_errors_in_text_name_string_line_and_column(
    old: str, new: str, where: str, said: str
) -> None:
    assert old in OSCILLATOR
    error = _error(eomgen.loads, OSCILLATOR.replace(old, new, 1))
    assert str(error.location) == where and said in error.message


def test_the_same_text_loads() -> None:
    eqs = eomgen.loads(OSCILLATOR).derive()
    x = eqs.coordinates[0]
    assert eqs.mass_matrix == sympy.Matrix([[sympy.Symbol("m")]])
    assert eqs.forcing == sympy.Matrix([-sympy.Symbol("k") * x])


def test_text_over_the_size_limit_is_refused_before_it_is_parsed() -> None:
    error = _error(eomgen.loads, OSCILLATOR + "#" * (256 * 1024))
    assert str(error.location) == "<string>:1:1" and "256 KiB" in error.message


class Opaque:
    """An object YAML could not produce."""


def _cycle(d: dict[str, Any]) -> None:
    d["checks"] = {"let": d}


def _list_cycle(d: dict[str, Any]) -> None:
    d["coordinates"].append(d["coordinates"])


def _deep(d: dict[str, Any]) -> None:
    nested: list[Any] = ["x"]
    for _ in range(25):
        nested = [nested]
    d["description"] = nested


def _wide(d: dict[str, Any]) -> None:
    shared: list[Any] = ["x"] * 10
    for _ in range(4):  # 111111 values, written as five lists each referring to the next
        shared = [shared] * 10
    d["description"] = shared


def _set(path: str, value: Any) -> Any:
    def change(d: dict[str, Any]) -> None:
        *parents, last = path.split(".")
        for key in parents:
            d = d[key]
        d[last] = value

    return change


# (a change of the oscillator's mapping, the location, a word of the message)
MAPPING_ERRORS = [
    (_set("potential", "k/2*x**2 + y"), "<mapping>:potential:12", "'y'"),
    (_set("parameters.m", math.nan), "<mapping>:parameters.m", "not finite"),
    (_set("parameters.k.value", -math.inf), "<mapping>:parameters.k.value", "not finite"),
    (_set("parameters.k.value", {1, 2}), "<mapping>:parameters.k.value", "set"),
    (_set("parameters.k.value", b"4"), "<mapping>:parameters.k.value", "bytes"),
    (_set("parameters.k.value", Opaque()), "<mapping>:parameters.k.value", "Opaque"),
    (_set("parameters.k.value", 10**600), "<mapping>:parameters.k.value", "400 digits"),
    (_set("coordinates", [Opaque]), "<mapping>:coordinates[0]", "type"),
    (_set("parameters.k.units", "N\x00m"), "<mapping>:parameters.k.units:2", "U+0000"),
    (_set("description", "x" * (256 * 1024)), "<mapping>:description", "256 KiB"),
    (_cycle, "<mapping>:checks.let", "contains itself"),
    (_list_cycle, "<mapping>:coordinates[1]", "contains itself"),
    (_deep, "<mapping>:description" + "[0]" * 19, "20 levels"),
    (_wide, "<mapping>:description[0][8][9][8][1]", "10000 values"),
    (_set("parameter", 1), "<mapping>:parameter", "unknown key 'parameter'"),
    (_set("outputs", {"x dot": "x_dot"}), "<mapping>:outputs['x dot']", "not a valid name"),
    (_set("forces", {"x": "1", "x ": "2"}), "<mapping>:forces['x ']", "given twice"),
    (_set("parameters.x_dot", 1.0), "<mapping>:coordinates[0]", "declared twice"),
    (_set("kinetic", None), "<mapping>:kinetic", "no value"),
    (_set("kinetic", True), "<mapping>:kinetic", "must be an expression"),
]


@pytest.mark.parametrize(("change", "where", "said"), MAPPING_ERRORS)
def test_errors_in_a_mapping_name_its_key_path(change: Any, where: str, said: str) -> None:
    mapping = yaml.safe_load(OSCILLATOR)
    eomgen.load_mapping(mapping)  # the unchanged mapping loads
    change(mapping)
    error = _error(eomgen.load_mapping, mapping)
    assert str(error.location) == where and said in error.message, str(error)


@pytest.mark.parametrize(
    ("key", "shown"),
    [(True, "True"), (1, "1"), (None, "None"), (2.5, "2.5"), (("m",), "<tuple>")],
)
def test_a_key_that_is_not_a_string_is_refused_where_it_is(key: Any, shown: str) -> None:
    mapping = yaml.safe_load(OSCILLATOR)
    mapping["parameters"][key] = 1.0
    error = _error(eomgen.load_mapping, mapping)
    assert str(error.location) == f"<mapping>:parameters[{shown}]"
    assert "not a string" in error.message and "eomgen.loads" in error.hint


def test_what_yaml_reads_as_a_boolean_key_is_a_name_in_the_text() -> None:
    """`on:` is the boolean True to yaml.safe_load, and a parameter named `on` to eomgen."""
    text = OSCILLATOR.replace("  m: 1.0", "  m: 1.0\n  on: 2.0")
    assert [p.name for p in eomgen.loads(text).spec.parameters] == ["m", "on", "k"]
    error = _error(eomgen.load_mapping, yaml.safe_load(text))
    assert str(error.location) == "<mapping>:parameters[True]"


@pytest.mark.parametrize("root", [[OSCILLATOR], "name: osc", 3, None])
def test_a_mapping_that_is_not_one_is_a_located_error(root: Any) -> None:
    error = _error(eomgen.load_mapping, root)
    assert str(error.location) == "<mapping>" and "mapping" in error.message


def test_a_shared_part_is_read_at_each_place_like_a_yaml_alias() -> None:
    mapping = yaml.safe_load(OSCILLATOR)
    shared = {"value": 4.0}
    mapping["parameters"] = {"m": shared, "k": shared}
    assert [p.value.text for p in eomgen.load_mapping(mapping).spec.parameters] == ["4.0"] * 2


def test_a_python_float_is_read_as_its_shortest_spelling() -> None:
    mapping = yaml.safe_load(OSCILLATOR)
    mapping["parameters"]["m"] = np.float64(0.1) + 0.2  # a float subclass, not 0.3
    parameter = eomgen.load_mapping(mapping).spec.parameters[0]
    assert parameter.value.text == "0.30000000000000004"


def test_the_wrong_type_of_argument_is_a_type_error() -> None:
    with pytest.raises(TypeError, match="load_mapping"):
        eomgen.load(yaml.safe_load(OSCILLATOR))  # type: ignore[arg-type]
    with pytest.raises(TypeError, match="str"):
        eomgen.loads(OSCILLATOR.encode())  # type: ignore[arg-type]


def test_text_given_to_load_gets_a_hint() -> None:
    error = _error(eomgen.load, OSCILLATOR)
    assert "cannot read" in error.message and "eomgen.loads" in error.hint


@pytest.fixture(scope="module")
def sleigh_module(tmp_path_factory: pytest.TempPathFactory) -> tuple[Any, Equations]:
    eqs = eomgen.load(REPO / "systems" / "sleigh.yaml").derive()
    written = eomgen.generate(eqs, "numpy", tmp_path_factory.mktemp("api"))
    return eomgen.load_module(written[0]), eqs


def test_load_module_gives_the_emitted_rhs(sleigh_module: tuple[Any, Equations]) -> None:
    """rhs of the loaded module against M z = F of the derived equations, solved here."""
    module, eqs = sleigh_module
    x = np.array([0.3, -0.2, 0.7, 1.1, -0.4, 0.6])
    p = module.DEFAULT_PARAMETERS
    values = dict(zip(eqs.states, map(sympy.Float, x)))
    values |= dict(zip(eqs.parameters, map(sympy.Float, p))) | {eqs.t: sympy.Float(0)}
    mass = np.array(eqs.mass_matrix.xreplace(values), dtype=float)
    forcing = np.array(eqs.forcing.xreplace(values), dtype=float).ravel()
    kinematics = np.array([float(k.xreplace(values)) for k in eqs.kinematics])
    expected = np.concatenate([kinematics, np.linalg.solve(mass, forcing)[: eqs.ns]])
    assert eqs.multipliers and module.NZ == eqs.nz == 4  # the solve includes the multiplier
    np.testing.assert_allclose(module.rhs(0.0, x), expected, rtol=1e-12, atol=1e-14)


def test_load_module_reads_the_committed_module_afresh(
    sleigh_module: tuple[Any, Equations],
) -> None:
    fresh, _ = sleigh_module
    golden = eomgen.load_module(REPO / "generated" / "sleigh" / "sleigh.py")
    again = eomgen.load_module(str(REPO / "generated" / "sleigh" / "sleigh.py"))
    assert golden is not again and golden.__name__ == "eomgen_generated_sleigh"
    assert golden.__name__ not in sys.modules
    x = np.array([[0.0, 0.0, 0.0, 1.99, 0.0, 0.6], [1.0, 2.0, 3.0, -0.5, 0.2, 0.1]])
    np.testing.assert_array_equal(golden.rhs(0.0, x), fresh.rhs(0.0, x))


def test_load_module_of_a_missing_file_is_an_os_error(tmp_path: Path) -> None:
    with pytest.raises(FileNotFoundError):
        eomgen.load_module(tmp_path / "none.py")


LIGHT = textwrap.dedent(
    """
    import sys
    import eomgen
    from eomgen.cli import main

    heavy = ("sympy", "numpy", "symengine", "eomgen.api")
    for argv in (["--version"], ["--help"], ["derive", "--help"], ["check", "--help"],
                 ["analyse", "--help"], ["linearize", "--help"], ["sweep", "--help"]):
        try:
            main(argv)
        except SystemExit as exit:
            assert exit.code == 0, (argv, exit.code)
        loaded = [name for name in heavy if name in sys.modules]
        assert not loaded, (argv, loaded)
    eomgen.load  # the API itself is there, and brings SymPy along
    assert "sympy" in sys.modules and "eomgen.api" in sys.modules
    print("light")
    """
)


def test_help_and_version_do_not_import_sympy() -> None:
    result = subprocess.run(
        [sys.executable, "-c", LIGHT],
        capture_output=True,
        text=True,
        timeout=120,
        check=False,
        cwd=REPO,
    )
    assert result.returncode == 0, result.stderr
    assert result.stdout.startswith("eomgen ") and result.stdout.rstrip().endswith("light")


def test_the_console_module_answers_version_alone() -> None:
    result = subprocess.run(
        [sys.executable, "-X", "importtime", "-m", "eomgen.cli", "--version"],
        capture_output=True,
        text=True,
        timeout=120,
        check=False,
        cwd=REPO,
    )
    assert result.returncode == 0 and result.stdout == f"eomgen {eomgen.__version__}\n"
    imported = {line.split("|")[-1].strip() for line in result.stderr.splitlines()}
    assert "eomgen.cli_parser" in imported and "sympy" not in imported


def test_the_parser_names_are_those_of_the_implementations() -> None:
    assert tuple(FORMS) == FORM_NAMES and TARGETS == TARGET_NAMES
    assert DEFAULT_TARGETS == DEFAULT_TARGET_NAMES


def test_the_package_exports_resolve() -> None:
    from eomgen import api

    for name in eomgen.__all__:
        assert getattr(eomgen, name) is getattr(api, name, eomgen.__version__)
        assert name in dir(eomgen)
    with pytest.raises(AttributeError, match="no attribute 'compile_'"):
        eomgen.compile_  # type: ignore[attr-defined]  # noqa: B018
