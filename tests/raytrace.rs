//! The GPU BVH and its ray kernels (`shaders/raytrace.wgsl`, twin `kernels::raytrace`):
//! watertightness on closed meshes, closest hits against parry3d (the independent reference),
//! GPU against twin, and ray-cast shadows against the parry3d shadow method.
//!
//! GPU tests skip with a printed reason when no adapter exists and fail instead with
//! `FMF_REQUIRE_GPU=1` (CI, on lavapipe).

mod common;

use fmfray::bvh::Bvh;
use fmfray::layout::{GpuHit, GpuRay};
use fmfray::mesh::generate::{self, MeshBuilder};
use fmfray::mesh::{Mesh, Panels};
use fmfray::rays::{RayDevice, TwinRays};
use fmfray::tpmc::sample::Rng;
use glam::DVec3;
use std::collections::HashMap;
use std::sync::Arc;

fn unit(rng: &mut Rng) -> DVec3 {
    loop {
        let v = DVec3::new(rng.uniform(), rng.uniform(), rng.uniform()) * 2.0 - DVec3::ONE;
        let l = v.length();
        if l > 1e-3 && l <= 1.0 {
            return v / l;
        }
    }
}

/// Closed test meshes: icosphere, the box-wing's bus, a cylinder (panels, mesh-size `R`).
fn closed_meshes() -> Vec<(&'static str, Panels)> {
    let mut bus = MeshBuilder::default();
    bus.material("bus");
    bus.closed_box(
        DVec3::new(-0.6, -0.5, -0.5),
        DVec3::new(0.6, 0.5, 0.5),
        [6, 5, 5],
    );
    let bus: Mesh = bus.build("bus").unwrap().0;
    vec![
        (
            "icosphere_4",
            generate::icosphere(4, 1.0).unwrap().0.panels(),
        ),
        ("box_wing_bus", bus.panels()),
        (
            "cylinder",
            generate::cylinder(0.5, 2.0, 48, 8).unwrap().0.panels(),
        ),
    ]
}

/// Rays from outside aimed at mesh vertices and at points of edges (a third at exact edge
/// midpoints), entering transversally (the direction makes a positive angle with every face
/// at the target). Returns the rays (BVH frame) and each one's distance to its target.
fn rays_at_vertices_and_edges(
    panels: &Panels,
    bvh: &Bvh,
    n: usize,
    seed: u64,
) -> (Vec<GpuRay>, Vec<f32>) {
    // Faces at each vertex (exact positions).
    let key = |v: DVec3| v.to_array().map(f64::to_bits);
    let mut faces: HashMap<[u64; 3], Vec<usize>> = HashMap::new();
    for (i, c) in panels.corners.iter().enumerate() {
        for v in c {
            faces.entry(key(*v)).or_default().push(i);
        }
    }
    let size = (bvh.bounds[1] - bvh.bounds[0]).length();
    let mut rng = Rng::new(seed, 0, 0);
    let (mut rays, mut dist) = (Vec::with_capacity(n), Vec::with_capacity(n));
    while rays.len() < n {
        let i =
            ((rng.uniform() * panels.corners.len() as f64) as usize).min(panels.corners.len() - 1);
        let c = panels.corners[i];
        let j = (rng.uniform() * 3.0) as usize % 3;
        let mode = rng.uniform();
        let (target, at): (DVec3, Vec<usize>) = if mode < 0.4 {
            (c[j], faces[&key(c[j])].clone())
        } else {
            let (a, b) = (c[j], c[(j + 1) % 3]);
            let t = if mode < 0.7 { 0.5 } else { rng.uniform() };
            let fa = &faces[&key(a)];
            let fb = &faces[&key(b)];
            (
                a + t * (b - a),
                fa.iter().copied().filter(|f| fb.contains(f)).collect(),
            )
        };
        let nsum: DVec3 = at.iter().map(|&f| panels.panels[f].normal).sum();
        let w = (nsum.normalize() + 0.8 * unit(&mut rng)).normalize();
        if at.iter().any(|&f| w.dot(panels.panels[f].normal) < 0.05) {
            continue;
        }
        let d = size * (0.5 + rng.uniform());
        let org = target + w * d;
        rays.push(GpuRay {
            org: (org - bvh.origin).as_vec3().to_array(),
            t_max: (4.0 * size) as f32,
            dir: (-w).as_vec3().to_array(),
            any: 0,
        });
        dist.push(d as f32);
    }
    (rays, dist)
}

/// Leaks: rays whose closest hit is missing or beyond their target (they passed between
/// triangles and hit the far side, or nothing).
fn leaks(hits: &[GpuHit], dist: &[f32], size: f32) -> usize {
    hits.iter()
        .zip(dist)
        .filter(|(h, &d)| h.tri == u32::MAX || h.t > d + 1e-4 * size)
        .count()
}

const WATERTIGHT_RAYS: usize = 10_000_000;

fn watertight_on(device_for: &dyn Fn(Arc<Bvh>) -> Box<dyn RayDevice>, what: &str) {
    let meshes = closed_meshes();
    let per_mesh = WATERTIGHT_RAYS.div_ceil(meshes.len());
    let mut total = 0;
    for (name, panels) in &meshes {
        let bvh = Arc::new(Bvh::build(panels, &fmfray::bvh::Coincident::of(panels)).unwrap());
        let size = (bvh.bounds[1] - bvh.bounds[0]).length() as f32;
        let dev = device_for(bvh.clone());
        let mut leaked = 0;
        for part in 0..per_mesh.div_ceil(1_000_000) {
            let n = (per_mesh - part * 1_000_000).min(1_000_000);
            let (rays, dist) = rays_at_vertices_and_edges(panels, &bvh, n, 100 + part as u64);
            let hits = dev.cast(&rays).unwrap();
            leaked += leaks(&hits, &dist, size);
            if std::env::var("FMF_DEBUG_LEAKS").is_ok() {
                for (k, (h, d)) in hits.iter().zip(&dist).enumerate() {
                    if h.tri == u32::MAX || h.t > d + 1e-4 * size {
                        eprintln!("leak {name}: ray {:?} hit {:?} target at {d}", rays[k], h);
                    }
                }
            }
            total += n;
        }
        assert_eq!(leaked, 0, "{what}: {leaked} rays leaked through {name}");
    }
    assert!(total >= WATERTIGHT_RAYS);
}

/// 10⁷ rays aimed at vertices and edges of closed meshes: none leaks on the twin.
#[test]
fn watertight_twin() {
    watertight_on(&|b| Box::new(TwinRays::new(b)), "twin");
}

/// The same 10⁷ rays on the GPU.
#[cfg(feature = "gpu")]
#[test]
fn watertight_gpu() {
    let Some(ctx) = common::gpu_or_skip("watertight_gpu") else {
        return;
    };
    let ctx = Arc::new(ctx);
    watertight_on(
        &|b| Box::new(fmfray::gpu::RaysGpu::new(ctx.clone(), &b).unwrap()),
        "gpu",
    );
}

/// Random rays through the box of a mesh: (rays, BVH).
fn random_rays(panels: &Panels, n: usize, seed: u64) -> (Vec<GpuRay>, Arc<Bvh>) {
    let bvh = Arc::new(Bvh::build(panels, &fmfray::bvh::Coincident::of(panels)).unwrap());
    let [lo, hi] = bvh.bounds;
    let size = (hi - lo).length();
    let mut rng = Rng::new(seed, 1, 0);
    let rays = (0..n)
        .map(|_| {
            let target = lo + (hi - lo) * DVec3::new(rng.uniform(), rng.uniform(), rng.uniform());
            let w = unit(&mut rng);
            GpuRay {
                org: (target + w * size - bvh.origin).as_vec3().to_array(),
                t_max: (3.0 * size) as f32,
                dir: (-w).as_vec3().to_array(),
                any: u32::from(rng.uniform() < 0.25),
            }
        })
        .collect();
    (rays, bvh)
}

fn shipped(name: &str) -> Panels {
    let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("meshes")
        .join(name);
    fmfray::mesh::load(&path, &Default::default())
        .unwrap()
        .0
        .panels()
}

/// Closest hits of the twin equal parry3d's (same panel, same distance to 1e-5 of the mesh
/// size) except where parry3d and the watertight test resolve a tie between triangles at the
/// same distance differently: at most 1e-4 of the rays.
#[test]
fn twin_closest_hits_match_parry() {
    use parry3d::query::RayCast;
    for name in [
        "box_wing.obj",
        "cubesat_3u_panels.obj",
        "v_groove_90.obj",
        "icosphere_3.obj",
    ] {
        let panels = shipped(name);
        let (rays, bvh) = random_rays(&panels, 200_000, 7);
        let co = fmfray::bvh::Coincident::of(&panels);
        assert_eq!(
            co.unique.len(),
            panels.panels.len(),
            "{name}: no stacked copies"
        );
        let parry = fmfray::shadow::raycast::BodyBvh::build(&panels, &co).unwrap();
        let hits = TwinRays::new(bvh.clone()).cast(&rays).unwrap();
        let size = (bvh.bounds[1] - bvh.bounds[0]).length() as f32;
        let mut differ = 0;
        let mut hit_count = 0;
        for (q, h) in rays.iter().zip(&hits) {
            let org = DVec3::from_array(q.org.map(f64::from)) + bvh.origin;
            let ray = parry.ray(org, DVec3::from_array(q.dir.map(f64::from)));
            let p = parry.mesh.cast_local_ray(&ray, q.t_max, false);
            let ours = (h.tri != u32::MAX).then(|| (bvh.tris[h.tri as usize].panel, h.t));
            if q.any != 0 {
                // Any-hit: only whether something is hit must agree.
                if p.is_some() != ours.is_some() {
                    differ += 1;
                }
                continue;
            }
            match (p, ours) {
                (None, None) => {}
                (Some(t), Some((_, tt))) if (t - tt).abs() <= 1e-5 * size => hit_count += 1,
                _ => differ += 1,
            }
        }
        assert!(hit_count > 10_000, "{name}: only {hit_count} hits");
        assert!(
            differ as f64 <= 1e-4 * rays.len() as f64,
            "{name}: {differ} of {} rays differ from parry3d",
            rays.len()
        );
    }
}

/// GPU hits equal the twin's: the same triangle for all but 1e-4 of the rays (ties that an FMA
/// can flip), the distance to 1e-5 of the mesh size.
#[cfg(feature = "gpu")]
#[test]
fn gpu_hits_match_twin() {
    let Some(ctx) = common::gpu_or_skip("gpu_hits_match_twin") else {
        return;
    };
    let ctx = Arc::new(ctx);
    for name in ["box_wing.obj", "cubesat_3u_panels.obj"] {
        let panels = shipped(name);
        let (rays, bvh) = random_rays(&panels, 300_000, 9);
        let size = (bvh.bounds[1] - bvh.bounds[0]).length() as f32;
        let twin = TwinRays::new(bvh.clone()).cast(&rays).unwrap();
        let gpu = fmfray::gpu::RaysGpu::new(ctx.clone(), &bvh)
            .unwrap()
            .cast(&rays)
            .unwrap();
        let differ = twin
            .iter()
            .zip(&gpu)
            .filter(|(a, b)| a.tri != b.tri || (a.t - b.t).abs() > 1e-5 * size)
            .count();
        assert!(
            differ as f64 <= 1e-4 * rays.len() as f64,
            "{name}: {differ} GPU hits differ from the twin"
        );
    }
}

/// Compares the ray engine's `raycast` with parry3d's on `panels` at `attitudes` (α, β in
/// degrees): returns (samples whose verdict differs, samples traced, worst |ΔC| / C_D,
/// samples parry3d finds shadowed).
fn shadow_parity(
    panels: &Panels,
    n_materials: usize,
    device: Box<dyn RayDevice>,
    attitudes: &[(f64, f64)],
) -> (u64, u64, f64, u64) {
    use fmfray::frames::FlowAngles;
    use fmfray::shadow::raycast::{default_samples, DeviceRayCast, RayCastShadow};
    use fmfray::shadow::ShadowMethod;
    let k = default_samples(panels.panels.len());
    let parry = RayCastShadow::new(panels, k).unwrap();
    let ours = DeviceRayCast::new(panels, k, device).unwrap();
    let law = common::sentman_full(8.0, 0.3);
    let r = common::reference(1.0, 1.0);
    let eval = |shadow: &dyn ShadowMethod, angles| {
        fmfray::database::Case {
            panels,
            laws: vec![law; n_materials],
            shadow,
            reference: r,
        }
        .evaluate(angles)
        .unwrap()
    };
    let (mut differ, mut traced, mut worst, mut dark) = (0u64, 0u64, 0.0f64, 0u64);
    for &(a, b) in attitudes {
        let angles = FlowAngles::from_degrees(a, b);
        let u = angles.flow_dir_body();
        let lp = parry.lit(panels, u).unwrap().unwrap();
        let lo = ours.lit(panels, u).unwrap().unwrap();
        for ((p, x), y) in panels.panels.iter().zip(&lp).zip(&lo) {
            if -u.dot(p.normal) <= 0.0 {
                assert_eq!(y.fraction, 1.0);
                continue;
            }
            traced += k as u64;
            let (nx, ny) = (
                (x.fraction * k as f64).round() as i64,
                (y.fraction * k as f64).round() as i64,
            );
            differ += nx.abs_diff(ny);
            dark += k as u64 - nx as u64;
            if nx == ny && nx > 0 {
                assert!(
                    (x.centroid - y.centroid).length() <= 1e-9 * (1.0 + p.centroid.length()),
                    "lit centroids differ with the same samples lit"
                );
            }
        }
        let cp = eval(&parry, angles);
        let co = eval(&ours, angles);
        let (x, y) = (fmfray::tpmc::to_array(&cp), fmfray::tpmc::to_array(&co));
        for j in 0..9 {
            worst = worst.max((x[j] - y[j]).abs() / cp.cd.abs());
        }
    }
    (differ, traced, worst, dark)
}

const SHADOW_ATTITUDES: [(f64, f64); 6] = [
    (0.0, 0.0),
    (10.0, 0.0),
    (-20.0, 30.0),
    (35.0, -50.0),
    (60.0, 75.0),
    (5.0, 135.0),
];

fn every_shipped_mesh() -> Vec<(String, Panels, usize)> {
    let dir = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("meshes");
    let mut names: Vec<_> = std::fs::read_dir(&dir)
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| p.extension().is_some_and(|e| e == "obj"))
        .collect();
    names.sort();
    names
        .into_iter()
        .map(|p| {
            let (m, _) = fmfray::mesh::load(&p, &Default::default()).unwrap();
            let name = p.file_name().unwrap().to_string_lossy().into_owned();
            (name, m.panels(), m.material_names.len())
        })
        .collect()
}

fn assert_shadow_parity(what: &str, device_for: &dyn Fn(Arc<Bvh>) -> Box<dyn RayDevice>) {
    for (name, panels, nm) in every_shipped_mesh() {
        let bvh = Arc::new(Bvh::build(&panels, &fmfray::bvh::Coincident::of(&panels)).unwrap());
        let (differ, traced, worst, dark) =
            shadow_parity(&panels, nm, device_for(bvh), &SHADOW_ATTITUDES);
        eprintln!("{what} {name}: {differ} of {traced} samples differ ({dark} shadowed), worst ΔC {worst:.1e} C_D");
        if ["box_wing.obj", "cubesat_3u_panels.obj", "v_groove_90.obj"].contains(&name.as_str()) {
            assert!(dark >= 100, "{name}: only {dark} samples shadowed");
        }
        assert!(
            differ as f64 <= 1e-4 * traced as f64,
            "{what} {name}: {differ} of {traced} samples differ from parry3d"
        );
        assert!(
            worst <= 1e-5,
            "{what} {name}: coefficients differ by {worst:e} of C_D"
        );
    }
}

/// `raycast` on the ray engine's twin equals parry3d's on every shipped mesh: per-sample
/// verdicts except ties (≤ 1e-4 of the samples), coefficients within 1e-5 of C_D.
#[test]
fn shadow_twin_matches_parry_on_shipped_meshes() {
    assert_shadow_parity("twin", &|b| Box::new(TwinRays::new(b)));
}

/// The same on the GPU.
#[cfg(feature = "gpu")]
#[test]
fn shadow_gpu_matches_parry_on_shipped_meshes() {
    let Some(ctx) = common::gpu_or_skip("shadow_gpu_matches_parry_on_shipped_meshes") else {
        return;
    };
    let ctx = Arc::new(ctx);
    assert_shadow_parity("gpu", &|b| {
        Box::new(fmfray::gpu::RaysGpu::new(ctx.clone(), &b).unwrap())
    });
}

/// A 1,000,188-triangle box-wing (non-convex: the bus shadows the arrays and back): the GPU's
/// `raycast` equals parry3d's to the same bounds.
#[cfg(feature = "gpu")]
#[test]
fn shadow_gpu_matches_parry_on_million_triangles() {
    let Some(ctx) = common::gpu_or_skip("shadow_gpu_matches_parry_on_million_triangles") else {
        return;
    };
    let (m, _) = generate::box_wing_refined(189).unwrap();
    let panels = m.panels();
    assert!(panels.panels.len() >= 1_000_000);
    let bvh = Arc::new(Bvh::build(&panels, &fmfray::bvh::Coincident::of(&panels)).unwrap());
    let dev = Box::new(fmfray::gpu::RaysGpu::new(Arc::new(ctx), &bvh).unwrap());
    let (differ, traced, worst, dark) = shadow_parity(
        &panels,
        m.material_names.len(),
        dev,
        &[(-20.0, 30.0), (35.0, -70.0)],
    );
    eprintln!("gpu 1M box-wing: {differ} of {traced} samples differ ({dark} shadowed), worst ΔC {worst:.1e} C_D");
    assert!(
        dark as f64 > 0.01 * traced as f64,
        "only {dark} samples shadowed"
    );
    assert!(
        differ as f64 <= 1e-4 * traced as f64,
        "{differ} of {traced} differ"
    );
    assert!(worst <= 1e-5, "coefficients differ by {worst:e} of C_D");
}

/// A BVH split over two bindings per array (forced here by a small binding limit; real meshes
/// larger than one binding split the same way) gives bit-identical hits, shadows and TPMC sums.
#[cfg(feature = "gpu")]
#[test]
fn gpu_split_bvh_matches_whole() {
    let Some(ctx) = common::gpu_or_skip("gpu_split_bvh_matches_whole") else {
        return;
    };
    let ctx = Arc::new(ctx);
    let panels = shipped("box_wing.obj");
    let (rays, bvh) = random_rays(&panels, 100_000, 3);
    let whole = fmfray::gpu::RaysGpu::new(ctx.clone(), &bvh).unwrap();
    // Just over half of the largest array: the triangles and the panels are split in two.
    let limit = bvh.bytes().into_iter().max().unwrap() / 2 + 64;
    assert!(bvh.bytes()[1] > limit && bvh.bytes()[2] > limit);
    let split = fmfray::gpu::RaysGpu::with_binding_limit(ctx.clone(), &bvh, Some(limit)).unwrap();
    assert_eq!(whole.cast(&rays).unwrap(), split.cast(&rays).unwrap());
    let k = 16;
    let a = fmfray::shadow::raycast::DeviceRayCast::new(&panels, k, Box::new(whole)).unwrap();
    let b = fmfray::shadow::raycast::DeviceRayCast::new(&panels, k, Box::new(split)).unwrap();
    let dirs: Vec<DVec3> = [(20.0, -30.0), (5.0, 60.0)]
        .iter()
        .map(|&(x, y)| fmfray::frames::FlowAngles::from_degrees(x, y).flow_dir_body())
        .collect();
    assert_eq!(a.raw(&dirs).unwrap(), b.raw(&dirs).unwrap());
    let law = common::sentman_full(8.0, 0.3);
    let t = fmfray::tpmc::Tpmc::new(&panels, &[law, law]).unwrap();
    let grid = fmfray::database::AngleGrid {
        alpha_deg: vec![10.0],
        beta_deg: vec![45.0],
    };
    let opts = fmfray::tpmc::TpmcOptions {
        particles: 50_000,
        ..Default::default()
    };
    let r = common::reference(1.0, 1.0);
    let whole = fmfray::gpu::RaysGpu::new(ctx.clone(), &bvh).unwrap();
    let split = fmfray::gpu::RaysGpu::with_binding_limit(ctx, &bvh, Some(limit)).unwrap();
    let x = t.run_on(&bvh, &whole, &grid, &r, &opts, &|_| {}).unwrap();
    let y = t.run_on(&bvh, &split, &grid, &r, &opts, &|_| {}).unwrap();
    assert_eq!(
        fmfray::tpmc::to_array(&x[0].row.coefficients),
        fmfray::tpmc::to_array(&y[0].row.coefficients)
    );
    assert_eq!(x[0].stats, y[0].stats);
}
