"""Sweeps and TPMC runs spread over a Dask cluster (`dask.distributed`).

`sweep(client, mesh, …)` and `tpmc(client, mesh, …)` take the arguments of `fmfray.sweep` and
`fmfray.tpmc` after the client, and return the same `fmfray.Result` — bit for bit, because
the work is split the way the command line's `--shard K/N` splits it and joined by the code of
`fmfray merge`:

* the attitude grid (β-major) is cut into `parts` contiguous parts, one task each; TPMC's
  random streams are keyed by (seed, attitude index in the whole grid, particle), so a part
  traces the particles the whole run would;
* TPMC can also split each attitude's particles: `particle_parts=P` cuts its `batches` into P
  ranges, each a task returning the batches' raw sums, joined in batch order by the engine's
  own reduction (CPU engine, `backend="cpu"`);
* the mesh travels once to each worker: a `fmfray.Mesh` is scattered (pickled as its checked
  arrays), a path is loaded once per worker process and kept for the next tasks (the file
  must be readable at that path on every worker, e.g. a shared filesystem).

Dask retries the tasks of a worker that dies; as every task is deterministic the result does
not change. `progress=True` shows Dask's progress bar (the dashboard shows the tasks too).
The same code runs on a `LocalCluster`, a multi-node cluster or Slurm through dask-jobqueue
(README, "Python": "On a cluster").
"""

from __future__ import annotations

import os
import uuid
from typing import Any

from . import _fmfray

#: Options that belong to loading the mesh (given with a path, not with a `Mesh`).
LOAD_OPTIONS = ("scale", "flip_normals", "lenient", "drop_degenerate", "drop_duplicates")

# Meshes loaded from paths in this (worker) process: key -> Mesh. A few are kept.
_MESHES: dict[tuple, _fmfray.Mesh] = {}
_KEEP = 4


def _worker_mesh(mesh: Any) -> _fmfray.Mesh:
    """A `Mesh` as is; `(path, load options)` loaded once per process and kept (keyed by the
    file's path, modification time and size, and the load options)."""
    if isinstance(mesh, _fmfray.Mesh):
        return mesh
    path, load = mesh
    st = os.stat(path)
    key = (path, st.st_mtime_ns, st.st_size, tuple(sorted(load.items())))
    m = _MESHES.get(key)
    if m is None:
        m = _fmfray.Mesh.load(path, **load)
        while len(_MESHES) >= _KEEP:
            _MESHES.pop(next(iter(_MESHES)))
        _MESHES[key] = m
    return m


def _mesh_for_tasks(client: Any, mesh: Any, options: dict[str, Any]) -> Any:
    """What the tasks get: a scattered `Mesh` (one copy per worker), or the absolute path and
    its load options (taken out of `options`)."""
    if isinstance(mesh, _fmfray.Mesh):
        # A key of its own (hash=False): a key shared with an earlier call could be released
        # by that call while this one uses it.
        return client.scatter(mesh, broadcast=True, hash=False)
    load = {k: options.pop(k) for k in LOAD_OPTIONS if k in options}
    path = os.path.abspath(os.fspath(mesh))
    # Checked here, before any task is submitted: a missing file would fail on every worker.
    if not os.path.isfile(path):
        raise _fmfray.Error(f"invalid mesh = {path}: no such file (a mesh file the workers can read, "
                            "or a fmfray.Mesh)")
    return (path, load)


def _parts(client: Any, parts: int | None, units: int) -> int:
    """The number of tasks: `parts`, or four per worker thread; at most `units`."""
    if parts is None:
        threads = sum(client.nthreads().values()) or 1
        parts = 4 * threads
    if parts < 1:
        raise _fmfray.Error(f"invalid parts = {parts}: at least 1")
    return min(parts, units)


def _key(name: str) -> str:
    return f"fmfray-{name}-{uuid.uuid4().hex[:12]}"


def _sweep_task(mesh, alpha, beta, shard, options):
    return _fmfray.sweep(_worker_mesh(mesh), alpha=alpha, beta=beta, shard=shard, **options).to_json()


def _tpmc_task(mesh, alpha, beta, shard, options):
    return _fmfray.tpmc(_worker_mesh(mesh), alpha=alpha, beta=beta, shard=shard, **options).to_json()


def _batches_task(mesh, first, end, alpha, beta, shard, options):
    extra = {"shard": shard} if shard is not None else {}
    return _fmfray._tpmc_batches(_worker_mesh(mesh), first, end, alpha=alpha, beta=beta, **extra, **options)


def _join_task(mesh, ranges, alpha, beta, options):
    return _fmfray._tpmc_join(_worker_mesh(mesh), ranges, alpha=alpha, beta=beta, **options)


def _run(client, futures, progress):
    if progress:
        from distributed import progress as bar

        bar(futures)
    return client.gather(futures)


def sweep(client: Any, mesh: Any, alpha: Any = None, beta: Any = None, *, parts: int | None = None,
          progress: bool = False, **options: Any) -> _fmfray.Result:
    """`fmfray.sweep` on the workers of `client` (a `distributed.Client`): the grid in `parts`
    tasks (default four per worker thread), joined as `fmfray merge` joins `--shard` parts.
    The same result as `fmfray.sweep(mesh, alpha, beta, **options)`, bit for bit."""
    options = dict(options)
    n_att, _ = _fmfray._plan("sweep", alpha, beta, **options)
    m = _mesh_for_tasks(client, mesh, options)
    n = _parts(client, parts, n_att)
    key = _key("sweep")
    futures = [
        client.submit(_sweep_task, m, alpha, beta, f"{k}/{n}", options, key=f"{key}-{k}")
        for k in range(1, n + 1)
    ]
    return _fmfray.merge(_run(client, futures, progress))


def tpmc(client: Any, mesh: Any, alpha: Any = None, beta: Any = None, *, parts: int | None = None,
         particle_parts: int = 1, progress: bool = False, **options: Any) -> _fmfray.Result:
    """`fmfray.tpmc` on the workers of `client`: the grid in `parts` tasks (default four per
    worker thread, at most one per attitude), and with `particle_parts=P` each part's batches
    in P ranges (P ≤ `batches`; needs `backend="cpu"`, whose random streams the batch sums
    come from). The same result as `fmfray.tpmc(mesh, alpha, beta, **options)`, bit for bit
    (its `seconds` aside)."""
    options = dict(options)
    n_att, batches = _fmfray._plan("tpmc", alpha, beta, **options)
    if particle_parts < 1 or particle_parts > batches:
        raise _fmfray.Error(
            f"invalid particle_parts = {particle_parts}: 1 to the run's batches ({batches}); raise batches to split further"
        )
    if particle_parts > 1 and options.get("backend") != "cpu":
        raise _fmfray.Error(
            "particle_parts > 1 joins the CPU engine's batch sums: give backend=\"cpu\" "
            "(the single-process run to compare with must use it too)"
        )
    m = _mesh_for_tasks(client, mesh, options)
    n = _parts(client, parts, n_att)
    key = _key("tpmc")
    if particle_parts == 1:
        futures = [
            client.submit(_tpmc_task, m, alpha, beta, f"{k}/{n}", options, key=f"{key}-{k}")
            for k in range(1, n + 1)
        ]
        return _fmfray.merge(_run(client, futures, progress))
    ranges = [(j * batches // particle_parts, (j + 1) * batches // particle_parts)
              for j in range(particle_parts)]
    shards = [None] if n == 1 else [f"{k}/{n}" for k in range(1, n + 1)]
    grid = [
        (first, end, [
            client.submit(_batches_task, m, first, end, alpha, beta, s, options,
                          key=f"{key}-{first}-{s or 'all'}")
            for s in shards
        ])
        for first, end in ranges
    ]
    if progress:
        from distributed import progress as bar

        bar([f for _, _, fs in grid for f in fs])
    # The join runs where the mesh is (a worker), on the sums the tasks left there.
    joined = client.submit(_join_task, m, grid, alpha, beta, options, key=f"{key}-join")
    return joined.result()
