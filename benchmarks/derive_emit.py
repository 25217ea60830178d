"""eomgen's own stages, timed: load + derive, emission (``generated_files``), writing and
the operation count, and two checks of what was emitted (the header's parameter order, the
module's operation count). Every section that measures eomgen starts here.
"""

from __future__ import annotations

import re
from pathlib import Path
from types import ModuleType

from benchmarks.config import Json
from benchmarks.measure import repeated, timed


def derive_and_emit(
    path: Path, overrides: dict[str, int], out_dir: Path, repeats: int, form: str | None = None
) -> Json:
    """Time load + derive (in ``form``, default the system's) and ``generated_files``
    (median of ``repeats``), write, count ops."""
    import eomgen
    from eomgen.api import generated_files
    from eomgen.emit.files import write_atomically
    from eomgen.emit.plan import plan

    eqs, derive_s, derive_samples, derive_cpu = repeated(
        lambda: eomgen.load(path, overrides).derive(form), repeats
    )
    files, emit_s, emit_samples, emit_cpu = repeated(lambda: generated_files(eqs, out_dir), repeats)
    _, write_s = timed(lambda: write_atomically(files))
    ops, plan_s = timed(lambda: plan(eqs).operations())
    folder = out_dir / eqs.name
    return {
        "ok": True,
        "name": eqs.name,
        "nq": eqs.nq,
        "nx": eqs.nx,
        "derive_s": derive_s,
        "derive_samples_s": derive_samples,
        "derive_cpu_samples_s": derive_cpu,
        "emit_s": emit_s,
        "emit_samples_s": emit_samples,
        "emit_cpu_samples_s": emit_cpu,
        "write_s": write_s,
        "plan_s": plan_s,
        "ops": ops,
        "rhs_ops": ops["rhs"],
        "header": str(folder / f"{eqs.name}.h"),
        "module": str(folder / f"{eqs.name}.py"),
        "header_lines": files[folder / f"{eqs.name}.h"].count("\n"),
    }


def header_parameter_order(header: Path, prefix: str) -> list[str]:
    """Parameter names of an eomgen header in index order, from its ``<PREFIX>_P_<NAME>`` macros."""
    pattern = rf"^#define {prefix.upper()}_P_(\w+) (\d+)"
    found = sorted((int(i), name) for name, i in re.findall(pattern, header.read_text(), re.M))
    return [name.lower() for _, name in found]


def check_ops(record: Json, module: ModuleType) -> None:
    emitted = getattr(module, "OPERATIONS", {}).get("rhs")
    if emitted is not None and emitted != record["rhs_ops"]:
        raise AssertionError(f"plan() counts {record['rhs_ops']} rhs ops, module says {emitted}")
