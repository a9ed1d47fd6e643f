//! The perigee manoeuvre's solve time (issue 15: "a perigee pass with ~400 nodes × 10 states
//! solves in ≤ 10 s"): the shipped box-wing ×3 (centre of mass off centre, Sentman, s = 8,
//! back-face shadows) tabulated over α ±60°, β ±40°, through a 250 km perigee with an
//! exponential atmosphere, three wheels, the final-momentum cost, 50 intervals × 8 Gauss points
//! (400 nodes; 10 states, 3 controls). `cargo bench --bench perigee`; the figure is in the README.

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
}

criterion_group!(benches, bench);
criterion_main!(benches);
