"""The C timing harness of ``ctiming.py``: its source, its build and runs, and what it prints.

The harness is one translation unit: the code under test is pasted (or ``#include``-d) in
front of the timing loop, and it is compiled with ``cc -O2 -std=c99 -lm`` (no
``-ffast-math``), so every C implementation of the benchmarks is compiled and timed alike:

* every iteration perturbs all state entries (``x[k] = x0[k] + 1e-9*(i & 15)``) so the
  compiler cannot hoist the call out of the loop, and the sum of all outputs is accumulated
  into a ``volatile`` sink, so no output can be dropped;
* the harness calibrates an iteration count on its own so that one timed batch takes
  ``target_seconds / batches``, then runs ``batches`` batches timed with
  ``clock_gettime(clock)`` and prints the median ns/call; the per-iteration overhead of the
  perturbation and accumulation (about ``2*NX`` additions) is included and is the same for
  every implementation;
* before the timing it prints the output of one call at the unperturbed state, for
  validation.

:func:`harness_source` writes the C, :func:`compile_and_run` builds it and runs the
executable a number of times, :func:`parse_output` reads what one run printed.
"""

from __future__ import annotations

import os
import subprocess
import time
from collections.abc import Sequence
from pathlib import Path

_HARNESS = r"""
#define _POSIX_C_SOURCE 200809L
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>
#include <math.h>

/* ---- code under test ---- */
{prelude}
/* ---- end of code under test ---- */

#define H_NX {nx}
#define H_NP {np_}
#define H_NU {nu}
#define H_NOUT {nout}
#define H_NU_ALLOC ((H_NU) > 0 ? (H_NU) : 1)
#define H_NP_ALLOC ((H_NP) > 0 ? (H_NP) : 1)

static double h_now(void) {{
    struct timespec ts;
    clock_gettime({clock}, &ts);
    return (double)ts.tv_sec + 1e-9 * (double)ts.tv_nsec;
}}

static double x0_[H_NX] = {{ {x0} }};
static double p_[H_NP_ALLOC] = {{ {p} }};
static double u_[H_NU_ALLOC] = {{ {u0} }};
static volatile double h_sink = 0.0;

static double h_batch(long iters) {{
    double t = 0.0;
    double x[H_NX];
    double *p = p_;
    double *u = u_;
    double dxdt[H_NOUT];
    double acc = 0.0;
    long i;
    int k;
    (void)u; (void)p; (void)t;
    memcpy(x, x0_, sizeof x);
    memset(dxdt, 0, sizeof dxdt);
    double start = h_now();
    for (i = 0; i < iters; ++i) {{
        double d = 1e-9 * (double)(i & 15);
        for (k = 0; k < H_NX; ++k) x[k] = x0_[k] + d;
        t = d;
        {call}
        for (k = 0; k < H_NOUT; ++k) acc += dxdt[k];
        h_sink = acc;
    }}
    return h_now() - start;
}}

static int h_cmp(const void *a, const void *b) {{
    double da = *(const double *)a, db = *(const double *)b;
    return (da > db) - (da < db);
}}

int main(void) {{
    {setup}
    /* one checked call at the unperturbed state, printed for validation */
    {{
        double t = 0.0;
        double x[H_NX];
        double *p = p_;
        double *u = u_;
        double dxdt[H_NOUT];
        int k;
        (void)u; (void)p; (void)t;
        memcpy(x, x0_, sizeof x);
        memset(dxdt, 0, sizeof dxdt);
        {call}
        printf("dxdt");
        for (k = 0; k < H_NOUT; ++k) printf(" %.17g", dxdt[k]);
        printf("\n");
    }}
    const double target = {target_seconds} / (double){batches};
    long iters = 16;
    double el;
    for (;;) {{
        el = h_batch(iters);
        if (el >= 0.25 * target || iters > (1L << 40)) break;
        iters *= 4;
    }}
    iters = (long)((double)iters * target / (el > 1e-9 ? el : 1e-9));
    if (iters < 1) iters = 1;
    double samples[{batches}];
    int b;
    for (b = 0; b < {batches}; ++b) samples[b] = 1e9 * h_batch(iters) / (double)iters;
    printf("iters %ld\n", iters);
    printf("samples");
    for (b = 0; b < {batches}; ++b) printf(" %.6g", samples[b]);
    printf("\n");
    qsort(samples, {batches}, sizeof samples[0], h_cmp);
    printf("ns_per_call %.6g\n", samples[{batches} / 2]);
    return 0;
}}
"""


def _c_list(values: Sequence[float] | None) -> str:
    if not values:
        return "0.0"
    return ", ".join(repr(float(v)) for v in values)


def harness_source(
    prelude: str,
    call_snippet: str,
    setup: str,
    *,
    nx: int,
    np_: int,
    nu: int,
    nout: int,
    x0: Sequence[float],
    p: Sequence[float],
    u0: Sequence[float] | None,
    target_seconds: float,
    batches: int,
    clock: str,
) -> str:
    """The harness's C source around ``prelude`` (the code under test), ``call_snippet``
    (the timed statement) and ``setup`` (run once in ``main()``); the arguments are those of
    ``ctiming.time_c_function``."""
    return _HARNESS.format(
        prelude=prelude,
        nx=nx,
        np_=np_,
        nu=nu,
        nout=nout,
        x0=_c_list(x0),
        p=_c_list(p),
        u0=_c_list(u0),
        setup=setup,
        call=call_snippet,
        target_seconds=repr(float(target_seconds)),
        batches=int(batches),
        clock=clock,
    )


def compile_and_run(
    source: str,
    workdir: Path,
    *,
    cc: str,
    cflags: Sequence[str],
    include_dirs: Sequence[str | os.PathLike[str]],
    extra_sources: Sequence[str | os.PathLike[str]],
    timeout: float,
    runs: int,
) -> tuple[list[str], float]:
    """Compile ``source`` in ``workdir`` and run it ``runs`` times (at least once).

    Returns each run's standard output and the compile time (s); raises if the compiler or
    a run fails."""
    src = workdir / "harness.c"
    exe = workdir / "harness"
    src.write_text(source)
    cmd = [cc, *cflags]
    cmd += [f"-I{Path(d).resolve()}" for d in include_dirs]
    cmd += [str(src), *[str(Path(s).resolve()) for s in extra_sources], "-o", str(exe), "-lm"]
    t0 = time.perf_counter()
    proc = subprocess.run(cmd, capture_output=True, text=True, timeout=timeout)
    compile_s = time.perf_counter() - t0
    if proc.returncode != 0:
        raise RuntimeError(f"C compile failed ({' '.join(cmd)}):\n{proc.stderr[-4000:]}")
    outs = []
    for _ in range(max(1, runs)):
        run = subprocess.run([str(exe)], capture_output=True, text=True, timeout=timeout)
        if run.returncode != 0:
            raise RuntimeError(f"C harness failed (rc={run.returncode}):\n{run.stderr[-4000:]}")
        outs.append(run.stdout)
    return outs, compile_s


def parse_output(stdout: str) -> tuple[float, int, list[float], list[float]]:
    """One run's median ns/call, iterations per batch, batch samples (ns/call) and output at
    the unperturbed state, from what it printed."""
    ns = float("nan")
    iters = 0
    samples: list[float] = []
    dxdt0: list[float] = []
    for line in stdout.splitlines():
        key, _, rest = line.partition(" ")
        if key == "ns_per_call":
            ns = float(rest)
        elif key == "iters":
            iters = int(rest)
        elif key == "samples":
            samples = [float(v) for v in rest.split()]
        elif key == "dxdt":
            dxdt0 = [float(v) for v in rest.split()]
    return ns, iters, samples, dxdt0
