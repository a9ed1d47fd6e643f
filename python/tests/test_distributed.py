"""`fmfray.distributed` on a real two-worker cluster: the distributed result equals the
single-process one bit for bit, and a worker killed mid-run changes nothing."""

import os
import pathlib
import signal
import threading
import time

import pytest

import fmfray

distributed = pytest.importorskip("distributed")
import fmfray.distributed as fd  # noqa: E402

ROOT = pathlib.Path(__file__).resolve().parents[2]
MESHES = ROOT / "meshes"
os.environ.setdefault("NODEVICE_SELECT", "1")


@pytest.fixture(scope="module")
def client():
    with distributed.LocalCluster(n_workers=2, threads_per_worker=1, dashboard_address=":0",
                                  processes=True) as cluster, distributed.Client(cluster) as c:
        yield c


def test_distributed_sweep_equals_the_local_one_bit_for_bit(client):
    path = str(MESHES / "box_wing.obj")
    kw = dict(alpha="-20:20:5", beta=[0, 30], backend="cpu", shadow="raycast", model="cll",
              alpha_n=0.5, sigma_t=0.8)
    local = fmfray.sweep(path, **kw)
    for mesh, parts in [(path, None), (fmfray.Mesh.load(path), 5), (path, 18)]:
        r = fd.sweep(client, mesh, parts=parts, **kw)
        assert r.to_csv() == local.to_csv()
        assert r.to_json() == local.to_json()
    # Both workers loaded the file once each and kept it.
    loaded = client.run(lambda: len(fd._MESHES))
    assert sorted(loaded.values()) == [1, 1], loaded
    with pytest.raises(fmfray.Error, match="invalid model = nope"):
        fd.sweep(client, path, alpha=0, model="nope")
    # A missing mesh is refused on the client, before any task.
    with pytest.raises(fmfray.Error, match="no such file"):
        fd.sweep(client, str(MESHES / "missing.obj"), alpha=0)


def test_distributed_tpmc_equals_the_local_one_bit_for_bit(client):
    path = str(MESHES / "box_wing.obj")
    kw = dict(alpha=[0, 20, 40], beta=[0, 45], particles=20000, batches=8, seed=5, backend="cpu",
              model="maxwell", accommodation=0.9)
    local = fmfray.tpmc(path, **kw)
    m = fmfray.Mesh.load(path)
    runs = [
        fd.tpmc(client, path, **kw),                           # attitudes over tasks
        fd.tpmc(client, m, parts=1, particle_parts=4, **kw),  # particles over tasks
        fd.tpmc(client, m, parts=4, particle_parts=3, **kw),  # both
    ]
    for r in runs:
        assert r.to_csv() == local.to_csv()
        assert r.panel_method.keys() == local.panel_method.keys()
        for k, v in local.panel_method.items():
            assert (r.panel_method[k] == v).all(), k
    with pytest.raises(fmfray.Error, match='backend="cpu"'):
        fd.tpmc(client, path, alpha=0, particle_parts=2, particles=1000)
    with pytest.raises(fmfray.Error, match="particle_parts"):
        fd.tpmc(client, path, alpha=0, particle_parts=9, batches=8, backend="cpu")


def test_a_worker_killed_mid_run_is_retried_and_the_result_is_unchanged():
    path = str(MESHES / "icosphere_4.obj")
    kw = dict(alpha="-90:90:5", beta="0:40:10", shadow="raycast", backend="cpu")
    local = fmfray.sweep(path, **kw)
    with distributed.LocalCluster(n_workers=2, threads_per_worker=1, dashboard_address=":0") as cluster, \
            distributed.Client(cluster) as c:
        pids = c.run(os.getpid)
        out = {}

        def run():
            out["r"] = fd.sweep(c, path, parts=20, **kw)

        th = threading.Thread(target=run)
        th.start()
        # Kill a worker once it is working on a part (and some parts are done).
        victim = None
        deadline = time.time() + 60
        while victim is None and time.time() < deadline:
            busy = [w for w, tasks in c.processing().items() if tasks]
            if busy:
                victim = busy[0]
            time.sleep(0.05)
        assert victim is not None, "no task started"
        os.kill(pids[victim], signal.SIGKILL)
        th.join(timeout=300)
        assert not th.is_alive()
        assert out["r"].to_csv() == local.to_csv()
        # The worker really died (its nanny started a new process).
        assert os.getpid() not in c.run(os.getpid).values()
        assert pids[victim] not in c.run(os.getpid).values()
