//! Stability derivatives from the engine's own sweeps against docs/physics.md §7.3 (within 1 %).

mod common;
use common::*;
use fmfray::aero::Reference;
use fmfray::database::Case;
use fmfray::gsi::GsiModel;
use fmfray::mesh::generate;
use fmfray::shadow::BackFaceOnly;
use fmfray::stability::{cog_scan, derivatives, neutral_point, trim};
use std::f64::consts::PI;

fn sentman_k08() -> fmfray::gsi::PanelLaw {
    law(GsiModel::Sentman, 8.0, |p| p.accommodation = 0.8)
}

/// L/D = 5 cylinder, nose forward, reference base area and diameter: C_mα = −6.9724, 0, +6.9724
/// /rad at x_cg/L = 0.3, 0.5, 0.7.
#[test]
fn cylinder_cm_alpha() {
    let (m, _) = generate::cylinder(0.5, 5.0, 256, 20).unwrap();
    let p = m.panels();
    for (xcg, expect) in [(0.3, -6.9724), (0.5, 0.0), (0.7, 6.9724)] {
        let r = Reference {
            area: PI * 0.25,
            length: 1.0,
            point_body: [2.5 - xcg * 5.0, 0.0, 0.0],
        };
        let case = Case {
            panels: &p,
            laws: vec![sentman_k08()],
            shadow: &BackFaceOnly,
            reference: r,
        };
        let d = derivatives(&case, 0.0, 0.0).unwrap();
        assert!(
            (d.cm_alpha() - expect).abs() <= 0.01 * 6.9724,
            "x_cg/L = {xcg}: C_mα = {}",
            d.cm_alpha()
        );
        // Axisymmetric: C_nβ = −C_mα in body axes (β = −ψ), and a trim at α = β = 0.
        assert!((d.cn_beta() + d.cm_alpha()).abs() < 1e-9);
        let (a, b) = trim(&case, 10.0).unwrap();
        assert!(a.unwrap().abs() < 1e-6 && b.unwrap().abs() < 1e-6);
    }
}

/// Cone H = 2R (half-angle 26.57°), reference base area and base diameter: C_mα = −1.7976 /rad
/// at x/H = 0.25 and −0.5425 at 0.75 from the apex; neutral point at x/H = 0.966.
#[test]
fn cone_cm_alpha_and_neutral_point() {
    let (m, _) = generate::cone(0.5f64.atan(), 1.0, 256, 4).unwrap();
    let p = m.panels();
    let cma = |x_over_h: f64| {
        let r = Reference {
            area: PI,
            length: 2.0,
            point_body: [-2.0 * x_over_h, 0.0, 0.0],
        };
        let case = Case {
            panels: &p,
            laws: vec![sentman_k08()],
            shadow: &BackFaceOnly,
            reference: r,
        };
        derivatives(&case, 0.0, 0.0).unwrap().cm_alpha()
    };
    let (a, b) = (cma(0.25), cma(0.75));
    assert!((a + 1.7976).abs() <= 0.01 * 1.7976, "x/H = 0.25: {a}");
    assert!((b + 0.5425).abs() <= 0.01 * 0.5425, "x/H = 0.75: {b}");
    let neutral = 0.25 + 0.5 * (-a) / (b - a);
    assert!(
        (neutral - 0.966).abs() <= 0.01 * 0.966,
        "neutral point {neutral}"
    );
    assert!(
        cma(neutral).abs() < 1e-3,
        "C_mα vanishes at the neutral point"
    );
}

/// The centre-of-mass scan (one set of sweeps, moments transferred) equals the direct central
/// differences about each point, and finds the cone's neutral point (x/H = 0.966, §7.3).
#[test]
fn cog_scan_matches_direct_derivatives() {
    let (m, _) = generate::cone(0.5f64.atan(), 1.0, 256, 4).unwrap();
    let p = m.panels();
    let case_at = |x: f64| Case {
        panels: &p,
        laws: vec![sentman_k08()],
        shadow: &BackFaceOnly,
        reference: Reference {
            area: PI,
            length: 2.0,
            point_body: [x, 0.0, 0.0],
        },
    };
    // Apex at the origin, base at x = −2 (H = 2): x/H = 0.25 … 0.75 from the apex.
    let xs = [-0.5, -1.0, -1.5];
    let scan = cog_scan(&case_at(0.0), 0.0, 0.0, &xs).unwrap();
    for (c, &x) in scan.iter().zip(&xs) {
        let d = derivatives(&case_at(x), 0.0, 0.0).unwrap();
        assert!(
            (c.cm_alpha - d.cm_alpha()).abs() < 1e-9,
            "{c:?} vs {}",
            d.cm_alpha()
        );
        assert!((c.cn_beta - d.cn_beta()).abs() < 1e-9);
    }
    assert!((scan[0].cm_alpha + 1.7976).abs() <= 0.01 * 1.7976);
    let np = -neutral_point(&scan).unwrap() / 2.0;
    assert!(
        (np - 0.966).abs() <= 0.01 * 0.966,
        "neutral point x/H = {np}"
    );
}
