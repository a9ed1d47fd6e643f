//! `--shadow raycast`: for each forward-facing panel, `K` stratified sample points (the
//! centroids of the `m × m` regular subdivision of the triangle, `K = m²`, so every sample stands
//! for the same area) cast a ray upstream (`−u`) against a parry3d BVH of the whole mesh, built
//! once. Lit fraction = unoccluded fraction; lit centroid = mean of the unoccluded samples.
//! Exact for hyperthermal flow as `K → ∞` (docs/physics.md §3.1); at finite `s` it ignores the
//! thermal flux that reaches occluded panels from off-axis directions (TPMC is the reference).
//!
//! Rays start `1e-5` of the mesh size off the surface along the panel's outward normal (and
//! `1e-6` upstream), so a panel never hits itself, a convex neighbour at grazing incidence, or
//! the coincident back face of a two-sided plate; the BVH is f32 in a frame centred on the
//! mesh's bounding box ([`BodyBvh`]), so its rounding is ~1e-7 of the mesh size wherever the
//! mesh sits (a mesh 1e6 m from its file's origin traces as one at the origin). Back-facing panels (γ ≤ 0) keep fraction 1:
//! their thermal loads are not shadowed by this method.

use super::{LitPanel, ShadowMethod};
use crate::error::{Error, Result};
use crate::mesh::Panels;
use glam::DVec3;
use parry3d::query::{Ray, RayCast};
use parry3d::shape::TriMesh;
use rayon::prelude::*;
use std::sync::atomic::{AtomicU64, Ordering};

/// Default samples per panel: about 10⁶ rays per attitude in all, as a square between 4 and 64
/// (a 1k-triangle mesh gets 64 per panel, 100k gets 9, 1M gets 4), so that coarse meshes resolve
/// partial shadows within each panel and fine meshes, whose panels are small, stay fast.
pub fn default_samples(n_panels: usize) -> usize {
    let k = (1e6 / n_panels.max(1) as f64).sqrt().floor() as usize;
    let m = k.clamp(2, 8);
    m * m
}

/// The side `m` of a `samples = m²` pattern, 1 ≤ m ≤ 64; an error naming `--shadow-samples`
/// otherwise.
fn sample_side(samples: usize) -> Result<usize> {
    let m = (samples as f64).sqrt().round() as usize;
    if m == 0 || m * m != samples || m > 64 {
        return Err(Error::parameter(
            "shadow_samples",
            samples,
            "a perfect square from 1 to 4096 (1, 4, 9, 16, 25, …)",
        ));
    }
    Ok(m)
}

/// The parry3d BVH of the panels (f32; triangle `k` is panel `co.unique[k]`: a stack of exact
/// copies is one triangle, [`crate::bvh::Coincident`]), held in the body frame shifted by
/// `origin`, the centre of the panels' bounding box, so that f32 rounds relative to the mesh's
/// size and not to its distance from the file's origin. Shared by this shadow method and TPMC.
pub struct BodyBvh {
    /// The triangles, corner `v` stored as `v − origin`.
    pub mesh: TriMesh,
    /// The panels' bounding box `[lo, hi]` \[m\], body frame.
    pub bounds: [DVec3; 2],
    /// The centre of `bounds` \[m\], body frame: the BVH's own origin.
    pub origin: DVec3,
}

impl BodyBvh {
    /// Builds the BVH of `panels` (`co`: their coincidences).
    pub fn build(panels: &Panels, co: &crate::bvh::Coincident) -> Result<Self> {
        let (lo, hi) = co
            .unique
            .iter()
            .flat_map(|&i| panels.corners[i as usize])
            .fold(
                (DVec3::splat(f64::INFINITY), DVec3::splat(f64::NEG_INFINITY)),
                |(lo, hi), v| (lo.min(v), hi.max(v)),
            );
        let origin = 0.5 * (lo + hi);
        let mut vertices = Vec::with_capacity(co.unique.len() * 3);
        let mut indices = Vec::with_capacity(co.unique.len());
        for (k, &i) in co.unique.iter().enumerate() {
            for v in &panels.corners[i as usize] {
                vertices.push((*v - origin).as_vec3());
            }
            let b = 3 * k as u32;
            indices.push([b, b + 1, b + 2]);
        }
        let mesh = TriMesh::new(vertices, indices)
            .map_err(|e| Error::Output(format!("building the ray-cast BVH: {e:?}")))?;
        Ok(Self {
            mesh,
            bounds: [lo, hi],
            origin,
        })
    }

    /// The ray from `from` \[m\] along `dir` (unit), both body frame, in the BVH's frame. A hit
    /// at time of impact `t` is at `from + t·dir` in the body frame.
    #[inline]
    pub fn ray(&self, from: DVec3, dir: DVec3) -> Ray {
        Ray::new((from - self.origin).as_vec3(), dir.as_vec3())
    }
}

/// BVH ray casting.
pub struct RayCastShadow {
    bvh: BodyBvh,
    /// Barycentric `(b1, b2)` of the samples.
    samples: Vec<[f64; 2]>,
    offset: f64,
    offset_normal: f64,
    max_toi: f32,
    /// Rays cast so far (for throughput reports).
    pub rays: AtomicU64,
}

impl RayCastShadow {
    /// Builds the BVH (body frame) and the sample pattern; `samples` must be a perfect square.
    pub fn new(panels: &Panels, samples: usize) -> Result<Self> {
        Self::with_coincident(panels, samples, &crate::bvh::Coincident::of(panels))
    }

    /// [`RayCastShadow::new`] with the panels' coincidences already found (`ShadowKind::build`
    /// has them).
    pub fn with_coincident(
        panels: &Panels,
        samples: usize,
        co: &crate::bvh::Coincident,
    ) -> Result<Self> {
        let m = sample_side(samples)?;
        let mut pattern = Vec::with_capacity(samples);
        let mf = m as f64;
        for i in 0..m {
            for j in 0..m - i {
                pattern.push([(i as f64 + 1.0 / 3.0) / mf, (j as f64 + 1.0 / 3.0) / mf]);
                if i + j + 2 <= m {
                    pattern.push([(i as f64 + 2.0 / 3.0) / mf, (j as f64 + 2.0 / 3.0) / mf]);
                }
            }
        }
        debug_assert_eq!(pattern.len(), samples);
        // A copy in a stack blocks exactly the rays its first blocks: one of them is enough.
        let bvh = BodyBvh::build(panels, co)?;
        let [lo, hi] = bvh.bounds;
        let diag = (hi - lo).length();
        Ok(Self {
            bvh,
            samples: pattern,
            offset: 1e-6 * diag.max(1e-9),
            offset_normal: 1e-5 * diag.max(1e-9),
            max_toi: (4.0 * diag) as f32,
            rays: AtomicU64::new(0),
        })
    }

    /// Samples per panel.
    pub fn samples(&self) -> usize {
        self.samples.len()
    }
}

impl ShadowMethod for RayCastShadow {
    fn name(&self) -> &'static str {
        "raycast"
    }

    fn lit(&self, panels: &Panels, u: DVec3) -> Result<Option<Vec<LitPanel>>> {
        let k = self.samples.len() as f64;
        let out: Vec<LitPanel> = panels
            .panels
            .par_iter()
            .zip(panels.corners.par_iter())
            .map(|(p, c)| {
                if -u.dot(p.normal) <= 0.0 {
                    return LitPanel {
                        fraction: 1.0,
                        centroid: p.centroid,
                    };
                }
                let (e1, e2) = (c[1] - c[0], c[2] - c[0]);
                let mut lit = 0usize;
                let mut sum = DVec3::ZERO;
                for b in &self.samples {
                    let q = c[0] + b[0] * e1 + b[1] * e2;
                    let ray = self
                        .bvh
                        .ray(q + p.normal * self.offset_normal - u * self.offset, -u);
                    if self
                        .bvh
                        .mesh
                        .cast_local_ray(&ray, self.max_toi, false)
                        .is_none()
                    {
                        lit += 1;
                        sum += q;
                    }
                }
                self.rays
                    .fetch_add(self.samples.len() as u64, Ordering::Relaxed);
                if lit == self.samples.len() {
                    LitPanel {
                        fraction: 1.0,
                        centroid: p.centroid,
                    }
                } else if lit == 0 {
                    LitPanel {
                        fraction: 0.0,
                        centroid: p.centroid,
                    }
                } else {
                    LitPanel {
                        fraction: lit as f64 / k,
                        centroid: sum / lit as f64,
                    }
                }
            })
            .collect();
        Ok(Some(out))
    }
}

/// `--shadow raycast` on the ray engine ([`crate::rays`]): the same stratified samples, offsets
/// and ray length as [`RayCastShadow`], traced by `shaders/raytrace.wgsl` (GPU) or its twin on
/// the GPU BVH with the watertight test. The lit centroid is rebuilt in f64 from the exact
/// integer sums of the lit samples' barycentric numerators, so it is the mean of the same points.
pub struct DeviceRayCast {
    device: Box<dyn crate::rays::RayDevice>,
    params: crate::layout::RayShadowParams,
    name: &'static str,
}

impl DeviceRayCast {
    /// `samples` rays per forward-facing panel (a perfect square) on `device`, which holds the
    /// BVH of the same panels.
    pub fn new(
        panels: &Panels,
        samples: usize,
        device: Box<dyn crate::rays::RayDevice>,
    ) -> Result<Self> {
        let m = sample_side(samples)?;
        let (lo, hi) = panels.bounds();
        let diag = (hi - lo).length().max(1e-9);
        Ok(Self {
            device,
            params: crate::layout::RayShadowParams {
                n_panels: panels.panels.len() as u32,
                m: m as u32,
                n_attitudes: 1,
                stride: panels.panels.len() as u32,
                offset_normal: (1e-5 * diag) as f32,
                offset: (1e-6 * diag) as f32,
                max_t: (4.0 * diag) as f32,
                _pad: 0.0,
            },
            name: "raycast",
        })
    }

    /// Samples per panel.
    pub fn samples(&self) -> usize {
        (self.params.m * self.params.m) as usize
    }

    /// Who traces the rays.
    pub fn device_name(&self) -> String {
        self.device.name()
    }

    /// The raw kernel results for each gas direction (attitude-major), for parity tests.
    pub fn raw(&self, dirs: &[DVec3]) -> Result<Vec<crate::layout::RayShadowOut>> {
        let d: Vec<[f32; 4]> = dirs
            .iter()
            .map(|u| [u.x as f32, u.y as f32, u.z as f32, 0.0])
            .collect();
        self.device.ray_shadow(&self.params, &d)
    }

    /// Lit data of every panel from the kernel's results at gas direction `u`.
    pub fn lit_from_raw(
        &self,
        panels: &Panels,
        u: DVec3,
        raw: &[crate::layout::RayShadowOut],
    ) -> Vec<LitPanel> {
        let m = self.params.m as f64;
        let k = self.samples() as u32;
        panels
            .panels
            .iter()
            .zip(&panels.corners)
            .zip(raw)
            .map(|((p, c), o)| {
                let whole = |fraction| LitPanel {
                    fraction,
                    centroid: p.centroid,
                };
                // The f64 back-face rule decides, as on the CPU path; the kernel traced every
                // panel that f32 could not rule out.
                if -u.dot(p.normal) <= 0.0 || o.lit == u32::MAX || o.lit == k {
                    whole(1.0)
                } else if o.lit == 0 {
                    whole(0.0)
                } else {
                    let w = 1.0 / (3.0 * m * f64::from(o.lit));
                    LitPanel {
                        fraction: f64::from(o.lit) / f64::from(k),
                        centroid: c[0]
                            + (f64::from(o.sum1) * w) * (c[1] - c[0])
                            + (f64::from(o.sum2) * w) * (c[2] - c[0]),
                    }
                }
            })
            .collect()
    }
}

impl ShadowMethod for DeviceRayCast {
    fn name(&self) -> &'static str {
        self.name
    }

    fn lit(&self, panels: &Panels, u: DVec3) -> Result<Option<Vec<LitPanel>>> {
        let raw = self.raw(&[u])?;
        Ok(Some(self.lit_from_raw(panels, u, &raw)))
    }

    fn lit_many(&self, panels: &Panels, dirs: &[DVec3]) -> Result<Vec<Option<Vec<LitPanel>>>> {
        let raw = self.raw(dirs)?;
        let n = panels.panels.len().max(1);
        Ok(dirs
            .iter()
            .zip(raw.chunks(n))
            .map(|(&u, r)| Some(self.lit_from_raw(panels, u, r)))
            .collect())
    }
}
