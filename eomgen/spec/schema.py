"""The validated, typed contents of one system file (frozen dataclasses).

Expressions stay as located source text (`Source`) here; `eomgen.model`
parses them once every name they may use is known.
"""

from __future__ import annotations

from dataclasses import dataclass, field

from eomgen.errors import Location


@dataclass(frozen=True)
class Source:
    """One expression as the user wrote it, and where."""

    text: str
    location: Location


@dataclass(frozen=True)
class Parameter:
    name: str
    value: Source
    integer: bool  # structural: sizes families and sums, substituted before derivation
    units: str
    description: str
    location: Location


@dataclass(frozen=True)
class CoordinateDecl:
    """`theta` (scalar, first = last = None) or `q[first..last]` (a family), with the units of
    the coordinate (of every element of a family) if given: `psi: {units: rad}`."""

    name: str
    first: Source | None
    last: Source | None
    location: Location
    units: str = ""  # "" when not given; its speed has units/s


@dataclass(frozen=True)
class Input:
    """An explicit function of time (`expression`) or a free channel given at run time."""

    name: str
    expression: Source | None
    reaction: str | None  # output name for the force that drives an explicit input (2.102)
    location: Location


@dataclass(frozen=True)
class Expectation:
    """A closed form or reference expression that `quantity` must follow on [start, stop]."""

    quantity: str
    value: Source
    tol: float
    start: float | None
    stop: float | None
    location: Location


@dataclass(frozen=True)
class Bound:
    """A tolerance on one quantity (conserved or monotone)."""

    quantity: str
    tol: float
    location: Location


@dataclass(frozen=True)
class Run:
    """One simulation the checker integrates and compares."""

    name: str
    t_end: float
    samples: int
    parameters: dict[str, Source]
    initial: dict[str, Source]
    inputs: dict[str, Source]
    expect: tuple[Expectation, ...]
    conserved: tuple[Bound, ...]
    decreasing: tuple[Bound, ...]
    location: Location
    bounded: tuple[Expectation, ...] = ()  # quantity <= value at every sample
    plot: tuple[tuple[Source, Source], ...] = ()  # (horizontal, vertical) paths for --plot
    method: str = "DOP853"  # SciPy solve_ivp method; an implicit one for stiff runs
    agree_tol: float | None = None  # this run's agree_forms tolerance (None: checks.agree_tol)


@dataclass(frozen=True)
class Modes:
    """Modal frequencies of the model linearised at rest, against a closed-form family."""

    index: str
    frequency: Source
    tol: float
    location: Location


@dataclass(frozen=True)
class Checks:
    runs: tuple[Run, ...] = ()
    accelerations: dict[str, Source] = field(default_factory=dict)
    modes: Modes | None = None
    agreement_states: int = 16
    agreement_tol: float = 1e-12
    agree_forms: tuple[str, ...] = ()  # formulations whose trajectories must coincide
    agree_tol: float = 1e-8
    location: Location | None = None
    let: dict[str, Source] = field(default_factory=dict)  # named expressions for the checks


@dataclass(frozen=True)
class ConstraintDecl:
    """holonomic f(q, t) = 0, nonholonomic A(q) q̇ + b(q, t) = 0 (2.47), or a quasi-velocity = 0."""

    name: str
    kind: str  # "holonomic", "nonholonomic" or "quasi"
    expression: Source | None  # f, or A q̇ + b
    quasi: str | None  # the quasi-velocity that is zero
    location: Location


@dataclass(frozen=True)
class Baumgarte:
    """Constraint stabilisation: ḟ̇ + 2 alpha ḟ + beta**2 f = 0 replaces f̈ = 0; the gains are
    expressions of the parameters, so the emitted code can be tuned without re-deriving."""

    alpha: Source
    beta: Source
    location: Location


@dataclass(frozen=True)
class OrientationDecl:
    """R (body axes to inertial axes): intrinsic elementary rotations about `sequence`
    (R = R1 R2 R3 (2.155)) by `angles`, or a 3×3 `matrix` of expressions."""

    sequence: str | None
    angles: tuple[Source, ...]
    matrix: tuple[tuple[Source, ...], ...] | None
    location: Location


@dataclass(frozen=True)
class PlaceDecl:
    """Where a frame's origin or a body's mass centre is: a named `point`, or an `offset` of
    three expressions in the axes of the frame it is given in."""

    point: Source | None
    offset: tuple[Source, ...]
    location: Location


@dataclass(frozen=True)
class RotationDecl:
    """A frame's rotation relative to its parent: intrinsic elementary rotations about
    `axes` (one letter for a single axis), or about the constant unit `vector` (2.153),
    by `angles` (one per rotation)."""

    axes: str | None
    vector: tuple[Source, ...] | None
    angles: tuple[Source, ...]
    location: Location


@dataclass(frozen=True)
class FrameDecl:
    """A frame given relative to `parent` (a frame name, `world` for the inertial frame): its
    rotation, its origin and, for a prismatic joint, a slide `distance` along `slide_axis` in
    the parent's axes. `family` is (first, last) for `name[first..last]`, whose entries may
    use the index `i`."""

    name: str
    family: tuple[Source, Source] | None
    parent: Source
    rotation: RotationDecl | None
    origin: PlaceDecl | None
    location: Location
    slide_axis: str | tuple[Source, ...] | None = None
    slide: Source | None = None


@dataclass(frozen=True)
class PointDecl:
    """A point fixed in `frame` at `offset` (three expressions in that frame's axes)."""

    name: str
    family: tuple[Source, Source] | None
    frame: Source
    offset: tuple[Source, ...]
    location: Location


@dataclass(frozen=True)
class WheelDecl:
    """A thin disc of `radius` rolling without slipping on the ground plane z = 0: its centre
    is the origin of `frame` and its axle is that frame's `axle` axis (x, y or z). `down` is
    the ground's normal into the ground, +z or -z (None: the direction of gravity)."""

    name: str
    frame: Source
    axle: str
    radius: Source
    down: str | None
    location: Location


@dataclass(frozen=True)
class BodyDecl:
    """A rigid body of T = ½ m v_G·v_G + ½ ωᵀ J_G ω (2.29); a particle without inertia.

    In the absolute form `position` and `orientation` are given in the inertial axes; a
    body on a frame gives `frame` and its mass centre `centre` instead, with the inertia in
    that frame's axes (and `position` is empty)."""

    name: str
    mass: Source
    position: tuple[Source, ...]  # mass centre G in the inertial axes
    inertia: tuple[tuple[Source, ...], ...] | None  # J_G in body axes, 3×3 (rows)
    orientation: OrientationDecl | None
    location: Location
    frame: Source | None = None
    centre: PlaceDecl | None = None
    family: tuple[Source, Source] | None = None


@dataclass(frozen=True)
class AnalysisDecl:
    """Inputs of `eomgen analyse`: proposed integrals of the motion F(q, q̇, p, t), tested by
    {F, H} + ∂F/∂t = 0 (2.139), and an involution q → φ(q) for the time-reversal test."""

    integrals: dict[str, Source] = field(default_factory=dict)
    involution: dict[str, Source] = field(default_factory=dict)  # coordinate name -> φ
    location: Location | None = None


@dataclass(frozen=True)
class Spec:
    path: str
    text_hash: str
    name: str
    description: str
    parameters: tuple[Parameter, ...]
    coordinates: tuple[CoordinateDecl, ...]
    inputs: tuple[Input, ...]
    lagrangian: Source | None
    kinetic: Source | None
    potential: Source | None
    forces: dict[str, Source]
    outputs: dict[str, Source]
    checks: Checks
    location: Location
    constraints: tuple[ConstraintDecl, ...] = ()
    quasi_velocities: dict[str, Source] = field(default_factory=dict)  # v = αᵀ(q) q̇ (2.67)
    quasi_location: Location | None = None
    independent_speeds: tuple[Source, ...] = ()  # for the minimal form; automatic if empty
    # how the minimal form eliminates the dependent speeds: "symbolic" (A_d⁻¹ in closed form)
    # or "numeric" (solved in the emitted code at each call); None: symbolic
    elimination: Source | None = None
    baumgarte: Baumgarte | None = None
    bodies: tuple[BodyDecl, ...] = ()
    frames: tuple[FrameDecl, ...] = ()  # from `frames` and `joints`, in file order
    points: tuple[PointDecl, ...] = ()
    wheels: tuple[WheelDecl, ...] = ()  # rolling contacts on the ground plane
    gravity: tuple[Source, ...] = ()  # g in the inertial axes, for V = −Σ m r_G·g (2.36)
    bodies_location: Location | None = None
    analysis: AnalysisDecl = field(default_factory=AnalysisDecl)
    first_order: dict[str, Source] = field(default_factory=dict)  # ẋ = f(x, t), analysis only
    first_order_location: Location | None = None
    name_locations: dict[str, Location] = field(default_factory=dict)  # output and quasi keys
    name_location: Location | None = None  # the value of `name:`
    output_units: dict[str, str] = field(default_factory=dict)  # outputs that state units

    def declared_at(self, name: str, fallback: Location) -> Location:
        """Where the output or quasi-velocity `name` is named (its key), else `fallback`."""
        return self.name_locations.get(name, fallback)

    @property
    def energy_location(self) -> Location | None:
        """Where the kinetic energy is stated: `kinetic`, `lagrangian` or `bodies`."""
        src = self.kinetic or self.lagrangian
        return src.location if src else self.bodies_location
