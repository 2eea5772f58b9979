"""Regime maps on Dask: a LocalCluster of 2 worker processes gives the local map to the bit,
survives a worker killed mid-run (Dask reruns its tasks), keeps diverging points in the
status column, and drives `wormgear map --scheduler`."""

import os
import signal
import subprocess
import sys
from pathlib import Path

import pytest

import wormgear

distributed = pytest.importorskip("distributed")

ROOT = Path(__file__).resolve().parents[2]
CLI = ROOT / "target" / "release" / "wormgear"

# 8 columns of the seed's map: long enough (a few seconds) to kill a worker mid-run.
ARGS = dict(param="mesh_damping_ratio", values=wormgear.grid(0.04, 0.12, 8), omega=wormgear.grid(1.0, 1.8, 40))


@pytest.fixture(scope="module")
def cluster():
    with distributed.LocalCluster(
        n_workers=2, threads_per_worker=1, processes=True, dashboard_address=None, silence_logs=40
    ) as c:
        yield c


@pytest.fixture()
def client(cluster):
    with distributed.Client(cluster) as c:
        c.wait_for_workers(2, timeout=600)
        yield c


@pytest.fixture(scope="module")
def local_map():
    return wormgear.regime_map(wormgear.Params.preset("seed"), ARGS["param"], ARGS["values"], ARGS["omega"])


def test_the_map_on_dask_is_the_local_map_bit_for_bit(client, local_map, tmp_path):
    seen = []
    in_flight = []

    def arrived(j, column):
        # Streamed: the first column arrives while others still run on the workers.
        if not seen:
            in_flight.append(sum(len(keys) for keys in client.processing().values()))
        seen.append(j)

    m = wormgear.regime_map(
        wormgear.Params.preset("seed"),
        ARGS["param"],
        ARGS["values"],
        ARGS["omega"],
        client=client,
        on_column=arrived,
        out=tmp_path,
    )
    assert in_flight and in_flight[0] > 0, in_flight
    assert m.complete and m.csv() == local_map.csv()
    assert m.columns == local_map.columns
    # Results streamed back one column at a time, each once.
    assert sorted(seen) == list(range(8))
    assert m.executor.startswith("dask tcp://")
    assert (tmp_path / "map.png").stat().st_size > 10_000


def test_a_worker_killed_mid_run_still_gives_the_complete_identical_map(client):
    # Its own grid, so that no finished column of another test is reused from the cluster.
    args = (wormgear.Params.preset("seed"), ARGS["param"], ARGS["values"], wormgear.grid(1.0, 1.8, 41))
    reference = wormgear.regime_map(*args)
    pids_before = client.run(os.getpid)
    killed = {}

    def kill_a_busy_worker(index, column):
        if killed:
            return
        # A worker that is running a column right now (none may be, between two tasks:
        # then the next finished column tries again).
        busy = [w for w, keys in client.processing().items() if keys]
        if busy:
            killed["pid"] = pids_before[busy[0]]
            os.kill(killed["pid"], signal.SIGKILL)

    m = wormgear.regime_map(*args, client=client, on_column=kill_a_busy_worker)
    assert killed, "no column was in flight to kill"
    assert m.complete and m.cells_failed == reference.cells_failed
    assert m.csv() == reference.csv()
    # The nanny started a new worker process in place of the killed one.
    client.wait_for_workers(2, timeout=600)
    pids_after = set(client.run(os.getpid).values())
    assert killed["pid"] not in pids_after


def test_diverging_points_are_reported_in_the_status_column_not_lost(client):
    p = wormgear.Params(mesh_damping_ratio=0.01)
    args = (p, "mesh_stiffness_fluctuation", [0.1, 0.95], wormgear.grid(0.5, 2.5, 6))
    local = wormgear.regime_map(*args)
    m = wormgear.regime_map(*args, client=client, as_frame=False)
    assert m.complete and m.csv() == local.csv()
    failed = [s for s in m.table["status"] if s != "ok"]
    assert failed and set(failed) == {"failed: diverged"}
    assert len(m.table["status"]) == 2 * 6 * 2


def test_the_cli_runs_its_map_on_the_scheduler(cluster, tmp_path):
    common = ["map", "--preset", "seed", "--omega", "1.0:1.8:20", "--param", "mesh_damping_ratio=0.04:0.12:3"]
    local = subprocess.run([str(CLI), *common, "--out", str(tmp_path / "local")], capture_output=True, text=True)
    assert local.returncode == 0, local.stderr
    r = subprocess.run(
        [str(CLI), *common, "--out", str(tmp_path / "dask"), "--scheduler", cluster.scheduler_address, "--python", sys.executable],
        capture_output=True,
        text=True,
    )
    assert r.returncode == 0, r.stderr
    assert "dask" in r.stderr and "dashboard" in r.stderr
    for name in ("map.csv", "map.png", "map.svg"):
        assert (tmp_path / "dask" / name).read_bytes() == (tmp_path / "local" / name).read_bytes(), name
    run = (tmp_path / "dask" / "run.toml").read_text()
    assert 'status = "complete"' in run and f'executor = "dask {cluster.scheduler_address}"' in run


def test_an_unreachable_scheduler_is_a_clear_error_and_writes_no_map(tmp_path):
    r = subprocess.run(
        [str(CLI), "map", "--omega", "1:1.5:5", "--param", "mesh_damping_ratio=0.05:0.1:3", "--out", str(tmp_path),
         "--scheduler", "tcp://127.0.0.1:9", "--python", sys.executable],
        capture_output=True,
        text=True,
        env={**os.environ, "WORMGEAR_DASK_TIMEOUT": "3s"},
    )
    assert r.returncode != 0
    assert "cannot reach the Dask scheduler" in r.stderr, r.stderr
    assert not (tmp_path / "map.csv").exists()


def test_the_cli_driver_streams_the_columns_asked_for_as_their_exact_bytes(cluster, tmp_path):
    spec = wormgear.MapSpec(wormgear.Params.preset("seed"), "mesh_damping_ratio", [0.05, 0.08, 0.11],
                            wormgear.grid(1.2, 1.6, 8))
    f = tmp_path / "spec.toml"
    f.write_text(spec.to_toml())
    r = subprocess.run(
        [sys.executable, "-m", "wormgear.dask_columns", "--scheduler", cluster.scheduler_address,
         "--spec", str(f), "--columns", "2,0"],
        capture_output=True, text=True,
    )
    assert r.returncode == 0, r.stderr
    lines = dict(line.split(" ", 2)[1:] for line in r.stdout.splitlines() if line.startswith("WGCOL "))
    assert sorted(lines) == ["0", "2"]
    for j, hexed in lines.items():
        assert bytes.fromhex(hexed) == wormgear._native.run_column(spec.to_toml(), int(j))
