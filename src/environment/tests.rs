//! NRLMSISE-00 and the environment against published values: the standard test cases of the
//! model distribution (printed to 7 significant digits, CGS), docs/physics.md §8's table, and the
//! accommodation check values of §5.

use super::*;

/// The first ten standard test cases of the NRLMSISE-00 distribution, at the precision its test
/// program prints (`%e`, 7 significant digits): inputs (day, UT s, km, lat, lon, LST h, F10.7A,
/// F10.7, Ap) and He, O, N2, O2, Ar \[cm⁻³\], total mass `gtd7` \[g/cm³\], H, N, anomalous O \[cm⁻³\],
/// T_exo, T \[K\].
#[allow(clippy::type_complexity, reason = "a literal table")]
const STANDARD: [(i32, f64, f64, f64, f64, f64, f64, f64, f64, [f64; 11]); 10] = [
    (
        172,
        29000.0,
        400.0,
        60.0,
        -70.0,
        16.0,
        150.0,
        150.0,
        4.0,
        [
            6.665177e+05,
            1.138806e+08,
            1.998211e+07,
            4.022764e+05,
            3.557465e+03,
            4.074714e-15,
            3.475312e+04,
            4.095913e+06,
            2.667273e+04,
            1.250540e+03,
            1.241416e+03,
        ],
    ),
    (
        81,
        29000.0,
        400.0,
        60.0,
        -70.0,
        16.0,
        150.0,
        150.0,
        4.0,
        [
            3.407293e+06,
            1.586333e+08,
            1.391117e+07,
            3.262560e+05,
            1.559618e+03,
            5.001846e-15,
            4.854208e+04,
            4.380967e+06,
            6.956682e+03,
            1.166754e+03,
            1.161710e+03,
        ],
    ),
    (
        172,
        75000.0,
        1000.0,
        60.0,
        -70.0,
        16.0,
        150.0,
        150.0,
        4.0,
        [
            1.123767e+05,
            6.934130e+04,
            4.247105e+01,
            1.322750e-01,
            2.618848e-05,
            2.756772e-18,
            2.016750e+04,
            5.741256e+03,
            2.374394e+04,
            1.239892e+03,
            1.239891e+03,
        ],
    ),
    (
        172,
        29000.0,
        100.0,
        60.0,
        -70.0,
        16.0,
        150.0,
        150.0,
        4.0,
        [
            5.411554e+07,
            1.918893e+11,
            6.115826e+12,
            1.225201e+12,
            6.023212e+10,
            3.584426e-10,
            1.059880e+07,
            2.615737e+05,
            2.819879e-42,
            1.027318e+03,
            2.068878e+02,
        ],
    ),
    (
        172,
        29000.0,
        400.0,
        0.0,
        -70.0,
        16.0,
        150.0,
        150.0,
        4.0,
        [
            1.851122e+06,
            1.476555e+08,
            1.579356e+07,
            2.633795e+05,
            1.588781e+03,
            4.809630e-15,
            5.816167e+04,
            5.478984e+06,
            1.264446e+03,
            1.212396e+03,
            1.208135e+03,
        ],
    ),
    (
        172,
        29000.0,
        400.0,
        60.0,
        0.0,
        16.0,
        150.0,
        150.0,
        4.0,
        [
            8.673095e+05,
            1.278862e+08,
            1.822577e+07,
            2.922214e+05,
            2.402962e+03,
            4.355866e-15,
            3.686389e+04,
            3.897276e+06,
            2.667273e+04,
            1.220146e+03,
            1.212712e+03,
        ],
    ),
    (
        172,
        29000.0,
        400.0,
        60.0,
        -70.0,
        4.0,
        150.0,
        150.0,
        4.0,
        [
            5.776251e+05,
            6.979139e+07,
            1.236814e+07,
            2.492868e+05,
            1.405739e+03,
            2.470651e-15,
            5.291986e+04,
            1.069814e+06,
            2.667273e+04,
            1.116385e+03,
            1.112999e+03,
        ],
    ),
    (
        172,
        29000.0,
        400.0,
        60.0,
        -70.0,
        16.0,
        70.0,
        150.0,
        4.0,
        [
            3.740304e+05,
            4.782720e+07,
            5.240380e+06,
            1.759875e+05,
            5.501649e+02,
            1.571889e-15,
            8.896776e+04,
            1.979741e+06,
            9.121815e+03,
            1.031247e+03,
            1.024848e+03,
        ],
    ),
    (
        172,
        29000.0,
        400.0,
        60.0,
        -70.0,
        16.0,
        150.0,
        180.0,
        4.0,
        [
            6.748339e+05,
            1.245315e+08,
            2.369010e+07,
            4.911583e+05,
            4.578781e+03,
            4.564420e-15,
            3.244595e+04,
            5.370833e+06,
            2.667273e+04,
            1.306052e+03,
            1.293374e+03,
        ],
    ),
    (
        172,
        29000.0,
        400.0,
        60.0,
        -70.0,
        16.0,
        150.0,
        150.0,
        40.0,
        [
            5.528601e+05,
            1.198041e+08,
            3.495798e+07,
            9.339618e+05,
            1.096255e+04,
            4.974543e-15,
            2.686428e+04,
            4.889974e+06,
            2.805445e+04,
            1.361868e+03,
            1.347389e+03,
        ],
    ),
];

#[test]
fn standard_test_cases_to_printed_precision() {
    let model = Model::new();
    for (k, &(doy, sec, alt, lat, lon, lst, f107a, f107, ap, want)) in STANDARD.iter().enumerate() {
        let input = Input {
            day_of_year: doy,
            seconds_of_day: sec,
            altitude_km: alt,
            latitude_deg: lat,
            longitude_deg: lon,
            local_solar_time_h: lst,
            f107_average: f107a,
            f107,
            magnetic: MagneticActivity::Daily { ap },
        };
        let o = model.gtd7::<f64>(&input);
        // SI at the crate's boundary; the distribution prints CGS.
        let got = [
            o.helium * 1e-6,
            o.atomic_oxygen * 1e-6,
            o.molecular_nitrogen * 1e-6,
            o.molecular_oxygen * 1e-6,
            o.argon * 1e-6,
            o.total_mass * 1e-3,
            o.hydrogen * 1e-6,
            o.atomic_nitrogen * 1e-6,
            o.anomalous_oxygen * 1e-6,
            o.exospheric_temperature,
            o.temperature,
        ];
        for (j, (g, w)) in got.iter().zip(want).enumerate() {
            // Half a unit in the 7th significant digit.
            assert!(
                (g - w).abs() <= 5.01e-7 * w.abs(),
                "case {k} value {j}: {g:e} vs printed {w:e}"
            );
        }
    }
}

/// docs/physics.md §8: day 172, 29000 s UT, 60° N, 70° W, F10.7 = F10.7A, Ap = 4, i = 51.6°, Kn for
/// L = 1 m. Columns: F10.7, h, ρ, T, M̄, V, s, s (co-rotating), β_max, q, Kn, x_O.
#[test]
fn reference_table_8() {
    let table = [
        (
            70.0, 200.0, 1.5986e-10, 747.6, 24.236, 7784.3, 10.869, 10.453, 2.87, 4.480e-3, 4.1e2,
            0.328,
        ),
        (
            70.0, 400.0, 4.5667e-13, 790.6, 16.355, 7668.6, 8.553, 8.211, 3.01, 1.237e-5, 9.8e4,
            0.893,
        ),
        (
            150.0, 200.0, 2.4051e-10, 968.8, 24.182, 7784.3, 9.537, 9.172, 2.87, 6.740e-3, 2.7e2,
            0.326,
        ),
        (
            150.0, 300.0, 1.7530e-11, 1083.6, 20.355, 7725.8, 8.211, 7.890, 2.94, 4.830e-4, 3.2e3,
            0.628,
        ),
        (
            150.0, 400.0, 2.4002e-12, 1098.2, 17.672, 7668.6, 7.543, 7.241, 3.01, 6.504e-5, 2.0e4,
            0.831,
        ),
        (
            150.0, 500.0, 4.5477e-13, 1100.2, 16.271, 7612.6, 7.179, 6.885, 3.08, 1.212e-5, 9.8e4,
            0.900,
        ),
        (
            250.0, 200.0, 3.4088e-10, 1165.1, 23.994, 7784.3, 8.663, 8.331, 2.87, 9.552e-3, 1.9e2,
            0.335,
        ),
        (
            250.0, 400.0, 6.9580e-12, 1349.5, 18.402, 7668.6, 6.944, 6.666, 3.01, 1.885e-4, 7.2e3,
            0.771,
        ),
    ];
    for (f, h, rho, t, m, v, s, s_rel, beta, q, kn, x_o) in table {
        let base = EnvInputs {
            altitude_km: h,
            date: None,
            latitude_deg: 60.0,
            longitude_deg: -70.0,
            f107: Some(f),
            f107a: Some(f),
            ap: Some(4.0),
            inclination_deg: None,
            arg_latitude_deg: 0.0,
        };
        let e = compute(&base).unwrap();
        let close = |a: f64, b: f64, digits: f64| {
            (a - b).abs() <= 0.5 * 10f64.powf(b.abs().log10().floor() - digits + 1.0) * 1.0001
        };
        assert!(close(e.density, rho, 5.0), "ρ {} vs {rho}", e.density);
        assert!(
            (e.temperature - t).abs() <= 0.05001,
            "T {} vs {t}",
            e.temperature
        );
        assert!(
            (e.mean_molar_mass - m).abs() <= 0.0005001,
            "M {} vs {m}",
            e.mean_molar_mass
        );
        assert!(
            (e.orbit_speed - v).abs() <= 0.05001,
            "V {} vs {v}",
            e.orbit_speed
        );
        assert!(
            (e.speed_ratio - s).abs() <= 0.0005001,
            "s {} vs {s}",
            e.speed_ratio
        );
        assert!(
            close(e.knudsen(1.0), kn, 2.0),
            "Kn {} vs {kn}",
            e.knudsen(1.0)
        );
        let o: f64 = e
            .constituents
            .iter()
            .find(|c| c.name == "O")
            .unwrap()
            .number_density
            / e.total_number_density;
        assert!((o - x_o).abs() <= 0.0005001, "x_O {o} vs {x_o}");
        // Co-rotating atmosphere, 51.6° orbit: along-track speed at u = 90° (no cross wind),
        // apparent sideslip amplitude at u = 0.
        let rot = compute(&EnvInputs {
            inclination_deg: Some(51.6),
            arg_latitude_deg: 90.0,
            ..base.clone()
        })
        .unwrap();
        assert!(
            (rot.speed_ratio - s_rel).abs() <= 0.0005001,
            "s_rot {} vs {s_rel}",
            rot.speed_ratio
        );
        assert!(
            close(rot.dynamic_pressure, q, 4.0),
            "q {} vs {q}",
            rot.dynamic_pressure
        );
        let node = compute(&EnvInputs {
            inclination_deg: Some(51.6),
            arg_latitude_deg: 0.0,
            ..base
        })
        .unwrap();
        assert!(
            (node.apparent_sideslip_deg - beta).abs() <= 0.005001,
            "β {} vs {beta}",
            node.apparent_sideslip_deg
        );
    }
}

/// §8: `|v_rel|² = V² − 2Vω r cos i + ω² r² (1 − sin² i sin² u)`.
#[test]
fn corotation_identity() {
    for u in [0.0, 30.0, 90.0, 200.0] {
        let e = compute(&EnvInputs {
            inclination_deg: Some(97.4),
            arg_latitude_deg: u,
            ..moderate(350.0)
        })
        .unwrap();
        let (v, r, i, uu) = (
            e.orbit_speed,
            R_EARTH + 350e3,
            97.4f64.to_radians(),
            f64::to_radians(u),
        );
        let w = OMEGA_EARTH;
        let expect = v * v - 2.0 * v * w * r * i.cos()
            + w * w * r * r * (1.0 - i.sin().powi(2) * uu.sin().powi(2));
        assert!((e.relative_speed.powi(2) - expect).abs() < 1e-6 * expect);
    }
}

/// Inputs at `h` km, equator, noon-ish UT of day 172, F10.7 = F10.7A = 150, Ap = 4.
fn moderate(h: f64) -> EnvInputs {
    EnvInputs {
        altitude_km: h,
        date: None,
        latitude_deg: 0.0,
        longitude_deg: 0.0,
        f107: Some(150.0),
        f107a: Some(150.0),
        ap: Some(4.0),
        inclination_deg: None,
        arg_latitude_deg: 0.0,
    }
}

#[test]
fn goodman_check_values() {
    for (mu, a24, a36) in [
        (0.25, 0.3840, 0.5760),
        (0.5, 0.5333, 0.8000),
        (1.0, 0.6000, 0.9000),
    ] {
        assert!((goodman(mu * 65.0, 65.0, 2.4) - a24).abs() < 5e-5);
        assert!((goodman(mu * 65.0, 65.0, 3.6) - a36).abs() < 5e-5);
    }
}

/// SESAM: coverage θ in \[0, 1\], falling with altitude (less oxygen), so α_E tends to Goodman's
/// value high up and towards 1 low down; the bracket is the specular-sphere C_D of §6.1.
#[test]
fn sesam_behaves() {
    let mut last = 2.0;
    for h in [150.0, 200.0, 300.0, 400.0, 600.0, 900.0] {
        let e = compute(&moderate(h)).unwrap();
        let g = goodman(e.mean_molar_mass, 65.0, 2.4);
        let (a, theta, p) = sesam(e.oxygen_density(), e.relative_speed, e.speed_ratio, g);
        assert!((0.0..=1.0).contains(&theta) && p > 0.0);
        assert!(a >= g && a <= 1.0 && (a - ((1.0 - theta) * g + theta)).abs() < 1e-15);
        assert!(theta < last, "θ must fall with altitude: {theta} at {h} km");
        last = theta;
    }
    assert!(last < 0.5);
}

#[test]
fn bad_inputs_are_errors() {
    let base = EnvInputs {
        altitude_km: 300.0,
        date: None,
        latitude_deg: 0.0,
        longitude_deg: 0.0,
        f107: None,
        f107a: None,
        ap: None,
        inclination_deg: None,
        arg_latitude_deg: 0.0,
    };
    assert!(compute(&EnvInputs {
        altitude_km: 20.0,
        ..base.clone()
    })
    .unwrap_err()
    .to_string()
    .contains("altitude_km"));
    assert!(compute(&EnvInputs {
        altitude_km: 5000.0,
        ..base.clone()
    })
    .is_err());
    assert!(compute(&EnvInputs {
        date: Some("2024-13-01".into()),
        ..base.clone()
    })
    .unwrap_err()
    .to_string()
    .contains("date"));
    let e = compute(&EnvInputs {
        date: Some("1900-01-01".into()),
        ..base.clone()
    })
    .unwrap_err()
    .to_string();
    assert!(e.contains("record") && e.contains("f107"), "{e}");
    assert!(compute(&EnvInputs {
        date: Some("1900-01-01".into()),
        f107: Some(100.0),
        f107a: Some(100.0),
        ap: Some(10.0),
        ..base.clone()
    })
    .is_ok());
    assert!(
        compute(&EnvInputs {
            f107: Some(100.0),
            ..base.clone()
        })
        .is_err(),
        "indices come together"
    );
    let ok = compute(&EnvInputs {
        date: Some("2024-05-10T12:00:00Z".into()),
        ..base
    })
    .unwrap();
    assert!(ok.indices_source.contains("record") && ok.f107 > 50.0);
}

/// Along an equatorial orbit the satellite sweeps every local solar time, so q follows the
/// diurnal bulge: the densest point is in the afternoon (NRLMSISE-00's bulge peaks near 14–16 h
/// local time) and day/night differ by well over 20 % at 400 km; on an inclined orbit the
/// ground track reaches ±i in latitude and the first sample is the given point.
#[test]
fn along_orbit_sweeps_the_diurnal_bulge() {
    let base = EnvInputs {
        altitude_km: 400.0,
        date: None,
        latitude_deg: 0.0,
        longitude_deg: 30.0,
        f107: Some(150.0),
        f107a: Some(150.0),
        ap: Some(4.0),
        inclination_deg: None,
        arg_latitude_deg: 0.0,
    };
    let e = along_orbit(&base, 72).unwrap();
    assert_eq!(e.len(), 72);
    assert!(e.iter().all(|x| x.inputs.latitude_deg.abs() < 1e-9));
    let first = compute(&base).unwrap();
    assert_eq!(e[0].dynamic_pressure, first.dynamic_pressure);
    let (imax, max) = e
        .iter()
        .enumerate()
        .map(|(i, x)| (i, x.dynamic_pressure))
        .fold((0, 0.0), |a, b| if b.1 > a.1 { b } else { a });
    let min = e
        .iter()
        .map(|x| x.dynamic_pressure)
        .fold(f64::INFINITY, f64::min);
    assert!(max / min > 1.2, "day/night q ratio {}", max / min);
    // Default UT: 29000 s = 8.06 h; local time = UT + lon/15.
    let lst = (29000.0 / 3600.0 + e[imax].inputs.longitude_deg / 15.0).rem_euclid(24.0);
    assert!(
        (12.0..=17.0).contains(&lst),
        "densest at {lst} h local time"
    );
    let inclined = along_orbit(
        &EnvInputs {
            inclination_deg: Some(51.6),
            ..base
        },
        72,
    )
    .unwrap();
    let top = inclined
        .iter()
        .map(|x| x.inputs.latitude_deg)
        .fold(f64::NEG_INFINITY, f64::max);
    assert!((top - 51.6).abs() < 1e-9, "{top}");
    assert!((inclined[0].inputs.longitude_deg - 30.0).abs() < 1e-9);
}
