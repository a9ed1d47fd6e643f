"""fmfray in a Basilisk loop (fmfray.basilisk, python/examples/basilisk_sphere.py): the applied
loads are fmfray's, the sphere weathervanes at the frequency `fmfray stability` predicts (and
diverges with its centre of mass behind), and the orbit decays at the rate the drag predicts."""

import datetime as dt
import importlib.util
import math
import pathlib

import numpy as np
import pytest

pytest.importorskip("Basilisk")

import fmfray  # noqa: E402
from fmfray.basilisk import OMEGA_EARTH, R_EARTH, Aerodynamics, geodetic, gmst, mrp_to_dcm  # noqa: E402
from Basilisk.utilities import RigidBodyKinematics as rbk  # noqa: E402

ROOT = pathlib.Path(__file__).resolve().parents[2]
_spec = importlib.util.spec_from_file_location("basilisk_sphere", ROOT / "python" / "examples" / "basilisk_sphere.py")
example = importlib.util.module_from_spec(_spec)
_spec.loader.exec_module(example)

EPOCH, H = "2014-06-01T12:00:00", 300.0


def test_frames_and_geodetic_conversion():
    # MRP → DCM against Basilisk's own.
    for s in ([0.1, -0.2, 0.3], [0.5, 0.4, -0.6], [0.0, 0.0, 0.0]):
        assert np.allclose(mrp_to_dcm(s), rbk.MRP2C(s), atol=1e-15, rtol=0)
    # WGS-84 geodetic: a point built from known geodetic coordinates comes back.
    a, f = R_EARTH, 1 / 298.257223563
    e2 = f * (2 - f)
    for lat, lon, h in [(0.0, 10.0, 300.0), (51.6, -70.0, 250.0), (-89.5, 120.0, 400.0), (89.99, 0.0, 150.0)]:
        phi, lam = math.radians(lat), math.radians(lon)
        n = a / math.sqrt(1 - e2 * math.sin(phi) ** 2)
        r = [(n + h * 1e3) * math.cos(phi) * math.cos(lam), (n + h * 1e3) * math.cos(phi) * math.sin(lam),
             (n * (1 - e2) + h * 1e3) * math.sin(phi)]
        g = geodetic(r)
        assert abs(g[0] - lat) < 1e-9 and abs(g[1] - lon) < 1e-9 and abs(g[2] - h) < 1e-9, (g, lat, lon, h)


def test_applied_loads_equal_fmfrays_at_the_flown_attitude_and_density():
    mesh = fmfray.Mesh.load(str(ROOT / "meshes" / "icosphere_1.obj"))
    kw = {"model": "sentman", "accommodation": 0.9, "backend": "cpu"}
    cog = (0.05, 0.0, 0.0)
    aero = Aerodynamics(mesh=mesh, sweep_keywords=kw, ref_point=cog, epoch=EPOCH, record=True)
    states, forces, torques, _ = example.fly(aero, altitude_km=H, lon0_deg=30.0, mass=50.0, inertia=1.0,
                                             pitch_deg=5.0, duration_s=20.0, dt_s=2.0, cog=cog)
    assert len(aero.history) >= 10
    times = list(forces.times())
    epoch = dt.datetime.fromisoformat(EPOCH)
    for rec in aero.history:
        # What Basilisk's ExtForceTorque read at that step is what the module wrote.
        k = times.index(round(rec["t_s"] * 1e9))
        assert np.array_equal(forces.forceRequestBody[k], rec["force_B"])
        assert np.array_equal(torques.torqueRequestBody[k], rec["torque_B"])
        # The state it used is one the spacecraft wrote.
        assert any(np.array_equal(rec["r_N"], r) for r in states.r_BN_N)
        # fmfray's numbers, recomputed here from the state: equatorial orbit (latitude 0, altitude
        # |r| − a), Basilisk's DCM, fmfray.env and fmfray.sweep.
        when = epoch + dt.timedelta(seconds=rec["t_s"])
        th = gmst(when.replace(tzinfo=dt.timezone.utc))
        r, v = rec["r_N"], rec["v_N"]
        x, y = math.cos(th) * r[0] + math.sin(th) * r[1], -math.sin(th) * r[0] + math.cos(th) * r[1]
        assert abs(r[2]) < 1e-3, "the orbit stays equatorial"
        h = (math.hypot(x, y) - R_EARTH) / 1e3
        lon = math.degrees(math.atan2(y, x))
        atm = fmfray.env(altitude_km=h, lat=0.0, lon=lon, date=when.isoformat())
        v_rel = rbk.MRP2C(rec["sigma_BN"]) @ (v - np.cross([0, 0, OMEGA_EARTH], r))
        speed = np.linalg.norm(v_rel)
        alpha = math.degrees(math.atan2(-v_rel[2], v_rel[0]))
        beta = math.degrees(math.asin(-v_rel[1] / speed))
        row = fmfray.sweep(mesh, alpha=[alpha], beta=[beta], velocity=speed, t_inf=atm["t_k"][0],
                           molar_mass=atm["mbar_g_mol"][0], ref_point=cog, **kw)
        q = 0.5 * atm["rho_kg_m3"][0] * speed**2
        a, l = row["aref_m2"][0], row["lref_m"][0]
        f = q * a * np.array([row["cx"][0], -row["cy"][0], -row["cz"][0]])
        m = q * a * l * np.array([row["cmx"][0], -row["cmy"][0], -row["cmz"][0]])
        # B is the centre of mass; the mesh origin is at −cog in B, the moments' point at 0.
        # ≤ 1e-12 of the load's size (the components near zero are round-off of it).
        assert np.linalg.norm(rec["force_B"] - f) <= 1e-12 * np.linalg.norm(f), (rec["force_B"], f)
        assert np.linalg.norm(rec["torque_B"] - m) <= 1e-12 * np.linalg.norm(m), (rec["torque_B"], m)
        assert np.linalg.norm(m) > 1e-3 * np.linalg.norm(f) * 0.05, "a real pitch torque to compare"
    # The flown attitude pitches and the torque has a pitch component.
    assert max(abs(r["alpha_deg"]) for r in aero.history) > 4.0


def _crossings(t, x):
    """Times where x changes sign (linear interpolation)."""
    out = []
    for k in range(len(x) - 1):
        if x[k] == 0 or x[k] * x[k + 1] < 0:
            out.append(t[k] - x[k] * (t[k + 1] - t[k]) / (x[k + 1] - x[k]))
    return np.array(out)


@pytest.mark.parametrize("ahead", [True, False])
def test_weathervane_frequency_and_divergence_match_fmfray_stability(ahead):
    d = 0.1 if ahead else -0.1
    cog, inertia, lon0 = (d, 0.0, 0.0), 0.1, 0.0
    table = example.sphere_table(cog, altitude_km=H, lon_deg=lon0, date=EPOCH)
    aero = Aerodynamics(table, ref_point=cog, epoch=EPOCH, record=True)
    duration, step, pitch0 = (400.0, 0.25, 2.0) if ahead else (50.0, 0.25, 0.5)
    states, _, _, mu = example.fly(aero, altitude_km=H, lon0_deg=lon0, mass=50.0, inertia=inertia,
                                   pitch_deg=pitch0, duration_s=duration, dt_s=step, cog=cog)
    t = states.times() * 1e-9
    theta = example.pitch_deg(states)
    # fmfray stability for the same body at the middle of the flown arc (orbit, place and time).
    mid = aero.history[len(aero.history) // 2]
    when = (dt.datetime.fromisoformat(EPOCH) + dt.timedelta(seconds=mid["t_s"])).isoformat()
    s = fmfray.stability(str(example.MESH), cog=cog, inertia=(inertia,) * 3, altitude_km=H, lat=0.0,
                         lon=mid["lon_deg"], date=when, inclination=0.0)
    n, a_p = s["orbit_rate_rad_s"], s["a_p"]
    k2 = s["k1_k2_k3"][1]
    if ahead:
        assert a_p > 0
        omega = n * math.sqrt(3 * k2 + a_p)
        z = _crossings(t, theta - theta.mean())
        measured = math.pi * (len(z) - 1) / (z[-1] - z[0])
        assert len(z) >= 7
        assert abs(measured / omega - 1) < 0.02, (measured, omega)
        assert np.abs(theta).max() < 3 * pitch0
    else:
        assert a_p < 0
        lam = n * math.sqrt(-(3 * k2 + a_p))
        # θ = θ0 cosh(λt) from rest in the orbital frame.
        k = len(t) - 1
        measured = math.acosh(theta[k] / theta[0]) / t[k]
        assert theta[k] > 10 * theta[0]
        assert abs(measured / lam - 1) < 0.05, (measured, lam)


def test_semi_major_axis_decays_at_the_rate_the_drag_predicts():
    cog = (0.0, 0.0, 0.0)
    table = example.sphere_table(cog, altitude_km=H, lon_deg=0.0, date=EPOCH)
    aero = Aerodynamics(table, epoch=EPOCH, record=True)
    mass = 50.0
    period = 2 * math.pi * math.sqrt((R_EARTH + H * 1e3) ** 3 / 3.986004418e14)
    states, _, _, mu = example.fly(aero, altitude_km=H, lon0_deg=0.0, mass=mass, inertia=1.0, pitch_deg=0.0,
                                   duration_s=2 * period, dt_s=10.0)
    def sma(r, v):
        return 1.0 / (2.0 / np.linalg.norm(r) - (v @ v) / mu)
    a0, a1 = sma(states.r_BN_N[0], states.v_BN_N[0]), sma(states.r_BN_N[-1], states.v_BN_N[-1])
    # da/dt = (2a²/μ) (F·v)/m with F = −q A C_D v̂_rel (the sphere: drag only), from the flown
    # density and wind, C_D from the table at the flown angles; each step's load held over it.
    predicted = 0.0
    for rec in aero.history:
        if rec["t_s"] >= 2 * period - 1.0:
            break
        e = table.eval(rec["alpha_deg"], rec["beta_deg"])
        v_rel = rec["v_rel_N"]
        f = -rec["q_pa"] * table.aref_m2 * e["cd"][0] * v_rel / np.linalg.norm(v_rel)
        a = sma(rec["r_N"], rec["v_N"])
        predicted += 2 * a * a / mu * (f @ rec["v_N"]) / mass * 10.0
    assert a1 < a0 - 500.0, "the orbit decays"
    assert abs((a1 - a0) / predicted - 1) < 0.01, (a1 - a0, predicted)
