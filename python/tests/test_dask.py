"""The sweep on a Dask LocalCluster (two worker processes) gives the local sweep's table."""

import sys
from pathlib import Path

import numpy as np
import pytest

import flextraj
from conftest import SCENARIOS

distributed = pytest.importorskip("distributed")
sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "examples"))
import dask_sweep  # noqa: E402


def test_dask_local_cluster_equals_local_sweep():
    sc = flextraj.Scenario.load(SCENARIOS / "case1_free.toml")
    sweep = flextraj.Sweep(
        sc,
        {
            "sample": "random",
            "points": 6,
            "seed": 11,
            "field": [
                {"path": "payload.body.cylinder.mass", "from": 300.0, "to": 5000.0},
                {"path": "base.mount.xyz[0]", "from": 0.2, "to": 1.4},
            ],
        },
    )
    local = sweep.run()
    with distributed.LocalCluster(
        n_workers=2, threads_per_worker=1, processes=True, dashboard_address=None
    ) as cluster, distributed.Client(cluster) as client:
        remote = dask_sweep.run_on_dask(sweep, client, chunk=2)
        workers = client.run(lambda: __import__("os").getpid())
    assert len(workers) == 2 and len(set(workers.values())) == 2
    assert list(remote) == list(local)
    for k in local:
        if k != "wall_time_s":
            np.testing.assert_array_equal(remote[k], local[k], err_msg=k)
    assert set(local["status"]) <= {"converged", "budget_exhausted"}
