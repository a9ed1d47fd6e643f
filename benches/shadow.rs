//! Time per attitude of each shadow method (shadow step + panel sums) on generated box-wing
//! meshes of ~10k and ~100k triangles: none, panel (thesis test), raycast (default samples),
//! map on the CPU twin and, when an adapter exists, on the GPU. Each method is checked once
//! against ray casting before timing. `fmfray bench-shadow` prints the same comparison with
//! accuracy figures.
//!
//! `shadow_stack`: box_wing.obj as shipped and with 20,000 exact copies of each side of one
//! array face (a face and its reverse), per attitude, for the panel test and the CPU map, built
//! through `ShadowKind::build` (which runs them on the distinct faces): the stack costs nothing.
#![expect(missing_docs, reason = "criterion_group! generates undocumented items")]

use criterion::{criterion_group, criterion_main, BenchmarkId, Criterion};
use fmfray::aero::Reference;
use fmfray::database::shadow_bench::{evaluate, lit_area};
use fmfray::gsi::{FreeStream, GsiModel, PanelLaw, Species, SurfaceParams};
use fmfray::mesh::generate;
use fmfray::shadow::{panel::PanelTest, raycast, shadow_map, BackFaceOnly, ShadowMethod};
use std::hint::black_box;
use std::time::Duration;

fn bench(c: &mut Criterion) {
    let law = PanelLaw::new(
        GsiModel::Newton,
        &SurfaceParams::default(),
        &FreeStream::from_speed_ratio(8.0, 1000.0, Species::O).unwrap(),
    )
    .unwrap();
    let reference = Reference {
        area: 1.0,
        length: 1.0,
        point_body: [0.0; 3],
    };
    #[cfg(feature = "gpu")]
    let ctx = fmfray::gpu::GpuContext::new().ok().map(std::sync::Arc::new);
    let mut g = c.benchmark_group("shadow");
    g.sample_size(10)
        .warm_up_time(Duration::from_millis(300))
        .measurement_time(Duration::from_secs(2));
    let attitude = (25.0, -35.0);
    for cells in [19, 60] {
        let (m, _) = generate::box_wing_refined(cells).unwrap();
        let p = m.panels();
        let n = p.panels.len();
        let ray = raycast::RayCastShadow::new(&p, raycast::default_samples(n)).unwrap();
        let map_cpu = shadow_map::ShadowMap::new(Box::new(shadow_map::CpuRaster), None).unwrap();
        #[cfg_attr(
            not(feature = "gpu"),
            expect(unused_mut, reason = "the GPU map is added only with the gpu feature")
        )]
        let mut methods: Vec<(&str, Box<dyn ShadowMethod>)> = vec![
            ("none", Box::new(BackFaceOnly)),
            ("panel", Box::new(PanelTest::ADBSAT)),
            ("map-cpu", Box::new(map_cpu)),
        ];
        #[cfg(feature = "gpu")]
        if let Some(ctx) = &ctx {
            methods.push((
                "map-gpu",
                Box::new(
                    shadow_map::ShadowMap::new(
                        Box::new(fmfray::gpu::ShadowMapGpu::new(ctx.clone()).unwrap()),
                        None,
                    )
                    .unwrap(),
                ),
            ));
        }
        let u = fmfray::frames::FlowAngles::from_degrees(attitude.0, attitude.1).flow_dir_body();
        let truth = lit_area(&p, &ray.lit(&p, u).unwrap(), u);
        for (name, m) in &methods {
            let got = lit_area(&p, &m.lit(&p, u).unwrap(), u);
            eprintln!("shadow: {name} on {n} triangles: lit area {got:.5} vs raycast {truth:.5}");
            g.bench_with_input(BenchmarkId::new(*name, n), &p, |b, p| {
                b.iter(|| {
                    black_box(evaluate(m.as_ref(), p, &[law; 2], &reference, attitude).unwrap())
                })
            });
        }
        g.bench_with_input(BenchmarkId::new("raycast", n), &p, |b, p| {
            b.iter(|| black_box(evaluate(&ray, p, &[law; 2], &reference, attitude).unwrap()))
        });
    }
    g.finish();
}

fn stack(c: &mut Criterion) {
    use fmfray::shadow::ShadowKind;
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
    let plain = generate::box_wing().unwrap().0.panels();
    // An array face (normal ±z) and its reverse, each stacked 20,000 times.
    let k = (0..plain.panels.len())
        .find(|&i| plain.panels[i].normal.z.abs() > 0.99 && plain.panels[i].centroid.y.abs() > 1.0)
        .unwrap();
    let mut stacked = plain.clone();
    let mut back = plain.panels[k];
    back.normal = -back.normal;
    let tri = plain.corners[k];
    for _ in 0..20_000 {
        stacked.panels.extend([plain.panels[k], back]);
        stacked.corners.extend([tri, [tri[0], tri[2], tri[1]]]);
    }
    let mut g = c.benchmark_group("shadow_stack");
    g.sample_size(10)
        .warm_up_time(Duration::from_millis(300))
        .measurement_time(Duration::from_secs(2));
    let attitude = (25.0, -35.0);
    for (kind, name) in [(ShadowKind::Panel, "panel"), (ShadowKind::Map, "map-cpu")] {
        for (label, p) in [("plain", &plain), ("40k_copies", &stacked)] {
            let m = kind
                .build(p, &Default::default(), Default::default())
                .unwrap();
            let laws = [law; 2];
            g.bench_with_input(BenchmarkId::new(name, label), p, |b, p| {
                b.iter(|| black_box(evaluate(m.as_ref(), p, &laws, &reference, attitude).unwrap()))
            });
        }
    }
    g.finish();
}

criterion_group!(benches, bench, stack);
criterion_main!(benches);
