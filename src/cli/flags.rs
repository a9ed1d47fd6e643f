//! The one table from the library's field names (`t_inf`, `ref_point`) to the command line's
//! flags (`--t-inf`, `--ref-point`), and the rename of a library error into the command line's
//! words: a parameter's name, and every field written in backticks in a message (`` `backend` ``
//! → `--backend`).

use crate::error::Error;

/// `(job field, flag)`: every field a job's error can name. A field not listed keeps its name.
pub const FLAGS: &[(&str, &str)] = &[
    ("a_p", "--a-p"),
    ("a_y", "--a-y"),
    ("accommodation", "--accommodation"),
    ("accommodation_model", "--accommodation-model"),
    ("activity", "--activity"),
    ("alpha", "--alpha"),
    ("alpha_n", "--alpha-n"),
    ("altitude_km", "--altitude-km"),
    ("ap", "--ap"),
    ("apogee_km", "--apogee-km"),
    ("aref", "--aref"),
    ("arg_latitude", "--arg-latitude"),
    ("arg_perigee", "--arg-perigee"),
    ("array", "--array"),
    ("array_angle", "--array-angle"),
    ("array_axis", "--array-axis"),
    ("array_limit", "--array-limit"),
    ("array_range", "--array-range"),
    ("array_rate", "--array-rate"),
    ("arrays", "--array"),
    ("attitudes", "--attitudes"),
    ("backend", "--backend"),
    ("beta", "--beta"),
    ("ceiling_km", "--ceiling-km"),
    ("cog", "--cog"),
    ("cog_scan", "--cog-scan"),
    ("cost", "--cost"),
    ("date", "--date"),
    ("diffuse", "--diffuse"),
    ("distance_au", "--distance-au"),
    ("drop_degenerate", "--drop-degenerate"),
    ("drop_duplicates", "--drop-duplicates"),
    ("edges", "--edges"),
    ("effort_weight", "--effort-weight"),
    ("f107", "--f107"),
    ("f107a", "--f107a"),
    ("field", "--field"),
    ("flip_normals", "--flip-normals"),
    ("format", "--format"),
    ("gas", "--gas"),
    ("half_angle", "--half-angle"),
    ("hinge", "--hinge"),
    ("hinge_angles", "--hinge-angles"),
    ("hinges", "--hinge"),
    ("inclination", "--inclination"),
    ("inertia", "--inertia"),
    ("initial_deg", "--initial-deg"),
    ("initial_rates", "--initial-rates"),
    ("injection", "--injection"),
    ("intervals", "--intervals"),
    ("ks", "--ks"),
    ("lat", "--lat"),
    ("length_over_diameter", "--length-over-diameter"),
    ("lenient", "--lenient"),
    ("level", "--level"),
    ("lon", "--lon"),
    ("lref", "--lref"),
    ("ltan", "--ltan"),
    ("map_res", "--map-res"),
    ("mass", "--mass"),
    ("materials", "--material"),
    ("max_bounces", "--max-bounces"),
    ("max_iter", "--max-iter"),
    ("model", "--model"),
    ("molar_mass", "--molar-mass"),
    ("night", "--night"),
    ("nodes", "--nodes"),
    ("nu", "--nu"),
    ("offset_limit", "--offset-limit"),
    ("orbits", "--orbits"),
    ("out", "--out"),
    ("panel_fields", "--panel-out"),
    ("panel_loads", "--panel-out"),
    ("particles", "--particles"),
    ("perigee_km", "--perigee-km"),
    ("phi0", "--phi0"),
    ("pitch_offset", "--pitch-offset"),
    ("positions", "--positions"),
    ("pyramid_deg", "--pyramid-deg"),
    ("q_orbit", "--q-orbit"),
    ("raan", "--raan"),
    ("range", "--range"),
    ("rate_max", "--rate-max"),
    ("ref_point", "--ref-point"),
    ("roll_offset", "--roll-offset"),
    ("samples", "--samples"),
    ("samples_per_orbit", "--samples-per-orbit"),
    ("scale", "--scale"),
    ("segments", "--segments"),
    ("shadow", "--shadow"),
    ("shadow_samples", "--shadow-samples"),
    ("shard", "--shard"),
    ("sigma_n", "--sigma-n"),
    ("sigma_t", "--sigma-t"),
    ("size", "--size"),
    ("solar_flux", "--solar-flux"),
    ("species", "--species"),
    ("specular", "--specular"),
    ("speed_ratio", "--speed-ratio"),
    ("steps", "--steps"),
    ("sun_alpha", "--sun-alpha"),
    ("sun_beta", "--sun-beta"),
    ("sun_face", "--sun-face"),
    ("sun_max_deg", "--sun-max-deg"),
    ("surface_mass", "--surface-mass"),
    ("t_inf", "--t-inf"),
    ("t_wall", "--t-wall"),
    ("time_cap", "--time-cap"),
    ("tol", "--tol"),
    ("tr_convention", "--tr-convention"),
    ("track", "--track"),
    ("track_offset", "--track-offset"),
    ("velocity", "--velocity"),
    ("view", "--view"),
    ("wheel_h0", "--wheel-h0"),
    ("wheel_momentum", "--wheel-momentum"),
    ("wheel_torque", "--wheel-torque"),
    ("wheels", "--wheels"),
    ("x", "--x"),
    ("yaw_offset", "--yaw-offset"),
];

/// The flag of a job field, if it has one.
pub fn flag(field: &str) -> Option<&'static str> {
    FLAGS.iter().find(|(f, _)| *f == field).map(|(_, g)| *g)
}

/// A parameter's name in the command line's words: the leading word of each part (parts are
/// separated by `/`, `×` or `+`) becomes its flag when it is a field, so `alpha × beta` reads
/// `--alpha × --beta`, `species/accommodation_model` reads `--species/--accommodation-model`
/// and `array free` reads `--array free`; the rest of a part (`t_wall (material array)`, a
/// hinge's name after `hinge_angles`) is kept as it is.
fn rename_name(name: &str) -> String {
    let word = |c: char| c.is_ascii_alphanumeric() || c == '_';
    let mut out = String::with_capacity(name.len() + 8);
    let mut rest = name;
    loop {
        let part = rest.trim_start();
        out.push_str(&rest[..rest.len() - part.len()]);
        let end = part.find(|c: char| !word(c)).unwrap_or(part.len());
        out.push_str(flag(&part[..end]).unwrap_or(&part[..end]));
        let tail = &part[end..];
        match tail.find(['/', '×', '+']) {
            Some(k) => {
                let sep = k + tail[k..].chars().next().map_or(1, char::len_utf8);
                out.push_str(&tail[..sep]);
                rest = &tail[sep..];
            }
            None => {
                out.push_str(tail);
                return out;
            }
        }
    }
}

/// A message in the command line's words: each `` `field` `` with a flag becomes that flag.
pub fn rename_text(text: &str) -> String {
    let mut out = String::with_capacity(text.len());
    let mut rest = text;
    while let Some(open) = rest.find('`') {
        out.push_str(&rest[..open]);
        let after = &rest[open + 1..];
        match after
            .find('`')
            .and_then(|close| Some((flag(&after[..close])?, close)))
        {
            Some((f, close)) => {
                out.push_str(f);
                rest = &after[close + 1..];
            }
            None => {
                out.push('`');
                rest = after;
            }
        }
    }
    out.push_str(rest);
    out
}

/// A message in a case file's words: each flag that is a field's (`--t-wall`) becomes the
/// field (`t_wall`), the key a case writes; other text is kept.
pub fn fields_text(text: &str) -> String {
    let mut out = String::with_capacity(text.len());
    let mut rest = text;
    while let Some(at) = rest.find("--") {
        out.push_str(&rest[..at]);
        let after = &rest[at + 2..];
        let end = after
            .find(|c: char| !(c.is_ascii_alphanumeric() || c == '-'))
            .unwrap_or(after.len());
        let token = &rest[at..at + 2 + end];
        match FLAGS.iter().find(|(_, f)| *f == token) {
            Some((field, _)) => out.push_str(field),
            None => out.push_str(token),
        }
        rest = &after[end..];
    }
    out.push_str(rest);
    out
}

/// A library error in the command line's words.
pub fn rename(e: Error) -> Error {
    match e {
        Error::Parameter {
            name,
            value,
            expected,
        } => Error::Parameter {
            name: rename_name(&name),
            value,
            expected: rename_text(&expected),
        },
        Error::Gpu(m) => Error::Gpu(rename_text(&m)),
        Error::Input(m) => Error::Input(rename_text(&m)),
        Error::Output(m) => Error::Output(rename_text(&m)),
        Error::Mesh { path, message } => Error::Mesh {
            path,
            message: rename_text(&message),
        },
        e => e,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn flags_become_fields_again_for_case_files() {
        assert_eq!(
            fields_text("invalid --t-wall = -5: give --cog-scan x0:x1:dx as well"),
            "invalid t_wall = -5: give cog_scan x0:x1:dx as well"
        );
        // Not a flag of a field, or no flag at all: kept.
        assert_eq!(fields_text("a -- b --no-such"), "a -- b --no-such");
        // Every flag of one field reads as that field (`--array` is both `array` and
        // `arrays`: the first is taken).
        for (field, flag) in FLAGS {
            if FLAGS.iter().filter(|(_, f)| f == flag).count() == 1 {
                assert_eq!(fields_text(flag), *field);
            }
        }
    }

    #[test]
    fn fields_become_flags() {
        assert_eq!(rename_name("t_inf"), "--t-inf");
        assert_eq!(
            rename_name("kind"),
            "kind",
            "a field without a flag keeps its name"
        );
        assert_eq!(rename_name("alpha × beta"), "--alpha × --beta");
        assert_eq!(
            rename_name("species/accommodation_model"),
            "--species/--accommodation-model"
        );
        assert_eq!(rename_name("--alpha"), "--alpha", "already a flag");
        assert_eq!(
            rename_name("accommodation (material alpha)"),
            "--accommodation (material alpha)"
        );
        assert_eq!(
            rename_text("`altitude_km` as well; built without the `gpu` feature; `x"),
            "--altitude-km as well; built without the `gpu` feature; `x"
        );
        let e = rename(Error::parameter("ref_point", "NaN", "finite; see `aref`"));
        assert_eq!(
            e.to_string(),
            "invalid --ref-point = NaN: finite; see --aref"
        );
        // Every flag is a flag, and no field is listed twice.
        for (i, (f, g)) in FLAGS.iter().enumerate() {
            assert!(g.starts_with("--") && !f.starts_with('-'), "{f} {g}");
            assert!(FLAGS[i + 1..].iter().all(|(h, _)| h != f), "{f} twice");
        }
    }
}
