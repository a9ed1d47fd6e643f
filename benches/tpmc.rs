//! TPMC throughput in ray casts per second: one attitude of 200,000 test particles (Sentman
//! diffuse re-emission at s = 8, full accommodation) on generated box-wing meshes of ~10k, ~100k
//! and ~1M triangles and on the shipped box_wing.obj. Criterion's throughput line reads
//! "elem/s" = ray casts per second (all threads); divide by the thread count for per core.
//!
//! `tpmc_cost`: CPU-seconds × σ²(C_D) of the default injection (tight BVH boxes, stratified
//! entry) against the bounding-box injection of the code before it (`--injection box`), on
//! box_wing.obj at α = 0, β = 45° and cubesat_3u_panels.obj head-on (stderr table; CPU-seconds
//! = wall time × worker threads).
//!
//! `tpmc_device`: the same particles on the ray engine's f32 twin and, when an adapter exists,
//! on the GPU (`shaders/raytrace.wgsl`), rays per second.
//!
//! `tpmc_stack`: box_wing.obj as shipped and with 40,000 exact copies of its largest
//! front-facing face added (a stack an exporter can leave): the same time, since a stack is one
//! triangle in the BVH (`bvh::Coincident`).
#![expect(missing_docs, reason = "criterion_group! generates undocumented items")]

use criterion::{criterion_group, criterion_main, BenchmarkId, Criterion, Throughput};
use fmfray::aero::Reference;
use fmfray::database::AngleGrid;
use fmfray::gsi::{FreeStream, GsiModel, PanelLaw, Species, SurfaceParams};
use fmfray::mesh::generate;
use fmfray::tpmc::{Injection, Tpmc, TpmcOptions};
use std::hint::black_box;
use std::time::Duration;

/// The throughput benches' case: A_ref = 1 m², L_ref = 1 m about the origin; α = 20°, β = 30°;
/// 200k particles.
fn throughput_case() -> (Reference, AngleGrid, TpmcOptions) {
    (
        Reference {
            area: 1.0,
            length: 1.0,
            point_body: [0.0; 3],
        },
        AngleGrid {
            alpha_deg: vec![20.0],
            beta_deg: vec![30.0],
        },
        TpmcOptions {
            particles: 200_000,
            ..Default::default()
        },
    )
}

fn bench(c: &mut Criterion) {
    let law = sentman();
    let (reference, grid, opts) = throughput_case();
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

fn load(name: &str) -> fmfray::mesh::Mesh {
    let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("meshes")
        .join(name);
    fmfray::mesh::load(&path, &Default::default()).unwrap().0
}

fn sentman() -> PanelLaw {
    PanelLaw::new(
        GsiModel::Sentman,
        &SurfaceParams {
            wall_temperature: 300.0,
            ..Default::default()
        },
        &FreeStream::from_speed_ratio(8.0, 1000.0, Species::O).unwrap(),
    )
    .unwrap()
}

fn cost(c: &mut Criterion) {
    let reference = Reference {
        area: 1.0,
        length: 1.0,
        point_body: [0.0; 3],
    };
    let threads = rayon::current_num_threads() as f64;
    let mut g = c.benchmark_group("tpmc_cost");
    g.sample_size(10)
        .warm_up_time(Duration::from_millis(300))
        .measurement_time(Duration::from_secs(3));
    eprintln!(
        "| mesh | attitude | injection | particles | C_D ± σ | CPU-s | CPU-s × σ² | factor |"
    );
    eprintln!("|---|---|---|---|---|---|---|---|");
    for (name, a, b) in [
        ("box_wing.obj", 0.0, 45.0),
        ("cubesat_3u_panels.obj", 0.0, 0.0),
    ] {
        let m = load(name);
        let p = m.panels();
        let laws = vec![sentman(); m.material_names.len()];
        let t = Tpmc::new(&p, &laws).unwrap();
        let grid = AngleGrid {
            alpha_deg: vec![a],
            beta_deg: vec![b],
        };
        let mut base = None;
        for injection in [Injection::Box, Injection::Tight] {
            let opts = TpmcOptions {
                particles: 1_000_000,
                injection,
                ..Default::default()
            };
            // Median of three wall times.
            let mut times = Vec::new();
            let mut row = None;
            for _ in 0..3 {
                let t0 = std::time::Instant::now();
                row = Some(t.run(&grid, &reference, &opts, &|_| {}).unwrap().remove(0));
                times.push(t0.elapsed().as_secs_f64());
            }
            times.sort_by(f64::total_cmp);
            let (row, cpu) = (row.unwrap(), times[1] * threads);
            let cost = cpu * row.error.cd.powi(2);
            let base_cost = *base.get_or_insert(cost);
            eprintln!(
                "| {name} | α {a}°, β {b}° | {injection:?} | {} | {:.5} ± {:.5} | {cpu:.3} | {cost:.3e} | {:.1}× |",
                opts.particles,
                row.row.coefficients.cd,
                row.error.cd,
                base_cost / cost
            );
            let small = TpmcOptions {
                particles: 200_000,
                ..opts
            };
            g.bench_with_input(
                BenchmarkId::new(format!("{injection:?}"), name),
                &t,
                |bch, t| bch.iter(|| black_box(t.run(&grid, &reference, &small, &|_| {}).unwrap())),
            );
        }
    }
    g.finish();
}

fn device(c: &mut Criterion) {
    let (reference, grid, opts) = throughput_case();
    #[cfg(feature = "gpu")]
    let gpu = fmfray::gpu::GpuContext::new()
        .map(std::sync::Arc::new)
        .map_err(|e| eprintln!("tpmc_device: no GPU rows ({e})"))
        .ok();
    let mut g = c.benchmark_group("tpmc_device");
    g.sample_size(10)
        .warm_up_time(Duration::from_millis(300))
        .measurement_time(Duration::from_secs(3));
    let mut meshes = vec![("box_wing.obj".to_string(), load("box_wing.obj"))];
    for cells in [60, 189] {
        let (m, _) = generate::box_wing_refined(cells).unwrap();
        meshes.push((format!("{}k", m.triangles.len() / 1000), m));
    }
    for (name, m) in &meshes {
        let p = m.panels();
        let laws = vec![sentman(); m.material_names.len()];
        let t = Tpmc::new(&p, &laws).unwrap();
        let bvh = std::sync::Arc::new(t.bvh().unwrap());
        #[cfg_attr(
            not(feature = "gpu"),
            expect(unused_mut, reason = "the GPU row is added only with the gpu feature")
        )]
        let mut devices: Vec<(String, Box<dyn fmfray::rays::RayDevice>)> = vec![(
            "twin".into(),
            Box::new(fmfray::rays::TwinRays::new(bvh.clone())),
        )];
        #[cfg(feature = "gpu")]
        if let Some(ctx) = &gpu {
            devices.push((
                "gpu".into(),
                Box::new(fmfray::gpu::RaysGpu::new(ctx.clone(), &bvh).unwrap()),
            ));
        }
        for (dname, dev) in &devices {
            let row = t
                .run_on(&bvh, dev.as_ref(), &grid, &reference, &opts, &|_| {})
                .unwrap()
                .remove(0);
            eprintln!(
                "tpmc_device {name} on {}: {} rays, C_D {:.5} ± {:.5}",
                dev.name(),
                row.stats.rays,
                row.row.coefficients.cd,
                row.error.cd
            );
            g.throughput(Throughput::Elements(row.stats.rays));
            g.bench_function(BenchmarkId::new(dname.as_str(), name), |b| {
                b.iter(|| {
                    black_box(
                        t.run_on(&bvh, dev.as_ref(), &grid, &reference, &opts, &|_| {})
                            .unwrap(),
                    )
                })
            });
        }
    }
    g.finish();
}

fn stack(c: &mut Criterion) {
    let law = sentman();
    let (reference, grid, opts) = throughput_case();
    let plain = generate::box_wing().unwrap().0.panels();
    let u = fmfray::frames::FlowAngles::from_degrees(20.0, 30.0).flow_dir_body();
    let k = (0..plain.panels.len())
        .max_by(|&i, &j| {
            let f = |i: usize| -plain.panels[i].area * plain.panels[i].normal.dot(u);
            f(i).total_cmp(&f(j))
        })
        .unwrap();
    let mut stacked = plain.clone();
    for _ in 0..40_000 {
        stacked.panels.push(plain.panels[k]);
        stacked.corners.push(plain.corners[k]);
    }
    let mut g = c.benchmark_group("tpmc_stack");
    g.sample_size(10)
        .warm_up_time(Duration::from_millis(300))
        .measurement_time(Duration::from_secs(3));
    for (name, p) in [("plain", &plain), ("40k_copies", &stacked)] {
        let t = Tpmc::new(p, &[law, law]).unwrap();
        g.bench_with_input(BenchmarkId::new("cpu", name), &t, |b, t| {
            b.iter(|| black_box(t.run(&grid, &reference, &opts, &|_| {}).unwrap()))
        });
    }
    g.finish();
}

criterion_group!(benches, bench, cost, device, stack);
criterion_main!(benches);
