"""Emitted linearisation: A, B, C, D as C and NumPy functions of the operating point (x, u)
and the parameters, for `eomgen derive --form linear` (into DIR/<name>_linear/).

The code solves M ṡ = F at the point, then forms ∂K/∂x, ∂F/∂x − Σ_k ∂M_{:,k}/∂x ṡ_k, ∂F/∂u
and the output derivatives in one CSE pass, and applies M⁻¹ to the speed rows with the same
LU factors (see eomgen/linear/linearize.py for the formulas; no symbolic inverse).
"""

from __future__ import annotations

from pathlib import Path

import sympy

from eomgen.derive.engine import free_symbols, gradient, to_engine, to_sympy
from eomgen.emit.layout import argument_names
from eomgen.emit.plan import Slot, reduce_function
from eomgen.emit.printing import CPrinter, PyPrinter, double_literal, print_function
from eomgen.emit.render import banner, environment, scalar_type
from eomgen.equations import Equations
from eomgen.errors import ModelError
from eomgen.linear import kinks
from eomgen.model import Model
from eomgen.version import __version__

MAX_STATES = 64  # A has NX² entries: beyond this, linearise numerically (eomgen linearize)


def _entries(
    rows: list[sympy.Expr], wrt: tuple[sympy.Symbol, ...]
) -> list[tuple[int, int, sympy.Expr]]:
    """The non-zero ∂rows_i/∂wrt_j, each differentiated only by the symbols it contains."""
    position = {to_engine(s): j for j, s in enumerate(wrt)}
    result = []
    for i, expr in enumerate(rows):
        if kinks.has_kinks(expr):  # abs and sign: SymPy's own derivative is complex
            present = [s for s in wrt if s in expr.free_symbols]
            for s, d in zip(present, kinks.gradient(expr, present)):
                if kinks.undefined(d):
                    raise UndefinedDerivative(expr)
                if d != 0:
                    result.append((i, wrt.index(s), d))
            continue
        engine = to_engine(expr)
        present = sorted(
            (s for s in free_symbols(engine) if s in position), key=lambda s: position[s]
        )
        for s, d in zip(present, gradient(engine, present)):
            if d != 0:
                result.append((i, position[s], to_sympy(d)))
    return result


class UndefinedDerivative(ValueError):
    """A derivative that no emitter can print (it would stand for a Dirac delta or an
    unevaluated Derivative)."""

    def __init__(self, expr: sympy.Expr) -> None:
        super().__init__(f"{expr} has no printable derivative")
        self.expr = expr


def linear_files(
    eqs: Equations, folder: str | Path, model: Model | None = None, scalar: str = "double"
) -> dict[Path, str]:
    """{DIR/<name>_linear/<name>_linear.h and .py: text} for the lagrange or minimal `eqs`;
    `model` locates a force or output whose derivative cannot be emitted. The header
    computes in `scalar` ("double" or "float"), the NumPy module in double."""
    try:
        return _linear_files(eqs, folder, scalar)
    except UndefinedDerivative as exc:
        location, what = (None, "the equations")
        for atom in exc.expr.atoms(*kinks.KINKED):
            if model is not None:
                kink = kinks.Kink(type(atom), atom.args[0])
                location, what = kinks.kink_location(model, kink)
        raise ModelError(
            location,
            f"the {what} has no derivative that the linear form can emit ({exc.expr})",
            "use `eomgen linearize` at an operating point, or write it with smooth functions",
        ) from None


def _linear_files(eqs: Equations, folder: str | Path, scalar: str) -> dict[Path, str]:
    real = scalar_type(scalar)
    if eqs.first_block:
        raise ModelError(
            None,
            f"the linear form is emitted for forms solved in one stage; {eqs.name} solves for "
            "its dependent speeds in the emitted code (elimination: numeric)",
            "use `eomgen linearize` for A, B, C, D at an operating point",
        )
    if eqs.multipliers:
        raise ModelError(None, "the linear form is built on the lagrange or minimal form")
    if eqs.nx > MAX_STATES:
        raise ModelError(
            None,
            f"{eqs.name} has {eqs.nx} states: the linear form emits NX² entries, at most "
            f"{MAX_STATES} states",
            "use `eomgen linearize` for the numbers at one operating point",
        )
    nq, ns, nx, nu, ny = eqs.nq, eqs.ns, eqs.nx, len(eqs.channels), len(eqs.outputs)
    name = f"{eqs.name}_linear"
    first_slots: list[Slot] = [("M", (i, j)) for i, j in sorted(eqs.mass)]
    first_values = [eqs.mass[c] for c in sorted(eqs.mass)]
    first_slots += [("z", (i,)) for i in range(ns)]
    first_values += list(eqs.forcing)
    slots: list[Slot] = []
    values: list[sympy.Expr] = []
    mass_x: dict[tuple[int, int], sympy.Expr] = {}
    for (i, k), entry in eqs.mass.items():
        for _, j, d in _entries([entry], eqs.states):
            mass_x[(i, j)] = mass_x.get((i, j), sympy.Integer(0)) + d * eqs.accelerations[k]
    forcing_x = {(i, j): d for i, j, d in _entries(list(eqs.forcing), eqs.states)}
    for cell in sorted(set(forcing_x) | set(mass_x)):
        value = forcing_x.get(cell, sympy.Integer(0)) - mass_x.get(cell, sympy.Integer(0))
        slots.append(("A", (nq + cell[0], cell[1])))
        values.append(value)
    outputs = list(eqs.outputs.values())
    for array, rows, wrt, offset in (
        ("A", list(eqs.kinematics), eqs.states, 0),
        ("B", list(eqs.kinematics), eqs.channels, 0),
        ("B", list(eqs.forcing), eqs.channels, nq),
        ("C", outputs, eqs.states, 0),
        ("D", outputs, eqs.channels, 0),
        ("Ys", outputs, eqs.accelerations, 0),
    ):
        for i, j, d in _entries(rows, wrt):
            slots.append((array, (offset + i, j)))
            values.append(d)
    first = reduce_function(first_slots, first_values)
    second = reduce_function(slots, values)
    widths = {"A": nx, "B": max(nu, 1), "C": nx, "D": max(nu, 1), "Ys": ns, "M": ns}

    def c_slot(slot: Slot) -> str:
        kind, index = slot
        if kind == "z":
            return f"z[{index[0]}]"
        return f"{kind}[{index[0] * widths[kind] + index[1]}]"

    def py_slot(slot: Slot) -> str:
        return f"{slot[0]}[..., {', '.join(str(i) for i in slot[1])}]"

    c_names = argument_names(eqs, "x[{}]", "p[{}]", "u[{}]", "z[{}]")
    py_names = argument_names(eqs, "_x{}", "_p{}", "_u{}", "_z{}")
    context = {
        "name": name,
        "lower": name,
        "upper": name.upper(),
        "base": eqs.name,
        "form": eqs.form,
        "nq": nq,
        "ns": ns,
        "nx": nx,
        "np": len(eqs.parameters),
        "nu": nu,
        "ny": ny,
        "operations": {"linear": first.operations + second.operations},
        "parameter_defaults": [double_literal(v) for v in eqs.parameter_defaults],
        "banner": banner(eqs),
        "version": __version__,
        "source_sha256": eqs.source_hash,
    }
    env = environment()
    header = env.get_template("c/linear.h.j2").render(
        first=print_function(first, CPrinter(c_names, real), c_slot),
        second=print_function(second, CPrinter(c_names, real), c_slot),
        **real.template_variables(),
        **context,
    )
    unpack = "\n".join(
        [f"    _x{i} = x[..., {i}]" for i in range(nx)]
        + [f"    _p{i} = p[..., {i}]" for i in range(len(eqs.parameters))]
        + [f"    _u{i} = u[..., {i}]" for i in range(nu)]
    )
    module = env.get_template("numpy/linear.py.j2").render(
        first=print_function(first, PyPrinter(py_names), py_slot),
        second=print_function(second, PyPrinter(py_names), py_slot),
        unpack=unpack,
        unpack_z="\n".join(f"    _z{i} = z[..., {i}]" for i in range(ns)),
        **context,
    )
    target = Path(folder) / name
    return {target / f"{name}.h": header, target / f"{name}.py": module}
