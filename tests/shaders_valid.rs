//! Every WGSL shader parses and validates with naga (no GPU needed), and every struct it shares
//! with `src/layout.rs` has the same size and field offsets as its Rust twin.

use std::collections::HashMap;
use std::path::PathBuf;

fn shaders() -> Vec<(PathBuf, String)> {
    let dir = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("shaders");
    let mut v: Vec<_> = std::fs::read_dir(&dir)
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| p.extension().is_some_and(|e| e == "wgsl"))
        .map(|p| {
            let s = std::fs::read_to_string(&p).unwrap();
            (p, s)
        })
        .collect();
    v.sort();
    assert!(!v.is_empty(), "no shaders found in {}", dir.display());
    v
}

fn validate(src: &str, name: &str) -> (naga::Module, naga::valid::ModuleInfo) {
    let module = naga::front::wgsl::parse_str(src)
        .unwrap_or_else(|e| panic!("{name}: {}", e.emit_to_string(src)));
    let info = naga::valid::Validator::new(
        naga::valid::ValidationFlags::all(),
        naga::valid::Capabilities::empty(),
    )
    .validate(&module)
    .unwrap_or_else(|e| panic!("{name}: {e:?}"));
    (module, info)
}

#[test]
fn every_shader_validates() {
    for (path, src) in shaders() {
        let (module, _) = validate(&src, &path.display().to_string());
        assert!(
            !module.entry_points.is_empty(),
            "{} has no entry point",
            path.display()
        );
    }
}

/// (struct, size, [(member, offset)]) from naga's layout of the WGSL.
fn wgsl_layouts(module: &naga::Module) -> HashMap<String, (u32, Vec<(String, u32)>)> {
    let mut out = HashMap::new();
    for (_, ty) in module.types.iter() {
        if let (Some(name), naga::TypeInner::Struct { members, span }) = (&ty.name, &ty.inner) {
            let m = members
                .iter()
                .map(|m| (m.name.clone().unwrap_or_default(), m.offset))
                .collect();
            out.insert(name.clone(), (*span, m));
        }
    }
    out
}

#[test]
fn layouts_match_rust() {
    use fmfray::layout::*;
    use std::mem::offset_of;
    let src = std::fs::read_to_string(
        PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("shaders/panel_forces.wgsl"),
    )
    .unwrap();
    let (module, _) = validate(&src, "panel_forces.wgsl");
    let l = wgsl_layouts(&module);
    for (name, size) in SIZES {
        let (span, _) = l
            .get(name)
            .unwrap_or_else(|| panic!("{name} missing from the WGSL"));
        assert_eq!(
            *span as usize, size,
            "{name}: WGSL size {span} vs Rust {size}"
        );
    }
    let rust: [(&str, &[(&str, usize)]); 7] = [
        (
            "ParamsUniform",
            &[
                ("n_panels", offset_of!(ParamsUniform, n_panels)),
                ("n_attitudes", offset_of!(ParamsUniform, n_attitudes)),
                ("n_workgroups", offset_of!(ParamsUniform, n_workgroups)),
                ("flags", offset_of!(ParamsUniform, flags)),
            ],
        ),
        (
            "GpuPanel",
            &[
                ("normal", offset_of!(GpuPanel, normal)),
                ("area", offset_of!(GpuPanel, area)),
                ("centroid", offset_of!(GpuPanel, centroid)),
                ("material", offset_of!(GpuPanel, material)),
            ],
        ),
        (
            "GpuMaterial",
            &[
                ("kind", offset_of!(GpuMaterial, kind)),
                ("s", offset_of!(GpuMaterial, s)),
                ("inv_sqrt_pi_s", offset_of!(GpuMaterial, inv_sqrt_pi_s)),
                ("half_inv_s2", offset_of!(GpuMaterial, half_inv_s2)),
                ("a", offset_of!(GpuMaterial, a)),
                ("b", offset_of!(GpuMaterial, b)),
                ("c", offset_of!(GpuMaterial, c)),
            ],
        ),
        (
            "GpuAttitude",
            &[("flow_dir", offset_of!(GpuAttitude, flow_dir))],
        ),
        (
            "GpuLit",
            &[
                ("centroid", offset_of!(GpuLit, centroid)),
                ("fraction", offset_of!(GpuLit, fraction)),
            ],
        ),
        (
            "GpuSums",
            &[
                ("force", offset_of!(GpuSums, force)),
                ("projected_area", offset_of!(GpuSums, projected_area)),
                ("moment", offset_of!(GpuSums, moment)),
            ],
        ),
        (
            "GpuPanelOut",
            &[
                ("traction", offset_of!(GpuPanelOut, traction)),
                ("cp", offset_of!(GpuPanelOut, cp)),
                ("ctau", offset_of!(GpuPanelOut, ctau)),
                ("gamma", offset_of!(GpuPanelOut, gamma)),
            ],
        ),
    ];
    for (name, fields) in rust {
        let (_, members) = &l[name];
        for (field, off) in fields {
            let (_, w) = members
                .iter()
                .find(|(m, _)| m == field)
                .unwrap_or_else(|| panic!("{name}.{field} missing in WGSL"));
            assert_eq!(
                *w as usize, *off,
                "{name}.{field}: WGSL offset {w} vs Rust {off}"
            );
        }
    }
}

/// The shader and its twin use the same `1 + erf` constants: compare the twin with libm's f64
/// `erfc(−x)` over x ∈ [−10, 10]. Absolute error ≤ 1.5e-7 (A&S 7.1.26) plus f32 rounding of Z ≤ 2 (ulp 2.4e-7): ≤ 6e-7; the
/// loads multiply Z by O(1) factors, so this is the error in c_p relative to O(1).
#[test]
fn twin_one_plus_erf_accuracy() {
    let mut worst: f64 = 0.0;
    for i in -4000..=4000 {
        let x = (i as f64 * 0.0025) as f32;
        let e = (-x * x).exp();
        let got = f64::from(fmfray::kernels::panel_forces::one_plus_erf_f32(x, e));
        let exact = libm::erfc(-f64::from(x));
        worst = worst.max((got - exact).abs());
    }
    assert!(worst < 6e-7, "|Z − (1 + erf)| = {worst}");
}
