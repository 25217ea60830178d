"""Shared paths and a hang guard for the test suite."""

from __future__ import annotations

import os
import signal
from collections.abc import Iterator
from contextlib import contextmanager
from pathlib import Path

import pytest

from eomgen.check.modules import load_module as _import
from eomgen.compiled import CompiledModel, Shape

# every library the tests build is compiled at -O0 (eomgen.check.native.optimization): the
# same bits as -O2, in a fraction of the compile time; test_compiled_api checks the bits
os.environ.setdefault("EOMGEN_OPTIMIZE", "0")

REPO = Path(__file__).resolve().parents[1]
SYSTEMS = sorted((REPO / "systems").glob("*.yaml"))
FIRST_ORDER = sorted((REPO / "systems" / "first_order").glob("*.yaml"))  # ẋ = f(x) files


@pytest.fixture(scope="session")
def repo() -> Path:
    return REPO


@contextmanager
def bounded(seconds: int = 30) -> Iterator[None]:
    """Turn a hang into a failure (SIGALRM after `seconds`): a hang detector around work that
    takes well under a second, not a timing test."""

    def stop(signum: int, frame: object) -> None:
        raise TimeoutError(f"no answer after {seconds} s")

    previous = signal.signal(signal.SIGALRM, stop)
    signal.alarm(seconds)
    try:
        yield
    finally:
        signal.alarm(0)
        signal.signal(signal.SIGALRM, previous)


def golden_compiled(header: Path) -> CompiledModel:
    """The compiled entry of a header in generated/, shaped by the NumPy module beside it."""
    module = _import(header.with_suffix(".py"), header.stem + "_golden")
    return CompiledModel(header, Shape.of_module(module))


# a pendulum on a frame, the smallest file with frames, points and bodies
FRAME_PENDULUM = """\
name: bad
parameters: {m: 1.0, l: 1.0, g: 9.81}
coordinates: [q]
gravity: [0, -g, 0]
frames:
  arm: {parent: world, rotation: {axis: z, angle: q}}
points:
  tip: {frame: arm, offset: [0, -l, 0]}
bodies:
  bob: {frame: arm, mass: m, centre: tip}
"""

# the rolling disc as a wheel on a tree of frames
WHEEL_DISC = """\
name: wheel_mistakes
parameters: {m: 1.0, R: 0.3, g: 9.81}
coordinates: [x, y, z, psi, phi, theta]
gravity: [0, 0, g]
frames:
  lean: {parent: world, rotation: {sequence: zx, angles: [psi, phi]}, origin: [x, y, z]}
  disc: {parent: lean, rotation: {axis: z, angle: theta}}
bodies:
  disc: {frame: disc, mass: m, inertia: [m*R**2/4, m*R**2/4, m*R**2/2]}
wheels:
  disc: {frame: disc, axle: z, radius: R}
"""
