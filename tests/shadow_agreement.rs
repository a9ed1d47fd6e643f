//! Shadow methods side by side (issue: shadow methods): convex bodies equal the back-face rule
//! exactly; the grid-accelerated thesis test equals its brute-force version; ray casting and the
//! shadow map reproduce exact partial shadows (hyperthermal Newton) within 0.5 % of projected lit area,
//! C_D and C_m; the GPU map agrees with its CPU twin.

mod common;
use common::*;
use fmfray::aero::{integrate, PanelSums, Reference};
use fmfray::database::shadow_bench::lit_area;
use fmfray::database::Case;
use fmfray::frames::{mesh_to_body, FlowAngles};
use fmfray::gsi::GsiModel;
use fmfray::mesh::generate::{self, MeshBuilder};
use fmfray::mesh::{Mesh, Panels};
use fmfray::shadow::shadow_map::{CpuRaster, ShadowMap};
use fmfray::shadow::{panel, raycast::RayCastShadow, BackFaceOnly, ShadowMethod};
use glam::{DVec2, DVec3};

fn methods(p: &Panels) -> Vec<Box<dyn ShadowMethod>> {
    #[cfg_attr(
        not(feature = "gpu"),
        expect(unused_mut, reason = "the GPU map is added only with the gpu feature")
    )]
    let mut v: Vec<Box<dyn ShadowMethod>> = vec![
        Box::new(panel::PanelTest::ADBSAT),
        Box::new(panel::PanelTest::STRICT),
        Box::new(RayCastShadow::new(p, 16).unwrap()),
        Box::new(ShadowMap::new(Box::new(CpuRaster), None).unwrap()),
    ];
    #[cfg(feature = "gpu")]
    if let Some(ctx) = gpu_or_skip("shadow methods (GPU map)") {
        v.push(Box::new(
            ShadowMap::new(
                Box::new(fmfray::gpu::ShadowMapGpu::new(std::sync::Arc::new(ctx)).unwrap()),
                None,
            )
            .unwrap(),
        ));
    }
    v
}

#[test]
fn convex_bodies_equal_the_back_face_rule() {
    let bodies: Vec<Mesh> = vec![
        generate::icosphere(3, 1.0).unwrap().0,
        generate::cuboid(DVec3::new(1.0, 0.6, 0.4), [3, 2, 2], "default", "box")
            .unwrap()
            .0,
        generate::cylinder(0.5, 2.0, 48, 3).unwrap().0,
    ];
    for m in &bodies {
        let p = m.panels();
        for method in methods(&p) {
            // ADBSat's rule calls a back triangle "upstream" when its centroid is, and a long
            // lateral triangle of the cylinder has its centroid upstream of front panels it
            // does not hide: the faithful `panel` shadows some of them (shown in
            // `adbsat_rule_differs_where_adbsat_does`); `panel-strict` does not.
            if method.name() == "panel" && m.source.to_string_lossy().starts_with("cylinder") {
                continue;
            }
            for (a, b) in [(0.0, 0.0), (17.0, -23.0), (-50.0, 70.0), (90.0, 0.0)] {
                let u = FlowAngles::from_degrees(a, b).flow_dir_body();
                let lit = method.lit(&p, u).unwrap();
                if let Some(l) = &lit {
                    for (i, q) in p.panels.iter().enumerate() {
                        if -u.dot(q.normal) > 0.0 {
                            assert_eq!(
                                l[i].fraction,
                                1.0,
                                "{} {:?} α={a} β={b} panel {i}",
                                method.name(),
                                m.source
                            );
                            assert_eq!(l[i].centroid, q.centroid);
                        }
                    }
                }
                let l = law(GsiModel::Newton, 8.0, |_| {});
                let with = integrate(&p.panels, &[l], lit.as_deref(), u, DVec3::ZERO);
                let without = integrate(&p.panels, &[l], None, u, DVec3::ZERO);
                assert_eq!(
                    with,
                    without,
                    "{}: coefficients must equal the back-face rule",
                    method.name()
                );
            }
        }
    }
}

#[test]
fn thesis_test_grid_equals_brute_force() {
    for m in [
        generate::box_wing().unwrap().0,
        generate::cubesat_3u_panels().unwrap().0,
    ] {
        let p = m.panels();
        let mut shadowed = 0;
        for a in (-60..=60).step_by(15) {
            for b in (-60..=60).step_by(20) {
                let u = FlowAngles::from_degrees(a as f64, b as f64).flow_dir_body();
                for t in [panel::PanelTest::ADBSAT, panel::PanelTest::STRICT] {
                    let slow = panel::brute_force(&p, u, t);
                    // `None`: nothing can shadow (ADBSat's pre-filters may leave no candidate).
                    let fast = t.lit(&p, u).unwrap().unwrap_or_else(|| {
                        p.panels
                            .iter()
                            .map(|q| fmfray::shadow::LitPanel {
                                fraction: 1.0,
                                centroid: q.centroid,
                            })
                            .collect()
                    });
                    assert_eq!(fast, slow, "{:?} α={a} β={b}", t.rule);
                    shadowed += fast.iter().filter(|l| l.fraction == 0.0).count();
                }
            }
        }
        assert!(
            shadowed > 0,
            "these non-convex bodies must shadow something"
        );
    }
}

/// Exact Newton panel sums from flat regions: (outward normal, lit area, lit centroid), body frame.
fn exact_newton(regions: &[(DVec3, f64, DVec3)], u: DVec3, ref_point: DVec3) -> PanelSums {
    let mut s = PanelSums::default();
    for &(n, area, c) in regions {
        let g = -u.dot(n);
        if g <= 0.0 || area <= 0.0 {
            continue;
        }
        let f = -2.0 * g * g * area * n;
        s.force += f;
        s.moment += (c - ref_point).cross(f);
        s.projected_area += area * g;
    }
    s
}

/// Checks methods against an exact answer: lit area and C_D, C_m within `tol` (relative).
fn check_exact(
    name: &str,
    m: &Mesh,
    angles: FlowAngles,
    exact_lit: f64,
    exact: PanelSums,
    reference: Reference,
    tol: f64,
) {
    let p = m.panels();
    let u = angles.flow_dir_body();
    let exact_c = exact.coefficients(&angles, &reference);
    let l = law(GsiModel::Newton, 8.0, |_| {});
    for method in methods(&p) {
        let lit = method.lit(&p, u).unwrap();
        let area = lit_area(&p, &lit, u);
        let case = Case {
            panels: &p,
            laws: vec![l; m.material_names.len()],
            shadow: method.as_ref(),
            reference,
        };
        let c = case.evaluate(angles).unwrap();
        let (ea, ed, em) = (
            (area - exact_lit) / exact_lit,
            (c.cd - exact_c.cd) / exact_c.cd,
            (c.cmy - exact_c.cmy) / exact_c.cmy,
        );
        eprintln!("{name}: {:8} lit area {area:.5} (exact {exact_lit:.5}, {ea:+.2e})  C_D {:.5} ({ed:+.2e})  C_m {:.5} ({em:+.2e})", method.name(), c.cd, c.cmy);
        if method.name() != "panel" {
            assert!(
                ea.abs() < tol && ed.abs() < tol && em.abs() < tol,
                "{name} {}: errors {ea:e} {ed:e} {em:e}",
                method.name()
            );
        }
    }
    let none = Case {
        panels: &p,
        laws: vec![l; m.material_names.len()],
        shadow: &BackFaceOnly,
        reference,
    }
    .evaluate(angles)
    .unwrap();
    assert!(
        (none.cd - exact_c.cd).abs() > 4.0 * tol * exact_c.cd,
        "{name}: the shadow must matter"
    );
}

/// Two-sided plates (mesh frame): a 2 × 2 m plate in x = 0 centred on the x axis, meshed
/// `large_cells` × `large_cells`, and a 1 × 1 m plate with its lower corner at `small_corner`,
/// meshed `small_cells` × `small_cells`.
fn plates(large_cells: usize, small_corner: DVec3, small_cells: usize) -> Mesh {
    let mut b = MeshBuilder::default();
    b.material("large");
    b.two_sided_grid(
        DVec3::new(0.0, -1.0, -1.0),
        DVec3::Y * 2.0,
        DVec3::Z * 2.0,
        large_cells,
        large_cells,
    );
    b.material("small");
    b.two_sided_grid(small_corner, DVec3::Y, DVec3::Z, small_cells, small_cells);
    b.build("plates").unwrap().0
}

/// The exact Newton sums of [`plates`] with the small plate at (1, 0.6, −0.45) for flow along −x:
/// 3.6 m² of the large plate lit (its 0.4 m² shadow centred at (0, 0.8, 0.05)) and the whole
/// small plate; the reference (4 m², 2 m, about (−0.5, −0.3, 0.2), mesh frame).
fn plate_over_plate_newton(u: DVec3) -> (PanelSums, Reference) {
    let shadow_c = DVec3::new(0.0, 0.8, 0.05);
    let nx = mesh_to_body(DVec3::X);
    let refp = mesh_to_body(DVec3::new(-0.5, -0.3, 0.2));
    let exact = exact_newton(
        &[
            (nx, 3.6, mesh_to_body(-(0.4 * shadow_c) / 3.6)),
            (nx, 1.0, mesh_to_body(DVec3::new(1.0, 1.1, 0.05))),
        ],
        u,
        refp,
    );
    let reference = Reference {
        area: 4.0,
        length: 2.0,
        point_body: refp.to_array(),
    };
    (exact, reference)
}

/// A 1 m² plate 1 m upstream of a 2 × 2 m plate, offset so that 0.4 m² of the large plate is in
/// its shadow (edges not on the mesh grid). Flow along −x (α = β = 0).
#[test]
fn plate_over_plate_exact() {
    let m = plates(20, DVec3::new(1.0, 0.6, -0.45), 8);
    let angles = FlowAngles::from_degrees(0.0, 0.0);
    let u = angles.flow_dir_body();
    let (exact, reference) = plate_over_plate_newton(u);
    check_exact("plate over plate", &m, angles, 4.6, exact, reference, 5e-3);
}

fn hull(mut pts: Vec<DVec2>) -> Vec<DVec2> {
    pts.sort_by(|a, b| a.x.total_cmp(&b.x).then(a.y.total_cmp(&b.y)));
    let cross = |o: DVec2, a: DVec2, b: DVec2| (a - o).perp_dot(b - o);
    let mut h: Vec<DVec2> = Vec::new();
    for pass in 0..2 {
        let start = h.len();
        let iter: Box<dyn Iterator<Item = &DVec2>> = if pass == 0 {
            Box::new(pts.iter())
        } else {
            Box::new(pts.iter().rev())
        };
        for &p in iter {
            while h.len() >= start + 2 && cross(h[h.len() - 2], h[h.len() - 1], p) <= 0.0 {
                h.pop();
            }
            h.push(p);
        }
        h.pop();
    }
    h
}

/// Clips a convex polygon by the half-plane `x·axis ≥ value` (axis ±X or ±Y).
fn clip(poly: &[DVec2], axis: DVec2, value: f64) -> Vec<DVec2> {
    let mut out = Vec::new();
    for i in 0..poly.len() {
        let (a, b) = (poly[i], poly[(i + 1) % poly.len()]);
        let (da, db) = (a.dot(axis) - value, b.dot(axis) - value);
        if da >= 0.0 {
            out.push(a);
        }
        if (da >= 0.0) != (db >= 0.0) {
            out.push(a + (b - a) * (da / (da - db)));
        }
    }
    out
}

fn area_centroid(poly: &[DVec2]) -> (f64, DVec2) {
    let (mut a, mut c) = (0.0, DVec2::ZERO);
    for i in 0..poly.len() {
        let (p, q) = (poly[i], poly[(i + 1) % poly.len()]);
        let w = p.perp_dot(q);
        a += w;
        c += (p + q) * w;
    }
    (0.5 * a, c / (3.0 * a))
}

/// A box bus upstream of a solar array at α = 45°, β = 30°: the bus's shadow on the array plane
/// is the convex hull of its projected corners, clipped to the array (exact).
#[test]
fn bus_shadowing_array_exact() {
    let mut b = MeshBuilder::default();
    b.material("bus");
    b.closed_box(
        DVec3::new(-0.6, -0.5, -0.5),
        DVec3::new(0.6, 0.5, 0.5),
        [6, 5, 5],
    );
    b.material("array");
    b.two_sided_grid(DVec3::new(-0.5, 0.7, 0.0), DVec3::X, DVec3::Y * 2.0, 20, 40);
    let (m, _) = b.build("bus_array").unwrap();
    let angles = FlowAngles::from_degrees(45.0, 30.0);
    let u = angles.flow_dir_body();
    // Body frame: array in z_b = 0, x ∈ [−0.5, 0.5], y_b ∈ [−2.7, −0.7].
    let mut corners = Vec::new();
    for x in [-0.6, 0.6] {
        for y in [-0.5, 0.5] {
            for z in [-0.5, 0.5] {
                let p = mesh_to_body(DVec3::new(x, y, z));
                let q = p - (p.z / u.z) * u;
                corners.push(DVec2::new(q.x, q.y));
            }
        }
    }
    let mut poly = hull(corners);
    for (axis, v) in [
        (DVec2::X, -0.5),
        (-DVec2::X, -0.5),
        (DVec2::Y, -2.7),
        (-DVec2::Y, 0.7),
    ] {
        poly = clip(&poly, axis, v);
    }
    let (shadow_a, shadow_c) = area_centroid(&poly);
    assert!(shadow_a > 0.1 && shadow_a < 1.5, "shadow area {shadow_a}");
    let full_c = DVec2::new(0.0, -1.7);
    let lit_c = (2.0 * full_c - shadow_a * shadow_c) / (2.0 - shadow_a);
    // Front-facing array face: normal +z_b (γ = −u_z > 0 here).
    let mut regions = vec![(DVec3::Z, 2.0 - shadow_a, DVec3::new(lit_c.x, lit_c.y, 0.0))];
    // Bus faces, fully lit (nothing upstream of them).
    let half = DVec3::new(0.6, 0.5, 0.5);
    for k in 0..3 {
        for sgn in [-1.0, 1.0] {
            let mut n = DVec3::ZERO;
            n[k] = sgn;
            let area = 4.0 * half[(k + 1) % 3] * half[(k + 2) % 3];
            regions.push((n, area, n * half[k]));
        }
    }
    // Projected lit area Σ A γ (what `lit_area` measures).
    let lit_total: f64 = regions
        .iter()
        .filter(|r| -u.dot(r.0) > 0.0)
        .map(|r| r.1 * -u.dot(r.0))
        .sum();
    let refp = mesh_to_body(DVec3::new(-0.9, 0.0, 0.0));
    let exact = exact_newton(&regions, u, refp);
    let reference = Reference {
        area: 1.0,
        length: 1.2,
        point_body: refp.to_array(),
    };
    check_exact(
        "bus over array",
        &m,
        angles,
        lit_total,
        exact,
        reference,
        5e-3,
    );
}

/// Lit fractions stay in [0, 1] and lit centroids lie on their panel's plane.
#[test]
fn lit_data_is_consistent() {
    let m = generate::cubesat_3u_panels().unwrap().0;
    let p = m.panels();
    for method in methods(&p) {
        for (a, b) in [(10.0, 5.0), (-35.0, 40.0)] {
            let u = FlowAngles::from_degrees(a, b).flow_dir_body();
            if let Some(l) = method.lit(&p, u).unwrap() {
                for (q, x) in p.panels.iter().zip(&l) {
                    assert!((0.0..=1.0).contains(&x.fraction), "{}", method.name());
                    assert!(
                        q.normal.dot(x.centroid - q.centroid).abs() < 1e-6,
                        "{}: lit centroid off the plane",
                        method.name()
                    );
                }
            }
        }
    }
}

/// GPU map vs CPU twin: pixel counts identical up to pixel centres within rounding of an edge.
#[cfg(feature = "gpu")]
#[test]
fn gpu_map_matches_twin() {
    use fmfray::shadow::shadow_map::Rasteriser;
    let Some(ctx) = gpu_or_skip("gpu_map_matches_twin") else {
        return;
    };
    let gpu = fmfray::gpu::ShadowMapGpu::new(std::sync::Arc::new(ctx)).unwrap();
    for m in [
        generate::box_wing().unwrap().0,
        generate::cubesat_3u_panels().unwrap().0,
        generate::icosphere(5, 1.0).unwrap().0,
    ] {
        let p = m.panels();
        let map = ShadowMap::new(Box::new(CpuRaster), None).unwrap();
        for (a, b) in [(0.0, 0.0), (20.0, -30.0), (-45.0, 60.0)] {
            let s = map.setup(&p, FlowAngles::from_degrees(a, b).flow_dir_body());
            let twin = CpuRaster.rasterise(&s.tris, s.res).unwrap();
            let g = gpu.rasterise(&s.tris, s.res).unwrap();
            let total: u64 = twin.iter().map(|c| u64::from(c.total)).sum();
            let diff: u64 = twin
                .iter()
                .zip(&g)
                .map(|(x, y)| u64::from(x.total.abs_diff(y.total) + x.visible.abs_diff(y.visible)))
                .sum();
            let same = twin.iter().zip(&g).filter(|(x, y)| x == y).count();
            eprintln!("{:?} α={a} β={b}: res {:?}, {} of {} triangles identical, |Δpixels| = {diff} of {total}", m.source, s.res, same, twin.len());
            assert!(
                diff as f64 <= 1e-3 * total as f64,
                "pixel counts differ by {diff} of {total}"
            );
        }
    }
}

/// The shadow map's default resolution keeps the projected lit-area error ≤ 1e-3 on coarse
/// plate assemblies (two offset plates meshed 16 × 16, exact shadow known) and on every shipped
/// mesh (against ray casting with 4096 rays per panel, whose own error is a few 1e-4), at the
/// attitudes of `bench-shadow`.
#[test]
fn map_default_resolution_is_accurate() {
    let map = ShadowMap::new(Box::new(CpuRaster), None).unwrap();
    // Coarse plates: a 1 m² plate 1 m upstream of a 2 × 2 m plate, 16 × 16 cells each, offset
    // so that 0.4 m² of the large plate is shadowed (edges off the mesh grid).
    let m = plates(16, DVec3::new(1.0, 0.6, -0.45), 16);
    let p = m.panels();
    let angles = FlowAngles::from_degrees(0.0, 0.0);
    let u = angles.flow_dir_body();
    let area = lit_area(&p, &map.lit(&p, u).unwrap(), u);
    let (exact, reference) = plate_over_plate_newton(u);
    let exact_c = exact.coefficients(&angles, &reference);
    let c = Case {
        panels: &p,
        laws: vec![law(GsiModel::Newton, 8.0, |_| {}); 2],
        shadow: &map,
        reference,
    }
    .evaluate(angles)
    .unwrap();
    let (ea, ed, en) = (
        (area - 4.6) / 4.6,
        (c.cd - exact_c.cd) / exact_c.cd,
        (c.cmz - exact_c.cmz) / exact_c.cmz,
    );
    eprintln!("plates 16×16, map default: lit area {ea:+.2e}, C_D {ed:+.2e}, C_n {en:+.2e}");
    assert!(ea.abs() <= 1e-3, "plates: lit-area error {ea:e}");
    assert!(
        ed.abs() <= 1e-3 && en.abs() <= 5e-3,
        "plates: C_D {ed:e}, C_n {en:e}"
    );
    // A second offset: the small plate over y ∈ [−1.3, −0.3], z ∈ [0.35, 1.35] shadows
    // 0.7 × 0.65 = 0.455 m² of the large one.
    let m2 = plates(16, DVec3::new(1.0, -1.3, 0.35), 16);
    let p2 = m2.panels();
    let area = lit_area(&p2, &map.lit(&p2, u).unwrap(), u);
    let ea = (area - 4.545) / 4.545;
    eprintln!("plates 16×16 (second offset), map default: lit area {ea:+.2e}");
    assert!(
        ea.abs() <= 1e-3,
        "plates (second offset): lit-area error {ea:e}"
    );
    // Every shipped mesh.
    let dir = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("meshes");
    let mut paths: Vec<_> = std::fs::read_dir(&dir)
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| p.extension().is_some_and(|e| e == "obj"))
        .collect();
    paths.sort();
    for path in paths {
        let (m, _) = fmfray::mesh::load(&path, &Default::default()).unwrap();
        let p = m.panels();
        if p.panels.len() > 20_000 {
            continue; // icosphere_5: convex, no shadow to resolve (the map is exact there)
        }
        let rays = RayCastShadow::new(&p, 4096).unwrap();
        let mut worst: f64 = 0.0;
        for (a, b) in fmfray::database::shadow_bench::attitudes(7) {
            let u = FlowAngles::from_degrees(a, b).flow_dir_body();
            let truth = lit_area(&p, &rays.lit(&p, u).unwrap(), u);
            let got = lit_area(&p, &map.lit(&p, u).unwrap(), u);
            worst = worst.max(((got - truth) / truth).abs());
        }
        eprintln!(
            "{}: map default, worst lit-area error {worst:.2e}",
            path.display()
        );
        assert!(
            worst <= 1e-3,
            "{}: lit-area error {worst:e}",
            path.display()
        );
    }
}

/// `shadowAnaly.m` as ADBSat has it since its commit 3228f08 (PR #5, March 2025), transcribed
/// from its description, in wind axes (x_w against the flow): the 90.0001° split, the two
/// pre-filters on the upstream extents (1e-4 file units), the sign pre-filter, `insidetri`
/// (u ≥ 0, v ≥ 0, u + v < 1) and the plane side: the candidate's centroid `c` shadowed when
/// `n·(c − A) > 1e-5` file units, `n` the shadower's unit normal and `A` its first corner.
/// `unit` is the file unit in metres (the mesh's `--scale`). Independent of the library's grid
/// and projection; returns the shadowed panels.
fn shadow_analy(p: &Panels, u: DVec3, unit: f64) -> Vec<bool> {
    let xw = -u;
    let yw = if xw.x.abs() < 0.9 { DVec3::X } else { DVec3::Y }
        .cross(xw)
        .normalize();
    let zw = xw.cross(yw);
    let w = |v: DVec3| [xw.dot(v), yw.dot(v), zw.dot(v)];
    let delta: Vec<f64> = p
        .panels
        .iter()
        .map(|q| (-u.dot(q.normal)).clamp(-1.0, 1.0).acos().to_degrees())
        .collect();
    let back: Vec<usize> = (0..p.panels.len())
        .filter(|&i| delta[i] > 90.0001)
        .collect();
    let front: Vec<usize> = (0..p.panels.len())
        .filter(|&i| delta[i] <= 90.0001)
        .collect();
    let xmin = |i: usize| {
        p.corners[i]
            .iter()
            .map(|&v| w(v)[0])
            .fold(f64::INFINITY, f64::min)
    };
    let xmax = |i: usize| {
        p.corners[i]
            .iter()
            .map(|&v| w(v)[0])
            .fold(f64::NEG_INFINITY, f64::max)
    };
    let mut shad = vec![false; p.panels.len()];
    if front.is_empty() || back.is_empty() {
        return shad;
    }
    let min_f = front.iter().map(|&i| xmin(i)).fold(f64::INFINITY, f64::min);
    let max_b = back
        .iter()
        .map(|&i| xmin(i))
        .fold(f64::NEG_INFINITY, f64::max);
    let f_pot: Vec<usize> = front
        .into_iter()
        .filter(|&i| xmin(i) - max_b < 1e-4 * unit)
        .collect();
    let b_pot: Vec<usize> = back
        .into_iter()
        .filter(|&j| xmax(j) - min_f > 1e-4 * unit)
        .collect();
    for &i in &f_pot {
        let c = w(p.panels[i].centroid);
        shad[i] = b_pot.iter().any(|&j| {
            let t = p.corners[j].map(|v| {
                let q = w(v);
                [q[1] - c[1], q[2] - c[2]]
            });
            let straddles = |k: usize| {
                t.iter()
                    .map(|q| q[k].signum() * f64::from(q[k] != 0.0))
                    .sum::<f64>()
                    .abs()
                    < 3.0
            };
            if !(straddles(0) && straddles(1)) {
                return false;
            }
            let (a, b, cc) = (t[0], t[1], t[2]);
            let v0 = [cc[0] - a[0], cc[1] - a[1]];
            let v1 = [b[0] - a[0], b[1] - a[1]];
            let v2 = [-a[0], -a[1]];
            let d = |x: [f64; 2], y: [f64; 2]| x[0] * y[0] + x[1] * y[1];
            let inv = 1.0 / (d(v0, v0) * d(v1, v1) - d(v0, v1) * d(v0, v1));
            let uu = (d(v1, v1) * d(v0, v2) - d(v0, v1) * d(v1, v2)) * inv;
            let vv = (d(v0, v0) * d(v1, v2) - d(v0, v1) * d(v0, v2)) * inv;
            let (n, a) = (p.panels[j].normal, p.corners[j][0]);
            uu >= 0.0 && vv >= 0.0 && uu + vv < 1.0 && n.dot(p.panels[i].centroid - a) > 1e-5 * unit
        });
    }
    shad
}

/// `--shadow panel` is ADBSat's rule, decision for decision (against the transcription above),
/// and it differs from the strict rule where ADBSat's does: a box behind a shield, whose faces
/// parallel to the flow ADBSat shadows — equal for Newton (they carry no Newton load), lower
/// Sentman drag (they lose their thermal shear). On a convex cylinder, whose long triangles'
/// upstream centroids shadowed front panels they do not hide under ADBSat's rule before
/// 3228f08, the plane-side rule shadows nothing, as the strict one.
#[test]
fn adbsat_rule_differs_where_adbsat_does() {
    let m = common::shielded_box();
    let cyl = generate::cylinder(0.5, 2.0, 48, 3).unwrap().0;
    for (mesh, attitudes) in [
        (&m, vec![(0.0, 0.0), (5.0, 0.0), (10.0, -10.0)]),
        (&cyl, vec![(17.0, -23.0), (-50.0, 70.0), (0.0, 0.0)]),
    ] {
        let p = mesh.panels();
        for (a, bb) in attitudes {
            let u = FlowAngles::from_degrees(a, bb).flow_dir_body();
            let want = shadow_analy(&p, u, 1.0);
            let got: Vec<bool> = match panel::PanelTest::ADBSAT.lit(&p, u).unwrap() {
                Some(l) => l.iter().map(|x| x.fraction == 0.0).collect(),
                None => vec![false; p.panels.len()],
            };
            assert_eq!(got, want, "{:?} α={a} β={bb}", mesh.source);
            if std::ptr::eq(mesh, &cyl) {
                assert!(got.iter().all(|&s| !s), "convex: nothing shadowed");
            }
        }
    }
    // The shielded box at α = β = 0: the four side faces (γ = 0) are shadowed by ADBSat's rule
    // only; the front face by both.
    let p = m.panels();
    let u = FlowAngles::from_degrees(0.0, 0.0).flow_dir_body();
    let adb = panel::PanelTest::ADBSAT.lit(&p, u).unwrap().unwrap();
    let strict = panel::PanelTest::STRICT.lit(&p, u).unwrap().unwrap();
    let side = |i: usize| {
        let q = &p.panels[i];
        q.centroid.x.abs() < 0.5 && q.normal.x.abs() < 1e-12
    };
    let sides: Vec<usize> = (0..p.panels.len()).filter(|&i| side(i)).collect();
    assert_eq!(sides.len(), 4 * 8);
    assert!(sides
        .iter()
        .all(|&i| adb[i].fraction == 0.0 && strict[i].fraction == 1.0));
    let reference = Reference {
        area: 1.0,
        length: 1.0,
        point_body: [0.0; 3],
    };
    let cd = |l: fmfray::gsi::PanelLaw, t: &panel::PanelTest| {
        Case {
            panels: &p,
            laws: vec![l; m.material_names.len()],
            shadow: t,
            reference,
        }
        .evaluate(FlowAngles::from_degrees(0.0, 0.0))
        .unwrap()
        .cd
    };
    let newton = law(GsiModel::Newton, 8.0, |_| {});
    let (na, ns) = (
        cd(newton, &panel::PanelTest::ADBSAT),
        cd(newton, &panel::PanelTest::STRICT),
    );
    assert!((na - ns).abs() < 1e-12, "Newton {na} vs {ns}");
    let sentman = law(GsiModel::Sentman, 8.0, |_| {});
    let (sa, ss) = (
        cd(sentman, &panel::PanelTest::ADBSAT),
        cd(sentman, &panel::PanelTest::STRICT),
    );
    let rel = (ss - sa) / ss;
    eprintln!(
        "shielded box, Sentman s = 8: C_D ADBSat rule {sa:.6}, strict {ss:.6} ({:.2} %)",
        100.0 * rel
    );
    // The difference is the four 1 m² side faces' thermal shear, lost under ADBSat's rule: at
    // γ = 0 Sentman's shear is c_τ = sδ h(0) = 1/(s√π) per unit area (docs/physics.md §4.5; its
    // pressure adds no drag), so ΔC_D = 4/(s√π) = 0.282095 at s = 8, A_ref = 1 m² — closed form,
    // to 1e-9, which pins the README's 1.45 %.
    let exact = 4.0 / (8.0 * std::f64::consts::PI.sqrt());
    assert!(
        ((ss - sa) - exact).abs() < 1e-9 * exact,
        "Sentman: ADBSat {sa}, strict {ss}: ΔC_D {} vs 4/(s√π) = {exact}",
        ss - sa
    );
    assert!((100.0 * rel - 1.45).abs() < 0.005, "README: 1.45 % ({rel})");
}

/// Stacks of exact copies (issue 13): `ShadowKind::build` runs the method on the distinct faces
/// and gives each copy its first's lit part. For the panel tests and ray casting that is exactly
/// what the method gives on the whole stacked mesh (a copy decides and blocks what its first
/// does); for every method, the distinct faces' results equal those of the mesh without copies,
/// and the copies equal their first. 30 copies each of five faces of the shielded box (both
/// sides of one shield face among them) at three attitudes.
#[test]
fn stacked_copies_take_their_firsts_lit_part() {
    use fmfray::shadow::{ShadowKind, ShadowOptions};
    let plain = common::shielded_box().panels();
    let n = plain.panels.len();
    let mut stacked = plain.clone();
    let picked = [0, 5, n - 1, n - 2, n / 2];
    for _ in 0..30 {
        for &k in &picked {
            stacked.panels.push(plain.panels[k]);
            stacked.corners.push(plain.corners[k]);
        }
    }
    let first = |i: usize| {
        if i < n {
            i
        } else {
            picked[(i - n) % picked.len()]
        }
    };
    let opts = ShadowOptions {
        samples: Some(16),
        map_res: None,
        file_unit: None,
    };
    for kind in [
        ShadowKind::Panel,
        ShadowKind::PanelStrict,
        ShadowKind::Raycast,
        ShadowKind::Map,
    ] {
        let on_stack = kind.build(&stacked, &opts, Default::default()).unwrap();
        let on_plain = kind.build(&plain, &opts, Default::default()).unwrap();
        let direct: Option<Box<dyn ShadowMethod>> = match kind {
            ShadowKind::Panel => Some(Box::new(panel::PanelTest::ADBSAT)),
            ShadowKind::PanelStrict => Some(Box::new(panel::PanelTest::STRICT)),
            ShadowKind::Raycast => Some(Box::new(RayCastShadow::new(&stacked, 16).unwrap())),
            _ => None,
        };
        for (a, bb) in [(0.0, 0.0), (12.0, -7.0), (-30.0, 40.0)] {
            let u = FlowAngles::from_degrees(a, bb).flow_dir_body();
            let got = on_stack.lit(&stacked, u).unwrap().unwrap();
            let want = on_plain.lit(&plain, u).unwrap().unwrap();
            for (i, g) in got.iter().enumerate() {
                assert_eq!(*g, want[first(i)], "{kind:?} α={a} β={bb} panel {i}");
            }
            if let Some(d) = &direct {
                assert_eq!(
                    got,
                    d.lit(&stacked, u).unwrap().unwrap(),
                    "{kind:?} α={a} β={bb}"
                );
            }
        }
        // Asked about other panels than it was built for: an error, not a wrong answer.
        assert!(on_stack
            .lit(&plain, FlowAngles::from_degrees(0.0, 0.0).flow_dir_body())
            .is_err());
    }
}

/// Panels from triangles given in the body frame (corners counter-clockwise seen from outside).
fn panels_of(triangles: &[[DVec3; 3]]) -> Panels {
    let panels = triangles
        .iter()
        .map(|t| {
            let av = 0.5 * (t[1] - t[0]).cross(t[2] - t[0]);
            fmfray::mesh::Panel {
                centroid: (t[0] + t[1] + t[2]) / 3.0,
                normal: av.normalize(),
                area: av.length(),
                material: 0,
            }
        })
        .collect();
    Panels {
        panels,
        corners: triangles.to_vec(),
    }
}

/// The front plate of the two-triangle cases (body frame, flow along −x at α = β = 0): its
/// centroid at the origin, its normal (0.6, 0, 0.8), reaching 4 m downstream.
fn front_plate() -> [DVec3; 3] {
    [
        DVec3::new(-4.0, 0.0, 3.0),
        DVec3::new(2.0, -2.0, -1.5),
        DVec3::new(2.0, 2.0, -1.5),
    ]
}

/// Is each panel shadowed (lit fraction 0) by `t` at α = β = 0?
fn shadowed_by(t: &dyn ShadowMethod, p: &Panels) -> Vec<bool> {
    let u = FlowAngles::from_degrees(0.0, 0.0).flow_dir_body();
    match t.lit(p, u).unwrap() {
        Some(l) => l.iter().map(|x| x.fraction == 0.0).collect(),
        None => vec![false; p.panels.len()],
    }
}

/// ADBSat's rule since 3228f08 (issue 29): a long back-facing plate whose centroid is 1.15 m
/// upstream of the front plate's, and whose projection covers it, but whose plane meets the
/// front plate's upstream ray 0.1 m *behind* it (`n·(c − A) = −0.08 m`), does not shadow it.
/// The rule before 3228f08 (centroids compared) shadowed it; the strict rule and ray casting
/// light it too, as the geometry says.
#[test]
fn adbsat_plane_side_rule_lights_a_plate_behind_a_long_upstream_one() {
    let front = front_plate();
    // The plane x = −0.1 + 0.75 z, normal (−0.8, 0, 0.6); first corner (−0.475, −1, −0.5).
    let back = [
        DVec3::new(-0.475, -1.0, -0.5),
        DVec3::new(4.4, 0.0, 6.0),
        DVec3::new(-0.475, 1.0, -0.5),
    ];
    let p = panels_of(&[front, back]);
    assert!((p.panels[0].normal - DVec3::new(0.6, 0.0, 0.8)).length() < 1e-15);
    assert!((p.panels[1].normal - DVec3::new(-0.8, 0.0, 0.6)).length() < 1e-15);
    assert!(p.panels[0].centroid.length() < 1e-15);
    // The old rule's reason to shadow: the back plate's centroid 1.15 m upstream.
    assert!((p.panels[1].centroid.x - 1.15).abs() < 1e-12);
    let side = p.panels[1].normal.dot(p.panels[0].centroid - back[0]);
    assert!((side + 0.08).abs() < 1e-12, "n·(c − A) = {side}");
    let u = FlowAngles::from_degrees(0.0, 0.0).flow_dir_body();
    assert_eq!(shadow_analy(&p, u, 1.0), vec![false, false]);
    assert_eq!(
        shadowed_by(&panel::PanelTest::ADBSAT, &p),
        vec![false, false]
    );
    assert_eq!(
        shadowed_by(&panel::PanelTest::STRICT, &p),
        vec![false, false]
    );
    let rays = RayCastShadow::new(&p, 64).unwrap();
    let lit = rays.lit(&p, u).unwrap();
    assert!(lit.is_none_or(|l| l[0].fraction > 0.0));
}

/// ADBSat's tolerances are in the file's units (issue 29): a back-facing plate 2e-5 file units
/// ahead of the front plate shadows it (2e-5 > 1e-5), in metres and in a mesh read in mm
/// (`--scale 0.001`, where it is 2e-8 m ahead and the tolerance 1e-8 m). Unscaled, the mm mesh
/// would see the plate within 1e-5 m and light the front one.
#[test]
fn adbsat_tolerances_scale_with_the_file_unit() {
    use fmfray::shadow::{ShadowKind, ShadowOptions};
    let d = 2e-5;
    let back = [
        DVec3::new(d, -1.0, -1.0),
        DVec3::new(d, 0.0, 1.0),
        DVec3::new(d, 1.0, -1.0),
    ];
    let u = FlowAngles::from_degrees(0.0, 0.0).flow_dir_body();
    for unit in [1.0, 1e-3, 0.0254] {
        let scaled = |t: [DVec3; 3]| t.map(|v| v * unit);
        let p = panels_of(&[scaled(front_plate()), scaled(back)]);
        let want = vec![true, false];
        assert_eq!(shadow_analy(&p, u, unit), want, "unit {unit}");
        let test = panel::PanelTest::ADBSAT.in_file_units(unit);
        assert_eq!(shadowed_by(&test, &p), want, "unit {unit}");
        assert_eq!(panel::brute_force(&p, u, test)[0].fraction, 0.0);
        let built = ShadowKind::Panel
            .build(
                &p,
                &ShadowOptions {
                    file_unit: Some(unit),
                    ..Default::default()
                },
                Default::default(),
            )
            .unwrap();
        assert_eq!(shadowed_by(built.as_ref(), &p), want, "unit {unit}");
        if unit < 1e-2 {
            // Metres' tolerances on the mm mesh: 2e-8 m is within 1e-5 m, so lit.
            assert_eq!(
                shadowed_by(&panel::PanelTest::ADBSAT, &p),
                vec![false, false]
            );
        }
    }
}
