//! One circular orbit flown with sun-tracking arrays (`fmfray orbit`, `fmfray.orbit`;
//! docs/physics.md §9.3): the aerodynamic torque, the momentum it builds per orbit and the drag,
//! as flown and, with offsets, beside the nominal orbit.
//!
//! Units: altitude km, angles degrees (inclination, node, offsets), local time hours; the
//! results are SI (N·m, N·m·s, N).

use super::body::{Body, BodySpec};
use super::setup::{DriveInput, LoadedMesh};
use super::Progress;
use crate::error::{Error, Result};
use crate::stability::orbit::{
    self, CircularOrbit, Night, Offsets, OrbitRun, OrbitSetup, TrackedArray,
};
use glam::DVec3;

/// Where the orbit's ascending node is.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Node {
    /// Local time of the ascending node \[h\], 0–24 (6: dawn–dusk).
    Ltan(f64),
    /// Right ascension of the ascending node \[deg\] (equatorial frame of date).
    Raan(f64),
}

/// An orbit to fly: every input, typed. [`OrbitJob::new`] checks it.
#[derive(Clone, Debug)]
pub struct OrbitSpec {
    /// The body; its atmosphere gives the orbit (`altitude_km`, `inclination` \[deg\]) and the
    /// epoch (`date`, which places the Sun), all three required.
    pub body: BodySpec,
    /// The sun-tracking arrays.
    pub track: Vec<DriveInput>,
    /// The arrays' cell-side normal at θ = 0 (mesh frame; ⟂ every hinge axis), with `track`.
    pub sun_face: Option<DVec3>,
    /// The ascending node.
    pub node: Option<Node>,
    /// The arrays' offset from sun pointing \[deg\] (times each array's sense), within ±180°.
    pub track_offset: f64,
    /// Roll offset of the attitude from the orbital frame \[deg\], within ±90°.
    pub roll_offset: f64,
    /// Pitch offset \[deg\], within ±90°.
    pub pitch_offset: f64,
    /// Yaw offset \[deg\], within ±180°.
    pub yaw_offset: f64,
    /// The arrays in the Earth's shadow.
    pub night: Night,
    /// Positions around the orbit (2 … 100000), equally spaced in argument of latitude.
    pub positions: usize,
}

impl OrbitSpec {
    /// `body` on its orbit from `node`, no arrays, no offsets, 72 positions.
    pub fn new(body: BodySpec, node: Node) -> Self {
        Self {
            body,
            track: Vec::new(),
            sun_face: None,
            node: Some(node),
            track_offset: 0.0,
            roll_offset: 0.0,
            pitch_offset: 0.0,
            yaw_offset: 0.0,
            night: Night::Track,
            positions: 72,
        }
    }
}

/// A checked orbit, ready to fly: the body, the orbit and the Sun placed, the arrays resolved.
pub struct OrbitJob<'m> {
    spec: OrbitSpec,
    body: Body<'m>,
    setup: OrbitSetup,
    altitude_km: f64,
    date: String,
    jd: f64,
}

impl<'m> OrbitJob<'m> {
    /// Checks `spec` and sets it up; `lent` is a mesh already loaded.
    pub fn new(spec: OrbitSpec, lent: Option<&'m LoadedMesh>) -> Result<Self> {
        let atmosphere = &spec.body.atmosphere;
        let h = atmosphere.altitude()?.ok_or_else(|| {
            Error::parameter(
                "altitude_km",
                "(none)",
                "an altitude: the orbit's radius and the atmosphere along it",
            )
        })?;
        let inclination = atmosphere.inclination.ok_or_else(|| {
            Error::parameter(
                "inclination",
                "(none)",
                "the orbit's inclination in degrees",
            )
        })?;
        let date = atmosphere.date.clone().ok_or_else(|| {
            Error::parameter(
                "date",
                "(none)",
                "the epoch (ISO 8601 UTC): it places the Sun",
            )
        })?;
        if !(inclination.is_finite() && (0.0..=180.0).contains(&inclination)) {
            return Err(Error::parameter(
                "inclination",
                inclination,
                "0 to 180 degrees",
            ));
        }
        for (field, v, lim) in [
            ("track_offset", spec.track_offset, 180.0),
            ("roll_offset", spec.roll_offset, 90.0),
            ("pitch_offset", spec.pitch_offset, 90.0),
            ("yaw_offset", spec.yaw_offset, 180.0),
        ] {
            if !(v.is_finite() && v.abs() <= lim) {
                return Err(Error::parameter(
                    field,
                    v,
                    &format!("an angle within ±{lim}°"),
                ));
            }
        }
        let (y, mo, d, hh, mi, sec) = crate::environment::parse_date(&date)?;
        let jd = crate::environment::sun::julian_date(y, mo, d, hh, mi, sec);
        let sun = crate::environment::sun::sun_position(jd).direction();
        let raan = match spec.node {
            Some(Node::Ltan(l)) if l.is_finite() && (0.0..=24.0).contains(&l) => {
                orbit::raan_from_ltan(l, sun)
            }
            Some(Node::Ltan(l)) => return Err(Error::parameter("ltan", l, "0 to 24 hours")),
            Some(Node::Raan(r)) if r.is_finite() => {
                r.to_radians().rem_euclid(std::f64::consts::TAU)
            }
            Some(Node::Raan(r)) => return Err(Error::parameter("raan", r, "an angle in degrees")),
            None => return Err(Error::parameter(
                "ltan/raan",
                "(none)",
                "the node: `ltan` (local time of the ascending node, hours) or `raan` (degrees)",
            )),
        };
        let body = Body::new(&spec.body, "orbit", lent)?;
        let arrays = spec
            .track
            .iter()
            .map(|input| {
                let drive = input.resolve("track", &body.loaded)?;
                let f = spec.sun_face.ok_or_else(|| {
                    Error::parameter(
                        "sun_face",
                        "(none)",
                        "the arrays' cell-side normal at θ = 0 (mesh frame), e.g. 0,0,1",
                    )
                })?;
                let n = crate::frames::mesh_to_body(f);
                if !n.is_finite() || n.length() == 0.0 || n.normalize().dot(drive.axis).abs() > 1e-6
                {
                    return Err(Error::parameter(
                        "sun_face",
                        format!("{:?}", f.to_array()),
                        "a normal at right angles to every `track` axis",
                    ));
                }
                Ok(TrackedArray {
                    drive,
                    sun_face: n.normalize(),
                })
            })
            .collect::<Result<Vec<_>>>()?;
        orbit::check_positions(spec.positions)?;
        let setup = OrbitSetup {
            orbit: CircularOrbit {
                altitude_m: h * 1e3,
                inclination: inclination.to_radians(),
                raan,
            },
            sun,
            arrays,
            offsets: Offsets {
                roll: spec.roll_offset.to_radians(),
                pitch: spec.pitch_offset.to_radians(),
                yaw: spec.yaw_offset.to_radians(),
            },
            track_offset: spec.track_offset.to_radians(),
            night: spec.night,
            positions: spec.positions,
        };
        Ok(Self {
            spec,
            body,
            setup,
            altitude_km: h,
            date,
            jd,
        })
    }

    /// The body.
    pub fn body(&self) -> &Body<'m> {
        &self.body
    }

    /// Flies the orbit (twice with offsets: as flown, and nominal); `progress` hears of every
    /// position.
    pub fn run(&self, progress: &dyn Progress) -> Result<OrbitOutput> {
        let (spec, body, setup) = (&self.spec, &self.body, &self.setup);
        let shadow = |moved: &crate::mesh::Panels| body.shadow_for(moved);
        let aero = orbit::Aero {
            panels: &body.loaded.panels,
            laws: &body.laws,
            reference: body.choice.reference,
            shadow: &shadow,
        };
        let inputs = spec.body.atmosphere.inputs(self.altitude_km);
        let q = |u: f64, lat: f64, lon: f64| -> Result<f64> {
            let mut at = inputs.clone();
            at.latitude_deg = lat.to_degrees();
            at.longitude_deg = (lon.to_degrees() + 180.0).rem_euclid(360.0) - 180.0;
            at.arg_latitude_deg = u.to_degrees();
            Ok(crate::environment::compute(&at)?.dynamic_pressure)
        };
        let offset_given = [
            spec.track_offset,
            spec.roll_offset,
            spec.pitch_offset,
            spec.yaw_offset,
        ]
        .iter()
        .any(|&v| v != 0.0);
        let n = spec.positions;
        progress.start(n * if offset_given { 2 } else { 1 }, "orbit positions");
        let g = orbit::gmst(self.jd);
        let run = orbit::fly(setup, &aero, &q, g, &|k| progress.tick(k))?;
        let nominal = if offset_given {
            let plain = OrbitSetup {
                offsets: Offsets::default(),
                track_offset: 0.0,
                ..setup.clone()
            };
            Some(orbit::fly(&plain, &aero, &q, g, &|k| progress.tick(n + k))?)
        } else {
            None
        };
        progress.finish();
        let face = spec.sun_face.map(|f| f.to_array());
        let arrays: Vec<String> = spec.track.iter().map(ToString::to_string).collect();
        let inputs = serde_json::json!({
            "mesh": spec.body.mesh.path,
            "orbit": setup.orbit,
            "date": self.date,
            "sun_eci": setup.sun.to_array(),
            "offsets_deg": [spec.roll_offset, spec.pitch_offset, spec.yaw_offset],
            "track_offset_deg": spec.track_offset,
            "night": spec.night,
            "arrays": arrays,
            "sun_face_mesh": face,
            "positions": spec.positions,
            "reference": body.choice.reference,
            "model": spec.body.flow.model.name(),
            "shadow": spec.body.shadow.name(),
            "laws_at": "the reference gas at altitude_km (q varies along the orbit, the coefficients do not)",
        });
        Ok(OrbitOutput {
            run,
            nominal,
            inputs,
            arrays: setup.arrays.len(),
        })
    }
}

/// A finished `orbit` run: the orbit as flown and, with offsets, the nominal orbit beside it.
pub struct OrbitOutput {
    /// The orbit as flown (with the offsets).
    pub run: OrbitRun,
    /// The same orbit with no attitude or tracking offsets (when any offset is given): the
    /// offsets' effect on each axis (e.g. a roll or yaw dumping offset's coupling into pitch)
    /// is the difference.
    pub nominal: Option<OrbitRun>,
    /// The inputs as the JSON records them.
    pub inputs: serde_json::Value,
    /// The arrays' count.
    arrays: usize,
}

impl OrbitOutput {
    /// The picture of the orbit: the torque and the accumulated momentum per body axis over
    /// the argument of latitude, the eclipse shaded, under `title`.
    pub fn chart<'a>(&self, title: &'a str) -> crate::plot::charts::Stacked<'a> {
        use crate::plot::charts::LinePlot;
        let pts = &self.run.points;
        let series = |f: &dyn Fn(&crate::stability::orbit::OrbitPoint, usize) -> f64| {
            ["roll (x)", "pitch (y)", "yaw (z)"]
                .iter()
                .enumerate()
                .map(|(i, n)| {
                    (
                        n.to_string(),
                        pts.iter().map(|p| (p.u_deg, f(p, i))).collect(),
                    )
                })
                .collect::<Vec<_>>()
        };
        // The eclipse: the torque is the night attitude's there (feathered: near zero).
        let shade = crate::plot::charts::intervals_where(
            &pts.iter().map(|p| (p.u_deg, !p.sunlit)).collect::<Vec<_>>(),
        );
        let eclipse = (!shade.is_empty()).then(|| ("eclipse".to_string(), shade));
        crate::plot::charts::Stacked(vec![
            LinePlot {
                title,
                x_label: "argument of latitude u [deg]",
                y_label: "aerodynamic torque [N·m]",
                series: series(&|p, i| p.torque_nm[i]),
                markers: false,
                vlines: Vec::new(),
                bands: eclipse.clone(),
            },
            LinePlot {
                title: "accumulated momentum from the node",
                x_label: "argument of latitude u [deg]",
                y_label: "momentum [N·m·s]",
                series: series(&|p, i| p.momentum_nms[i]),
                markers: false,
                vlines: Vec::new(),
                bands: eclipse,
            },
        ])
    }

    /// The table per position as CSV.
    pub fn csv(&self) -> String {
        let mut head = vec!["u_deg", "t_s", "lat_deg", "lon_deg", "sunlit"];
        let thetas: Vec<String> = (1..=self.arrays).map(|k| format!("theta{k}_deg")).collect();
        head.extend(thetas.iter().map(String::as_str));
        // The first tracked array's Sun incidence: no column without one.
        let tracked = self.arrays > 0;
        if tracked {
            head.push("incidence_deg");
        }
        head.extend([
            "alpha_deg",
            "beta_deg",
            "q_pa",
            "tx_nm",
            "ty_nm",
            "tz_nm",
            "hx_nms",
            "hy_nms",
            "hz_nms",
            "drag_n",
            "drag_feathered_n",
        ]);
        let mut s = head.join(",") + "\n";
        for p in &self.run.points {
            let mut v = vec![
                p.u_deg,
                p.t_s,
                p.lat_deg,
                p.lon_deg,
                f64::from(u8::from(p.sunlit)),
            ];
            v.extend(&p.theta_deg);
            if tracked {
                v.push(p.incidence_deg.unwrap_or(f64::NAN));
            }
            v.extend([p.alpha_deg, p.beta_deg, p.q_pa]);
            v.extend(p.torque_nm);
            v.extend(p.momentum_nms);
            v.extend([p.drag_n, p.drag_feathered_n]);
            let line: Vec<String> = v.into_iter().map(crate::output::format_number).collect();
            s += &(line.join(",") + "\n");
        }
        s
    }

    /// The document `--format json` writes: version, inputs, summary and every point.
    pub fn doc(&self) -> serde_json::Value {
        serde_json::json!({
            "fmfray_version": env!("CARGO_PKG_VERSION"),
            "command": "orbit",
            "inputs": self.inputs,
            "summary": self.summary(),
            "points": self.run.points,
        })
    }

    /// The summary as JSON values.
    pub fn summary(&self) -> serde_json::Value {
        let r = &self.run;
        let mut v = serde_json::json!({
            "period_s": r.period_s,
            "sun_beta_deg": r.sun_beta_deg,
            "eclipse_fraction": r.eclipse_fraction,
            "eclipse_fraction_sampled": r.eclipse_fraction_sampled,
            "momentum_per_orbit_nms": r.momentum_per_orbit_nms,
            "peak_torque_nm": peak(r),
            "mean_drag_n": r.mean_drag_n,
            "mean_drag_feathered_n": r.mean_drag_feathered_n,
            "drag_impulse_per_orbit_ns": r.mean_drag_n * r.period_s,
            "tracking_drag_cost_per_orbit_ns": (r.mean_drag_n - r.mean_drag_feathered_n) * r.period_s,
        });
        if let Some(n) = &self.nominal {
            let h = r.momentum_per_orbit_nms;
            let h0 = n.momentum_per_orbit_nms;
            v["nominal_momentum_per_orbit_nms"] = serde_json::json!(h0);
            v["offset_momentum_change_nms"] =
                serde_json::json!([h[0] - h0[0], h[1] - h0[1], h[2] - h0[2]]);
            v["nominal_mean_drag_n"] = serde_json::json!(n.mean_drag_n);
        }
        v
    }

    /// The summary as text lines.
    pub fn text(&self) -> String {
        let r = &self.run;
        let h = r.momentum_per_orbit_nms;
        let pk = peak(r);
        let mut s = format!(
            "orbit: period {:.1} s, Sun {:.2}° above the orbit plane, eclipse {:.4} of the orbit (closed form; {:.4} of the positions)\n\
             momentum per orbit [N·m·s]: roll {:+.4e}, pitch {:+.4e}, yaw {:+.4e} (peak torque {:.3e}, {:.3e}, {:.3e} N·m)\n\
             drag: mean {:.4e} N as flown, {:.4e} N feathered; tracking costs {:+.4e} N·s per orbit\n",
            r.period_s,
            r.sun_beta_deg,
            r.eclipse_fraction,
            r.eclipse_fraction_sampled,
            h[0],
            h[1],
            h[2],
            pk[0],
            pk[1],
            pk[2],
            r.mean_drag_n,
            r.mean_drag_feathered_n,
            (r.mean_drag_n - r.mean_drag_feathered_n) * r.period_s
        );
        if let Some(n) = &self.nominal {
            let h0 = n.momentum_per_orbit_nms;
            s += &format!(
                "without the offsets [N·m·s]: roll {:+.4e}, pitch {:+.4e}, yaw {:+.4e}; the offsets change them by {:+.4e}, {:+.4e}, {:+.4e}\n",
                h0[0], h0[1], h0[2], h[0] - h0[0], h[1] - h0[1], h[2] - h0[2]
            );
        }
        s
    }
}

/// The largest |torque| per axis along the orbit \[N·m\].
fn peak(r: &OrbitRun) -> [f64; 3] {
    let mut m = [0.0f64; 3];
    for p in &r.points {
        for (m, t) in m.iter_mut().zip(p.torque_nm) {
            *m = m.max(t.abs());
        }
    }
    m
}
