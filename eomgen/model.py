"""The symbolic system built from a Spec: symbols for q, q̇, q̈, parameters, inputs, and L.

Coordinates, speeds and accelerations are plain SymPy Symbols (never
`Function('q')(t)`); the total time derivative is written out where needed.
Naming convention: a coordinate `q` has speed `q_dot`, acceleration `q_ddot`
and generalized momentum `p_q`; a family `q[1..n]` has `q_dot[i]`, `q_ddot[i]`, `p_q[i]`.
"""

from __future__ import annotations

import difflib
from collections.abc import Mapping
from dataclasses import dataclass, field, replace
from functools import cached_property

import sympy

from eomgen.bodies import Kinematics, build_bodies, gravity_potential
from eomgen.collector import cycles_collected_after
from eomgen.constraints import ConstraintSet, build_constraints
from eomgen.declarations import (
    Coordinate,
    ParameterInfo,
    check_run_sizes,
    declared_names,
    extend,
    input_clash,
    not_reserved,
    read_coordinates,
    read_parameters,
    taken_names,
)
from eomgen.emitted_names import check_emitted_names
from eomgen.errors import SpecError
from eomgen.frame_vectors import Chain
from eomgen.frames import FrameBody, Tree, bodies_on_frames
from eomgen.names import short
from eomgen.spec.expressions import Budget, Scope, parse_expression, parse_smooth
from eomgen.spec.schema import Source, Spec
from eomgen.wheels import wheel_contacts


@dataclass(frozen=True)
class FrameBodies:
    """The bodies on frames, with the chain of turns (eomgen.frame_vectors) and ω (in its own
    axes) of every frame (the projection route, eomgen.derive.projection, uses them)."""

    bodies: tuple[FrameBody, ...]
    chains: dict[str, Chain]
    omegas: dict[str, sympy.Matrix]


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
    base_lagrangian: sympy.Expr  # L without the T of bodies on frames (all of L without them)
    forces: tuple[sympy.Expr, ...]
    outputs: dict[str, sympy.Expr]
    reactions: dict[str, str]  # output name -> explicit input it drives
    energy: sympy.Symbol
    overrides: dict[str, float]  # parameter values set on the command line or by the API
    scope: Scope = field(repr=False)
    constraints: ConstraintSet
    baumgarte: tuple[sympy.Expr, sympy.Expr] | None = None  # gains alpha, beta (parameters)
    first_order: dict[sympy.Symbol, sympy.Expr] = field(default_factory=dict)  # q -> q̇ = f
    frame_bodies: FrameBodies | None = None  # the bodies on frames, whose T is not in base

    @cached_property
    def lagrangian(self) -> sympy.Expr:
        """L: base_lagrangian plus the kinetic energy of the bodies on frames, formed on first
        use (the projection route of lagrange_terms does not need it)."""
        if self.frame_bodies is None:
            return self.base_lagrangian
        kinetic = sum((b.kinetic_energy for b in self.frame_bodies.bodies), sympy.Integer(0))
        return kinetic + self.base_lagrangian

    @property
    def constrained(self) -> bool:
        return bool(self.constraints.constraints)

    @property
    def name(self) -> str:
        return self.spec.name

    def output_scope(self) -> Scope:
        """Names usable in outputs and checks: the model's plus q̈, p, energy, quasi-velocities
        and the constraint multipliers lambda_<name>."""
        scope = extend(self.scope, self.coordinates, derived=True, energy=self.energy)
        extra = {v.name: v.symbol for v in self.constraints.quasi}
        extra.update({c.multiplier.name: c.multiplier for c in self.constraints.constraints})
        return replace(scope, names={**scope.names, **extra})


@cycles_collected_after
def build_model(spec: Spec, overrides: Mapping[str, float] | None = None) -> Model:
    """Parse every expression of `spec` into SymPy, checking names and index ranges.

    `overrides` replaces parameter values (e.g. {"N": 8} for a structural size). All the
    expressions share one work budget (eomgen.spec.limits), and every one of them must keep
    its numbers real and finite (eomgen.spec.numbers).
    """
    t = sympy.Symbol("t")
    budget = Budget()
    overrides = dict(overrides or {})
    params = read_parameters(spec, overrides, budget)
    sizes = params.sizes
    not_sizes = {
        p.name: f"'{p.name}' is not structural: give it 'integer: true' to size a family"
        for p in spec.parameters
        if not p.integer
    }
    size_scope = Scope({k: sympy.Integer(v) for k, v in sizes.items()}, hints=not_sizes)
    pairs = read_coordinates(spec, size_scope)
    coordinates = [c for c, _ in pairs]
    check_run_sizes(spec, len(coordinates))
    declared_names(spec)
    check_emitted_names(spec, [where for _, where in pairs])
    names: dict[str, sympy.Expr] = {"t": t}
    for par in spec.parameters:
        names[par.name] = sympy.Integer(sizes[par.name]) if par.integer else sympy.Symbol(par.name)
    base = extend(Scope(names, real_powers=True, budget=budget), coordinates, False, None)
    inputs = _inputs(spec, names, budget)
    hints = {
        f"{c.name}_dot": f"'{c.name}' is an input channel; its derivative is not known"
        for c in spec.inputs
        if c.expression is None
    }
    full = Scope({**base.names, **inputs.names}, base.families, hints, True, budget)
    defaults = {p.symbol: p.default for p in params.ordinary}
    rates = {
        sympy.Symbol(i.name + a): sympy.Symbol(i.name + b)
        for i in spec.inputs
        if i.expression is not None
        for a, b in (("", "_dot"), ("_dot", "_ddot"))
    }
    unknown = [
        *inputs.channels,
        *(sympy.Symbol(i.name + "_ddot") for i in spec.inputs if i.expression),
    ]
    kin = Kinematics(
        t,
        tuple(c.q for c in coordinates),
        tuple(c.speed for c in coordinates),
        rates,
        tuple(unknown),
        defaults,
    )
    tree = Tree(spec, full, size_scope, kin) if spec.bodies else None
    lagrangian, frame_bodies = _lagrangian(spec, full, kin, tree)
    forces = _forces(spec, full, coordinates)
    contacts = wheel_contacts(spec.wheels, tree, spec.gravity, full, kin) if tree else []
    constraint_set = build_constraints(
        spec,
        full,
        [c.q for c in coordinates],
        [c.speed for c in coordinates],
        defaults,
        t,
        [con for contact in contacts for con in contact.constraints],
    )
    _constraint_names(spec, constraint_set, full)
    constant_only = dict.fromkeys(
        set(full.names) - set(names), "Baumgarte gains are constants: numbers and parameters"
    )
    gains = Scope(dict(names), hints=constant_only, real_powers=True, budget=budget)
    model = Model(
        spec=spec,
        t=t,
        parameters=params.ordinary,
        sizes=sizes,
        coordinates=tuple(coordinates),
        channels=inputs.channels,
        explicit_inputs=inputs.explicit,
        base_lagrangian=lagrangian,
        forces=forces,
        outputs={},
        reactions=inputs.reactions,
        energy=sympy.Symbol("energy"),
        overrides=overrides,
        scope=replace(full, budget=None),
        constraints=constraint_set,
        baumgarte=_baumgarte(spec, gains, defaults),
        frame_bodies=frame_bodies,
    )
    outputs = _outputs(spec, model, budget)
    for contact, wheel in zip(contacts, spec.wheels):
        for name, force in contact.outputs.items():
            if name in outputs or name in model.output_scope().names:
                raise SpecError(
                    wheel.location,
                    f"output '{name}' of wheel '{wheel.name}' clashes with another name",
                    "rename the wheel or the other declaration",
                )
            outputs[name] = force
    first_order = _first_order(spec, model, replace(model.scope, budget=budget))
    return replace(model, outputs=outputs, first_order=first_order)


@dataclass(frozen=True)
class _Inputs:
    names: dict[str, sympy.Expr]  # u (and u_dot, u_ddot of an explicit input) -> symbols
    channels: tuple[sympy.Symbol, ...]
    explicit: dict[sympy.Symbol, sympy.Expr]  # u, u_dot, u_ddot -> functions of t
    reactions: dict[str, str]  # output name -> explicit input it drives


def _inputs(spec: Spec, names: Mapping[str, sympy.Expr], budget: Budget) -> _Inputs:
    """Channels, and explicit inputs u(t) with u_dot and u_ddot by exact differentiation."""
    t = names["t"]
    scope = Scope(
        {"t": t, **{p.name: names[p.name] for p in spec.parameters}},
        real_powers=True,
        budget=budget,
    )
    extra: dict[str, sympy.Expr] = {}
    channels: list[sympy.Symbol] = []
    explicit: dict[sympy.Symbol, sympy.Expr] = {}
    reactions: dict[str, str] = {}
    taken = taken_names(spec)
    for inp in spec.inputs:
        not_reserved(inp.name, inp.location)
        suffixes = ("",) if inp.expression is None else ("", "_dot", "_ddot")
        for suffix in suffixes:
            input_clash(taken, inp.name, inp.name + suffix, inp.location)
            if inp.name + suffix in extra:
                raise SpecError(
                    inp.location,
                    f"input name '{inp.name + suffix}' is given twice",
                    "an explicit input u brings u_dot and u_ddot: name the other input apart",
                )
            extra[inp.name + suffix] = sympy.Symbol(inp.name + suffix)
        if inp.expression is None:
            channels.append(sympy.Symbol(inp.name))
            continue
        expr = parse_smooth(
            inp.expression.text,
            inp.expression.location,
            scope,
            "an explicit input is differentiated twice in t: write it smooth, or make it a "
            "channel (channel: true) and pass its value at run time",
        )
        for order, suffix in enumerate(suffixes):
            explicit[sympy.Symbol(inp.name + suffix)] = (
                sympy.diff(expr, t, order) if order else expr
            )
        if inp.reaction:
            reactions[inp.reaction] = inp.name
    return _Inputs(extra, tuple(channels), explicit, reactions)


def _constraint_names(spec: Spec, constraints: ConstraintSet, scope: Scope) -> None:
    """Quasi-velocities and the multipliers lambda_<constraint> need names of their own."""
    named = [
        *((v.name, v.location, "quasi-velocity") for v in constraints.quasi),
        *((c.multiplier.name, c.location, "multiplier") for c in constraints.constraints),
    ]
    for name, where, what in named:
        if name in scope.names or name in scope.families:
            raise SpecError(
                where,
                f"{what} '{name}' clashes with another name",
                "quasi-velocities and multipliers lambda_<constraint> need names of their own",
            )


def _outputs(spec: Spec, model: Model, budget: Budget) -> dict[str, sympy.Expr]:
    out_scope = replace(model.output_scope(), budget=budget)
    outputs: dict[str, sympy.Expr] = {}
    for name, src in spec.outputs.items():
        if name in out_scope.names or name in out_scope.families:
            raise SpecError(
                src.location,
                f"output '{name}' clashes with a declared name",
                "an output needs a name of its own: pick another",
            )
        outputs[name] = parse_expression(src.text, src.location, out_scope)
    where = {inp.reaction: inp.location for inp in spec.inputs if inp.reaction}
    for name in model.reactions:
        if name in outputs or name in out_scope.names:
            raise SpecError(
                where[name],
                f"reaction output '{name}' clashes with another name",
                "a reaction output needs a name of its own: pick another",
            )
    return outputs


def _first_order(spec: Spec, model: Model, scope: Scope) -> dict[sympy.Symbol, sympy.Expr]:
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
        rate = parse_expression(src.text, src.location, scope)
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


def _differentiable(src: Source, scope: Scope) -> sympy.Expr:
    """Parse an energy expression, which is differentiated."""
    hint = "write the energy with a smooth expression, e.g. sqrt(x**2) becomes x on x > 0"
    return parse_smooth(src.text, src.location, scope, hint)


def _lagrangian(
    spec: Spec, scope: Scope, kin: Kinematics, tree: Tree | None
) -> tuple[sympy.Expr, FrameBodies | None]:
    """L as written, or T − V from `kinetic`, `potential` and the bodies' (2.29) and (2.36);
    bodies on frames are left out of it and come back apart, with the tree's chains of turns
    and angular velocities (Model.lagrangian adds their T, as the tree gives it)."""
    if spec.lagrangian is not None:
        return _differentiable(spec.lagrangian, scope), None
    kinetic = _differentiable(spec.kinetic, scope) if spec.kinetic else sympy.Integer(0)
    potential = _differentiable(spec.potential, scope) if spec.potential else sympy.Integer(0)
    if tree is None:
        return kinetic - potential, None
    absolute = build_bodies([b for b in spec.bodies if b.frame is None], scope, kin)
    kinetic += sum((b.kinetic_energy(kin.speeds) for b in absolute), sympy.Integer(0))
    on_frames = bodies_on_frames([b for b in spec.bodies if b.frame], tree, kin)
    potential += gravity_potential([*absolute, *on_frames], spec.gravity, scope, kin)
    if not on_frames:
        return kinetic - potential, None
    motions = tree.motions.values()
    chains = {m.name: m.chain for m in motions}
    bodies = FrameBodies(tuple(on_frames), chains, {m.name: m.omega for m in motions})
    return kinetic - potential, bodies


def _forces(spec: Spec, scope: Scope, coords: list[Coordinate]) -> tuple[sympy.Expr, ...]:
    """Q by coordinate; the keys (without spaces, given once each: eomgen.spec.readers)
    name coordinates or family elements."""
    index = {c.name: i for i, c in enumerate(coords)}
    forces = [sympy.Integer(0)] * len(coords)
    for key, src in spec.forces.items():
        name = key.replace(" ", "")
        if name not in index:
            close = difflib.get_close_matches(name, list(index), n=1) if len(name) < 100 else []
            hint = f"did you mean '{close[0]}'?" if close else "forces are keyed by coordinate name"
            raise SpecError(src.location, f"'{short(key)}' in forces is not a coordinate", hint)
        forces[index[name]] = parse_expression(src.text, src.location, scope)
    return tuple(forces)
