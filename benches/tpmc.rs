//! TPMC throughput in ray casts per second: one attitude of 200,000 test particles (Sentman
//! diffuse re-emission at s = 8, full accommodation) on generated box-wing meshes of ~10k, ~100k
//! and ~1M triangles and on the shipped box_wing.obj. Criterion's throughput line reads
//! "elem/s" = ray casts per second (all threads); divide by the thread count for per core.
#![expect(missing_docs, reason = "criterion_group! generates undocumented items")]

use criterion::{criterion_group, criterion_main, BenchmarkId, Criterion, Throughput};
use fmfray::aero::Reference;
use fmfray::database::AngleGrid;
use fmfray::gsi::{FreeStream, GsiModel, PanelLaw, Species, SurfaceParams};
use fmfray::mesh::generate;
use fmfray::tpmc::{Tpmc, TpmcOptions};
use std::hint::black_box;
use std::time::Duration;

fn bench(c: &mut Criterion) {
    let law = PanelLaw::new(
        GsiModel::Sentman,
        &SurfaceParams::default(),
        &FreeStream::from_speed_ratio(8.0, 1000.0, Species::O).unwrap(),
    )
    .unwrap();
    let reference = Reference {
        area: 1.0,
        length: 1.0,
        point_body: [0.0; 3],
    };
    let grid = AngleGrid {
        alpha_deg: vec![20.0],
        beta_deg: vec![30.0],
    };
    let opts = TpmcOptions {
        particles: 200_000,
        ..Default::default()
    };
    let mut g = c.benchmark_group("tpmc");
    g.sample_size(10)
        .warm_up_time(Duration::from_millis(300))
        .measurement_time(Duration::from_secs(3));
    let mut meshes = vec![("box_wing.obj".to_string(), generate::box_wing().unwrap().0)];
    for cells in [19, 60, 189] {
        let (m, _) = generate::box_wing_refined(cells).unwrap();
        meshes.push((format!("{}k", m.triangles.len() / 1000), m));
    }
    for (name, m) in &meshes {
        let p = m.panels();
        let t = Tpmc::new(&p, &[law, law]).unwrap();
        let rows = t.run(&grid, &reference, &opts, &|_| {}).unwrap();
        let s = rows[0].stats;
        eprintln!(
            "tpmc {name} ({} triangles): {} rays for {} particles, {:.3} hits/particle, C_D {:.5} ± {:.5}",
            p.panels.len(),
            s.rays,
            s.particles,
            s.hits as f64 / s.particles as f64,
            rows[0].row.coefficients.cd,
            rows[0].error.cd
        );
        g.throughput(Throughput::Elements(s.rays));
        g.bench_with_input(BenchmarkId::new("rays", name), &t, |b, t| {
            b.iter(|| black_box(t.run(&grid, &reference, &opts, &|_| {}).unwrap()))
        });
    }
    g.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
