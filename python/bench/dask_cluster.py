"""Local vs `fmfray.distributed` on a two-worker LocalCluster (README, "On a cluster").

    python python/bench/dask_cluster.py       # after `pip install ./python "dask[distributed]"`

Prints the wall times of a ray-cast sweep and a TPMC run in process and on the cluster (by
attitude, and by attitude × particle batches), and whether each distributed result equals the
local one byte for byte. On one machine the cluster adds its task overhead and buys nothing;
its point is many machines.
"""

import pathlib
import time

import fmfray
import fmfray.distributed as fd
from distributed import Client, LocalCluster

MESH = str(pathlib.Path(__file__).resolve().parents[2] / "meshes" / "box_wing.obj")
SWEEP = dict(alpha="-90:90:2", beta="-30:30:10", shadow="raycast", backend="cpu")
TPMC = dict(alpha=[0, 20], beta=[0, 45], particles=400_000, seed=1, backend="cpu")


def timed(f):
    t0 = time.perf_counter()
    r = f()
    return time.perf_counter() - t0, r


if __name__ == "__main__":
    ts, sweep = timed(lambda: fmfray.sweep(MESH, **SWEEP))
    tt, tpmc = timed(lambda: fmfray.tpmc(MESH, **TPMC))
    print(f"in process: sweep of {len(sweep)} attitudes {ts:.2f} s; tpmc {len(tpmc)} attitudes × 400k {tt:.2f} s")
    t0 = time.perf_counter()
    with LocalCluster(n_workers=2, threads_per_worker=1, dashboard_address=":0") as cluster, \
            Client(cluster) as client:
        print(f"LocalCluster(n_workers=2, threads_per_worker=1) up in {time.perf_counter() - t0:.2f} s")
        for run in (1, 2):
            ds, a = timed(lambda: fd.sweep(client, MESH, **SWEEP))
            dt, b = timed(lambda: fd.tpmc(client, MESH, **TPMC))
            dp, c = timed(lambda: fd.tpmc(client, MESH, particle_parts=8, **TPMC))
            print(f"run {run}: sweep {ds:.2f} s (identical: {a.to_csv() == sweep.to_csv()}); "
                  f"tpmc by attitude {dt:.2f} s (identical: {b.to_csv() == tpmc.to_csv()}); "
                  f"tpmc by attitude × 8 batch ranges {dp:.2f} s (identical: {c.to_csv() == tpmc.to_csv()})")
