"""Every emitted header under AddressSanitizer and UndefinedBehaviorSanitizer (issue 9).

A small C driver per header calls every function of it on heap buffers of exactly the size its
macros give (so that ASan sees an access one past the end), at random states, at NaN and Inf in
x, p, u and t, and where M is singular (a parameter or all of them 0, or the zero state): no
sanitizer report, and each status agrees with the NumPy module: 1 wherever NumPy raises
numpy.linalg.LinAlgError, and otherwise only where NumPy's results are not finite. The headers
of transmission_line and caldeira_leggett (hundreds of coordinates, minutes to compile under
ASan) are replaced by the same systems with n = 3, and two `--form linear` headers are added.
About a minute of CPU: slow."""

from __future__ import annotations

import os
import re
import shutil
import subprocess
from concurrent.futures import ThreadPoolExecutor
from dataclasses import dataclass, replace
from pathlib import Path
from types import ModuleType

import numpy as np
import pytest
from conftest import REPO

import eomgen
from eomgen.api import generated_files
from eomgen.check.runner import _import
from eomgen.linear import base_form
from eomgen.linear.emit import linear_files

pytestmark = pytest.mark.slow
FLAGS = ["-std=c99", "-O1", "-g", "-fsanitize=address,undefined", "-fno-sanitize-recover=all"]
BIG = 80_000  # bytes of header: above this, the system is emitted again with n = 3
SMALL = {  # the big golden headers, and the (system, form) they are emitted again from
    "caldeira_leggett": ("caldeira_leggett", None),
    "caldeira_leggett_hamilton": ("caldeira_leggett", "hamilton"),
    "transmission_line": ("transmission_line", None),
    "transmission_line_hamilton": ("transmission_line", "hamilton"),
}
# big golden headers of systems without a size to shrink: the PUMA 560's 700 kB header takes
# 50 s of CPU to compile under ASan; the functions it emits (unconstrained, input channels,
# bodies on frames) are those of cart_pole and n_link_pendulum_joints, compiled here
UNSHRUNK = {"serial_arm_6dof", "serial_arm_6dof_hamilton"}
# the Whipple bicycle's three 600 kB-1.4 MB headers: its multiplier and hamilton forms are
# those of rolling_disc; its minimal form solves in two stages (elimination: numeric), which
# NUMERIC emits for the rolling disc
UNSHRUNK |= {"whipple_bicycle", "whipple_bicycle_minimal", "whipple_bicycle_hamilton"}
NUMERIC = ["rolling_disc"]  # emitted in the minimal form with `elimination: numeric`
LINEAR = ["spring_pendulum", "transmission_line"]  # emitted with --form linear (n = 3)
CONSTANT_M = {"well_potential", "well_potential_hamilton"}  # M = 1: never singular
# the functions whose status is compared with NumPy's
CHECKED = {"mass_matrix", "forcing", "solve", "rhs", "outputs", "matrices"}
CHECKED |= {"jacobian_x", "jacobian_u", "jacobian_p"}
FUNCTION = re.compile(r"[A-Z0-9_]+_API (?:int|void) (\w+)\([^)]*\)\s*\{")

# What the driver does with each function of a header; {n} is the lower-case name, {N} upper.
CALLS = {
    "default_parameters": "",  # the driver reads p instead: called once below for coverage
    "mass_matrix": """
    {{ double *M = vec({N}_NZ * {N}_NZ);
      report("mass_matrix", {n}_mass_matrix(t, x, p, u, M)); free(M); }}""",
    "forcing": """
    {{ double *F = vec({N}_NZ);
      report("forcing", {n}_forcing(t, x, p, u, F)); free(F); }}""",
    "solve": """
    {{ double *dxdt = vec({N}_NX), *z = vec({N}_NZ);
      report("solve", {n}_solve(t, x, p, u, dxdt, z)); free(dxdt); free(z); }}""",
    "rhs": """
    {{ double *dxdt = vec({N}_NX);
      report("rhs", {n}_rhs(t, x, p, u, dxdt)); free(dxdt); }}""",
    "outputs": """
    {{ double *y = vec({N}_NY);
      report("outputs", {n}_outputs(t, x, p, u, y)); free(y); }}""",
    "lu_factor": """
    {{ double *A = vec({N}_NZ * {N}_NZ), *b = vec({N}_NZ); int *piv = ivec({N}_NZ), status;
      {n}_mass_matrix(t, x, p, u, A);
      status = {n}_lu_factor(A, piv);
      report("lu_factor", status);
      if (status == 0) {{ {n}_forcing(t, x, p, u, b); {n}_lu_solve(A, piv, b); }}
      free(A); free(b); free(piv); }}""",
    "lu_solve": "",  # with lu_factor
    "mass_factor": """
    {{ double *lu = vec({N}_NZ * {N}_NZ), *dxdt = vec({N}_NX), *z = vec({N}_NZ);
      int *piv = ivec({N}_NZ), status = {n}_mass_factor(p, lu, piv);
      report("mass_factor", status);
      if (status == 0) {{
        report("rhs_factored", {n}_rhs_factored(t, x, p, u, lu, piv, dxdt));
        report("solve_factored", {n}_solve_factored(t, x, p, u, lu, piv, dxdt, z));
      }}
      free(lu); free(dxdt); free(z); free(piv); }}""",
    "rhs_factored": "",  # with mass_factor
    "solve_factored": "",
    **{
        f"jacobian_{w}": f"""
    {{{{ double *v = vec({{N}}_JAC_{w.upper()}_NNZ);
      report("jacobian_{w}", {{n}}_jacobian_{w}(t, x, p, u, v)); free(v); }}}}"""
        for w in "xup"
    },
    "jacobian_factor": "",  # with the Jacobians
    "jacobian_column": "",
}
LINEAR_CALLS = {
    "": """
    {{ double *A = vec({N}_NX * {N}_NX), *B = vec({N}_NX * {N}_NU);
      double *C = vec({N}_NY * {N}_NX), *D = vec({N}_NY * {N}_NU);
      report("matrices", {n}(t, x, p, u, A, B, C, D)); free(A); free(B); free(C); free(D); }}""",
    "lu_factor": """
    {{ double *A = vec({N}_NS * {N}_NS), *b = vec({N}_NS); int *piv = ivec({N}_NS), i, status;
      for (i = 0; i < {N}_NS * {N}_NS; ++i) A[i] = x[i % {N}_NX] + (i % ({N}_NS + 1) == 0);
      for (i = 0; i < {N}_NS; ++i) b[i] = x[i % {N}_NX];
      status = {n}_lu_factor(A, piv, {N}_NS);
      report("lu_factor", status);
      if (status == 0) {n}_lu_solve(A, piv, {N}_NS, b);
      free(A); free(b); free(piv); }}""",
    "lu_solve": "",
}
DRIVER = """#include <stdio.h>
#include <stdlib.h>
#include "{header}"

/* Exact-size heap buffers, so that AddressSanitizer reports an access one past the end. */
static double *vec(size_t n) {{ return (double *)malloc(n * sizeof(double)); }}
static int *ivec(size_t n) {{ return (int *)malloc(n * sizeof(int)); }}
static const char *label;
static void report(const char *function, int status) {{ printf("%s %s %d\\n", label, function, status); }}
static int numbers(double *v, size_t n)
{{
    size_t i;
    for (i = 0; i < n; ++i)
        if (scanf("%lf", &v[i]) != 1) return 0;
    return 1;
}}

int main(void)
{{
    char name[64];
    double t;
{defaults}
    while (scanf("%63s %lf", name, &t) == 2) {{
        double *x = vec({N}_NX), *p = vec({N}_NP), *u = vec({N}_NU);
        label = name;
        if (!numbers(x, {N}_NX) || !numbers(p, {N}_NP) || !numbers(u, {N}_NU)) return 2;
{calls}
        free(x); free(p); free(u);
    }}
    return 0;
}}
"""


@dataclass
class Header:
    """One header, its NumPy module (or linear module) and its compiled driver."""

    path: Path
    module: ModuleType
    linear: bool
    exe: Path | None = None
    error: str = ""


def _functions(text: str, name: str) -> list[str]:
    """The function names of a header without the `name` prefix ('' for the linear function)."""
    found = FUNCTION.findall(text)
    assert all(f == name or f.startswith(name + "_") for f in found), found
    return [f[len(name) + 1 :] for f in found]


def _driver(header: Header) -> str:
    name = header.path.stem
    calls = LINEAR_CALLS if header.linear else CALLS
    functions = _functions(header.path.read_text(encoding="utf-8"), name)
    unknown = [f for f in functions if f not in calls]
    assert not unknown, f"{name}: teach the sanitizer driver to call {unknown}"
    defaults = ""
    if "default_parameters" in functions:
        defaults = (
            f"    {{ double *p = vec({name.upper()}_NP); {name}_default_parameters(p); free(p); }}"
        )
    body = "".join(calls[f].format(n=name, N=name.upper()) for f in functions)
    return DRIVER.format(header=header.path, N=name.upper(), defaults=defaults, calls=body)


def _compile(header: Header, folder: Path) -> Header:
    source = folder / f"{header.path.stem}_driver.c"
    source.write_text(_driver(header), encoding="utf-8")
    exe = folder / f"{header.path.stem}_driver"
    result = subprocess.run(
        ["gcc", *FLAGS, str(source), "-o", str(exe), "-lm"], capture_output=True, text=True
    )
    header.exe, header.error = (exe, "") if result.returncode == 0 else (None, result.stderr)
    return header


def _headers(folder: Path) -> list[Header]:
    """The golden headers (the big ones emitted again with n = 3) and two linear headers."""
    headers = []
    for path in sorted((REPO / "generated").glob("**/*.h")):
        if path.stat().st_size <= BIG:
            headers.append(
                Header(path, _import(path.with_suffix(".py"), path.stem + "_asan"), False)
            )
        elif path.stem not in UNSHRUNK:
            assert path.stem in SMALL, f"{path}: add it to SMALL (too big to compile under ASan)"
    emitted: dict[Path, str] = {}
    for system, form in SMALL.values():
        eqs = eomgen.load(REPO / "systems" / f"{system}.yaml", {"n": 3}).derive(form)
        emitted.update(generated_files(eqs, folder))
    for system in NUMERIC:
        text = (REPO / "systems" / f"{system}.yaml").read_text(encoding="utf-8")
        eqs = eomgen.loads(text + "\nelimination: numeric\n").derive("minimal")
        emitted.update(generated_files(replace(eqs, name=f"{system}_numeric"), folder))
    for system in LINEAR:
        loaded = eomgen.load(
            REPO / "systems" / f"{system}.yaml", {"n": 3} if system in SMALL else {}
        )
        emitted.update(linear_files(loaded.derive(base_form(loaded)), folder))
    for path, text in emitted.items():
        path.parent.mkdir(parents=True, exist_ok=True)
        path.write_text(text, encoding="utf-8")
    for path in emitted:
        if path.suffix == ".h":
            module = _import(path.with_suffix(".py"), path.stem + "_asan")
            headers.append(Header(path, module, path.stem.endswith("_linear")))
    return headers


@pytest.fixture(scope="module")
def compiled(tmp_path_factory: pytest.TempPathFactory) -> list[Header]:
    if shutil.which("gcc") is None:
        pytest.skip("gcc not installed")
    folder = tmp_path_factory.mktemp("asan")
    headers = _headers(folder)
    with ThreadPoolExecutor(max_workers=os.cpu_count() or 2) as pool:
        return list(pool.map(lambda h: _compile(h, folder), headers))


def _cases(module: ModuleType) -> dict[str, tuple[float, np.ndarray, np.ndarray, np.ndarray]]:
    """label: (t, x, p, u) of the states every driver is called at."""
    rng = np.random.default_rng(17)
    nx, np_, nu = module.NX, module.NP, module.NU
    p0 = module.DEFAULT_PARAMETERS

    def state() -> np.ndarray:
        return rng.uniform(-1.0, 1.0, nx)

    cases = {
        f"random{i}": (rng.uniform(0, 2), state(), p0, rng.uniform(-1, 1, nu)) for i in range(3)
    }
    cases["scaled_p"] = (0.5, state(), p0 * rng.uniform(0.5, 2.0, np_), np.ones(nu))
    cases["x_nan"] = (0.5, np.full(nx, np.nan), p0, np.zeros(nu))
    cases["x0_nan"] = (0.5, np.r_[np.nan, state()[1:]], p0, np.zeros(nu))
    cases["x0_inf"] = (0.5, np.r_[np.inf, state()[1:]], p0, np.zeros(nu))
    cases["x_last_minus_inf"] = (0.5, np.r_[state()[:-1], -np.inf], p0, np.zeros(nu))
    cases["x_huge"] = (0.5, np.full(nx, 1e300), p0, np.zeros(nu))
    cases["t_nan"] = (np.nan, state(), p0, np.zeros(nu))
    cases["t_inf"] = (np.inf, state(), p0, np.zeros(nu))
    if np_:
        cases["p_nan"] = (0.5, state(), np.full(np_, np.nan), np.zeros(nu))
        cases["p0_inf"] = (0.5, state(), np.r_[np.inf, p0[1:]], np.zeros(nu))
        cases["p_zero"] = (0.5, state(), np.zeros(np_), np.zeros(nu))  # M = 0 for most systems
        for i in range(np_):  # a massless part, or gamma = 0 in caldeira_leggett
            cases[f"p{i}_zero"] = (0.5, state(), np.r_[p0[:i], 0.0, p0[i + 1 :]], np.zeros(nu))
    if nu:
        cases["u_nan"] = (0.5, state(), p0, np.full(nu, np.nan))
        cases["u_inf"] = (0.5, state(), p0, np.full(nu, np.inf))
    cases["x_zero"] = (0.5, np.zeros(nx), p0, np.zeros(nu))  # polar coordinates at r = 0, say
    return cases


def _run(header: Header) -> tuple[dict[tuple[str, str], int], dict[str, tuple]]:
    """Statuses by (case, function) from the driver, and the cases."""
    assert header.exe is not None, header.error
    cases = _cases(header.module)
    lines = [
        " ".join([label, repr(float(t)), *(repr(float(v)) for v in np.r_[x, p, u])])
        for label, (t, x, p, u) in cases.items()
    ]
    result = subprocess.run(
        [str(header.exe)],
        input="\n".join(lines) + "\n",
        capture_output=True,
        text=True,
        env={**os.environ, "ASAN_OPTIONS": "detect_leaks=1", "UBSAN_OPTIONS": "print_stacktrace=1"},
        timeout=120,
    )
    assert result.returncode == 0 and "Sanitizer" not in result.stderr, result.stderr[-3000:]
    assert "runtime error" not in result.stderr, result.stderr[-3000:]
    statuses = {}
    for line in result.stdout.splitlines():
        label, function, status = line.split()
        statuses[label, function] = int(status)
    return statuses, cases


def _numpy(module: ModuleType, function: str, case: tuple) -> tuple[bool, bool]:
    """Whether the NumPy function raises LinAlgError at the case, and else whether its results
    are all finite."""
    try:
        with np.errstate(all="ignore"):
            result = getattr(module, function)(*case)
    except np.linalg.LinAlgError:
        return True, False
    return False, all(
        np.isfinite(r).all() for r in (result if isinstance(result, tuple) else [result])
    )


def test_every_header_runs_clean_under_asan_and_ubsan(compiled: list[Header]) -> None:
    """No sanitizer report. C returns 1 wherever NumPy raises LinAlgError (a singular M), and
    else only where NumPy's results are not finite (the C solves refuse a NaN or Inf pivot); and
    a singular M is reached, with rhs returning 1, in every header with an M that can be."""
    disagree, singular = [], set()
    for header in compiled:
        statuses, cases = _run(header)
        name = header.path.stem
        assert {label for label, _ in statuses} == set(cases), name
        for (label, function), status in statuses.items():
            assert status in (0, 1), (name, label, function)
            if function not in CHECKED:
                continue
            raised, finite = _numpy(header.module, function, cases[label])
            if (raised and status != 1) or (status == 1 and not raised and finite):
                disagree.append(f"{name}.{function} at {label}: C {status}, NumPy raised {raised}")
            if raised and status == 1 and function in ("rhs", "matrices"):
                singular.add(name)
    assert not disagree, disagree
    with_m = {h.path.stem for h in compiled if h.linear or h.module.NZ > 0}
    assert singular == with_m - CONSTANT_M
