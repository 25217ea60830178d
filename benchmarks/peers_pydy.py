"""The PyDy peer of the N-link pendulum: ``generate_ode_function`` from the KanesMethod
result (``peers_mechanics.py``), 'lambdify' or 'cython', its generation time and the
µs per ``rhs(x, t, p)`` call from Python, checked against the closed form.
"""

from __future__ import annotations

import contextlib
import io
import os
import shutil
import tempfile
from pathlib import Path
from typing import Any

import numpy as np

from benchmarks.measure import (
    PYDY_CALL_BUDGET_S,
    PYDY_CALLS,
    median_time,
    peer_failure,
    peer_skip,
    time_python_calls,
)
from benchmarks.peers_mechanics import MechanicsPendulum, derive_kane, time_symbol
from benchmarks.pendulum import PARAMS, pendulum_state, rhs_error

PYDY_MAX_N = 20


def bench_pydy(
    n: int,
    backend: str,
    *,
    kane: tuple[MechanicsPendulum, Any] | None = None,
    repeats: int | None = None,
    ncalls: int = PYDY_CALLS,
    budget_s: float = 10.0,
) -> dict[str, Any]:
    """PyDy ``generate_ode_function`` from the KanesMethod result.

    ``backend`` is ``'lambdify'`` or ``'cython'``. Uses the same form as
    ``pydy.system.System``: minimal mass matrix ``km.mass_matrix``, ``km.forcing``
    and the kinematic differential equations, ``constants_arg_type='array'``.
    Measures generation time (median of ``repeats`` runs; default 3 for lambdify,
    1 for cython which compiles an extension each time) and the µs per call of
    ``rhs(x, t, p)`` from Python (median of ``ncalls`` individually timed calls,
    best of 3 rounds). ``kane`` is a ``derive_kane`` result
    to reuse (derived here if None).
    """
    if n > PYDY_MAX_N:
        return peer_skip(f"N > {PYDY_MAX_N}", gen_s=None, call_us=None)
    out: dict[str, Any] = {"backend": backend}
    try:
        import pydy
        from pydy.codegen.ode_function_generators import generate_ode_function

        out["pydy_version"] = pydy.__version__
        if backend == "cython":
            import Cython

            out["cython_version"] = getattr(Cython, "__version__", None)
        if kane is None:
            sysm, km, _ = derive_kane(n)
        else:
            sysm, km = kane
        import sympy as sm

        kdd = km.kindiffdict()
        kin = sm.Matrix([kdd[qi.diff(time_symbol())] for qi in sysm.q])
        mass, forcing = km.mass_matrix, km.forcing
        tmp_root = Path(tempfile.mkdtemp(prefix=f"peers_pydy_{backend}_"))
        counter = [0]
        holder: dict[str, Any] = {}

        def gen() -> None:
            kwargs: dict[str, Any] = {
                "generator": backend,
                "mass_matrix": mass,
                "coordinate_derivatives": kin,
                "constants_arg_type": "array",
            }
            if backend == "cython":
                counter[0] += 1
                kwargs["prefix"] = f"pydy_pend{n}_{os.getpid()}_{counter[0]}"
                kwargs["tmp_dir"] = str(tmp_root / f"build{counter[0]}")
            with contextlib.redirect_stdout(io.StringIO()):
                holder["rhs"] = generate_ode_function(
                    forcing, sysm.q, sysm.u, sysm.constants, **kwargs
                )

        reps = repeats if repeats is not None else (1 if backend == "cython" else 3)
        try:
            gen_s, gen_samples = median_time(gen, reps, budget_s)
        finally:
            shutil.rmtree(tmp_root, ignore_errors=True)
        rhs = holder["rhs"]
        x = np.ascontiguousarray(pendulum_state(n))
        p = np.array(PARAMS)
        dx = np.asarray(rhs(x, 0.0, p), dtype=float)
        call_us, ncalled, round_us = time_python_calls(
            lambda: rhs(x, 0.0, p), ncalls, PYDY_CALL_BUDGET_S
        )
        out.update(
            ok=True,
            gen_s=gen_s,
            gen_samples_s=gen_samples,
            call_us=call_us,
            call_round_medians_us=round_us,
            calls_timed=ncalled,
            max_abs_err=rhs_error(dx, n),
        )
        return out
    except Exception as exc:
        out.update(peer_failure(exc, gen_s=None, call_us=None))
        return out
