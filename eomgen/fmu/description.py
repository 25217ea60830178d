"""The modelDescription.xml of an FMI 2.0 FMU of one derived system: its variables (states,
their derivatives, parameters, input channels and outputs, named as in the file, with units and
descriptions), the model structure from the emitted Jacobian patterns, and the start values of
the file's first run."""

from __future__ import annotations

import keyword
import re
import xml.etree.ElementTree as ET
from dataclasses import dataclass

from eomgen.check.plot_units import Units, per_second
from eomgen.compiled import CompiledModel
from eomgen.equations import Equations
from eomgen.errors import Location, SpecError
from eomgen.system import System
from eomgen.version import __version__

# C's keywords (C99 and C11), which cannot name the FMU's functions or be its model identifier
KEYWORD_TEXT = """
    auto break case char const continue default do double else enum extern float for goto if
    inline int long register restrict return short signed sizeof static struct switch typedef
    union unsigned void volatile while _Alignas _Alignof _Atomic _Bool _Complex _Generic
    _Imaginary _Noreturn _Static_assert _Thread_local
"""
C_KEYWORDS = frozenset(KEYWORD_TEXT.split())
# names Windows gives to devices, which cannot be a file name there (the binary's)
DEVICES = frozenset(
    ["con", "prn", "aux", "nul"] + [f"{d}{k}" for d in ("com", "lpt") for k in range(1, 10)]
)
IDENTIFIER = re.compile(r"[A-Za-z_][A-Za-z0-9_]*\Z")
# characters XML 1.0 cannot hold (controls, lone surrogates, U+FFFE and U+FFFF)
NOT_XML = re.compile("[\x00-\x08\x0b\x0c\x0e-\x1f\ud800-\udfff\ufffe\uffff]")
MAX_IDENTIFIER = 200  # characters: the binary's name, with its suffix, stays below 255 bytes


def identifier_problem(name: str) -> str | None:
    """Why `name` cannot be an FMU's modelIdentifier (a C identifier and a portable file
    name), or None if it can."""
    if not IDENTIFIER.match(name):
        return f"'{name}' is not a C identifier (ASCII letters, digits and '_', not first a digit)"
    if name in C_KEYWORDS:
        return f"'{name}' is a C keyword"
    if name.lower() in DEVICES:
        return f"'{name}' is a device name on Windows and cannot name the FMU's binary"
    if len(name) > MAX_IDENTIFIER:
        return f"'{name[:20]}...' has {len(name)} characters, more than {MAX_IDENTIFIER}"
    if keyword.iskeyword(name):  # harmless in C, but refused by Python-based importers
        return f"'{name}' is a Python keyword"
    return None


def check_identifier(name: str, location: Location | None) -> None:
    """Refuse a model identifier that is not a valid C identifier and file name."""
    problem = identifier_problem(name)
    if problem:
        raise SpecError(
            location,
            f"the FMU's model identifier {problem}",
            "the modelIdentifier names the FMU's C functions and its binary: give --name a "
            "C identifier such as my_model",
        )


@dataclass(frozen=True)
class Variable:
    """One ScalarVariable: its value reference is its position in the list."""

    name: str
    causality: str
    variability: str
    initial: str
    description: str
    unit: str
    start: float | None = None
    derivative: int | None = None  # 1-based index of the state it is the derivative of


def variables(
    system: System, eqs: Equations, x_start: list[float], p_start: list[float]
) -> list[Variable]:
    """The FMU's variables in value-reference order: the states, their derivatives, the
    parameters, the input channels, the outputs (the C wrapper uses the same order)."""
    units = Units(system)
    nq = eqs.nq
    result = [
        Variable(
            name,
            "local",
            "continuous",
            "exact",
            "coordinate" if k < nq else "momentum" if eqs.form == "hamilton" else "speed",
            units.of(name),
            x_start[k],
        )
        for k, name in enumerate(eqs.state_names)
    ]
    result += [
        Variable(
            f"der({name})",
            "local",
            "continuous",
            "calculated",
            f"time derivative of {name}",
            per_second(units.of(name)) if units.of(name) else "",
            derivative=k + 1,
        )
        for k, name in enumerate(eqs.state_names)
    ]
    result += [
        Variable(p.name, "parameter", "tunable", "exact", note[1], note[0], p_start[k])
        for k, (p, note) in enumerate(zip(eqs.parameters, eqs.parameter_notes))
    ]
    result += [
        Variable(c.name, "input", "continuous", "", "input channel", units.of(c.name), 0.0)
        for c in eqs.channels
    ]
    result += [
        Variable(name, "output", "continuous", "calculated", _about(system, name), units.of(name))
        for name in eqs.outputs
    ]
    seen: dict[str, Variable] = {}
    for v in result:
        first = seen.setdefault(v.name, v)
        if first is not v:
            raise SpecError(
                system.spec.name_location or system.spec.location,
                f"the FMU of '{eqs.name}' would have two variables named '{v.name}' "
                f"(a {first.causality} and a {v.causality} one)",
                "FMI needs unique variable names: rename the output",
            )
    return result


def _about(system: System, output: str) -> str:
    """What an output is: the file's expression for it, or what eomgen adds it for."""
    source = system.spec.outputs.get(output)
    if source is not None:
        return " ".join(source.text.split())
    reactions = {i.reaction: i.name for i in system.spec.inputs if i.reaction}
    if output in reactions:
        return f"the force that drives input {reactions[output]}"
    kind, _, rest = output.partition("_")
    return {
        "energy": "the energy function (2.87)",
        "hamiltonian": "the Hamiltonian (2.129)",
        "lambda": f"the multiplier of constraint {rest}",
        "residual": f"the residual of constraint {rest}",
        "position": f"the position residual of holonomic constraint {rest}",
        "k": f"the constraint reaction on coordinate {rest}",
    }.get(output if output in ("energy", "hamiltonian") else kind, "output")


def model_description(
    system: System,
    eqs: Equations,
    native: CompiledModel,
    identifier: str,
    guid: str,
    found: list[Variable],
    t_end: float,
    tolerance: float,
) -> str:
    """The modelDescription.xml text (FMI 2.0) of the FMU `identifier`."""
    root = ET.Element(
        "fmiModelDescription",
        {
            "fmiVersion": "2.0",
            "modelName": eqs.name,
            "guid": guid,
            "description": system.spec.description or "",
            "generationTool": f"eomgen {__version__}",
            "variableNamingConvention": "flat",
            "numberOfEventIndicators": "0",
        },
    )
    common = {
        "modelIdentifier": identifier,
        "canNotUseMemoryManagementFunctions": "true",
        "canGetAndSetFMUstate": "false",
        "canSerializeFMUstate": "false",
        "providesDirectionalDerivative": "true",
    }
    me = ET.SubElement(
        root, "ModelExchange", {**common, "completedIntegratorStepNotNeeded": "true"}
    )
    cs = ET.SubElement(
        root,
        "CoSimulation",
        {
            **common,
            "canHandleVariableCommunicationStepSize": "true",
            "canInterpolateInputs": "false",
            "maxOutputDerivativeOrder": "0",
        },
    )
    for element in (me, cs):
        files = ET.SubElement(element, "SourceFiles")
        ET.SubElement(files, "File", {"name": f"{identifier}.c"})
    common_elements(root, found, t_end, tolerance)
    model_variables = ET.SubElement(root, "ModelVariables")
    for vr, v in enumerate(found):
        attributes = {"name": v.name, "valueReference": str(vr), "description": v.description}
        attributes |= {"causality": v.causality, "variability": v.variability}
        if v.initial:
            attributes["initial"] = v.initial
        scalar = ET.SubElement(model_variables, "ScalarVariable", attributes)
        real: dict[str, str] = {}
        if v.unit:
            real["unit"] = v.unit
        if v.start is not None:
            real["start"] = repr(float(v.start))
        if v.derivative is not None:
            real["derivative"] = str(v.derivative)
        ET.SubElement(scalar, "Real", real)
    _structure(root, eqs, native, found)
    return xml_text(root)


def xml_text(root: ET.Element) -> str:
    """The document, each attribute on one line and every character XML 1.0 cannot hold (a
    control character in a description of the file, a byte that is not UTF-8) escaped as
    \\xNN or \\uNNNN."""
    for element in root.iter():
        for key, value in element.attrib.items():
            line = " ".join(value.split())
            element.set(key, NOT_XML.sub(_escape, line))
    ET.indent(root)
    body = ET.tostring(root, encoding="unicode")
    return f'<?xml version="1.0" encoding="UTF-8"?>\n{body}\n'


def _escape(found: re.Match[str]) -> str:
    code = ord(found.group())
    if 0xDC80 <= code <= 0xDCFF:  # surrogateescape of the byte code - 0xDC00
        return f"\\x{code - 0xDC00:02x}"
    return f"\\x{code:02x}" if code < 0x100 else f"\\u{code:04x}"


def common_elements(
    root: ET.Element, found: list[Variable], t_end: float, tolerance: float
) -> None:
    """UnitDefinitions, LogCategories and DefaultExperiment, alike in FMI 2.0 and 3.0."""
    unit_names = sorted({v.unit for v in found if v.unit})
    if unit_names:
        definitions = ET.SubElement(root, "UnitDefinitions")
        for name in unit_names:
            ET.SubElement(definitions, "Unit", {"name": name})
    categories = ET.SubElement(root, "LogCategories")
    ET.SubElement(categories, "Category", {"name": "logStatusError"})
    ET.SubElement(
        root,
        "DefaultExperiment",
        {"startTime": "0", "stopTime": repr(t_end), "tolerance": repr(tolerance)},
    )


def dependencies(eqs: Equations, native: CompiledModel) -> list[list[int]]:
    """The value references (0-based positions) of the states and inputs each derivative
    depends on: the rows of the emitted patterns d(dx/dt)/dx and d(dx/dt)/du."""
    first_input = 2 * eqs.nx + len(eqs.parameters)
    depends: list[set[int]] = [set() for _ in range(eqs.nx)]
    for (rows, cols), offset in ((native.pattern("x"), 0), (native.pattern("u"), first_input)):
        for row, col in zip(rows, cols):
            depends[int(row)].add(offset + int(col))
    return [sorted(d) for d in depends]


def _structure(
    root: ET.Element, eqs: Equations, native: CompiledModel, found: list[Variable]
) -> None:
    """ModelStructure: outputs (on every state and input), derivatives on the states and
    inputs of their rows of the emitted patterns d(dx/dt)/dx and d(dx/dt)/du, and the initial
    unknowns (outputs and derivatives). Indices are 1-based positions in ModelVariables."""
    nx = eqs.nx
    first_input = 2 * nx + len(eqs.parameters)
    first_output = first_input + len(eqs.channels)
    structure = ET.SubElement(root, "ModelStructure")
    if eqs.outputs:  # the schema wants no Outputs element rather than an empty one
        outputs = ET.SubElement(structure, "Outputs")
        for k in range(len(eqs.outputs)):
            ET.SubElement(outputs, "Unknown", {"index": str(first_output + k + 1)})
    derivatives = ET.SubElement(structure, "Derivatives")
    for k, depends in enumerate(dependencies(eqs, native)):
        indices = " ".join(str(i + 1) for i in depends)
        ET.SubElement(derivatives, "Unknown", {"index": str(nx + k + 1), "dependencies": indices})
    initial = ET.SubElement(structure, "InitialUnknowns")
    for index in [*range(nx + 1, 2 * nx + 1), *range(first_output + 1, len(found) + 1)]:
        ET.SubElement(initial, "Unknown", {"index": str(index)})
