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
    """`theta` (scalar, first = last = None) or `q[first..last]` (a family)."""

    name: str
    first: Source | None
    last: Source | None
    location: Location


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
