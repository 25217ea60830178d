"""Time-reversal symmetry (2.178)–(2.180) of a first-order system ẋ = f(x, t).

An involution R of the states (R∘R = id) with t → −t maps solutions to solutions when

    f(R(x), −t) = −DR(x) f(x, t)          for every x and t,

since y(t) = R(x(−t)) has ẏ = −DR f(x(−t), −t). For a mechanical system the states are
x = (q, q̇) and R is induced by a map of the positions, q → φ(q), q̇ → −Dφ(q) q̇; φ = id is
the standard reversal (q, q̇, t) → (q, −q̇, −t) under which (2.180) asks the forces to be
even. An output y is invariant (even) when y(R(x), −t) = y(x, t), as the sleigh's skate
reaction (2.228).

Explicit time dependence (explicit inputs, rheonomic terms) is tested as it stands, t → −t
in f: a reversal about t = 0. A free input channel u(t) is not a constant: y(t) = R(x(−t))
is driven by u(−t). With u → σu in f(R(x), −t, ·), σ = ±1, the condition

    f(R(x), −t, σu) = −DR(x) f(x, t, u)      for every x, t and u

makes the system reversible for inputs with u(−t) = σu(t): even inputs when u enters f
evenly under R (a force), odd inputs when it multiplies an odd term (a gain on q̇); when
neither sign does, the test with u = 0 on both sides says whether it is for u ≡ 0.

The verdict is for general parameter values. A first-order system is decided symbolically
with its parameters as symbols; where the residual does not vanish, its common factors of
the parameters alone are the values where it does (ẏ = −x − c y: reversible under
y → −y when c = 0). A mechanical system is tested at sampled states and parameter values
(`parameter_samples`); when it fails, each parameter set to zero alone, the others still
sampled, says whether that value makes it reversible (the damping c; the turntable's rate
Ω, whose term Ω k × r_G in the rolling constraint (2.241) is even in q̇). Parameters given
explicitly (`--set`, the API's overrides) are held at their values.
"""

from __future__ import annotations

import itertools
import math
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass, replace
from functools import cache

import numpy as np
import symengine
import sympy

from eomgen.analysis.conservation import parameter_factors
from eomgen.derive.engine import to_engine
from eomgen.derive.forms import default_form, derive
from eomgen.equations import Equations
from eomgen.errors import SpecError
from eomgen.model import Model
from eomgen.spec.expressions import parse_expression

SAMPLES = 8  # random states at which a derived system is tested
TOL = 1e-9  # relative mismatch accepted as round-off of the numeric solve of M z = F
MAX_CHANNELS = 5  # beyond, the 3^k sign patterns of the inputs are not all searched
SPREAD = (1.25, 2.0)  # a sampled parameter is its default times a factor in 1/2..4/5, 5/4..2
SINGULAR = 1e12  # condition number of M beyond which its parameter values decide nothing

Pattern = tuple[int, ...]  # per channel: 1 for u → u, −1 for u → −u, 0 for u ≡ 0
_Compared = tuple[float, tuple[tuple[np.ndarray, np.ndarray], ...]]  # mismatch, (y, y_R)s
CONDITIONS = {1: "even", -1: "odd", 0: "zero"}


@dataclass(frozen=True)
class Reversibility:
    involution: str  # how R acts, for the report
    reversible: bool  # under the conditions in `inputs`
    mismatch: float  # max |f(Rx, −t, σu) + DR f(x, t, u)| / scale over the samples (0: exact)
    exact: bool  # decided symbolically (first-order systems) or at SAMPLES random states
    outputs: dict[str, str]  # output name -> "even", "odd" or "neither" under R
    channels: tuple[str, ...]  # the input channels f depends on
    # each of them -> "even" (u(−t) = u(t)), "odd" (u(−t) = −u(t)), "even or odd" or "zero"
    # (u ≡ 0): the inputs for which it is reversible; empty when it is not
    inputs: dict[str, str]
    explicit_time: bool  # f depends on t explicitly: tested as f(R(x), −t) = −DR f(x, t)
    # when it is not reversible: parameters p (or, symbolically, their factors) with which it
    # is, under some input condition, where any one vanishes
    reversible_when: tuple[sympy.Expr, ...]
    held: tuple[str, ...] = ()  # parameters held at the values set explicitly, not sampled


def _patterns(count: int) -> list[Pattern]:
    """Sign patterns σ for `count` channels, weakest condition first (fewest u ≡ 0, then
    fewest odd inputs); past MAX_CHANNELS only the patterns with one sign for all."""
    if count > MAX_CHANNELS:
        return [(1,) * count, (-1,) * count, (0,) * count]
    found = itertools.product((1, -1, 0), repeat=count)
    return sorted(found, key=lambda s: (s.count(0), s.count(-1)))


def input_conditions(
    channels: Sequence[sympy.Symbol], passes: Callable[[Pattern], bool]
) -> tuple[Pattern | None, dict[str, str]]:
    """The first sign pattern σ under which `passes`, and each channel's condition in it:
    "even" (u(−t) = u(t)), "odd", "zero" (u ≡ 0), or "even or odd" when flipping that sign
    alone passes too (f is then even in u, whatever the other inputs)."""
    chosen = next((s for s in _patterns(len(channels)) if passes(s)), None)
    if chosen is None:
        return None, {}
    conditions = {}
    for i, (u, sign) in enumerate(zip(channels, chosen, strict=True)):
        flipped = passes((*chosen[:i], -sign, *chosen[i + 1 :])) if sign else False
        conditions[u.name] = "even or odd" if flipped else CONDITIONS[sign]
    return chosen, conditions


def first_order(
    states: Sequence[sympy.Symbol],
    rhs: Sequence[sympy.Expr],
    t: sympy.Symbol,
    involution: Mapping[sympy.Symbol, sympy.Expr],
    channels: Sequence[sympy.Symbol] = (),
) -> Reversibility:
    """Exact test of ẋ = f(x, t, u) (e.g. (2.181)) under x → R(x) given on every state,
    with inputs u(−t) = σu(t) for the weakest σ that passes; every other symbol is a
    parameter, and when no σ passes the parameter factors common to the residual's
    components, for any σ, are where it does."""
    image = [involution.get(s, s) for s in states]
    jac = sympy.Matrix(image).jacobian(list(states))
    swap = {**dict(zip(states, image, strict=True)), t: -t}
    f = sympy.Matrix(list(rhs))
    entering = [u for u in channels if f.has(u)]

    @cache
    def residual(signs: Pattern) -> sympy.Matrix:
        """f(R(x), −t, σu) + DR f(x, t, u), with u = 0 where σ = 0."""
        inputs = {u: s * u for u, s in zip(entering, signs, strict=True)}
        zero = {u: 0 for u, s in zip(entering, signs, strict=True) if s == 0}
        at = f.xreplace(zero)
        return (at.xreplace({**swap, **inputs}) + jac * at).applyfunc(sympy.simplify)

    def passes(signs: Pattern) -> bool:
        return all(r == 0 for r in residual(signs))

    chosen, inputs = input_conditions(entering, passes)
    when: set[sympy.Expr] = set()
    if chosen is None:
        parameters = f.free_symbols - {*states, t, *channels}
        for signs in _patterns(len(entering)):
            shared = [set(parameter_factors(r, parameters)) for r in residual(signs) if r != 0]
            when |= set.intersection(*shared)
    words = ", ".join(f"{s} → {e}" for s, e in zip(states, image, strict=True))
    return Reversibility(
        f"({words}), t → −t",
        chosen is not None,
        0.0,
        True,
        {},
        tuple(u.name for u in entering),
        inputs,
        f.has(t),
        tuple(sorted(when, key=sympy.default_sort_key)),
    )


@dataclass(frozen=True)
class FixedPoint:
    point: tuple[sympy.Expr, ...]
    eigenvalues: tuple[sympy.Expr, ...]  # of ∂f/∂x there, with multiplicity
    kind: str  # "attractor", "repeller", "saddle" or "other"


def fixed_points(
    states: Sequence[sympy.Symbol], rhs: Sequence[sympy.Expr]
) -> tuple[FixedPoint, ...]:
    """The solutions of f(x) = 0 SymPy finds and their linearisation: all eigenvalues with
    negative real part make an attractor (Example 2.18's point B), all positive a repeller."""
    try:
        solutions = sympy.solve(list(rhs), list(states), dict=True)
    except NotImplementedError:
        return ()
    jac = sympy.Matrix(list(rhs)).jacobian(list(states))
    found = []
    for sol in solutions:
        if set(sol) != set(states):
            continue  # a family of fixed points: not classified here
        at = jac.xreplace(sol)
        values = tuple(
            sorted(
                (v for v, k in at.eigenvals().items() for _ in range(k)), key=sympy.default_sort_key
            )
        )
        real = [sympy.re(v) for v in values]
        kind = "other"
        if all(r.is_negative for r in real):
            kind = "attractor"
        elif all(r.is_positive for r in real):
            kind = "repeller"
        elif any(r.is_negative for r in real) and any(r.is_positive for r in real):
            kind = "saddle"
        found.append(FixedPoint(tuple(sol[s] for s in states), values, kind))
    return tuple(sorted(found, key=lambda fp: [sympy.default_sort_key(v) for v in fp.point]))


def _positions(model: Model) -> dict[sympy.Symbol, sympy.Expr]:
    """The file's `analysis.involution` q → φ(q); absent coordinates stay as they are."""
    by_name = {c.name: c.q for c in model.coordinates}
    scope = model.scope
    speeds = {c.speed for c in model.coordinates}
    phi: dict[sympy.Symbol, sympy.Expr] = {}
    for name, src in model.spec.analysis.involution.items():
        key = name.replace(" ", "")
        if key not in by_name:
            raise SpecError(
                src.location,
                f"'{key}' in analysis.involution is not a coordinate",
                f"coordinates: {', '.join(by_name)}",
            )
        expr = parse_expression(src.text, src.location, scope)
        if expr.free_symbols & (speeds | {model.t}):
            raise SpecError(
                src.location,
                f"the involution of '{key}' must depend on the coordinates only",
                "the speeds follow as q_dot → −Dφ q_dot and time as t → −t",
            )
        phi[by_name[key]] = expr
    image = {q: phi.get(q, q) for q in by_name.values()}
    twice = {q: sympy.simplify(e.xreplace(image) - q) for q, e in image.items()}
    if any(v != 0 for v in twice.values()):
        where = model.spec.analysis.location
        raise SpecError(
            where, "analysis.involution is not an involution: φ(φ(q)) ≠ q", "e.g. {x: -x, y: -y}"
        )
    return phi


def _state_map(eqs: Equations, phi: Mapping[sympy.Symbol, sympy.Expr]) -> sympy.Matrix:
    """R(q, s) = (φ(q), −Dφ(q) s) for speeds s = q̇."""
    q = list(eqs.coordinates)
    image = sympy.Matrix([phi.get(c, c) for c in q])
    speeds = -image.jacobian(q) * sympy.Matrix(list(eqs.speeds))
    return sympy.Matrix([*image, *speeds])


class _Field:
    """f(x, t, u) and the outputs of derived equations, compiled once and evaluated
    numerically with the channels u and the parameters p given at each call."""

    def __init__(self, eqs: Equations) -> None:
        self.eqs = eqs
        self.cells = sorted(eqs.mass)
        args = [*eqs.states, eqs.t, *eqs.channels, *eqs.parameters]
        first = [*(eqs.mass[c] for c in self.cells), *eqs.forcing, *eqs.kinematics]
        outputs = [
            e.xreplace(eqs.substitutions).xreplace(eqs.substitutions) for e in eqs.outputs.values()
        ]
        self.rhs = first
        self.dynamics = symengine.Lambdify(
            [to_engine(a) for a in args], [to_engine(e) for e in first], real=True
        )
        self.outputs = (
            symengine.Lambdify(
                [to_engine(a) for a in [*args, *eqs.unknowns]],
                [to_engine(e) for e in outputs],
                real=True,
            )
            if outputs
            else None
        )

    def has(self, symbol: sympy.Symbol) -> bool:
        """Whether f (M, F or the kinematics) depends on `symbol`."""
        return any(e.has(symbol) for e in self.rhs)

    def __call__(
        self, x: np.ndarray, t: float, u: np.ndarray, p: np.ndarray
    ) -> tuple[np.ndarray, np.ndarray] | None:
        """(f, y), or None where M is singular or f not finite (a mass set to zero)."""
        eqs = self.eqs
        args = [*x, t, *u, *p]
        values = np.asarray(self.dynamics(args), dtype=float).reshape(-1)
        mass = np.zeros((eqs.nz, eqs.nz))
        for k, (i, j) in enumerate(self.cells):
            mass[i, j] = values[k]
        if not np.all(np.isfinite(values)) or np.linalg.cond(mass) > SINGULAR:
            return None
        n = len(self.cells)
        z = np.linalg.solve(mass, values[n : n + eqs.nz])
        kin = values[n + eqs.nz :]
        y = np.zeros(0)
        if self.outputs is not None:
            y = np.asarray(self.outputs([*args, *z]), dtype=float).reshape(-1)
        return np.concatenate([kin, z[: eqs.ns]]), y


@dataclass(frozen=True)
class _Sample:
    x: np.ndarray
    t: float
    u: np.ndarray  # channel values
    p: np.ndarray  # parameter values
    rx: np.ndarray  # R(x)
    dr: np.ndarray  # DR(x)


def _parity(
    outputs: Sequence[str], pairs: Sequence[tuple[np.ndarray, np.ndarray]]
) -> dict[str, str]:
    """Each output even (y(Rx, −t) = y(x, t)), odd or neither over the (y, y_R) pairs."""
    parity = {name: {"even", "odd"} for name in outputs}
    for y, yr in pairs:
        for k, name in enumerate(outputs):
            size = 1.0 + abs(y[k])
            if abs(yr[k] - y[k]) > TOL * size:
                parity[name].discard("even")
            if abs(yr[k] + y[k]) > TOL * size:
                parity[name].discard("odd")
    return {n: (sorted(p)[0] if p else "neither") for n, p in parity.items()}


def parameter_samples(
    defaults: Sequence[float], held: Sequence[bool], rng: np.random.Generator, count: int
) -> np.ndarray:
    """`count` rows of generic parameter values: each default (1 where it is 0) times a
    random factor in [1/2, 4/5] or [5/4, 2], away from zero and from the default and of the
    default's sign (masses and lengths stay positive); `held` ones keep their default."""
    base = np.array([d if d != 0 else 1.0 for d in defaults])
    size = np.exp(rng.uniform(np.log(SPREAD[0]), np.log(SPREAD[1]), (count, len(base))))
    factor = np.where(rng.random((count, len(base))) < 0.5, size, 1 / size)
    return np.where(np.asarray(held, dtype=bool), np.asarray(defaults, dtype=float), base * factor)


def reversibility(model: Model, standard: bool = True, seed: int = 5) -> Reversibility:
    """Test the default form of `model` (speeds q̇) under the standard reversal, or, with
    standard=False, under the file's `analysis.involution`, at SAMPLES random states, input
    and parameter values (`parameter_samples`); a first-order file (`first_order`) is
    decided exactly, x → x being its standard map. The input condition is the weakest that
    passes (`input_conditions`); when none does, the parameters that restore it set to zero
    one at a time are `reversible_when`. Baumgarte stabilisation is left out."""
    phi = {} if standard else _positions(model)
    held = {p.symbol: p.default for p in model.parameters if p.name in model.overrides}
    if model.first_order:
        states = list(model.first_order)
        values = {p: sympy.nsimplify(v, rational=True) for p, v in held.items()}
        rates = [
            f.xreplace(model.explicit_inputs).xreplace(values) for f in model.first_order.values()
        ]
        result = first_order(states, rates, model.t, phi, model.channels)
        return replace(result, held=tuple(p.name for p in held))
    # Baumgarte's −2α(A q̇ + b) is odd in q̇ but vanishes on the constraints, where the
    # motion is: the test is of the multiplier form without it
    eqs = derive(replace(model, baumgarte=None), default_form(model))
    params = list(eqs.parameters)
    # the standard reversal is linear: DR = diag(1, −1); otherwise R and DR are compiled
    mapping = None
    if phi:
        state_map = _state_map(eqs, phi)
        mapping = symengine.Lambdify(
            [to_engine(a) for a in [*eqs.states, *params]],
            [to_engine(e) for e in [*state_map, *state_map.jacobian(list(eqs.states))]],
            real=True,
        )
    constant = np.diag([1.0] * eqs.nq + [-1.0] * eqs.ns)
    rng = np.random.default_rng(seed)
    field = _Field(eqs)
    xs = rng.uniform(-1.2, 1.2, (SAMPLES, eqs.nx))
    ts = rng.uniform(0.1, 2.0, SAMPLES)
    us = rng.uniform(-1, 1, (SAMPLES, len(eqs.channels)))
    generic = parameter_samples(eqs.parameter_defaults, [p in held for p in params], rng, SAMPLES)

    def sample(k: int, p: np.ndarray) -> _Sample:
        x = xs[k]
        if mapping is None:
            return _Sample(x, float(ts[k]), us[k], p, constant @ x, constant)
        image = np.asarray(mapping([*x, *p]), dtype=float).reshape(-1)
        return _Sample(
            x, float(ts[k]), us[k], p, image[: eqs.nx], image[eqs.nx :].reshape(eqs.nx, eqs.nx)
        )

    entering = [k for k, u in enumerate(eqs.channels) if field.has(u)]
    channels = [eqs.channels[k] for k in entering]

    def test(
        values: np.ndarray,
    ) -> tuple[Pattern | None, dict[str, str], Callable[[Pattern], _Compared]]:
        samples = [sample(k, values[k]) for k in range(SAMPLES)]

        @cache
        def compare(signs: Pattern) -> _Compared:
            """The largest mismatch and the (y, y_R) pairs with u → σu on the channels in f;
            infinite where M is singular."""
            sigma = np.ones(len(eqs.channels))
            sigma[entering] = signs
            worst, pairs = 0.0, []
            for s in samples:
                u = np.where(sigma == 0, 0.0, s.u)
                ahead, back = field(s.x, s.t, u, s.p), field(s.rx, -s.t, sigma * u, s.p)
                if ahead is None or back is None:
                    return math.inf, ()
                (f, y), (fr, yr) = ahead, back
                scale = 1.0 + float(np.max(np.abs(f)))
                worst = max(worst, float(np.max(np.abs(fr + s.dr @ f))) / scale)
                pairs.append((y, yr))
            return worst, tuple(pairs)

        chosen, inputs = input_conditions(channels, lambda signs: compare(signs)[0] <= TOL)
        return chosen, inputs, compare

    chosen, inputs, compare = test(generic)
    worst, pairs = compare(chosen if chosen is not None else (1,) * len(entering))
    when = []
    if chosen is None:
        for k, p in enumerate(params):
            if p not in held and field.has(p):
                zeroed = generic.copy()
                zeroed[:, k] = 0.0
                if test(zeroed)[0] is not None:
                    when.append(p)
    if standard:
        words = "standard: (q, q̇, t) → (q, −q̇, −t)"
    else:
        words = ", ".join(f"{q} → {e}" for q, e in phi.items()) + ", q̇ → −Dφ q̇, t → −t"
    return Reversibility(
        words,
        chosen is not None,
        worst,
        False,
        _parity(list(eqs.outputs), pairs),
        tuple(u.name for u in channels),
        inputs,
        field.has(eqs.t),
        tuple(sorted(when, key=sympy.default_sort_key)),
        tuple(p.name for p in held),
    )
