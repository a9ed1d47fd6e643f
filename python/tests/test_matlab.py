"""`--format mat` / `Result.to_mat()` read by SciPy as MATLAB would, against the CSV bit for bit
(docs/guide.md, "MATLAB and Octave")."""

import io
import json
import os
import pathlib
import subprocess
import tempfile

import numpy as np
import pytest

import fmfray

scipy_io = pytest.importorskip("scipy.io")

ROOT = pathlib.Path(__file__).resolve().parents[2]
MESHES = ROOT / "meshes"
BIN = pathlib.Path(os.environ.get("FMFRAY_BIN", ROOT / "target" / "release" / "fmfray"))


def load(data):
    """`load(file, 'aedb')` as MATLAB would: doubles stay doubles (`mat_dtype`)."""
    return scipy_io.loadmat(io.BytesIO(data), struct_as_record=False, squeeze_me=False, mat_dtype=True)["aedb"][0, 0]


def sub(s, name):
    return getattr(s, name)[0, 0]


def table(csv):
    lines = csv.splitlines()
    names = lines[0].split(",")
    rows = np.array([[float(x) for x in l.split(",")] for l in lines[1:]])
    return {n: rows[:, k] for k, n in enumerate(names)}


def check_against_csv(aedb, csv, fields):
    t = table(csv)
    ex = sub(aedb, "fmfray")
    alpha, beta = ex.alpha_deg.ravel(), ex.beta_deg.ravel()
    dims = sub(ex, "dims")
    names = [str(n[0]) for n in dims.names.ravel()] if dims.names.size else []
    lists = [v.ravel() for v in dims.values.ravel()] if dims.values.size else []
    for i in range(len(t["cd"])):
        idx = [int(np.flatnonzero(alpha == t["alpha_deg"][i])[0]), int(np.flatnonzero(beta == t["beta_deg"][i])[0])]
        idx += [int(np.flatnonzero(v == t[n][i])[0]) for n, v in zip(names, lists)]
        for group, name, column, sign in fields:
            s = aedb if group is None else sub(aedb, group)
            got = getattr(s, name)[tuple(idx)]
            want = sign * t[column][i]
            assert np.float64(got).tobytes() == np.float64(want).tobytes(), (name, i, got, want)
        assert aedb.aoa[idx[0], idx[1]] == np.deg2rad(t["alpha_deg"][i])
        assert aedb.aos[idx[0], idx[1]] == np.deg2rad(t["beta_deg"][i])
    assert aedb.AreaRef[0, 0] == t["aref_m2"][0] and aedb.LenRef[0, 0] == t["lref_m"][0]


AERO = [
    ("aero", "Cf_wX", "cd", -1), ("aero", "Cf_wY", "cs", 1), ("aero", "Cf_wZ", "cl", -1),
    ("aero", "Cf_fX", "cx", -1), ("aero", "Cf_fY", "cy", 1), ("aero", "Cf_fZ", "cz", -1),
    ("aero", "Cm_BX", "cmx", 1), ("aero", "Cm_BY", "cmy", 1), ("aero", "Cm_BZ", "cmz", 1),
    (None, "AreaProj", "aproj_m2", 1),
]


def test_sweep_mat_is_the_command_lines_and_equals_the_csv():
    mesh = str(MESHES / "box_wing.obj")
    hinge = fmfray.Hinge("wing", material="array", side="y>0", axis=(0, 1, 0), point=(0, 0, 0), angles=[0, 45])
    r = fmfray.sweep(mesh, alpha=[-10, 0, 10], beta=[0, 20], hinges=[hinge], altitude_km=[250, 400],
                     shadow="raycast", backend="cpu")
    data = r.to_mat()
    aedb = load(data)
    check_against_csv(aedb, r.to_csv(), AERO)
    assert aedb.aero[0, 0].Cf_wX.shape == (3, 2, 2, 2)
    assert np.isnan(sub(aedb, "solar").Cf_sX).all()
    pe = sub(aedb, "param_eq")
    assert pe.gsi_model[0] == "sentman" and pe.Tw.ravel().tolist() == [300.0, 300.0]
    assert json.loads(sub(aedb, "fmfray").inputs[0])["grid"]["beta_deg"] == [0.0, 20.0]
    with tempfile.TemporaryDirectory() as d:
        out = pathlib.Path(d) / "db.mat"
        if not BIN.exists():
            pytest.skip(f"{BIN} not built (cargo build --release)")
        subprocess.run([str(BIN), "sweep", mesh, "--alpha=-10,0,10", "--beta", "0,20",
                        "--hinge", "wing=array@y>0:axis=0,1,0:point=0,0,0", "--hinge-angles", "wing=0,45",
                        "--altitude-km", "250,400", "--shadow", "raycast", "--backend", "cpu",
                        "--format", "mat", "--out", str(out), "-q"], check=True, cwd=ROOT)
        assert out.read_bytes() == data, "Python's MAT bytes are the command line's"


def test_tpmc_and_srp_mat():
    mesh = str(MESHES / "cube.obj")
    t = fmfray.tpmc(mesh, alpha=[0, 20], beta=[0, 10], particles=20000, backend="cpu")
    aedb = load(t.to_mat())
    check_against_csv(aedb, t.to_csv(), AERO[:9] + [
        ("fmfray", "particles", "particles", 1),
    ])
    err = sub(sub(aedb, "fmfray"), "err")
    tab = table(t.to_csv())
    assert sorted(err.Cf_wX.ravel()) == sorted(tab["cd_err"])
    s = fmfray.srp(mesh, sun_alpha=[0, 45], sun_beta=[0, 30], specular=0.1, diffuse=0.4)
    aedb = load(s.to_mat())
    check_against_csv(aedb, s.to_csv(), [
        ("solar", "Cf_sX", "cd", -1), ("solar", "Cf_sZ", "cl", -1), ("solar", "Cm_sBY", "cmy", 1),
    ])
    assert np.isnan(sub(aedb, "aero").Cf_wX).all()
    with pytest.raises(ValueError, match="MAT form"):
        fmfray.env(altitude_km=300).to_mat()


def test_adbsats_plotting_code_runs_on_it_in_octave():
    """ADBSat's own plot (docs/matlab/plot_aedb.m: example_ADBSatFcn.m's last lines) in GNU
    Octave on the command line's file; the values Octave prints are the CSV's to 17 digits."""
    import shutil

    octave = shutil.which("octave-cli") or shutil.which("octave")
    if octave is None:
        pytest.skip("GNU Octave not installed (apt-get install octave; .ci/run installs it)")
    if not BIN.exists():
        pytest.skip(f"{BIN} not built (cargo build --release)")
    mesh = str(MESHES / "box_wing.obj")
    args = ["sweep", mesh, "--alpha=-20:20:2", "--beta=-10:10:2", "--shadow", "panel", "--backend", "cpu", "-q"]
    with tempfile.TemporaryDirectory() as d:
        db, png = pathlib.Path(d) / "db.mat", pathlib.Path(d) / "cd.png"
        subprocess.run([str(BIN), *args, "--format", "mat", "--out", str(db)], check=True, cwd=ROOT)
        csv = subprocess.run([str(BIN), *args], check=True, cwd=ROOT, capture_output=True, text=True).stdout
        script = ROOT / "docs" / "matlab" / "plot_aedb.m"
        out = subprocess.run([octave, "-q", "--no-gui", "--eval", f"file='{db}'; out='{png}'; run('{script}')"],
                             capture_output=True, text=True, cwd=d, timeout=120)
        line = next((l for l in out.stdout.splitlines() if l.startswith("grid ")), None)
        assert line is not None, out.stdout + out.stderr
        assert png.stat().st_size > 5000, "the contour plot was drawn"
        t = table(csv)
        k = int(np.flatnonzero((t["alpha_deg"] == 0) & (t["beta_deg"] == 0))[0])
        words = line.replace(";", "").replace(",", "").split()
        assert words[1:4] == ["21", "x", "11"], line
        assert float(words[words.index("Cf_wX") + 1]) == -t["cd"][k]
        assert float(words[words.index("Cm_BY") + 1]) == t["cmy"][k]
        assert "model sentman" in line and "shadow panel" in line
