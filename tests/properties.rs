//! Invariants that any correct panel integrator satisfies (docs/physics.md §3, STYLE.md §8).

mod common;
use common::*;
use fmfray::aero::{integrate, Reference};
use fmfray::frames::FlowAngles;
use fmfray::gsi::GsiModel;
use fmfray::mesh::{generate, Mesh};
use glam::{DMat3, DVec3};

fn box_wing() -> Mesh {
    generate::box_wing().unwrap().0
}

/// A mirror-symmetric body (box-wing, symmetric in y): C_S(β) = −C_S(−β), C_D and C_L even in β.
#[test]
fn sideslip_symmetry() {
    let m = box_wing();
    let p = m.panels();
    for model in [GsiModel::Sentman, GsiModel::Newton, GsiModel::Cll] {
        let l = law(model, 6.0, |q| q.alpha_n = 0.8);
        for a in [-20.0, 0.0, 15.0] {
            for b in [5.0, 20.0, 60.0] {
                let pos = coefficients(&m, &p, l, reference(1.0, 1.2), a, b);
                let neg = coefficients(&m, &p, l, reference(1.0, 1.2), a, -b);
                assert!((pos.cs + neg.cs).abs() < 1e-12, "{model:?} α={a} β={b}");
                assert!((pos.cd - neg.cd).abs() < 1e-12 && (pos.cl - neg.cl).abs() < 1e-12);
                assert!(pos.cs.abs() > 1e-3, "side force should not vanish at β={b}");
            }
        }
    }
}

/// §3: C_M(r_ref + d) = C_M(r_ref) − d × C_F / L_ref.
#[test]
fn moment_transfer_identity() {
    let m = box_wing();
    let p = m.panels();
    let l = law(GsiModel::Sentman, 5.0, |q| q.accommodation = 0.9);
    let d = DVec3::new(0.31, -0.17, 0.42);
    for (a, b) in [(0.0, 0.0), (12.0, -7.0), (-40.0, 25.0)] {
        let r0 = Reference {
            area: 1.0,
            length: 1.2,
            point_body: [0.0; 3],
        };
        let r1 = Reference {
            point_body: d.to_array(),
            ..r0
        };
        let c0 = coefficients(&m, &p, l, r0, a, b);
        let c1 = coefficients(&m, &p, l, r1, a, b);
        let cf = DVec3::new(c0.cx, c0.cy, c0.cz);
        let expect = DVec3::new(c0.cmx, c0.cmy, c0.cmz) - d.cross(cf) / 1.2;
        let got = DVec3::new(c1.cmx, c1.cmy, c1.cmz);
        assert!(
            (got - expect).length() < 1e-12,
            "α={a} β={b}: {got} vs {expect}"
        );
    }
}

/// Rotating the mesh and the flow together leaves drag, force and moment magnitudes unchanged.
#[test]
fn rotation_invariance() {
    let m = box_wing();
    let p = m.panels();
    let rot = DMat3::from_euler(glam::EulerRot::ZYX, 0.7, -0.3, 1.1);
    let mut rotated = m.clone();
    for v in &mut rotated.vertices {
        // Rotate in the body frame: body = diag(1,−1,−1)·mesh, so conjugate.
        *v = fmfray::frames::body_to_mesh(rot * fmfray::frames::mesh_to_body(*v));
    }
    let pr = rotated.panels();
    let l = law(GsiModel::Sentman, 4.0, |q| q.accommodation = 0.7);
    for (a, b) in [(0.0, 0.0), (30.0, 10.0), (-65.0, 40.0)] {
        let u = FlowAngles::from_degrees(a, b).flow_dir_body();
        let s0 = integrate(&p.panels, &[l, l], None, u, DVec3::ZERO);
        let s1 = integrate(&pr.panels, &[l, l], None, rot * u, DVec3::ZERO);
        assert!(
            (s0.force.dot(u) - s1.force.dot(rot * u)).abs() < 1e-12,
            "drag α={a} β={b}"
        );
        assert!((rot * s0.force - s1.force).length() < 1e-12);
        assert!((rot * s0.moment - s1.moment).length() < 1e-12);
        assert!((s0.projected_area - s1.projected_area).abs() < 1e-12);
    }
}

/// The lit projected area of a convex body equals its silhouette: a unit cube at yaw 45°
/// shows √2 m².
#[test]
fn projected_area_of_cube() {
    let (m, _) = generate::cuboid(DVec3::ONE, [3, 3, 3], "default", "cube").unwrap();
    let c = coefficients(
        &m,
        &m.panels(),
        sentman_full(8.0, 0.3),
        reference(1.0, 1.0),
        0.0,
        45.0,
    );
    assert!((c.aproj_m2 - 2f64.sqrt()).abs() < 1e-12);
}

/// The result does not depend on rayon's thread count (partial sums are added in chunk order).
#[test]
fn thread_count_does_not_change_results() {
    let (m, _) = generate::icosphere(5, 1.0).unwrap();
    let p = m.panels();
    let l = sentman_full(8.0, 0.3);
    let run = |threads| {
        rayon::ThreadPoolBuilder::new()
            .num_threads(threads)
            .build()
            .unwrap()
            .install(|| coefficients(&m, &p, l, reference(1.0, 1.0), 13.0, 7.0))
    };
    assert_eq!(run(1), run(3));
}
