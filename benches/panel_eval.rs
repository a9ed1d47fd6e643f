//! Panel evaluations per second of every GSI model on 1,000,000 panels (one attitude, all
//! cores), and a 13-attitude sweep on an 81,920-triangle icosphere: the workload ADBSat needs
//! 4.35 s for in GNU Octave on these machines (goal: ≥ 50× faster, ≤ 87 ms).
//!
//! `cargo bench --bench panel_eval`; save a baseline with `-- --save-baseline main`, compare
//! with `-- --baseline main`.

#![expect(missing_docs, reason = "criterion_group! generates undocumented items")]

use criterion::{criterion_group, criterion_main, BenchmarkId, Criterion, Throughput};
use fmfray::aero::{integrate, Reference};
use fmfray::database::{AngleGrid, Case};
use fmfray::frames::FlowAngles;
use fmfray::gsi::{FreeStream, GsiModel, PanelLaw, Species, SurfaceParams};
use fmfray::mesh::generate;
use fmfray::shadow::BackFaceOnly;
use glam::DVec3;
use std::hint::black_box;
use std::time::Duration;

fn law(model: GsiModel) -> PanelLaw {
    let p = SurfaceParams {
        accommodation: 0.9,
        alpha_n: 0.9,
        sigma_n: 0.9,
        sigma_t: 0.9,
        ..Default::default()
    };
    PanelLaw::new(
        model,
        &p,
        &FreeStream::from_speed_ratio(8.0, 1000.0, Species::O).unwrap(),
    )
    .unwrap()
}

fn panel_eval(c: &mut Criterion) {
    let (m, _) = generate::icosphere(8, 1.0).unwrap();
    let mut panels = m.panels();
    panels.panels.truncate(1_000_000);
    let mut g = c.benchmark_group("panel_eval_1M");
    g.sample_size(10)
        .warm_up_time(Duration::from_millis(500))
        .measurement_time(Duration::from_secs(2));
    g.throughput(Throughput::Elements(panels.panels.len() as u64));
    let u = FlowAngles::from_degrees(10.0, 5.0).flow_dir_body();
    for model in GsiModel::ALL {
        let l = [law(model)];
        g.bench_with_input(BenchmarkId::from_parameter(model.name()), &l, |b, l| {
            b.iter(|| {
                black_box(integrate(
                    &panels.panels,
                    l,
                    None,
                    black_box(u),
                    DVec3::ZERO,
                ))
            })
        });
    }
    g.finish();
}

fn sweep_13(c: &mut Criterion) {
    let (m, _) = generate::icosphere(6, 1.0).unwrap();
    assert_eq!(m.triangles.len(), 81_920);
    let mut g = c.benchmark_group("sweep_13_attitudes_81920");
    g.sample_size(20)
        .warm_up_time(Duration::from_millis(500))
        .measurement_time(Duration::from_secs(3));
    g.throughput(Throughput::Elements(13 * 81_920));
    let grid = AngleGrid {
        alpha_deg: (0..13).map(|i| -30.0 + 5.0 * i as f64).collect(),
        beta_deg: vec![0.0],
    };
    g.bench_function("sentman_with_geometry", |b| {
        // Includes the per-mesh panel geometry, as a fresh `fmfray sweep` does.
        b.iter(|| {
            let panels = m.panels();
            let case = Case {
                panels: &panels,
                laws: vec![law(GsiModel::Sentman)],
                shadow: &BackFaceOnly,
                reference: Reference {
                    area: std::f64::consts::PI,
                    length: 2.0,
                    point_body: [0.0; 3],
                },
            };
            black_box(case.sweep(&grid, &|_| {}).unwrap())
        })
    });
    g.finish();
}

criterion_group!(benches, panel_eval, sweep_13);
criterion_main!(benches);
