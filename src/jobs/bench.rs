//! `fmfray bench-shadow`: every shadow method against a dense ray-cast reference on generated
//! box-wings of 1k … 1M triangles and the shipped meshes: lit-area error and time per attitude
//! (docs/performance.md).

use crate::error::{Error, Result};
use crate::mesh::generate;
use std::path::PathBuf;

/// What the benchmark runs: every input, typed; [`run`] checks it.
#[derive(Clone, Debug)]
pub struct BenchShadowSpec {
    /// Meshes (empty: generated box-wings of ~1k, 10k, 100k and 1M triangles, then the shipped
    /// box_wing.obj and cubesat_3u_panels.obj).
    pub meshes: Vec<PathBuf>,
    /// Factor from file units to metres for the given meshes.
    pub scale: f64,
    /// The gas and surfaces.
    pub flow: super::setup::FlowInputs,
    /// Attitudes per mesh, 1–1000 (the time is their median).
    pub attitudes: usize,
    /// Time cap per attitude \[s\], in (0, 3600]: slower methods are marked instead of run.
    pub time_cap: f64,
    /// Only the generated meshes up to 100k triangles.
    pub quick: bool,
    /// Where the shadow map and the ray engine run.
    pub backend: super::backend::BackendChoice,
}

/// Runs the benchmark; `progress` hears of each mesh (a note per mesh). Returns the Markdown
/// table with its note.
pub fn run(a: &BenchShadowSpec, progress: &dyn super::Progress) -> Result<String> {
    use crate::database::shadow_bench as bench;
    use crate::shadow::{
        panel::PanelTest, raycast::RayCastShadow, shadow_map::ShadowMap, ShadowMethod,
    };
    if !(a.time_cap.is_finite() && a.time_cap > 0.0 && a.time_cap <= 3600.0) {
        return Err(Error::parameter(
            "time_cap",
            a.time_cap,
            "a time cap per attitude in (0, 3600] s",
        ));
    }
    if !(1..=1000).contains(&a.attitudes) {
        return Err(Error::parameter(
            "attitudes",
            a.attitudes,
            "1 to 1000 attitudes per mesh (each method runs every one of them)",
        ));
    }
    let chosen = super::backend::choose(a.backend)?;
    if let Some(n) = &chosen.notice {
        progress.note(n);
    }
    let backend = chosen.backend;
    let mut meshes: Vec<(String, crate::mesh::Mesh)> = Vec::new();
    if a.meshes.is_empty() {
        let sizes: &[usize] = if a.quick {
            &[1_000, 10_000, 100_000]
        } else {
            &[1_000, 10_000, 100_000, 1_000_000]
        };
        for &n in sizes {
            let cells = generate::box_wing_cells_for(n);
            let (m, _) = generate::box_wing_refined(cells)?;
            meshes.push((format!("box-wing {cells}/m"), m));
        }
        let root = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("meshes");
        for f in ["box_wing.obj", "cubesat_3u_panels.obj"] {
            let p = root.join(f);
            if p.exists() {
                meshes.push((f.to_string(), crate::mesh::load(&p, &Default::default())?.0));
            }
        }
    } else {
        let opts = crate::mesh::LoadOptions {
            scale: a.scale,
            ..Default::default()
        };
        for p in &a.meshes {
            meshes.push((p.display().to_string(), crate::mesh::load(p, &opts)?.0));
        }
    }
    let mut rows = Vec::new();
    let mut prev = std::collections::HashMap::new();
    for (label, mesh) in &meshes {
        let panels = mesh.panels();
        let flow = a.flow.setup(mesh)?;
        let choice = crate::database::default_reference(mesh, &panels, None, None, None)?;
        progress.note(&format!(
            "bench-shadow: {label}: {} triangles",
            panels.panels.len()
        ));
        let k = crate::shadow::raycast::default_samples(panels.panels.len());
        let ray = RayCastShadow::new(&panels, k)?;
        // The ray engine's BVH (watertight, f32): its CPU twin, and the GPU below.
        let bvh = std::sync::Arc::new(crate::bvh::Bvh::build(
            &panels,
            &crate::bvh::Coincident::of(&panels),
        )?);
        let ray_twin = crate::shadow::raycast::DeviceRayCast::new(
            &panels,
            k,
            Box::new(crate::rays::TwinRays::new(bvh.clone())),
        )?;
        let map_cpu = ShadowMap::new(Box::new(crate::shadow::shadow_map::CpuRaster), None)?;
        #[cfg(feature = "gpu")]
        let (map_gpu, ray_gpu) = match &backend {
            super::backend::Backend::Gpu(ctx) => (
                Some(ShadowMap::new(
                    Box::new(crate::gpu::ShadowMapGpu::new(ctx.clone())?),
                    None,
                )?),
                Some(crate::shadow::raycast::DeviceRayCast::new(
                    &panels,
                    k,
                    Box::new(crate::gpu::RaysGpu::new(ctx.clone(), &bvh)?),
                )?),
            ),
            super::backend::Backend::Cpu => (None, None),
        };
        #[cfg_attr(
            not(feature = "gpu"),
            expect(unused_mut, reason = "the GPU map is added only with the gpu feature")
        )]
        let mut methods: Vec<(String, &dyn ShadowMethod, Option<usize>)> = vec![
            ("none".into(), &crate::shadow::BackFaceOnly, None),
            ("panel".into(), &PanelTest::ADBSAT, None),
            ("panel-strict".into(), &PanelTest::STRICT, None),
            ("raycast".into(), &ray, Some(k)),
            ("raycast-twin".into(), &ray_twin, Some(k)),
            ("map-cpu".into(), &map_cpu, None),
        ];
        #[cfg(feature = "gpu")]
        if let Some(m) = &map_gpu {
            methods.push(("map-gpu".into(), m, None));
        }
        #[cfg(feature = "gpu")]
        if let Some(m) = &ray_gpu {
            methods.push(("raycast-gpu".into(), m, Some(k)));
        }
        let reference = RayCastShadow::new(&panels, bench::reference_samples(panels.panels.len()))?;
        rows.extend(bench::bench_mesh(
            label,
            &panels,
            &flow.laws,
            &choice.reference,
            &methods,
            &reference,
            a.attitudes,
            a.time_cap,
            &mut prev,
        )?);
    }
    let _ = &backend;
    let note = format!(
        "Model {}; reference: ray casting with 4096 (N < 2k), 1024 (N < 20k), 64 (N < 200k) or 16 rays per panel; lit area = projected lit area Σ f A γ; errors are the worst over {} attitudes; time = median per attitude, shadow + panel sums, {} CPU threads.",
        a.flow.model.name(),
        a.attitudes,
        rayon::current_num_threads()
    );
    Ok(bench::markdown(&rows, &note))
}
