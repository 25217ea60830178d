"""The fixed settings of ``make bench`` (``benchmarks/run.py``): the systems it measures,
their sizes, the tolerances, the seed, the C timing budgets and the section names.

Every value here is recorded in the results' ``meta`` or quoted in the report, so a
change to one is a change to the benchmark.
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

ROOT = Path(__file__).resolve().parents[1]

PENDULUM = ROOT / "systems" / "n_link_pendulum.yaml"
JOINT_PENDULUM = ROOT / "systems" / "n_link_pendulum_joints.yaml"
MASS_CHAIN = ROOT / "systems" / "mass_chain.yaml"
TRANSMISSION_LINE = ROOT / "systems" / "transmission_line.yaml"
DISC = ROOT / "systems" / "rolling_disc.yaml"

CHAIN_NS: tuple[int, ...] = (10, 50, 100, 500)
QUICK_CHAIN_NS: tuple[int, ...] = (10, 100)
LINE_N = 500
BATCH = 10_000
TOL = 1e-10
HAMILTON_TOL = (
    1e-9  # relative: the reference ṗ uses a central difference of M (benchmarks/hamilton.py)
)
REPEAT_MAX_N = 10  # median of 3 derivations/emissions up to this size, 1 run above
CHAIN_REPEAT_MAX_N = 100
MARGIN = 0.03  # a target result this close to its threshold is flagged as marginal
BATCH_BUDGET_S = 0.25  # per round; 3 rounds
SEED = 20240611
C_CLOCK = "CLOCK_THREAD_CPUTIME_ID"  # C harness clock: on-CPU time, immune to time-sharing
C_PASSES = 4  # passes of the back-to-back pendulum C block; the min over passes is reported
C_PASS_TARGET_S = 0.15  # harness seconds per execution in that block (3 executions per timing)

SECTIONS: tuple[str, ...] = (
    "pendulum",
    "chain",
    "line",
    "peers",
    "disc",
    "hamilton",
    "linear",
    "ensembles",
    "scaling",
    "joints",
    "inverse",
    "multibody",
    "bicycle",
)

Json = dict[str, Any]
