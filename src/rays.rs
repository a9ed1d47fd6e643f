//! The ray engine behind `--shadow raycast --backend gpu` and `tpmc --backend gpu`: one
//! [`Bvh`] and one [`RayDevice`] that runs the kernels of `shaders/raytrace.wgsl` on it — the
//! GPU (`gpu::RaysGpu`) or their f32 CPU twin ([`TwinRays`]), both reading the same bytes.
//! The parry3d paths in [`crate::shadow::raycast`] and [`crate::tpmc`] stay the independent
//! f64-positioned references that the tests compare these with.

use crate::bvh::Bvh;
use crate::error::Result;
use crate::kernels::raytrace;
use crate::layout::*;
use rayon::prelude::*;
use std::sync::Arc;

/// What `tpmc` returns: per-invocation sums, and with loads the first attitude's per-panel load
/// words `[+x, −x, +y, −y, +z, −z, hits]` (fixed point, `1/loads_scale` per unit of `V`).
pub type TpmcOutput = (Vec<TpmcSums>, Option<Vec<[u64; 7]>>);

/// Runs the ray kernels on one uploaded [`Bvh`].
pub trait RayDevice: Send + Sync {
    /// Who runs the kernels (for messages and the JSON record).
    fn name(&self) -> String;

    /// `ray_shadow` for each gas direction (`[u, 0]`, BVH frame = body frame axes): returns
    /// `n_attitudes × n_panels` results, attitude-major.
    fn ray_shadow(&self, p: &RayShadowParams, flow_dirs: &[[f32; 4]]) -> Result<Vec<RayShadowOut>>;

    /// `cast_rays`: the closest (or any) hit of each ray.
    fn cast(&self, rays: &[GpuRay]) -> Result<Vec<GpuHit>>;

    /// `tpmc` for each attitude of `atts` over batches `p.batch_first .. p.batch_end`: returns
    /// `atts.len() × (batch_end − batch_first) × per_batch` sums, attitude-major, then by
    /// invocation (`batch · per_batch + sub-chunk`); with
    /// `p.loads_scale > 0`, also the first attitude's per-panel load words (±x, ±y, ±z fixed
    /// point, hits) for `n_panels` panels.
    fn tpmc(
        &self,
        p: &TpmcParams,
        atts: &[TpmcAttitude],
        batch_start: &[u32],
        scatter: &[GpuScatter],
        n_panels: usize,
    ) -> Result<TpmcOutput>;
}

/// The kernels' f32 CPU twin, invocations in parallel with rayon.
pub struct TwinRays {
    bvh: Arc<Bvh>,
}

impl TwinRays {
    /// The twin on `bvh`.
    pub fn new(bvh: Arc<Bvh>) -> Self {
        Self { bvh }
    }
}

impl RayDevice for TwinRays {
    fn name(&self) -> String {
        "cpu twin (f32)".into()
    }

    fn ray_shadow(&self, p: &RayShadowParams, flow_dirs: &[[f32; 4]]) -> Result<Vec<RayShadowOut>> {
        let n = p.n_panels as usize;
        let b = &self.bvh;
        Ok((0..n * flow_dirs.len())
            .into_par_iter()
            .map(|k| {
                raytrace::shadow_panel(
                    p,
                    flow_dirs[k / n],
                    &b.nodes,
                    &b.tris,
                    &b.panels,
                    (k % n) as u32,
                )
            })
            .collect())
    }

    fn cast(&self, rays: &[GpuRay]) -> Result<Vec<GpuHit>> {
        let b = &self.bvh;
        Ok(rays
            .par_iter()
            .map(|q| raytrace::cast_ray(&b.nodes, &b.tris, q))
            .collect())
    }

    fn tpmc(
        &self,
        p: &TpmcParams,
        atts: &[TpmcAttitude],
        batch_start: &[u32],
        scatter: &[GpuScatter],
        n_panels: usize,
    ) -> Result<TpmcOutput> {
        use std::sync::atomic::{AtomicU64, Ordering::Relaxed};
        let per_att = (p.per_batch * (p.batch_end - p.batch_first)) as usize;
        let b = &self.bvh;
        let words: Option<Vec<AtomicU64>> =
            (p.loads_scale > 0.0).then(|| (0..7 * n_panels).map(|_| AtomicU64::new(0)).collect());
        let sums = (0..atts.len() * per_att)
            .into_par_iter()
            .map(|k| {
                raytrace::tpmc(
                    p,
                    atts,
                    batch_start,
                    &b.nodes,
                    &b.tris,
                    &b.panels,
                    scatter,
                    words.as_deref(),
                    (k % per_att) as u32,
                    (k / per_att) as u32,
                )
            })
            .collect();
        let loads = words.map(|w| {
            w.chunks(7)
                .map(|c| std::array::from_fn(|i| c[i].load(Relaxed)))
                .collect()
        });
        Ok((sums, loads))
    }
}
