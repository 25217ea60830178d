"""Time a C right-hand-side function with a small, generated C harness.

One harness is used for every C implementation in the benchmarks (eomgen's
emitted header, the plain SymPy reference C and CasADi's generated C), so they
are all compiled and timed identically. How it times is described in
``ctiming_harness.py``, which writes, builds and runs it; this module is the
interface. The harness prints the median ns/call of its timed batches (clock:
:data:`CLOCK`); the executable is run ``runs`` times (default 3) and the minimum
of those medians is reported (the VM's noise comes in bursts of +20..40 %).

The call snippet sees these variables: ``double t`` (time), ``double x[NX]``
(state), ``double p[NP]`` (parameters), ``double u[NU]`` (inputs; a 1-element
dummy when ``NU == 0``) and ``double dxdt[NOUT]`` (output).

Entry points:

* :func:`time_c_function` -- generic: C prelude text + call snippet.
* :func:`time_eomgen_header` -- an eomgen header defining
  ``static inline int <name>_rhs(double t, const double *x, const double *p,
  const double *u, double *dxdt)``, ``<NAME>_NX/_NP/_NU`` and
  ``<name>_default_parameters``.
* :func:`header_dimensions` -- read ``<NAME>_NX/_NP/_NU`` of such a header.

Both timing functions return a :class:`CTiming`, which converts to ``float``
(ns/call) with ``float(result)``.
"""

from __future__ import annotations

import os
import re
import shutil
import subprocess
import tempfile
from collections.abc import Sequence
from dataclasses import asdict, dataclass, field
from pathlib import Path
from typing import Any

from benchmarks.ctiming_harness import compile_and_run, harness_source, parse_output

DEFAULT_CC = os.environ.get("CC", "cc")
DEFAULT_CFLAGS: tuple[str, ...] = ("-O2", "-std=c99")

#: The ``clock_gettime`` clock of the harness, read at each call (so setting
#: ``ctiming.CLOCK`` changes it for every caller, peers included) unless a call
#: passes ``clock=``. ``CLOCK_MONOTONIC`` (default) is wall time;
#: ``CLOCK_THREAD_CPUTIME_ID`` counts only the time the harness is on a CPU, so
#: other processes time-sharing the cores do not inflate it (``benchmarks/run.py``
#: uses it). Environment override: ``CTIMING_CLOCK``.
CLOCK = os.environ.get("CTIMING_CLOCK", "CLOCK_MONOTONIC")
CLOCKS = ("CLOCK_MONOTONIC", "CLOCK_THREAD_CPUTIME_ID", "CLOCK_PROCESS_CPUTIME_ID")


@dataclass
class CTiming:
    """Result of one C timing (``float(result)`` gives ``ns_per_call``).

    ``ns_per_call`` is the minimum over harness runs of each run's median batch
    time; ``run_medians_ns`` holds every run's median, ``samples_ns`` all batch
    samples of all runs, ``iterations`` the calls per batch (last run),
    ``dxdt0`` the output at the unperturbed state (for validation).
    """

    ns_per_call: float
    iterations: int
    samples_ns: list[float] = field(default_factory=list)
    run_medians_ns: list[float] = field(default_factory=list)
    dxdt0: list[float] = field(default_factory=list)
    compile_s: float = 0.0
    cflags: list[str] = field(default_factory=list)
    clock: str = "CLOCK_MONOTONIC"

    def __float__(self) -> float:
        return self.ns_per_call

    def to_dict(self) -> dict[str, Any]:
        """Plain-dict form for JSON."""
        return asdict(self)


def time_c_function(
    prelude: str,
    call_snippet: str,
    nx: int,
    x0: Sequence[float],
    p: Sequence[float] | None = None,
    *,
    np_: int | None = None,
    nu: int = 0,
    u0: Sequence[float] | None = None,
    nout: int | None = None,
    setup: str = "",
    include_dirs: Sequence[str | os.PathLike[str]] = (),
    extra_sources: Sequence[str | os.PathLike[str]] = (),
    cc: str = DEFAULT_CC,
    cflags: Sequence[str] = DEFAULT_CFLAGS,
    target_seconds: float = 0.2,
    batches: int = 5,
    runs: int = 3,
    workdir: str | os.PathLike[str] | None = None,
    keep: bool = False,
    timeout: float = 300.0,
    clock: str | None = None,
) -> CTiming:
    """Compile a timing harness around ``call_snippet`` and return ns/call.

    ``prelude`` is C text placed before the harness (function definitions or
    ``#include "..."`` lines). ``call_snippet`` is one C statement using
    ``t, x, p, u, dxdt`` (see module docstring), e.g.
    ``"ref_rhs(t, x, p, dxdt);"``. ``nx`` is the state length, ``x0`` the
    unperturbed state, ``p`` the parameter values (``np_`` defaults to
    ``len(p)``); ``setup`` is optional C code run once in ``main()`` before
    any call (it may overwrite the parameter array ``p_``, e.g. with a
    header's default parameters, or allocate work arrays). ``clock`` is the
    ``clock_gettime`` clock (default: the module's :data:`CLOCK`). ``nout``
    is the output length (default ``nx``). The harness executable is run
    ``runs`` times (``batches`` batches of ``target_seconds / batches`` each)
    and the minimum of the per-run medians is reported, which filters the
    bursty noise of a shared VM; total time is about ``runs * target_seconds``
    plus compile time. Without ``workdir`` a temporary
    directory is used and removed afterwards (unless ``keep=True``).
    """
    if len(x0) != nx:
        raise ValueError(f"x0 has {len(x0)} entries, nx={nx}")
    clock = clock or CLOCK
    if clock not in CLOCKS:
        raise ValueError(f"clock {clock!r} is not one of {', '.join(CLOCKS)}")
    p = list(p) if p is not None else []
    np_val = len(p) if np_ is None else np_
    nout_val = nx if nout is None else nout
    source = harness_source(
        prelude,
        call_snippet,
        setup,
        nx=nx,
        np_=np_val,
        nu=nu,
        nout=nout_val,
        x0=x0,
        p=p,
        u0=u0,
        target_seconds=target_seconds,
        batches=batches,
        clock=clock,
    )
    own_dir = workdir is None
    wd = Path(tempfile.mkdtemp(prefix="ctiming_")) if own_dir else Path(workdir)  # type: ignore[arg-type]
    wd.mkdir(parents=True, exist_ok=True)
    try:
        stdouts, compile_s = compile_and_run(
            source,
            wd,
            cc=cc,
            cflags=cflags,
            include_dirs=include_dirs,
            extra_sources=extra_sources,
            timeout=timeout,
            runs=runs,
        )
    finally:
        if own_dir and not keep:
            shutil.rmtree(wd, ignore_errors=True)
    parsed = [parse_output(out) for out in stdouts]
    medians = [r[0] for r in parsed]
    return CTiming(
        ns_per_call=min(medians),
        iterations=parsed[-1][1],
        samples_ns=[v for r in parsed for v in r[2]],
        run_medians_ns=medians,
        dxdt0=parsed[0][3],
        compile_s=compile_s,
        cflags=list(cflags),
        clock=clock,
    )


def header_dimensions(
    header_path: str | os.PathLike[str], prefix: str, *, cc: str = DEFAULT_CC
) -> tuple[int, int, int]:
    """Return ``(NX, NP, NU)`` of an eomgen header, read from its macros.

    Integer literals are read with a regex; if a macro is an expression the
    header is compiled into a tiny program that prints the values.
    """
    text = Path(header_path).read_text()
    up = prefix.upper()
    found: dict[str, int] = {}
    for key in ("NX", "NP", "NU"):
        m = re.search(rf"^\s*#\s*define\s+{up}_{key}\s+\(?\s*(\d+)\s*\)?\s*$", text, re.M)
        if m:
            found[key] = int(m.group(1))
    if len(found) == 3:
        return found["NX"], found["NP"], found["NU"]
    with tempfile.TemporaryDirectory(prefix="ctiming_dims_") as td:
        src = Path(td) / "dims.c"
        src.write_text(
            f'#include <stdio.h>\n#include "{Path(header_path).resolve()}"\n'
            f'int main(void) {{ printf("%d %d %d\\n", (int)({up}_NX), (int)({up}_NP), '
            f"(int)({up}_NU)); return 0; }}\n"
        )
        exe = Path(td) / "dims"
        subprocess.run(
            [cc, *DEFAULT_CFLAGS, str(src), "-o", str(exe), "-lm"],
            check=True,
            capture_output=True,
        )
        out = subprocess.run([str(exe)], check=True, capture_output=True, text=True).stdout
    nx, np_, nu = (int(v) for v in out.split())
    return nx, np_, nu


def default_state(nx: int) -> list[float]:
    """Benchmark state: first half ``0.1*i`` (angles), second ``0.05*(i+1)``."""
    nq = nx // 2
    return [0.1 * i for i in range(nq)] + [0.05 * (i + 1) for i in range(nx - nq)]


def time_eomgen_header(
    header_path: str | os.PathLike[str],
    prefix: str,
    *,
    x0: Sequence[float] | None = None,
    p: Sequence[float] | None = None,
    u0: Sequence[float] | None = None,
    **kwargs: Any,
) -> CTiming:
    """Time ``<prefix>_rhs(t, x, p, u, dxdt)`` from an eomgen header.

    ``p=None`` uses the header's ``<prefix>_default_parameters``; ``x0=None``
    uses :func:`default_state`; ``u0=None`` uses zeros. Other keyword
    arguments go to :func:`time_c_function`.
    """
    nx, np_, nu = header_dimensions(header_path, prefix, cc=kwargs.get("cc", DEFAULT_CC))
    x0_list = list(x0) if x0 is not None else default_state(nx)
    setup = ""
    if p is None:
        setup = f"{prefix}_default_parameters(p_);"
        p_list: list[float] = [0.0] * max(np_, 1)
    else:
        p_list = list(p)
        if len(p_list) != np_:
            raise ValueError(f"p has {len(p_list)} entries, header says {np_}")
    prelude = f'#include "{Path(header_path).resolve()}"'
    return time_c_function(
        prelude,
        f"(void){prefix}_rhs(t, x, p, u, dxdt);",
        nx,
        x0_list,
        p_list,
        np_=np_,
        nu=nu,
        u0=list(u0) if u0 is not None else None,
        setup=setup,
        **kwargs,
    )
