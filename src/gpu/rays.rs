//! `shaders/raytrace.wgsl` on a wgpu device: the BVH uploaded once, `ray_shadow` and `tpmc`
//! dispatched in batches of attitudes, results read back whole (the host adds them in f64).

use super::{read_buffer, GpuContext};
use crate::bvh::Bvh;
use crate::error::{Error, Result};
use crate::layout::*;
use crate::rays::RayDevice;
use std::sync::Arc;
use wgpu::util::DeviceExt;

/// The WGSL source of the ray-tracing kernels.
pub const RAYTRACE_WGSL: &str = include_str!("../../shaders/raytrace.wgsl");

/// Largest result buffer of one dispatch \[bytes\] (besides the device's binding limit).
const MAX_OUT_BYTES: u64 = 256 << 20;
/// Most workgroups along one dispatch dimension (WebGPU's default limit).
const MAX_GROUPS: u32 = 65_535;

/// The ray kernels bound to one uploaded BVH.
pub struct RaysGpu {
    ctx: Arc<GpuContext>,
    /// Each entry point with its BVH bind group (group 0).
    shadow: (wgpu::ComputePipeline, wgpu::BindGroup),
    tpmc: (wgpu::ComputePipeline, wgpu::BindGroup),
    cast: (wgpu::ComputePipeline, wgpu::BindGroup),
}

impl RaysGpu {
    /// Uploads `bvh`, each array in up to two storage bindings (the kernels are compiled once per
    /// context).
    pub fn new(ctx: Arc<GpuContext>, bvh: &Bvh) -> Result<Self> {
        Self::with_binding_limit(ctx, bvh, None)
    }

    /// [`RaysGpu::new`] with at most `limit` bytes per binding (for tests of the split; `None`:
    /// the device's limit). An array larger than two bindings is a clear error.
    pub fn with_binding_limit(ctx: Arc<GpuContext>, bvh: &Bvh, limit: Option<u64>) -> Result<Self> {
        let d = &ctx.device;
        let limit = limit.unwrap_or(u64::MAX).min(ctx.max_binding());
        let bytes = bvh.bytes();
        if bytes.iter().any(|&b| b > 2 * limit) {
            return Err(Error::Gpu(format!(
                "the BVH of {} triangles needs {:.0} MB in two storage bindings but {} allows {} MB each; use `backend` cpu",
                bvh.tris.len(),
                bytes.iter().copied().max().unwrap_or(0) as f64 / 1e6,
                ctx.info.name,
                limit >> 20
            )));
        }
        let [shadow_pipe, tpmc_pipe, cast_pipe] = ctx
            .ray_pipelines
            .get_or_init(|| {
                ctx.pipelines(
                    "shaders/raytrace.wgsl",
                    RAYTRACE_WGSL,
                    &["ray_shadow", "tpmc", "cast_rays"],
                )
                .map_err(|e| e.to_string())
                .and_then(|v| v.try_into().map_err(|_| "pipeline count".to_string()))
            })
            .clone()
            .map_err(|e| Error::Gpu(e.replace("GPU: ", "")))?;
        let (shadow_bvh, tpmc_bvh, cast_bvh) = ctx.scoped(
            &format!(
                "uploading the BVH ({} nodes, {} triangles, {:.1} MB)",
                bvh.nodes.len(),
                bvh.tris.len(),
                bytes.iter().sum::<u64>() as f64 / 1e6
            ),
            || {
                let buf = |label, contents: &[u8]| {
                    d.create_buffer_init(&wgpu::util::BufferInitDescriptor {
                        label: Some(label),
                        contents,
                        usage: wgpu::BufferUsages::STORAGE,
                    })
                };
                // Each array in two parts: the first as many elements as one binding holds,
                // the rest (or one zeroed element) in the second.
                fn parts<T: bytemuck::Pod>(v: &[T], limit: u64) -> (&[T], Vec<T>, u32) {
                    let n = ((limit / size_of::<T>() as u64) as usize).min(v.len());
                    let rest = if n < v.len() {
                        v[n..].to_vec()
                    } else {
                        vec![T::zeroed()]
                    };
                    (&v[..n.max(1).min(v.len())], rest, n as u32)
                }
                let (n_lo, n_hi, n_split) = parts(&bvh.nodes, limit);
                let (t_lo, t_hi, t_split) = parts(&bvh.tris, limit);
                let (p_lo, p_hi, p_split) = parts(&bvh.panels, limit);
                let bufs = [
                    buf("fmf.bvh_nodes", bytemuck::cast_slice(n_lo)),
                    buf("fmf.bvh_tris", bytemuck::cast_slice(t_lo)),
                    buf("fmf.ray_panels", bytemuck::cast_slice(p_lo)),
                    buf("fmf.bvh_nodes_hi", bytemuck::cast_slice(&n_hi)),
                    buf("fmf.bvh_tris_hi", bytemuck::cast_slice(&t_hi)),
                    buf("fmf.ray_panels_hi", bytemuck::cast_slice(&p_hi)),
                ];
                let split = d.create_buffer_init(&wgpu::util::BufferInitDescriptor {
                    label: Some("fmf.bvh_split"),
                    contents: bytemuck::cast_slice(&[n_split, t_split, p_split, 0]),
                    usage: wgpu::BufferUsages::UNIFORM,
                });
                // `cast_rays` reads no panel data, so its layout has no bindings 2 and 5.
                let group = |pipe: &wgpu::ComputePipeline, with_panels: bool| {
                    let mut entries: Vec<wgpu::BindGroupEntry> = bufs
                        .iter()
                        .enumerate()
                        .filter(|(i, _)| with_panels || (*i != 2 && *i != 5))
                        .map(|(i, b)| wgpu::BindGroupEntry {
                            binding: i as u32,
                            resource: b.as_entire_binding(),
                        })
                        .collect();
                    entries.push(wgpu::BindGroupEntry {
                        binding: 6,
                        resource: split.as_entire_binding(),
                    });
                    d.create_bind_group(&wgpu::BindGroupDescriptor {
                        label: Some("fmf.bvh"),
                        layout: &pipe.get_bind_group_layout(0),
                        entries: &entries,
                    })
                };
                (
                    group(&shadow_pipe, true),
                    group(&tpmc_pipe, true),
                    group(&cast_pipe, false),
                )
            },
        )?;
        ctx.queue.submit([]);
        ctx.wait()?;
        Ok(Self {
            ctx,
            shadow: (shadow_pipe, shadow_bvh),
            tpmc: (tpmc_pipe, tpmc_bvh),
            cast: (cast_pipe, cast_bvh),
        })
    }

    /// Runs `pipe` with the BVH at group 0 and `(binding, buffer)`s at group 1 over `groups`
    /// workgroups, then copies `out` back.
    #[expect(
        clippy::too_many_arguments,
        reason = "one dispatch of any of the three kernels"
    )]
    fn dispatch<T: bytemuck::Pod>(
        &self,
        what: &str,
        (pipe, bvh): &(wgpu::ComputePipeline, wgpu::BindGroup),
        inputs: &[(u32, &[u8], bool)],
        out_binding: u32,
        out_len: usize,
        groups: [u32; 2],
        extra: Option<(u32, u64, bool)>,
    ) -> Result<(Vec<T>, Vec<u32>)> {
        let ctx = &self.ctx;
        let d = &ctx.device;
        let out_bytes = (out_len.max(1) * size_of::<T>()) as u64;
        let (staging, extra_staging) = ctx.scoped(what, || {
            let bufs: Vec<(u32, wgpu::Buffer)> = inputs
                .iter()
                .map(|&(i, bytes, uniform)| {
                    (
                        i,
                        d.create_buffer_init(&wgpu::util::BufferInitDescriptor {
                            label: Some("fmf.ray_input"),
                            contents: bytes,
                            usage: if uniform {
                                wgpu::BufferUsages::UNIFORM
                            } else {
                                wgpu::BufferUsages::STORAGE
                            },
                        }),
                    )
                })
                .collect();
            let out = d.create_buffer(&wgpu::BufferDescriptor {
                label: Some("fmf.ray_out"),
                size: out_bytes,
                usage: wgpu::BufferUsages::STORAGE | wgpu::BufferUsages::COPY_SRC,
                mapped_at_creation: false,
            });
            let staging = d.create_buffer(&wgpu::BufferDescriptor {
                label: Some("fmf.ray_readback"),
                size: out_bytes,
                usage: wgpu::BufferUsages::MAP_READ | wgpu::BufferUsages::COPY_DST,
                mapped_at_creation: false,
            });
            let mut entries: Vec<wgpu::BindGroupEntry> = bufs
                .iter()
                .map(|(i, b)| wgpu::BindGroupEntry {
                    binding: *i,
                    resource: b.as_entire_binding(),
                })
                .collect();
            entries.push(wgpu::BindGroupEntry {
                binding: out_binding,
                resource: out.as_entire_binding(),
            });
            // A second read-write binding (zeroed), read back when `extra.2`.
            let extra_buf = extra.map(|(_, bytes, _)| {
                d.create_buffer(&wgpu::BufferDescriptor {
                    label: Some("fmf.ray_extra"),
                    size: bytes.max(64),
                    usage: wgpu::BufferUsages::STORAGE
                        | wgpu::BufferUsages::COPY_SRC
                        | wgpu::BufferUsages::COPY_DST,
                    mapped_at_creation: false,
                })
            });
            if let (Some((binding, _, _)), Some(b)) = (extra, &extra_buf) {
                entries.push(wgpu::BindGroupEntry {
                    binding,
                    resource: b.as_entire_binding(),
                });
            }
            let extra_staging = match (extra, &extra_buf) {
                (Some((_, bytes, true)), Some(_)) => {
                    Some(d.create_buffer(&wgpu::BufferDescriptor {
                        label: Some("fmf.ray_extra_readback"),
                        size: bytes.max(64),
                        usage: wgpu::BufferUsages::MAP_READ | wgpu::BufferUsages::COPY_DST,
                        mapped_at_creation: false,
                    }))
                }
                _ => None,
            };
            let bg = d.create_bind_group(&wgpu::BindGroupDescriptor {
                label: Some("fmf.ray_args"),
                layout: &pipe.get_bind_group_layout(1),
                entries: &entries,
            });
            let mut enc = d.create_command_encoder(&wgpu::CommandEncoderDescriptor {
                label: Some("fmf.raytrace"),
            });
            if let Some(b) = &extra_buf {
                enc.clear_buffer(b, 0, None);
            }
            {
                let mut pass = enc.begin_compute_pass(&wgpu::ComputePassDescriptor {
                    label: Some("fmf.raytrace"),
                    timestamp_writes: None,
                });
                pass.set_pipeline(pipe);
                pass.set_bind_group(0, bvh, &[]);
                pass.set_bind_group(1, &bg, &[]);
                pass.dispatch_workgroups(groups[0], groups[1], 1);
            }
            enc.copy_buffer_to_buffer(&out, 0, &staging, 0, out_bytes);
            if let (Some(b), Some(st)) = (&extra_buf, &extra_staging) {
                enc.copy_buffer_to_buffer(b, 0, st, 0, st.size());
            }
            ctx.queue.submit([enc.finish()]);
            (staging, extra_staging)
        })?;
        ctx.wait()?;
        let mut v: Vec<T> = read_buffer(ctx, &staging)?;
        v.truncate(out_len);
        let extra = match &extra_staging {
            Some(b) => read_buffer(ctx, b)?,
            None => Vec::new(),
        };
        Ok((v, extra))
    }

    /// Attitudes per dispatch for results of `per_att` bytes each.
    fn batch_len(&self, per_att: u64) -> usize {
        let cap = self.ctx.max_binding().min(MAX_OUT_BYTES);
        ((cap / per_att.max(1)) as usize).clamp(1, MAX_GROUPS as usize)
    }
}

impl RayDevice for RaysGpu {
    fn name(&self) -> String {
        format!("gpu: {}", self.ctx.info.name)
    }

    fn ray_shadow(&self, p: &RayShadowParams, flow_dirs: &[[f32; 4]]) -> Result<Vec<RayShadowOut>> {
        let n = p.n_panels as usize;
        let gx = (p.n_panels.div_ceil(RAY_WORKGROUP)).clamp(1, MAX_GROUPS);
        let per_att = (n * size_of::<RayShadowOut>()) as u64;
        if per_att > self.ctx.max_binding() {
            return Err(Error::Gpu(format!(
                "ray-cast shadows of {n} panels need {} MB per attitude, more than one storage binding of {}; use `backend` cpu",
                per_att >> 20,
                self.ctx.info.name
            )));
        }
        let mut out = Vec::with_capacity(n * flow_dirs.len());
        for dirs in flow_dirs.chunks(self.batch_len(per_att)) {
            let q = RayShadowParams {
                n_attitudes: dirs.len() as u32,
                stride: gx * RAY_WORKGROUP,
                ..*p
            };
            out.extend(
                self.dispatch::<RayShadowOut>(
                    "running ray_shadow",
                    &self.shadow,
                    &[
                        (0, bytemuck::bytes_of(&q), true),
                        (1, bytemuck::cast_slice(dirs), false),
                    ],
                    2,
                    n * dirs.len(),
                    [gx, dirs.len() as u32],
                    None,
                )?
                .0,
            );
        }
        Ok(out)
    }

    fn cast(&self, rays: &[GpuRay]) -> Result<Vec<GpuHit>> {
        let per = (self.ctx.max_binding().min(MAX_OUT_BYTES) / size_of::<GpuRay>() as u64) as usize;
        let mut out = Vec::with_capacity(rays.len());
        for part in rays.chunks(per.max(1)) {
            let groups = (part.len() as u32).div_ceil(RAY_WORKGROUP);
            let (gx, gy) = (groups.min(MAX_GROUPS), groups.div_ceil(MAX_GROUPS));
            let header = [part.len() as u32, gx * RAY_WORKGROUP, 0, 0];
            out.extend(
                self.dispatch::<GpuHit>(
                    "running cast_rays",
                    &self.cast,
                    &[
                        (8, bytemuck::cast_slice(&header), true),
                        (9, bytemuck::cast_slice(part), false),
                    ],
                    10,
                    part.len(),
                    [gx, gy],
                    None,
                )?
                .0,
            );
        }
        Ok(out)
    }

    fn tpmc(
        &self,
        p: &TpmcParams,
        atts: &[TpmcAttitude],
        batch_start: &[u32],
        scatter: &[GpuScatter],
        n_panels: usize,
    ) -> Result<crate::rays::TpmcOutput> {
        let per_att = (p.per_batch * (p.batch_end - p.batch_first)) as usize;
        let gx = (per_att as u32).div_ceil(RAY_WORKGROUP);
        if gx > MAX_GROUPS {
            return Err(Error::parameter(
                "particles",
                p.n_particles,
                &format!(
                    "at most {} per attitude on the GPU",
                    u64::from(MAX_GROUPS) * u64::from(RAY_WORKGROUP) * u64::from(p.chunk)
                ),
            ));
        }
        let per_bytes = (per_att * size_of::<TpmcSums>()) as u64;
        let want_loads = p.loads_scale > 0.0;
        let load_bytes = (n_panels * LOAD_WORDS * 4) as u64;
        if want_loads && load_bytes > self.ctx.max_binding() {
            return Err(Error::Gpu(format!(
                "per-panel TPMC loads of {n_panels} panels need {} MB in one storage binding; use `backend` cpu for `panel_loads`",
                load_bytes >> 20
            )));
        }
        let mut out = Vec::with_capacity(per_att * atts.len());
        let mut loads = None;
        for (c, slots) in atts.chunks(self.batch_len(per_bytes)).enumerate() {
            // Loads are the first attitude's: recorded in the first dispatch only.
            let record = want_loads && c == 0;
            let q = TpmcParams {
                n_attitudes: slots.len() as u32,
                loads_scale: if record { p.loads_scale } else { 0.0 },
                ..*p
            };
            let (sums, words) = self.dispatch::<TpmcSums>(
                "running tpmc",
                &self.tpmc,
                &[
                    (3, bytemuck::bytes_of(&q), true),
                    (4, bytemuck::cast_slice(slots), false),
                    (5, bytemuck::cast_slice(batch_start), false),
                    (6, bytemuck::cast_slice(scatter), false),
                ],
                7,
                per_att * slots.len(),
                [gx, slots.len() as u32],
                Some((11, if record { load_bytes } else { 64 }, record)),
            )?;
            out.extend(sums);
            if record {
                let join = |lo: u32, hi: u32| u64::from(lo) | (u64::from(hi) << 32);
                loads = Some(
                    words
                        .chunks(LOAD_WORDS)
                        .take(n_panels)
                        .map(|w| {
                            [
                                join(w[0], w[1]),
                                join(w[2], w[3]),
                                join(w[4], w[5]),
                                join(w[6], w[7]),
                                join(w[8], w[9]),
                                join(w[10], w[11]),
                                u64::from(w[12]),
                            ]
                        })
                        .collect(),
                );
            }
        }
        Ok((out, loads))
    }
}
