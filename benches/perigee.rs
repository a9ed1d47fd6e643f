//! The perigee manoeuvre's solve time (issue 15: "a perigee pass with ~400 nodes × 10 states
//! solves in ≤ 10 s"): the shipped box-wing ×3 (centre of mass off centre, Sentman, s = 8,
//! back-face shadows) tabulated over α ±60°, β ±40°, through a 250 km perigee with an
//! exponential atmosphere, three wheels, the final-momentum cost, 50 intervals × 8 Gauss points
//! (400 nodes; 10 states, 3 controls). And the free-array case of the guide (issue 28, item 6:
//! "11 states, 4 controls, 400 nodes … under 10 s"), end to end through the jobs as
//! `fmfray perigee … --array free` runs it: the ray-cast database over α, β and the wing angle,
//! NRLMSISE-00 along the pass, the solve and its acceptance. `cargo bench --bench perigee`; the
//! figures are in the README.

#![expect(missing_docs, reason = "criterion_group! generates undocumented items")]

use criterion::{criterion_group, criterion_main, Criterion};
use fmfray::aero::Reference;
use fmfray::database::Case;
use fmfray::frames::FlowAngles;
use fmfray::gsi::{FreeStream, GsiModel, PanelLaw, Species, SurfaceParams};
use fmfray::mesh::{load, LoadOptions};
use fmfray::optimal::{Mesh, Ripopt, SolverSettings};
use fmfray::shadow::BackFaceOnly;
use fmfray::stability::pass::EllipticOrbit;
use fmfray::stability::perigee::*;
use fmfray::table::AeroTable;
use glam::{DMat3, DVec3};
use std::time::Duration;

fn table() -> AeroTable {
    let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("meshes/box_wing.obj");
    let opts = LoadOptions {
        scale: 3.0,
        ..Default::default()
    };
    let (mesh, _) = load(&path, &opts).unwrap();
    let panels = mesh.panels();
    let stream = FreeStream::from_speed_ratio(8.0, 900.0, Species::O).unwrap();
    let params = SurfaceParams {
        wall_temperature: 300.0,
        ..Default::default()
    };
    let law = PanelLaw::new(GsiModel::Sentman, &params, &stream).unwrap();
    let cog = fmfray::frames::mesh_to_body(DVec3::new(0.3, 0.15, -0.3));
    let case = Case {
        panels: &panels,
        laws: vec![law; mesh.material_names.len()],
        shadow: &BackFaceOnly,
        reference: Reference {
            area: 9.0,
            length: 3.6,
            point_body: cog.to_array(),
        },
    };
    let mut rows = Vec::new();
    for b in (-40..=40).step_by(10) {
        for a in (-60..=60).step_by(5) {
            let c = case
                .evaluate(FlowAngles::from_degrees(a as f64, b as f64))
                .unwrap();
            rows.push((
                vec![a as f64, b as f64],
                [c.cd, c.cs, c.cl, c.cx, c.cy, c.cz, c.cmx, c.cmy, c.cmz],
            ));
        }
    }
    AeroTable::from_rows(&["alpha_deg", "beta_deg"], &rows, (9.0, 3.6), "bench").unwrap()
}

fn bench(c: &mut Criterion) {
    let table = table();
    let craft = Spacecraft {
        inertia: DMat3::from_diagonal(DVec3::new(9000.0, 4000.0, 9500.0)),
        wheels: Wheels::orthogonal(50.0, 0.25).unwrap(),
        aero: Some(AeroModel { table: &table }),
        gravity_gradient: true,
    };
    let orbit =
        EllipticOrbit::from_altitudes(250e3, 35_786e3, 27f64.to_radians(), 0.0, 0.0).unwrap();
    let rho = |_t: f64, h: f64, _lat: f64, _lon: f64| Ok(6e-11 * (-(h - 250e3) / 45e3).exp());
    let pass = Pass::new(orbit, 500e3, 0.0, DVec3::X, &rho).unwrap();
    let m = Manoeuvre {
        craft: &craft,
        pass: &pass,
        cost: Cost::Final,
        effort_weight: 1e-3,
        h0: vec![10.0, -15.0, 20.0],
        rate_max: 0.5f64.to_radians(),
        array: ArrayAngle::Fixed(0.0),
        ends: Ends::nominal(&pass),
    };
    let settings = SolverSettings {
        tol: 1e-8,
        max_iter: 500,
        progress: false,
    };
    let r = m.solve(Mesh::uniform(50, 8), &Ripopt, &settings).unwrap();
    eprintln!(
        "perigee bench: {} variables, {} iterations, {:.2} s in the solver, accepted {}, exit |h| {:.3} N·m·s",
        r.solver.variables, r.solver.iterations, r.solver.seconds, r.accepted, r.cost
    );
    let mut g = c.benchmark_group("perigee");
    g.sample_size(10)
        .warm_up_time(Duration::from_secs(1))
        .measurement_time(Duration::from_secs(30));
    g.bench_function("box_wing_x3_400_nodes_10_states", |b| {
        b.iter(|| m.solve(Mesh::uniform(50, 8), &Ripopt, &settings).unwrap())
    });
    g.finish();
    free_array(c);
}

/// The guide's free-array pass: `fmfray sweep meshes/box_wing.obj --scale 3 --ref-point
/// 0.3,0.15,-0.3 --altitude-km 250 --alpha=-60:60:5 --beta=-40:40:10 --hinge
/// 'wing=array:axis=0,1,0:point=0,0,0' --hinge-angles wing=-90:90:15 --shadow raycast`, then
/// `fmfray perigee DB --inertia 9000,4000,9500 --wheel-momentum 50 --wheel-torque 0.25
/// --wheel-h0 10,-15,20 --array free --array-axis 0,1,0 --sun-face 0,0,1 --sun-max-deg 45
/// --array-rate 0.5` (50 intervals × 8 points: 11 states, 4 controls).
fn free_array(c: &mut Criterion) {
    use fmfray::database::AngleGrid;
    use fmfray::jobs::perigee::{ArrayMode, PerigeeJob, PerigeeSpec};
    use fmfray::jobs::setup::{DriveInput, HingeInput, MeshInput};
    use fmfray::jobs::sweep::{SweepJob, SweepSpec};
    use fmfray::jobs::Quiet;
    let mut mesh = MeshInput::new(concat!(env!("CARGO_MANIFEST_DIR"), "/meshes/box_wing.obj"));
    mesh.options.scale = 3.0;
    let grid = AngleGrid::parse("-60:60:5", "-40:40:10").unwrap();
    let mut sweep = SweepSpec::new(mesh, grid);
    sweep.reference.point = Some(DVec3::new(0.3, 0.15, -0.3));
    sweep.atmosphere.altitudes_km = vec![250.0];
    sweep.shadow = fmfray::shadow::ShadowKind::Raycast;
    sweep.backend = fmfray::jobs::backend::BackendChoice::Cpu;
    sweep.hinges = vec![HingeInput {
        name: "wing".into(),
        drive: DriveInput {
            material: "array".into(),
            side: None,
            axis: DVec3::Y,
            point: DVec3::ZERO,
            sense: 1.0,
        },
        angles_deg: (-6..=6).map(|k| f64::from(k) * 15.0).collect(),
    }];
    let db = SweepJob::new(sweep, None).unwrap().run(&Quiet).unwrap();
    let path =
        std::env::temp_dir().join(format!("fmfray_bench_perigee_{}.csv", std::process::id()));
    fmfray::output::write_atomic(&path, db.csv().as_bytes()).unwrap();
    let spec = || {
        let mut s = PerigeeSpec::new(&path, vec![9000.0, 4000.0, 9500.0]);
        s.wheel_momentum = 50.0;
        s.wheel_torque = 0.25;
        s.wheel_h0 = Some(vec![10.0, -15.0, 20.0]);
        s.array = ArrayMode::Free;
        s.array_axis = Some(DVec3::Y);
        s.sun_face = Some(DVec3::Z);
        s.sun_max_deg = 45.0;
        s.array_rate = 0.5;
        s
    };
    let run = PerigeeJob::new(spec()).unwrap().run(&Quiet).unwrap();
    let sum = run.summary();
    eprintln!(
        "perigee free-array bench: {} variables, {} iterations, {:.2} s in the solver, accepted {}",
        sum["solver"]["variables"],
        sum["solver"]["iterations"],
        sum["solver"]["seconds"].as_f64().unwrap_or(f64::NAN),
        sum["accepted"]
    );
    let mut g = c.benchmark_group("perigee");
    g.sample_size(10)
        .warm_up_time(Duration::from_secs(1))
        .measurement_time(Duration::from_secs(90));
    g.bench_function("box_wing_geo_free_array_400_nodes_11_states", |b| {
        b.iter(|| PerigeeJob::new(spec()).unwrap().run(&Quiet).unwrap())
    });
    g.finish();
    let _ = std::fs::remove_file(&path);
}

criterion_group!(benches, bench);
criterion_main!(benches);
