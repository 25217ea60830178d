"""The symbolic system built from a Spec: symbols for q, q̇, q̈, parameters, inputs, and L.

Coordinates, speeds and accelerations are plain SymPy Symbols (never
`Function('q')(t)`); the total time derivative is written out where needed.
Naming convention: a coordinate `q` has speed `q_dot`, acceleration `q_ddot`
and generalized momentum `p_q`; a family `q[1..n]` has `q_dot[i]`, `q_ddot[i]`, `p_q[i]`.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Mapping
from dataclasses import dataclass, field

import sympy

from eomgen.bodies import Kinematics, build_bodies, gravity_potential
from eomgen.constraints import ConstraintSet, build_constraints
from eomgen.errors import Location, SpecError
from eomgen.spec.expressions import (
    CONSTANTS,
    FUNCTIONS,
    Family,
    Scope,
    parse_expression,
    parse_smooth,
)
from eomgen.spec.schema import Source, Spec

RESERVED = {"t", "energy", "sum", *FUNCTIONS, *CONSTANTS}


@dataclass(frozen=True)
class Coordinate:
    """One generalized coordinate; `name` is as written (q[3]), `ident` is C-safe (q_3)."""

    name: str
    ident: str
    q: sympy.Symbol
    speed: sympy.Symbol
    accel: sympy.Symbol
    momentum: sympy.Symbol


@dataclass(frozen=True)
class ParameterInfo:
    name: str
    symbol: sympy.Symbol
    default: float
    units: str
    description: str


@dataclass(frozen=True)
class Model:
    """Everything needed to derive equations; expressions are SymPy and fully parsed."""

    spec: Spec
    t: sympy.Symbol
    parameters: tuple[ParameterInfo, ...]
    sizes: dict[str, int]
    coordinates: tuple[Coordinate, ...]
    channels: tuple[sympy.Symbol, ...]
    explicit_inputs: dict[sympy.Symbol, sympy.Expr]  # u, u_dot, u_ddot -> functions of t
    lagrangian: sympy.Expr
    forces: tuple[sympy.Expr, ...]
    outputs: dict[str, sympy.Expr]
    reactions: dict[str, str]  # output name -> explicit input it drives
    energy: sympy.Symbol
    overrides: dict[str, float]  # parameter values set on the command line or by the API
    scope: Scope = field(repr=False)
    constraints: ConstraintSet
    baumgarte: tuple[sympy.Expr, sympy.Expr] | None = None  # gains alpha, beta (parameters)
    first_order: dict[sympy.Symbol, sympy.Expr] = field(default_factory=dict)  # q -> q̇ = f

    @property
    def constrained(self) -> bool:
        return bool(self.constraints.constraints)

    @property
    def name(self) -> str:
        return self.spec.name

    def output_scope(self) -> Scope:
        """Names usable in outputs and checks: the model's plus q̈, p, energy, quasi-velocities
        and the constraint multipliers lambda_<name>."""
        scope = _extend(self.scope, self.coordinates, derived=True, energy=self.energy)
        extra = {v.name: v.symbol for v in self.constraints.quasi}
        extra.update({c.multiplier.name: c.multiplier for c in self.constraints.constraints})
        return Scope({**scope.names, **extra}, scope.families, scope.hints)


def build_model(spec: Spec, overrides: Mapping[str, float] | None = None) -> Model:
    """Parse every expression of `spec` into SymPy, checking names and index ranges.

    `overrides` replaces parameter values (e.g. {"N": 8} for a structural size).
    """
    t = sympy.Symbol("t")
    constants: dict[str, sympy.Expr] = {}
    parameters: list[ParameterInfo] = []
    sizes: dict[str, int] = {}
    overrides = dict(overrides or {})
    unknown = sorted(set(overrides) - {p.name for p in spec.parameters})
    if unknown:
        known = ", ".join(p.name for p in spec.parameters)
        raise SpecError(
            None,
            f"cannot set '{unknown[0]}': {spec.path} has no such parameter",
            f"parameters: {known}" if known else f"{spec.path} declares no parameters",
        )
    for name, number in overrides.items():
        if not math.isfinite(number):
            raise SpecError(
                None, f"cannot set '{name}' to {number}: not a finite number", f"e.g. {name}=1.5"
            )
    for par in spec.parameters:
        _not_reserved(par.name, par.location)
        value = parse_expression(par.value.text, par.value.location, Scope(constants))
        if par.name in overrides:
            value = sympy.nsimplify(overrides[par.name], rational=True)
        if not value.is_number:
            raise SpecError(par.value.location, f"value of '{par.name}' must be a number")
        if par.integer:
            if not value.is_Integer and par.name in overrides:
                raise SpecError(
                    None,
                    f"cannot set '{par.name}' to {overrides[par.name]:g}: "
                    f"structural parameter '{par.name}' must be an integer",
                )
            if not value.is_Integer:
                raise SpecError(
                    par.value.location, f"structural parameter '{par.name}' must be an integer"
                )
            sizes[par.name] = int(value)
            constants[par.name] = sympy.Integer(int(value))
        else:
            symbol = sympy.Symbol(par.name)
            parameters.append(
                ParameterInfo(par.name, symbol, float(value), par.units, par.description)
            )
            constants[par.name] = value
    not_sizes = {
        p.name: f"'{p.name}' is not structural: give it 'integer: true' to size a family"
        for p in spec.parameters
        if not p.integer
    }
    size_scope = Scope({k: sympy.Integer(v) for k, v in sizes.items()}, hints=not_sizes)
    coordinates = _coordinates(spec, size_scope)
    names: dict[str, sympy.Expr] = {"t": t}
    declared: dict[str, Location] = {}

    def declare(name: str, value: sympy.Expr, where: Location) -> None:
        if name in declared or name in names:
            raise SpecError(where, f"name '{name}' is declared twice", "every name must be unique")
        names[name] = value
        declared[name] = where

    for par in spec.parameters:
        value = sympy.Integer(sizes[par.name]) if par.integer else sympy.Symbol(par.name)
        declare(par.name, value, par.location)
    derived_from: dict[str, str] = {}  # q_dot, q_ddot, p_q -> q
    for decl in spec.coordinates:
        for pattern in ("{}_dot", "{}_ddot", "p_{}"):
            derived_from[pattern.format(decl.name)] = decl.name
    for decl in spec.coordinates:  # q, q_dot, q_ddot and p_q must not also be other names
        if decl.name in derived_from:
            raise SpecError(
                decl.location,
                f"coordinate '{decl.name}' clashes with a name eomgen derives from '{derived_from[decl.name]}'",
                "speeds, accelerations and momenta are named q_dot, q_ddot and p_q: rename the coordinate",
            )
        for pattern in ("{}", "{}_dot", "{}_ddot", "p_{}"):
            name = pattern.format(decl.name)
            if name in declared:
                raise SpecError(
                    decl.location,
                    f"name '{name}' is declared twice",
                    f"it is also a parameter (line {declared[name].line}); every name must be unique",
                )
    macros: dict[str, str] = {}
    for name, loc in [
        *((p.name, p.location) for p in spec.parameters),
        *((c.name, c.location) for c in spec.coordinates),
        *((i.name, i.location) for i in spec.inputs),
    ]:
        key = name.upper()
        if key in macros and macros[key] != name:
            raise SpecError(
                loc,
                f"'{name}' and '{macros[key]}' differ only in letter case",
                "the C header names them by upper-case macros, which would clash",
            )
        macros[key] = name
    base = _extend(Scope(names), coordinates, derived=False, energy=None)
    channels: list[sympy.Symbol] = []
    explicit: dict[sympy.Symbol, sympy.Expr] = {}
    reactions: dict[str, str] = {}
    input_scope = Scope({"t": t, **{p.name: names[p.name] for p in spec.parameters}})
    extra: dict[str, sympy.Expr] = {}
    for inp in spec.inputs:
        _not_reserved(inp.name, inp.location)
        if inp.name in base.names or inp.name in base.families:
            raise SpecError(inp.location, f"input '{inp.name}' clashes with another name")
        symbol = sympy.Symbol(inp.name)
        extra[inp.name] = symbol
        if inp.expression is None:
            channels.append(symbol)
            continue
        expr = parse_expression(inp.expression.text, inp.expression.location, input_scope)
        for order, suffix in enumerate(("", "_dot", "_ddot")):
            if order and inp.name + suffix in base.names:
                raise SpecError(
                    inp.location,
                    f"input '{inp.name}' clashes with another name",
                    f"its derivative '{inp.name}{suffix}' is already declared",
                )
            derivative = sympy.Symbol(inp.name + suffix)
            extra[inp.name + suffix] = derivative
            explicit[derivative] = sympy.diff(expr, t, order) if order else expr
        if inp.reaction:
            reactions[inp.reaction] = inp.name
    hints = {
        f"{c.name}_dot": f"'{c.name}' is an input channel; its derivative is not known"
        for c in spec.inputs
        if c.expression is None
    }
    full = Scope({**base.names, **extra}, base.families, hints)
    defaults = {p.symbol: p.default for p in parameters}
    rates = {
        sympy.Symbol(i.name + a): sympy.Symbol(i.name + b)
        for i in spec.inputs
        if i.expression is not None
        for a, b in (("", "_dot"), ("_dot", "_ddot"))
    }
    unknown = [*channels, *(sympy.Symbol(i.name + "_ddot") for i in spec.inputs if i.expression)]
    kin = Kinematics(
        t,
        tuple(c.q for c in coordinates),
        tuple(c.speed for c in coordinates),
        rates,
        tuple(unknown),
        defaults,
    )
    lagrangian = _lagrangian(spec, full, kin)
    forces = _forces(spec, full, coordinates)
    energy = sympy.Symbol("energy")
    model = Model(
        spec=spec,
        t=t,
        parameters=tuple(parameters),
        sizes=sizes,
        coordinates=tuple(coordinates),
        channels=tuple(channels),
        explicit_inputs=explicit,
        lagrangian=lagrangian,
        forces=forces,
        outputs={},
        reactions=reactions,
        energy=energy,
        overrides=overrides,
        scope=full,
        constraints=ConstraintSet((), ()),
    )
    constraint_set = build_constraints(
        spec, full, [c.q for c in coordinates], [c.speed for c in coordinates], defaults, t
    )
    for name in [
        *(v.name for v in constraint_set.quasi),
        *(c.multiplier.name for c in constraint_set.constraints),
    ]:
        if name in full.names or name in full.families:
            raise SpecError(
                spec.location,
                f"'{name}' clashes with another name",
                "quasi-velocities and multipliers lambda_<constraint> need names of their own",
            )
    constant_only = dict.fromkeys(
        set(full.names) - set(names), "Baumgarte gains are constants: numbers and parameters"
    )
    model = Model(
        **{
            **model.__dict__,
            "constraints": constraint_set,
            "baumgarte": _baumgarte(spec, Scope(dict(names), hints=constant_only), defaults),
        }
    )
    out_scope = model.output_scope()
    outputs: dict[str, sympy.Expr] = {}
    for name, src in spec.outputs.items():
        if name in out_scope.names or name in out_scope.families:
            raise SpecError(src.location, f"output '{name}' clashes with a declared name")
        outputs[name] = parse_expression(src.text, src.location, out_scope)
    where = {inp.reaction: inp.location for inp in spec.inputs if inp.reaction}
    for name in reactions:
        if name in outputs or name in out_scope.names:
            raise SpecError(where[name], f"reaction output '{name}' clashes with another name")
    return Model(**{**model.__dict__, "outputs": outputs, "first_order": _first_order(spec, model)})


def _first_order(spec: Spec, model: Model) -> dict[sympy.Symbol, sympy.Expr]:
    """ẋ = f(x, t) of a first-order system (2.181): one rate per coordinate, no speeds."""
    if spec.first_order_location is None:
        return {}
    by_name = {c.name: c for c in model.coordinates}
    speeds = {c.speed for c in model.coordinates}
    rates: dict[sympy.Symbol, sympy.Expr] = {}
    for name, src in spec.first_order.items():
        key = name.replace(" ", "")
        if key not in by_name:
            raise SpecError(
                src.location,
                f"'{key}' in first_order is not a coordinate",
                f"coordinates: {', '.join(by_name)}",
            )
        rate = parse_expression(src.text, src.location, model.scope)
        if rate.free_symbols & speeds:
            raise SpecError(
                src.location,
                f"the rate of '{key}' uses a speed",
                "a first-order system's rates are functions of the coordinates and t",
            )
        rates[by_name[key].q] = rate
    missing = [c.name for c in model.coordinates if c.q not in rates]
    if missing:
        raise SpecError(
            spec.first_order_location,
            f"first_order gives no rate for '{missing[0]}'",
            "give one rate per coordinate",
        )
    return rates


def _baumgarte(
    spec: Spec, parameters: Scope, defaults: dict[sympy.Symbol, float]
) -> tuple[sympy.Expr, sympy.Expr] | None:
    """The Baumgarte gains: expressions of the parameters, not negative with their defaults."""
    if spec.baumgarte is None:
        return None
    gains = []
    for src in (spec.baumgarte.alpha, spec.baumgarte.beta):
        gain = parse_expression(src.text, src.location, parameters)
        value = gain.subs(defaults)
        if not value.is_number or float(value) < 0:
            raise SpecError(
                src.location,
                f"Baumgarte gain '{src.text.strip()}' must be a non-negative number or parameter",
                "e.g. baumgarte: {alpha: 5, beta: 5}, or a parameter to tune it at run time",
            )
        gains.append(gain)
    return gains[0], gains[1]


def _not_reserved(name: str, where: Location) -> None:
    if name in RESERVED:
        raise SpecError(
            where, f"'{name}' is reserved", f"reserved names: {', '.join(sorted(RESERVED))}"
        )


def _coordinates(spec: Spec, sizes: Scope) -> list[Coordinate]:
    result: list[Coordinate] = []
    seen: set[str] = set()
    names: set[str] = set()
    for decl in spec.coordinates:
        _not_reserved(decl.name, decl.location)
        if decl.name in names:  # also two ranges of one family, e.g. q[1..2] and q[5..6]
            raise SpecError(
                decl.location,
                f"coordinate '{decl.name}' is declared twice",
                "declare a family once, with its whole range",
            )
        names.add(decl.name)
        if decl.first is None or decl.last is None:
            new = [_coordinate(decl.name, decl.name)]
        else:
            first = _bound(decl.first, sizes)
            last = _bound(decl.last, sizes)
            if last < first:
                raise SpecError(
                    decl.location,
                    f"family '{decl.name}' is empty ({first}..{last})",
                    "the first index must not exceed the last",
                )
            new = [
                _coordinate(f"{decl.name}[{i}]", f"{decl.name}_{i}") for i in range(first, last + 1)
            ]
        for c in new:
            if c.ident in seen:
                raise SpecError(decl.location, f"coordinate '{c.name}' is declared twice")
            seen.add(c.ident)
        result.extend(new)
    return result


def _bound(src: Source, sizes: Scope) -> int:
    value = parse_expression(src.text, src.location, sizes)
    if not value.is_Integer:
        raise SpecError(
            src.location,
            f"family bound '{src.text.strip()}' must be an integer",
            "use a parameter with integer: true",
        )
    return int(value)


def _coordinate(name: str, ident: str) -> Coordinate:
    base, _, index = name.partition("[")
    suffix = f"[{index}" if index else ""

    def sym(kind: str) -> sympy.Symbol:
        return sympy.Symbol(kind.format(base) + suffix)

    return Coordinate(name, ident, sym("{}"), sym("{}_dot"), sym("{}_ddot"), sym("p_{}"))


def _extend(
    scope: Scope,
    coords: tuple[Coordinate, ...] | list[Coordinate],
    derived: bool,
    energy: sympy.Symbol | None,
) -> Scope:
    """Add coordinates and speeds (and, if `derived`, q̈, momenta and energy) to a scope."""
    names = dict(scope.names)
    families: dict[str, Family] = dict(scope.families)
    kinds: list[tuple[str, Callable[[Coordinate], sympy.Symbol]]] = [
        ("{}", lambda c: c.q),
        ("{}_dot", lambda c: c.speed),
    ]
    if derived:
        kinds += [("{}_ddot", lambda c: c.accel), ("p_{}", lambda c: c.momentum)]
    groups: dict[str, list[Coordinate]] = {}
    for c in coords:
        base, _, index = c.name.partition("[")
        if index:
            groups.setdefault(base, []).append(c)
        else:
            for pattern, pick in kinds:
                names[pattern.format(c.name)] = pick(c)
    for base, members in groups.items():
        first = int(members[0].name.partition("[")[2][:-1])
        for pattern, pick in kinds:
            table = {first + k: pick(m) for k, m in enumerate(members)}
            fam = pattern.format(base)
            families[fam] = Family(fam, first, first + len(members) - 1, table.__getitem__)
    if energy is not None:
        names["energy"] = energy
    return Scope(names, families, scope.hints)


def _differentiable(src: Source, scope: Scope) -> sympy.Expr:
    """Parse an energy expression, which is differentiated."""
    hint = "write the energy with a smooth expression, e.g. sqrt(x**2) becomes x on x > 0"
    return parse_smooth(src.text, src.location, scope, hint)


def _lagrangian(spec: Spec, scope: Scope, kin: Kinematics) -> sympy.Expr:
    """L as written, or T − V from `kinetic`, `potential` and the bodies' (2.29) and (2.36)."""
    if spec.lagrangian is not None:
        return _differentiable(spec.lagrangian, scope)
    kinetic = _differentiable(spec.kinetic, scope) if spec.kinetic else sympy.Integer(0)
    potential = _differentiable(spec.potential, scope) if spec.potential else sympy.Integer(0)
    if spec.bodies:
        bodies = build_bodies(spec.bodies, scope, kin)
        kinetic += sum((b.kinetic_energy(kin.speeds) for b in bodies), sympy.Integer(0))
        potential += gravity_potential(bodies, spec.gravity, scope, kin)
    return kinetic - potential


def _forces(spec: Spec, scope: Scope, coords: list[Coordinate]) -> tuple[sympy.Expr, ...]:
    index = {c.name: i for i, c in enumerate(coords)}
    forces = [sympy.Integer(0)] * len(coords)
    given: set[str] = set()
    for key, src in spec.forces.items():
        if key.replace(" ", "") in given:
            raise SpecError(src.location, f"the force on '{key.replace(' ', '')}' is given twice")
        given.add(key.replace(" ", ""))
        if key.replace(" ", "") not in index:
            import difflib

            close = difflib.get_close_matches(key, list(index), n=1)
            hint = f"did you mean '{close[0]}'?" if close else "forces are keyed by coordinate name"
            raise SpecError(src.location, f"'{key}' in forces is not a coordinate", hint)
        forces[index[key.replace(" ", "")]] = parse_expression(src.text, src.location, scope)
    return tuple(forces)
