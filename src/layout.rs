//! `#\[repr(C)\]` Pod wire structs shared by the WGSL kernels (`shaders/panel_forces.wgsl`), their
//! CPU twins (`kernels/`) and the wgpu host code (`gpu/`).
//!
//! **Keep in sync with the struct definitions at the top of `shaders/panel_forces.wgsl`**; the
//! test `tests/shaders_valid.rs` compares every size and field offset with naga's layout of the
//! WGSL, so a mismatch fails without a GPU.
//!
//! All eight GSI laws are written as one of two linear forms with per-material coefficients,
//! computed in f64 on the host from the same [`PanelLaw`] the reference path uses:
//! * finite speed ratio (`KIND_THERMAL`): `c_p = A·P_i(γ) + B·h(γ)`, `c_τ = C·sin δ·h(γ)`
//!   (Maxwell, Schaaf–Chambré, Sentman, DRIA, CLL fit);
//! * hyperthermal (`KIND_HYPERTHERMAL`): `c_p = a γ² + b γ`, `c_τ = c γ sin δ` for `γ > 0`,
//!   zero otherwise (Newton, Storch, Cook).

use crate::gsi::{flux::SQRT_PI, GsiModel, PanelLaw};
use crate::mesh::Panel;
use bytemuck::{Pod, Zeroable};
use glam::DVec3;

/// Invocations per workgroup of every kernel.
pub const WORKGROUP_SIZE: u32 = 256;
/// Most workgroups one attitude uses along x; threads loop over the rest of the panels.
pub const MAX_WORKGROUPS_PER_ATTITUDE: u32 = 1024;
/// Panels each invocation aims to sum sequentially (sets the workgroup count; bounds the f32
/// accumulation error to ~this many ulps).
pub const PANELS_PER_INVOCATION: u32 = 32;
/// Attitudes each invocation evaluates per panel load (`ATT_TILE` in the shader).
pub const ATT_TILE: u32 = 8;
/// `ParamsUniform::flags` bit: per-(attitude, panel) lit data is bound.
pub const FLAG_LIT: u32 = 1;
/// `ParamsUniform::flags` bit: write per-(attitude, panel) output fields.
pub const FLAG_PANEL_OUT: u32 = 2;
/// [`GpuMaterial::kind`] of the finite-speed-ratio laws.
pub const KIND_THERMAL: u32 = 0;
/// [`GpuMaterial::kind`] of the hyperthermal laws.
pub const KIND_HYPERTHERMAL: u32 = 1;

/// Dispatch parameters (uniform).
#[repr(C)]
#[derive(Clone, Copy, Debug, Default, Zeroable, Pod)]
pub struct ParamsUniform {
    /// Panels in this chunk.
    pub n_panels: u32,
    /// Attitudes in this batch.
    pub n_attitudes: u32,
    /// Workgroups along x per attitude (grid-stride over panels).
    pub n_workgroups: u32,
    /// `FLAG_LIT | FLAG_PANEL_OUT`.
    pub flags: u32,
}

/// One panel: outward unit normal (body frame) and area \[m²\]; centroid relative to the moment
/// reference point \[m\] (body frame) and material id.
#[repr(C)]
#[derive(Clone, Copy, Debug, Default, Zeroable, Pod)]
pub struct GpuPanel {
    /// Outward unit normal, body frame.
    pub normal: [f32; 3],
    /// Area \[m²\].
    pub area: f32,
    /// Centroid minus reference point \[m\], body frame.
    pub centroid: [f32; 3],
    /// Material id (index into the material array).
    pub material: u32,
}

/// Panel-law coefficients of one material (see the module docs).
#[repr(C)]
#[derive(Clone, Copy, Debug, Default, Zeroable, Pod)]
pub struct GpuMaterial {
    /// `KIND_THERMAL` or `KIND_HYPERTHERMAL`.
    pub kind: u32,
    /// Speed ratio `s`.
    pub s: f32,
    /// `1/(√π s)`.
    pub inv_sqrt_pi_s: f32,
    /// `1/(2s²)`.
    pub half_inv_s2: f32,
    /// `A` (thermal) or `a` (hyperthermal).
    pub a: f32,
    /// `B` or `b`.
    pub b: f32,
    /// `C` or `c`.
    pub c: f32,
    /// Padding.
    pub _pad: f32,
}

/// One attitude: the gas direction `u` (unit, body frame).
#[repr(C)]
#[derive(Clone, Copy, Debug, Default, Zeroable, Pod)]
pub struct GpuAttitude {
    /// Gas velocity direction, body frame.
    pub flow_dir: [f32; 3],
    /// Padding.
    pub _pad: f32,
}

/// Lit part of one panel at one attitude: lit centroid minus reference point \[m\] and fraction.
#[repr(C)]
#[derive(Clone, Copy, Debug, Default, Zeroable, Pod)]
pub struct GpuLit {
    /// Lit centroid minus reference point \[m\], body frame.
    pub centroid: [f32; 3],
    /// Lit fraction 0..=1.
    pub fraction: f32,
}

/// Force, moment and projected-area sums (over `q`): a workgroup's partial or an attitude's total.
#[repr(C)]
#[derive(Clone, Copy, Debug, Default, Zeroable, Pod, PartialEq)]
pub struct GpuSums {
    /// `Σ f A (−c_p n + c_τ t)` \[m²\], body frame.
    pub force: [f32; 3],
    /// `Σ f A max(γ, 0)` \[m²\].
    pub projected_area: f32,
    /// `Σ f A (r − r_ref) × (−c_p n + c_τ t)` \[m³\], body frame.
    pub moment: [f32; 3],
    /// Padding.
    pub _pad: f32,
}

/// Per-panel output at one attitude (written only when asked).
#[repr(C)]
#[derive(Clone, Copy, Debug, Default, Zeroable, Pod, PartialEq)]
pub struct GpuPanelOut {
    /// Traction over `q`: `−c_p n + c_τ t`, body frame.
    pub traction: [f32; 3],
    /// Pressure coefficient `c_p`.
    pub cp: f32,
    /// Shear coefficient `c_τ`.
    pub ctau: f32,
    /// Incidence `γ = cos δ`.
    pub gamma: f32,
    /// Padding.
    pub _pad: [f32; 2],
}

/// WGSL byte sizes, checked here at compile time and against naga in `tests/shaders_valid.rs`.
pub const SIZES: [(&str, usize); 7] = [
    ("ParamsUniform", 16),
    ("GpuPanel", 32),
    ("GpuMaterial", 32),
    ("GpuAttitude", 16),
    ("GpuLit", 16),
    ("GpuSums", 32),
    ("GpuPanelOut", 32),
];
const _: () = assert!(size_of::<ParamsUniform>() == 16);
const _: () = assert!(
    size_of::<GpuPanel>() == 32,
    "GpuPanel must match shaders/panel_forces.wgsl"
);
const _: () = assert!(size_of::<GpuMaterial>() == 32);
const _: () = assert!(size_of::<GpuAttitude>() == 16);
const _: () = assert!(size_of::<GpuLit>() == 16);
const _: () = assert!(size_of::<GpuSums>() == 32);
const _: () = assert!(size_of::<GpuPanelOut>() == 32);

fn f3(v: DVec3) -> [f32; 3] {
    v.as_vec3().to_array()
}

impl GpuPanel {
    /// From an f64 panel; the centroid is taken relative to `ref_point_body` in f64 first, so the
    /// f32 moment arms keep their precision far from the origin.
    pub fn from_panel(p: &Panel, ref_point_body: DVec3) -> Self {
        Self {
            normal: f3(p.normal),
            area: p.area as f32,
            centroid: f3(p.centroid - ref_point_body),
            material: p.material,
        }
    }
}

impl GpuAttitude {
    /// From a gas direction (unit, body frame).
    pub fn new(flow_dir_body: DVec3) -> Self {
        Self {
            flow_dir: f3(flow_dir_body),
            _pad: 0.0,
        }
    }
}

impl GpuMaterial {
    /// The coefficients of a reference [`PanelLaw`], computed in f64; an error for a law the
    /// kernel has no form for (Schamberg's beam: CPU only).
    pub fn from_law(law: &PanelLaw) -> crate::error::Result<Self> {
        let (s, tau_w, p) = (law.s, law.tau_w, &law.params);
        let diffuse = SQRT_PI / (2.0 * s);
        let (kind, a, b, c) =
            match law.model {
                GsiModel::Schamberg => return Err(crate::error::Error::parameter(
                    "backend",
                    "gpu",
                    "cpu for `model` schamberg (its beam law has no WGSL form: the f64 CPU path \
                     evaluates it)",
                )),
                GsiModel::Newton => (KIND_HYPERTHERMAL, 2.0, 0.0, 0.0),
                GsiModel::Storch => (
                    KIND_HYPERTHERMAL,
                    2.0 * (2.0 - p.sigma_n),
                    2.0 * p.sigma_n * diffuse * tau_w.sqrt(),
                    2.0 * p.sigma_t,
                ),
                GsiModel::Cook => {
                    let k = (1.0 + p.accommodation * (1.5 * tau_w / (s * s) - 1.0))
                        .max(0.0)
                        .sqrt();
                    (KIND_HYPERTHERMAL, 2.0, 4.0 / 3.0 * k, 2.0)
                }
                GsiModel::Maxwell => {
                    let al = p.accommodation;
                    (KIND_THERMAL, 2.0 - al, al * diffuse * tau_w.sqrt(), al)
                }
                GsiModel::SchaafChambre => (
                    KIND_THERMAL,
                    2.0 - p.sigma_n,
                    p.sigma_n * diffuse * tau_w.sqrt(),
                    p.sigma_t,
                ),
                // DRIA is Sentman with the Koppenwallner T_r (checked to 1e-12 in gsi::tests).
                GsiModel::Sentman | GsiModel::Dria => {
                    (KIND_THERMAL, 1.0, diffuse * law.tr_over_tinf.sqrt(), 1.0)
                }
                GsiModel::Cll => {
                    if p.alpha_n >= 1.0 {
                        (KIND_THERMAL, 1.0, diffuse * tau_w.sqrt(), p.sigma_t)
                    } else {
                        (
                            KIND_THERMAL,
                            1.0 + (1.0 - p.alpha_n).sqrt(),
                            law.cll_factor * diffuse * tau_w.sqrt(),
                            p.sigma_t,
                        )
                    }
                }
            };
        Ok(Self {
            kind,
            s: s as f32,
            inv_sqrt_pi_s: (1.0 / (SQRT_PI * s)) as f32,
            half_inv_s2: (0.5 / (s * s)) as f32,
            a: a as f32,
            b: b as f32,
            c: c as f32,
            _pad: 0.0,
        })
    }
}

impl GpuSums {
    /// Adds another sum component-wise (f32).
    pub fn add(&self, o: &Self) -> Self {
        let a = |x: [f32; 3], y: [f32; 3]| [x[0] + y[0], x[1] + y[1], x[2] + y[2]];
        Self {
            force: a(self.force, o.force),
            projected_area: self.projected_area + o.projected_area,
            moment: a(self.moment, o.moment),
            _pad: 0.0,
        }
    }
}

/// Shadow-map dispatch parameters (uniform); see `shaders/shadow_map.wgsl`.
#[repr(C)]
#[derive(Clone, Copy, Debug, Default, Zeroable, Pod)]
pub struct MapParamsUniform {
    /// Triangles.
    pub n_tris: u32,
    /// Map width \[px\].
    pub res_x: u32,
    /// Map height \[px\].
    pub res_y: u32,
    /// Pass: 0 depth, 1 id, 2 count (`pass_index` in the shader).
    pub pass: u32,
}

/// One triangle in shadow-map pixel space: corners (counter-clockwise, in pixels), depths in
/// \[0, 1\] (0 = furthest upstream), and whether it faces the flow.
#[repr(C)]
#[derive(Clone, Copy, Debug, Default, Zeroable, Pod, PartialEq)]
pub struct MapTri {
    /// Corner 0 `(x, y)` \[px\].
    pub p0: [f32; 2],
    /// Corner 1.
    pub p1: [f32; 2],
    /// Corner 2.
    pub p2: [f32; 2],
    /// Depth at each corner, 0..=1.
    pub depth: [f32; 3],
    /// 1 when the triangle faces the flow (γ > 0), else 0.
    pub front: u32,
    /// Padding.
    pub _pad: [u32; 2],
}

/// Per-triangle pixel statistics of the shadow map.
#[repr(C)]
#[derive(Clone, Copy, Debug, Default, Zeroable, Pod, PartialEq, Eq)]
pub struct MapCounts {
    /// Pixels whose centre the triangle covers.
    pub total: u32,
    /// Of those, pixels where it is the nearest surface.
    pub visible: u32,
    /// Σ x of visible pixels, low and high 32 bits.
    pub sum_x: [u32; 2],
    /// Σ y of visible pixels, low and high 32 bits.
    pub sum_y: [u32; 2],
    /// Padding.
    pub _pad: [u32; 2],
}

const _: () = assert!(size_of::<MapParamsUniform>() == 16);
const _: () = assert!(
    size_of::<MapTri>() == 48,
    "MapTri must match shaders/shadow_map.wgsl"
);
const _: () = assert!(size_of::<MapCounts>() == 32);

// ---------------------------------------------------------------------------------------------
// Ray tracing (`shaders/raytrace.wgsl`, twin `kernels/raytrace.rs`, host build `bvh.rs`).
// ---------------------------------------------------------------------------------------------

/// Invocations per workgroup of the ray-tracing kernels.
pub const RAY_WORKGROUP: u32 = 64;
/// Traversal stack depth of the ray-tracing kernels; the host build keeps every leaf shallower.
pub const BVH_STACK: usize = 64;
/// [`GpuScatter::kind`]: Maxwell (diffuse fraction at `T_w`, rest specular).
pub const SCATTER_MAXWELL: u32 = 0;
/// [`GpuScatter::kind`]: diffuse at `T_r` (Sentman, DRIA).
pub const SCATTER_DIFFUSE_TR: u32 = 1;
/// [`GpuScatter::kind`]: Cercignani–Lampis–Lord.
pub const SCATTER_CLL: u32 = 2;

/// One BVH node (depth-first order; the left child of an interior node is the next node).
/// Bounds are in the BVH frame (body frame minus [`crate::bvh::Bvh::origin`]) \[m\].
#[repr(C)]
#[derive(Clone, Copy, Debug, Default, Zeroable, Pod, PartialEq)]
pub struct GpuBvhNode {
    /// Lower corner \[m\].
    pub lo: [f32; 3],
    /// Interior: index of the right child; leaf: first triangle.
    pub a: u32,
    /// Upper corner \[m\].
    pub hi: [f32; 3],
    /// `count << 2 | axis`: triangles in a leaf (0 for an interior node) and the split axis.
    pub b: u32,
}

/// One triangle of the BVH (in BVH order) with the panel it stands for. Corners in the BVH
/// frame \[m\], in the panel's winding.
#[repr(C)]
#[derive(Clone, Copy, Debug, Default, Zeroable, Pod, PartialEq)]
pub struct GpuTri {
    /// Corner 0.
    pub v0: [f32; 3],
    /// Panel index.
    pub panel: u32,
    /// Corner 1.
    pub v1: [f32; 3],
    /// Padding.
    pub _pad1: u32,
    /// Corner 2.
    pub v2: [f32; 3],
    /// Padding.
    pub _pad2: u32,
}

/// Per-panel data of the ray kernels (panel order).
#[repr(C)]
#[derive(Clone, Copy, Debug, Default, Zeroable, Pod, PartialEq)]
pub struct GpuRayPanel {
    /// Outward unit normal, body frame.
    pub normal: [f32; 3],
    /// Material id.
    pub material: u32,
    /// Coincident reversed twin (back face of a two-sided sheet), or `u32::MAX`.
    pub twin: u32,
    /// Index of this panel's triangle in the BVH's triangle array.
    pub tri: u32,
    /// Padding.
    pub _pad: [u32; 2],
}

/// Ray-cast shadow dispatch parameters (uniform).
#[repr(C)]
#[derive(Clone, Copy, Debug, Default, Zeroable, Pod)]
pub struct RayShadowParams {
    /// Panels.
    pub n_panels: u32,
    /// Samples per side `m` (`m²` rays per panel).
    pub m: u32,
    /// Attitudes in this batch.
    pub n_attitudes: u32,
    /// Invocations along x (grid stride over panels).
    pub stride: u32,
    /// Ray start off the surface along the normal \[m\].
    pub offset_normal: f32,
    /// Ray start upstream \[m\].
    pub offset: f32,
    /// Longest ray \[m\].
    pub max_t: f32,
    /// Padding.
    pub _pad: f32,
}

/// Ray-cast shadow result of one panel at one attitude. The lit centroid is
/// `c0 + (sum1/(3m·lit)) e1 + (sum2/(3m·lit)) e2`: the samples' barycentrics are `(3i+1)/(3m)` or
/// `(3i+2)/(3m)`, so their numerators add exactly in integers.
#[repr(C)]
#[derive(Clone, Copy, Debug, Default, Zeroable, Pod, PartialEq, Eq)]
pub struct RayShadowOut {
    /// Unoccluded samples; `u32::MAX` when the panel was not traced (faces away in f32).
    pub lit: u32,
    /// Σ of the first barycentric numerators of the lit samples.
    pub sum1: u32,
    /// Σ of the second.
    pub sum2: u32,
    /// Padding.
    pub _pad: u32,
}

/// Scattering kernel of one material for GPU TPMC (see [`crate::tpmc::Kernel`]).
#[repr(C)]
#[derive(Clone, Copy, Debug, Default, Zeroable, Pod, PartialEq)]
pub struct GpuScatter {
    /// `SCATTER_MAXWELL`, `SCATTER_DIFFUSE_TR` or `SCATTER_CLL`.
    pub kind: u32,
    /// Maxwell: diffuse fraction; diffuse-T_r: α_E; CLL: α_n.
    pub p0: f32,
    /// Maxwell: `c_wall`; diffuse-T_r: `T_w/T∞`; CLL: σ_t.
    pub p1: f32,
    /// Diffuse-T_r: `s`; CLL: `c_wall`.
    pub p2: f32,
    /// Diffuse-T_r: energy factor `2f`.
    pub p3: f32,
    /// Diffuse-T_r: first-hit thermal speed `sqrt(T_r/T∞)/s`.
    pub p4: f32,
    /// Padding.
    pub _pad: [f32; 2],
}

/// GPU TPMC dispatch parameters (uniform).
#[repr(C)]
#[derive(Clone, Copy, Debug, Default, Zeroable, Pod)]
pub struct TpmcParams {
    /// Control box lower corner, BVH frame \[m\].
    pub lo: [f32; 3],
    /// Particles per attitude.
    pub n_particles: u32,
    /// Control box upper corner, BVH frame \[m\].
    pub hi: [f32; 3],
    /// Batches per attitude.
    pub n_batches: u32,
    /// Moment reference point, BVH frame \[m\].
    pub ref_point: [f32; 3],
    /// Particles per invocation.
    pub chunk: u32,
    /// Random seed, low and high 32 bits.
    pub seed: [u32; 2],
    /// Hits after which a molecule is dropped.
    pub max_bounces: u32,
    /// Invocations per batch (`ceil(longest batch / chunk)`).
    pub per_batch: u32,
    /// `1/s`.
    pub inv_s: f32,
    /// Offset of a re-emitted molecule off the wall \[m\].
    pub eps: f32,
    /// Longest flight \[m\].
    pub max_t: f32,
    /// Attitudes in this dispatch.
    pub n_attitudes: u32,
    /// Fixed-point scale of the per-panel loads (`Δv·scale` rounded, summed in 64 bits);
    /// 0: no loads recorded.
    pub loads_scale: f32,
    /// First batch of this dispatch (a long run is dispatched in groups of batches).
    pub batch_first: u32,
    /// One past its last batch.
    pub batch_end: u32,
    /// Padding.
    pub _pad: u32,
}

/// Per-panel load words of GPU TPMC: for x, y, z the positive and the negative part of `Σ Δv`
/// as 64-bit fixed point (low word first), then the hit count (written with atomics).
pub const LOAD_WORDS: usize = 16;

/// Most injection boxes of one GPU TPMC attitude (= `tpmc::MAX_INJECTION_BOXES`).
pub const TPMC_MAX_BOXES: usize = 16;
/// Most injection faces of one GPU TPMC attitude.
pub const TPMC_MAX_FACES: usize = 6 * TPMC_MAX_BOXES;

/// One attitude of GPU TPMC: gas direction, RNG stream, and the injection surface of
/// `tpmc::Tpmc::inflow` (boxes, BVH frame \[m\], and their faces with inflow), all computed in
/// f64 on the host.
#[repr(C)]
#[derive(Clone, Copy, Debug, Zeroable, Pod, PartialEq)]
pub struct TpmcAttitude {
    /// Gas direction (unit, body frame).
    pub flow_dir: [f32; 3],
    /// RNG stream (the attitude's index in the grid).
    pub stream: u32,
    /// Boxes in use.
    pub n_boxes: u32,
    /// Faces in use.
    pub n_faces: u32,
    /// 1: stratified entry (`Injection::Tight`); 0: plain uniform draws.
    pub stratified: u32,
    /// Padding.
    pub _pad: u32,
    /// Box lower corners `(x, y, z, 0)`.
    pub box_lo: [[f32; 4]; TPMC_MAX_BOXES],
    /// Box upper corners.
    pub box_hi: [[f32; 4]; TPMC_MAX_BOXES],
    /// Per face: cumulative flux fraction of faces `0..=f` (the last exactly 1), normal speed
    /// ratio `x = s u·n_in`, sampler weights `x (√π/2) erfc(−x)` and `1 − e^{−x²}/2`.
    pub face_a: [[f32; 4]; TPMC_MAX_FACES],
    /// Per face: `e^{−x²}`, box index, axis, 1 for the box's upper face (small integers, exact
    /// in f32).
    pub face_b: [[f32; 4]; TPMC_MAX_FACES],
}

impl Default for TpmcAttitude {
    fn default() -> Self {
        Zeroable::zeroed()
    }
}

/// Sums of one GPU TPMC invocation (its particles, all in one batch), in units of `V` (the
/// host scales by the flux per particle and adds them in f64).
#[repr(C)]
#[derive(Clone, Copy, Debug, Default, Zeroable, Pod, PartialEq)]
pub struct TpmcSums {
    /// `Σ Δv` over hits.
    pub force: [f32; 3],
    /// Particles traced.
    pub particles: u32,
    /// `Σ (r − r_ref) × Δv` \[m\].
    pub moment: [f32; 3],
    /// Ray casts.
    pub rays: u32,
    /// Wall hits.
    pub hits: u32,
    /// Particles that hit at least once.
    pub hit_particles: u32,
    /// Particles that hit more than once.
    pub multi_hit_particles: u32,
    /// Particles dropped at `max_bounces`.
    pub truncated: u32,
    /// Back-side hits with no twin.
    pub backside_hits: u32,
    /// Padding.
    pub _pad: [u32; 3],
}

/// One query ray of `cast_rays` (BVH frame).
#[repr(C)]
#[derive(Clone, Copy, Debug, Default, Zeroable, Pod, PartialEq)]
pub struct GpuRay {
    /// Origin \[m\].
    pub org: [f32; 3],
    /// Longest distance \[m\].
    pub t_max: f32,
    /// Direction (unit).
    pub dir: [f32; 3],
    /// 1: any hit (stop at the first found); 0: closest hit.
    pub any: u32,
}

/// The answer to one [`GpuRay`]: triangle index in BVH order (`u32::MAX`: none) and distance.
#[repr(C)]
#[derive(Clone, Copy, Debug, Default, Zeroable, Pod, PartialEq)]
pub struct GpuHit {
    /// Triangle (BVH order) or `u32::MAX`.
    pub tri: u32,
    /// Distance \[m\].
    pub t: f32,
}

/// WGSL byte sizes of the ray-tracing structs (checked against naga in `tests/shaders_valid.rs`).
pub const RAY_SIZES: [(&str, usize); 11] = [
    ("GpuRay", 32),
    ("GpuHit", 8),
    ("GpuBvhNode", 32),
    ("GpuTri", 48),
    ("GpuRayPanel", 32),
    ("RayShadowParams", 32),
    ("RayShadowOut", 16),
    ("GpuScatter", 32),
    ("TpmcParams", 96),
    ("TpmcAttitude", 3616),
    ("TpmcSums", 64),
];
const _: () = assert!(size_of::<GpuBvhNode>() == 32);
const _: () = assert!(size_of::<GpuTri>() == 48);
const _: () = assert!(size_of::<GpuRayPanel>() == 32);
const _: () = assert!(size_of::<RayShadowParams>() == 32);
const _: () = assert!(size_of::<RayShadowOut>() == 16);
const _: () = assert!(size_of::<GpuScatter>() == 32);
const _: () = assert!(size_of::<TpmcParams>() == 96);
const _: () = assert!(size_of::<TpmcAttitude>() == 3616);
const _: () = assert!(size_of::<TpmcSums>() == 64);
