"""The resource limits of a system file, all checked before any symbolic work (docs/spec.md,
"Limits"). Each is far above what a real system needs and low enough that reading a file
inside them takes seconds, not minutes: PyYAML reads about 50 KiB/s on a slow machine, and
SymPy builds a distinct function call in about 1-5 ms.
"""

from __future__ import annotations

MAX_FILE_BYTES = 256 * 1024  # size of one system file (the largest in systems/ is 7 KiB)
MAX_DEPTH = 20  # nesting of YAML mappings and lists, aliases expanded (the spec needs 6)
MAX_YAML_NODES = 10_000  # YAML values (keys, lists, scalars) once every alias is expanded
MAX_COORDINATES = 2000  # generalized coordinates, every family element counted (tests use 1002)
MAX_TREE_ELEMENTS = 10_000  # frames, points or bodies on frames, every family element counted
MAX_CONSTRAINTS = 200  # constraints of one system (their rank test costs K^2 n)
MAX_SAMPLES = 100_000  # `samples` of one run
MAX_SAMPLE_VALUES = 20_000_000  # samples times states of one run (160 MB of doubles)
MAX_AGREEMENT_STATES = 10_000  # `checks.agreement.states`
MAX_NUMBER_DIGITS = 400  # characters of one number literal (a double has at most 17 digits)
MAX_SUM_TERMS = 10_000  # terms all the sums of one expression build, nested sums multiplied
MAX_EXPRESSION_NODES = 20_000  # operations an expression builds, a sum's body once per term
MAX_EXPRESSION_CALLS = 300  # math-function calls with distinct arguments in one expression
MAX_FILE_NODES = 100_000  # operations of all the expressions of one model together
MAX_FILE_CALLS = 1_000  # distinct math-function calls of all the expressions of one model
