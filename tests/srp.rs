//! Solar radiation pressure (docs/physics.md §11) against closed forms: flat plates of black,
//! mirror and Lambertian surfaces at every incidence, spheres (`1 + 4ρ_d/9`), a box against
//! ADBSat's own `coeff_solar` sums, and a shield that hides a box from the Sun.

mod common;

use common::reference;
use fmfray::aero::Coefficients;
use fmfray::database::{AngleGrid, Case};
use fmfray::frames::FlowAngles;
use fmfray::mesh::generate::{self, MeshBuilder};
use fmfray::mesh::Panels;
use fmfray::shadow::{BackFaceOnly, ShadowKind, ShadowMethod};
use fmfray::srp::Optical;
use glam::DVec3;

fn run(
    panels: &Panels,
    laws: Vec<Optical>,
    shadow: &dyn ShadowMethod,
    a: f64,
    b: f64,
    area: f64,
) -> Coefficients {
    Case {
        panels,
        laws,
        shadow,
        reference: reference(area, 1.0),
    }
    .evaluate(FlowAngles::from_degrees(a, b))
    .unwrap()
}

/// A one-metre plate (two-sided, normal ±z of the mesh) lit at elevation α: γ = sin α on the
/// lit side. Along the light `C = γ(1 − ρ_s) + 2γ²(ρ_s γ + ρ_d/3)`, across it
/// `2γ (ρ_s γ + ρ_d/3) sin θ` (θ = 90° − α), for black, mirror, Lambertian and mixed surfaces.
#[test]
fn flat_plate_closed_forms_for_black_mirror_and_lambertian_surfaces() {
    let (mesh, _) = generate::flat_plate(1.0).unwrap();
    let p = mesh.panels();
    for (s, d) in [(0.0, 0.0), (1.0, 0.0), (0.0, 1.0), (0.3, 0.5)] {
        let law = Optical::new(s, d, "test").unwrap();
        for a in [1.0f64, 10.0, 30.0, 45.0, 60.0, 89.0, 90.0, -40.0] {
            let c = run(&p, vec![law], &BackFaceOnly, a, 0.0, 1.0);
            let g = a.to_radians().sin().abs();
            let sin_theta = (1.0 - g * g).max(0.0).sqrt();
            let along = g * (1.0 - s) + 2.0 * g * g * (s * g + d / 3.0);
            let across = 2.0 * g * (s * g + d / 3.0) * sin_theta;
            let tol = 1e-13;
            assert!(
                (c.cd - along).abs() < tol,
                "ρs {s} ρd {d} α {a}: C_D {} vs {along}",
                c.cd
            );
            let got = c.cs.hypot(c.cl);
            assert!(
                (got - across).abs() < tol,
                "ρs {s} ρd {d} α {a}: across {got} vs {across}"
            );
            // The lit area seen by the Sun.
            assert!((c.aproj_m2 - g).abs() < tol);
        }
        // Edge-on: no area, no force.
        let c = run(&p, vec![law], &BackFaceOnly, 0.0, 0.0, 1.0);
        assert!(c.cd.abs() < 1e-15 && c.cl.abs() < 1e-15, "{c:?}");
    }
}

/// A sphere takes `πR² P (1 + 4ρ_d/9)` along the light for any specular share (the specular
/// push integrates to the absorbed one it replaces), nothing across it, no moment about its
/// centre (to the faceting: 5e-6). Level-5 icosphere (20,480 faces), against its own silhouette
/// for the black case.
#[test]
fn sphere_takes_one_plus_four_ninths_of_its_diffuse_reflectivity() {
    let (mesh, _) = generate::icosphere(5, 1.0).unwrap();
    let p = mesh.panels();
    let area = std::f64::consts::PI;
    for (a, b) in [(0.0, 0.0), (37.0, -21.0), (-80.0, 10.0)] {
        let black = run(
            &p,
            vec![Optical::new(0.0, 0.0, "t").unwrap()],
            &BackFaceOnly,
            a,
            b,
            area,
        );
        // Exactly the silhouette (a convex body: Σ A γ over lit faces).
        assert!(
            (black.cd - black.aproj_m2 / area).abs() < 1e-12,
            "{black:?}"
        );
        assert!((black.cd - 1.0).abs() < 2e-3, "{black:?}");
        for (s, d) in [(1.0, 0.0), (0.5, 0.3), (0.0, 1.0), (0.2, 0.2)] {
            let c = run(
                &p,
                vec![Optical::new(s, d, "t").unwrap()],
                &BackFaceOnly,
                a,
                b,
                area,
            );
            let want = 1.0 + 4.0 * d / 9.0;
            assert!(
                (c.cd - want).abs() < 2e-3,
                "ρs {s} ρd {d} α {a} β {b}: {} vs {want}",
                c.cd
            );
            assert!(
                c.cs.hypot(c.cl) < 2e-3 && c.cmx.abs() + c.cmy.abs() + c.cmz.abs() < 5e-6,
                "{c:?}"
            );
        }
    }
}

/// A 2 × 1 × 0.5 m box offset from the reference point, mixed materials, at three Sun
/// directions: the force and moment coefficients equal ADBSat's sums of `coeff_solar` over the
/// lit faces (`C = Σ A [t c_s sin δ − n (c_n + c_s cos δ)] / A_ref`, moments with the face
/// centroids), transcribed here independently of the engine.
#[test]
fn box_equals_adbsat_coeff_solar_sums_over_lit_faces() {
    let mut b = MeshBuilder::default();
    b.material("bus");
    b.closed_box(
        DVec3::new(-0.7, -0.5, -0.25),
        DVec3::new(1.3, 0.5, 0.25),
        [1, 1, 1],
    );
    let mesh = b.build("box").unwrap().0;
    let p = mesh.panels();
    let law = Optical::new(0.25, 0.45, "t").unwrap();
    let reference = fmfray::aero::Reference {
        area: 1.7,
        length: 2.0,
        point_body: [0.1, -0.2, 0.05],
    };
    for (a, bb) in [(0.0, 0.0), (25.0, 40.0), (-60.0, 130.0)] {
        let angles = FlowAngles::from_degrees(a, bb);
        let got = Case {
            panels: &p,
            laws: vec![law],
            shadow: &BackFaceOnly,
            reference,
        }
        .evaluate(angles)
        .unwrap();
        let u = angles.flow_dir_body();
        let r0 = DVec3::from_array(reference.point_body);
        let (mut f, mut m) = (DVec3::ZERO, DVec3::ZERO);
        for q in &p.panels {
            let delta = (-u.dot(q.normal)).clamp(-1.0, 1.0).acos();
            if delta >= std::f64::consts::FRAC_PI_2 {
                continue; // facing away: no light
            }
            let (cn, cs) = (
                2.0 * (law.diffuse / 3.0 * delta.cos() + law.specular * delta.cos().powi(2)),
                ((1.0 - law.specular) * delta.cos()).max(0.0),
            );
            let t = q.normal.cross(u.cross(q.normal));
            let t = if t.length() > 1e-12 {
                t.normalize()
            } else {
                DVec3::ZERO
            };
            let df = q.area * (t * (cs * delta.sin()) - q.normal * (cn + cs * delta.cos()));
            f += df;
            m += (q.centroid - r0).cross(df);
        }
        let cf = f / reference.area;
        let cm = m / (reference.area * reference.length);
        for (x, y, what) in [
            (got.cx, cf.x, "cx"),
            (got.cy, cf.y, "cy"),
            (got.cz, cf.z, "cz"),
            (got.cmx, cm.x, "cmx"),
            (got.cmy, cm.y, "cmy"),
            (got.cmz, cm.z, "cmz"),
        ] {
            assert!(
                (x - y).abs() < 1e-13,
                "α {a} β {bb} {what}: {x} vs ADBSat {y}"
            );
        }
        assert!(got.cd > 0.0);
    }
}

/// A 3 m shield 1 m in front of a unit box, the Sun ahead: with ray-cast shadows the box's
/// front face is dark and the black body's push is the shield's 9 m² alone; without shadows
/// the front face adds its 1 m².
#[test]
fn a_shield_hides_the_box_from_the_sun_with_ray_cast_shadows() {
    let mesh = common::shielded_box();
    let p = mesh.panels();
    let black = vec![Optical::new(0.0, 0.0, "t").unwrap()];
    let ray = ShadowKind::Raycast
        .build(&p, &Default::default(), Default::default())
        .unwrap();
    let grid = AngleGrid {
        alpha_deg: vec![0.0],
        beta_deg: vec![0.0],
    };
    let shadowed = Case {
        panels: &p,
        laws: black.clone(),
        shadow: ray.as_ref(),
        reference: reference(1.0, 1.0),
    }
    .sweep(&grid, &|_| {})
    .unwrap();
    assert!(
        (shadowed[0].coefficients.cd - 9.0).abs() < 1e-9,
        "{:?}",
        shadowed[0]
    );
    let bare = run(&p, black, &BackFaceOnly, 0.0, 0.0, 1.0);
    assert!((bare.cd - 10.0).abs() < 1e-9, "{bare:?}");
}
