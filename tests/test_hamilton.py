"""The Hamiltonian form (2.127)–(2.136): same motion as Euler–Lagrange or the multiplier
form, H conserved, the symbolic H(q, p) of the seed's examples, the multiplier term of
(2.136) against d/dt ∂L/∂q̇ along the multiplier form, and the refusal (2.117)."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest
import sympy
from conftest import REPO, SYSTEMS

from eomgen.api import load
from eomgen.check.evaluate import evaluate
from eomgen.check.runner import Checker, _import, check_system
from eomgen.derive.forms import applicable_forms, default_form
from eomgen.derive.hamilton import SYMBOLIC_LIMIT, hamiltonian
from eomgen.emit.render import render
from eomgen.errors import ModelError

KEPLER = REPO / "systems" / "kepler.yaml"
SPRING = REPO / "systems" / "spring_pendulum.yaml"
CONSTRAINED = [s for s in SYSTEMS if load(s).model.constrained]


def test_hamilton_applies_to_every_system() -> None:
    assert all("hamilton" in applicable_forms(load(s).model) for s in SYSTEMS)


@pytest.mark.parametrize("system", SYSTEMS, ids=lambda p: p.stem)
def test_hamilton_q_of_t_equals_the_default_form(system: Path, tmp_path: Path) -> None:
    """Every run of the file, integrated from the same q(0), q̇(0) in the hamilton form and in
    Euler–Lagrange or the multiplier form (C code, DOP853 at rtol 1e-10: two integrations
    of one motion differ by about 1e-9 relative)."""
    loaded = load(system)
    runs = loaded.spec.checks.runs
    assert runs, "every system file has at least one run"
    default = default_form(loaded.model)
    reference_form = Checker(loaded, loaded.derive(default), tmp_path / default)
    canonical = Checker(loaded, loaded.derive("hamilton"), tmp_path / "hamilton")
    nq = reference_form.eqs.nq
    for run in runs:
        # a stiff run's LSODA reaches only ~1e-6 m globally and ~1e-4 relative in the fast
        # spin rates (ball_slipping, docs/systems.md): there the integrator, not the form, decides
        tol, speed_tol = (1e-8, 1e-7) if run.method == "DOP853" else (1e-5, 1e-3)
        if system.stem == "ball_slipping" and run.method == "DOP853":
            # measured against rtol 1e-12: the lagrange run is off by 7e-9, the hamilton run by
            # 2.8e-8 (its spin momenta are ~1e-5 times the translational ones); phi comes within
            # 0.085 rad of the z-x-z singularity, where q̇ = M⁻¹(p − b) amplifies the error
            tol, speed_tol = 5e-8, 2e-4
        if system.stem == "ball_turntable":
            # the ball's z-x-z rates psi_dot and phi_dot reach ±460 rad/s while their sum stays
            # small (theta near 0): against rtol 1e-12 the multiplier run's rates are off by
            # 2.5e-4, the hamilton run's by 9.5e-5 (measured); x and y agree to 4e-13
            speed_tol = 1e-6
        reference = reference_form.integrate(run)
        traj = canonical.integrate(run)
        q = reference.x[:, :nq]
        error = np.max(np.abs(traj.x[:, :nq] - q)) / max(1.0, float(np.max(np.abs(q))))
        assert error < tol, (run.name, error)  # relative to the largest |q| of the run
        # the first unknowns of the hamilton form are the speeds q̇ of the other form's states
        speeds = np.max(np.abs(traj.z[:, :nq] - reference.x[:, nq:]))
        assert speeds < speed_tol * max(1.0, float(np.max(np.abs(reference.x[:, nq:])))), run.name
        if loaded.model.constrained:  # λ of (2.136) is the multiplier form's λ
            lam, want = traj.z[:, 2 * nq :], reference.z[:, nq:]
            assert np.max(np.abs(lam - want)) < speed_tol * max(1.0, float(np.max(np.abs(want))))


@pytest.mark.parametrize("system", CONSTRAINED, ids=lambda p: p.stem)
def test_momentum_rates_are_d_dt_of_the_momenta_along_the_multiplier_form(
    system: Path, tmp_path: Path
) -> None:
    """ṗ = ∂L/∂q + Q − Aᵀλ (2.136) from the emitted hamilton rhs, against the total time
    derivative of p = ∂L/∂q̇ along the multiplier form, ∂p/∂q q̇ + ∂p/∂q̇ q̈ + ∂p/∂t, with its
    q̈ from M q̈ = F − Aᵀλ (2.134): two routes that share only L and the constraints."""
    loaded = load(system)
    model = loaded.model
    run = loaded.spec.checks.runs[0]
    mult = Checker(loaded, loaded.derive("multipliers"), tmp_path / "m")
    canonical = Checker(loaded, loaded.derive("hamilton"), tmp_path / "h")
    traj = mult.integrate(run)  # states on the constraint manifold
    pick = np.linspace(0, len(traj.t) - 1, 12).astype(int)
    t, x, z = traj.t[pick], traj.x[pick], traj.z[pick]
    n = len(model.coordinates)
    qs = [c.q for c in model.coordinates]
    qds = [c.speed for c in model.coordinates]
    qdds = [c.accel for c in model.coordinates]
    momenta = list(canonical.eqs.initial_state[n:])  # p(q, q̇, t) = ∂L/∂q̇
    rates = [
        sympy.diff(m, model.t)
        + sum(sympy.diff(m, q) * qd + sympy.diff(m, qd) * qdd for q, qd, qdd in zip(qs, qds, qdds))
        for m in momenta
    ]
    values = {model.t: t, **dict(zip(mult.eqs.parameters, traj.parameters))}
    values.update(zip(qs + qds, x.T))
    values.update(zip(qdds, z[:, :n].T))
    u = traj.u[pick] if mult.eqs.channels else None
    p_now, want = np.split(evaluate(momenta + rates, values, len(t)), 2, axis=1)
    got = canonical.module.rhs(t, np.concatenate([x[:, :n], p_now], axis=1), traj.parameters, u)
    scale = max(1.0, float(np.max(np.abs(want))))
    assert np.max(np.abs(got[:, n:] - want)) < 1e-10 * scale
    assert np.max(np.abs(got[:, :n] - x[:, n:])) < 1e-10 * max(1.0, float(np.max(np.abs(x))))


def test_an_input_reaction_is_solved_in_two_stages() -> None:
    """The driven pivot's reaction k_xP (2.102) needs q̈: z = (q̇, q̈), and the file's check of
    k_xP against its closed form passes in the hamilton form."""
    loaded = load(REPO / "systems" / "pendulum_driven_pivot.yaml")
    eqs = loaded.derive("hamilton")
    assert eqs.first_block == 1
    assert eqs.unknowns == tuple(sympy.symbols("theta_dot theta_ddot"))
    results = check_system(loaded, "hamilton")
    assert [r.check for r in results if not r.passed] == []
    assert any("k_xP" in r.check for r in results)


@pytest.mark.parametrize("system", [KEPLER, SPRING], ids=lambda p: p.stem)
def test_hamiltonian_is_conserved_and_equals_the_energy(system: Path, tmp_path: Path) -> None:
    """H = pᵀq̇ − L (2.128) from the states p, along the file's first run; E (2.87) from q̇."""
    loaded = load(system)
    checker = Checker(loaded, loaded.derive("hamilton"), tmp_path)
    traj = checker.integrate(loaded.spec.checks.runs[0])
    names = list(checker.eqs.outputs)
    h, energy = traj.y[:, names.index("hamiltonian")], traj.y[:, names.index("energy")]
    assert np.max(np.abs(h - h[0])) < 1e-9 * max(1.0, abs(h[0]))
    assert np.max(np.abs(h - energy)) < 1e-13 * max(1.0, float(np.max(np.abs(h))))


@pytest.mark.parametrize("system", [KEPLER, SPRING], ids=lambda p: p.stem)
def test_hamilton_form_passes_the_file_checks(system: Path) -> None:
    results = check_system(load(system), "hamilton")
    assert [r.check for r in results if not r.passed] == []
    assert any("C = NumPy: rhs" in r.check for r in results)


def _textbook(name: str) -> tuple[sympy.Expr, list[sympy.Symbol], list[sympy.Symbol]]:
    """H(q, p) written by hand: Example 2.15 (unit mass) and Example 2.7's spring pendulum."""
    r, th, pr, pth = sympy.symbols("r theta p_r p_theta")
    if name == "kepler":
        kappa = sympy.Symbol("kappa")
        return (pr**2 + pth**2 / r**2) / 2 - kappa / r, [r, th], [pr, pth]
    m, k, r0, g = sympy.symbols("m k r0 g")
    h = (pr**2 + pth**2 / (r0 + r) ** 2) / (2 * m) + k * r**2 / 2 - m * g * (r0 + r) * sympy.cos(th)
    return h, [r, th], [pr, pth]


@pytest.mark.parametrize("system", [KEPLER, SPRING], ids=lambda p: p.stem)
def test_symbolic_hamiltonian_is_the_textbook_one(system: Path) -> None:
    want, _, _ = _textbook(system.stem)
    assert sympy.simplify(load(system).hamiltonian() - want) == 0


@pytest.mark.parametrize("system", [KEPLER, SPRING], ids=lambda p: p.stem)
def test_canonical_equations_of_h_equal_the_emitted_rhs(system: Path) -> None:
    """q̇ = ∂H/∂p, ṗ = −∂H/∂q (2.133) from the symbolic H against the committed NumPy module."""
    loaded = load(system)
    h = hamiltonian(loaded.model)
    _, qs, ps = _textbook(system.stem)
    flow = [sympy.diff(h, p) for p in ps] + [-sympy.diff(h, q) for q in qs]
    params = [p.symbol for p in loaded.model.parameters]
    evaluate = sympy.lambdify([*qs, *ps, *params], flow, "numpy")
    name = f"{system.stem}_hamilton"
    module = _import(REPO / "generated" / name / f"{name}.py", name)
    assert module.STATE_NAMES == ("r", "theta", "p_r", "p_theta")
    rng = np.random.default_rng(4)
    x = rng.uniform(0.2, 0.9, size=(20, 4))
    columns = evaluate(*x.T, *module.DEFAULT_PARAMETERS)  # ṗ_θ of Kepler is the scalar 0
    want = np.stack(np.broadcast_arrays(*columns), axis=-1)
    got = module.rhs(0.0, x)
    assert np.max(np.abs(got - want) / np.maximum(1.0, np.abs(want))) < 1e-13


def test_symbolic_hamiltonian_has_a_size_limit() -> None:
    model = load(REPO / "systems" / "n_link_pendulum.yaml", {"N": SYMBOLIC_LIMIT + 1}).model
    with pytest.raises(ModelError, match=f"at most {SYMBOLIC_LIMIT} coordinates"):
        hamiltonian(model)


def test_degenerate_lagrangian_violates_2_117(tmp_path: Path) -> None:
    """L = (ẋ + ẏ)²/2: ∂²L/∂q̇² has rank one, so p = ∂L/∂q̇ cannot be solved for q̇."""
    path = tmp_path / "degenerate.yaml"
    path.write_text(
        "name: degenerate\ncoordinates: [x, y]\nkinetic: (x_dot + y_dot)**2/2\n"
        "potential: x**2/2 + y**2/2\n",
        encoding="utf-8",
    )
    with pytest.raises(ModelError, match=r"regularity condition \(2\.117\)") as caught:
        load(path).derive("hamilton")
    assert caught.value.location is not None and caught.value.location.line == 3


ROTATING = """name: rotating_frame
description: a particle on springs seen from a frame turning at rate W; p = M q̇ + b, b = m W (-y, x)
parameters:
  m: {value: 1.3}
  k: {value: 4.0}
  W: {value: 0.7}
coordinates: [x, y]
kinetic: m/2*((x_dot - W*y)**2 + (y_dot + W*x)**2)
potential: k/2*(x**2 + 2*y**2)
checks:
  runs:
    - name: orbit
      t_end: 15
      initial: {x: 0.4, y: -0.2, x_dot: 0.1, y_dot: 0.5}
"""

DRIVEN = """name: driven
description: the pendulum with driven pivot, without its reaction; b = m l u_dot(t) cos(theta)
parameters:
  m: {value: 1.0}
  l: {value: 0.8}
  g: {value: 9.81}
  A: {value: 0.1}
  w: {value: 5.0}
coordinates: [theta]
inputs:
  xP: {expression: A*sin(w*t)}
lagrangian: m/2*(xP_dot**2 + 2*l*xP_dot*theta_dot*cos(theta) + l**2*theta_dot**2) + m*g*l*cos(theta)
checks:
  runs:
    - name: driven swing
      t_end: 20
      initial: {theta: 0.5, theta_dot: 0.2}
"""


@pytest.mark.parametrize("text", [ROTATING, DRIVEN], ids=["rotating_frame", "driven"])
def test_momentum_offset_b(text: str, tmp_path: Path) -> None:
    """Systems whose p = ∂L/∂q̇ has a part b(q, t) without speeds: F = p − b, and q(t) and
    q̇(t) match Euler–Lagrange (the systems/ files that admit hamilton all have b = 0)."""
    path = tmp_path / "system.yaml"
    path.write_text(text, encoding="utf-8")
    loaded = load(path)
    eqs = loaded.derive("hamilton")
    assert any(f.free_symbols - set(eqs.speeds) for f in eqs.forcing)  # b is not zero
    run = loaded.spec.checks.runs[0]
    reference = Checker(loaded, loaded.derive("lagrange"), tmp_path / "l").integrate(run)
    traj = Checker(loaded, eqs, tmp_path / "h").integrate(run)
    nq = eqs.nq
    scale = max(1.0, float(np.max(np.abs(reference.x))))
    assert np.max(np.abs(traj.x[:, :nq] - reference.x[:, :nq])) < 1e-8 * scale
    assert np.max(np.abs(traj.z - reference.x[:, nq:])) < 1e-8 * scale
    assert eqs.first_block == 0  # one solve: z = q̇


def test_rotating_frame_hamiltonian(tmp_path: Path) -> None:
    """In a frame turning at rate W, H = |p|²/(2m) − W (x p_y − y p_x) + V: the inertial H
    minus W times the angular momentum, with p = m(ẋ − W y, ẏ + W x)."""
    path = tmp_path / "system.yaml"
    path.write_text(ROTATING, encoding="utf-8")
    x, y, px, py, m, k, w = sympy.symbols("x y p_x p_y m k W")
    want = (px**2 + py**2) / (2 * m) - w * (x * py - y * px) + k / 2 * (x**2 + 2 * y**2)
    assert sympy.simplify(hamiltonian(load(path).model) - want) == 0


def test_hamilton_unknowns_are_speeds_not_accelerations() -> None:
    eqs = load(SPRING).derive("hamilton")
    assert eqs.unknowns == tuple(sympy.symbols("r_dot theta_dot"))
    assert eqs.states == tuple(sympy.symbols("r theta p_r p_theta"))
    with pytest.raises(ValueError, match="speeds, not accelerations"):
        eqs.explicit_accelerations()
    assert eqs.unknown_blocks == (("q_dot", 2),)


def test_the_two_stage_header_counts_the_multipliers_after_q_dot_and_q_ddot() -> None:
    eqs = load(REPO / "systems" / "sleigh.yaml").derive("hamilton")
    assert eqs.unknown_blocks == (("q_dot", 3), ("q_ddot", 3), ("multipliers", 1))
    header = render(eqs, ("c",))[f"{eqs.name}.h"]
    assert f"#define {eqs.name.upper()}_Z_LAMBDA_SKATE 6 " in header
    assert "after q_dot and q_ddot" in header and "z = (q_dot, q_ddot, multipliers)" in header


def test_an_output_named_hamiltonian_is_refused(tmp_path: Path) -> None:
    path = tmp_path / "clash.yaml"
    path.write_text(
        "name: clash\ncoordinates: [x]\nkinetic: x_dot**2/2\npotential: x**2/2\n"
        "outputs:\n  hamiltonian: x\n",
        encoding="utf-8",
    )
    assert load(path).derive("lagrange").outputs["hamiltonian"] == sympy.Symbol("x")
    with pytest.raises(ModelError, match="clashes with the Hamiltonian") as caught:
        load(path).derive("hamilton")
    assert caught.value.location is not None and caught.value.location.line == 6
