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
    assert!(e.contains("--t-wall") && e.contains("1e4"), "{e}");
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
                e.contains("beyond what it can evaluate") && e.contains("--t-wall"),
                "{model:?}: {e}"
            );
        }
    }
}
