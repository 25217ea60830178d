"""Ensembles (eomgen.ensemble, `simulate --ensemble`): every member as its own run, the Dask
run byte for byte the serial one, failed members and chunks reported by row, bad tables and a
silent scheduler refused before anything is written. The cluster is a LocalCluster of two
in-process workers, shared by the module."""

from __future__ import annotations

import dataclasses
import math
import socket
import sys
from collections.abc import Iterator
from pathlib import Path
from typing import Any

import numpy as np
import pytest
from conftest import REPO, bounded

import eomgen
from eomgen.cli import main
from eomgen.ensemble import cluster
from eomgen.ensemble.runs import csv_text, ensemble_npz_bytes, simulate_ensemble
from eomgen.ensemble.states import evaluate_states
from eomgen.errors import SpecError
from eomgen.simulation import choose_run, simulate
from eomgen.spec.schema import Source

distributed = pytest.importorskip("distributed")  # in the dev extra: CI has it

SLEIGH = str(REPO / "systems" / "sleigh.yaml")
PENDULUM = str(REPO / "systems" / "n_link_pendulum.yaml")
# u0 within (-U, U), U = 2: each member follows (2.220); member 2 also has another mass, for
# which the file's w0 (fixed by E) is still real
MEMBERS = "u0,m,psi\n1.99,1.0,0\n0.5,1.0,0.3\n-1.2,1.0,-0.1\n1.0,1.0,2.0\n"


@pytest.fixture(scope="module")
def client() -> Iterator[Any]:
    with (
        distributed.LocalCluster(
            n_workers=2, threads_per_worker=1, processes=False, dashboard_address=None
        ) as local,
        distributed.Client(local) as connected,
    ):
        yield connected


@pytest.fixture(scope="module")
def sleigh() -> eomgen.System:
    return eomgen.load(SLEIGH)


def _table(tmp_path: Path, text: str, name: str = "members.csv") -> Path:
    path = tmp_path / name
    path.write_text(text, encoding="utf-8")
    return path


def test_each_member_is_its_own_run_and_follows_the_tanh_law(
    sleigh: eomgen.System, tmp_path: Path
) -> None:
    """A member is the file's run with the table's values put in: the same numbers as
    `simulate` of that run, and the closed form (2.220) with the member's u0."""
    run = choose_run(sleigh, None)
    result = simulate_ensemble(sleigh, run, _table(tmp_path, MEMBERS))
    assert result.members == (1, 2, 3, 4) and not result.failures
    rows = [line.split(",") for line in MEMBERS.splitlines()[1:]]
    for (u0, _, psi), sim in zip(rows, result.simulations):
        alone = dataclasses.replace(
            run,
            parameters={"u0": Source(u0, run.location)},
            initial={**run.initial, "psi": Source(psi, run.location)},
        )
        assert np.array_equal(sim.data, simulate(sleigh, alone).data)
        U, r = 2.0, 0.1 * math.sqrt(2 * 1.0 * 2.0) / (0.1 + 1.0 * 0.1**2)
        t = sim.column("t")
        law = U * (float(u0) + U * np.tanh(r * t)) / (U + float(u0) * np.tanh(r * t))
        assert np.max(np.abs(sim.column("speed") - law)) < 1e-8
        assert sim.column("psi")[0] == float(psi)
    data = result.data()
    assert list(np.unique(data[:, 0])) == [1.0, 2.0, 3.0, 4.0]
    assert np.all(np.diff(data[:, 0]) >= 0)  # members in the table's order


def test_the_cluster_gives_the_serial_bytes(
    sleigh: eomgen.System, client: Any, tmp_path: Path
) -> None:
    run = choose_run(sleigh, None)
    table = _table(tmp_path, MEMBERS)
    serial = simulate_ensemble(sleigh, run, table)
    for chunk in (1, 3, None):
        spread = simulate_ensemble(sleigh, run, table, client=client, chunk=chunk)
        assert csv_text(spread) == csv_text(serial)
        assert ensemble_npz_bytes(spread) == ensemble_npz_bytes(serial)


def test_cli_files_are_byte_for_byte_the_serial_ones(client: Any, tmp_path: Path) -> None:
    """`--dask ADDRESS` (the module's scheduler) writes the serial files exactly."""
    table = _table(tmp_path, MEMBERS)
    address = client.scheduler.address
    for suffix in ("csv", "npz", "parquet"):
        serial, spread = tmp_path / f"serial.{suffix}", tmp_path / f"dask.{suffix}"
        assert main(["simulate", SLEIGH, "--ensemble", str(table), "-o", str(serial)]) == 0
        command = ["simulate", SLEIGH, "--ensemble", str(table), f"--dask={address}"]
        assert main([*command, "--chunk", "1", "-o", str(spread)]) == 0
        assert serial.read_bytes() == spread.read_bytes()
    with np.load(tmp_path / "dask.npz") as archive:
        columns = list(archive["columns"])
        assert columns[:3] == ["member", "t", "x"]
        assert archive["data"].shape == (4 * 1001, len(columns))
        assert archive["failed"].size == 0
    pq = pytest.importorskip("pyarrow.parquet")  # in the dev extra: CI has it
    parquet = pq.read_table(tmp_path / "dask.parquet")
    assert parquet.column_names == columns
    with np.load(tmp_path / "dask.npz") as archive:
        for k, name in enumerate(columns):
            assert np.array_equal(parquet.column(name).to_numpy(), archive["data"][:, k])
    assert parquet.schema.metadata[b"title"].startswith(b"eomgen simulate --ensemble")
    lines = (tmp_path / "dask.csv").read_text(encoding="utf-8").splitlines()
    assert lines[0].startswith("# eomgen simulate --ensemble") and lines[2].startswith("member,t,")


def test_a_failed_member_is_reported_by_its_line_and_the_others_are_written(
    tmp_path: Path, capsys: pytest.CaptureFixture[str], client: Any
) -> None:
    """m = 2 with E = 2 J makes the file's w0 = sqrt(...) NaN: member 2, on line 4 of the
    table (a comment line is counted), fails; members 1 and 3 are written, exit status 1."""
    table = _table(tmp_path, "u0,m\n# a comment\n1.5,1.0\n1.5,2.0\n-1.0,1.0\n", "t.csv")
    out = tmp_path / "out.csv"
    command = ["simulate", SLEIGH, "--ensemble", str(table), "-o", str(out)]
    assert main([*command, f"--dask={client.scheduler.address}"]) == 1
    err = capsys.readouterr().err
    assert f"{table}:4:1: error: member 2: initial value omega = w0" in err
    lines = out.read_text(encoding="utf-8").splitlines()
    assert lines[2].startswith(f"# failed: {table}:4:1: error: member 2: ")
    assert lines[3].startswith("member,t,")
    members = np.loadtxt(out, delimiter=",", skiprows=4)[:, 0]
    assert list(np.unique(members)) == [1.0, 3.0]


_tries: dict[int, int] = {}


def _flaky(chunk: int, job: str) -> str:
    """Fails the first time it sees each chunk (the workers are threads of this process)."""
    _tries[chunk] = _tries.get(chunk, 0) + 1
    if _tries[chunk] == 1:
        raise ConnectionError("worker lost")
    return f"{job}{chunk}"


def _broken(chunk: int, job: str) -> str:
    raise RuntimeError(f"chunk {chunk} cannot run")


def test_a_failed_chunk_is_retried_and_a_chunk_that_keeps_failing_is_reported(
    client: Any,
) -> None:
    _tries.clear()
    assert cluster.run_chunks(_flaky, "c", [1, 2, 3], client) == ["c1", "c2", "c3"]
    assert all(count == 2 for count in _tries.values())
    failed = cluster.run_chunks(_broken, "c", [7], client)
    assert failed == [cluster.ChunkFailure("RuntimeError: chunk 7 cannot run")]


@pytest.mark.parametrize(
    ("text", "where", "message"),
    [
        ("u0,mass\n1,2\n", ":1:4:", "unknown column 'mass'"),
        ("u0,m\n1,2\n1, abc\n", ":3:4:", "'abc' in column 'm' is not a number"),
        ("u0,m\n1,2\n1,m*2\n", ":3:3:", "'m*2' in column 'm' is not a number"),
        ("u0,m\n1,inf\n", ":2:3:", "not finite"),
        ("u0,m\n1\n", ":2:1:", "member 1 has 1 cells"),
        ("u0,u0\n1,2\n", ":1:4:", "column 'u0' is given twice"),
        ("u0,m\n", ":1:1:", "no members"),
        ("omega,x_dot\n1,2\n", ":1:7:", "both speeds and quasi-velocities"),
    ],
)
def test_a_bad_table_is_located_and_nothing_is_written(
    tmp_path: Path, capsys: pytest.CaptureFixture[str], text: str, where: str, message: str
) -> None:
    table = _table(tmp_path, text)
    out = tmp_path / "out.csv"
    assert main(["simulate", SLEIGH, "--ensemble", str(table), "-o", str(out)]) == 2
    err = capsys.readouterr().err.splitlines()
    assert err[0].startswith(f"{table}{where} error: "), err
    assert message in err[0] and err[1].startswith("  hint: ")
    assert not out.exists()


def test_a_structural_parameter_is_set_for_the_whole_ensemble(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    table = _table(tmp_path, "theta[1],N\n0.1,3\n")
    assert main(["simulate", PENDULUM, "--ensemble", str(table)]) == 2
    err = capsys.readouterr().err.splitlines()
    assert err[0].startswith(f"{table}:1:10: error: 'N' is a structural parameter")
    assert err[1] == "  hint: set it for the whole ensemble with --set N=VALUE"


def test_a_scheduler_that_does_not_answer_is_one_line_after_the_timeout(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    with socket.socket() as probe:  # a port that nothing listens on
        probe.bind(("127.0.0.1", 0))
        port = probe.getsockname()[1]
    table, out = _table(tmp_path, MEMBERS), tmp_path / "out.csv"
    address = f"tcp://127.0.0.1:{port}"
    command = ["simulate", SLEIGH, "--ensemble", str(table), f"--dask={address}"]
    with bounded(60):
        assert main([*command, "--dask-timeout", "1", "-o", str(out)]) == 2
    err = capsys.readouterr().err.splitlines()
    assert err[0].startswith(f"error: --dask {address}: no Dask scheduler answered within 1 s")
    assert len(err) == 2 and err[1].startswith("  hint: start one with `dask scheduler`")
    assert not out.exists()


@pytest.mark.parametrize(
    ("extra", "message"),
    [
        (["--dask"], "--dask runs an ensemble"),
        (["--chunk", "2"], "--chunk runs an ensemble"),
        (["--ensemble", "t.csv", "--plot", "p"], "--plot draws one run"),
        (["--ensemble", "t.csv", "--dask=tcp://h:1", "--workers", "2"], "--workers sizes"),
        (["--ensemble", "t.csv", "--workers", "2"], "not a serial run"),
        (["--ensemble", "t.csv", "--chunk", "0"], "--chunk must be at least 1"),
        (["--ensemble", "t.csv", "--dask", "--dask-timeout", "0"], "--dask-timeout must be > 0"),
    ],
)
def test_options_that_need_an_ensemble_or_a_local_cluster(
    extra: list[str], message: str, capsys: pytest.CaptureFixture[str]
) -> None:
    assert main(["simulate", SLEIGH, *extra]) == 2
    assert message in capsys.readouterr().err


def test_a_system_file_after_dask_is_not_taken_for_its_address(
    capsys: pytest.CaptureFixture[str],
) -> None:
    """`--dask FILE`: --dask's address is optional, so the parser would take the file for it
    and then ask for FILE; the error says what happened instead."""
    with pytest.raises(SystemExit) as stopped:  # argparse's own exit, after its message
        main(["simulate", "--ensemble", "t.csv", "--dask", SLEIGH])
    assert stopped.value.code == 2
    err = capsys.readouterr().err
    assert f"'{SLEIGH}' is a system file, not a scheduler address" in err
    assert "required" not in err


def test_without_dask_or_pyarrow_the_serial_ensemble_runs_and_says_what_to_install(
    monkeypatch: pytest.MonkeyPatch, tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    monkeypatch.setitem(sys.modules, "distributed", None)  # import distributed fails
    with pytest.raises(SpecError, match="not installed") as caught:
        cluster.distributed_module()
    assert "eomgen[dask]" in caught.value.hint
    table, out = _table(tmp_path, MEMBERS), tmp_path / "out.csv"
    assert main(["simulate", SLEIGH, "--ensemble", str(table), "-o", str(out)]) == 0
    assert main(["simulate", SLEIGH, "--ensemble", str(table), "--dask", "-o", str(out)]) == 2
    assert "install 'eomgen[dask]'" in capsys.readouterr().err
    monkeypatch.setitem(sys.modules, "pyarrow", None)
    parquet = tmp_path / "out.parquet"
    assert main(["simulate", SLEIGH, "--ensemble", str(table), "-o", str(parquet)]) == 2
    assert "install 'eomgen[parquet]'" in capsys.readouterr().err and not parquet.exists()


def test_chunks_of_states_through_the_batched_entry(client: Any, tmp_path: Path) -> None:
    """The compiled library and the NumPy module of the 4-link pendulum, on the cluster in
    chunks: the same bytes as one batch call here."""
    eqs = eomgen.load(PENDULUM, {"N": 4}).derive()
    compiled = eomgen.compile(eqs)
    module = eomgen.load_module(
        next(p for p in eomgen.generate(eqs, "numpy", tmp_path) if p.suffix == ".py")
    )
    states = np.random.default_rng(12).normal(size=(2001, compiled.shape.nx))
    times = np.linspace(0.0, 1.0, len(states))
    expected = compiled.rhs_batch(times, states)
    for code in (compiled, module):
        here = evaluate_states(code, "rhs", times, states)
        spread = evaluate_states(code, "rhs", times, states, client=client, chunk=300)
        assert here.tobytes() == spread.tobytes()
        assert np.allclose(here, expected, rtol=1e-12, atol=1e-12)
    assert np.array_equal(
        evaluate_states(compiled, "outputs", 0.5, states, client=client),
        compiled.outputs_batch(0.5, states),
    )
    with pytest.raises(ValueError, match="function must be one of"):
        evaluate_states(compiled, "energy", 0.0, states)


DISC = str(REPO / "systems" / "rolling_disc.yaml")
DISC_AT = {"phi": "pi/2", "z": "-R", "theta_dot": "theta0_dot"}


def test_sweep_members_are_the_steps_of_a_sweep_and_the_cluster_gives_their_bytes(
    client: Any, tmp_path: Path
) -> None:
    """Each member of `sweep --ensemble` has the eigenvalues of the Sweeper at its values; the
    straight-running disc loses its instability between θ̇₀ = 10 and 15 rad/s."""
    from eomgen.ensemble.sweeps import sweep_csv_text, sweep_ensemble, sweep_npz_bytes
    from eomgen.linear.point import base_form
    from eomgen.linear.sweep import Sweeper

    disc = eomgen.load(DISC)
    table = _table(tmp_path, "theta0_dot,g\n5,9.81\n10,9.81\n15,9.81\n8,3.0\n")
    serial = sweep_ensemble(disc, table, DISC_AT)
    spread = sweep_ensemble(disc, table, DISC_AT, client=client, chunk=1)
    assert sweep_csv_text(spread) == sweep_csv_text(serial)
    assert sweep_npz_bytes(spread) == sweep_npz_bytes(serial)
    eqs = disc.derive(base_form(disc))
    for (speed, g), result in zip(serial.values, serial.results):
        alone = Sweeper(disc, eqs, "theta0_dot", DISC_AT, {"g": g}).eigenvalues(speed)[0]
        assert np.array_equal(result.eigenvalues, alone)
    assert [r.stability for r in serial.results] == ["unstable", "unstable", "marginal", "marginal"]
    assert abs(np.max(serial.results[0].eigenvalues.real) - 15.9349) < 1e-4  # as `sweep` prints


def test_sweep_cli_with_an_ensemble(
    client: Any, tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    table = _table(tmp_path, "theta0_dot\n5\n20\n")
    at = [arg for name, value in DISC_AT.items() for arg in ("--at", f"{name}={value}")]
    command = ["sweep", DISC, *at, "--ensemble", str(table)]
    for suffix in ("csv", "npz", "parquet"):
        serial, spread = tmp_path / f"serial.{suffix}", tmp_path / f"dask.{suffix}"
        assert main([*command, "-o", str(serial)]) == 0
        assert main([*command, f"--dask={client.scheduler.address}", "-o", str(spread)]) == 0
        assert serial.read_bytes() == spread.read_bytes()
    serial = tmp_path / "serial.csv"
    header = serial.read_text(encoding="utf-8").splitlines()[1].split(",")
    assert header[:6] == ["member", "theta0_dot", "unstable", "max_re", "tolerance", "re_1"]
    capsys.readouterr()
    assert main(["sweep", DISC, *at]) == 2
    assert "required: --param, --from, --to" in capsys.readouterr().err
    assert main(["sweep", DISC, *at, "--ensemble", str(table), "--param", "m"]) == 2
    assert "--ensemble replaces --param" in capsys.readouterr().err
    two = _table(tmp_path, "theta0_dot,w\n5,1\n", "two.csv")
    assert main(["sweep", DISC, *at, "--at", "psi=w", "--ensemble", str(two)]) == 2
    assert f"{two}:1:12: error: columns theta0_dot, w are not parameters" in capsys.readouterr().err


def test_the_members_of_a_chunk_that_keeps_failing_are_reported_by_line(
    sleigh: eomgen.System, client: Any, tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    from eomgen.ensemble import runs

    real = runs._simulate_chunk

    def lost(members: Any, job: Any) -> Any:  # the worker of member 2's chunk always dies
        if any(m.number == 2 for m in members):
            raise ConnectionError("worker lost")
        return real(members, job)

    monkeypatch.setattr(runs, "_simulate_chunk", lost)
    table = _table(tmp_path, MEMBERS, "t.csv")
    result = simulate_ensemble(sleigh, choose_run(sleigh, None), table, client=client, chunk=1)
    assert result.members == (1, 3, 4)
    (failure,) = result.failures
    assert str(failure).startswith(f"{table}:3:1: error: member 2: its chunk (members 2-2)")
    assert "ConnectionError: worker lost" in failure.message


def test_a_local_cluster_of_processes_gives_the_serial_bytes(tmp_path: Path) -> None:
    """`--dask` alone: worker processes that each derive and compile the sleigh themselves."""
    table = _table(tmp_path, MEMBERS)
    serial, spread = tmp_path / "serial.npz", tmp_path / "dask.npz"
    assert main(["simulate", SLEIGH, "--ensemble", str(table), "-o", str(serial)]) == 0
    with bounded(300):
        command = ["simulate", SLEIGH, "--ensemble", str(table), "--dask", "--workers", "2"]
        assert main([*command, "--chunk", "1", "-o", str(spread)]) == 0
    assert serial.read_bytes() == spread.read_bytes()


def test_a_mapping_of_columns_is_the_same_ensemble_as_its_csv(
    sleigh: eomgen.System, tmp_path: Path
) -> None:
    run = choose_run(sleigh, None)
    rows = [line.split(",") for line in MEMBERS.splitlines()[1:]]
    columns = {name: [float(row[j]) for row in rows] for j, name in enumerate(("u0", "m", "psi"))}
    from_csv = simulate_ensemble(sleigh, run, _table(tmp_path, MEMBERS))
    from_mapping = simulate_ensemble(sleigh, run, columns)
    assert np.array_equal(from_mapping.data(), from_csv.data())
    with pytest.raises(SpecError, match="'x' in column 'm' is not a number") as caught:
        simulate_ensemble(sleigh, run, {"u0": [1.0, 1.5], "m": [1.0, "x"]})
    assert str(caught.value.location) == "<mapping>:2:2"
    with pytest.raises(SpecError, match="all of the same length"):
        simulate_ensemble(sleigh, run, {"u0": [1.0, 1.5], "m": [1.0]})
