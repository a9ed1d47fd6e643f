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

/// Struct name → (size, [(member, offset)]) from naga's layout of the WGSL.
type Layouts = HashMap<String, (u32, Vec<(String, u32)>)>;

/// (struct, size, [(member, offset)]) from naga's layout of the WGSL.
fn wgsl_layouts(module: &naga::Module) -> Layouts {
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

/// Every struct of `sizes` has that byte size in the WGSL.
fn assert_sizes(l: &Layouts, sizes: &[(&str, usize)]) {
    for &(name, size) in sizes {
        let (span, _) = l
            .get(name)
            .unwrap_or_else(|| panic!("{name} missing from the WGSL"));
        assert_eq!(
            *span as usize, size,
            "{name}: WGSL size {span} vs Rust {size}"
        );
    }
}

/// Every listed field sits at the Rust offset in the WGSL struct of the same name.
fn assert_members<F: AsRef<[(&'static str, usize)]>>(l: &Layouts, rust: &[(&str, F)]) {
    for (name, fields) in rust {
        let (_, members) = &l[*name];
        for &(field, off) in fields.as_ref() {
            let (_, w) = members
                .iter()
                .find(|(m, _)| m == field)
                .unwrap_or_else(|| panic!("{name}.{field} missing in WGSL"));
            assert_eq!(
                *w as usize, off,
                "{name}.{field}: WGSL offset {w} vs Rust {off}"
            );
        }
    }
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
    assert_sizes(&l, &SIZES);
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
    assert_members(&l, &rust);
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

/// The ray-tracing structs of `shaders/raytrace.wgsl` have the sizes and (for the fields the
/// host fills) the offsets of `src/layout.rs`.
#[test]
fn raytrace_layouts_match_rust() {
    use fmfray::layout::*;
    use std::mem::offset_of;
    let src = std::fs::read_to_string(
        PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("shaders/raytrace.wgsl"),
    )
    .unwrap();
    let (module, _) = validate(&src, "raytrace.wgsl");
    let l = wgsl_layouts(&module);
    assert_sizes(&l, &RAY_SIZES);
    let rust: Vec<(&str, Vec<(&str, usize)>)> = vec![
        (
            "GpuBvhNode",
            vec![
                ("lo", offset_of!(GpuBvhNode, lo)),
                ("a", offset_of!(GpuBvhNode, a)),
                ("hi", offset_of!(GpuBvhNode, hi)),
                ("b", offset_of!(GpuBvhNode, b)),
            ],
        ),
        (
            "GpuTri",
            vec![
                ("v0", offset_of!(GpuTri, v0)),
                ("panel", offset_of!(GpuTri, panel)),
                ("v1", offset_of!(GpuTri, v1)),
                ("v2", offset_of!(GpuTri, v2)),
            ],
        ),
        (
            "GpuRayPanel",
            vec![
                ("normal", offset_of!(GpuRayPanel, normal)),
                ("material", offset_of!(GpuRayPanel, material)),
                ("twin", offset_of!(GpuRayPanel, twin)),
                ("tri", offset_of!(GpuRayPanel, tri)),
            ],
        ),
        (
            "RayShadowParams",
            vec![
                ("n_panels", offset_of!(RayShadowParams, n_panels)),
                ("m", offset_of!(RayShadowParams, m)),
                ("n_attitudes", offset_of!(RayShadowParams, n_attitudes)),
                ("stride", offset_of!(RayShadowParams, stride)),
                ("offset_normal", offset_of!(RayShadowParams, offset_normal)),
                ("offset", offset_of!(RayShadowParams, offset)),
                ("max_t", offset_of!(RayShadowParams, max_t)),
            ],
        ),
        (
            "RayShadowOut",
            vec![
                ("lit", offset_of!(RayShadowOut, lit)),
                ("sum1", offset_of!(RayShadowOut, sum1)),
                ("sum2", offset_of!(RayShadowOut, sum2)),
            ],
        ),
        (
            "GpuScatter",
            vec![
                ("kind", offset_of!(GpuScatter, kind)),
                ("p0", offset_of!(GpuScatter, p0)),
                ("p1", offset_of!(GpuScatter, p1)),
                ("p2", offset_of!(GpuScatter, p2)),
                ("p3", offset_of!(GpuScatter, p3)),
                ("p4", offset_of!(GpuScatter, p4)),
            ],
        ),
        (
            "TpmcParams",
            vec![
                ("lo", offset_of!(TpmcParams, lo)),
                ("n_particles", offset_of!(TpmcParams, n_particles)),
                ("hi", offset_of!(TpmcParams, hi)),
                ("n_batches", offset_of!(TpmcParams, n_batches)),
                ("ref_point", offset_of!(TpmcParams, ref_point)),
                ("chunk", offset_of!(TpmcParams, chunk)),
                ("seed", offset_of!(TpmcParams, seed)),
                ("max_bounces", offset_of!(TpmcParams, max_bounces)),
                ("per_batch", offset_of!(TpmcParams, per_batch)),
                ("inv_s", offset_of!(TpmcParams, inv_s)),
                ("eps", offset_of!(TpmcParams, eps)),
                ("max_t", offset_of!(TpmcParams, max_t)),
                ("n_attitudes", offset_of!(TpmcParams, n_attitudes)),
                ("loads_scale", offset_of!(TpmcParams, loads_scale)),
                ("batch_first", offset_of!(TpmcParams, batch_first)),
                ("batch_end", offset_of!(TpmcParams, batch_end)),
            ],
        ),
        (
            "TpmcAttitude",
            vec![
                ("flow_dir", offset_of!(TpmcAttitude, flow_dir)),
                ("stream", offset_of!(TpmcAttitude, stream)),
                ("n_boxes", offset_of!(TpmcAttitude, n_boxes)),
                ("n_faces", offset_of!(TpmcAttitude, n_faces)),
                ("stratified", offset_of!(TpmcAttitude, stratified)),
                ("box_lo", offset_of!(TpmcAttitude, box_lo)),
                ("box_hi", offset_of!(TpmcAttitude, box_hi)),
                ("face_a", offset_of!(TpmcAttitude, face_a)),
                ("face_b", offset_of!(TpmcAttitude, face_b)),
            ],
        ),
        (
            "TpmcSums",
            vec![
                ("force", offset_of!(TpmcSums, force)),
                ("particles", offset_of!(TpmcSums, particles)),
                ("moment", offset_of!(TpmcSums, moment)),
                ("rays", offset_of!(TpmcSums, rays)),
                ("hits", offset_of!(TpmcSums, hits)),
                ("hit_particles", offset_of!(TpmcSums, hit_particles)),
                (
                    "multi_hit_particles",
                    offset_of!(TpmcSums, multi_hit_particles),
                ),
                ("truncated", offset_of!(TpmcSums, truncated)),
                ("backside_hits", offset_of!(TpmcSums, backside_hits)),
            ],
        ),
    ];
    assert_members(&l, &rust);
}
