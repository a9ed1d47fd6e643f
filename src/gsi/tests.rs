//! Per-panel check values of docs/physics.md §4.10 (thesis reference case: s = 8, T_w = 300 K,
//! T∞ = 1000 K), to 1e-6 absolute (the table prints six decimals).

use super::*;

const TOL: f64 = 1e-6;

fn law(model: GsiModel, edit: impl FnOnce(&mut SurfaceParams)) -> PanelLaw {
    let mut p = SurfaceParams::default();
    edit(&mut p);
    let fs = FreeStream::from_speed_ratio(8.0, 1000.0, Species::O).unwrap();
    PanelLaw::new(model, &p, &fs).unwrap()
}

fn g(delta_deg: f64) -> f64 {
    delta_deg.to_radians().cos()
}

fn check(l: &PanelLaw, rows: &[(f64, f64, f64)]) {
    for &(d, cp, ct) in rows {
        let (a, b) = l.coefficients(g(d));
        assert!((a - cp).abs() < TOL, "{:?} δ={d}: c_p {a} vs {cp}", l.model);
        assert!((b - ct).abs() < TOL, "{:?} δ={d}: c_τ {b} vs {ct}", l.model);
    }
}

#[test]
fn newton_table() {
    let l = law(GsiModel::Newton, |_| {});
    check(
        &l,
        &[
            (0.0, 2.0, 0.0),
            (30.0, 1.5, 0.0),
            (60.0, 0.5, 0.0),
            (85.0, 0.015192, 0.0),
            (90.0, 0.0, 0.0),
            (120.0, 0.0, 0.0),
        ],
    );
}

#[test]
fn schaaf_chambre_table() {
    let l = law(GsiModel::SchaafChambre, |_| {});
    check(
        &l,
        &[
            (0.0, 2.136977, 0.0),
            (30.0, 1.620719, 0.866025),
            (60.0, 0.576301, 0.866025),
            (85.0, 0.041097, 0.188714),
            (90.0, 0.012092, 0.070524),
        ],
    );
}

#[test]
fn sentman_koppenwallner_table() {
    let l = law(GsiModel::Sentman, |p| p.accommodation = 0.8);
    assert!((l.tr_over_tinf - 6.64).abs() < 1e-12);
    check(
        &l,
        &[
            (0.0, 2.586537, 0.0),
            (30.0, 2.010049, 0.866025),
            (60.0, 0.801081, 0.866025),
            (85.0, 0.083679, 0.188714),
            (90.0, 0.027944, 0.070524),
        ],
    );
}

#[test]
fn sentman_moe_table() {
    let l = law(GsiModel::Sentman, |p| {
        p.accommodation = 0.8;
        p.tr_convention = TrConvention::Moe;
    });
    assert!((l.tr_over_tinf - 8.773_333_333_333).abs() < 1e-9);
    for &(d, cp) in &[
        (0.0, 2.671872),
        (30.0, 2.083951),
        (60.0, 0.843748),
        (85.0, 0.091761),
        (90.0, 0.030953),
    ] {
        assert!((l.coefficients(g(d)).0 - cp).abs() < TOL, "δ={d}");
    }
}

#[test]
fn cook_table() {
    let l = law(GsiModel::Cook, |p| p.accommodation = 0.8);
    check(
        &l,
        &[
            (0.0, 2.604612, 0.0),
            (30.0, 2.023609, 0.866025),
            (60.0, 0.802306, 0.866025),
            (85.0, 0.067888, 0.173648),
            (90.0, 0.0, 0.0),
        ],
    );
}

#[test]
fn storch_table() {
    let l = law(GsiModel::Storch, |_| {});
    for &(d, cp) in &[
        (0.0, 2.121352),
        (30.0, 1.605094),
        (60.0, 0.560676),
        (85.0, 0.025769),
        (90.0, 0.0),
    ] {
        assert!((l.coefficients(g(d)).0 - cp).abs() < TOL, "δ={d}");
    }
}

#[test]
fn maxwell_check_value() {
    let l = law(GsiModel::Maxwell, |p| p.accommodation = 0.5);
    check(&l, &[(30.0, 2.325984, 0.433013)]);
}

#[test]
fn cll_check_values() {
    let l = law(GsiModel::Cll, |p| {
        p.alpha_n = 0.9;
        p.sigma_t = 0.9;
    });
    check(
        &l,
        &[
            (0.0, 2.659603, 0.0),
            (30.0, 2.000607, 0.779423),
            (60.0, 0.681971, 0.779423),
        ],
    );
}

/// docs/physics.md §4.6: DRIA is algebraically Sentman with the Koppenwallner `T_r`. The two are
/// coded independently, so this compares two implementations.
#[test]
fn dria_equals_sentman_koppenwallner() {
    for &a in &[0.0, 0.5, 0.8, 1.0] {
        for &s in &[1.5, 8.0, 20.0] {
            let fs = FreeStream::from_speed_ratio(s, 1000.0, Species::O).unwrap();
            let p = SurfaceParams {
                accommodation: a,
                ..Default::default()
            };
            let d = PanelLaw::new(GsiModel::Dria, &p, &fs).unwrap();
            let sm = PanelLaw::new(GsiModel::Sentman, &p, &fs).unwrap();
            for i in 0..=40 {
                let gm = -1.0 + 0.05 * i as f64;
                let (x, y) = (d.coefficients(gm), sm.coefficients(gm));
                assert!(
                    (x.0 - y.0).abs() < 1e-12 && (x.1 - y.1).abs() < 1e-12,
                    "α={a} s={s} γ={gm}"
                );
            }
        }
    }
}

/// Maxwell with α_E = 0 is specular: at s → ∞ it gives 4γ², twice Newton.
#[test]
fn specular_hyperthermal_limit() {
    let fs = FreeStream::from_speed_ratio(5000.0, 1000.0, Species::O).unwrap();
    let p = SurfaceParams {
        accommodation: 0.0,
        ..Default::default()
    };
    let m = PanelLaw::new(GsiModel::Maxwell, &p, &fs).unwrap();
    let (cp, ct) = m.coefficients(0.6);
    assert!((cp - 4.0 * 0.36).abs() < 1e-3 && ct == 0.0);
}

/// CLL at α_n = 1 is Schaaf–Chambré with σ_n = 1.
#[test]
fn cll_switch_at_full_accommodation() {
    let c = law(GsiModel::Cll, |p| p.sigma_t = 0.7);
    let sc = law(GsiModel::SchaafChambre, |p| p.sigma_t = 0.7);
    for i in 0..=10 {
        let gm = -1.0 + 0.2 * i as f64;
        assert_eq!(c.coefficients(gm), sc.coefficients(gm));
    }
}

#[test]
fn out_of_range_parameters_are_errors() {
    let fs = FreeStream::from_speed_ratio(8.0, 1000.0, Species::O).unwrap();
    let bad = [
        SurfaceParams {
            wall_temperature: -1.0,
            ..Default::default()
        },
        SurfaceParams {
            accommodation: 1.2,
            ..Default::default()
        },
        SurfaceParams {
            sigma_n: f64::NAN,
            ..Default::default()
        },
        SurfaceParams {
            alpha_n: 0.0,
            ..Default::default()
        },
    ];
    for p in bad {
        assert!(PanelLaw::new(GsiModel::Sentman, &p, &fs).is_err(), "{p:?}");
    }
    assert!(FreeStream::from_speed_ratio(0.0, 1000.0, Species::O).is_err());
    assert!(FreeStream::from_speed_ratio(8.0, -5.0, Species::O).is_err());
    let ar = FreeStream::from_speed_ratio(8.0, 1000.0, Species::Ar).unwrap();
    let msg = PanelLaw::new(
        GsiModel::Cll,
        &SurfaceParams {
            alpha_n: 0.9,
            ..Default::default()
        },
        &ar,
    )
    .unwrap_err()
    .to_string();
    assert!(msg.contains("Ar"), "{msg}");
}

/// `s = V / sqrt(2 R T / M)`: 7800 m/s in atomic oxygen at 1000 K.
#[test]
fn speed_ratio_from_velocity() {
    let fs = FreeStream::from_velocity(7800.0, 16.0, 1000.0, Species::O).unwrap();
    let expect = 7800.0 / (2.0 * 8.314_462_618 / 0.016 * 1000.0_f64).sqrt();
    assert!((fs.speed_ratio - expect).abs() < 1e-12);
    assert!((fs.speed_ratio - 7.65108).abs() < 1e-5);
}

/// Issue 13, item 1: the ranges that keep every law finite, and the law's own check of its
/// coefficients at every incidence (reached here by building a law past the range checks).
#[test]
fn out_of_range_flows_and_non_finite_laws_are_refused() {
    for (s, t) in [(1e-3, 1000.0), (1e5, 1000.0), (8.0, 0.5), (8.0, 1e6)] {
        assert!(
            FreeStream::from_speed_ratio(s, t, Species::O).is_err(),
            "s {s}, T {t}"
        );
    }
    assert!(FreeStream::from_speed_ratio(0.01, 1.0, Species::O).is_ok());
    let hot = SurfaceParams {
        wall_temperature: 2e4,
        ..Default::default()
    };
    let fs = FreeStream::from_speed_ratio(8.0, 1000.0, Species::O).unwrap();
    let e = PanelLaw::new(GsiModel::Sentman, &hot, &fs)
        .unwrap_err()
        .to_string();
    assert!(e.contains("invalid t_wall") && e.contains("1e4"), "{e}");
    for model in GsiModel::ALL {
        let mut law = PanelLaw::new(model, &SurfaceParams::default(), &fs).unwrap();
        assert!(law.check_finite().is_ok(), "{model:?}");
        if model != GsiModel::Newton {
            // s → 0 past the range check: every law's 1/s (Cook's T_w/T_i ∝ 1/s²) overflows.
            law.s = 0.0;
            let Err(e) = law.check_finite() else {
                panic!("{model:?} finite with s = 0")
            };
            let e = e.to_string();
            assert!(
                e.contains("beyond what it can evaluate") && e.contains("`t_wall`"),
                "{model:?}: {e}"
            );
        }
    }
}

/// Schamberg's law (§4.11) in its limits: ν = 1, α_E = 0, φ₀ = 0 is the hyperthermal specular
/// Schaaf–Chambré limit (Storch with σ_n = σ_t = 0: `c_p = 4γ²`, `c_τ = 0`) and meets Schaaf &
/// Chambré's specular law at s = 10⁴; a beam along the normal (ν large) spread by the cosine law
/// (φ₀ = 90°) is Cook's diffuse hyperthermal law for any α_E, so with full accommodation it is
/// the diffuse hyperthermal limit; the beam never points into the wall (φ₀ is clipped to θ_r).
#[test]
fn schamberg_limits() {
    let fs = FreeStream::from_speed_ratio(1e4, 1000.0, Species::O).unwrap();
    let fs8 = FreeStream::from_speed_ratio(8.0, 1000.0, Species::O).unwrap();
    let sch = |nu: f64, phi0_deg: f64, alpha: f64, fs: &FreeStream| {
        let p = SurfaceParams {
            nu,
            phi0: phi0_deg.to_radians(),
            accommodation: alpha,
            ..SurfaceParams::default()
        };
        PanelLaw::new(GsiModel::Schamberg, &p, fs).unwrap()
    };
    let specular = SurfaceParams {
        sigma_n: 0.0,
        sigma_t: 0.0,
        ..SurfaceParams::default()
    };
    let storch = PanelLaw::new(GsiModel::Storch, &specular, &fs8).unwrap();
    let sc = PanelLaw::new(GsiModel::SchaafChambre, &specular, &fs).unwrap();
    for k in 0..=100 {
        let g = -0.2 + 1.2 * f64::from(k) / 100.0;
        let (cp, ct) = sch(1.0, 0.0, 0.0, &fs8).coefficients(g);
        let (sp, st) = storch.coefficients(g);
        assert!(
            (cp - sp).abs() < 1e-14 && (ct - st).abs() < 1e-14,
            "γ = {g}"
        );
        if g > 0.05 {
            let (qp, qt) = sc.coefficients(g);
            assert!(
                (cp - qp).abs() < 1e-3 * qp && qt.abs() < 1e-3,
                "γ = {g}: {cp} vs {qp}"
            );
        }
        for alpha in [0.0, 0.4, 1.0] {
            let cook = PanelLaw::new(
                GsiModel::Cook,
                &SurfaceParams {
                    accommodation: alpha,
                    ..SurfaceParams::default()
                },
                &fs8,
            )
            .unwrap();
            if g >= 0.1 {
                let (a, b) = sch(1e4, 90.0, alpha, &fs8).coefficients(g);
                let (c, d) = cook.coefficients(g);
                assert!(
                    (a - c).abs() < 1e-12 && (b - d).abs() < 1e-12,
                    "γ = {g}, α = {alpha}"
                );
            }
        }
        // The re-emitted momentum goes away from the wall: c_p at least the incident 2γ².
        let (cp, _) = sch(0.3, 60.0, 0.2, &fs8).coefficients(g);
        assert!(g <= 0.0 || cp >= 2.0 * g * g - 1e-15);
    }
    // A quasi-specular beam at 60° incidence from the normal (θ = 30° from the plane): ν = 2
    // puts the axis at acos(cos²30°) = 41.41° from the plane; φ₀ = 20° gives Φ(20°).
    let g: f64 = 0.5;
    let (cp, ct) = sch(2.0, 20.0, 0.0, &fs8).coefficients(g);
    let tr = (0.75f64).acos();
    let f = super::schamberg::beam_factor(20f64.to_radians());
    assert!((cp - (2.0 * g * g + 2.0 * g * f * tr.sin())).abs() < 1e-14);
    assert!((ct - (2.0 * g * 0.75f64.sqrt() - 2.0 * g * f * tr.cos())).abs() < 1e-14);
    // φ₀ beyond θ_r is clipped: at grazing incidence the beam hugs the surface.
    let (a, _) = sch(1.0, 80.0, 0.0, &fs8).coefficients(0.1);
    let theta_r = 0.1f64.asin();
    let want = 2.0 * 0.01 + 2.0 * 0.1 * super::schamberg::beam_factor(theta_r) * 0.1;
    assert!((a - want).abs() < 1e-13, "{a} vs {want}");
    // Bad parameters name the option.
    for (nu, phi0) in [(-1.0, 0.0), (f64::NAN, 0.0), (1.0, -5.0), (1.0, 95.0)] {
        let p = SurfaceParams {
            nu,
            phi0: f64::to_radians(phi0),
            ..SurfaceParams::default()
        };
        let e = PanelLaw::new(GsiModel::Schamberg, &p, &fs8)
            .unwrap_err()
            .to_string();
        assert!(
            e.contains("invalid nu ") || e.contains("invalid phi0 "),
            "{e}"
        );
    }
    // No WGSL form: the GPU path refuses it with the way out.
    let e = crate::layout::GpuMaterial::from_law(&sch(1.0, 0.0, 0.0, &fs8))
        .unwrap_err()
        .to_string();
    assert!(e.contains("cpu for `model` schamberg"), "{e}");
}
