"""fmfray's aerodynamics flown in Basilisk: a sphere in a circular equatorial orbit whose centre
of mass sits ahead of its geometric centre weathervanes into the wind (docs/guide.md,
"Basilisk"). Run: python python/examples/basilisk_sphere.py  (needs `pip install bsk`).

`fly` builds and runs the scenario; the tests (python/tests/test_basilisk.py) call it too.
"""

from __future__ import annotations

import math
import pathlib

import numpy as np
from Basilisk.simulation import extForceTorque, spacecraft
from Basilisk.utilities import RigidBodyKinematics as rbk
from Basilisk.utilities import SimulationBaseClass, macros, simIncludeGravBody

import fmfray
from fmfray.basilisk import OMEGA_EARTH, R_EARTH, Aerodynamics, gmst

MESH = pathlib.Path(__file__).resolve().parents[2] / "meshes" / "icosphere_3.obj"


def fly(aero: Aerodynamics, *, altitude_km: float, lon0_deg: float, mass: float, inertia: float,
        pitch_deg: float, duration_s: float, dt_s: float, cog=(0.0, 0.0, 0.0)):
    """Flies `aero` on a spacecraft of `mass` [kg] and isotropic `inertia` [kg·m²] about its
    centre of mass, which is Basilisk's B (the mesh frame's origin at `−cog` in B), in a
    circular equatorial prograde orbit at `altitude_km`, starting over longitude `lon0_deg` at
    `aero.epoch`, aligned with the orbital frame (x along the co-rotating wind, z up) pitched up
    by `pitch_deg` and turning with the orbit. Returns the state recorder, the force and torque
    message recorders and Basilisk's μ [m³/s²]."""
    sim = SimulationBaseClass.SimBaseClass()
    proc = sim.CreateNewProcess("dynamics")
    proc.addTask(sim.CreateNewTask("step", macros.sec2nano(dt_s)))
    sc = spacecraft.Spacecraft()
    sc.ModelTag = "sphere"
    sc.hub.mHub = mass
    sc.hub.r_BcB_B = [[0.0], [0.0], [0.0]]
    sc.hub.IHubPntBc_B = (np.eye(3) * inertia).tolist()
    grav = simIncludeGravBody.gravBodyFactory()
    earth = grav.createEarth()
    earth.isCentralBody = True
    grav.addBodiesTo(sc)
    r = R_EARTH + altitude_km * 1e3
    u = gmst(aero.epoch) + math.radians(lon0_deg)
    rhat = np.array([math.cos(u), math.sin(u), 0.0])
    that = np.array([-math.sin(u), math.cos(u), 0.0])
    v = math.sqrt(earth.mu / r)
    sc.hub.r_CN_NInit = (r * rhat).tolist()
    sc.hub.v_CN_NInit = (v * that).tolist()
    th = math.radians(pitch_deg)
    bx = math.cos(th) * that + math.sin(th) * rhat
    bz = -math.sin(th) * that + math.cos(th) * rhat
    by = np.cross(bz, bx)
    sc.hub.sigma_BNInit = rbk.C2MRP(np.array([bx, by, bz])).tolist()
    n = v / r
    sc.hub.omega_BN_BInit = [[0.0], [n], [0.0]]
    aero.r_mesh_B = -np.asarray(cog, dtype=float)
    aero.scStateInMsg.subscribeTo(sc.scStateOutMsg)
    ext = extForceTorque.ExtForceTorque()
    ext.ModelTag = "fmfray"
    sc.addDynamicEffector(ext)
    ext.cmdForceBodyInMsg.subscribeTo(aero.cmdForceBodyOutMsg)
    ext.cmdTorqueInMsg.subscribeTo(aero.cmdTorqueOutMsg)
    sim.AddModelToTask("step", aero, 100)
    sim.AddModelToTask("step", ext)
    sim.AddModelToTask("step", sc)
    states = sc.scStateOutMsg.recorder()
    forces = aero.cmdForceBodyOutMsg.recorder()
    torques = aero.cmdTorqueOutMsg.recorder()
    for rec in (states, forces, torques):
        sim.AddModelToTask("step", rec)
    sim.InitializeSimulation()
    sim.ConfigureStopTime(macros.sec2nano(duration_s))
    sim.ExecuteSimulation()
    return states, forces, torques, earth.mu


def pitch_deg(states) -> np.ndarray:
    """Pitch [deg] of the body x axis above the co-rotating wind, in the orbit plane."""
    out = []
    for r, v, s in zip(states.r_BN_N, states.v_BN_N, states.sigma_BN):
        bx = rbk.MRP2C(s)[0]
        v_rel = v - np.cross([0.0, 0.0, OMEGA_EARTH], r)
        out.append(math.degrees(math.atan2(bx @ (r / np.linalg.norm(r)), bx @ (v_rel / np.linalg.norm(v_rel)))))
    return np.array(out)


def sphere_table(cog, *, altitude_km: float, lon_deg: float, date: str) -> fmfray.Table:
    """The sphere's table over ±30° at the orbit's speed ratio, moments about `cog`."""
    db = fmfray.sweep(str(MESH), alpha="-30:30:2", beta="-30:30:2", ref_point=cog, altitude_km=altitude_km,
                      lat=0.0, lon=lon_deg, date=date, inclination=0.0, backend="cpu")
    return fmfray.Table.build(db)


if __name__ == "__main__":
    epoch, h, cog = "2014-06-01T12:00:00", 300.0, (0.1, 0.0, 0.0)
    aero = Aerodynamics(sphere_table(cog, altitude_km=h, lon_deg=0.0, date=epoch), ref_point=cog, epoch=epoch)
    states, forces, _, _ = fly(aero, altitude_km=h, lon0_deg=0.0, mass=50.0, inertia=0.1, pitch_deg=2.0,
                               duration_s=400.0, dt_s=0.5, cog=cog)
    p = pitch_deg(states)
    t = states.times() * 1e-9
    print("t [s]   pitch [deg]   drag [N]")
    for k in range(0, len(t), 40):
        print(f"{t[k]:6.1f}  {p[k]:+9.4f}  {np.linalg.norm(forces.forceRequestBody[k]):.4e}")
