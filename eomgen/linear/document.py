"""The JSON documents of `eomgen linearize --json` and `eomgen sweep --json`, for scripts
(the keys are listed in docs/linearisation.md).

Numbers are written with Python's float repr, the shortest text that reads back as the same
double, so `json.loads` gives A and the eigenvalues bit for bit. JSON has no NaN or infinity:
a document that would hold one (an output such as 1/x differentiated at x = 0 gives an
infinite entry of C) is refused with an error at the output in the system file, never
written with null or NaN in its place.
"""

from __future__ import annotations

import json
import math
from collections.abc import Iterator, Sequence
from typing import Any

import numpy as np
import sympy

from eomgen.equations import Equations
from eomgen.errors import SpecError
from eomgen.linear.equilibria import FixedPoint
from eomgen.linear.linearize import Linearization
from eomgen.linear.point import OperatingPoint
from eomgen.linear.spectrum import periodic_verdict, stability, tolerance, verdict
from eomgen.linear.sweep import Sweep
from eomgen.system import System

FORMAT = 1  # the document's "format"; raised when a key changes meaning or goes away


def linearization_document(
    system: System, eqs: Equations, point: OperatingPoint, lin: Linearization
) -> dict[str, Any]:
    """One linearisation: the system and form, then the keys of `_point_entry`."""
    return {
        "format": FORMAT,
        "system": system.name,
        "form": eqs.form,
        **_point_entry(system, eqs, point, lin),
    }


def sweep_document(system: System, eqs: Equations, sweep: Sweep) -> dict[str, Any]:
    """A sweep: the swept name, one entry per step (its value, then the keys of a
    linearization_document) and the stability boundaries, each with the two steps it lies
    between and whether stability is lost or regained there."""
    steps = [
        {"value": float(value), **_point_entry(system, eqs, point, lin)}
        for value, point, lin in zip(sweep.values, sweep.points, sweep.linearizations)
    ]
    changes = [
        k for k in range(len(sweep.values) - 1) if sweep.unstable[k] != sweep.unstable[k + 1]
    ]
    boundaries = [
        {
            "value": float(b),
            "between": [float(sweep.values[k]), float(sweep.values[k + 1])],
            "becomes": "unstable" if sweep.unstable[k + 1] else "stable",
        }
        for b, k in zip(sweep.boundaries, changes)
    ]
    return {
        "format": FORMAT,
        "system": system.name,
        "form": eqs.form,
        "parameter": sweep.name,
        "steps": steps,
        "boundaries": boundaries,
    }


def fixed_points_document(
    name: str, states: Sequence[str], points: Sequence[FixedPoint]
) -> dict[str, Any]:
    """A first-order file ẋ = f(x): each fixed point with the eigenvalues of ∂f/∂x there and
    the verdict, judged as in its Markdown report."""
    entries = []
    for point in points:
        tol = 1e-9 * max(1.0, float(np.max(np.abs(point.eigenvalues))))
        entries.append(
            {
                "state": {s: _real_or_pair(v) for s, v in zip(states, point.exact)},
                "eigenvalues": _complex_list(np.sort_complex(point.eigenvalues)),
                "stability": _stability(point.eigenvalues, tol),
            }
        )
    return {"format": FORMAT, "system": name, "form": "first_order", "fixed_points": entries}


def dumps(document: dict[str, Any]) -> str:
    """The document as JSON text, refusing a non-finite number (module docstring)."""
    for path, value in _numbers(document, ""):
        if not math.isfinite(value):
            raise SpecError(
                None,
                f"the JSON document would hold {value} at {path}: JSON has no NaN or infinity",
                "linearise about another point, or drop --json for the Markdown report",
            )
    return _encode(document, "") + "\n"


def _encode(node: object, indent: str) -> str:
    """JSON text with two-space indentation, a list or object of plain values (a row of a
    matrix, one eigenvalue) on one line."""
    if isinstance(node, dict):
        opening, closing, values = "{", "}", list(node.values())
        parts = [f"{json.dumps(str(k))}: {_encode(v, indent + '  ')}" for k, v in node.items()]
    elif isinstance(node, list):
        opening, closing, values = "[", "]", node
        parts = [_encode(v, indent + "  ") for v in node]
    else:
        return json.dumps(node, allow_nan=False)
    if not any(isinstance(v, (dict, list)) for v in values):
        return opening + ", ".join(parts) + closing
    inner = indent + "  "
    return f"{opening}\n" + ",\n".join(inner + p for p in parts) + f"\n{indent}{closing}"


def _point_entry(
    system: System, eqs: Equations, point: OperatingPoint, lin: Linearization
) -> dict[str, Any]:
    """operating_point (origin, steady, t, state and inputs by name), parameters by name, the
    names of the rows and columns, A, B, C, D, the eigenvalues of A as {re, im} in the order of
    Linearization.eigenvalues, and the stability verdict (null for a point that is not steady)."""
    _require_finite_outputs(system, lin)
    values = lin.eigenvalues
    judged = _stability(values, tolerance(lin.a), len(lin.decoupled))
    judged["decoupled_states"] = [{"state": name, "kind": kind} for name, kind in lin.decoupled]
    if not point.steady:  # a point of a trajectory: its eigenvalues are no verdict
        judged.update(verdict=None, text="none: not an equilibrium or steady motion")
    elif lin.varies_with:  # A(t) is periodic along the motion: nor are they then
        judged.update(verdict=None, text=periodic_verdict(lin.varies_with))
    judged["varies_with"] = list(lin.varies_with)
    return {
        "operating_point": {
            "origin": point.origin,
            "steady": point.steady,
            "t": float(point.t),
            "state": _by_name(eqs.state_names, point.state),
            "inputs": _by_name([c.name for c in eqs.channels], point.inputs),
        },
        "parameters": _by_name([s.name for s in eqs.parameters], point.parameters),
        "state_names": list(lin.state_names),
        "input_names": list(lin.input_names),
        "output_names": list(lin.output_names),
        "A": _matrix(lin.a),
        "B": _matrix(lin.b),
        "C": _matrix(lin.c),
        "D": _matrix(lin.d),
        "eigenvalues": _complex_list(values),
        "stability": judged,
    }


def _require_finite_outputs(system: System, lin: Linearization) -> None:
    """C and D are the outputs' derivatives: one that is not finite is refused at the output
    (A and B are checked by linearize_point)."""
    for name, columns in (("C", lin.state_names), ("D", lin.input_names)):
        matrix = getattr(lin, name.lower())
        bad = np.argwhere(~np.isfinite(matrix))
        if bad.size:
            i, j = (int(k) for k in bad[0])
            output = lin.output_names[i]
            source = system.spec.outputs.get(output)
            raise SpecError(
                source.location if source else None,
                f"∂{output}/∂{columns[j]} is {matrix[i, j]} at the operating point, entry "
                f"{name}[{i}][{j}]: JSON has no NaN or infinity",
                "the output is singular there: linearise about another point, or drop --json "
                "for the Markdown report",
            )


def _stability(values: np.ndarray, tol: float, decoupled: int = 0) -> dict[str, Any]:
    text = verdict(values, tol, decoupled)
    return {"verdict": stability(values, tol), "text": text, "tolerance": tol}


def _real_or_pair(value: sympy.Expr) -> float | dict[str, float]:
    """An exact fixed-point value as a float, or as {re, im} where sympy.solve found a
    complex root."""
    number = complex(sympy.N(value))
    return number.real if number.imag == 0 else {"re": number.real, "im": number.imag}


def _by_name(names: Sequence[str], values: np.ndarray) -> dict[str, float]:
    return {n: float(v) for n, v in zip(names, values)}


def _matrix(matrix: np.ndarray) -> list[list[float]]:
    return [[float(v) for v in row] for row in matrix]


def _complex_list(values: np.ndarray) -> list[dict[str, float]]:
    return [{"re": float(v.real), "im": float(v.imag)} for v in values]


def _numbers(node: object, path: str) -> Iterator[tuple[str, float]]:
    """Every float of a document with its path (`steps[3].A[1][0]`)."""
    if isinstance(node, dict):
        for key, value in node.items():
            yield from _numbers(value, f"{path}.{key}" if path else str(key))
    elif isinstance(node, list):
        for k, value in enumerate(node):
            yield from _numbers(value, f"{path}[{k}]")
    elif isinstance(node, float):
        yield path, node
