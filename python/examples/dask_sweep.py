"""A flextraj sweep spread over a Dask cluster.

The sweep is split into chunks of point ids; each task runs its chunk with
`Sweep.run_points` in a worker process (the computation releases the GIL, so threaded workers
run in parallel too) and returns the rows; `flextraj.table` puts them back in point order. The
result is the table of `Sweep.run()` on one machine, wall times aside.

    python examples/dask_sweep.py                       # a LocalCluster of 2 worker processes
    python examples/dask_sweep.py tcp://scheduler:8786  # an existing Dask cluster

On a real cluster every worker needs the flextraj package installed (the same wheel) and, for
a sweep file whose scenario names a model file, that file at the same path; the built-in
scenarios and those read from TOML files travel with the sweep, which pickles as its
scenario's text and its spec.
"""

import sys
from pathlib import Path

import flextraj

ROOT = Path(__file__).resolve().parents[2]


def chunks(n, size):
    return [list(range(i, min(i + size, n))) for i in range(0, n, size)]


def run_on_dask(sweep, client, chunk=4):
    """Runs every point of `sweep` on the Dask `client`; returns the table in point order."""
    futures = client.map(sweep.run_points, chunks(len(sweep), chunk), pure=False)
    rows = [row for part in client.gather(futures) for row in part]
    return flextraj.table(rows, sweep.header)


def main():
    from dask.distributed import Client, LocalCluster

    sc = flextraj.Scenario.load(ROOT / "scenarios" / "case1_free.toml")
    sweep = flextraj.Sweep(
        sc,
        {"field": [{"path": "payload.body.cylinder.mass", "from": 200.0, "to": 6000.0, "steps": 16}]},
    )
    if len(sys.argv) > 1:
        client = Client(sys.argv[1])
    else:
        client = Client(LocalCluster(n_workers=2, threads_per_worker=1, processes=True))
    with client:
        table = run_on_dask(sweep, client)
    for m, t, b in zip(table["payload.body.cylinder.mass"], table["T_f"], table["binding"]):
        print(f"payload {m:7.1f} kg: T_f = {t:.4f} s, binding {b}")


if __name__ == "__main__":
    main()
