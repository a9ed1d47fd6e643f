//! TPMC against closed forms (docs/physics.md §6), the panel method on convex bodies, the exact
//! retro-reflection of a 90° V-groove, and multiple reflections on the box-wing.

mod common;

use common::{coefficients, law, reference, rel};
use fmfray::aero::Reference;
use fmfray::database::AngleGrid;
use fmfray::gsi::{GsiModel, PanelLaw};
use fmfray::mesh::{generate, Mesh};
use fmfray::tpmc::{to_array, Tpmc, TpmcOptions, TpmcRow};
use glam::DVec3;

/// Diffuse at T_w (Maxwell α_E = 1, the same as Sentman α_E = 1) or specular (α_E = 0), at
/// T_w/T∞ = `tau`.
fn maxwell(s: f64, tau: f64, diffuse: f64) -> PanelLaw {
    law(GsiModel::Maxwell, s, |p| {
        p.wall_temperature = 1000.0 * tau;
        p.accommodation = diffuse;
    })
}

fn run(mesh: &Mesh, law: PanelLaw, r: Reference, a: f64, b: f64, opts: &TpmcOptions) -> TpmcRow {
    run_all(mesh, law, r, a, b, opts).remove(0).1
}

/// The GPU context shared by this file's tests (`None`: skipped, reason printed once).
#[cfg(feature = "gpu")]
fn gpu() -> Option<std::sync::Arc<fmfray::gpu::GpuContext>> {
    static CTX: std::sync::OnceLock<Option<std::sync::Arc<fmfray::gpu::GpuContext>>> =
        std::sync::OnceLock::new();
    CTX.get_or_init(|| common::gpu_or_skip("tpmc on the GPU").map(std::sync::Arc::new))
        .clone()
}

/// One attitude on every engine: the CPU path (parry3d, SplitMix64; first), the ray engine's
/// twin and, when an adapter exists, the GPU (Philox4x32, f32). Each device result is asserted
/// within 3 combined σ of the CPU's on every coefficient (+ 1e-3 of C_D where σ vanishes by
/// symmetry), with the same particle count, and a GPU rerun is bit-identical.
fn run_all(
    mesh: &Mesh,
    law: PanelLaw,
    r: Reference,
    a: f64,
    b: f64,
    opts: &TpmcOptions,
) -> Vec<(&'static str, TpmcRow)> {
    let panels = mesh.panels();
    let laws = vec![law; mesh.material_names.len()];
    let t = Tpmc::new(&panels, &laws).unwrap();
    let grid = AngleGrid {
        alpha_deg: vec![a],
        beta_deg: vec![b],
    };
    let cpu = t.run(&grid, &r, opts, &|_| {}).unwrap().remove(0);
    let bvh = std::sync::Arc::new(t.bvh().unwrap());
    let twin = fmfray::rays::TwinRays::new(bvh.clone());
    #[cfg_attr(
        not(feature = "gpu"),
        expect(unused_mut, reason = "the GPU row is pushed")
    )]
    let mut out = vec![
        ("cpu", cpu),
        (
            "twin",
            t.run_on(&bvh, &twin, &grid, &r, opts, &|_| {})
                .unwrap()
                .remove(0),
        ),
    ];
    #[cfg(feature = "gpu")]
    if let Some(ctx) = gpu() {
        let dev = fmfray::gpu::RaysGpu::new(ctx, &bvh).unwrap();
        let g = t
            .run_on(&bvh, &dev, &grid, &r, opts, &|_| {})
            .unwrap()
            .remove(0);
        let again = t
            .run_on(&bvh, &dev, &grid, &r, opts, &|_| {})
            .unwrap()
            .remove(0);
        assert_eq!(
            to_array(&g.row.coefficients),
            to_array(&again.row.coefficients),
            "GPU rerun differs"
        );
        out.push(("gpu", g));
    }
    let (c, ce) = (
        to_array(&out[0].1.row.coefficients),
        to_array(&out[0].1.error),
    );
    for (name, row) in &out[1..] {
        let (d, de) = (to_array(&row.row.coefficients), to_array(&row.error));
        assert_eq!(row.stats.particles, out[0].1.stats.particles);
        for k in 0..9 {
            let sigma = (ce[k] * ce[k] + de[k] * de[k]).sqrt();
            assert!(
                (d[k] - c[k]).abs() <= 3.0 * sigma + 1e-3 * c[0].abs(),
                "{} α={a} β={b}: {name} coefficient {k} {} ± {} vs cpu {} ± {}",
                mesh.source.display(),
                d[k],
                de[k],
                c[k],
                ce[k]
            );
        }
        eprintln!(
            "  {name}: C_D {:.6} ± {:.6} (cpu {:.6} ± {:.6}, Δ/σ {:+.2})",
            d[0],
            de[0],
            c[0],
            ce[0],
            (d[0] - c[0]) / (ce[0] * ce[0] + de[0] * de[0]).sqrt()
        );
    }
    out
}

/// One convex case: TPMC C_D within 3σ of the panel method on the same mesh (exact for convex
/// bodies, one hit per molecule), within 3σ + the mesh's own faceting error of the closed form,
/// with σ ≤ 0.3 % of C_D at the default particle count.
fn convex(name: &str, mesh: &Mesh, law: PanelLaw, r: Reference, a: f64, exact: Option<f64>) {
    let panels = mesh.panels();
    let panel = coefficients(mesh, &panels, law, r, a, 0.0);
    let all = run_all(mesh, law, r, a, 0.0, &TpmcOptions::default());
    if let Some(e) = exact {
        for (engine, row) in &all[1..] {
            let (cd, sd) = (row.row.coefficients.cd, row.error.cd);
            assert!(
                (cd - e).abs() <= 3.0 * sd + (panel.cd - e).abs(),
                "{name}: {engine} TPMC {cd} ± {sd} vs exact {e} (panel {})",
                panel.cd
            );
        }
    }
    let t = &all[0].1;
    let (cd, sd) = (t.row.coefficients.cd, t.error.cd);
    eprintln!(
        "{name}: panel {:.6}  tpmc {cd:.6} ± {sd:.6} ({:.3} %)  z = {:.2}{}",
        panel.cd,
        100.0 * sd / cd,
        (cd - panel.cd) / sd,
        exact.map_or(String::new(), |e| format!("  exact {e:.6}"))
    );
    assert!(sd <= 0.003 * cd, "{name}: σ = {sd} > 0.3 % of {cd}");
    assert!(
        (cd - panel.cd).abs() <= 3.0 * sd,
        "{name}: TPMC {cd} ± {sd} vs panel method {}",
        panel.cd
    );
    // The other coefficients agree too (3σ, or 1e-3 of C_D where σ vanishes by symmetry).
    let (tp, te, pa) = (
        to_array(&t.row.coefficients),
        to_array(&t.error),
        to_array(&panel),
    );
    for k in 1..9 {
        assert!(
            (tp[k] - pa[k]).abs() <= 3.0 * te[k] + 1e-3 * cd,
            "{name}: coefficient {k}: {} ± {} vs {}",
            tp[k],
            te[k],
            pa[k]
        );
    }
    if let Some(e) = exact {
        assert!(
            (cd - e).abs() <= 3.0 * sd + (panel.cd - e).abs(),
            "{name}: TPMC {cd} ± {sd} vs exact {e} (panel {})",
            panel.cd
        );
    }
}

#[test]
fn sphere_diffuse_and_specular() {
    let (m, _) = generate::icosphere(4, 0.5).unwrap();
    let r = reference(std::f64::consts::PI * 0.25, 1.0);
    convex(
        "sphere s=2 diffuse τ=1",
        &m,
        maxwell(2.0, 1.0, 1.0),
        r,
        0.0,
        Some(3.0596449713),
    );
    convex(
        "sphere s=8 diffuse τ=0.3",
        &m,
        maxwell(8.0, 0.3, 1.0),
        r,
        0.0,
        Some(2.1120290094),
    );
    convex(
        "sphere s=2 specular",
        &m,
        maxwell(2.0, 1.0, 0.0),
        r,
        0.0,
        Some(2.468827),
    );
    convex(
        "sphere s=8 specular",
        &m,
        maxwell(8.0, 0.3, 0.0),
        r,
        0.0,
        Some(2.031128),
    );
}

/// Two-sided plate (§6.2), flow at 30° and 90° to the surface: the thermal part of the inflow
/// (molecules reaching the back face) matters at s = 2.
#[test]
fn plate_diffuse_and_specular() {
    let (m, _) = generate::flat_plate(1.0).unwrap();
    let r = reference(1.0, 1.0);
    convex(
        "plate s=2 diffuse 30°",
        &m,
        maxwell(2.0, 1.0, 1.0),
        r,
        30.0,
        Some(1.37714887),
    );
    convex(
        "plate s=8 diffuse 90°",
        &m,
        maxwell(8.0, 0.3, 1.0),
        r,
        90.0,
        Some(2.13697662),
    );
    convex(
        "plate s=8 specular 45°",
        &m,
        maxwell(8.0, 0.3, 0.0),
        r,
        45.0,
        Some(1.436311),
    );
    // Specular s = 2 at a = 30°, from §6.2's specular formula.
    let (s, a) = (2.0f64, 30f64.to_radians());
    let sa = a.sin();
    let exact = 4.0 * sa * sa / (std::f64::consts::PI.sqrt() * s) * (-s * s * sa * sa).exp()
        + 2.0 * sa / (s * s) * (1.0 + 2.0 * s * s * sa * sa) * libm::erf(s * sa);
    convex(
        "plate s=2 specular 30°",
        &m,
        maxwell(2.0, 1.0, 0.0),
        r,
        30.0,
        Some(exact),
    );
}

/// Incomplete accommodation: Sentman α_E = 0.8 (diffuse at the Koppenwallner T_r, first hits as
/// the panel law) and a Maxwell mix α_E = 0.6 (specular and diffuse at T_w) equal the panel method on
/// the plate, and CLL's closed-form fit (docs/physics.md §4.8, "unverified") is checked against the
/// CLL kernel itself: C_D within 0.3 % (+3σ), lift at grazing incidence within 3 %.
#[test]
fn incomplete_accommodation_and_cll_fit() {
    let (m, _) = generate::flat_plate(1.0).unwrap();
    let r = reference(1.0, 1.0);
    let sentman = law(GsiModel::Sentman, 8.0, |p| p.accommodation = 0.8);
    convex("plate sentman α_E=0.8 30°", &m, sentman, r, 30.0, None);
    convex(
        "plate maxwell α_E=0.6 s=3 60°",
        &m,
        maxwell(3.0, 0.3, 0.6),
        r,
        60.0,
        None,
    );
    let panels = m.panels();
    for (alpha_n, a) in [(0.5, 45.0), (0.5, 90.0), (0.2, 30.0), (0.5, 10.0)] {
        let cll = law(GsiModel::Cll, 8.0, |p| {
            p.alpha_n = alpha_n;
            p.sigma_t = 0.9;
        });
        let panel = coefficients(&m, &panels, cll, r, a, 0.0);
        let t = run(&m, cll, r, a, 0.0, &TpmcOptions::default());
        let (c, e) = (&t.row.coefficients, &t.error);
        eprintln!(
            "CLL α_n={alpha_n} a={a}°: C_D fit {:.5} kernel {:.5} ± {:.5}; C_L fit {:.5} kernel {:.5} ± {:.5}",
            panel.cd, c.cd, e.cd, panel.cl, c.cl, e.cl
        );
        assert!((c.cd - panel.cd).abs() <= 3.0 * e.cd + 0.003 * panel.cd);
        assert!((c.cl - panel.cl).abs() <= 3.0 * e.cl + 0.03 * panel.cl.abs().max(1e-3));
    }
}

/// Unit cube (§6.5: Sentman α_E = 1 at τ_w = 0.3, s = 8, yaw 0° and 45°) and end-on cylinder
/// L/r = 2 (§6.3).
#[test]
fn cube_and_cylinder() {
    let (cube, _) = generate::cuboid(DVec3::ONE, [1, 1, 1], "default", "cube").unwrap();
    let r = reference(1.0, 1.0);
    let sentman = common::sentman_full(8.0, 0.3);
    convex("cube s=8 yaw 0", &cube, sentman, r, 0.0, Some(2.419071));
    let t45 = run(&cube, sentman, r, 0.0, 45.0, &TpmcOptions::default());
    let (cd, sd) = (t45.row.coefficients.cd, t45.error.cd);
    eprintln!("cube s=8 yaw 45: tpmc {cd} ± {sd}, exact 3.112923");
    assert!((cd - 3.112923).abs() <= 3.0 * sd && sd <= 0.003 * cd);
    convex(
        "cube s=2 specular",
        &cube,
        maxwell(2.0, 1.0, 0.0),
        r,
        20.0,
        None,
    );
    convex(
        "cube s=8 specular",
        &cube,
        maxwell(8.0, 0.3, 0.0),
        r,
        30.0,
        None,
    );
    convex(
        "cube s=2 diffuse",
        &cube,
        maxwell(2.0, 1.0, 1.0),
        r,
        15.0,
        None,
    );
    let (cyl, _) = generate::cylinder(0.5, 1.0, 128, 1).unwrap();
    let rc = reference(std::f64::consts::PI * 0.25, 1.0);
    convex(
        "cylinder end-on s=2 τ=1",
        &cyl,
        maxwell(2.0, 1.0, 1.0),
        rc,
        0.0,
        Some(4.26441468),
    );
    convex(
        "cylinder end-on s=8 τ=0.3",
        &cyl,
        maxwell(8.0, 0.3, 1.0),
        rc,
        0.0,
        Some(2.41907141),
    );
    convex(
        "cylinder s=8 specular 40°",
        &cyl,
        maxwell(8.0, 0.3, 0.0),
        rc,
        40.0,
        None,
    );
}

/// A 90° V-groove facing the flow retro-reflects every molecule under specular hyperthermal
/// reflection: each molecule hits one sheet (turned by 90°, now parallel to the opening), then the
/// mirror point on the other (turned again) and leaves with its velocity reversed, so
/// `F = ṁ·2V = 2ρV²A_open` and `C_D = 4` on the opening area. The single-reflection panel method
/// gives `C_D = 2` (each sheet at γ = cos 45°: `c_p = 4γ² = 2`, half the opening each).
#[test]
fn v_groove_retro_reflects() {
    let (m, _) = generate::v_groove(1.0, 2.0).unwrap();
    let r = reference(2f64.sqrt() * 2.0, 1.0);
    let specular = maxwell(1e4, 0.3, 0.0);
    let panels = m.panels();
    let panel = coefficients(&m, &panels, specular, r, 0.0, 0.0);
    assert!((panel.cd - 2.0).abs() < 1e-3, "panel method {}", panel.cd);
    let t = run(&m, specular, r, 0.0, 0.0, &TpmcOptions::default());
    let c = &t.row.coefficients;
    eprintln!(
        "v-groove: tpmc C_D {} ± {}, C_L {} ± {}, stats {:?}",
        c.cd, t.error.cd, c.cl, t.error.cl, t.stats
    );
    // C_D = 4 only as s → ∞: thermal motion lets a fraction ~1/s of the molecules miss the
    // retro-reflection (hit once, or leave between the arms), C_D ≈ 4 − 1.5/s (an independent
    // DSMC code, SPARTA in free-molecular mode, finds ≈ 1.45/s). At s = 10⁴: within 3σ + 0.5/s.
    assert!(
        (c.cd - (4.0 - 1.5e-4)).abs() < 3.0 * t.error.cd + 0.5e-4,
        "C_D {} ± {}",
        c.cd,
        t.error.cd
    );
    // At s = 100 the gap (4 − C_D)·s is resolved on every engine: 1.5 within ±0.2.
    for (engine, row) in run_all(
        &m,
        maxwell(100.0, 0.3, 0.0),
        r,
        0.0,
        0.0,
        &TpmcOptions::default(),
    ) {
        let gap = (4.0 - row.row.coefficients.cd) * 100.0;
        eprintln!(
            "v-groove s = 100, {engine}: (4 − C_D)·s = {gap:.3} ± {:.3}",
            100.0 * row.error.cd
        );
        assert!((gap - 1.5).abs() < 0.2, "{engine}: (4 − C_D)·s = {gap}");
    }
    assert!(c.cl.abs() < 3.0 * t.error.cl + 1e-3 && c.cs.abs() < 1e-3);
    // Every molecule that enters hits exactly twice.
    assert!(t.stats.multi_hit_particles as f64 >= 0.999 * t.stats.hit_particles as f64);
    assert!((t.stats.hits as f64 / t.stats.hit_particles as f64 - 2.0).abs() < 1e-3);
    assert_eq!(t.stats.backside_hits, 0);
}

/// The shipped box-wing (Sentman, α_E = 1, s = 8): at α = 0, β = 45° the flow sweeps along the
/// edge-on arrays and into the bus side; molecules re-emitted from the bus side hit the arrays
/// (and back), which the panel method cannot see. TPMC gives a C_D several percent lower and a
/// side force of the opposite sign; at α = β = 0 (1.9 % multiple hits) the two agree.
#[test]
fn box_wing_multiple_reflections() {
    let (m, _) = generate::box_wing().unwrap();
    let r = reference(1.0, 1.2);
    let panels = m.panels();
    let law = common::sentman_full(8.0, 0.3);
    let shadow = fmfray::shadow::raycast::RayCastShadow::new(&panels, 64).unwrap();
    let case = fmfray::database::Case {
        panels: &panels,
        laws: vec![law; 2],
        shadow: &shadow,
        reference: r,
    };
    let grid = AngleGrid {
        alpha_deg: vec![0.0],
        beta_deg: vec![0.0, 45.0],
    };
    let t = Tpmc::new(&panels, &[law, law]).unwrap();
    let rows = t.run(&grid, &r, &TpmcOptions::default(), &|_| {}).unwrap();
    let p = case.sweep(&grid, &|_| {}).unwrap();
    for (t, p) in rows.iter().zip(&p) {
        eprintln!(
            "box-wing β={}: C_D panel {:.5} TPMC {:.5} ± {:.5}; C_S {:.5} vs {:.5} ± {:.5}; multi {:.4}",
            p.beta_deg,
            p.coefficients.cd,
            t.row.coefficients.cd,
            t.error.cd,
            p.coefficients.cs,
            t.row.coefficients.cs,
            t.error.cs,
            t.stats.multi_hit_particles as f64 / t.stats.hit_particles as f64
        );
        assert!(t.error.cd < 0.003 * t.row.coefficients.cd);
    }
    let (t0, p0) = (&rows[0], &p[0].coefficients);
    assert!((t0.row.coefficients.cd - p0.cd).abs() < 3.0 * t0.error.cd);
    let (t45, p45) = (&rows[1], &p[1].coefficients);
    let dcd = t45.row.coefficients.cd - p45.cd;
    assert!(dcd < -10.0 * t45.error.cd, "ΔC_D {dcd} ± {}", t45.error.cd);
    assert!(rel(t45.row.coefficients.cd, p45.cd) > 0.02);
    assert!(t45.row.coefficients.cs - p45.cs > 10.0 * t45.error.cs);
}

/// The deployed-panel CubeSat head-on (Sentman, α_E = 1): near the hinges the body's side walls
/// block the thermal molecules that would reach the panels from inboard directions, which the
/// hyperthermal shadow test cannot see. TPMC's C_D is several percent below the panel method at
/// s = 8, even with one hit per molecule, and the gap closes like 1/s: under 0.4 % (+3σ) at
/// s = 100.
#[test]
fn cubesat_thermal_shadowing_of_deployed_panels() {
    let (m, _) = generate::cubesat_3u_panels().unwrap();
    let panels = m.panels();
    let r = reference(0.07, 0.3405);
    // s = 100: 0.29 % here; an independent DSMC code (SPARTA, free-molecular mode) gives
    // 0.30–0.33 %. The bands catch a factor of two either way.
    for (s, lo, hi) in [(8.0, 0.03, 0.08), (100.0, 0.0022, 0.0038)] {
        let law = common::sentman_full(s, 0.3);
        let shadow = fmfray::shadow::raycast::RayCastShadow::new(&panels, 64).unwrap();
        let case = fmfray::database::Case {
            panels: &panels,
            laws: vec![law; 2],
            shadow: &shadow,
            reference: r,
        };
        let p = case
            .evaluate(fmfray::frames::FlowAngles::from_degrees(0.0, 0.0))
            .unwrap();
        let t = run(&m, law, r, 0.0, 0.0, &TpmcOptions::default());
        let one = run(
            &m,
            law,
            r,
            0.0,
            0.0,
            &TpmcOptions {
                max_bounces: 1,
                ..Default::default()
            },
        );
        let deficit = 1.0 - t.row.coefficients.cd / p.cd;
        eprintln!(
            "cubesat s={s}: panel {:.5}, TPMC {:.5} ± {:.5} (one hit {:.5}), deficit {:.2} %",
            p.cd,
            t.row.coefficients.cd,
            t.error.cd,
            one.row.coefficients.cd,
            100.0 * deficit
        );
        assert!(t.error.cd < 0.003 * p.cd);
        assert!(
            deficit > lo - 3.0 * t.error.cd / p.cd && deficit < hi + 3.0 * t.error.cd / p.cd,
            "s = {s}: deficit {deficit}"
        );
        assert!((one.row.coefficients.cd - t.row.coefficients.cd).abs() < 0.005 * p.cd);
    }
}

/// Results are bit-identical for any thread count (counter-based RNG, fixed batches), and the
/// per-panel loads add up to the total force.
#[test]
fn deterministic_across_threads_and_panel_loads_sum() {
    let (m, _) = generate::cubesat_3u_panels().unwrap();
    let panels = m.panels();
    let law = maxwell(6.0, 0.3, 0.8);
    let t = Tpmc::new(&panels, &[law, law]).unwrap();
    let r = reference(0.01, 0.34);
    let grid = AngleGrid {
        alpha_deg: vec![0.0, 30.0],
        beta_deg: vec![10.0],
    };
    let opts = TpmcOptions {
        particles: 50_000,
        ..Default::default()
    };
    let one = rayon::ThreadPoolBuilder::new()
        .num_threads(1)
        .build()
        .unwrap();
    let three = rayon::ThreadPoolBuilder::new()
        .num_threads(3)
        .build()
        .unwrap();
    let a = one.install(|| t.run(&grid, &r, &opts, &|_| {}).unwrap());
    let b = three.install(|| t.run(&grid, &r, &opts, &|_| {}).unwrap());
    for (x, y) in a.iter().zip(&b) {
        assert_eq!(to_array(&x.row.coefficients), to_array(&y.row.coefficients));
        assert_eq!(to_array(&x.error), to_array(&y.error));
        assert_eq!(x.stats, y.stats);
    }
    let other = t
        .run(&grid, &r, &TpmcOptions { seed: 2, ..opts }, &|_| {})
        .unwrap();
    assert_ne!(
        to_array(&other[0].row.coefficients),
        to_array(&a[0].row.coefficients)
    );
    let angles = fmfray::frames::FlowAngles::from_degrees(0.0, 10.0);
    let (_, loads) = t.run_with_loads(&grid, &r, &opts, &|_| {}).unwrap();
    let sum: DVec3 = loads.force_over_q.iter().copied().sum();
    let hits: u64 = loads.hits.iter().sum();
    let c = fmfray::aero::PanelSums {
        force: sum,
        moment: DVec3::ZERO,
        projected_area: 0.0,
    }
    .coefficients(&angles, &r);
    assert!((c.cd - a[0].row.coefficients.cd).abs() < 1e-12 * c.cd.abs());
    assert_eq!(hits, a[0].stats.hits);
    // The ray engine records the first attitude's loads on the device (fixed point): they sum
    // to its C_D to 1e-6 and count its hits; the GPU's match the twin's panel by panel (they
    // differ only where f32 transcendentals round differently: Σ|ΔF| ≤ 1e-6 Σ|F|).
    let bvh = std::sync::Arc::new(t.bvh().unwrap());
    let twin = fmfray::rays::TwinRays::new(bvh.clone());
    let device_loads = |dev: &dyn fmfray::rays::RayDevice| {
        let (rows, loads) = t
            .run_on_with_loads(&bvh, dev, &grid, &r, &opts, &|_| {})
            .unwrap();
        let sum: DVec3 = loads.force_over_q.iter().copied().sum();
        let c = fmfray::aero::PanelSums {
            force: sum,
            moment: DVec3::ZERO,
            projected_area: 0.0,
        }
        .coefficients(&angles, &r);
        assert!(
            (c.cd - rows[0].row.coefficients.cd).abs() < 1e-6 * c.cd.abs(),
            "{}: Σ loads C_D {} vs {}",
            dev.name(),
            c.cd,
            rows[0].row.coefficients.cd
        );
        assert_eq!(loads.hits.iter().sum::<u64>(), rows[0].stats.hits);
        loads
    };
    #[cfg_attr(
        not(feature = "gpu"),
        expect(unused_variables, reason = "compared with the GPU's")
    )]
    let lt = device_loads(&twin);
    #[cfg(feature = "gpu")]
    if let Some(ctx) = gpu() {
        let dev = fmfray::gpu::RaysGpu::new(ctx, &bvh).unwrap();
        let lg = device_loads(&dev);
        let (mut diff, mut total) = (0.0, 0.0);
        for (a, b) in lt.force_over_q.iter().zip(&lg.force_over_q) {
            diff += (*a - *b).length();
            total += a.length();
        }
        eprintln!(
            "device loads: GPU vs twin Σ|ΔF|/Σ|F| = {:.2e}",
            diff / total
        );
        assert!(
            diff <= 1e-6 * total,
            "GPU loads differ from the twin's by {diff} of {total}"
        );
    }
}

/// A device run split into many small dispatches (groups of batches, progress after each) gives
/// bit-identical rows and loads to one dispatch, on the twin and on the GPU.
#[test]
fn device_dispatch_groups_change_nothing() {
    let (m, _) = generate::box_wing().unwrap();
    let panels = m.panels();
    let law = common::sentman_full(8.0, 0.3);
    let t = Tpmc::new(&panels, &[law, law]).unwrap();
    let r = reference(1.0, 1.0);
    let grid = AngleGrid {
        alpha_deg: vec![10.0],
        beta_deg: vec![30.0],
    };
    let opts = TpmcOptions {
        particles: 64_000,
        ..Default::default()
    };
    let bvh = std::sync::Arc::new(t.bvh().unwrap());
    #[cfg_attr(not(feature = "gpu"), expect(unused_mut, reason = "the GPU is added"))]
    let mut devices: Vec<Box<dyn fmfray::rays::RayDevice>> =
        vec![Box::new(fmfray::rays::TwinRays::new(bvh.clone()))];
    #[cfg(feature = "gpu")]
    if let Some(ctx) = gpu() {
        devices.push(Box::new(fmfray::gpu::RaysGpu::new(ctx, &bvh).unwrap()));
    }
    for dev in &devices {
        let ticks = std::sync::atomic::AtomicUsize::new(0);
        let count = |_| {
            ticks.fetch_add(1, std::sync::atomic::Ordering::Relaxed);
        };
        let (a, la) = t
            .run_on_dispatching(&bvh, dev.as_ref(), &grid, &r, &opts, &|_| {}, 1 << 22)
            .unwrap();
        let (b, lb) = t
            .run_on_dispatching(&bvh, dev.as_ref(), &grid, &r, &opts, &count, 5_000)
            .unwrap();
        assert_eq!(
            to_array(&a[0].row.coefficients),
            to_array(&b[0].row.coefficients)
        );
        assert_eq!(to_array(&a[0].error), to_array(&b[0].error));
        assert_eq!(a[0].stats, b[0].stats);
        assert_eq!(la.force_over_q, lb.force_over_q);
        assert_eq!(la.hits, lb.hits);
        // 64 batches of 1,000 particles in groups of 5: 13 dispatches, a progress tick each.
        assert_eq!(ticks.into_inner(), 13, "{}", dev.name());
    }
}

/// Models without a scattering kernel and bad options are refused with the option named.
#[test]
fn bad_inputs_are_refused() {
    let (m, _) = generate::flat_plate(1.0).unwrap();
    let panels = m.panels();
    let newton = law(GsiModel::Newton, 8.0, |_| {});
    let e = Tpmc::new(&panels, &[newton]).err().unwrap().to_string();
    assert!(e.contains("invalid model") && e.contains("maxwell"), "{e}");
    let t = Tpmc::new(&panels, &[maxwell(8.0, 0.3, 1.0)]).unwrap();
    let grid = AngleGrid {
        alpha_deg: vec![0.0],
        beta_deg: vec![0.0],
    };
    let few = TpmcOptions {
        particles: 100,
        ..Default::default()
    };
    let e = t
        .run(&grid, &reference(1.0, 1.0), &few, &|_| {})
        .err()
        .unwrap()
        .to_string();
    assert!(e.contains("invalid particles"), "{e}");
}

/// The batch-means σ of the default injection (tight boxes, stratified entry) is honest: over
/// 24 seeds on the box-wing at β = 45°, the scatter of C_D about the seeds' mean matches the
/// reported σ (χ²/dof within [0.4, 1.8], a 99.9 % band for 23 degrees of freedom), and the
/// mean agrees with the bounding-box injection's within 3 combined σ.
#[test]
fn tight_injection_errors_are_honest() {
    let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("meshes/box_wing.obj");
    let (m, _) = fmfray::mesh::load(&path, &Default::default()).unwrap();
    let panels = m.panels();
    let laws = vec![common::sentman_full(8.0, 0.3); m.material_names.len()];
    let t = Tpmc::new(&panels, &laws).unwrap();
    let grid = AngleGrid {
        alpha_deg: vec![0.0],
        beta_deg: vec![45.0],
    };
    let r = reference(1.0, 1.0);
    let runs: Vec<TpmcRow> = (1..=24u64)
        .map(|seed| {
            let o = TpmcOptions {
                seed,
                particles: 100_000,
                ..Default::default()
            };
            t.run(&grid, &r, &o, &|_| {}).unwrap().remove(0)
        })
        .collect();
    let n = runs.len() as f64;
    let mean = runs.iter().map(|x| x.row.coefficients.cd).sum::<f64>() / n;
    let chi2 = runs
        .iter()
        .map(|x| ((x.row.coefficients.cd - mean) / x.error.cd).powi(2))
        .sum::<f64>()
        / (n - 1.0);
    eprintln!("box-wing β=45°: 24 seeds, mean C_D {mean:.5}, χ²/dof {chi2:.2}");
    assert!((0.4..=1.8).contains(&chi2), "χ²/dof = {chi2}");
    let boxed = t
        .run(
            &grid,
            &r,
            &TpmcOptions {
                injection: fmfray::tpmc::Injection::Box,
                particles: 2_000_000,
                ..Default::default()
            },
            &|_| {},
        )
        .unwrap()
        .remove(0);
    let sigma_mean = (runs.iter().map(|x| x.error.cd.powi(2)).sum::<f64>() / n / n).sqrt();
    let s = (sigma_mean.powi(2) + boxed.error.cd.powi(2)).sqrt();
    assert!(
        (mean - boxed.row.coefficients.cd).abs() <= 3.0 * s,
        "bvh {mean} vs box {} ± {s}",
        boxed.row.coefficients.cd
    );
}

/// A stack of exact copies (issue 13: 20,000 copies of one deployed-panel face, as an exporter
/// that writes a face many times leaves, `--drop-duplicates` not given) is one triangle in both
/// BVHs: TPMC rows, errors and statistics are bit-identical to the mesh without the copies on the
/// CPU engine and on the ray engine, every hit on the stack goes to its first panel, and the
/// copies cost no ray a test each (the BVH holds the original triangle count).
#[test]
fn stacked_copies_change_nothing_and_cost_nothing() {
    let (m, _) = generate::cubesat_3u_panels().unwrap();
    let plain = m.panels();
    // The face of the deployed panels with the largest area facing the flow at α = 0.
    let k = (0..plain.panels.len())
        .max_by(|&i, &j| {
            let f = |i: usize| plain.panels[i].area * plain.panels[i].normal.x.max(0.0);
            f(i).total_cmp(&f(j))
        })
        .unwrap();
    let mut stacked = plain.clone();
    const COPIES: usize = 20_000;
    for _ in 0..COPIES {
        stacked.panels.push(plain.panels[k]);
        stacked.corners.push(plain.corners[k]);
    }
    let law = maxwell(6.0, 0.3, 0.8);
    let r = reference(0.01, 0.34);
    let grid = AngleGrid {
        alpha_deg: vec![0.0, 30.0],
        beta_deg: vec![10.0],
    };
    let opts = TpmcOptions {
        particles: 20_000,
        ..Default::default()
    };
    let (tp, ts) = (
        Tpmc::new(&plain, &[law, law]).unwrap(),
        Tpmc::new(&stacked, &[law, law]).unwrap(),
    );
    let (bp, bs) = (tp.bvh().unwrap(), ts.bvh().unwrap());
    assert_eq!(
        bs.tris.len(),
        plain.panels.len(),
        "the copies are one triangle"
    );
    assert_eq!(bs.nodes, bp.nodes);
    let same = |a: &[TpmcRow], b: &[TpmcRow], engine: &str| {
        for (x, y) in a.iter().zip(b) {
            assert_eq!(
                to_array(&x.row.coefficients),
                to_array(&y.row.coefficients),
                "{engine}"
            );
            assert_eq!(to_array(&x.error), to_array(&y.error), "{engine}");
            assert_eq!(x.stats, y.stats, "{engine}");
        }
    };
    let (rp, lp) = tp.run_with_loads(&grid, &r, &opts, &|_| {}).unwrap();
    let (rs, ls) = ts.run_with_loads(&grid, &r, &opts, &|_| {}).unwrap();
    same(&rp, &rs, "cpu");
    assert!(lp.hits[k] > 0, "the stacked face is hit");
    assert_eq!(ls.hits[..plain.panels.len()], lp.hits[..]);
    assert!(ls.hits[plain.panels.len()..].iter().all(|&h| h == 0));
    let (bp, bs) = (std::sync::Arc::new(bp), std::sync::Arc::new(bs));
    let dp = fmfray::rays::TwinRays::new(bp.clone());
    let ds = fmfray::rays::TwinRays::new(bs.clone());
    same(
        &tp.run_on(&bp, &dp, &grid, &r, &opts, &|_| {}).unwrap(),
        &ts.run_on(&bs, &ds, &grid, &r, &opts, &|_| {}).unwrap(),
        "ray engine",
    );
}

/// A part of a grid run with `first_attitude` = its first attitude's index in the whole grid
/// gives the whole run's rows, errors and counts bit for bit, on the CPU engine and on the ray
/// engine (their random streams are keyed by that index), which is what `--shard` relies on.
#[test]
fn a_part_of_the_grid_equals_the_whole_run() {
    let (m, _) = generate::box_wing().unwrap();
    let p = m.panels();
    let law = maxwell(6.0, 0.3, 0.8);
    let t = Tpmc::new(&p, &[law, law]).unwrap();
    let r = reference(1.0, 1.0);
    let whole = AngleGrid {
        alpha_deg: vec![0.0, 10.0, 20.0],
        beta_deg: vec![0.0, 30.0],
    };
    // Attitudes 2..5 of the β-major list: α = 20 at β = 0, then the β = 30 row's first two.
    let parts = [
        (
            2,
            AngleGrid {
                alpha_deg: vec![20.0],
                beta_deg: vec![0.0],
            },
        ),
        (
            3,
            AngleGrid {
                alpha_deg: vec![0.0, 10.0],
                beta_deg: vec![30.0],
            },
        ),
    ];
    let opts = TpmcOptions {
        particles: 20_000,
        ..Default::default()
    };
    let bvh = std::sync::Arc::new(t.bvh().unwrap());
    let twin = fmfray::rays::TwinRays::new(bvh.clone());
    type Run<'a> = &'a dyn Fn(&AngleGrid, &TpmcOptions) -> Vec<TpmcRow>;
    let engines: [(&str, Run); 2] = [
        ("cpu", &|g, o| t.run(g, &r, o, &|_| {}).unwrap()),
        ("twin", &|g, o| {
            t.run_on(&bvh, &twin, g, &r, o, &|_| {}).unwrap()
        }),
    ];
    for (name, run) in engines {
        let all = run(&whole, &opts);
        let mut got = Vec::new();
        for (first, g) in &parts {
            got.extend(run(
                g,
                &TpmcOptions {
                    first_attitude: *first,
                    ..opts
                },
            ));
        }
        for (x, y) in got.iter().zip(&all[2..5]) {
            assert_eq!(
                to_array(&x.row.coefficients),
                to_array(&y.row.coefficients),
                "{name}"
            );
            assert_eq!(to_array(&x.error), to_array(&y.error), "{name}");
            assert_eq!(x.stats, y.stats, "{name}");
        }
        // Without the offset the streams differ.
        let plain = run(&parts[1].1, &opts);
        assert_ne!(
            to_array(&plain[0].row.coefficients),
            to_array(&all[3].row.coefficients)
        );
    }
}

/// Particles spread over machines: batch ranges traced apart, joined in any order, give the
/// rows of one run bit for bit (what `fmfray.distributed.tpmc` relies on); bad covers refused.
#[test]
fn batch_ranges_traced_apart_join_into_the_whole_run_bit_for_bit() {
    use fmfray::tpmc::BatchSums;
    let (mesh, _) = generate::box_wing().unwrap();
    let panels = mesh.panels();
    let l = maxwell(8.0, 0.3, 0.9);
    let laws = vec![l; mesh.material_names.len()];
    let t = Tpmc::new(&panels, &laws).unwrap();
    let r = reference(1.0, 1.0);
    let grid = AngleGrid {
        alpha_deg: vec![0.0, 30.0],
        beta_deg: vec![0.0, 45.0],
    };
    let opts = TpmcOptions {
        particles: 30_000,
        batches: 7,
        seed: 11,
        ..TpmcOptions::default()
    };
    let whole = t.run(&grid, &r, &opts, &|_| {}).unwrap();
    let part = |b: std::ops::Range<usize>| {
        (
            b.clone(),
            t.trace_batches(&grid, &r, &opts, b, &|_| {}).unwrap(),
        )
    };
    let parts = vec![part(5..7), part(0..2), part(2..5)];
    let sums = BatchSums::interleave(parts.clone(), 4, 7).unwrap();
    let joined = t.rows_from_batches(&grid, &r, &opts, &sums).unwrap();
    assert_eq!(joined.len(), 4);
    for (a, b) in whole.iter().zip(&joined) {
        // Debug prints every f64 in shortest round-trip form: equal text, equal bits.
        assert_eq!(
            format!("{a:?}"),
            format!("{b:?}"),
            "joined rows equal the whole run's"
        );
    }
    // A gap, an overlap or a missing part is refused with what to do.
    let gap = BatchSums::interleave(vec![parts[1].clone(), parts[0].clone()], 4, 7).unwrap_err();
    assert!(gap.to_string().contains("starting at batch 2"), "{gap}");
    let short = BatchSums::interleave(vec![parts[1].clone(), parts[2].clone()], 4, 7).unwrap_err();
    assert!(short.to_string().contains("end at 5 of 7"), "{short}");
    assert!(t.rows_from_batches(&grid, &r, &opts, &sums[1..]).is_err());
    assert!(t.trace_batches(&grid, &r, &opts, 3..9, &|_| {}).is_err());
}

/// The CPU reference path is exact wherever the mesh sits (issue 29): the box-wing moved
/// 1e6 m and 1e7 m (x and y) gives, for the same seed, the TPMC coefficients it gives at the
/// origin (moments about the moved reference point) to 1e-3 of their 1σ, and the ray-cast
/// shadows' panel-method C_D to 1e-9. Before the BVH was held about the mesh's centre, f32
/// rounding of the absolute positions gave TPMC C_D 7.39 against 7.49 at 1e6 m (25σ) and 1.60
/// at 1e7 m.
#[test]
fn far_from_the_origin_equals_at_the_origin() {
    let (m, _) = generate::box_wing().unwrap();
    let law = common::sentman_full(8.0, 0.3);
    let grid = AngleGrid {
        alpha_deg: vec![10.0],
        beta_deg: vec![30.0],
    };
    let opts = TpmcOptions {
        particles: 40_000,
        ..TpmcOptions::default()
    };
    let at = |d: DVec3| {
        let mut p = m.panels();
        for q in &mut p.panels {
            q.centroid += d;
        }
        for c in &mut p.corners {
            *c = c.map(|v| v + d);
        }
        let r = Reference {
            point_body: d.to_array(),
            ..reference(1.0, 1.2)
        };
        let t = Tpmc::new(&p, &[law, law]).unwrap();
        let row = t.run(&grid, &r, &opts, &|_| {}).unwrap().remove(0);
        let shadow = fmfray::shadow::raycast::RayCastShadow::new(&p, 16).unwrap();
        let case = fmfray::database::Case {
            panels: &p,
            laws: vec![law; 2],
            shadow: &shadow,
            reference: r,
        };
        let panel = case.sweep(&grid, &|_| {}).unwrap().remove(0).coefficients;
        (row, panel)
    };
    let (t0, p0) = at(DVec3::ZERO);
    for d in [DVec3::new(1e6, 1e6, 0.0), DVec3::new(1e7, 1e7, 0.0)] {
        let (t, p) = at(d);
        let (a, b, e) = (
            to_array(&t0.row.coefficients),
            to_array(&t.row.coefficients),
            to_array(&t0.error),
        );
        for k in 0..a.len() {
            assert!(
                (a[k] - b[k]).abs() <= 1e-3 * e[k] + 1e-12,
                "TPMC at {d}: coefficient {k} {} vs {} at the origin (σ {})",
                b[k],
                a[k],
                e[k]
            );
        }
        assert!(
            rel(p.cd, p0.cd) < 1e-9,
            "ray-cast C_D at {d}: {} vs {}",
            p.cd,
            p0.cd
        );
    }
}
