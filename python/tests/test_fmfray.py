"""`import fmfray` against the command line on the same inputs (docs: README, "Python")."""

import os
import pathlib
import re
import subprocess
import threading
import time

import numpy as np
import pytest

import fmfray

ROOT = pathlib.Path(__file__).resolve().parents[2]
MESHES = ROOT / "meshes"
BIN = pathlib.Path(os.environ.get("FMFRAY_BIN", ROOT / "target" / "release" / "fmfray"))
os.environ.setdefault("NODEVICE_SELECT", "1")


def cli(*args, status=0):
    """The command line's stdout (the f64 CPU path, as the Python calls below); `status` the exit
    status it must end with (3: a perigee pass written but not accepted)."""
    if not BIN.exists():
        pytest.skip(f"{BIN} not built (cargo build --release)")
    out = subprocess.run([str(BIN), *args], capture_output=True, text=True, cwd=ROOT)
    assert out.returncode == status, out.stderr
    return out.stdout


@pytest.mark.parametrize(
    "mesh,opts,cli_opts",
    [
        ("cube.obj", {}, []),
        ("cubesat_3u_panels.obj", {"ref_point": (-0.05, 0, 0), "materials": {"panel": {"accommodation": 0.8}}},
         ["--ref-point=-0.05,0,0", "--material", "panel:accommodation=0.8"]),
        ("box_wing.obj", {"shadow": "panel", "model": "cll", "alpha_n": 0.5, "sigma_t": 0.8},
         ["--shadow", "panel", "--model", "cll", "--alpha-n", "0.5", "--sigma-t", "0.8"]),
        ("cubesat_3u_panels.obj", {"shadow": "raycast", "altitude_km": 300, "date": "2014-06-01"},
         ["--shadow", "raycast", "--altitude-km", "300", "--date", "2014-06-01"]),
    ],
)
def test_sweep_equals_the_command_line_bit_for_bit(mesh, opts, cli_opts):
    path = str(MESHES / mesh)
    alpha = [-10.0, 0.0, 0.1, 25.0]
    beta = np.array([0.0, 15.0])
    r = fmfray.sweep(path, alpha=alpha, beta=beta, backend="cpu", **opts)
    text = cli("sweep", path, "--alpha=-10,0,0.1,25", "--beta", "0,15", "--backend", "cpu", "-q", *cli_opts)
    assert r.to_csv() == text
    header = text.splitlines()[0].split(",")
    assert r.columns == header
    table = np.array([[float(x) for x in line.split(",")] for line in text.splitlines()[1:]])
    for k, name in enumerate(header):
        col = r[name]
        assert col.dtype == np.float64 and col.shape == (8,)
        assert np.array_equal(col, table[:, k]), name
    # The same through a loaded Mesh and through one rebuilt from its arrays.
    m = fmfray.Mesh.load(path)
    rebuilt = fmfray.Mesh.from_arrays(
        m.vertices, m.triangles, [m.material_names[0]] * len(m)
        if len(m.material_names) == 1 else None,
    )
    assert fmfray.sweep(m, alpha=alpha, beta=beta, backend="cpu", **opts).to_csv() == text
    if len(m.material_names) == 1:
        assert fmfray.sweep(rebuilt, alpha=alpha, beta=beta, backend="cpu", **opts).to_csv() == text


def test_mesh_arrays_and_report():
    m = fmfray.Mesh.load(MESHES / "box_wing.obj")
    v, t = m.vertices, m.triangles
    assert v.dtype == np.float64 and v.shape[1] == 3
    assert t.dtype == np.int64 and t.shape == (len(m), 3)
    assert m.material_names == ["bus", "array"]
    rep = m.report
    assert rep["triangles"] == len(m) and rep["closed"] is True
    assert fmfray.Mesh.load(MESHES / "cube.obj", scale=2.0).report["total_area_m2"] == pytest.approx(24.0, rel=1e-15)
    # Materials by name from arrays: the box-wing's own split.
    mats = ["bus"] * len(m)
    r = fmfray.sweep(fmfray.Mesh.from_arrays(v, t, mats), alpha=0, beta=0, backend="cpu")
    assert r["cd"].shape == (1,)
    assert r.inputs["grid"]["alpha_deg"] == [0.0]


def test_bad_inputs_raise_fmfray_error():
    cube = str(MESHES / "cube.obj")
    m = fmfray.Mesh.load(cube)
    cases = [
        (lambda: fmfray.sweep(cube, alpha=0, speed_ratio=-1), "invalid speed_ratio = -1"),
        (lambda: fmfray.sweep(cube, alpha=0, no_such_option=1), "sweep takes no keyword 'no_such_option'"),
        (lambda: fmfray.sweep(m, alpha=0, scale=2.0), "load option"),
        (lambda: fmfray.sweep(cube, alpha=[]), "angles"),
        (lambda: fmfray.sweep(cube, alpha=0, out="x.csv"), "out is not taken here"),
        # Typed values, each error naming its keyword and what it takes.
        (lambda: fmfray.sweep(cube, alpha=0, ref_point=(0.1, 0)), "invalid ref_point = (0.1, 0): three finite"),
        (lambda: fmfray.sweep(cube, alpha=0, t_inf="hot"), "invalid t_inf = 'hot': a number"),
        (lambda: fmfray.sweep(cube, alpha=0, t_wall=-5), "invalid t_wall = -5: a wall temperature > 0 K"),
        (lambda: fmfray.sweep(cube, alpha=0, materials={"solar": {"accommodation": 0.9}}),
         "invalid materials = solar: a material of the mesh: default"),
        (lambda: fmfray.sweep(cube, alpha=0, altitude_km=[]), "invalid altitude_km"),
        (lambda: fmfray.sweep(cube, alpha=0, date="2024-01-01"), "invalid date = 2024-01-01: `altitude_km` as well"),
        (lambda: fmfray.sweep(cube, alpha=0, shadow="rays"), "invalid shadow = rays"),
        (lambda: fmfray.sweep(cube, alpha=0, material=["default:accommodation=0.5"]), "materials="),
        (lambda: fmfray.sweep(cube, alpha=200), "invalid alpha = 200: angles within ±180°"),
        (lambda: fmfray.sweep(str(MESHES / "missing.obj"), alpha=0), "missing.obj"),
        (lambda: fmfray.Mesh.from_arrays(np.array([[0.0, 0, 0], [1, 0, 0], [np.nan, 1, 0]]), [[0, 1, 2]]),
         "non-finite"),
        (lambda: fmfray.Mesh.from_arrays(np.eye(3), [[0, 1, 3]]), "refers to vertex 3"),
        (lambda: fmfray.Mesh.from_arrays(np.eye(3)[:, :2], [[0, 1, 2]]), "shape"),
        (lambda: fmfray.Mesh.from_arrays(np.eye(3), [[0, 1, 2]], ["a", "b"]), "materials"),
        (lambda: fmfray.Mesh.load(cube, scale="mm"), "invalid scale = 'mm': a number"),
        (lambda: fmfray.Mesh.load(cube, colour=1), "Mesh.load takes no keyword 'colour'"),
        (lambda: fmfray.Mesh.load(cube, scale=0.0), "invalid scale = 0"),
    ]
    for call, needle in cases:
        with pytest.raises(fmfray.Error, match=re.escape(needle)):
            call()
    assert issubclass(fmfray.Error, ValueError)


def test_the_gil_is_released_during_a_sweep():
    ticks = [0]
    stop = threading.Event()

    def count():
        while not stop.is_set():
            ticks[0] += 1
            time.sleep(0.0005)

    th = threading.Thread(target=count)
    th.start()
    time.sleep(0.05)
    try:
        before = ticks[0]
        t0 = time.perf_counter()
        r = fmfray.sweep(str(MESHES / "icosphere_4.obj"), alpha="-90:90:10", beta="0:20:10",
                         shadow="raycast", backend="cpu")
        elapsed = time.perf_counter() - t0
        during = ticks[0] - before
    finally:
        stop.set()
        th.join()
    assert len(r) == 19 * 3
    # A Python thread keeps counting while the engine runs (with the GIL held it could not:
    # at most a tick or two at the edges).
    assert elapsed > 0.05 and during > 20, (elapsed, during)


def test_to_pandas():
    pd = pytest.importorskip("pandas")
    r = fmfray.sweep(str(MESHES / "cube.obj"), alpha=[0, 45], beta=0, backend="cpu")
    df = r.to_pandas()
    assert isinstance(df, pd.DataFrame) and list(df.columns) == r.columns and len(df) == 2


def test_tpmc_equals_the_command_line_bit_for_bit():
    path = str(MESHES / "box_wing.obj")
    opts = dict(particles=20000, seed=3, backend="cpu", model="maxwell", accommodation=0.9)
    r = fmfray.tpmc(path, alpha=[0, 20], beta=45, **opts)
    text = cli("tpmc", path, "--alpha", "0,20", "--beta", "45", "--particles", "20000", "--seed", "3",
               "--backend", "cpu", "--model", "maxwell", "--accommodation", "0.9", "-q")
    assert r.to_csv() == text
    assert r.columns[-12:] == ["cd_err", "cs_err", "cl_err", "cx_err", "cy_err", "cz_err",
                               "cmx_err", "cmy_err", "cmz_err", "particles", "rays", "multi_hit_frac"]
    assert np.all(r["particles"] == 20000) and np.all(r["cd_err"] > 0)
    pm = r.panel_method
    assert set(pm) >= {"alpha_deg", "cd"} and pm["cd"].shape == (2,)
    # The panel method's rows are the sweep's at the same attitudes with the panel shadow rule
    # TPMC compares against (--shadow, default raycast).
    s = fmfray.sweep(path, alpha=[0, 20], beta=45, backend="cpu", shadow="raycast",
                     model="maxwell", accommodation=0.9)
    assert np.array_equal(pm["cd"], s["cd"])
    # The same particles through a loaded Mesh.
    assert fmfray.tpmc(fmfray.Mesh.load(path), alpha=[0, 20], beta=45, **opts).to_csv() == text
    assert fmfray.sweep(path, alpha=0).panel_method is None


def vtk_cells(path):
    """Cell arrays of a legacy ASCII VTK file (`fmfray panels --out F.vtk`): name -> array."""
    words = pathlib.Path(path).read_text().split()
    n = int(words[words.index("CELL_DATA") + 1])
    out, i = {}, words.index("CELL_DATA") + 2
    while i < len(words):
        if words[i] == "SCALARS":
            name, k = words[i + 1], int(words[i + 3])
            i += 6  # SCALARS name type k LOOKUP_TABLE default
            out[name] = np.array([float(x) for x in words[i:i + n * k]])
            i += n * k
        elif words[i] == "VECTORS":
            name = words[i + 1]
            i += 3
            out[name] = np.array([float(x) for x in words[i:i + 3 * n]]).reshape(n, 3)
            i += 3 * n
        else:
            i += 1
    return out


def test_panels_equal_the_command_lines_vtk_cells_bit_for_bit(tmp_path):
    path = str(MESHES / "box_wing.obj")
    opts = dict(shadow="raycast", model="cll", alpha_n=0.5, sigma_t=0.8, altitude_km=300)
    p = fmfray.panels(path, alpha=12.5, beta=-30, backend="cpu", **opts)
    vtk = tmp_path / "p.vtk"
    cli("panels", path, "--alpha", "12.5", "--beta=-30", "--backend", "cpu", "--shadow", "raycast",
        "--model", "cll", "--alpha-n", "0.5", "--sigma-t", "0.8", "--altitude-km", "300",
        "--out", str(vtk), "-q")
    cells = vtk_cells(vtk)
    m = fmfray.Mesh.load(path)
    for name in ["cp", "ctau", "lit_fraction", "incidence_deg", "material_id",
                 "force_per_area_body", "force_per_area_mesh", "pressure_pa", "shear_pa"]:
        assert p[name].shape == cells[name].shape, name
        assert np.array_equal(p[name], cells[name]), name
    assert p["material_id"].dtype == np.int64 and p["cp"].dtype == np.float64
    assert p["centroid_body_m"].shape == (len(m), 3) and p["normal_body"].shape == (len(m), 3)
    # Σ A_i (F/q per area) is the sweep's force over q: C = that / A_ref, body frame.
    s = fmfray.sweep(path, alpha=12.5, beta=-30, backend="cpu", **opts)
    f = (p["area_m2"][:, None] * p["force_per_area_body"]).sum(axis=0) / s["aref_m2"][0]
    assert np.allclose(f, [s["cx"][0], s["cy"][0], s["cz"][0]], rtol=1e-12, atol=1e-14)
    assert np.allclose(np.linalg.norm(p["normal_body"], axis=1), 1.0, rtol=1e-14)
    # Without an atmosphere there are no pressures in Pa.
    assert "pressure_pa" not in fmfray.panels(m, alpha=0, beta=0, backend="cpu")


def test_env_and_stability_equal_the_command_line():
    e = fmfray.env(profile="200:400:100", date="2014-06-01", f107=150, f107a=140, ap=15)
    text = cli("env", "--profile", "200:400:100", "--date", "2014-06-01", "--f107", "150", "--f107a", "140", "--ap", "15",
               "--format", "csv")
    assert e.to_csv() == text
    assert np.array_equal(e["altitude_km"], [200.0, 300.0, 400.0])
    rho = e["rho_kg_m3"]
    assert rho.dtype == np.float64 and np.all(np.diff(rho) < 0), rho
    assert [x["inputs"]["altitude_km"] for x in e.inputs] == [200.0, 300.0, 400.0]
    assert fmfray.env(altitude_km=np.array([200.0, 300.0, 400.0]), date="2014-06-01", f107=150,
                      f107a=140, ap=15).to_csv() == text
    with pytest.raises(fmfray.Error, match="invalid altitude_km = \\(none\\)"):
        fmfray.env()
    with pytest.raises(fmfray.Error, match="invalid lref = -1"):
        fmfray.env(altitude_km=300, lref=-1)
    path = str(MESHES / "cubesat_3u_panels.obj")
    opts = ["--cog=-0.05,0,0", "--inertia", "0.05,0.05,0.01", "--altitude-km", "300"]
    doc = fmfray.stability(path, cog=(-0.05, 0, 0), inertia=np.array([0.05, 0.05, 0.01]), altitude_km=300)
    import json
    assert doc == json.loads(cli("stability", path, *opts, "--format", "json"))
    assert doc["cm_alpha"] < 0 and isinstance(doc["verdict"], str)
    loaded = fmfray.stability(fmfray.Mesh.load(path), cog=(-0.05, 0, 0), inertia=(0.05, 0.05, 0.01),
                              altitude_km=300)
    assert loaded == doc
    # The scan and the response, typed: the document is the command line's, and the angles are
    # its response CSV.
    scan = fmfray.stability(path, cog=(-0.05, 0, 0), inertia=(0.05, 0.05, 0.01), altitude_km=300,
                            cog_scan=np.array([-0.1, 0.0, 0.1]), response=True, orbits=2,
                            q_orbit="day-night:3")
    csv = pathlib.Path(os.environ.get("TMPDIR", "/tmp")) / "fmfray_stability_response.csv"
    want = json.loads(cli("stability", path, *opts, "--cog-scan=-0.1:0.1:0.1", "--response", str(csv),
                          "--orbits", "2", "--q-orbit", "day-night:3", "--format", "json"))
    rows = scan.pop("response_rows")
    assert scan == want and len(scan["cog_scan"]) == 3
    lines = csv.read_text().splitlines()
    assert len(rows["orbit"]) == len(lines) - 1
    assert [float(x) for x in lines[-1].split(",")] == [rows[k][-1] for k in ("orbit", "theta_deg", "phi_deg", "psi_deg")]
    for call, needle in [
        (lambda: fmfray.stability(path, inertia=(1, 1, 1)), "cog is required"),
        (lambda: fmfray.stability(path, cog=(0, 0), inertia=(1, 1, 1)), "invalid cog = (0, 0)"),
        (lambda: fmfray.stability(path, cog=(0, 0, 0), inertia=(1, 1, 5)), "invalid inertia"),
        (lambda: fmfray.stability(path, cog=(0, 0, 0), inertia=(1, 1, 1), response=True, q_orbit="day-night:0.5"),
         "invalid q_orbit = day-night:0.5"),
        (lambda: fmfray.stability(path, cog=(0, 0, 0), inertia=(1, 1, 1), map="m.png"), "map is not taken here"),
    ]:
        with pytest.raises(fmfray.Error, match=re.escape(needle)):
            call()


def test_response_dumping_render_and_perigee_equal_the_command_line(tmp_path):
    import json
    r = fmfray.response(inertia=(0.05, 0.05, 0.01), a_p=3.0, a_y=2.0, orbits=3, initial_deg=(2, 0, 1))
    assert r.to_csv() == cli("response", "--inertia", "0.05,0.05,0.01", "--a-p", "3", "--a-y", "2",
                             "--orbits", "3", "--initial-deg", "2,0,1", "-q")
    assert r.columns == ["orbit", "theta_deg", "phi_deg", "psi_deg"] and r["orbit"][-1] == 3.0
    with pytest.raises(fmfray.Error, match=re.escape("invalid q_orbit = atmosphere")):
        fmfray.response(inertia=(1, 1, 1), q_orbit="atmosphere")
    path = str(MESHES / "box_wing.obj")
    wings = [{"material": "array", "side": "y>0", "axis": (0, 1, 0), "point": (0, 0, 0)},
             {"material": "array", "side": "y<0", "axis": (0, 1, 0), "point": (0, 0, 0), "sense": -1}]
    d = fmfray.dumping(path, cog=(0.1, 0, 0), altitude_km=300, arrays=wings, steps=5, mass=200)
    want = json.loads(cli("dumping", path, "--cog", "0.1,0,0", "--altitude-km", "300", "--steps", "5",
                          "--mass", "200", "--array", "array@y>0:axis=0,1,0:point=0,0,0",
                          "--array", "array@y<0:axis=0,1,0:point=0,0,0:sense=-1", "--format", "json", "-q"))
    assert d == want and len(d["axes"]) == 3
    with pytest.raises(fmfray.Error, match=re.escape("invalid arrays[0].side")):
        fmfray.dumping(path, cog=(0, 0, 0), altitude_km=300, arrays=[{**wings[0], "side": "y>1"}])
    with pytest.raises(fmfray.Error, match="altitude_km"):
        fmfray.dumping(path, cog=(0, 0, 0))
    png = fmfray.render(path, alpha=10, beta=5, field="cp", view=(30, 20), size=200, backend="cpu")
    cli("render", path, "--alpha", "10", "--beta", "5", "--field", "cp", "--view", "30,20", "--size", "200",
        "--backend", "cpu", "--out", str(tmp_path / "r.png"), "-q")
    assert png[:8] == b"\x89PNG\r\n\x1a\n" and png == (tmp_path / "r.png").read_bytes()
    with pytest.raises(fmfray.Error, match=re.escape("invalid field = pressure")):
        fmfray.render(path, field="pressure")
    db = tmp_path / "db.csv"
    cli("sweep", path, "--ref-point", "0.1,0,0", "--alpha", "-30:30:10", "--beta", "-20:20:10",
        "--out", str(db), "-q")
    opts = dict(inertia=(900, 400, 950), wheel_h0=[1, -1, 2], intervals=4, nodes=4, tol=1e-6)
    p = fmfray.perigee(db, **opts)
    doc = json.loads(p.to_json())
    # This coarse pass (4 × 4 points) misses the primal tolerance: the command line writes it and
    # exits 3; Python returns it, `accepted` false, with the same reasons.
    accepted = doc["summary"]["accepted"]
    assert accepted or doc["summary"]["not_accepted_because"]
    text = cli("perigee", str(db), "--inertia", "900,400,950", "--wheel-h0", "1,-1,2", "--intervals", "4",
               "--nodes", "4", "--tol", "1e-6", "-q", status=0 if accepted else 3)
    assert p.to_csv() == text and p.columns[0] == "t_s"
    assert doc["inputs"]["cost"] == "final" and doc["summary"]["wheel_limit_nms"] == 50.0
    with pytest.raises(fmfray.Error, match=re.escape("invalid wheel_h0")):
        fmfray.perigee(db, inertia=(900, 400, 950), wheel_h0=[1, 2])
    with pytest.raises(fmfray.Error, match=re.escape("invalid array = free")):
        fmfray.perigee(db, inertia=(900, 400, 950), array="free")


def test_merge_of_parts_equals_the_whole_run_and_results_pickle():
    import pickle

    path = str(MESHES / "box_wing.obj")
    kw = dict(alpha="-10:10:5", beta=[0, 20], backend="cpu")
    whole = fmfray.sweep(path, **kw)
    parts = [fmfray.sweep(path, shard=f"{k}/3", **kw).to_json() for k in (3, 1, 2)]
    merged = fmfray.merge(parts)
    assert merged.to_csv() == whole.to_csv() and merged.to_json() == whole.to_json()
    with pytest.raises(fmfray.Error, match="give each of the 3 parts once"):
        fmfray.merge(parts[:2])
    back = pickle.loads(pickle.dumps(whole))
    assert back.to_csv() == whole.to_csv() and back.columns == whole.columns
    m = fmfray.Mesh.load(path)
    m2 = pickle.loads(pickle.dumps(m))
    assert np.array_equal(m2.vertices, m.vertices) and m2.report == m.report
    assert fmfray.sweep(m2, **kw).to_csv() == whole.to_csv()
    with pytest.raises(fmfray.Error, match="pickled"):
        fmfray.Mesh._from_state(b"\x05\x00\x00\x00\x00\x00\x00\x00{}")


def test_ctrl_c_stops_a_long_call_between_attitudes():
    import _thread

    path = str(MESHES / "icosphere_4.obj")
    kw = dict(alpha="-90:90:0.25", beta="0:30:10", shadow="raycast", backend="cpu")
    timer = threading.Timer(0.3, _thread.interrupt_main)
    t0 = time.perf_counter()
    timer.start()
    with pytest.raises(KeyboardInterrupt):
        fmfray.sweep(path, **kw)
    stopped = time.perf_counter() - t0
    timer.join()
    # A full run takes seconds (2,884 attitudes); stopped within a few attitudes of 0.3 s.
    assert stopped < 1.5, stopped
    # The request is withdrawn: the next call runs to the end.
    assert len(fmfray.sweep(path, alpha=[0, 5], beta=0, backend="cpu")) == 2


def test_srp_equals_the_command_line_bit_for_bit():
    path = str(MESHES / "box_wing.obj")
    r = fmfray.srp(path, sun_alpha=[-60, 0, 45], sun_beta=[0, 30], diffuse=0.2, shadow="raycast",
                   materials={"array": {"specular": 0.05, "diffuse": 0.15}})
    text = cli("srp", path, "--sun-alpha=-60,0,45", "--sun-beta", "0,30", "--diffuse", "0.2",
               "--shadow", "raycast", "--material", "array:specular=0.05,diffuse=0.15", "-q")
    assert r.to_csv() == text
    assert r.columns[-6:] == ["fd_n", "fs_n", "fl_n", "mx_nm", "my_nm", "mz_nm"]
    assert np.all(r["cd"] > 0) and r.inputs["pressure_pa"] == pytest.approx(1361 / 299792458, rel=1e-15)
    with pytest.raises(fmfray.Error, match="at most 1"):
        fmfray.srp(path, specular=0.8, diffuse=0.5)
    with pytest.raises(fmfray.Error, match="invalid sun_alpha = 200"):
        fmfray.srp(path, sun_alpha=200)


def test_warnings_are_python_warnings():
    # 120 km with a 10 m reference length: Kn < 10, the panel method is not valid there; the
    # command line warns even when quiet, Python through `warnings` (fmfray.FmfrayWarning).
    import warnings

    path = str(MESHES / "cube.obj")
    with pytest.warns(fmfray.FmfrayWarning, match="Kn = .* not free-molecular"):
        fmfray.sweep(path, alpha=0, altitude_km=120, lref=10.0, backend="cpu")
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        fmfray.sweep(path, alpha=0, altitude_km=400, backend="cpu")  # none at 400 km
        warnings.simplefilter("ignore", fmfray.FmfrayWarning)
        fmfray.sweep(path, alpha=0, altitude_km=120, lref=10.0, backend="cpu")  # silenced
    # The default filter shows a warning once per call site.
    with warnings.catch_warnings(record=True) as seen:
        warnings.simplefilter("default")
        for _ in range(3):
            fmfray.sweep(path, alpha=0, altitude_km=120, lref=10.0, backend="cpu")
    assert len([w for w in seen if issubclass(w.category, fmfray.FmfrayWarning)]) == 1


def test_a_sweep_over_altitude_equals_the_command_line():
    path = str(MESHES / "cube.obj")
    r = fmfray.sweep(path, alpha=[0, 10], altitude_km=np.array([200.0, 300.0]), activity="moderate",
                     backend="cpu")
    text = cli("sweep", path, "--alpha", "0,10", "--altitude-km", "200,300", "--activity", "moderate",
               "--backend", "cpu", "-q")
    assert r.to_csv() == text
    assert np.array_equal(r["altitude_km"], [200.0, 200.0, 300.0, 300.0])
    assert np.all(np.diff(r["rho_kg_m3"][::2]) < 0) and len(r.inputs["altitudes"]) == 2


def test_hinge_angles_and_orbit_equal_the_command_line():
    path = str(MESHES / "box_wing.obj")
    wing = "w=array@y>0:axis=0,1,0:point=0,0,0"
    hinge = fmfray.Hinge("w", material="array", side="y>0", axis=(0, 1, 0), point=np.zeros(3),
                         angles=[0, 30])
    r = fmfray.sweep(path, alpha=[0, 10], hinges=[hinge], backend="cpu")
    text = cli("sweep", path, "--alpha", "0,10", "--hinge", wing, "--hinge-angles", "w=0,30",
               "--backend", "cpu", "-q")
    assert r.to_csv() == text
    assert r.columns[0] == "w_deg" and np.array_equal(r["w_deg"], [0.0, 0.0, 30.0, 30.0])
    with pytest.raises(fmfray.Error, match="no material 'solar' in the mesh"):
        fmfray.sweep(path, hinges=[fmfray.Hinge("w", material="solar", axis=(0, 1, 0), point=(0, 0, 0),
                                                angles=[0])])
    with pytest.raises(fmfray.Error, match="invalid side"):
        fmfray.Hinge("w", material="array", side="y>1", axis=(0, 1, 0), point=(0, 0, 0), angles=[0])
    track = [{"material": "array", "side": "y>0", "axis": (0, 1, 0), "point": (0, 0, 0)},
             {"material": "array", "side": "y<0", "axis": (0, 1, 0), "point": (0, 0, 0), "sense": -1}]
    opts = dict(cog=(0.1, 0, 0), altitude_km=300, inclination=51.6, date="2024-06-21T12:00:00Z",
                ltan=10.5, track=track, sun_face=(0, 0, 1), track_offset=5, positions=24)
    doc = fmfray.orbit(path, **opts)
    import json
    want = json.loads(cli("orbit", path, "--cog", "0.1,0,0", "--altitude-km", "300", "--inclination",
                          "51.6", "--date", "2024-06-21T12:00:00Z", "--ltan", "10.5", "--track",
                          "array@y>0:axis=0,1,0:point=0,0,0", "--track",
                          "array@y<0:axis=0,1,0:point=0,0,0:sense=-1", "--sun-face", "0,0,1",
                          "--track-offset", "5", "--positions", "24", "--format", "json", "-q"))
    assert doc == want and len(doc["points"]) == 24
    assert doc["summary"]["eclipse_fraction"] == pytest.approx(0.4042, abs=1e-4)
    with pytest.raises(fmfray.Error, match="invalid sun_face = \\[0.0, 1.0, 0.0\\]"):
        fmfray.orbit(path, **{**opts, "sun_face": (0, 1, 0)})
    with pytest.raises(fmfray.Error, match="invalid track\\[1\\].axis"):
        fmfray.orbit(path, **{**opts, "track": [track[0], {**track[1], "axis": "0,1,0"}]})


def test_table_equals_the_command_line(tmp_path):
    db = tmp_path / "db.csv"
    cli("sweep", str(MESHES / "cube.obj"), "--alpha", "-20:20:5", "--beta", "-10:10:5", "--out", str(db), "-q")
    t = fmfray.Table.build(db)
    assert [a[0] for a in t.axes] == ["alpha_deg", "beta_deg"]
    v = t.eval([2.5, 7.5], 3.0)
    want = cli("table", "eval", _write(tmp_path / "t.json", t.to_json()), "--alpha", "2.5,7.5", "--beta", "3")
    rows = [list(map(float, l.split(","))) for l in want.splitlines()[1:]]
    header = want.splitlines()[0].split(",")
    for k, r in enumerate(rows):
        assert v["cd"][k] == r[header.index("cd")]
        assert v["dcmy_dalpha"][k] == r[header.index("dcmy_dalpha_per_rad")]
    assert fmfray.Table.load(tmp_path / "t.json").eval(2.5, 3.0)["cd"][0] == v["cd"][0]
    with pytest.raises(fmfray.Error, match="outside the table"):
        t.eval(25.0, 0.0)
    # A Result builds the same table as its CSV (only the recorded source differs).
    import json
    r = fmfray.sweep(str(MESHES / "cube.obj"), alpha="-20:20:5", beta="-10:10:5", backend="cpu")
    a, b = json.loads(fmfray.Table.build(r).to_json()), json.loads(t.to_json())
    assert a.pop("source") == "the Result" and b.pop("source") == str(db)
    assert a == b
    with pytest.raises(fmfray.Error, match="invalid database = 3"):
        fmfray.Table.build(3)


def _write(path, text):
    path.write_text(text)
    return str(path)


def test_a_case_file_takes_python_s_keywords(tmp_path):
    """A case file's keys are Python's keywords, typed the same (one builder makes both jobs):
    the same sweep from keywords and from a case section gives the same bytes, and the same
    bad value the same error."""
    path = MESHES / "box_wing.obj"
    kw = dict(model="cll", alpha_n=0.5, sigma_t=0.8, ref_point=(0.1, 0, 0), altitude_km=300,
              species="each", materials={"array": {"alpha_n": 0.9}},
              hinges=[{"name": "w", "material": "array", "side": "y>0", "axis": (0, 1, 0),
                       "point": (0, 0, 0), "angles": [0, 30]}])
    r = fmfray.sweep(str(path), alpha=[0, 10], beta=[0, 5], backend="cpu", **kw)
    case = tmp_path / "case.toml"
    case.write_text(f'''mesh = "{path}"
model = "cll"
alpha_n = 0.5
sigma_t = 0.8
ref_point = [0.1, 0, 0]
altitude_km = 300
species = "each"
materials = {{ array = {{ alpha_n = 0.9 }} }}

[sweep]
alpha = [0, 10]
beta = [0, 5]
backend = "cpu"
hinges = [{{ name = "w", material = "array", side = "y>0", axis = [0, 1, 0], point = [0, 0, 0], angles = [0, 30] }}]
out = "db.csv"
''')
    cli("run", str(case), "--out-dir", str(tmp_path), "-q")
    assert (tmp_path / "db.csv").read_text() == r.to_csv()
    case.write_text(case.read_text().replace("ref_point = [0.1, 0, 0]", "ref_point = [0.1, 0]"))
    out = subprocess.run([str(BIN), "run", str(case), "--out-dir", str(tmp_path)], capture_output=True,
                         text=True, cwd=ROOT)
    assert out.returncode != 0 and "invalid ref_point = [0.1, 0]: three finite numbers [x, y, z]" in out.stderr
    with pytest.raises(fmfray.Error, match=re.escape("invalid ref_point = (0.1, 0): three finite numbers [x, y, z]")):
        fmfray.sweep(str(path), **{**kw, "ref_point": (0.1, 0)})
