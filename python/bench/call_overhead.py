"""What a Python call costs beyond its work (docs/guide.md, "Python"):

    python python/bench/call_overhead.py      # after `pip install ./python`

Times a one-attitude sweep of the shipped unit cube (12 triangles: the work itself is
microseconds) with `backend="cpu"` and with the default `auto`, the mean of 200 calls after one
warm-up call, and counts the lines the calls wrote to stderr (there should be none: no Vulkan
loader messages, no warnings).
"""

import os
import pathlib
import sys
import tempfile
import time

import fmfray

MESH = fmfray.Mesh.load(pathlib.Path(__file__).resolve().parents[2] / "meshes" / "cube.obj")
CALLS = 200

with tempfile.TemporaryFile(mode="w+") as err:
    saved = os.dup(2)
    os.dup2(err.fileno(), 2)
    try:
        times = {}
        for backend in ("cpu", "auto"):
            fmfray.sweep(MESH, alpha=0, backend=backend)
            t = time.perf_counter()
            for _ in range(CALLS):
                fmfray.sweep(MESH, alpha=0, backend=backend)
            times[backend] = (time.perf_counter() - t) / CALLS
    finally:
        os.dup2(saved, 2)
    err.seek(0)
    stderr_lines = len(err.read().splitlines())

for backend, t in times.items():
    print(f"sweep(cube, 1 attitude, backend={backend!r}): {t * 1e3:.3f} ms per call")
print(f"stderr lines over {2 * (CALLS + 1)} calls: {stderr_lines}")
sys.exit(0)
