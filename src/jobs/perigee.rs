//! One perigee pass of a transfer orbit (`fmfray perigee`, `fmfray.perigee`; docs/physics.md
//! §9.2), flown at the nominal attitude and along the optimal manoeuvre that dumps the wheels'
//! momentum, with its CSV history, JSON summary and text report. [`PerigeeSpec`] holds the
//! inputs as a user gives them (km, degrees, deg/s, mesh-frame axes); [`PerigeeJob::new`] makes
//! every check and converts them to SI and radians in the body frame; [`PerigeeJob::run`] solves.

use glam::{DMat3, DVec3};
use std::path::PathBuf;

use super::Progress;
use crate::error::{Error, Result};
use crate::optimal::{Mesh, Ripopt, SolverSettings};
use crate::stability::pass::EllipticOrbit;
use crate::stability::perigee::{
    AeroModel, ArrayAngle, Cost, Ends, FreeArray, HistoryRow, Manoeuvre, ManoeuvreResult, Pass,
    PassConditions, Spacecraft, Wheels,
};
use crate::table::AeroTable;

/// The wheel set.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum WheelLayout {
    /// Three wheels on the body axes.
    Orthogonal,
    /// Four wheels about body z at `pyramid_deg` from the x–y plane.
    Pyramid,
}

impl WheelLayout {
    /// The name, as the command line spells it.
    pub fn name(self) -> &'static str {
        match self {
            Self::Orthogonal => "orthogonal",
            Self::Pyramid => "pyramid",
        }
    }
}

impl std::str::FromStr for WheelLayout {
    type Err = Error;
    fn from_str(s: &str) -> Result<Self> {
        match s {
            "orthogonal" => Ok(Self::Orthogonal),
            "pyramid" => Ok(Self::Pyramid),
            _ => Err(Error::parameter("wheels", s, "orthogonal or pyramid")),
        }
    }
}

/// How the arrays move through the pass.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum ArrayMode {
    /// Held at `array_angle`.
    Fixed,
    /// Free: the angle a state, its rate a control (the table needs a hinge axis).
    Free,
}

impl ArrayMode {
    /// The name, as the command line spells it.
    pub fn name(self) -> &'static str {
        match self {
            Self::Fixed => "fixed",
            Self::Free => "free",
        }
    }
}

impl std::str::FromStr for ArrayMode {
    type Err = Error;
    fn from_str(s: &str) -> Result<Self> {
        match s {
            "fixed" => Ok(Self::Fixed),
            "free" => Ok(Self::Free),
            _ => Err(Error::parameter("array", s, "fixed or free")),
        }
    }
}

/// The name of a cost, as the command line spells it.
pub fn cost_name(c: Cost) -> &'static str {
    match c {
        Cost::Final => "final",
        Cost::Integral => "integral",
        Cost::Peak => "peak",
        Cost::Effort => "effort",
    }
}

/// A perigee pass to fly: every input as a user gives it. [`PerigeeJob::new`] checks it.
#[derive(Clone, Debug)]
pub struct PerigeeSpec {
    /// The aerodynamics: a table (`fmfray table build`, .json) or a database CSV (sweep or
    /// tpmc) over α, β and optionally the arrays' hinge angle, moments about the centre of mass.
    pub database: PathBuf,
    /// Perigee altitude \[km\] over the equatorial radius (≥ 80).
    pub perigee_km: f64,
    /// Apogee altitude \[km\] (≥ perigee).
    pub apogee_km: f64,
    /// Inclination \[deg\], 0–180.
    pub inclination: f64,
    /// Right ascension of the ascending node \[deg\].
    pub raan: f64,
    /// Argument of perigee \[deg\].
    pub arg_perigee: f64,
    /// The pass is the arc below this altitude \[km\] (up to 1000).
    pub ceiling_km: f64,
    /// The perigee epoch, ISO 8601 UTC (the Sun, the Earth's turn, NRLMSISE-00's drivers).
    pub date: String,
    /// F10.7 of the previous day \[sfu\] (all three indices or none: the embedded record).
    pub f107: Option<f64>,
    /// 81-day mean F10.7 \[sfu\].
    pub f107a: Option<f64>,
    /// Daily Ap.
    pub ap: Option<f64>,
    /// Inertia about the centre of mass, body axes \[kg·m²\]: `IXX, IYY, IZZ` or `IXX, IYY, IZZ,
    /// IXY, IXZ, IYZ` with products `I_xy = ∫xy dm` (the tensor's off-diagonal entries are
    /// `−I_xy`).
    pub inertia: Vec<f64>,
    /// The wheel set.
    pub wheels: WheelLayout,
    /// The pyramid's wheel elevation from the x–y plane \[deg\].
    pub pyramid_deg: f64,
    /// Momentum limit per wheel \[N·m·s\].
    pub wheel_momentum: f64,
    /// Torque limit per wheel \[N·m\].
    pub wheel_torque: f64,
    /// Wheel momenta at entry \[N·m·s\], one per wheel (default: zero).
    pub wheel_h0: Option<Vec<f64>>,
    /// What to minimise.
    pub cost: Cost,
    /// Weight of the control-effort term added to the final/integral/peak costs.
    pub effort_weight: f64,
    /// Body-rate limit per axis \[deg/s\].
    pub rate_max: f64,
    /// The arrays fixed or free.
    pub array: ArrayMode,
    /// The array angle \[deg\]: held (fixed) or at entry (free).
    pub array_angle: f64,
    /// Free array: the angle's range `(lo, hi)` \[deg\] (default: the table's hinge range).
    pub array_range: Option<(f64, f64)>,
    /// Free array: the most rate \[deg/s\].
    pub array_rate: f64,
    /// Free array: the hinge axis (mesh frame, the table's hinge sense).
    pub array_axis: Option<DVec3>,
    /// Free array: the cells' normal at angle 0 (mesh frame, ⟂ `array_axis`).
    pub sun_face: Option<DVec3>,
    /// Free array: the largest Sun incidence on the cells in sunlight \[deg\], 0–180 (≥ 180: no
    /// constraint).
    pub sun_max_deg: f64,
    /// The aerodynamic torque on.
    pub aero: bool,
    /// The gravity-gradient torque on.
    pub gravity_gradient: bool,
    /// Collocation intervals, 1–1000.
    pub intervals: usize,
    /// Legendre–Gauss points per interval, 1–40.
    pub nodes: usize,
    /// NLP tolerance, in (0, 0.01).
    pub tol: f64,
    /// The most NLP iterations.
    pub max_iter: usize,
}

impl PerigeeSpec {
    /// Refuses an input that shapes nothing in this pass (the pyramid's elevation with
    /// orthogonal wheels, a free array's inputs with fixed arrays), and checks the numbers of
    /// those that do, so that none is accepted and ignored.
    fn check_applies(&self) -> Result<()> {
        let d = Self::new("", Vec::new());
        if self.wheels == WheelLayout::Orthogonal
            && self.pyramid_deg.to_bits() != d.pyramid_deg.to_bits()
        {
            return Err(Error::parameter(
                "pyramid_deg",
                self.pyramid_deg,
                "`wheels` pyramid as well (the pyramid's elevation; orthogonal wheels have none)",
            ));
        }
        if self.wheels == WheelLayout::Pyramid
            && !(self.pyramid_deg > 0.0 && self.pyramid_deg < 90.0)
        {
            return Err(Error::parameter(
                "pyramid_deg",
                self.pyramid_deg,
                "the wheels' elevation from the x–y plane, 0 < deg < 90",
            ));
        }
        match self.array {
            ArrayMode::Fixed => {
                let free_only = [
                    (
                        "array_range",
                        self.array_range.is_some(),
                        format!("{:?}", self.array_range),
                    ),
                    (
                        "array_axis",
                        self.array_axis.is_some(),
                        format!("{:?}", self.array_axis.map(|v| v.to_array())),
                    ),
                    (
                        "sun_face",
                        self.sun_face.is_some(),
                        format!("{:?}", self.sun_face.map(|v| v.to_array())),
                    ),
                    (
                        "array_rate",
                        self.array_rate.to_bits() != d.array_rate.to_bits(),
                        self.array_rate.to_string(),
                    ),
                    (
                        "sun_max_deg",
                        self.sun_max_deg.to_bits() != d.sun_max_deg.to_bits(),
                        self.sun_max_deg.to_string(),
                    ),
                ];
                if let Some((name, _, v)) = free_only.iter().find(|f| f.1) {
                    return Err(Error::parameter(
                        name,
                        v,
                        "`array` free as well (a fixed array has no range, axis, face, rate or Sun limit)",
                    ));
                }
            }
            ArrayMode::Free => {
                if !(self.array_rate.is_finite() && self.array_rate > 0.0) {
                    return Err(Error::parameter(
                        "array_rate",
                        self.array_rate,
                        "the arrays' largest rate in deg/s, > 0",
                    ));
                }
            }
        }
        Ok(())
    }

    /// A pass of the table `database` for a body of `inertia` with the command line's defaults:
    /// a 250 km × GEO transfer at 27°, three orthogonal wheels of 50 N·m·s and 0.2 N·m, the
    /// final momentum as cost, fixed arrays at 0°, 50 intervals of 8 points.
    pub fn new(database: impl Into<PathBuf>, inertia: Vec<f64>) -> Self {
        Self {
            database: database.into(),
            perigee_km: 250.0,
            apogee_km: 35_786.0,
            inclination: 27.0,
            raan: 0.0,
            arg_perigee: 0.0,
            ceiling_km: 500.0,
            date: "2024-03-20T12:00:00Z".into(),
            f107: None,
            f107a: None,
            ap: None,
            inertia,
            wheels: WheelLayout::Orthogonal,
            pyramid_deg: 35.26,
            wheel_momentum: 50.0,
            wheel_torque: 0.2,
            wheel_h0: None,
            cost: Cost::Final,
            effort_weight: 1e-3,
            rate_max: 0.5,
            array: ArrayMode::Fixed,
            array_angle: 0.0,
            array_range: None,
            array_rate: 1.0,
            array_axis: None,
            sun_face: None,
            sun_max_deg: 90.0,
            aero: true,
            gravity_gradient: true,
            intervals: 50,
            nodes: 8,
            tol: 1e-8,
            max_iter: 500,
        }
    }
}

/// A checked perigee pass (SI, radians, body frame), ready to solve. A `PerigeeJob` that exists
/// is valid, whoever built it: only [`PerigeeJob::new`] makes one.
pub struct PerigeeJob {
    table: AeroTable,
    orbit: EllipticOrbit,
    ceiling_m: f64,
    date: String,
    indices: Option<(f64, f64, f64)>,
    inertia: DMat3,
    wheels: Wheels,
    h0: Vec<f64>,
    cost: Cost,
    effort_weight: f64,
    rate_max: f64,
    array: ArrayAngle,
    aero: bool,
    gravity_gradient: bool,
    mesh: Mesh,
    tol: f64,
    max_iter: usize,
    inputs: serde_json::Value,
}

/// A unit direction from a mesh-frame vector, in the body frame.
fn direction(field: &str, v: Option<DVec3>, what: &str) -> Result<DVec3> {
    let v = v.ok_or_else(|| Error::parameter(field, "(none)", what))?;
    let b = crate::frames::mesh_to_body(v);
    if !b.is_finite() || b.length() == 0.0 {
        return Err(Error::parameter(field, format!("{:?}", v.to_array()), what));
    }
    Ok(b.normalize())
}

impl PerigeeJob {
    /// Checks `spec`, reads the table and sets the pass up.
    pub fn new(spec: PerigeeSpec) -> Result<Self> {
        let s = &spec;
        s.check_applies()?;
        let table = super::table::load_table(&s.database)?;
        let orbit = EllipticOrbit::from_altitudes(
            s.perigee_km * 1e3,
            s.apogee_km * 1e3,
            s.inclination.to_radians(),
            s.raan.to_radians(),
            s.arg_perigee.to_radians(),
        )?;
        if !(s.ceiling_km.is_finite() && s.ceiling_km <= 1000.0) {
            return Err(Error::parameter(
                "ceiling_km",
                s.ceiling_km,
                "an altitude up to 1000 km (NRLMSISE-00's range; the torques above are negligible)",
            ));
        }
        let inertia = match s.inertia.as_slice() {
            [x, y, z] if s.inertia.iter().all(|v| v.is_finite()) => {
                DMat3::from_diagonal(DVec3::new(*x, *y, *z))
            }
            // Products of inertia I_xy = ∫xy dm: the tensor's off-diagonal entries are −I_xy.
            [x, y, z, xy, xz, yz] if s.inertia.iter().all(|v| v.is_finite()) => DMat3::from_cols(
                DVec3::new(*x, -xy, -xz),
                DVec3::new(-xy, *y, -yz),
                DVec3::new(-xz, -yz, *z),
            ),
            _ => {
                return Err(Error::parameter(
                    "inertia",
                    format!("{:?}", s.inertia),
                    "IXX,IYY,IZZ[,IXY,IXZ,IYZ] in kg·m² (body axes, about the centre of mass)",
                ))
            }
        };
        let wheels = match s.wheels {
            WheelLayout::Orthogonal => Wheels::orthogonal(s.wheel_momentum, s.wheel_torque)?,
            WheelLayout::Pyramid => {
                Wheels::pyramid(s.pyramid_deg.to_radians(), s.wheel_momentum, s.wheel_torque)?
            }
        };
        // Its length and the wheels' limit are checked with the manoeuvre
        // (`stability::perigee::Manoeuvre::check`, before any work in `run`).
        let h0 = s.wheel_h0.clone().unwrap_or_else(|| vec![0.0; wheels.n()]);
        let array = match s.array {
            ArrayMode::Fixed => ArrayAngle::Fixed(s.array_angle.to_radians()),
            ArrayMode::Free => {
                let hinge = table.axes.get(2).ok_or_else(|| {
                    Error::parameter(
                        "array",
                        "free",
                        &format!(
                            "a table with a hinge axis ({} has only {}): sweep with `hinges`",
                            s.database.display(),
                            table
                                .axes
                                .iter()
                                .map(|x| x.name.as_str())
                                .collect::<Vec<_>>()
                                .join(", ")
                        ),
                    )
                })?;
                let range = match s.array_range {
                    None => (hinge.knots[0], *hinge.knots.last().expect("knots")),
                    Some((lo, hi)) if lo.is_finite() && hi.is_finite() && lo < hi => {
                        (lo.to_radians(), hi.to_radians())
                    }
                    Some((lo, hi)) => {
                        return Err(Error::parameter(
                            "array_range",
                            format!("{lo}:{hi}"),
                            "LO:HI in degrees, LO < HI",
                        ))
                    }
                };
                let axis = direction(
                    "array_axis",
                    s.array_axis,
                    "the hinge axis X,Y,Z (mesh frame)",
                )?;
                let normal = direction(
                    "sun_face",
                    s.sun_face,
                    "the cells' normal X,Y,Z at angle 0 (mesh frame)",
                )?;
                if normal.dot(axis).abs() > 1e-6 {
                    return Err(Error::parameter(
                        "sun_face",
                        format!("{:?}", s.sun_face.unwrap_or_default().to_array()),
                        "a normal at right angles to `array_axis`",
                    ));
                }
                if !(s.sun_max_deg.is_finite() && (0.0..=180.0).contains(&s.sun_max_deg)) {
                    return Err(Error::parameter(
                        "sun_max_deg",
                        s.sun_max_deg,
                        "0 to 180 degrees",
                    ));
                }
                ArrayAngle::Free {
                    array: FreeArray {
                        axis,
                        normal,
                        range,
                        rate_max: s.array_rate.to_radians(),
                        sun_floor: if s.sun_max_deg >= 180.0 {
                            -2.0
                        } else {
                            s.sun_max_deg.to_radians().cos()
                        },
                    },
                    start: s.array_angle.to_radians(),
                }
            }
        };
        if !(1..=1000).contains(&s.intervals) || !(1..=40).contains(&s.nodes) {
            return Err(Error::parameter(
                "intervals/nodes",
                format!("{}/{}", s.intervals, s.nodes),
                "1 to 1000 intervals of 1 to 40 Legendre–Gauss points",
            ));
        }
        if !(s.tol.is_finite() && s.tol > 0.0 && s.tol < 1e-2) {
            return Err(Error::parameter("tol", s.tol, "a tolerance in (0, 0.01)"));
        }
        let indices = match (s.f107, s.f107a, s.ap) {
            (Some(f), Some(fa), Some(ap)) => Some((f, fa, ap)),
            (None, None, None) => None,
            _ => {
                return Err(Error::parameter(
                    "f107/f107a/ap",
                    "(some)",
                    "all three solar indices together, or none",
                ))
            }
        };
        let v3 = |v: Option<DVec3>| v.map(|v| v.to_array());
        let inputs = serde_json::json!({
            "database": s.database.display().to_string(),
            "table_axes": table.axes.iter().map(|x| &x.name).collect::<Vec<_>>(),
            "perigee_km": s.perigee_km, "apogee_km": s.apogee_km, "inclination_deg": s.inclination,
            "raan_deg": s.raan, "arg_perigee_deg": s.arg_perigee, "ceiling_km": s.ceiling_km,
            "date": s.date, "indices": indices.map(|i| [i.0, i.1, i.2]),
            "inertia_kgm2": inertia.to_cols_array_2d(), "wheels": s.wheels.name(),
            "wheel_axes_body": wheels.axes.iter().map(|x| x.to_array()).collect::<Vec<_>>(),
            "wheel_momentum_nms": s.wheel_momentum, "wheel_torque_nm": s.wheel_torque,
            "wheel_h0_nms": h0, "cost": cost_name(s.cost), "effort_weight": s.effort_weight,
            "rate_max_deg_s": s.rate_max, "array": s.array.name(), "array_angle_deg": s.array_angle,
            "array_range_deg": s.array_range.map(|(a, b)| [a, b]), "array_rate_deg_s": s.array_rate,
            "array_axis": v3(s.array_axis), "sun_face": v3(s.sun_face), "sun_max_deg": s.sun_max_deg,
            "aero": s.aero, "gravity_gradient": s.gravity_gradient,
            "intervals": s.intervals, "nodes": s.nodes, "tol": s.tol,
        });
        Ok(Self {
            table,
            orbit,
            ceiling_m: s.ceiling_km * 1e3,
            date: s.date.clone(),
            indices,
            inertia,
            wheels,
            h0,
            cost: s.cost,
            effort_weight: s.effort_weight,
            rate_max: s.rate_max.to_radians(),
            array,
            aero: s.aero,
            gravity_gradient: s.gravity_gradient,
            mesh: Mesh::uniform(s.intervals, s.nodes),
            tol: s.tol,
            max_iter: s.max_iter,
            inputs,
        })
    }

    /// The inputs as the JSON records them.
    pub fn inputs(&self) -> &serde_json::Value {
        &self.inputs
    }

    /// Flies the nominal pass and solves the optimal manoeuvre.
    pub fn run(&self, progress: &dyn Progress) -> Result<PerigeeRun> {
        let job = self;
        let start = std::time::Instant::now();
        let (y, mo, d, hh, mi, sec) = crate::environment::parse_date(&job.date)?;
        let jd = crate::environment::sun::julian_date(y, mo, d, hh, mi, sec);
        let sun = crate::environment::sun::sun_position(jd).direction();
        let gmst0 = crate::stability::orbit::gmst(jd);
        let density = |_t: f64, h: f64, lat: f64, lon: f64| -> Result<f64> {
            let inputs = crate::environment::EnvInputs {
                altitude_km: h / 1e3,
                date: Some(job.date.clone()),
                latitude_deg: lat.to_degrees(),
                longitude_deg: (lon.to_degrees() + 180.0).rem_euclid(360.0) - 180.0,
                f107: job.indices.map(|i| i.0),
                f107a: job.indices.map(|i| i.1),
                ap: job.indices.map(|i| i.2),
                inclination_deg: None,
                arg_latitude_deg: 0.0,
            };
            Ok(crate::environment::compute(&inputs)?.density)
        };
        let pass = Pass::new(job.orbit, job.ceiling_m, gmst0, sun, &density)?;
        let craft = Spacecraft {
            inertia: job.inertia,
            wheels: job.wheels.clone(),
            aero: job.aero.then_some(AeroModel { table: &job.table }),
            gravity_gradient: job.gravity_gradient,
        };
        let m = Manoeuvre {
            craft: &craft,
            pass: &pass,
            cost: job.cost,
            effort_weight: job.effort_weight,
            h0: job.h0.clone(),
            rate_max: job.rate_max,
            array: job.array,
            ends: Ends::nominal(&pass),
        };
        let settings = SolverSettings {
            tol: job.tol,
            max_iter: job.max_iter,
            progress: progress.wants_notes(),
        };
        let mut optimal = m.solve(job.mesh.clone(), &Ripopt, &settings)?;
        let nominal = std::mem::take(&mut optimal.nominal);
        let (t0, tf) = pass.span();
        let q_peak = (0..=400)
            .map(|k| pass.at(t0 + (tf - t0) * k as f64 / 400.0).q_dyn)
            .fold(0.0, f64::max);
        Ok(PerigeeRun {
            optimal,
            nominal,
            span: (t0, tf),
            q_peak,
            limits: (job.wheels.h_max, job.wheels.tau_max),
            axes: job.wheels.axes.iter().map(|a| a.to_array()).collect(),
            inputs: job.inputs.clone(),
            seconds: start.elapsed().as_secs_f64(),
        })
    }
}

/// A finished run.
pub struct PerigeeRun {
    /// The optimal manoeuvre.
    pub optimal: ManoeuvreResult,
    /// The nominal pass (wheels holding the orbital pointing).
    pub nominal: Vec<HistoryRow>,
    /// Entry and exit times from perigee \[s\].
    pub span: (f64, f64),
    /// Peak dynamic pressure \[Pa\].
    pub q_peak: f64,
    /// The wheels' limits \[N·m·s, N·m\].
    pub limits: (f64, f64),
    /// Wheel spin axes (body).
    pub axes: Vec<[f64; 3]>,
    /// Inputs as given.
    pub inputs: serde_json::Value,
    /// Wall time of the whole run \[s\].
    pub seconds: f64,
}

fn norm(v: &[f64]) -> f64 {
    v.iter().map(|x| x * x).sum::<f64>().sqrt()
}

fn peak(rows: &[HistoryRow]) -> f64 {
    rows.iter()
        .flat_map(|r| r.h_nms.iter())
        .fold(0.0f64, |a, h| a.max(h.abs()))
}

/// The body-axis wheel momentum `A h_w` of a row \[N·m·s\].
fn body(axes: &[[f64; 3]], h: &[f64]) -> [f64; 3] {
    let mut b = DVec3::ZERO;
    for (a, &v) in axes.iter().zip(h) {
        b += DVec3::from_array(*a) * v;
    }
    b.to_array()
}

impl PerigeeRun {
    /// The picture of the pass: wheel momentum (optimal, and nominal by name), the attitude from
    /// the orbital frame, the flow angles and the array angle, stacked, under `title`.
    pub fn chart<'a>(&self, title: &'a str) -> crate::plot::charts::Stacked<'a> {
        use crate::plot::charts::LinePlot;
        let run = self;
        let o = &run.optimal.rows;
        let n = run.axes.len();
        let mut h: Vec<(String, Vec<(f64, f64)>)> = (0..n)
            .map(|k| {
                (
                    format!("wheel {} optimal", k + 1),
                    o.iter().map(|r| (r.t_s, r.h_nms[k])).collect(),
                )
            })
            .collect();
        h.extend((0..n).map(|k| {
            (
                format!("wheel {} nominal attitude", k + 1),
                run.nominal
                    .iter()
                    .step_by(10)
                    .map(|r| (r.t_s, r.h_nms[k]))
                    .collect(),
            )
        }));
        let euler = ["roll", "pitch", "yaw"]
            .iter()
            .enumerate()
            .map(|(i, nm)| {
                (
                    nm.to_string(),
                    o.iter().map(|r| (r.t_s, r.euler_deg[i])).collect(),
                )
            })
            .collect();
        let angles = vec![
            (
                "α".to_string(),
                o.iter().map(|r| (r.t_s, r.alpha_deg)).collect(),
            ),
            (
                "β".to_string(),
                o.iter().map(|r| (r.t_s, r.beta_deg)).collect(),
            ),
            (
                "array".to_string(),
                o.iter().map(|r| (r.t_s, r.array_deg)).collect(),
            ),
        ];
        crate::plot::charts::Stacked(vec![
            LinePlot {
                title,
                x_label: "time from perigee [s]",
                y_label: "wheel momentum [N·m·s]",
                series: h,
                markers: false,
                vlines: Vec::new(),
                bands: None,
            },
            LinePlot {
                title: "optimal attitude from the orbital frame (3-2-1)",
                x_label: "time from perigee [s]",
                y_label: "angle [deg]",
                series: euler,
                markers: false,
                vlines: Vec::new(),
                bands: None,
            },
            LinePlot {
                title: "flow angles and array angle",
                x_label: "time from perigee [s]",
                y_label: "angle [deg]",
                series: angles,
                markers: false,
                vlines: Vec::new(),
                bands: None,
            },
        ])
    }

    /// The optimal history as CSV (one row per collocation state point).
    pub fn csv(&self) -> String {
        let n = self.axes.len();
        let mut head: Vec<String> = [
            "t_s",
            "altitude_km",
            "q_pa",
            "q0",
            "q1",
            "q2",
            "q3",
            "roll_deg",
            "pitch_deg",
            "yaw_deg",
            "wx_deg_s",
            "wy_deg_s",
            "wz_deg_s",
        ]
        .iter()
        .map(|s| s.to_string())
        .collect();
        head.extend((1..=n).map(|k| format!("h{k}_nms")));
        head.extend((1..=n).map(|k| format!("tau{k}_nm")));
        head.extend(
            [
                "array_deg",
                "alpha_deg",
                "beta_deg",
                "aero_x_nm",
                "aero_y_nm",
                "aero_z_nm",
                "gg_x_nm",
                "gg_y_nm",
                "gg_z_nm",
            ]
            .iter()
            .map(|s| s.to_string()),
        );
        let free = self.optimal.rows[0].sun_incidence_deg.is_some();
        if free {
            head.extend(["sunlit".to_string(), "sun_incidence_deg".to_string()]);
        }
        let mut out = head.join(",") + "\n";
        for r in &self.optimal.rows {
            let mut v: Vec<f64> = vec![r.t_s, r.altitude_km, r.q_dyn_pa];
            v.extend(r.q);
            v.extend(r.euler_deg);
            v.extend(r.w_deg_s);
            v.extend(&r.h_nms);
            v.extend(&r.tau_nm);
            v.extend([r.array_deg, r.alpha_deg, r.beta_deg]);
            v.extend(r.aero_nm);
            v.extend(r.gravity_nm);
            if let Some(i) = r.sun_incidence_deg {
                v.extend([r.sunlit as u8 as f64, i]);
            }
            out += &v
                .iter()
                .map(|x| format!("{x:.10e}"))
                .collect::<Vec<_>>()
                .join(",");
            out.push('\n');
        }
        out
    }

    /// The summary (JSON): cost, momentum at exit and dumped per axis, peaks against the limit,
    /// the nominal pass beside it, active constraints, KKT residuals, re-propagation and time.
    pub fn summary(&self) -> serde_json::Value {
        let o = &self.optimal;
        let first = &o.rows[0];
        // Exit momentum, its norm, what left the wheels per body axis (entry − exit) and the peak.
        let block = |rows: &[HistoryRow]| {
            let (a, b) = (&rows[0], rows.last().expect("rows"));
            let (h0, h1) = (body(&self.axes, &a.h_nms), body(&self.axes, &b.h_nms));
            serde_json::json!({
                "wheel_momentum_exit_nms": b.h_nms,
                "exit_norm_nms": norm(&b.h_nms),
                "dumped_body_nms": [h0[0] - h1[0], h0[1] - h1[1], h0[2] - h1[2]],
                "peak_wheel_nms": peak(rows),
            })
        };
        serde_json::json!({
            "pass": {
                "entry_s": self.span.0,
                "exit_s": self.span.1,
                "peak_dynamic_pressure_pa": self.q_peak,
            },
            "cost": o.cost,
            "objective_scaled": o.objective,
            "accepted": o.accepted,
            "not_accepted_because": o.not_accepted_because,
            "wheel_momentum_entry_nms": first.h_nms,
            "optimal": block(&o.rows),
            "nominal": block(&self.nominal),
            "wheel_limit_nms": self.limits.0,
            "wheel_torque_limit_nm": self.limits.1,
            "active": o.active,
            "kkt": o.kkt,
            "repropagation": o.repropagation,
            "momentum_balance_error_nms": o.momentum_balance_error,
            "quaternion_norm_error": o.quaternion_norm_error,
            "solver": o.solver,
            "run_seconds": self.seconds,
        })
    }

    /// `--format json`: version, inputs, summary and the optimal rows.
    pub fn doc(&self) -> serde_json::Value {
        serde_json::json!({
            "fmfray_version": env!("CARGO_PKG_VERSION"),
            "command": "perigee",
            "inputs": self.inputs,
            "summary": self.summary(),
            "rows": self.optimal.rows,
            "nominal_rows": self.nominal,
            "multipliers": self.optimal.multipliers,
        })
    }

    /// The report for stderr.
    pub fn text(&self) -> String {
        let o = &self.optimal;
        let last = o.rows.last().expect("rows");
        let nlast = self.nominal.last().expect("rows");
        let f = |v: &[f64]| {
            v.iter()
                .map(|x| format!("{x:+.4}"))
                .collect::<Vec<_>>()
                .join(" ")
        };
        format!(
            "perigee pass {:.1} s … {:+.1} s from perigee, peak q {:.3e} Pa\n\
             wheel momentum at entry [N·m·s]: {}\n\
             nominal attitude: exit {} (|h| {:.4}), peak {:.4} of {} N·m·s\n\
             optimal ({}): exit {} (|h| {:.4}), peak {:.4}; cost {:.6e}\n\
             {}: {} iterations, {:.2} s ({}); KKT stationarity {:.1e}, primal {:.1e}; \
             re-propagation |Δh| {:.1e} N·m·s; momentum balance {:.1e} N·m·s{}\n",
            self.span.0,
            self.span.1,
            self.q_peak,
            f(&o.rows[0].h_nms),
            f(&nlast.h_nms),
            norm(&nlast.h_nms),
            peak(&self.nominal),
            self.limits.0,
            self.inputs["cost"].as_str().unwrap_or("?"),
            f(&last.h_nms),
            norm(&last.h_nms),
            peak(&o.rows),
            o.cost,
            o.solver.name,
            o.solver.iterations,
            o.solver.seconds,
            o.solver.status,
            o.kkt.stationarity,
            o.kkt.primal,
            o.repropagation.h_nms,
            o.momentum_balance_error,
            if o.accepted {
                String::new()
            } else {
                format!("\nNOT ACCEPTED: {}", o.not_accepted_because.join("; "))
            }
        )
    }
}
