"""fmfray's aerodynamics in the loop of a Basilisk simulation (docs/guide.md, "Basilisk";
docs/physics.md §8.1).

`Aerodynamics` is a Basilisk Python module (`sysModel.SysModel`). Every task step it reads the
spacecraft's `SCStatesMsg`, forms the velocity relative to the co-rotating atmosphere, the flow
angles α and β in fmfray's frames, the density, temperature and mean molar mass from fmfray's
NRLMSISE-00 at the spacecraft's geodetic position and time, evaluates an `fmfray.Table` (or the
panel method itself, `fmfray.sweep`, at the flown speed ratio), and writes the body force and
the torque about the body frame's origin B to `cmdForceBodyOutMsg` and `cmdTorqueOutMsg`, which
Basilisk's `extForceTorque.ExtForceTorque` applies::

    import fmfray
    from fmfray.basilisk import Aerodynamics
    from Basilisk.simulation import extForceTorque

    aero = Aerodynamics(fmfray.Table.build(database), epoch="2024-03-20T12:00:00", ref_point=cog)
    aero.scStateInMsg.subscribeTo(sc.scStateOutMsg)
    ext = extForceTorque.ExtForceTorque()
    sc.addDynamicEffector(ext)
    ext.cmdForceBodyInMsg.subscribeTo(aero.cmdForceBodyOutMsg)
    ext.cmdTorqueInMsg.subscribeTo(aero.cmdTorqueOutMsg)
    sim.AddModelToTask(task, aero, 100)  # before the spacecraft: forces of the step's start
    sim.AddModelToTask(task, ext)

Frames and assumptions:

* Basilisk's body frame B has the mesh frame's axes (x forward, y left, z up, the CAD frame);
  the mesh frame's origin sits at `r_mesh_B` in B (default B is the mesh origin). fmfray's body
  frame (x forward, y right, z down) is B with y and z negated (docs/physics.md §1).
* Basilisk's inertial frame N is the Earth-centred inertial frame of date (x to the equinox,
  z the rotation axis). The Earth turns at `OMEGA_EARTH` with the Greenwich angle of
  `orbit::gmst` (Meeus eq. 12.4); the atmosphere co-rotates (`co_rotation`).
* The position is converted to WGS-84 geodetic latitude, longitude and altitude for
  NRLMSISE-00; the state used is point B's (`r_BN_N`, `v_BN_N`).
* With a table the coefficients are those at the table's speed ratio; `mesh=` evaluates the
  panel method at every step's own speed ratio `V/sqrt(2kT/m̄)` (slower: one sweep per step).
* No rotational damping (the flow is evaluated at the body's attitude only; terms O(ωL/V)).
"""

from __future__ import annotations

import datetime as _dt
import math
from typing import Any, Mapping, Sequence

import numpy as np

from . import _fmfray
from ._fmfray import Table, env, sweep

try:
    from Basilisk.architecture import messaging, sysModel
except ImportError as e:  # pragma: no cover - exercised only without Basilisk
    raise ImportError(
        "fmfray.basilisk needs Basilisk: pip install bsk (tested with bsk 2.12.1)"
    ) from e

R_EARTH, MU_EARTH, OMEGA_EARTH, WGS84_F = _fmfray._earth()

_UNIX_EPOCH = _dt.datetime(1970, 1, 1, tzinfo=_dt.timezone.utc)


def julian_date(t: _dt.datetime) -> float:
    """Julian Date (UT) of an aware UTC datetime."""
    return 2440587.5 + (t - _UNIX_EPOCH).total_seconds() / 86400.0


def gmst(t: _dt.datetime) -> float:
    """Greenwich mean sidereal time [rad] (fmfray's `orbit::gmst`)."""
    return _fmfray._gmst(julian_date(t))


def geodetic(r_ecef: Sequence[float]) -> tuple[float, float, float]:
    """WGS-84 geodetic latitude [deg], longitude [deg east] and altitude [km] of an Earth-fixed
    position [m] (Bowring's iteration to 1e-12 rad)."""
    x, y, z = (float(v) for v in r_ecef)
    a, f = R_EARTH, WGS84_F
    e2 = f * (2.0 - f)
    p = math.hypot(x, y)
    lon = math.degrees(math.atan2(y, x))

    def height(lat: float) -> tuple[float, float]:
        """Prime-vertical radius and height at latitude `lat` (by z near the poles)."""
        n = a / math.sqrt(1.0 - e2 * math.sin(lat) ** 2)
        if abs(lat) < math.radians(89.0):
            return n, p / math.cos(lat) - n
        return n, z / math.sin(lat) - n * (1.0 - e2)

    lat = math.atan2(z, p * (1.0 - e2))
    for _ in range(10):
        n, h = height(lat)
        lat, previous = math.atan2(z, p * (1.0 - e2 * n / (n + h))), lat
        if abs(lat - previous) < 1e-12:
            break
    return math.degrees(lat), lon, height(lat)[1] / 1e3


def mrp_to_dcm(sigma: Sequence[float]) -> np.ndarray:
    """The direction-cosine matrix [BN] of the modified Rodrigues parameters σ_BN (Schaub &
    Junkins 2018, eq. 3.154): `v_B = [BN] v_N`."""
    s = np.asarray(sigma, dtype=float)
    s2 = float(s @ s)
    sx = np.array([[0.0, -s[2], s[1]], [s[2], 0.0, -s[0]], [-s[1], s[0], 0.0]])
    return np.eye(3) + (8.0 * sx @ sx - 4.0 * (1.0 - s2) * sx) / (1.0 + s2) ** 2


def flow_angles(v_body_mesh: Sequence[float]) -> tuple[float, float, float]:
    """α, β [deg] and speed [m/s] of the body's velocity through the air given in the mesh
    (Basilisk body) frame: in fmfray's body frame the body moves along
    `(cos α cos β, sin β, sin α cos β)` (docs/physics.md §1)."""
    vx, vy, vz = float(v_body_mesh[0]), -float(v_body_mesh[1]), -float(v_body_mesh[2])
    v = math.sqrt(vx * vx + vy * vy + vz * vz)
    return math.degrees(math.atan2(vz, vx)), math.degrees(math.asin(vy / v)), v


def _utc(epoch: str | _dt.datetime) -> _dt.datetime:
    t = epoch if isinstance(epoch, _dt.datetime) else _dt.datetime.fromisoformat(str(epoch))
    return t.replace(tzinfo=_dt.timezone.utc) if t.tzinfo is None else t.astimezone(_dt.timezone.utc)


class Aerodynamics(sysModel.SysModel):
    """Basilisk module: fmfray's force and torque on the spacecraft every step (module docs).

    `table`: an `fmfray.Table` over α × β (moments about `ref_point`); or `mesh` (a path or an
    `fmfray.Mesh`) with `sweep` the keywords of `fmfray.sweep` (model, accommodation, materials,
    aref, lref, …; the flow's velocity, temperature and molar mass come from each step).
    `ref_point` [m, mesh frame]: the point the table's moments are about (the sweep's
    `ref_point`). `r_mesh_B` [m]: the mesh origin in Basilisk's body frame. `epoch`: UTC at
    simulation time 0 (ISO 8601). `atmosphere`: `fmfray.env` keywords for the solar and
    geomagnetic drivers (`f107`, `f107a`, `ap` or `activity`; default the embedded record of
    the date). `hinge_deg`: a fixed hinge angle for a table with a hinge axis. `record`: keep
    every step's inputs and outputs in `history` (for checks and plots).
    """

    def __init__(
        self,
        table: Table | None = None,
        *,
        mesh: Any = None,
        sweep_keywords: Mapping[str, Any] | None = None,
        ref_point: Sequence[float] = (0.0, 0.0, 0.0),
        r_mesh_B: Sequence[float] = (0.0, 0.0, 0.0),
        epoch: str | _dt.datetime = "2014-06-01T00:00:00",
        atmosphere: Mapping[str, Any] | None = None,
        co_rotation: bool = True,
        hinge_deg: float | None = None,
        record: bool = False,
    ):
        super().__init__()
        if (table is None) == (mesh is None):
            raise ValueError("Aerodynamics: give either table (an fmfray.Table) or mesh (panel method)")
        if table is not None and not isinstance(table, Table):
            raise TypeError(f"Aerodynamics: table must be an fmfray.Table, not {type(table).__name__}")
        self.table = table
        self.mesh = mesh
        self.sweep_keywords = dict(sweep_keywords or {})
        for k in ("velocity", "t_inf", "molar_mass", "speed_ratio", "alpha", "beta", "ref_point", "altitude_km"):
            if k in self.sweep_keywords:
                raise ValueError(f"Aerodynamics: sweep_keywords may not set {k!r}: each step sets the flow and angles")
        self.ref_point = np.array(ref_point, dtype=float)
        self.r_mesh_B = np.array(r_mesh_B, dtype=float)
        if self.ref_point.shape != (3,) or self.r_mesh_B.shape != (3,) or not (
            np.isfinite(self.ref_point).all() and np.isfinite(self.r_mesh_B).all()
        ):
            raise ValueError("Aerodynamics: ref_point and r_mesh_B are finite (x, y, z) [m]")
        self.epoch = _utc(epoch)
        self.atmosphere = dict(atmosphere or {})
        self.co_rotation = bool(co_rotation)
        self.hinge_deg = hinge_deg
        self.record = record
        self.history: list[dict[str, Any]] = []
        self.scStateInMsg = messaging.SCStatesMsgReader()
        self.cmdForceBodyOutMsg = messaging.CmdForceBodyMsg()
        self.cmdTorqueOutMsg = messaging.CmdTorqueBodyMsg()
        self._force = messaging.CmdForceBodyMsgPayload()
        self._torque = messaging.CmdTorqueBodyMsgPayload()

    def Reset(self, CurrentSimNanos):  # noqa: N802 - Basilisk's name
        if not self.scStateInMsg.isLinked():
            raise RuntimeError("fmfray.basilisk.Aerodynamics: scStateInMsg is not linked (subscribe it to the spacecraft's scStateOutMsg)")
        self.cmdForceBodyOutMsg.write(messaging.CmdForceBodyMsgPayload(), CurrentSimNanos, self.moduleID)
        self.cmdTorqueOutMsg.write(messaging.CmdTorqueBodyMsgPayload(), CurrentSimNanos, self.moduleID)

    def UpdateState(self, CurrentSimNanos):  # noqa: N802 - Basilisk's name
        st = self.scStateInMsg()
        t = CurrentSimNanos * 1e-9
        force, torque, info = self.loads(st.r_BN_N, st.v_BN_N, st.sigma_BN, t)
        self._force.forceRequestBody = [float(v) for v in force]
        self._torque.torqueRequestBody = [float(v) for v in torque]
        self.cmdForceBodyOutMsg.write(self._force, CurrentSimNanos, self.moduleID)
        self.cmdTorqueOutMsg.write(self._torque, CurrentSimNanos, self.moduleID)
        if self.record:
            self.history.append(info)

    def loads(self, r_N, v_N, sigma_BN, t_s: float):
        """The force [N] and torque about B [N·m] in Basilisk's body frame at position `r_N` [m],
        velocity `v_N` [m/s] (inertial), attitude `sigma_BN` (MRP) and time `t_s` [s] after the
        epoch; with a dict of everything in between (angles, density, q, coefficients)."""
        r = np.array(r_N, dtype=float)
        v = np.array(v_N, dtype=float)
        when = self.epoch + _dt.timedelta(seconds=float(t_s))
        theta = gmst(when)
        c, s = math.cos(theta), math.sin(theta)
        r_ecef = np.array([c * r[0] + s * r[1], -s * r[0] + c * r[1], r[2]])
        lat, lon, h_km = geodetic(r_ecef)
        w = np.array([0.0, 0.0, OMEGA_EARTH if self.co_rotation else 0.0])
        v_rel_N = v - np.cross(w, r)
        dcm = mrp_to_dcm(sigma_BN)
        alpha, beta, speed = flow_angles(dcm @ v_rel_N)
        atm = env(altitude_km=h_km, lat=lat, lon=lon, date=when.replace(tzinfo=None).isoformat(), **self.atmosphere)
        rho, t_inf, mbar = float(atm["rho_kg_m3"][0]), float(atm["t_k"][0]), float(atm["mbar_g_mol"][0])
        q = 0.5 * rho * speed * speed
        if self.table is not None:
            e = self.table.eval(alpha, beta, self.hinge_deg)
            cf = np.array([e["cx"][0], e["cy"][0], e["cz"][0]])
            cm = np.array([e["cmx"][0], e["cmy"][0], e["cmz"][0]])
            aref, lref = self.table.aref_m2, self.table.lref_m
        else:
            row = sweep(self.mesh, alpha=[alpha], beta=[beta], velocity=speed, t_inf=t_inf, molar_mass=mbar,
                        ref_point=tuple(self.ref_point), **self.sweep_keywords)
            cf = np.array([row["cx"][0], row["cy"][0], row["cz"][0]])
            cm = np.array([row["cmx"][0], row["cmy"][0], row["cmz"][0]])
            aref, lref = float(row["aref_m2"][0]), float(row["lref_m"][0])
        flip = np.array([1.0, -1.0, -1.0])  # fmfray body axes → mesh (Basilisk B) axes
        force = q * aref * cf * flip
        torque_ref = q * aref * lref * cm * flip
        torque = torque_ref + np.cross(self.r_mesh_B + self.ref_point, force)
        info = {
            "t_s": float(t_s), "r_N": r, "v_N": v, "sigma_BN": np.array(sigma_BN, dtype=float),
            "v_rel_N": v_rel_N, "lat_deg": lat, "lon_deg": lon, "altitude_km": h_km,
            "alpha_deg": alpha, "beta_deg": beta, "speed_m_s": speed, "rho_kg_m3": rho,
            "t_inf_k": t_inf, "mbar_g_mol": mbar, "q_pa": q, "aref_m2": aref, "lref_m": lref,
            "cf_body": cf, "cm_body": cm, "force_B": force, "torque_B": torque,
        }
        return force, torque, info
