"""Sweeps through a real Dask cluster: a scheduler and two workers on loopback.

The fixture starts ``dask scheduler`` and two ``dask worker`` processes on
127.0.0.1, waits (with a timeout) until both workers are registered, and
terminates every process it started, by its pid, at the end of the module.
"""

from __future__ import annotations

import os
import signal
import socket
import subprocess
import sys
import textwrap
import time

import numpy as np
import pytest
import xarray as xr

from granmix import Model
from granmix.sweep import load_sweep, parts_directory, run_points, run_sweep
from granmix.sweep import runner
from shared import HARD_SPHERE_TOML, PAPER_TOML

BASE = PAPER_TOML + """\
[simulation]
n_particles = 400
t_equilibrate = 500.0
t_run = 4000.0
replicas = 2
moments_order = 8
"""

STARTUP_TIMEOUT_S = 90


def _free_port() -> int:
    with socket.socket() as sock:
        sock.bind(("127.0.0.1", 0))
        return sock.getsockname()[1]


def _stop(process: subprocess.Popen) -> None:
    if process.poll() is None:
        process.terminate()
        try:
            process.wait(timeout=15)
        except subprocess.TimeoutExpired:
            process.kill()
            process.wait(timeout=15)


@pytest.fixture(scope="module")
def scheduler_address(tmp_path_factory):
    """``tcp://127.0.0.1:PORT`` of a scheduler with two single-threaded workers."""
    from distributed import Client

    logs = tmp_path_factory.mktemp("dask")
    port = _free_port()
    address = f"tcp://127.0.0.1:{port}"
    env = {**os.environ, "NUMBA_NUM_THREADS": "1", "OMP_NUM_THREADS": "1"}
    started: list[subprocess.Popen] = []
    try:
        started.append(subprocess.Popen(
            [sys.executable, "-m", "dask", "scheduler", "--host", "127.0.0.1", "--port", str(port),
             "--no-dashboard"],
            stdout=open(logs / "scheduler.log", "w"), stderr=subprocess.STDOUT, env=env,
        ))
        for k in range(2):
            started.append(subprocess.Popen(
                [sys.executable, "-m", "dask", "worker", address, "--host", "127.0.0.1",
                 "--nthreads", "1", "--no-nanny", "--no-dashboard", "--name", f"granmix-test-{k}",
                 "--death-timeout", "60"],
                stdout=open(logs / f"worker{k}.log", "w"), stderr=subprocess.STDOUT, env=env,
            ))
        client = Client(address, timeout=f"{STARTUP_TIMEOUT_S}s")
        try:
            client.wait_for_workers(2, timeout=STARTUP_TIMEOUT_S)
        finally:
            client.close()
        yield address
    finally:
        for process in reversed(started):
            _stop(process)


def _sweep_file(tmp_path, sweep: str):
    path = tmp_path / "sweep.toml"
    path.write_text(BASE + "[sweep]\n" + textwrap.dedent(sweep))
    return path


def _numbers(dataset: xr.Dataset) -> xr.Dataset:
    return dataset.drop_vars(["wall_time", "cpu_time"]).drop_attrs()


@pytest.mark.integration
def test_simulation_sweep_on_two_workers_equals_the_serial_sweep(tmp_path, scheduler_address):
    path = _sweep_file(tmp_path, """
        zeta = [0.5, 2.0]
        r = [0.5, 0.9]
        simulate = true
        seed = 2002
    """)
    spec = load_sweep(path)
    out = tmp_path / "cluster.nc"
    lines = []
    on_cluster = run_sweep(spec, output=out, scheduler=scheduler_address, progress=False,
                           echo=lines.append, keep_parts=True)
    assert any(scheduler_address in line and "dashboard" in line for line in lines)
    records = list(
        __import__("granmix.sweep.store", fromlist=["PartStore"])
        .PartStore(parts_directory(out), spec.digest()).open().load().values()
    )
    workers = {r["worker"] for r in records}
    assert len(records) == 4 and all(w.startswith("tcp://127.0.0.1:") for w in workers)
    assert len(workers) == 2, workers  # both workers took points
    serial = run_sweep(spec, serial=True, progress=False, echo=None)
    assert (on_cluster.status == "ok").all()
    xr.testing.assert_identical(_numbers(on_cluster), _numbers(serial))
    assert np.isfinite(on_cluster.sim_temperature_ratio).all()


@pytest.mark.integration
def test_hard_sphere_sweep_on_two_workers_equals_the_serial_sweep(tmp_path, scheduler_address):
    path = tmp_path / "spheres.toml"
    path.write_text(HARD_SPHERE_TOML + textwrap.dedent("""\
        [simulation]
        n_particles = 60
        t_equilibrate = 1
        t_run = 4
        batches = 2
        [sweep]
        r = [0.6, 0.7, 0.8, 0.9]
        simulate = true
        seed = 7
    """))
    spec = load_sweep(path)
    on_cluster = run_sweep(spec, scheduler=scheduler_address, progress=False, echo=None)
    serial = run_sweep(spec, serial=True, progress=False, echo=None)
    assert (on_cluster.status == "ok").all()
    # the same seed gives the same numbers whatever the workers
    xr.testing.assert_identical(_numbers(on_cluster), _numbers(serial))
    assert np.isfinite(on_cluster.sim_acceptance_rate).all()


@pytest.mark.integration
def test_theory_sweep_in_chunks_on_the_cluster(tmp_path, scheduler_address, monkeypatch):
    path = _sweep_file(tmp_path, """
        zeta = {logspace = [-1, 1, 50]}
        r = {linspace = [0.1, 1, 20]}
    """)
    spec = load_sweep(path)
    submitted = []
    real = runner.execute.run_tasks

    def spy(tasks, on_done, **kwargs):
        submitted.append((len(tasks), kwargs.get("client") is not None))
        return real(tasks, on_done, **kwargs)

    monkeypatch.setattr(runner.execute, "run_tasks", spy)
    start = time.perf_counter()
    dataset = run_sweep(spec, scheduler=scheduler_address, progress=False, echo=None)
    elapsed = time.perf_counter() - start
    assert elapsed < 60
    n_tasks, on_cluster = submitted[-1]
    assert on_cluster and 2 <= n_tasks <= 100, submitted  # chunked, not 1000 tasks
    serial = run_sweep(spec, serial=True, progress=False, echo=None)
    xr.testing.assert_identical(_numbers(dataset), _numbers(serial))


def test_run_points_through_the_cluster(scheduler_address):
    models = [
        Model.binary(m1=1.0, m2=m2, p=0.5, r=0.5, friction=0.005, bath_temperature=1.0, tau_c=25.0)
        for m2 in (0.5, 2.0)
    ]
    settings = {"n_particles": 300, "t_equilibrate": 300.0, "t_run": 6000.0, "moments_order": 8}
    points = [{"model": m, "simulation": settings, "seed": 40 + k, "label": k} for k, m in enumerate(models)]
    remote = run_points(points, scheduler=scheduler_address, progress=False, echo=None)
    local = run_points(points, serial=True, progress=False)
    assert [r["status"] for r in remote] == ["ok", "ok"]
    assert all(r["worker"].startswith("tcp://127.0.0.1:") for r in remote)
    for a, b in zip(remote, local):
        xr.testing.assert_identical(a["dataset"].drop_attrs(), b["dataset"].drop_attrs())
        assert a["theory"] == b["theory"]


@pytest.mark.integration
def test_sigterm_halfway_then_rerun_computes_only_the_missing_points(tmp_path):
    """A real ``granmix sweep`` process, SIGTERMed once some parts exist, then rerun."""
    # points of ~0.3 s each, so that the signal lands halfway
    path = tmp_path / "sweep.toml"
    path.write_text(BASE.replace("n_particles = 400", "n_particles = 2000").replace(
        "t_run = 4000.0", "t_run = 20000.0") + textwrap.dedent("""
        [sweep]
        zeta = [0.5, 1.0, 2.0]
        r = [0.3, 0.6, 0.9]
        simulate = true
        seed = 3
    """))
    out = tmp_path / "sweep.nc"
    parts = parts_directory(out)
    command = [sys.executable, "-m", "granmix", "sweep", str(path), "--out", str(out), "--serial",
               "--quiet"]
    process = subprocess.Popen(command, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    try:
        deadline = time.monotonic() + 120
        while time.monotonic() < deadline and process.poll() is None:
            if len(list(parts.glob("part-*.json"))) >= 2:
                break
            time.sleep(0.05)
        assert process.poll() is None, "the sweep finished before it could be interrupted"
        process.send_signal(signal.SIGTERM)
        _, err = process.communicate(timeout=60)
    finally:
        _stop(process)
    assert process.returncode == 128 + signal.SIGTERM, err  # 143: ended by SIGTERM
    assert "rerun the same command" in err
    assert not out.exists()
    stored = len(list(parts.glob("part-*.json")))
    assert 2 <= stored < 9
    assert not list(parts.glob(".*.tmp"))  # no half-written part

    again = subprocess.run(command, capture_output=True, text=True, timeout=300)
    assert again.returncode == 0, again.stderr
    assert f"resuming: {stored} of 9 points" in again.stderr
    resumed = xr.load_dataset(out)
    reference = run_sweep(load_sweep(path), serial=True, progress=False, echo=None)
    xr.testing.assert_identical(_numbers(resumed), _numbers(reference))


def test_a_task_that_raises_on_a_worker_is_recorded_as_failed(scheduler_address):
    from distributed import Client

    from granmix.sweep import execute

    def task_function(task):  # pickled by value to the workers
        if task[0]["index"] == 1:
            raise ZeroDivisionError("division by zero on the worker")
        return [{"index": p["index"], "status": "ok"} for p in task]

    finished = []
    with Client(scheduler_address, timeout="30s") as client:
        execute.run_tasks([[{"index": 0}], [{"index": 1}, {"index": 2}]], finished.extend,
                          client=client, function=task_function)
    by_index = {r["index"]: r for r in finished}
    assert by_index[0]["status"] == "ok"
    assert by_index[1]["status"] == by_index[2]["status"] == "failed"
    assert by_index[1]["error"] == "task: ZeroDivisionError: division by zero on the worker"
